//! Smoothing of Hybrid A* paths (Dolgov et al. 2008, eq. 2; Sinodkin et al.
//! 2021, eq. 4).
//!
//! A Hybrid A* path is a chain of short arcs with curvature jumps wherever the
//! search changed its steering. [`smooth`] moves the path's vertices to lower
//! a four-term objective — the Voronoi field, an obstacle term within
//! `d_max` of the body, a curvature term above the vehicle's `κ_max` and a smoothness
//! term — with the start, the goal and every cusp fixed, position and heading
//! (see [`objective`](crate#the-objective)). Then it checks the result with the
//! search's own exact footprint test and gives the input back wherever the
//! smoothed path would collide or turn tighter than the vehicle can.
//!
//! # The method
//!
//! 1. The path is split at its cusps into segments of one direction of
//!    travel; each is smoothed on its own, between its fixed end poses.
//! 2. Vertices are chosen from the input poses about
//!    [`SmootherConfig::vertex_spacing_m`] apart.
//! 3. The objective is minimised over the free vertices by
//!    [`Method::GradientDescent`] (the paper's method, with a backtracking line
//!    search) or [`Method::LevenbergMarquardt`] (Gauss–Newton on the squared
//!    terms, whose normal equations are banded and factorised by faer's sparse
//!    Cholesky; the Voronoi term enters as the square of `√(ρ_V + ε)`). Every
//!    accepted step
//!    lowers the objective.
//! 4. A C² cubic spline through the vertices, clamped to the fixed headings
//!    (its end pieces quintic, so it meets a fixed pose no tighter than
//!    `curvature_margin × κ_max` where the cubic would have overshot), is
//!    resampled at [`SmootherConfig::output_spacing_m`] with heading and
//!    signed curvature.
//! 5. Safety: the motion between every two output poses is checked with
//!    [`CollisionChecker::arc_is_free`] — the check the search uses — and its
//!    curvature against `κ_max` (or the input's own curvature there, if that
//!    was already higher). The vertices about each failing stretch are
//!    pinned back to their input poses (the input's own poses are used
//!    between two pinned neighbours, and the spline is clamped to the input's
//!    heading at each pinned vertex), the rest is optimised again around
//!    them, and the segment is checked again; a segment that still fails
//!    after a few rounds, or whose objective came out higher, is returned as
//!    it was given.
//! 6. Shape: a spline through optimised vertices rings between them and next
//!    to fixed headings, and every ring is a reversal of the steering wheel.
//!    The curve's curvature is made monotone between the turning points its
//!    shape needs — those of the taut string within
//!    [`SmootherConfig::heading_tube_rad`] of its heading — by pooling
//!    adjacent violators on each stretch between them, which keeps the
//!    heading at the ends of every pooled run, and the positions are rebuilt
//!    from it arc by arc and closed on the last pose. The result is checked
//!    as in step 5, and what is given is always a curve that passed it. In
//!    the first round, unless the spline already turns too tightly, the
//!    shaped curve is checked before the spline itself, and where it passes
//!    it is taken (one check serves, and the rounds of
//!    step 5 are not needed even if the spline would have failed); later,
//!    once a spline passes, stretches about each failure of its shaped
//!    version keep the spline's curvature (their positions still follow the
//!    headings before them, by millimetres), a few rounds, then narrower
//!    tubes, and where none passes the spline is given. Out of time, nothing
//!    is shaped. Over parking, `random-100` and the 20 TPCAP cases the
//!    shaped paths asked for 144 steering reversals, the search's own 150,
//!    against 210 unshaped; but some segments still asked for more than the
//!    search's. A segment whose result asks for more reversals of the
//!    steering than the segment as given (see
//!    [`SmootherConfig::steering_dead_band_rad`]) is now returned as given:
//!    smoothing never adds work for the steering wheel, which the tracker
//!    would pay for in direction corrections.
//!
//! # The objective
//!
//! For a segment with vertices `Pᵢ` at spacing `h`:
//!
//! ```text
//! J = w_ρ·h·Σ ρ_V(Pᵢ) + w_o·h·Σ Σₖ (d_max − d_O(Pᵢ + aₖĥᵢ))₊² + w_κ·h·Σ (κᵢ − κ_t)₊² + w_s·h·Σ |Pᵢ₊₁ − 2Pᵢ + Pᵢ₋₁|²/h⁴
//! ```
//!
//! the paper's equation (4) with each sum scaled by the spacing, so that the
//! terms approximate integrals along the path (`∫ρ ds`, `∫(d_max − d_O)₊² ds`,
//! `∫(κ − κ_t)₊² ds`, `∫|r''|² ds`) and the weights keep their meaning at any
//! spacing. `κ_t` is [`SmootherConfig::curvature_margin`] × `κ_max`, a little
//! under the vehicle's limit, so the penalty (which only pushes back once
//! crossed) leaves the spline inside the limit. The obstacle term is taken at
//! points `Pᵢ + aₖĥᵢ` along the body's axis, bumper to bumper and at most half
//! the width apart (`ĥᵢ` the heading along the chord `Pᵢ₊₁ − Pᵢ₋₁`), not at
//! the rear axle alone as in the paper, so the whole body keeps its distance. At the fixed ends the turn against the fixed
//! heading counts twice: a circle leaves its tangent at half the angle it turns.

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]
// Loops over the two coordinates of a point index several arrays at once.
#![allow(clippy::needless_range_loop)]

mod banded;
mod curve;
mod objective;
mod shape;
mod solve;

use crate::curve::{Sample, SegmentCurve};
use crate::objective::{Body, Objective, P, Terms};
use kinopath_grid::OccupancyGrid;
use kinopath_hybrid_astar::collision::{ArcMotion, CollisionChecker};
use kinopath_hybrid_astar::{PathPose, cusps};
use kinopath_vehicle_model::{DiscCover, Footprint, Point2, Pose2, Real, SteeringReversals, VehicleParams};
use kinopath_voronoi_field::VoronoiField;
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Which minimiser the smoother runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Gradient descent with a backtracking line search, as in the paper.
    GradientDescent,
    /// Levenberg–Marquardt over banded normal equations (faer sparse Cholesky).
    LevenbergMarquardt,
}

