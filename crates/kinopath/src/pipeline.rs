//! The pipeline over a [`World`]: Voronoi field, Hybrid A*, then smoothing,
//! with the wall time of each stage, and the report `kinopath plan` writes as
//! `plan.json` (its schema is `docs/plan-format.md`); and [`drive`], the speed
//! profile and a simulated drive of a path.

use crate::scenario::World;
use kinopath_hybrid_astar::{FailureKind, Plan, PlanFailure, Problem, SearchStats, plan};
use kinopath_smoother::{Method, PathMetrics, SmoothError, Smoothed, smooth};
use kinopath_tracker::{Drive, TrackError, TrackerConfig, track};
use kinopath_vehicle_model::{Real, VehicleSpec};
use kinopath_velocity_profile::{PathPoint, ProfileConfig, ProfileError, Trajectory, profile};
use kinopath_voronoi_field::{FieldError, VoronoiField};
use serde::Serialize;
use std::time::Instant;

/// Everything one planning run produced.
#[derive(Debug)]
pub struct Outcome {
    /// The Voronoi field the search used.
    pub field: VoronoiField,
    /// The path, or why there is none.
    pub result: Result<Plan, PlanFailure>,
    /// The smoothed path, when a path was found.
    pub smoothed: Option<Smoothed>,
    /// Wall time of each stage.
    pub timings: Timings,
}

/// Why the pipeline could not run (as opposed to finding no path).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The Voronoi field could not be built.
    #[error("voronoi field: {0}")]
    Field(#[from] FieldError),
    /// The smoother refused the search's path.
    #[error("smoother: {0}")]
    Smoothing(#[from] SmoothError),
    /// No speed profile could be made.
    #[error("velocity profile: {0}")]
    Profile(#[from] ProfileError),
    /// The drive could not be simulated.
    #[error("tracker: {0}")]
    Tracking(#[from] TrackError),
}

/// Wall time of each stage, s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Building the Voronoi field (labels, distances, GVD, field).
    pub field: Real,
    /// Building the obstacle-aware 2-D heuristic.
    pub heuristic: Real,
    /// The search proper, analytic expansions included.
    pub search: Real,
    /// Smoothing the path, its safety check included (0 without a path).
    pub smoothing: Real,
    /// The whole run.
    pub total: Real,
}

/// The search problem of `world` over its Voronoi field.
#[must_use]
pub fn problem<'a>(world: &'a World, field: &'a VoronoiField) -> Problem<'a> {
    Problem {
        vehicle: &world.vehicle,
        grid: &world.grid,
        field,
        start: world.scenario.start,
        goal: world.scenario.goal,
    }
}

/// The smoothing problem of `world`'s path over its Voronoi field.
#[must_use]
pub fn smoothing_problem<'a>(
    world: &'a World,
    field: &'a VoronoiField,
    path: &'a [kinopath_hybrid_astar::PathPose],
) -> kinopath_smoother::Problem<'a> {
    kinopath_smoother::Problem { vehicle: &world.vehicle, grid: &world.grid, field, path }
}

/// Runs the pipeline on `world` with its scenario's settings.
pub fn run(world: &World) -> Result<Outcome, PipelineError> {
    let t = Instant::now();
    let field = world.voronoi_field()?;
    let field_s = t.elapsed().as_secs_f64();
    let result = plan(&problem(world, &field), &world.scenario.planner.search);
    let smoothed = match &result {
        Ok(p) => Some(smooth(&smoothing_problem(world, &field, &p.poses), &world.scenario.planner.smoother)?),
        Err(_) => None,
    };
    let stats = stats_of(&result);
    let timings = Timings {
        field: field_s,
        heuristic: stats.heuristic_time.as_secs_f64(),
        search: stats.search_time.as_secs_f64(),
        smoothing: smoothed.as_ref().map_or(0.0, |s| s.stats.time.as_secs_f64()),
        total: t.elapsed().as_secs_f64(),
    };
    Ok(Outcome { field, result, smoothed, timings })
}

