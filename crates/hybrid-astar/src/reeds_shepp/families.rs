//! The word families: the paper's formulas 8.1–8.11 in normalised
//! coordinates, and every candidate word they give for a goal through
//! its timeflip, reflection and backwards symmetries.

use super::path::{Steer, valid_radius};
use super::word::Word;
use kinopath_vehicle_model::{Pose2, Real, normalize_angle};
use std::f64::consts::{FRAC_PI_2, PI};

/// How far a formula's length may sit on the wrong side of zero and still count, as in
/// OMPL, so that a segment that should be exactly zero is not lost to rounding.
const ZERO: Real = 10.0 * Real::EPSILON;

/// The goal in the start's frame, in radii, with the heading change in (−π, π].
#[derive(Clone, Copy, Debug)]
pub(super) struct LocalGoal {
    x: Real,
    y: Real,
    phi: Real,
}

impl LocalGoal {
    /// Whether the goal is the start itself.
    pub(super) fn is_origin(self) -> bool {
        self.x == 0.0 && self.y == 0.0 && self.phi == 0.0
    }
}

/// The goal as seen from the start, normalised by the radius; `None` for invalid input.
pub(super) fn normalised_goal(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<LocalGoal> {
    if !(start.is_finite() && goal.is_finite() && valid_radius(radius_m)) {
        return None;
    }
    let dx = goal.x() - start.x();
    let dy = goal.y() - start.y();
    let (s, c) = start.theta().sin_cos();
    let x = (c * dx + s * dy) / radius_m;
    let y = (-s * dx + c * dy) / radius_m;
    let phi = normalize_angle(goal.theta() - start.theta());
    // A tiny radius can overflow the division; such a goal cannot be solved in f64.
    (x.is_finite() && y.is_finite()).then_some(LocalGoal { x, y, phi })
}

/// One of the paper's formulas: the base word's lengths for a normalised goal, if the
/// word reaches it with the signs the word requires.
type Formula = fn(Goal) -> Option<Word>;

/// A normalised goal as the formulas take it: position, heading, and the
/// heading's sine and cosine, taken once for all the formulas and their
/// symmetries (which only flip their signs); and the values several formulas
/// compute alike, taken once per goal ([`Goal::new`]).
#[derive(Clone, Copy, Debug)]
struct Goal {
    x: Real,
    y: Real,
    phi: Real,
    sin_phi: Real,
    cos_phi: Real,
    /// Polar coordinates of `(x − sin φ, y − 1 + cos φ)`, the CSC, CCC and
    /// CCSC words' left circle.
    left: (Real, Real),
    /// The length of `(x + sin φ, y − 1 − cos φ)`, the right circle's.
    right_rho: Real,
}

impl Goal {
    fn new(x: Real, y: Real, phi: Real, sin_phi: Real, cos_phi: Real) -> Self {
        let left = polar(x - sin_phi, y - 1.0 + cos_phi);
        let right_rho = norm(x + sin_phi, y - 1.0 - cos_phi);
        Self { x, y, phi, sin_phi, cos_phi, left, right_rho }
    }

    /// The goal and its timeflip, reflection and both, in that order.
    fn symmetries(self) -> [Self; 4] {
        let Self { x, y, phi, sin_phi, cos_phi, .. } = self;
        // sin(−φ) = −sin φ and cos(−φ) = cos φ, exactly.
        [
            self,
            Self::new(-x, y, -phi, -sin_phi, cos_phi),
            Self::new(x, -y, -phi, -sin_phi, cos_phi),
            Self::new(-x, -y, phi, sin_phi, cos_phi),
        ]
    }
}

/// The formulas with whether their backwards variants are distinct words. The CSC, CCCC
/// and CCSCC words read the same backwards, so only CCC and CCSC need them.
const FORMULAS: [(Formula, bool); 8] = [
    (lp_sp_lp, false),
    (lp_sp_rp, false),
    (lp_rm_l, true),
    (lp_rup_lum_rm, false),
    (lp_rum_lum_rp, false),
    (lp_rm_sm_lm, true),
    (lp_rm_sm_rm, true),
    (lp_rm_s_lm_rp, false),
];

/// Calls `visit` with every candidate word that reaches `goal` and has finite lengths.
pub(super) fn for_each_word(goal: LocalGoal, mut visit: impl FnMut(Word)) {
    let LocalGoal { x, y, phi } = goal;
    let (sin_phi, cos_phi) = phi.sin_cos();
    let x_back = x * cos_phi + y * sin_phi;
    let y_back = x * sin_phi - y * cos_phi;
    let mut keep = |word: Word| {
        if word.is_finite() {
            visit(word);
        }
    };
    let ahead = Goal::new(x, y, phi, sin_phi, cos_phi).symmetries();
    let back = Goal::new(x_back, y_back, phi, sin_phi, cos_phi).symmetries();
    for (formula, has_backwards) in FORMULAS {
        for_each_symmetry(formula, &ahead, &mut keep);
        if has_backwards {
            for_each_symmetry(formula, &back, &mut |w| keep(w.reversed()));
        }
    }
}

/// Runs one formula on a goal's [`Goal::symmetries`], mapping each solution
/// back to a word for the original goal.
fn for_each_symmetry(formula: Formula, goals: &[Goal; 4], visit: &mut impl FnMut(Word)) {
    let [goal, timeflip, reflection, both] = *goals;
    if let Some(word) = formula(goal) {
        visit(word);
    }
    if let Some(word) = formula(timeflip) {
        visit(word.timeflipped());
    }
    if let Some(word) = formula(reflection) {
        visit(word.reflected());
    }
    if let Some(word) = formula(both) {
        visit(word.timeflipped().reflected());
    }
}

/// Polar coordinates (radius, angle) of a vector.
fn polar(x: Real, y: Real) -> (Real, Real) {
    (norm(x, y), y.atan2(x))
}

/// `√(x² + y²)` without `hypot`'s guard against overflow, which the
/// formulas' arguments (goal coordinates in turning radii, normalised first)
/// never come near; libm's `hypot` was a twentieth of a search's time.
#[inline]
fn norm(x: Real, y: Real) -> Real {
    (x * x + y * y).sqrt()
}

/// The angle wrapped into (−π, π]; the formulas read arc lengths this way.
fn wrap(angle: Real) -> Real {
    normalize_angle(angle)
}

/// Formula 8.1: L+ S+ L+.
fn lp_sp_lp(goal: Goal) -> Option<Word> {
    let Goal { phi, left: (u, t), .. } = goal;
    if t < -ZERO {
        return None;
    }
    let v = wrap(phi - t);
    (v >= -ZERO).then(|| Word::new([(Steer::Left, t), (Steer::Straight, u), (Steer::Left, v)]))
}

/// Formula 8.2: L+ S+ R+.
fn lp_sp_rp(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho: rho, .. } = goal;
    let rho_sq = rho * rho;
    if rho_sq < 4.0 {
        return None;
    }
    let theta = (y - 1.0 - cos_phi).atan2(x + sin_phi);
    let u = (rho_sq - 4.0).sqrt();
    let t = wrap(theta + 2.0_f64.atan2(u));
    let v = wrap(t - phi);
    (t >= -ZERO && v >= -ZERO).then(|| Word::new([(Steer::Left, t), (Steer::Straight, u), (Steer::Right, v)]))
}

