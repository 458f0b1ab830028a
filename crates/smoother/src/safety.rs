//! The safety check of a smoothed segment: where its curve is tighter than
//! the vehicle turns or comes nearer the obstacles than the given path.

use crate::curve::Sample;
use crate::gauge::ClearanceGauge;
use crate::segment::{Layout, Segment};
use kinopath_collision::{ArcMotion, CollisionChecker};
use kinopath_vehicle_model::Real;

/// The relative slack of the curvature check: the output's curvature stays
/// within `κ_max × (1 + CURVATURE_ROUNDING)` (or the input's own, if higher)
/// — 0.2 µ/m for the bus. A curvature measured from positions a tenth of a
/// metre apart carries their rounding, up to about 1e-8 of it (the more, the
/// farther the map's coordinates are from 0: UTM eastings and northings are
/// in the millions of metres), and the search's full-lock arcs, copied or
/// shaped, must not fail the check for that.
pub const CURVATURE_ROUNDING: Real = 1e-6;

/// A vertex interval where the smoothed path fails its check.
pub(crate) struct Failure {
    pub(crate) interval: usize,
    /// It collides (rather than only turning too tightly).
    pub(crate) collides: bool,
}

/// What the safety check uses.
pub(crate) struct Check<'a> {
    pub(crate) collision: &'a CollisionChecker<'a>,
    pub(crate) clearance: &'a ClearanceGauge<'a>,
    pub(crate) floor_m: Real,
}

/// What each vertex interval of the output may reach.
pub(crate) struct Limits {
    /// Largest curvature, 1/m.
    pub(crate) curvature: Vec<Real>,
    /// Least clearance, m.
    pub(crate) clearance: Vec<Real>,
}

impl Limits {
    /// Whether a sample turns tighter than its interval may (a NaN curvature does).
    pub(crate) fn too_tight(&self, a: &Sample) -> bool {
        a.kappa.is_nan() || a.kappa.abs() > self.curvature[a.interval]
    }
}

/// The clearance each vertex interval must keep: the floor, or the input's
/// own least clearance about that interval (`input`, per interval, at most
/// the floor) if lower, less a centimetre, so an output pose beside an input
/// pose is not failed by sampling alone. About interval `j` is from vertex
/// `j − 1` to vertex `j + 2`.
pub(crate) fn clearance_limits(input: &[Real]) -> Vec<Real> {
    let intervals = input.len();
    (0..intervals)
        .map(|j| {
            let about = &input[j.saturating_sub(1)..=(j + 1).min(intervals - 1)];
            about.iter().fold(Real::INFINITY, |a, &c| a.min(c)) - CLEARANCE_SLACK_M
        })
        .collect()
}

/// How much nearer than the input an output pose may come where the input
/// was under the floor, m.
pub(crate) const CLEARANCE_SLACK_M: Real = 0.01;

/// The vertex intervals where the motion between two output samples collides,
/// comes nearer to an obstacle than allowed, or turns tighter than allowed.
pub(crate) fn failing_intervals(
    samples: &[Sample],
    segment: &Segment,
    check: &Check<'_>,
    limit: &Limits,
) -> Vec<Failure> {
    let mut bad: Vec<Failure> = Vec::new();
    let motions = samples.windows(2).map(|w| {
        let step = w[0].pose.distance_to(&w[1].pose);
        ArcMotion { start: w[0].pose, kappa: w[0].kappa, distance_m: if segment.reverse { -step } else { step } }
    });
    let needs = samples.iter().map(|a| (a.pose, limit.clearance[a.interval]));
    // The two checks are independent: side by side on the pool's threads.
    let (free, clearance) =
        rayon::join(|| check.collision.motions_are_free(motions), || check.clearance.below_along(needs, true));
    for (k, w) in samples.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let tight = limit.too_tight(a) || limit.too_tight(b);
        let need = limit.clearance[a.interval];
        let collides = !(a.pose.is_finite() && free[k] && (need <= 0.0 || clearance[k] >= need));
        if tight || collides {
            match bad.last_mut() {
                Some(last) if last.interval == a.interval => last.collides |= collides,
                _ => bad.push(Failure { interval: a.interval, collides }),
            }
        }
    }
    bad
}

/// The input's least clearance over each vertex interval (its end poses
/// included) if below the floor, else the floor; nothing for a segment given
/// as it is. It runs inside a `OnceLock`'s initialisation on a pool thread,
/// so it must not use rayon: a thread waiting in a join could take up the
/// same segment's smoothing and wait on the same lock.
pub(crate) fn input_clearances(segment: &Segment, layout: &Layout, check: &Check<'_>) -> Vec<Real> {
    let Some(vertex_raw) = &layout.vertex_raw else { return Vec::new() };
    let ends = vertex_raw.windows(2);
    ends.map(|w| check.clearance.least_below(&segment.raw[w[0]..=w[1]], check.floor_m)).collect()
}