/// A path driven: its speed profile and the simulated drive along it.
#[derive(Clone, Debug, PartialEq)]
pub struct Driven {
    /// The speed profile.
    pub trajectory: Trajectory,
    /// The simulated drive.
    pub drive: Drive,
}

/// The search's own path, the polyline of arcs, as profile input.
#[must_use]
pub fn polyline_points(plan: &Plan) -> Vec<PathPoint> {
    plan.poses.iter().map(|p| PathPoint { pose: p.pose, reverse: p.reverse }).collect()
}

/// The smoothed path as profile input.
#[must_use]
pub fn smoothed_points(smoothed: &Smoothed) -> Vec<PathPoint> {
    smoothed.poses.iter().map(|p| PathPoint { pose: p.pose, reverse: p.reverse }).collect()
}

/// Profiles `path` for `world`'s vehicle and simulates driving it.
pub fn drive(
    world: &World,
    path: &[PathPoint],
    profile_config: &ProfileConfig,
    tracker: &TrackerConfig,
) -> Result<Driven, PipelineError> {
    let trajectory = profile(path, &world.vehicle, profile_config)?;
    let drive = track(&trajectory, &world.vehicle, tracker)?;
    Ok(Driven { trajectory, drive })
}

/// The search statistics of a result, found or not.
#[must_use]
pub fn stats_of(result: &Result<Plan, PlanFailure>) -> &SearchStats {
    match result {
        Ok(p) => &p.stats,
        Err(f) => &f.stats,
    }
}

/// A short machine-readable name for an outcome.
#[must_use]
pub fn status_name(result: &Result<Plan, PlanFailure>) -> &'static str {
    match result {
        Ok(_) => "found",
        Err(f) => match f.kind {
            FailureKind::InvalidConfig { .. } => "invalid_config",
            FailureKind::StartOutsideMap { .. } => "start_outside_map",
            FailureKind::GoalOutsideMap { .. } => "goal_outside_map",
            FailureKind::StartInCollision { .. } => "start_in_collision",
            FailureKind::GoalInCollision { .. } => "goal_in_collision",
            FailureKind::Exhausted => "no_path",
            FailureKind::ExpansionLimit(_) => "expansion_limit",
            FailureKind::TimeLimit(_) => "time_limit",
            _ => "failed",
        },
    }
}

/// One pose of `path` in `plan.json`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JsonPose {
    /// Rear-axle x, m, world frame.
    pub x: Real,
    /// Rear-axle y, m.
    pub y: Real,
    /// Heading, rad, in (−π, π].
    pub theta: Real,
    /// Driving in reverse on the way to this pose.
    pub reverse: bool,
}

/// One pose of `smoothed` in `plan.json`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JsonSmoothedPose {
    /// Rear-axle x, m, world frame.
    pub x: Real,
    /// Rear-axle y, m.
    pub y: Real,
    /// Heading, rad, in (−π, π].
    pub theta: Real,
    /// Driving in reverse on the way to this pose.
    pub reverse: bool,
    /// Signed curvature, 1/m (positive: steering left, either direction).
    pub kappa: Real,
}

/// Smoothing statistics in `plan.json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonSmoothing {
    /// `GradientDescent` or `LevenbergMarquardt`.
    pub method: Method,
    /// Iterations, summed over segments.
    pub iterations: usize,
    /// The objective (paper eq. 4) at the input and at the output.
    pub objective_before: Real,
    /// The objective at the output.
    pub objective_after: Real,
    /// Vertices the safety check pinned back to the input.
    pub pulled_back_vertices: usize,
    /// Segments between cusps returned as given.
    pub unchanged_segments: usize,
    /// Length, largest |curvature| and least footprint clearance of the raw path.
    pub before: PathMetrics,
    /// The same of the smoothed path.
    pub after: PathMetrics,
    /// Indices into `smoothed` where the direction changes.
    pub cusps: Vec<usize>,
}