/// Settings of the smoother. Weights are per metre of path (see the crate
/// documentation for the objective they weigh).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct SmootherConfig {
    /// The minimiser.
    pub method: Method,
    /// Iteration cap per segment and round; `None` means 5000 for gradient
    /// descent and 500 for Levenberg–Marquardt.
    pub max_iterations: Option<usize>,
    /// Stop when an accepted Levenberg–Marquardt step, or the last 50
    /// gradient-descent iterations, improve the objective by less than this
    /// fraction of it; `None` means 1e-3 for Levenberg–Marquardt (whose last
    /// steps, across the field's kinks, gain little) and 1e-4 for gradient descent.
    pub tolerance: Option<Real>,
    /// Spacing of the optimised vertices along the input, m. A metre keeps
    /// about ten vertices per quarter turn at the bus's 5.3 m radius
    /// (≥ 0.1 mm).
    pub vertex_spacing_m: Real,
    /// Spacing of the output poses, m (≥ 0.1 mm).
    pub output_spacing_m: Real,
    /// Shape-preserving curvature: the smoothed curve's curvature is made
    /// monotone between the turning points of the taut string within this
    /// of its heading (rad), where that passes the safety check, so that the
    /// steering turns back only where the path's shape needs it (see the
    /// crate documentation, step 6); 0 turns it off. Over parking,
    /// `random-100` and the 20 TPCAP cases, 0.02 took the steering
    /// reversals the smoothed paths ask for from 210 to 144 (the search's
    /// own paths: 150), before [`Self::steering_dead_band_rad`] gave back
    /// the segments that still asked for more.
    pub heading_tube_rad: Real,
    /// A smoothed segment may ask for no more reversals of the steering (of
    /// `atan(L·κ)`, κ the velocity profile's curvature of the poses, each a
    /// turn back by more than this, rad) than the
    /// segment as given, both counted on, as the tracker counts, from the
    /// count over the given path before the segment (from straight wheels
    /// at its start); one that asks for more is given back as it was, so
    /// smoothing never adds work for the steering wheel.
    /// The tracker's default correction dead band; `None` turns the rule off.
    pub steering_dead_band_rad: Option<Real>,
    /// `w_ρ`: weight of the Voronoi field term, 1/m.
    pub voronoi_weight: Real,
    /// `w_o`: weight of the obstacle term, 1/m³.
    pub obstacle_weight: Real,
    /// `w_κ`: weight of the curvature term, m.
    pub curvature_weight: Real,
    /// `w_s`: weight of the smoothness term, m.
    pub smoothness_weight: Real,
    /// `d_max`: obstacles nearer than this to any of the points along the
    /// body's axis (bumper to bumper, at most half the width apart) push the
    /// path away, m; `None` means the farthest any point of the body is from
    /// its nearest axis point (about 0.56 × the width) plus
    /// `clearance_floor_m`, so that at a vertex where the term is content
    /// the whole outline, corners too, keeps the floor the safety check asks
    /// for (the bus: 1.65 m). Half the width plus 0.5 m, as before, left the corners
    /// 0.38 m: the check then pinned 27 of `parking`'s vertices back to the
    /// search's path instead of 10, its drive took 36.0 s with 9
    /// corrections instead of 26.1 s with 5, and over parking, `random-100`
    /// and the 20 TPCAP cases 55 segments came back unsmoothed instead of 51.
    pub obstacle_distance_m: Option<Real>,
    /// The curvature term acts above this fraction of `κ_max`, in (0, 1]; the
    /// spline meets a pinned vertex or an end no tighter than it either.
    /// The term sees the turn at the vertices, a metre apart, and the spline
    /// between them runs up to about a fifth tighter where the path turns
    /// hard; 0.8 keeps it under `κ_max` there, so the safety check pins fewer
    /// vertices back (over `random-100` seeds 1–20: 107 against 299 at 0.9,
    /// and 190 against 328 ms of smoothing in all).
    pub curvature_margin: Real,
    /// The safety check also holds the body this far from obstacles, m, or,
    /// where the input came nearer, within 1 cm of the input's own clearance:
    /// smoothing does not bring the path closer to an obstacle than this or
    /// than the input was.
    pub clearance_floor_m: Real,
    /// Wall-clock budget, s; `None` means none. When it runs out the
    /// minimisers stop where they are and the safety check still runs, so the
    /// result is checked like any other, only less smooth (the check, linear
    /// in the path's length, is not interrupted).
    pub time_budget_s: Option<Real>,
    /// Most output poses (`output_spacing_m` apart), and smoothing vertices
    /// (`vertex_spacing_m` apart); more is refused with
    /// [`SmoothError::TooManyPoses`] (before the work when the input is over
    /// the limit by a tenth, else once the output is sampled). At most
    /// [`Self::MAX_POSES`].
    pub max_poses: usize,
}

impl Default for SmootherConfig {
    fn default() -> Self {
        Self {
            method: Method::LevenbergMarquardt,
            max_iterations: None,
            tolerance: None,
            vertex_spacing_m: 1.0,
            output_spacing_m: 0.1,
            heading_tube_rad: 0.02,
            steering_dead_band_rad: Some(0.01),
            voronoi_weight: 1.0,
            obstacle_weight: 2.0,
            curvature_weight: 100.0,
            smoothness_weight: 2.0,
            obstacle_distance_m: None,
            curvature_margin: 0.8,
            clearance_floor_m: 0.5,
            time_budget_s: None,
            max_poses: 100_000,
        }
    }
}

impl SmootherConfig {
    /// The most `max_poses` may be: ten million poses, a third of a gigabyte.
    pub const MAX_POSES: usize = 10_000_000;

    /// The iteration cap for the configured method.
    #[must_use]
    pub fn iteration_cap(&self) -> usize {
        self.max_iterations.unwrap_or(match self.method {
            Method::GradientDescent => 5000,
            Method::LevenbergMarquardt => 500,
        })
    }

    /// The stopping tolerance for the configured method.
    #[must_use]
    pub fn stopping_tolerance(&self) -> Real {
        self.tolerance.unwrap_or(match self.method {
            Method::GradientDescent => 1e-4,
            Method::LevenbergMarquardt => 1e-3,
        })
    }

    /// Checks every value; the error names the first bad field.
    pub fn validate(&self) -> Result<(), SmoothError> {
        let bad = |field: &'static str, value: Real, requirement: &'static str| {
            Err(SmoothError::InvalidConfig { field, value, requirement })
        };
        for (field, value) in [("vertex_spacing_m", self.vertex_spacing_m), ("output_spacing_m", self.output_spacing_m)]
        {
            if !(value.is_finite() && value >= 1e-4) {
                return bad(field, value, "a finite length of 0.0001 m or more");
            }
        }
        for (field, value) in [
            ("tolerance", self.stopping_tolerance()),
            ("clearance_floor_m", self.clearance_floor_m),
            ("heading_tube_rad", self.heading_tube_rad),
            ("voronoi_weight", self.voronoi_weight),
            ("obstacle_weight", self.obstacle_weight),
            ("curvature_weight", self.curvature_weight),
            ("smoothness_weight", self.smoothness_weight),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(field, value, "a finite number, 0 or more");
            }
        }
        if let Some(d) = self.obstacle_distance_m
            && !(d.is_finite() && d >= 0.0)
        {
            return bad("obstacle_distance_m", d, "a finite distance, 0 or more");
        }
        if let Some(band) = self.steering_dead_band_rad
            && !(band.is_finite() && band >= 0.0)
        {
            return bad("steering_dead_band_rad", band, "a finite angle, 0 or more");
        }
        if !(self.curvature_margin > 0.0 && self.curvature_margin <= 1.0) {
            return bad("curvature_margin", self.curvature_margin, "a fraction in (0, 1]");
        }
        if let Some(t) = self.time_budget_s
            && !(t.is_finite() && t >= 0.0)
        {
            return bad("time_budget_s", t, "a finite time, 0 or more");
        }
        if !(2..=Self::MAX_POSES).contains(&self.max_poses) {
            return bad("max_poses", self.max_poses as Real, "in 2..=10000000");
        }
        Ok(())
    }
}