/// Formulas 8.3 and 8.4 (with the paper's typo corrected): L+ R− L, where the last arc
/// may go either way (C|C|C or C|CC).
fn lp_rm_l(goal: Goal) -> Option<Word> {
    let Goal { phi, left: (rho, theta), .. } = goal;
    if rho > 4.0 {
        return None;
    }
    let u = -2.0 * (0.25 * rho).asin();
    let t = wrap(theta + 0.5 * u + PI);
    let v = wrap(phi - t + u);
    (t >= -ZERO && u <= ZERO).then(|| Word::new([(Steer::Left, t), (Steer::Right, u), (Steer::Left, v)]))
}

/// The first and last arcs of the CCCC words, given the middle arcs `u` and `v`.
fn tau_omega(u: Real, v: Real, xi: Real, eta: Real, phi: Real) -> (Real, Real) {
    let delta = wrap(u - v);
    let a = u.sin() - delta.sin();
    let b = u.cos() - delta.cos() - 1.0;
    let t1 = (eta * a - xi * b).atan2(xi * a + eta * b);
    let t2 = 2.0 * (delta.cos() - v.cos() - u.cos()) + 3.0;
    let tau = if t2 < 0.0 { wrap(t1 + PI) } else { wrap(t1) };
    (tau, wrap(tau - u + v - phi))
}

