//! The two minimisers of a segment's objective.
//!
//! Both move only the free vertices, accept a step only when it lowers `J`
//! (so `J` never rises), and stop when an accepted step improves `J` by less
//! than the relative tolerance, at the iteration cap, or at the deadline.

use crate::banded::{Band, BandedSpd, SolveFailure};
use crate::objective::{Half, Objective, P, unknowns};
use std::time::Instant;

/// When a minimiser stops: at the iteration cap, when an accepted step gains
/// less than `tolerance` relative, or once the clock passes `deadline`.
#[derive(Clone, Copy, Debug)]
pub struct Stopping {
    pub max_iterations: usize,
    pub tolerance: f64,
    pub deadline: Option<Instant>,
}

impl Stopping {
    /// Whether the deadline has passed.
    pub fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// Moves the free points of `pts` by `-scale · step`.
fn apply(pts: &[P], step: &[f64], scale: f64, out: &mut Vec<P>) {
    out.clear();
    out.extend_from_slice(pts);
    for (i, d) in step.iter().enumerate() {
        out[2 + i / 2][i % 2] -= scale * d;
    }
}

/// Whether an improvement from `before` to `after` is below `tolerance` relative.
fn converged(before: f64, after: f64, tolerance: f64) -> bool {
    before - after <= tolerance * before.abs().max(f64::MIN_POSITIVE)
}

/// Gradient descent with a backtracking (Armijo) line search: the step
/// starts at twice the last accepted one and halves until `J` falls by at
/// least 10⁻⁴ of the first-order prediction. Gradient descent creeps along
/// the narrow valleys of the smoothness term, so it stops when `J` improved
/// by less than the tolerance over the last [`GD_WINDOW`] iterations.
/// Returns the iterations taken.
pub fn gradient_descent(objective: &Objective<'_>, pts: &mut Vec<P>, stopping: Stopping) -> usize {
    let Stopping { max_iterations, tolerance, .. } = stopping;
    let m = unknowns(pts.len());
    if m == 0 {
        return 0;
    }
    let mut gradient = vec![0.0; m];
    let mut trial = Vec::with_capacity(pts.len());
    let mut f = objective.value_and_gradient(pts, &mut gradient);
    let mut alpha = 1e-3;
    let mut history = std::collections::VecDeque::with_capacity(GD_WINDOW + 1);
    history.push_back(f);
    for iteration in 1..=max_iterations {
        // Pinned vertices have a zero gradient, so they never move.
        let g2: f64 = gradient.iter().map(|g| g * g).sum();
        if g2 == 0.0 || !g2.is_finite() || (iteration % 16 == 1 && stopping.out_of_time()) {
            return iteration - 1;
        }
        let accepted = loop {
            apply(pts, &gradient, alpha, &mut trial);
            let f_trial = objective.value(&trial);
            if f_trial <= f - 1e-4 * alpha * g2 {
                break Some(f_trial);
            }
            alpha *= 0.5;
            if alpha < 1e-14 {
                break None;
            }
        };
        let Some(f_new) = accepted else { return iteration - 1 };
        std::mem::swap(pts, &mut trial);
        f = objective.value_and_gradient(pts, &mut gradient);
        debug_assert!(f <= f_new + 1e-12 * f_new.abs());
        alpha *= 2.0;
        history.push_back(f);
        if history.len() > GD_WINDOW {
            let old = history.pop_front().unwrap_or(f);
            if converged(old, f, tolerance) {
                return iteration;
            }
        }
    }
    max_iterations
}

/// Iterations over which gradient descent's improvement is judged.
pub const GD_WINDOW: usize = 50;

/// Levenberg–Marquardt: each step solves `(H + λ·diag H) δ = −∇J`, with `H`
/// the Gauss–Newton matrix of the squared residuals (banded, factorised by
/// faer's sparse Cholesky); λ falls by 3 after an accepted step (but stays
/// after one that followed a rejection) and rises by 4 after a rejected one.
/// A trial point is evaluated with its normal equations, which an accepted
/// step then keeps, rather than evaluated once for `J` and again for them.
/// Returns the iterations taken (accepted or not).
pub fn levenberg_marquardt(
    objective: &Objective<'_>,
    pts: &mut Vec<P>,
    stopping: Stopping,
) -> Result<usize, SolveFailure> {
    let Stopping { max_iterations, tolerance, .. } = stopping;
    let m = unknowns(pts.len());
    if m == 0 {
        return Ok(0);
    }
    let mut solver = BandedSpd::new(m)?;
    // The normal equations at `pts`, and at the trial point: a step that is
    // accepted has its own already.
    let (mut system, mut at_trial) = (Band::new(m), Band::new(m));
    // The share of the normal equations that is the same at every point.
    let mut linear = Band::new(m);
    let mut half = Half::new(m);
    objective.linear_hessian(pts, &mut linear);
    let mut gradient = vec![0.0; m];
    let mut trial_gradient = vec![0.0; m];
    let mut step = vec![0.0; m];
    let mut diagonal = vec![0.0; m];
    let mut trial = Vec::with_capacity(pts.len());
    let mut f = objective.normal_equations(pts, &linear, &mut gradient, &mut system, &mut half);
    let mut lambda = 1e-3;
    let mut after_rejection = false;
    let mut iteration = 0;
    while iteration < max_iterations && !stopping.out_of_time() {
        iteration += 1;
        for (i, d) in diagonal.iter_mut().enumerate() {
            *d = system.diagonal(i);
        }
        let floor = 1e-12 * diagonal.iter().copied().fold(0.0, f64::max);
        for (i, &d) in diagonal.iter().enumerate() {
            system.add_diagonal(i, lambda * d.max(floor));
        }
        step.copy_from_slice(&gradient);
        let solved = solver.solve(&system, &mut step);
        for (i, &d) in diagonal.iter().enumerate() {
            system.add_diagonal(i, -lambda * d.max(floor));
        }
        // An indefinite matrix cannot come from JᵀJ plus a positive
        // diagonal; treat it as a rejected step, with more damping.
        let f_trial = if solved.is_ok() {
            apply(pts, &step, 1.0, &mut trial);
            objective.normal_equations(&trial, &linear, &mut trial_gradient, &mut at_trial, &mut half)
        } else {
            f64::INFINITY
        };
        if f_trial < f {
            std::mem::swap(pts, &mut trial);
            std::mem::swap(&mut gradient, &mut trial_gradient);
            std::mem::swap(&mut system, &mut at_trial);
            let done = converged(f, f_trial, tolerance);
            f = f_trial;
            // After a rejection, the damping that just worked is kept for
            // the next step: lowering it at once is mostly rejected again.
            if !after_rejection {
                lambda = (lambda / 3.0).max(1e-9);
            }
            after_rejection = false;
            if done {
                break;
            }
        } else {
            after_rejection = true;
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    Ok(iteration)
}
