//! The coarse pass of the motion check: poses along an arc, a turn of the
//! heading apart, each tested for a certain hit by the distance map
//! ([`CollisionChecker::arc_certainly_hits`]); and the same pass shared by
//! the first motions of many paths from one start ([`FanOut`]), as the
//! analytic shots' candidates are.
//!
//! The poses are stepped by one rotation each (a sine and a cosine per arc,
//! not per pose), and the reach of a certain hit is shortened by far more
//! than that stepping can stray: a certain hit is still certain, and a pose
//! the pass misses is left to the exact sweep, so no verdict changes.

use super::CollisionChecker;
use kinopath_vehicle_model::{PlacedPose, Point2, Real};

/// How much the reach of a certain hit is shortened at a stepped pose, m,
/// and per metre along the arc: the stepping strays by about 1e-15 of the
/// turning radius per step.
const SLACK_M: Real = 1e-6;
const SLACK_PER_M: Real = 1e-7;

/// Below this turn from the start a pose is placed on the straight line
/// with its second-order correction (which strays by at most a sixth of the
/// turn's square times the distance, 2e-9 m per metre), where the chord
/// formula would lose its precision.
const STRAIGHT_TURN_RAD: Real = 1e-4;

/// Poses `step_m` apart (signed: negative in reverse) along an arc of
/// curvature `kappa` from a start.
#[derive(Clone, Copy, Debug)]
pub(super) struct ArcSteps {
    x0: Real,
    y0: Real,
    s0: Real,
    c0: Real,
    kappa: Real,
    step_m: Real,
    /// The sine and cosine of one step's turn.
    ds: Real,
    dc: Real,
    /// The sine and cosine of the heading at the last pose.
    s: Real,
    c: Real,
    /// Poses stepped so far.
    taken: usize,
}

impl ArcSteps {
    pub(super) fn new(start: &PlacedPose, kappa: Real, step_m: Real) -> Self {
        let (s0, c0) = start.sin_cos();
        let (ds, dc) = (kappa * step_m).sin_cos();
        let (x0, y0) = (start.pose.x(), start.pose.y());
        Self { x0, y0, s0, c0, kappa, step_m, ds, dc, s: s0, c: c0, taken: 0 }
    }

    /// Steps to the next pose: its rear axle, the sine and cosine of its
    /// heading, and its distance from the start along the arc.
    fn next_pose(&mut self) -> (Real, Real, Real, Real, Real) {
        self.taken += 1;
        (self.s, self.c) = (self.s * self.dc + self.c * self.ds, self.c * self.dc - self.s * self.ds);
        let d = self.step_m * self.taken as Real;
        let (x, y) = if (self.kappa * d).abs() < STRAIGHT_TURN_RAD {
            let half = 0.5 * self.kappa * d;
            (self.x0 + d * (self.c0 - half * self.s0), self.y0 + d * (self.s0 + half * self.c0))
        } else {
            (self.x0 + (self.s - self.s0) / self.kappa, self.y0 - (self.c - self.c0) / self.kappa)
        };
        (x, y, self.s, self.c, d.abs())
    }
}

impl CollisionChecker<'_> {
    /// Whether the body at the next pose of `steps` certainly meets an
    /// obstacle: one of the inscribed discs' centres is nearer an occupied
    /// cell centre than the reach, less the stepping's slack.
    pub(super) fn next_certainly_hits(&self, steps: &mut ArcSteps) -> bool {
        let (x, y, s, c, along) = steps.next_pose();
        let reach = self.certain_reach_m - (SLACK_M + SLACK_PER_M * along);
        // As `PlacedPose::to_world`, from the stepped sine and cosine.
        self.inscribed_hit(|p| Point2::new(x + c * p.x - s * p.y, y + s * p.x + c * p.y), reach)
    }

    /// The coarse pass over the first motions of many paths from `start`.
    #[must_use]
    pub fn fan_out(&self, start: PlacedPose) -> FanOut<'_, '_> {
        FanOut { checker: self, start, arcs: [None; FAN_ARCS] }
    }
}

/// The coarse pass over motions from one start, each curvature and direction
/// stepped once however many motions share it: poses half the vehicle's
/// width apart from the start, each tested once, a motion of length `ℓ`
/// meeting those within `ℓ`. The start itself is not tested (the motions of
/// a search start from free poses), nor, of each motion, the stretch past
/// its last stepped pose: the next motion's own pass, or the sweep, tests
/// that.
#[derive(Debug)]
pub struct FanOut<'c, 'a> {
    checker: &'c CollisionChecker<'a>,
    start: PlacedPose,
    arcs: [Option<FanArc>; FAN_ARCS],
}

/// Arcs a [`FanOut`] keeps: the six first motions of the Reeds–Shepp words
/// (left, straight, right; forwards and back). Past them a motion is
/// stepped on its own.
const FAN_ARCS: usize = 6;

#[derive(Clone, Copy, Debug)]
struct FanArc {
    kappa_bits: u64,
    reverse: bool,
    steps: ArcSteps,
    /// The first pose stepped that certainly hits, once found.
    hit: Option<usize>,
}

impl FanOut<'_, '_> {
    /// Whether the motion from the start along an arc of curvature `kappa`
    /// for `distance_m` (negative in reverse) certainly meets an obstacle at
    /// one of the stepped poses within it (`false` proves nothing).
    pub fn certainly_hits(&mut self, kappa: Real, distance_m: Real) -> bool {
        if !(distance_m.is_finite() && kappa.is_finite()) {
            return false;
        }
        let spacing = 0.5 * self.checker.footprint.width_m();
        let within = (distance_m.abs() / spacing).floor() as usize;
        let reverse = distance_m.is_sign_negative();
        let kappa_bits = kappa.to_bits();
        let step = if reverse { -spacing } else { spacing };
        let spare = self
            .arcs
            .iter()
            .position(|a| a.as_ref().is_none_or(|a| a.kappa_bits == kappa_bits && a.reverse == reverse));
        let Some(at) = spare else {
            let mut steps = ArcSteps::new(&self.start, kappa, step);
            return (0..within).any(|_| self.checker.next_certainly_hits(&mut steps));
        };
        let arc = self.arcs[at].get_or_insert_with(|| FanArc {
            kappa_bits,
            reverse,
            steps: ArcSteps::new(&self.start, kappa, step),
            hit: None,
        });
        if let Some(hit) = arc.hit {
            return hit <= within;
        }
        while arc.steps.taken < within {
            if self.checker.next_certainly_hits(&mut arc.steps) {
                arc.hit = Some(arc.steps.taken);
                return true;
            }
        }
        false
    }
}