/// Formula 8.7: L+ R+ L− R− (CC|CC), the two middle arcs equal.
fn lp_rup_lum_rm(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho, .. } = goal;
    let xi = x + sin_phi;
    let eta = y - 1.0 - cos_phi;
    let rho = 0.25 * (2.0 + right_rho);
    if rho > 1.0 {
        return None;
    }
    let u = rho.acos();
    let (t, v) = tau_omega(u, -u, xi, eta, phi);
    (t >= -ZERO && v <= ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, u), (Steer::Left, -u), (Steer::Right, v)]))
}

/// Formula 8.8: L+ R− L− R+ (C|CC|C), the two middle arcs equal.
fn lp_rum_lum_rp(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, .. } = goal;
    let xi = x + sin_phi;
    let eta = y - 1.0 - cos_phi;
    let rho = (20.0 - xi * xi - eta * eta) / 16.0;
    // The range also keeps the middle arcs within a quarter turn, as the word requires.
    if !(0.0..=1.0).contains(&rho) {
        return None;
    }
    let u = -rho.acos();
    let (t, v) = tau_omega(u, u, xi, eta, phi);
    (t >= -ZERO && v >= -ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, u), (Steer::Left, u), (Steer::Right, v)]))
}

/// Formula 8.9: L+ R−(π/2) S− L− (C|C₍π/2₎SC).
fn lp_rm_sm_lm(goal: Goal) -> Option<Word> {
    let Goal { phi, left: (rho, theta), .. } = goal;
    if rho < 2.0 {
        return None;
    }
    let r = (rho * rho - 4.0).sqrt();
    let u = 2.0 - r;
    let t = wrap(theta + r.atan2(-2.0));
    let v = wrap(phi - FRAC_PI_2 - t);
    (t >= -ZERO && u <= ZERO && v <= ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, -FRAC_PI_2), (Steer::Straight, u), (Steer::Left, v)]))
}

/// Formula 8.10: L+ R−(π/2) S− R− (C|C₍π/2₎SC).
fn lp_rm_sm_rm(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho: rho, .. } = goal;
    if rho < 2.0 {
        return None;
    }
    // The angle of (−η, ξ), ξ and η as in the CCSC words' right circle.
    let t = (x + sin_phi).atan2(-(y - 1.0 - cos_phi));
    let u = 2.0 - rho;
    let v = wrap(t + FRAC_PI_2 - phi);
    (t >= -ZERO && u <= ZERO && v <= ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, -FRAC_PI_2), (Steer::Straight, u), (Steer::Right, v)]))
}

/// Formula 8.11 (with the paper's typo corrected): L+ R−(π/2) S− L−(π/2) R+
/// (C|C₍π/2₎SC₍π/2₎|C).
fn lp_rm_s_lm_rp(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho: rho, .. } = goal;
    let xi = x + sin_phi;
    let eta = y - 1.0 - cos_phi;
    if rho < 2.0 {
        return None;
    }
    let u = 4.0 - (rho * rho - 4.0).sqrt();
    if u > ZERO {
        return None;
    }
    let t = wrap(((4.0 - u) * xi - 2.0 * eta).atan2(-2.0 * xi + (u - 4.0) * eta));
    let v = wrap(t - phi);
    (t >= -ZERO && v >= -ZERO).then(|| {
        Word::new([
            (Steer::Left, t),
            (Steer::Right, -FRAC_PI_2),
            (Steer::Straight, u),
            (Steer::Left, -FRAC_PI_2),
            (Steer::Right, v),
        ])
    })
}
