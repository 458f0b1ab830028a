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
/// Each solve offers the one a rejection would need next (four times the
/// damping, the same matrix) to the pool's other threads; one that takes it
/// up while the first solve runs saves that solve, otherwise it is not made.
/// Either way the steps are the same.
pub fn levenberg_marquardt(
    objective: &Objective<'_>,
    pts: &mut Vec<P>,
    stopping: Stopping,
) -> Result<Minimised, SolveFailure> {
    let Stopping { max_iterations, tolerance, .. } = stopping;
    let m = unknowns(pts.len());
    let mut done = Minimised { iterations: 0, solved_beside: 0 };
    if m == 0 {
        return Ok(done);
    }
    let mut solve = DampedSolve::new(m)?;
    let mut next = DampedSolve::new(m)?;
    // The normal equations at `pts`, and at the trial point: a step that is
    // accepted has its own already.
    let (mut system, mut at_trial) = (Band::new(m), Band::new(m));
    // The share of the normal equations that is the same at every point.
    let mut linear = Band::new(m);
    let mut half = Half::new(m);
    objective.linear_hessian(pts, &mut linear);
    let mut gradient = vec![0.0; m];
    let mut trial_gradient = vec![0.0; m];
    let mut trial = Vec::with_capacity(pts.len());
    let mut f = objective.normal_equations(pts, &linear, &mut gradient, &mut system, &mut half);
    let mut lambda = 1e-3;
    let mut after_rejection = false;
    // Whether `solve.step` already holds the step for `lambda` at `system`.
    let mut ready: Option<Result<(), SolveFailure>> = None;
    while done.iterations < max_iterations && !stopping.out_of_time() {
        done.iterations += 1;
        let solved = if let Some(solved) = ready.take() {
            done.solved_beside += 1;
            solved
        } else {
            let (solved, more) = rayon::join_context(
                |_| solve.run(&system, &gradient, lambda),
                |context| context.migrated().then(|| next.run(&system, &gradient, 4.0 * lambda)),
            );
            next.solved = more;
            solved
        };
        // An indefinite matrix cannot come from JᵀJ plus a positive
        // diagonal; treat it as a rejected step, with more damping.
        let f_trial = if solved.is_ok() {
            apply(pts, &solve.step, 1.0, &mut trial);
            objective.normal_equations(&trial, &linear, &mut trial_gradient, &mut at_trial, &mut half)
        } else {
            f64::INFINITY
        };
        if f_trial < f {
            std::mem::swap(pts, &mut trial);
            std::mem::swap(&mut gradient, &mut trial_gradient);
            std::mem::swap(&mut system, &mut at_trial);
            next.solved = None;
            let converged = converged(f, f_trial, tolerance);
            f = f_trial;
            // After a rejection, the damping that just worked is kept for
            // the next step: lowering it at once is mostly rejected again.
            if !after_rejection {
                lambda = (lambda / 3.0).max(1e-9);
            }
            after_rejection = false;
            if converged {
                break;
            }
        } else {
            after_rejection = true;
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
            // The step for the raised damping, if it was made beside.
            if let Some(solved) = next.solved.take() {
                std::mem::swap(&mut solve.step, &mut next.step);
                ready = Some(solved);
            }
        }
    }
    Ok(done)
}

/// What [`levenberg_marquardt`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Minimised {
    /// Iterations taken, accepted or not.
    pub iterations: usize,
    /// Of them, those whose solve was made beside the one before.
    pub solved_beside: usize,
}

/// One damped solve's solver, matrix and step.
struct DampedSolve {
    solver: BandedSpd,
    damped: Band,
    step: Vec<f64>,
    /// How the last solve made beside another went, if it was made.
    solved: Option<Result<(), SolveFailure>>,
}

impl DampedSolve {
    fn new(m: usize) -> Result<Self, SolveFailure> {
        Ok(Self { solver: BandedSpd::new(m)?, damped: Band::new(m), step: vec![0.0; m], solved: None })
    }

    /// Solves `(system + λ·diag system) step = gradient`, the diagonal
    /// floored at 10⁻¹² of its largest entry.
    fn run(&mut self, system: &Band, gradient: &[f64], lambda: f64) -> Result<(), SolveFailure> {
        let m = gradient.len();
        let floor = 1e-12 * (0..m).map(|i| system.diagonal(i)).fold(0.0, f64::max);
        self.damped.copy_from(system);
        for i in 0..m {
            self.damped.add_diagonal(i, lambda * system.diagonal(i).max(floor));
        }
        self.step.copy_from_slice(gradient);
        self.solver.solve(&self.damped, &mut self.step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::{Body, Terms};
    use kinopath_grid::{Cell, GridSpec, OccupancyGrid};
    use kinopath_vehicle_model::Point2;
    use kinopath_voronoi_field::{FieldConfig, VoronoiField};

    #[test]
    fn solves_made_beside_give_the_steps_made_in_turn() {
        // A long wavy line between two walls and past posts: minimised on
        // one thread (nothing is made beside) and on two, the same points
        // bit for bit and the same iterations, with some steps made beside.
        let spec = GridSpec::new(Point2::new(0.0, 0.0), 0.2, 400, 60).unwrap();
        let mut grid = OccupancyGrid::new_free(spec);
        for x in 0..400 {
            grid.set(Cell { ix: x, iy: 0 }, true);
            grid.set(Cell { ix: x, iy: 59 }, true);
        }
        for post in [60, 150, 230, 310] {
            for y in 20..38 {
                grid.set(Cell { ix: post, iy: y }, true);
            }
        }
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let start: Vec<P> = (0..150_u8)
            .map(|p| {
                let x = 2.037 + 0.5 * f64::from(p);
                [x, 5.913 + 1.5 * (0.7 * x).sin() + if p % 3 == 0 { 0.21 } else { 0.0 }]
            })
            .collect();
        let mut pinned = vec![false; start.len()];
        for p in [0, 1, start.len() - 2, start.len() - 1] {
            pinned[p] = true;
        }
        let tangents = vec![[1.0, 0.0]; start.len()];
        let body = Body { offsets_m: &[-0.6, 0.8, 2.7], reverse: false };
        let objective = Objective {
            field: &field,
            terms: Terms::new([1.0, 3.0, 20.0, 2.0], 0.5, 2.5, 0.1),
            pinned: &pinned,
            tangents: &tangents,
            body,
        };
        let stopping = Stopping { max_iterations: 200, tolerance: 1e-6, deadline: None };
        let pools = [1, 2].map(|threads| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap());
        let on = |threads: usize| {
            let mut pts = start.clone();
            let done = pools[threads - 1].install(|| levenberg_marquardt(&objective, &mut pts, stopping)).unwrap();
            (pts, done)
        };
        let (alone, one) = on(1);
        assert_eq!(one.solved_beside, 0);
        assert!(one.iterations > 5, "{one:?}");
        // Whether the other thread takes a solve up depends on the machine:
        // tried until one does (mostly at once), each run the same.
        let mut beside = 0;
        for _ in 0..500 {
            let (pts, two) = on(2);
            assert_eq!(pts, alone);
            assert_eq!(two.iterations, one.iterations);
            beside += two.solved_beside;
            if beside > 0 {
                break;
            }
        }
        assert!(beside > 0, "no step was made beside in 500 runs");
    }
}