/// Why the smoother refused its input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SmoothError {
    /// A configuration value out of range.
    #[error("smoother config `{field}` = {value:?} is invalid: {requirement}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// Its value.
        value: Real,
        /// What it must be.
        requirement: &'static str,
    },
    /// A pose of the input path is not finite.
    #[error("path pose {index} is not finite: ({x}, {y}, {theta})")]
    NonFinitePose {
        /// Index into the path.
        index: usize,
        /// Its x, m.
        x: Real,
        /// Its y, m.
        y: Real,
        /// Its heading, rad.
        theta: Real,
    },
    /// The problem's Voronoi field was not built from its grid as the grid
    /// is now (`VoronoiField::is_of`): the smoothing would be pulled by
    /// obstacles that are not there, and pushed through ones that are.
    #[error("the Voronoi field was not built from this grid as it is now; rebuild it")]
    FieldOfAnotherGrid,
    /// The output would have more poses than `max_poses`.
    #[error("the smoothed path would have about {poses} poses, more than max_poses = {limit}")]
    TooManyPoses {
        /// Poses the output would have (its length over the spacing).
        poses: usize,
        /// The limit.
        limit: usize,
    },
}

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

/// Rounds of pinning failing stretches back to the input and re-optimising.
const MAX_PIN_ROUNDS: usize = 8;
/// Times the curvature weight may be raised, by [`STIFFENING`] each, for a
/// segment that turns too tightly but collides nowhere.
const MAX_STIFFENINGS: usize = 3;
/// The factor on the curvature weight per stiffening.
const STIFFENING: Real = 10.0;

/// Vertices either side of a failing interval that are pinned with it.
const PIN_REACH: usize = 1;

/// One direction-of-travel segment of the input.
struct Segment {
    raw: Vec<Pose2>,
    raw_kappa: Vec<Real>,
    /// The curvature the tracker is asked to steer along `raw`, as the
    /// velocity profile finds it ([`steering_curvatures`]): what the
    /// steering reversals of the segment as given are counted on.
    raw_steering: Vec<Real>,
    reverse: bool,
    /// The count of the wheels' reversals as the segment starts, as the
    /// tracker keeps it: from straight wheels at the path's start over the
    /// path before this segment as the search gave it (the segments are
    /// smoothed apart), with the way the wheels were last turning.
    entry: SteeringReversals,
}

impl Segment {
    /// Whether `samples` ask for more reversals of the steering, beyond the
    /// dead band `entry` counts with, than the segment as given. Both are
    /// counted on from where the count stands as the segment starts
    /// (`entry`): a smoothed start that curves the other way from where the
    /// wheels are, or were turning, makes them turn back once more.
    fn asks_more_reversals(&self, samples: &[Sample], vehicle: &VehicleParams) -> bool {
        let wheelbase = vehicle.wheelbase_m();
        let (mut smoothed, mut given) = (self.entry, self.entry);
        let poses: Vec<Pose2> = samples.iter().map(|a| a.pose).collect();
        smoothed.push_curvatures(steering_curvatures(&poses, self.reverse), wheelbase);
        given.push_curvatures(self.raw_steering.iter().copied(), wheelbase);
        smoothed.count() > given.count()
    }

