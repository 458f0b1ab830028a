//! A path cut at its cusps into segments, each smoothed on its own, and what
//! a segment's smoothing reports.

use crate::curve;
use crate::curve::Sample;
use kinopath_vehicle_model::{PathPose, Pose2, Real, SteeringReversals, VehicleParams, cusps};

/// One direction-of-travel segment of the input.
pub(crate) struct Segment {
    pub(crate) raw: Vec<Pose2>,
    pub(crate) raw_kappa: Vec<Real>,
    /// The curvature the tracker is asked to steer along `raw`, as the
    /// velocity profile finds it ([`steering_curvatures`]): what the
    /// steering reversals of the segment as given are counted on.
    pub(crate) raw_steering: Vec<Real>,
    pub(crate) reverse: bool,
    /// The count of the wheels' reversals as the segment starts, as the
    /// tracker keeps it: from straight wheels at the path's start over the
    /// path before this segment as the search gave it (the segments are
    /// smoothed apart), with the way the wheels were last turning.
    pub(crate) entry: SteeringReversals,
}

impl Segment {
    /// Whether `samples` ask for more reversals of the steering, beyond the
    /// dead band `entry` counts with, than the segment as given. Both are
    /// counted on from where the count stands as the segment starts
    /// (`entry`): a smoothed start that curves the other way from where the
    /// wheels are, or were turning, makes them turn back once more.
    pub(crate) fn asks_more_reversals(&self, samples: &[Sample], vehicle: &VehicleParams) -> bool {
        let wheelbase = vehicle.wheelbase_m();
        let (mut smoothed, mut given) = (self.entry, self.entry);
        let poses: Vec<Pose2> = samples.iter().map(|a| a.pose).collect();
        smoothed.push_curvatures(steering_curvatures(&poses, self.reverse), wheelbase);
        given.push_curvatures(self.raw_steering.iter().copied(), wheelbase);
        smoothed.count() > given.count()
    }

    /// The segment as it was given, with the objective there and the counts.
    pub(crate) fn as_given(&self, before: Real, counts: Counts, input_least: Real) -> SegmentResult {
        let Counts { iterations, free, pulled_back } = counts;
        SegmentResult {
            samples: self
                .raw
                .iter()
                .zip(&self.raw_kappa)
                .enumerate()
                .map(|(k, (p, kappa))| Sample { pose: *p, kappa: *kappa, interval: k })
                .collect(),
            iterations,
            free,
            before,
            after: before,
            pulled_back,
            unchanged: true,
            input_least,
        }
    }
}

/// Iterations, free vertices and vertices pulled back of one segment.
#[derive(Clone, Copy)]
pub(crate) struct Counts {
    pub(crate) iterations: usize,
    pub(crate) free: usize,
    pub(crate) pulled_back: usize,
}

/// What smoothing one segment gave.
pub(crate) struct SegmentResult {
    pub(crate) samples: Vec<Sample>,
    pub(crate) iterations: usize,
    pub(crate) free: usize,
    pub(crate) before: Real,
    pub(crate) after: Real,
    pub(crate) pulled_back: usize,
    pub(crate) unchanged: bool,
    /// The input's least clearance if below the floor, else at least the floor.
    pub(crate) input_least: Real,
}

/// Splits a path at its cusps; the cusp pose ends one segment and starts the
/// next. Each segment's `entry` counts the steering reversals (beyond
/// `dead_band_rad`, of a vehicle of `wheelbase_m`) over the path before it.
pub(crate) fn split(path: &[PathPose], wheelbase_m: Real, dead_band_rad: Real) -> Vec<Segment> {
    let mut counter = SteeringReversals::new(0.0, dead_band_rad);
    match path {
        [] => return Vec::new(),
        [only] => {
            let (raw, raw_kappa, raw_steering) = (vec![only.pose], vec![0.0], vec![0.0]);
            return vec![Segment { raw, raw_kappa, raw_steering, reverse: only.reverse, entry: counter }];
        }
        _ => {}
    }
    let bounds: Vec<usize> = std::iter::once(0).chain(cusps(path)).chain(std::iter::once(path.len() - 1)).collect();
    bounds
        .windows(2)
        .map(|w| {
            let (lo, hi) = (w[0], w[1]);
            let reverse = path[(lo + 1).min(hi)].reverse;
            let raw: Vec<Pose2> = path[lo..=hi].iter().map(|p| p.pose).collect();
            let mut raw_kappa: Vec<Real> = raw.windows(2).map(|w| arc_curvature(&w[0], &w[1], reverse)).collect();
            raw_kappa.push(raw_kappa.last().copied().unwrap_or(0.0));
            let raw_steering: Vec<Real> = steering_curvatures(&raw, reverse).collect();
            let entry = counter;
            counter.push_curvatures(raw_steering.iter().copied(), wheelbase_m);
            Segment { raw, raw_kappa, raw_steering, reverse, entry }
        })
        .collect()
}

/// The curvature a tracker is asked to steer along a stretch of one gear:
/// the velocity profile's, from the poses' geometry
/// ([`kinopath_vehicle_model::stretch_curvatures`]), signed as the steering
/// (positive left in either gear). Steering reversals are counted on it for
/// the smoothed stretch and the given one alike, so that the smoothed path
/// asks the wheels for no more than the given one would as driven.
pub(crate) fn steering_curvatures(poses: &[Pose2], reverse: bool) -> impl Iterator<Item = Real> {
    let sign = if reverse { -1.0 } else { 1.0 };
    kinopath_vehicle_model::stretch_curvatures(poses).into_iter().map(move |k| sign * k)
}

/// The signed curvature of the arc that joins two poses (tangent at both).
pub(crate) fn arc_curvature(a: &Pose2, b: &Pose2, reverse: bool) -> Real {
    let arc = curve::Arc::new(a, b);
    if arc.chord == 0.0 {
        return 0.0;
    }
    let kappa = arc.turn / arc.length_m();
    if reverse { -kappa } else { kappa }
}

/// Where a segment's vertices are: its length, and the index into its raw
/// poses of each vertex, about `vertex_spacing_m` apart by length (`None`
/// for a segment of fewer than three poses or two intervals, given as it is).
pub(crate) struct Layout {
    pub(crate) length: Real,
    pub(crate) vertex_raw: Option<Vec<usize>>,
}

impl Layout {
    pub(crate) fn of(segment: &Segment, vertex_spacing_m: Real) -> Self {
        let (raw, m) = (&segment.raw, segment.raw.len());
        let length: Real = raw.windows(2).map(|w| w[0].distance_to(&w[1])).sum();
        let intervals = ((length / vertex_spacing_m).round() as usize).clamp(1, m.saturating_sub(1).max(1));
        let vertex_raw = (m >= 3 && intervals >= 2)
            .then(|| (0..=intervals).map(|i| (i * (m - 1) + intervals / 2) / intervals).collect());
        Self { length, vertex_raw }
    }
}
