//! The report `kinopath plan` writes as `plan.json` (its schema is
//! `docs/plan-format.md`): a pipeline [`Outcome`] with its world's scenario
//! and vehicle, every coordinate moved back to the input's frame.

use crate::frame::LocalFrame;
use crate::pipeline::{Driven, Found, Outcome, Timings};
use crate::scenario::World;
use kinopath_hybrid_astar::pocket::Escape;
use kinopath_hybrid_astar::{End, FailureKind};
use kinopath_smoother::{Method, PathMetrics};
use kinopath_tracker::{DrivenState, Metrics};
use kinopath_vehicle_model::{Pose2, Real, VehicleSpec};
use kinopath_velocity_profile::TrajectoryPoint;
use serde::Serialize;

/// `plan.json`'s status when a path was found but the simulated drive
/// along it gave up before the goal (`planner.tracker.max_time_s`).
pub const DRIVE_MISSED_GOAL: &str = "drive_missed_goal";

/// One pose of `path` in `plan.json`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JsonPose {
    /// Rear-axle x, m, in the input's frame.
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
    /// Rear-axle x, m, in the input's frame.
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
    /// Which end the search that gave these counts started from: `start` or
    /// `goal` (with `search_from: Both`, the one of fewer expansions).
    pub from: &'static str,
    /// Expansions of the other search of `search_from: Both`, up to where it
    /// could no longer win (0 when one search ran).
    pub other_expanded: usize,
    /// Path cost under the paper's equation (2), when found.
    pub cost: Option<Real>,
    /// Path length, m, when found.
    pub length_m: Option<Real>,
    /// Indices into `path` where the direction changes.
    pub cusps: Vec<usize>,
}

/// The way out of a goal's (or a start's) pocket in `plan.json`.
#[derive(Clone, Debug, Serialize)]
pub struct JsonPocket {
    /// Where the strokes out of the pocket end: the search planned to here
    /// (from here, for the start's).
    pub exit: JsonPose,
    /// Strokes between the exit and the goal (or the start).
    pub strokes: usize,
    /// Their length, m.
    pub length_m: Real,
    /// States the pocket search expanded.
    pub expanded: usize,
}

impl JsonPose {
    /// `pose` of the working frame, in the input's.
    fn of(frame: &LocalFrame, pose: Pose2, reverse: bool) -> Self {
        let p = frame.to_input(pose);
        Self { x: p.x(), y: p.y(), theta: p.theta(), reverse }
    }
}

impl JsonPocket {
    /// The record of `escape`, with `reverse` the gear given at its exit.
    fn of(frame: &LocalFrame, escape: &Escape, reverse: bool) -> Self {
        Self {
            exit: JsonPose::of(frame, escape.exit, reverse),
            strokes: escape.strokes.len(),
            length_m: escape.length_m,
            expanded: escape.expanded,
        }
    }
}

/// One point of `trajectory` in `plan.json`: the speed profile of the smoothed path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JsonTrajectoryPoint {
    /// Time from the start, s.
    pub t: Real,
    /// Distance driven from the start, m.
    pub s: Real,
    /// Rear-axle x, m.
    pub x: Real,
    /// Rear-axle y, m.
    pub y: Real,
    /// Heading, rad.
    pub theta: Real,
    /// Signed curvature from the path's geometry, 1/m.
    pub kappa: Real,
    /// Speed, m/s (a magnitude).
    pub v: Real,
    /// Driving in reverse on the way to this point.
    pub reverse: bool,
}

impl JsonTrajectoryPoint {
    /// `p`, of the working frame, in the input's.
    fn of(frame: &LocalFrame, p: &TrajectoryPoint) -> Self {
        let [x, y] = frame.xy_to_input([p.x, p.y]);
        Self { t: p.t_s, s: p.s_m, x, y, theta: p.theta, kappa: p.kappa, v: p.v_mps, reverse: p.reverse }
    }
}

/// One recorded state of a simulated drive in `plan.json`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JsonDrivenState {
    /// Time, s.
    pub t: Real,
    /// True rear-axle x, m.
    pub x: Real,
    /// True rear-axle y, m.
    pub y: Real,
    /// Heading, rad.
    pub theta: Real,
    /// Signed speed, m/s (negative in reverse).
    pub v: Real,
    /// Front-wheel angle, rad (positive: left).
    pub steer: Real,
    /// Signed cross-track error, m (positive: left of the direction of travel).
    pub cross_track: Real,
}

impl JsonDrivenState {
    /// `d`, of the working frame, in the input's.
    fn of(frame: &LocalFrame, d: &DrivenState) -> Self {
        let pose = frame.to_input(d.pose);
        Self {
            t: d.t_s,
            x: pose.x(),
            y: pose.y(),
            theta: pose.theta(),
            v: d.speed_mps,
            steer: d.steer_rad,
            cross_track: d.cross_track_m,
        }
    }
}

/// A simulated drive in `plan.json`: its metrics and the driven states.
#[derive(Clone, Debug, Serialize)]
pub struct JsonTracking {
    /// Accuracy, time, speed and direction corrections.
    pub metrics: Metrics,
    /// The states, every `planner.tracker.record_every` steps.
    pub driven: Vec<JsonDrivenState>,
}