    /// The segment as it was given, with the objective there and the counts.
    fn as_given(&self, before: Real, counts: Counts, input_least: Real) -> SegmentResult {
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
struct Counts {
    iterations: usize,
    free: usize,
    pulled_back: usize,
}

/// What smoothing one segment gave.
struct SegmentResult {
    samples: Vec<Sample>,
    iterations: usize,
    free: usize,
    before: Real,
    after: Real,
    pulled_back: usize,
    unchanged: bool,
    /// The input's least clearance if below the floor, else at least the floor.
    input_least: Real,
}

/// Smooths `problem.path`. The output starts and ends at the input's first
/// and last poses exactly, keeps every cusp pose, and is collision-free by
/// the search's check wherever it differs from the input.
pub fn smooth(problem: &Problem<'_>, config: &SmootherConfig) -> Result<Smoothed, SmoothError> {
    let started = Instant::now();
    config.validate()?;
    if !problem.field.is_of(problem.grid) {
        return Err(SmoothError::FieldOfAnotherGrid);
    }
    for (index, p) in problem.path.iter().enumerate() {
        if !p.pose.is_finite() {
            let q = p.pose;
            return Err(SmoothError::NonFinitePose { index, x: q.x(), y: q.y(), theta: q.theta() });
        }
    }
    // The output has about the input's length over the spacing, plus one.
    // Smoothing may shorten a wiggly input or lengthen it a little, so this
    // only refuses, before the work, an input clearly too long (over the
    // limit by a tenth); the output itself is counted below.
    let length: Real = problem.path.windows(2).map(|w| w[0].pose.distance_to(&w[1].pose)).sum();
    // The vertices the smoothing works on are counted alike, at their own spacing.
    let finest = config.output_spacing_m.min(config.vertex_spacing_m);
    let estimate = (length / finest - 1e-9).ceil().max(0.0) + 1.0;
    let too_many = |poses: Real| SmoothError::TooManyPoses { poses: poses as usize, limit: config.max_poses };
    if estimate > 1.1 * config.max_poses as Real {
        return Err(too_many(estimate));
    }
    let deadline = config.time_budget_s.and_then(|t| started.checked_add(Duration::try_from_secs_f64(t).ok()?));
    let checker = CollisionChecker::new(problem.vehicle, problem.grid, problem.field);
    let footprint = Footprint::of(problem.vehicle);
    let body_offsets = axis_points(&footprint);
    let d_max =
        config.obstacle_distance_m.unwrap_or_else(|| body_reach(&footprint, &body_offsets) + config.clearance_floor_m);
    let gauge = ClearanceGauge::new(&footprint, problem.field);
    let band = config.steering_dead_band_rad.unwrap_or(0.0);
    let segments = split(problem.path, problem.vehicle.wheelbase_m(), band);
    let check = Check { collision: &checker, clearance: &gauge, floor_m: config.clearance_floor_m };
    let mut input_samples: Vec<(Pose2, Real)> = Vec::with_capacity(problem.path.len());
    for (i, segment) in segments.iter().enumerate() {
        let skip = usize::from(i > 0);
        input_samples.extend(segment.raw.iter().zip(&segment.raw_kappa).skip(skip).map(|(p, k)| (*p, *k)));
    }
    // Segments are independent (their ends are fixed): they are smoothed on
    // the current rayon pool's threads, longest first, and joined in order,
    // so the result does not depend on the number of threads. A segment's
    // check first needs the input's clearances after its first minimisation:
    // they are offered to the pool first, longest first, so that a thread
    // that is free measures them while the segments are minimised.
    let layouts: Vec<Layout> = segments.iter().map(|s| Layout::of(s, config.vertex_spacing_m)).collect();
    let measured: Vec<OnceLock<Vec<Real>>> = segments.iter().map(|_| OnceLock::new()).collect();
    let mut order: Vec<usize> = (0..segments.len()).collect();
    order.sort_by(|&a, &b| layouts[b].length.total_cmp(&layouts[a].length));
    let input = |i: usize| &measured[i];
    let results: Vec<SegmentResult> = rayon::scope(|scope| {
        for &i in &order {
            if layouts[i].vertex_raw.is_some() {
                let (segment, layout, check) = (&segments[i], &layouts[i], &check);
                scope.spawn(move |_| {
                    input(i).get_or_init(|| input_clearances(segment, layout, check));
                });
            }
        }
        let mut done: Vec<(usize, SegmentResult)> = order
            .par_iter()
            .map(|&i| {
                let job = SegmentJob { segment: &segments[i], layout: &layouts[i], measured: input(i) };
                (i, smooth_segment(job, problem, &check, config, (d_max, deadline), &body_offsets))
            })
            .collect();
        done.sort_by_key(|&(i, _)| i);
        done.into_iter().map(|(_, r)| r).collect()
    });
    let results = match config.steering_dead_band_rad {
        Some(band) => no_more_reversals(&segments, results, problem.vehicle.wheelbase_m(), band),
        None => results,
    };
    // The input's clearances are known wherever they are below the floor.
    let input_least = results.iter().fold(Real::INFINITY, |a, r| a.min(r.input_least));
    let mut stats = SmoothStats { segments: segments.len(), ..SmoothStats::default() };
    let mut poses: Vec<SmoothedPose> = Vec::with_capacity(problem.path.len());
    let mut cusps = Vec::new();
    for (i, (segment, result)) in segments.iter().zip(results).enumerate() {
        stats.iterations += result.iterations;
        stats.free_vertices += result.free;
        stats.objective_before += result.before;
        stats.objective_after += result.after;
        stats.pulled_back_vertices += result.pulled_back;
        stats.unchanged_segments += usize::from(result.unchanged);
        if i > 0 {
            cusps.push(poses.len() - 1);
        }
        let skip = usize::from(i > 0);
        poses.extend(result.samples.iter().skip(skip).map(|s| SmoothedPose {
            pose: s.pose,
            reverse: segment.reverse,
            kappa: s.kappa,
        }));
    }
    if poses.len() > config.max_poses {
        return Err(too_many(poses.len() as Real));
    }
    if let (Some(first), Some(given)) = (poses.first_mut(), problem.path.first()) {
        first.reverse = given.reverse;
    }
    stats.time = started.elapsed();
    let measuring = Instant::now();
    let output: Vec<(Pose2, Real)> = poses.iter().map(|p| (p.pose, p.kappa)).collect();
    (stats.before, stats.after) = rayon::join(
        || metrics(&input_samples, &gauge, (input_least < config.clearance_floor_m).then_some(input_least)),
        || metrics(&output, &gauge, None),
    );
    stats.metrics_time = measuring.elapsed();
    Ok(Smoothed { poses, cusps, stats })
}

/// Where the obstacle term looks, along the body's axis from the rear axle, m:
/// bumper to bumper, at most half the width apart, so every point of the body
/// is within [`body_reach`] (at most `√(1 + ¼)·w/2 ≈ 1.12·w/2`) of one of them.
fn axis_points(footprint: &Footprint) -> Vec<Real> {
    let half_width = 0.5 * footprint.width_m();
    let gaps = (footprint.length_m() / half_width).ceil().max(1.0) as usize;
    let step = footprint.length_m() / gaps as Real;
    (0..=gaps).map(|i| -footprint.rear_m() + i as Real * step).collect()
}

/// The farthest any point of the body is from its nearest axis point: half the
/// width across, half the points' spacing along. With `d_max` this plus the
/// clearance floor, a path the obstacle term is content with keeps its whole
/// outline, corners too, as far from obstacles as the safety check asks.
fn body_reach(footprint: &Footprint, axis: &[Real]) -> Real {
    let step = if axis.len() > 1 { axis[1] - axis[0] } else { 0.0 };
    (0.5 * footprint.width_m()).hypot(0.5 * step)
}

/// The segments' results, smoothed ones given back as they were until,
/// counted over the whole path as driven (from straight wheels at the
/// start), the path up to the end of each segment asks for no more steering
/// reversals than the given path up to there: first the segment itself, then
/// the smoothed ones before it, latest first. Each segment is first held to
/// no more than the given one from where the given path stands as it starts
/// ([`Segment::asks_more_reversals`]); a smoothed segment may still end with
/// its wheels turning another way than the given one's, which the next
/// segment then pays for.
fn no_more_reversals(
    segments: &[Segment],
    results: Vec<SegmentResult>,
    wheelbase_m: Real,
    band: Real,
) -> Vec<SegmentResult> {
    let smoothed: Vec<Vec<Real>> = segments
        .iter()
        .zip(&results)
        .map(|(s, r)| {
            let poses: Vec<Pose2> = r.samples.iter().map(|a| a.pose).collect();
            steering_curvatures(&poses, s.reverse).collect()
        })
        .collect();
    let mut kept: Vec<bool> = results.iter().map(|r| !r.unchanged).collect();
    // The reversals over segments `..=j`, each as kept or as given.
    let driven = |kept: &[bool], j: usize| {
        let mut counter = SteeringReversals::new(0.0, band);
        for (i, segment) in segments.iter().enumerate().take(j + 1) {
            let kappas = if kept[i] { &smoothed[i] } else { &segment.raw_steering };
            counter.push_curvatures(kappas.iter().copied(), wheelbase_m);
        }
        counter.count()
    };
    let mut given = SteeringReversals::new(0.0, band);
    for (j, segment) in segments.iter().enumerate() {
        given.push_curvatures(segment.raw_steering.iter().copied(), wheelbase_m);
        let mut back = (0..=j).rev();
        while driven(&kept, j) > given.count() {
            // All given back, the count is the given one's: this ends.
            let Some(i) = back.find(|&i| kept[i]) else { break };
            kept[i] = false;
        }
    }
    segments
        .iter()
        .zip(results)
        .zip(kept)
        .map(|((segment, result), kept)| {
            if kept || result.unchanged {
                return result;
            }
            let counts = Counts { iterations: result.iterations, free: result.free, pulled_back: result.pulled_back };
            segment.as_given(result.before, counts, result.input_least)
        })
        .collect()
}

/// Splits a path at its cusps; the cusp pose ends one segment and starts the
/// next. Each segment's `entry` counts the steering reversals (beyond
/// `dead_band_rad`, of a vehicle of `wheelbase_m`) over the path before it.
fn split(path: &[PathPose], wheelbase_m: Real, dead_band_rad: Real) -> Vec<Segment> {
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
fn steering_curvatures(poses: &[Pose2], reverse: bool) -> impl Iterator<Item = Real> {
    let sign = if reverse { -1.0 } else { 1.0 };
    kinopath_vehicle_model::stretch_curvatures(poses).into_iter().map(move |k| sign * k)
}

/// The signed curvature of the arc that joins two poses (tangent at both).
fn arc_curvature(a: &Pose2, b: &Pose2, reverse: bool) -> Real {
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
struct Layout {
    length: Real,
    vertex_raw: Option<Vec<usize>>,
}

impl Layout {
    fn of(segment: &Segment, vertex_spacing_m: Real) -> Self {
        let (raw, m) = (&segment.raw, segment.raw.len());
        let length: Real = raw.windows(2).map(|w| w[0].distance_to(&w[1])).sum();
        let intervals = ((length / vertex_spacing_m).round() as usize).clamp(1, m.saturating_sub(1).max(1));
        let vertex_raw = (m >= 3 && intervals >= 2)
            .then(|| (0..=intervals).map(|i| (i * (m - 1) + intervals / 2) / intervals).collect());
        Self { length, vertex_raw }
    }
}

/// The input's least clearance over each vertex interval (its end poses
/// included) if below the floor, else the floor; nothing for a segment given
/// as it is. It runs inside a `OnceLock`'s initialisation on a pool thread,
/// so it must not use rayon: a thread waiting in a join could take up the
/// same segment's smoothing and wait on the same lock.
fn input_clearances(segment: &Segment, layout: &Layout, check: &Check<'_>) -> Vec<Real> {
    let Some(vertex_raw) = &layout.vertex_raw else { return Vec::new() };
    let ends = vertex_raw.windows(2);
    ends.map(|w| check.clearance.least_below(&segment.raw[w[0]..=w[1]], check.floor_m)).collect()
}

/// A segment to smooth, where its vertices are, and where its input's
/// clearances go once measured ([`input_clearances`]).
#[derive(Clone, Copy)]
struct SegmentJob<'a> {
    segment: &'a Segment,
    layout: &'a Layout,
    measured: &'a OnceLock<Vec<Real>>,
}

/// Smooths one segment and checks it; the input back on failure.
fn smooth_segment(
    job: SegmentJob<'_>,
    problem: &Problem<'_>,
    check: &Check<'_>,
    config: &SmootherConfig,
    (d_max, deadline): (Real, Option<Instant>),
    body_offsets: &[Real],
) -> SegmentResult {
    let SegmentJob { segment, layout, measured } = job;
    let raw = &segment.raw;
    let length = layout.length;
    let least = |clearance: &[Real]| clearance.iter().fold(Real::INFINITY, |a, &c| a.min(c));
    let unchanged = |before, iterations, free, pulled_back, input_least| {
        let counts = Counts { iterations, free, pulled_back };
        segment.as_given(before, counts, input_least)
    };
    let Some(vertex_raw) = &layout.vertex_raw else {
        return unchanged(0.0, 0, 0, 0, check.clearance.least_below(raw, check.floor_m));
    };
    let intervals = vertex_raw.len() - 1;
    let input: Vec<P> = vertex_raw.iter().map(|&k| [raw[k].x(), raw[k].y()]).collect();
    let h = length / intervals as Real;
    // The curvature the objective aims under, and the curve's cap at pinned vertices.
    let kappa_cap = config.curvature_margin * problem.vehicle.kappa_max();
    let (raw_kappa, reverse) = (&segment.raw_kappa, segment.reverse);
    let curve = SegmentCurve { raw, raw_kappa, vertex_raw, reverse, kappa_cap };
    let mut pts = with_ghosts(&curve, &input, h);
    let w = [config.voronoi_weight, config.obstacle_weight, config.curvature_weight, config.smoothness_weight];
    let terms = Terms::new(w, h, d_max, kappa_cap);
    // Per point of `pts` (ghost, vertices, ghost): pinned, and the direction of travel there.
    let mut pinned = vec![false; intervals + 3];
    for p in [0, 1, intervals + 1, intervals + 2] {
        pinned[p] = true;
    }
    let tangents: Vec<P> =
        (0..intervals + 3).map(|p| curve.travel(vertex_raw[p.saturating_sub(1).min(intervals)])).collect();
    let body = Body { offsets_m: body_offsets, reverse: segment.reverse };
    let before = Objective { field: problem.field, terms, pinned: &pinned, tangents: &tangents, body }.value(&pts);
    let stopping =
        solve::Stopping { max_iterations: config.iteration_cap(), tolerance: config.stopping_tolerance(), deadline };
    let free = intervals - 1;
    let minimise = |solving: Terms, pinned: &[bool], pts: &mut Vec<P>| {
        let objective = Objective { field: problem.field, terms: solving, pinned, tangents: &tangents, body };
        match config.method {
            Method::GradientDescent => solve::gradient_descent(&objective, pts, stopping),
            // Not positive definite cannot happen (JᵀJ plus the pinned
            // identity rows, with fixed ends); should faer fail to set up,
            // the vertices stay where they are and the checks decide.
            Method::LevenbergMarquardt => {
                solve::levenberg_marquardt(&objective, pts, stopping).map_or(0, |done| done.iterations)
            }
        }
    };
    let mut iterations = minimise(terms, &pinned, &mut pts);
    // Measured by a free thread meanwhile, or now.
    let input_clearance = measured.get_or_init(|| input_clearances(segment, layout, check));
    let input_least = least(input_clearance);
    let limit = Limits {
        curvature: curvature_limits(segment, vertex_raw, problem.vehicle.kappa_max()),
        clearance: clearance_limits(input_clearance),
    };
    // The terms the solver minimises: the configured ones, with the curvature
    // weight raised when the result turns too tightly (judged always by `terms`).
    let (mut solving, mut stiffenings) = (terms, 0);
    // Where the unstiffened path was too tight, kept while stiffening is tried.
    let mut tight: Vec<Failure> = Vec::new();
    for round in 0..=MAX_PIN_ROUNDS + MAX_STIFFENINGS {
        if round > 0 {
            iterations += minimise(solving, &pinned, &mut pts);
        }
        let vertices = &pts[1..=intervals + 1];
        let samples = curve
            .dense(vertices, &pinned[1..=intervals + 1], 0.5 * config.output_spacing_m)
            .map(|dense| curve::resample(&dense, config.output_spacing_m));
        // Out of time, the curve is checked but not shaped.
        let tube = if stopping.out_of_time() { 0.0 } else { config.heading_tube_rad };
        let bad = match checked_curve(samples, round == 0, segment, check, &limit, tube) {
            Ok(samples) => {
                let after =
                    Objective { field: problem.field, terms, pinned: &pinned, tangents: &tangents, body }.value(&pts);
                let pulled_back = pinned[2..=intervals].iter().filter(|&&p| p).count();
                let more_reversals =
                    config.steering_dead_band_rad.is_some() && segment.asks_more_reversals(&samples, problem.vehicle);
                if after > before || more_reversals {
                    return unchanged(before, iterations, free, pulled_back, input_least);
                }
                let unchanged = false;
                return SegmentResult { samples, iterations, free, before, after, pulled_back, unchanged, input_least };
            }
            Err(bad) => bad,
        };
        // Out of time: no more rounds (each would only repeat the check).
        if stopping.out_of_time() {
            break;
        }
        let collides = bad.iter().any(|f| f.collides);
        // Only too tight, nowhere colliding: stiffen the curvature term and
        // try again, before giving any vertex up.
        if stiffenings < MAX_STIFFENINGS && !collides {
            if stiffenings == 0 {
                tight = bad;
            }
            stiffenings += 1;
            solving.curvature *= STIFFENING.sqrt();
            continue;
        }
        // A stiffer path swings wider; where that made it collide, undo the
        // stiffening and give up only the vertices that were too tight.
        if stiffenings > 0 && collides && !tight.is_empty() {
            solving = terms;
            stiffenings = MAX_STIFFENINGS;
            if pin_about(&std::mem::take(&mut tight), &mut pinned, &mut pts, &input) {
                continue;
            }
        }
        if !pin_about(&bad, &mut pinned, &mut pts, &input) {
            break;
        }
    }
    unchanged(before, iterations, free, free, input_least)
}

/// The curve to give, shaped where that passes the check ([`Shaper`]), else
/// as sampled where that passes; or the intervals where the sampled curve
/// fails (all of them when it could not be sampled). With `shape_first`, the
/// shaped curve is checked before the sampled one, so that where it passes
/// one check serves, unless the sampled curve already turns too tightly
/// (over `parking`, `random-100` and the 20 TPCAP cases this skips only
/// attempts that fail).
fn checked_curve(
    samples: Option<Vec<Sample>>,
    shape_first: bool,
    segment: &Segment,
    check: &Check<'_>,
    limit: &Limits,
    tube: Real,
) -> Result<Vec<Sample>, Vec<Failure>> {
    let Some(samples) = samples else {
        return Err((0..limit.curvature.len()).map(|j| Failure { interval: j, collides: true }).collect());
    };
    let shaper = Shaper::new(&samples, segment, check, limit, tube);
    // Where the spline turns too tightly the shaped curve mostly does too:
    // then the spline's own failures are what the next round needs.
    let tight = || samples.iter().any(|a| limit.too_tight(a));
    let first = shaper.as_ref().filter(|_| shape_first && !tight()).map(|s| s.attempt(tube, &s.unfrozen()));
    let first = match first {
        Some(Attempt::Passed(shaped)) => return Ok(shaped),
        other => other,
    };
    let bad = failing_intervals(&samples, segment, check, limit);
    if !bad.is_empty() {
        return Err(bad);
    }
    let shaped = shaper.and_then(|s| s.shape(tube, first));
    Ok(shaped.unwrap_or(samples))
}

/// How one attempt at shaping a curve came out.
enum Attempt {
    /// Shaped, and it passes the check.
    Passed(Vec<Sample>),
    /// Shaped, and it fails the check about these intervals.
    Failed(Vec<Failure>),
    /// Not shaped (the closing correction failed or moved the path too far).
    Unshaped,
}

/// Shaping of one curve's curvature ([`shape`]), checked as the curve is.
struct Shaper<'a> {
    samples: &'a [Sample],
    /// Arc length of each sample.
    s: Vec<Real>,
    /// The curvature each interval between samples may reach.
    curvature: Vec<Real>,
    segment: &'a Segment,
    check: &'a Check<'a>,
    limit: &'a Limits,
}

impl<'a> Shaper<'a> {
    /// `None` when there is nothing to shape: a tube of 0, too few samples,
    /// or two coinciding.
    fn new(
        samples: &'a [Sample],
        segment: &'a Segment,
        check: &'a Check<'a>,
        limit: &'a Limits,
        tube: Real,
    ) -> Option<Self> {
        if tube.is_nan() || tube <= 0.0 || samples.len() < 4 {
            return None;
        }
        let s = shape::arc_lengths(samples)?;
        let curvature = samples[..samples.len() - 1].iter().map(|a| limit.curvature[a.interval]).collect();
        Some(Self { samples, s, curvature, segment, check, limit })
    }

    /// Nothing frozen.
    fn unfrozen(&self) -> Vec<bool> {
        vec![false; self.samples.len() - 1]
    }

    /// Shapes with pieces found in `tube` (closed at the ends, widening over
    /// [`SHAPE_RAMP_M`]), keeping the `frozen` intervals' curvature, and checks.
    fn attempt(&self, tube: Real, frozen: &[bool]) -> Attempt {
        let total = self.s[self.s.len() - 1];
        let half: Vec<Real> =
            self.s.iter().map(|&at| tube * (at.min(total - at) / SHAPE_RAMP_M).clamp(0.0, 1.0)).collect();
        let bounds = shape::Bounds { frozen, curvature: &self.curvature };
        match shape::shaped(self.samples, &self.s, &half, &bounds, self.segment.reverse, SHAPE_MAX_SHIFT_M) {
            None => Attempt::Unshaped,
            Some(shaped) => {
                let bad = failing_intervals(&shaped, self.segment, self.check, self.limit);
                if bad.is_empty() { Attempt::Passed(shaped) } else { Attempt::Failed(bad) }
            }
        }
    }

    /// A shaped curve that passes: the intervals about each failure frozen,
    /// a few rounds, then narrower tubes; `first` is the outcome of a first
    /// attempt already made (the full tube, nothing frozen). `None` if none
    /// passes.
    fn shape(&self, tube: Real, first: Option<Attempt>) -> Option<Vec<Sample>> {
        let mut first = first;
        for tube in [tube, 0.5 * tube, 0.25 * tube] {
            let mut frozen = self.unfrozen();
            for _ in 0..SHAPE_ROUNDS {
                match first.take().unwrap_or_else(|| self.attempt(tube, &frozen)) {
                    Attempt::Passed(shaped) => return Some(shaped),
                    Attempt::Unshaped => break,
                    Attempt::Failed(bad) => {
                        let mut more = false;
                        for (frozen, a) in frozen.iter_mut().zip(self.samples) {
                            let near = bad.iter().any(|f| f.interval + 1 >= a.interval && f.interval <= a.interval + 1);
                            more |= near && !*frozen;
                            *frozen |= near;
                        }
                        // Nothing more to keep: the next round would repeat this one.
                        if !more {
                            break;
                        }
                    }
                }
            }
        }
        None
    }
}

/// The tube about the heading closes to nothing over this from each end, m.
const SHAPE_RAMP_M: Real = 2.0;

/// Rounds of freezing failed stretches before a narrower tube is tried.
const SHAPE_ROUNDS: usize = 3;

/// Shaping may move no output pose farther than this from the spline's, m.
const SHAPE_MAX_SHIFT_M: Real = 0.05;

/// The vertices with a ghost point before the first and after the last, on
/// the lines of the end headings, one chord out: they hold the ends' headings
/// in the smoothness and curvature terms.
fn with_ghosts(curve: &SegmentCurve<'_>, input: &[P], h: Real) -> Vec<P> {
    let intervals = input.len() - 1;
    let ghost = |at: P, next: P, k: usize, sign: Real| {
        let [c, s] = curve.travel(k);
        let reach = (next[0] - at[0]).hypot(next[1] - at[1]);
        let reach = if reach > 0.0 { reach } else { h };
        [at[0] + sign * reach * c, at[1] + sign * reach * s]
    };
    let mut pts = Vec::with_capacity(intervals + 3);
    pts.push(ghost(input[0], input[1], 0, -1.0));
    pts.extend_from_slice(input);
    pts.push(ghost(input[intervals], input[intervals - 1], curve.raw.len() - 1, 1.0));
    pts
}

/// Pins the vertices about each failing interval back to their input
/// positions (`pts` and `pinned` hold the ghosts too); whether any moved.
fn pin_about(bad: &[Failure], pinned: &mut [bool], pts: &mut [P], input: &[P]) -> bool {
    let intervals = input.len() - 1;
    let mut changed = false;
    for j in bad.iter().map(|f| f.interval) {
        for i in j.saturating_sub(PIN_REACH)..=(j + 1 + PIN_REACH).min(intervals) {
            if !pinned[i + 1] {
                pinned[i + 1] = true;
                pts[i + 1] = input[i];
                changed = true;
            }
        }
    }
    changed
}

/// The curvature each vertex interval may reach: `kappa_max`, or the input's
/// own about that interval if higher.
fn curvature_limits(segment: &Segment, vertex_raw: &[usize], kappa_max: Real) -> Vec<Real> {
    let intervals = vertex_raw.len() - 1;
    (0..intervals)
        .map(|j| {
            let lo = vertex_raw[j.saturating_sub(1)];
            let hi = vertex_raw[(j + 2).min(intervals)];
            segment.raw_kappa[lo..=hi].iter().fold(kappa_max, |a, k| a.max(k.abs())) * (1.0 + CURVATURE_ROUNDING)
        })
        .collect()
}

/// The relative slack of the curvature check: the output's curvature stays
/// within `κ_max × (1 + CURVATURE_ROUNDING)` (or the input's own, if higher)
/// — 0.2 µ/m for the bus. A curvature measured from positions a tenth of a
/// metre apart carries their rounding, up to about 1e-8 of it (the more, the
/// farther the map's coordinates are from 0: UTM eastings and northings are
/// in the millions of metres), and the search's full-lock arcs, copied or
/// shaped, must not fail the check for that.
pub const CURVATURE_ROUNDING: Real = 1e-6;

/// A vertex interval where the smoothed path fails its check.
struct Failure {
    interval: usize,
    /// It collides (rather than only turning too tightly).
    collides: bool,
}

/// What the safety check uses.
struct Check<'a> {
    collision: &'a CollisionChecker<'a>,
    clearance: &'a ClearanceGauge<'a>,
    floor_m: Real,
}

/// What each vertex interval of the output may reach.
struct Limits {
    /// Largest curvature, 1/m.
    curvature: Vec<Real>,
    /// Least clearance, m.
    clearance: Vec<Real>,
}

impl Limits {
    /// Whether a sample turns tighter than its interval may (a NaN curvature does).
    fn too_tight(&self, a: &Sample) -> bool {
        a.kappa.is_nan() || a.kappa.abs() > self.curvature[a.interval]
    }
}

/// The clearance each vertex interval must keep: the floor, or the input's
/// own least clearance about that interval (`input`, per interval, at most
/// the floor) if lower, less a centimetre, so an output pose beside an input
/// pose is not failed by sampling alone. About interval `j` is from vertex
/// `j − 1` to vertex `j + 2`.
fn clearance_limits(input: &[Real]) -> Vec<Real> {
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
const CLEARANCE_SLACK_M: Real = 0.01;

/// The vertex intervals where the motion between two output samples collides,
/// comes nearer to an obstacle than allowed, or turns tighter than allowed.
fn failing_intervals(samples: &[Sample], segment: &Segment, check: &Check<'_>, limit: &Limits) -> Vec<Failure> {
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

/// Length, largest curvature and least clearance of poses with curvatures
/// (the clearance measured unless `least` already gives it).
fn metrics(path: &[(Pose2, Real)], gauge: &ClearanceGauge<'_>, least: Option<Real>) -> PathMetrics {
    let length_m = path.windows(2).map(|w| w[0].0.distance_to(&w[1].0)).sum();
    let max_curvature = path.iter().fold(0.0, |m: Real, (_, k)| m.max(k.abs()));
    PathMetrics { length_m, max_curvature, min_clearance_m: least.unwrap_or_else(|| gauge.least(path)) }
}

/// Clearance of the footprint: the distance from its outline to the nearest
/// occupied cell centre, from the distance map sampled along the outline every
/// half cell, with a cheap lower bound from the disc cover to skip poses far
/// from everything.
///
/// Two facts make it cheap without changing its value. The interpolated
/// distance map changes by at most √2 per metre (bilinear between cell
/// centres whose distances differ by at most a cell), so along the outline a
/// point at distance `d` vouches for its neighbours within `(d − best)/√2`,
/// which are then not looked up. And no point of the body moves farther than
/// [`Footprint::displacement_bound_m`] between two poses, so the lower bound
/// of one pose, less that, bounds the next ones: along a path, only poses
/// where the carried bound runs out are looked at.
struct ClearanceGauge<'a> {
    field: &'a VoronoiField,
    footprint: Footprint,
    cover: DiscCover,
    /// Outline points in the vehicle frame, at most half a cell apart.
    outline: Vec<Point2>,
    /// Their spacing, m.
    step: Real,
}

/// The lower bound on the clearance carried along a path
/// ([`ClearanceGauge`]): taken afresh at a pose only where what is carried
/// no longer reaches what is asked, and less the most any body point can
/// have moved since.
#[derive(Clone, Copy)]
struct CarriedBound {
    room: Real,
    previous: Option<Pose2>,
}

impl CarriedBound {
    /// Nothing carried.
    const NONE: Self = Self { room: Real::NEG_INFINITY, previous: None };

    /// Carries the bound on to `pose`, a finite pose.
    fn move_to(&mut self, gauge: &ClearanceGauge<'_>, pose: Pose2) {
        if let Some(p) = self.previous {
            self.room -= gauge.footprint.displacement_bound_m(&p, &pose);
        }
        self.previous = Some(pose);
    }

    /// Whether the clearance at `pose`, the pose last moved to, may be below
    /// `need`: `None` where the bound carried there, or else the bound taken
    /// afresh, reaches it; else the pose's transform (one sine and cosine for
    /// the disc centres and the outline).
    fn may_be_below(
        &mut self,
        gauge: &ClearanceGauge<'_>,
        pose: &Pose2,
        need: Real,
    ) -> Option<impl Fn(Point2) -> Point2 + use<>> {
        if self.room >= need {
            return None;
        }
        let to_world = pose.point_transform();
        self.room = gauge.bound(to_world);
        (self.room < need).then_some(to_world)
    }
}

/// A pose's index with its lower bound, ordered by the bound.
#[derive(Clone, Copy, Debug)]
struct Bounded(Real, usize);

impl PartialEq for Bounded {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Bounded {}

impl PartialOrd for Bounded {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Bounded {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// Paths of at least this many poses are measured in two halves at once.
const LEAST_SPLIT_POSES: usize = 1024;

/// The bilinear distance map's largest slope, with a little room for the
/// rounding of its `f32` values.
const MAP_SLOPE: Real = std::f64::consts::SQRT_2 * (1.0 + 1e-3);

impl<'a> ClearanceGauge<'a> {
    fn new(footprint: &Footprint, field: &'a VoronoiField) -> Self {
        let res = field.spec().resolution_m();
        let corners = footprint.corners_in_vehicle();
        let perimeter: Real = (0..4).map(|i| (corners[(i + 1) % 4] - corners[i]).norm()).sum();
        let count = (perimeter / (0.5 * res)).ceil().max(4.0) as usize;
        let step = perimeter / count as Real;
        let outline = (0..count)
            .map(|k| {
                let mut s = k as Real * step;
                let mut i = 0;
                while i < 3 && s > (corners[i + 1] - corners[i]).norm() {
                    s -= (corners[i + 1] - corners[i]).norm();
                    i += 1;
                }
                let (a, b) = (corners[i], corners[(i + 1) % 4]);
                a + (b - a) * (s / (b - a).norm())
            })
            .collect();
        // Twice as many discs as the default cover: smaller discs, a tighter bound.
        let discs = 2 * (footprint.length_m() / footprint.width_m()).ceil() as usize;
        Self { field, footprint: *footprint, cover: footprint.disc_cover(discs), outline, step }
    }

    /// A lower bound on the clearance at `pose`, from the disc cover
    /// ([`VoronoiField::cover_bound_m`]). It bounds the true distance of every
    /// body point to the nearest occupied cell centre and to the grid's edge
    /// (less the interpolation's error), which falls by at most
    /// [`Footprint::displacement_bound_m`] from one pose to the next: so the
    /// bound less the displacement since bounds the later poses too.
    fn lower_bound(&self, pose: &Pose2) -> Real {
        self.bound(pose.point_transform())
    }

    /// [`Self::lower_bound`] with the pose's transform given.
    fn bound(&self, to_world: impl Fn(Point2) -> Point2) -> Real {
        self.field.cover_bound_m(self.cover.centres_in_vehicle.iter().map(|&c| to_world(c)), self.cover.radius_m)
    }

    /// For each pose in turn with its cap, the clearance if below the cap,
    /// else some value of at least the cap; with `first` set, only whether it
    /// is below (some value under the cap, not the least). A lower bound is
    /// carried from pose to pose less their displacement, and a pose is
    /// looked at only where it runs out; a cap of 0 or less is not looked at.
    fn below_along(&self, poses: impl IntoIterator<Item = (Pose2, Real)>, first: bool) -> Vec<Real> {
        let mut carried = CarriedBound::NONE;
        poses
            .into_iter()
            .map(|(pose, cap)| {
                if !pose.is_finite() {
                    carried = CarriedBound::NONE;
                    return if cap <= 0.0 { cap } else { Real::NEG_INFINITY };
                }
                carried.move_to(self, pose);
                if cap <= 0.0 {
                    return cap;
                }
                match carried.may_be_below(self, &pose, cap) {
                    Some(to_world) => self.outline_min(to_world, cap, first),
                    None => cap,
                }
            })
            .collect()
    }

    /// The least clearance over `poses` if below `cap`, else `cap`: as
    /// [`Self::below_along`], but each pose only needs to beat the least
    /// found so far, so the carried bound and the outline's points vouch
    /// for more. A cap of 0 or less is not looked at.
    fn least_below(&self, poses: &[Pose2], cap: Real) -> Real {
        if cap <= 0.0 {
            return cap;
        }
        let mut best = cap;
        let mut carried = CarriedBound::NONE;
        for &pose in poses {
            if !pose.is_finite() {
                return Real::NEG_INFINITY;
            }
            carried.move_to(self, pose);
            if let Some(to_world) = carried.may_be_below(self, &pose, best) {
                best = self.outline_min(to_world, best, false);
            }
        }
        best
    }

    /// The least outline distance under `cap` (or `cap`), the bound already
    /// found below it; giving up at the first point under `cap` when `first`.
    /// A point at distance `d` vouches for the points within `(d − best)/√2`
    /// of it along the outline, either way, so only the others are looked up
    /// — when the whole outline is on the grid, as the map's slope bound
    /// needs. Each stretch not yet vouched for is looked up at its middle and
    /// what that leaves of it either side is taken in turn, so each look-up
    /// vouches for both its sides (a scan in order would use only the side
    /// ahead): about half the look-ups where the outline runs close to an
    /// obstacle, as along a bay's sides.
    fn outline_min(&self, to_world: impl Fn(Point2) -> Point2, cap: Real, first: bool) -> Real {
        let spec = self.field.spec();
        // On the grid as the map reads it: the corners' cells exist.
        let on_grid = self.footprint.corners_in_vehicle().iter().all(|&c| spec.cell_of(to_world(c)).is_some());
        let res = spec.resolution_m();
        // Outline indices vouched for per metre of distance above the best.
        let per_metre = if on_grid && res > 0.0 { 1.0 / (MAP_SLOPE * self.step) } else { 0.0 };
        let n = self.outline.len();
        let mut best = cap;
        // Stretches `lo..hi` still to vouch for; the left part of a split is
        // taken first, so the stack holds at most one stretch per halving.
        let mut open: Vec<(usize, usize)> = Vec::with_capacity(2 * (usize::BITS - n.leading_zeros()) as usize + 2);
        if n > 0 {
            open.push((0, n));
        }
        while let Some((lo, hi)) = open.pop() {
            let k = lo + (hi - lo) / 2;
            let d = self.field.obstacle_distance(to_world(self.outline[k])).value;
            if d < best {
                best = d;
                if first {
                    break;
                }
            }
            // `d − best` is never negative here. An infinite distance (a map
            // without obstacles) vouches for every point on the grid, and off
            // it for none.
            let reach = if d.is_finite() {
                ((d - best) * per_metre).min(n as Real) as usize
            } else if per_metre > 0.0 {
                n
            } else {
                0
            };
            if k + 1 + reach < hi {
                open.push((k + 1 + reach, hi));
            }
            if lo + reach < k {
                open.push((lo, k - reach));
            }
        }
        best
    }

    /// The least clearance over `path`: poses in order of their lower
    /// bounds, until no bound can beat the best found; a long path in two
    /// halves, side by side on the pool's threads (the least of the two is
    /// the same number whichever finds it).
    fn least(&self, path: &[(Pose2, Real)]) -> Real {
        if path.len() >= LEAST_SPLIT_POSES {
            let (a, b) = path.split_at(path.len() / 2);
            let (a, b) = rayon::join(|| self.least_of(a), || self.least_of(b));
            return a.min(b);
        }
        self.least_of(path)
    }

    /// [`Self::least`] on one thread.
    fn least_of(&self, path: &[(Pose2, Real)]) -> Real {
        // A heap, built in linear time: only the poses whose bounds come
        // under the best are taken from it, mostly a few.
        let mut bounds: BinaryHeap<Reverse<Bounded>> =
            path.iter().enumerate().map(|(i, (pose, _))| Reverse(Bounded(self.lower_bound(pose), i))).collect();
        let mut best = Real::INFINITY;
        while let Some(Reverse(Bounded(bound, i))) = bounds.pop() {
            if bound >= best {
                break;
            }
            // Its bound is already below the best: straight to the outline.
            let pose = &path[i].0;
            best = best.min(self.outline_min(pose.point_transform(), best, false));
        }
        best
    }
}

#[cfg(test)]
mod tests;
