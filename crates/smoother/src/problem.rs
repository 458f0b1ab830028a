//! What the smoother is given and what it returns.

use kinopath_grid::OccupancyGrid;
use kinopath_vehicle_model::{PathPose, Pose2, Real, VehicleParams};
use kinopath_voronoi_field::VoronoiField;
use std::time::Duration;

/// What the smoother works on.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The vehicle.
    pub vehicle: &'a VehicleParams,
    /// The occupancy grid the output is checked against.
    pub grid: &'a OccupancyGrid,
    /// The Voronoi field of that grid.
    pub field: &'a VoronoiField,
    /// The path, as the search gives it: poses with the direction driven on
    /// the way to each; cusps where that direction changes.
    pub path: &'a [PathPose],
}

/// One pose of the smoothed path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothedPose {
    /// The rear-axle pose.
    pub pose: Pose2,
    /// Whether the vehicle drives in reverse on the way to this pose (the
    /// first pose: as on the way to the second).
    pub reverse: bool,
    /// Signed curvature of the motion, 1/m: `dθ/dσ` with `σ` the signed
    /// distance driven, so positive means steering left in either direction.
    pub kappa: Real,
}

/// Length, curvature and clearance of a path.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PathMetrics {
    /// Length driven, m.
    pub length_m: Real,
    /// Largest |κ|, 1/m.
    pub max_curvature: Real,
    /// Least distance from the footprint's outline to an occupied cell centre
    /// over the path's poses, m (from the distance map, sampled along the
    /// outline every half cell; 0 where the outline reaches an occupied cell).
    pub min_clearance_m: Real,
}

/// Counts, objective values and times of one smoothing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SmoothStats {
    /// Segments between cusps.
    pub segments: usize,
    /// Optimised vertices (free, summed over segments).
    pub free_vertices: usize,
    /// Iterations, summed over segments.
    pub iterations: usize,
    /// The objective at the input vertices.
    pub objective_before: Real,
    /// The objective at the output vertices (after any fallback).
    pub objective_after: Real,
    /// Vertices the safety check moved back towards their input.
    pub pulled_back_vertices: usize,
    /// Segments returned as given.
    pub unchanged_segments: usize,
    /// The input path.
    pub before: PathMetrics,
    /// The output path.
    pub after: PathMetrics,
    /// Wall time of the smoothing: optimisation, curves and safety checks.
    pub time: Duration,
    /// Wall time of measuring `before` and `after` (their clearances), not
    /// included in `time`.
    pub metrics_time: Duration,
}

/// A smoothed path.
#[derive(Clone, Debug, PartialEq)]
pub struct Smoothed {
    /// Poses from start to goal.
    pub poses: Vec<SmoothedPose>,
    /// Indices of the poses where the direction of travel changes.
    pub cusps: Vec<usize>,
    /// Counts, objective values and times.
    pub stats: SmoothStats,
}