impl JsonTracking {
    /// The drive `d`, of the working frame, in the input's.
    fn of(frame: &LocalFrame, d: &Driven) -> Self {
        Self {
            metrics: d.drive.metrics.clone(),
            driven: d.drive.states.iter().map(|s| JsonDrivenState::of(frame, s)).collect(),
        }
    }
}

/// The whole `plan.json` document; every coordinate in it is in the input's
/// frame.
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
    /// The way out of the goal's pocket, when the goal was in one.
    pub pocket: Option<JsonPocket>,
    /// The way out of the start's pocket, when the start was in one.
    pub start_pocket: Option<JsonPocket>,
    /// The planned path; empty when none was found.
    pub path: Vec<JsonPose>,
    /// Smoothing statistics, when a path was found.
    pub smoothing: Option<JsonSmoothing>,
    /// The smoothed path, every 0.1 m (the smoother's output spacing); empty
    /// when no path was found.
    pub smoothed: Vec<JsonSmoothedPose>,
    /// The speed profile of the smoothed path; empty when no path was found.
    pub trajectory: Vec<JsonTrajectoryPoint>,
    /// The simulated drive along the smoothed path, when a path was found.
    pub tracking: Option<JsonTracking>,
    /// The simulated drive along the raw polyline, for comparison.
    pub polyline_tracking: Option<JsonTracking>,
}

impl PlanJson {
    /// The report of one run.
    #[must_use]
    pub fn new(world: &World, outcome: &Outcome) -> Self {
        let frame = &world.map.frame;
        let stats = outcome.stats();
        let found = outcome.found();
        let (path, cost, length_m, cusps, mut message) = match &outcome.result {
            Ok(Found { plan: p, .. }) => (
                p.poses.iter().map(|q| JsonPose::of(frame, q.pose, q.reverse)).collect(),
                Some(p.cost),
                Some(p.length_m),
                p.cusps.clone(),
                format!("path found: {:.1} m, {} direction changes", p.length_m, p.cusps.len()),
            ),
            Err(f) => (Vec::new(), None, None, Vec::new(), failure_message(frame, &f.kind)),
        };
        let mut status = outcome.status();
        if let Some(missed) = found.map(|f| &f.driven).filter(|d| !d.drive.metrics.reached_goal) {
            let m = &missed.drive.metrics;
            status = DRIVE_MISSED_GOAL;
            message = format!(
                "{message}, but the simulated drive stopped {:.3} m from the goal at {:.1} s \
                 (planner.tracker.max_time_s = {})",
                m.goal_position_error_m, m.travel_time_s, world.scenario.planner.tracker.max_time_s
            );
        }
        Self {
            scenario: world.scenario.name.clone(),
            vehicle: JsonVehicle {
                name: world.vehicle.name().to_owned(),
                spec: world.vehicle.spec().clone(),
                min_turning_radius_m: world.vehicle.min_turning_radius_m(),
            },
            status,
            message,
            timings_s: outcome.timings,
            search: JsonSearch {
                expanded: stats.expanded,
                generated: stats.generated,
                analytic_attempts: stats.analytic_attempts,
                from: match stats.from {
                    End::Start => "start",
                    End::Goal => "goal",
                },
                other_expanded: stats.other_expanded,
                cost,
                length_m,
                cusps,
            },
            pocket: outcome
                .escape
                .as_ref()
                .map(|e| JsonPocket::of(frame, e, e.poses.first().is_some_and(|p| p.reverse))),
            // Driven outwards, the last stroke into the exit is the first
            // stroke of the escape, in the other gear.
            start_pocket: outcome
                .start_escape
                .as_ref()
                .map(|e| JsonPocket::of(frame, e, e.strokes.first().is_some_and(|s| !s.reverse))),
            path,
            smoothing: found.map(|Found { smoothed: s, .. }| JsonSmoothing {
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
            smoothed: found.map_or_else(Vec::new, |Found { smoothed: s, .. }| {
                s.poses
                    .iter()
                    .map(|q| {
                        let JsonPose { x, y, theta, reverse } = JsonPose::of(frame, q.pose, q.reverse);
                        JsonSmoothedPose { x, y, theta, reverse, kappa: q.kappa }
                    })
                    .collect()
            }),
            trajectory: found.map_or_else(Vec::new, |f| {
                f.driven.trajectory.points.iter().map(|p| JsonTrajectoryPoint::of(frame, p)).collect()
            }),
            tracking: found.map(|f| JsonTracking::of(frame, &f.driven)),
            polyline_tracking: found.map(|f| JsonTracking::of(frame, &f.polyline_driven)),
        }
    }
}

/// What a failure says, its coordinates in the input's frame (the search
/// states them in the working frame).
fn failure_message(frame: &LocalFrame, kind: &FailureKind) -> String {
    let mut moved = kind.clone();
    if let FailureKind::StartOutsideMap { x, y }
    | FailureKind::GoalOutsideMap { x, y }
    | FailureKind::StartInCollision { x, y }
    | FailureKind::GoalInCollision { x, y } = &mut moved
    {
        [*x, *y] = frame.xy_to_input([*x, *y]);
    }
    moved.to_string()
}