/// The vehicle in `plan.json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonVehicle {
    /// Preset name or `custom`.
    pub name: String,
    /// Every parameter.
    #[serde(flatten)]
    pub spec: VehicleSpec,
    /// Minimum turning radius, m.
    pub min_turning_radius_m: Real,
}

/// Search statistics in `plan.json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonSearch {
    /// Nodes expanded.
    pub expanded: usize,
    /// Successors generated.
    pub generated: usize,
    /// Analytic expansions tried.
    pub analytic_attempts: usize,
    /// Path cost under the paper's equation (2), when found.
    pub cost: Option<Real>,
    /// Path length, m, when found.
    pub length_m: Option<Real>,
    /// Indices into `path` where the direction changes.
    pub cusps: Vec<usize>,
}

/// The whole `plan.json` document.
#[derive(Clone, Debug, Serialize)]
pub struct PlanJson {
    /// Scenario name.
    pub scenario: String,
    /// The vehicle.
    pub vehicle: JsonVehicle,
    /// `found`, `no_path`, `start_in_collision`, … (see `docs/plan-format.md`).
    pub status: &'static str,
    /// A sentence for people.
    pub message: String,
    /// Wall time of each stage, s.
    pub timings_s: Timings,
    /// Search statistics.
    pub search: JsonSearch,
    /// The planned path; empty when none was found.
    pub path: Vec<JsonPose>,
    /// Smoothing statistics, when a path was found.
    pub smoothing: Option<JsonSmoothing>,
    /// The smoothed path, every 0.1 m (the smoother's output spacing); empty
    /// when no path was found.
    pub smoothed: Vec<JsonSmoothedPose>,
}

impl PlanJson {
    /// The report of one run.
    #[must_use]
    pub fn new(world: &World, outcome: &Outcome) -> Self {
        let stats = stats_of(&outcome.result);
        let (path, cost, length_m, cusps, message) = match &outcome.result {
            Ok(p) => (
                p.poses
                    .iter()
                    .map(|q| JsonPose { x: q.pose.x(), y: q.pose.y(), theta: q.pose.theta(), reverse: q.reverse })
                    .collect(),
                Some(p.cost),
                Some(p.length_m),
                p.cusps.clone(),
                format!("path found: {:.1} m, {} direction changes", p.length_m, p.cusps.len()),
            ),
            Err(f) => (Vec::new(), None, None, Vec::new(), f.kind.to_string()),
        };
        Self {
            scenario: world.scenario.name.clone(),
            vehicle: JsonVehicle {
                name: world.vehicle.name().to_owned(),
                spec: world.vehicle.spec().clone(),
                min_turning_radius_m: world.vehicle.min_turning_radius_m(),
            },
            status: status_name(&outcome.result),
            message,
            timings_s: outcome.timings,
            search: JsonSearch {
                expanded: stats.expanded,
                generated: stats.generated,
                analytic_attempts: stats.analytic_attempts,
                cost,
                length_m,
                cusps,
            },
            path,
            smoothing: outcome.smoothed.as_ref().map(|s| JsonSmoothing {
                method: world.scenario.planner.smoother.method,
                iterations: s.stats.iterations,
                objective_before: s.stats.objective_before,
                objective_after: s.stats.objective_after,
                pulled_back_vertices: s.stats.pulled_back_vertices,
                unchanged_segments: s.stats.unchanged_segments,
                before: s.stats.before,
                after: s.stats.after,
                cusps: s.cusps.clone(),
            }),
            smoothed: outcome.smoothed.as_ref().map_or_else(Vec::new, |s| {
                s.poses
                    .iter()
                    .map(|q| JsonSmoothedPose {
                        x: q.pose.x(),
                        y: q.pose.y(),
                        theta: q.pose.theta(),
                        reverse: q.reverse,
                        kappa: q.kappa,
                    })
                    .collect()
            }),
        }
    }
}
