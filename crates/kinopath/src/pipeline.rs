//! The pipeline over a [`World`]: Voronoi field, Hybrid A*, smoothing, the
//! speed profile and a simulated drive of the smoothed path and of the raw
//! polyline, with the wall time of each stage; and the report `kinopath plan`
//! writes as `plan.json` (its schema is `docs/plan-format.md`).
//!
//! [`run`] does it all once. A [`Planner`] keeps the field of its world, so
//! planning again on the same map to another start or goal redoes only the
//! heuristic, the search and what follows them. Each stage runs in a
//! `tracing` span at debug level (`RUST_LOG=kinopath=debug kinopath plan …`).
//!
//! An [`Outcome`] is in the world's working frame (`world.map.frame`, the
//! input's own unless the map lies far from the origin); [`PlanJson`] is in
//! the input's.

use crate::frame::LocalFrame;
use crate::geometry::ExactObstacles;
use crate::scenario::MapSource;
use crate::scenario::World;
use kinopath_grid::{GridSpec, OccupancyGrid};
use kinopath_hybrid_astar::collision::CollisionChecker;
use kinopath_hybrid_astar::obstacle_heuristic::HeuristicCache;
use kinopath_hybrid_astar::pocket::{self, Escape};
use kinopath_hybrid_astar::{
    FailureKind, PathPose, Plan, PlanFailure, Problem, SearchConfig, SearchStats, driven_backwards, plan_cached,
};
use kinopath_smoother::{Method, PathMetrics, SmoothError, Smoothed, SmootherConfig, smooth};
use kinopath_tracker::{Drive, DrivenState, Metrics, TrackError, TrackerConfig, track};
use kinopath_vehicle_model::{Footprint, PlacedPose, Pose2, Real, VehicleSpec};
use kinopath_velocity_profile::{PathPoint, ProfileConfig, ProfileError, Trajectory, TrajectoryPoint, profile};
use kinopath_voronoi_field::{FieldError, UpdateStats, VoronoiField};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;
use tracing::{debug, debug_span};

/// Everything one planning run produced, in the world's working frame.
#[derive(Debug)]
pub struct Outcome {
    /// The Voronoi field the search used (shared with the [`Planner`]).
    pub field: Arc<VoronoiField>,
    /// The start and goal planned between.
    pub start: Pose2,
    /// The goal.
    pub goal: Pose2,
    /// The way out of the goal's pocket, when the goal was in one: the search
    /// planned to its exit, and `result`'s path ends with its strokes.
    pub escape: Option<Escape>,
    /// The way out of the start's pocket, when the start was in one, as
    /// [`pocket::escape`] gives it (driven from its exit into the start): the
    /// search planned from its exit, and `result`'s path begins with its
    /// strokes driven outwards, each in the other gear.
    pub start_escape: Option<Escape>,
    /// The path, or why there is none.
    pub result: Result<Plan, PlanFailure>,
    /// The smoothed path, when a path was found.
    pub smoothed: Option<Smoothed>,
    /// The smoothed path profiled and driven, when a path was found.
    pub driven: Option<Driven>,
    /// The search's raw polyline profiled and driven (the paper's Table 2
    /// compares the two), when a path was found.
    pub polyline_driven: Option<Driven>,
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
    /// [`Planner::update_grid`] was given a grid of another size or geometry
    /// than the planner's map.
    #[error(
        "update_grid: the grid is {} x {} cells of {} m from ({}, {}), but the map is {} x {} cells of {} m from ({}, {})",
        given.width(), given.height(), given.resolution_m(), given.origin().x, given.origin().y,
        map.width(), map.height(), map.resolution_m(), map.origin().x, map.origin().y
    )]
    OtherGrid {
        /// The planner's map.
        map: GridSpec,
        /// The grid given.
        given: GridSpec,
    },
}

impl PipelineError {
    /// Whether the error is a property of the input, not a fault of the
    /// planner: a grid too large for the field, or a smoothed path longer
    /// than the settings allow. The command line exits with 2 on these (bad
    /// input) and with 3 on the others.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            PipelineError::Field(FieldError::GridTooLarge { .. })
                | PipelineError::Smoothing(SmoothError::TooManyPoses { .. })
                | PipelineError::OtherGrid { .. }
        )
    }
}

/// Wall time of each stage, s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Building the Voronoi field (labels, distances, GVD, field); 0 when a
    /// [`Planner`] reused its field.
    pub field: Real,
    /// Checking whether the goal is in a pocket too tight for the search's
    /// own motions and, when it is, searching for the way out.
    pub pocket: Real,
    /// Building the obstacle-aware 2-D heuristic.
    pub heuristic: Real,
    /// The search proper, analytic expansions included.
    pub search: Real,
    /// Smoothing the path, its safety check included (0 without a path).
    pub smoothing: Real,
    /// The speed profiles of the smoothed path and of the polyline.
    pub profile: Real,
    /// Simulating both drives.
    pub tracking: Real,
    /// The whole run.
    pub total: Real,
}

/// The search problem of `world` over its Voronoi field.
#[must_use]
pub fn problem<'a>(world: &'a World, field: &'a VoronoiField) -> Problem<'a> {
    Problem { vehicle: &world.vehicle, grid: &world.map.grid, field, start: world.start, goal: world.goal }
}

/// The smoothing problem of `world`'s path over its Voronoi field.
#[must_use]
pub fn smoothing_problem<'a>(
    world: &'a World,
    field: &'a VoronoiField,
    path: &'a [kinopath_hybrid_astar::PathPose],
) -> kinopath_smoother::Problem<'a> {
    kinopath_smoother::Problem { vehicle: &world.vehicle, grid: &world.map.grid, field, path }
}

/// Runs the whole pipeline on `world` with its scenario's settings, from its
/// start to its goal.
pub fn run(world: &World) -> Result<Outcome, PipelineError> {
    let t = Instant::now();
    let planner = Planner::new(world)?;
    let mut outcome = planner.plan(world.start, world.goal)?;
    outcome.timings.field = planner.field_time_s;
    outcome.timings.total = t.elapsed().as_secs_f64();
    Ok(outcome)
}

/// A world with its field built once, for planning repeatedly on one map.
#[derive(Debug)]
pub struct Planner<'w> {
    world: &'w World,
    /// Whether [`Planner::update_grid`] has changed the map.
    edited: bool,
    field: Arc<VoronoiField>,
    field_time_s: Real,
    /// The obstacle heuristics of the goals planned to, for replanning.
    heuristics: HeuristicCache,
}

impl<'w> Planner<'w> {
    /// Builds the Voronoi field of `world`.
    pub fn new(world: &'w World) -> Result<Self, PipelineError> {
        let _span = debug_span!("field").entered();
        let t = Instant::now();
        let field = Arc::new(world.voronoi_field()?);
        let field_time_s = t.elapsed().as_secs_f64();
        debug!(ms = field_time_s * 1e3, obstacles = field.obstacle_count(), "field built");
        Ok(Self { world, edited: false, field, field_time_s, heuristics: HeuristicCache::new() })
    }

    /// The field, shared with every outcome.
    #[must_use]
    pub fn field(&self) -> &VoronoiField {
        &self.field
    }

    /// The map planned on: the world's, or the last grid given to
    /// [`Planner::update_grid`] (the one the field describes).
    #[must_use]
    pub fn grid(&self) -> &OccupancyGrid {
        self.field.grid()
    }

    /// Plans from now on over `grid`, the map with some cells changed (an
    /// obstacle that appeared or went, a costmap update), with the field
    /// brought up to date where the cells changed rather than built again
    /// ([`VoronoiField::update`]; outcomes already returned keep the field
    /// they were planned on). `grid` must have the map's size and geometry.
    /// Obstacles given as polygons are then known only by their cells: the
    /// way out of a pocket is checked against the grid.
    pub fn update_grid(&mut self, grid: &OccupancyGrid) -> Result<UpdateStats, PipelineError> {
        let map = *self.world.map.grid.spec();
        if *grid.spec() != map {
            return Err(PipelineError::OtherGrid { map, given: *grid.spec() });
        }
        let _span = debug_span!("field update").entered();
        let stats = Arc::make_mut(&mut self.field).update(grid)?;
        debug!(ms = stats.total.as_secs_f64() * 1e3, cells = stats.changed_cells, "field updated");
        self.edited = true;
        Ok(stats)
    }

    /// Searches, smooths, profiles and drives from `start` to `goal` (in the
    /// world's working frame: `world.map.frame.to_working` moves a pose of
    /// the input's there) on the kept field; `timings.field` is 0.
    pub fn plan(&self, start: Pose2, goal: Pose2) -> Result<Outcome, PipelineError> {
        let world = self.world;
        let settings = &world.scenario.planner;
        let t = Instant::now();
        let budget = settings.query_budget_s;
        // A goal too tightly enclosed for the search's own motions is left
        // first, by short strokes checked against the obstacles as given; the
        // search then plans to where those strokes come out.
        // A start so enclosed is left the same way, the strokes driven out.
        let (searched, escape, start_escape) = {
            let _span = debug_span!("pocket").entered();
            let checker = CollisionChecker::new(&world.vehicle, self.grid(), &self.field);
            let (searched_goal, escape) = self.escape(&checker, &goal);
            let (searched_start, start_escape) = self.escape(&checker, &start);
            (searched_goal || searched_start, escape, start_escape)
        };
        let pocket_time_s = t.elapsed().as_secs_f64();
        // A pocket search's time counts against the query's budget.
        let budget_left = if searched { (budget - pocket_time_s).max(0.0) } else { budget };
        let search_goal = escape.as_ref().map_or(goal, |e| e.exit);
        let search_start = start_escape.as_ref().map_or(start, |e| e.exit);
        let problem =
            Problem { start: search_start, goal: search_goal, grid: self.grid(), ..problem(world, &self.field) };
        let mut result = {
            let _span = debug_span!("search").entered();
            let search = SearchConfig {
                time_budget_s: settings.search.time_budget_s.min(budget_left),
                ..settings.search.clone()
            };
            if budget_left > 0.0 {
                plan_cached(&problem, &search, &self.heuristics)
            } else {
                // The pocket search spent the whole budget.
                Err(PlanFailure { kind: FailureKind::TimeLimit(budget), stats: SearchStats::default() })
            }
        };
        // The goal's strokes are joined after the path, then the start's before it.
        let switch_m = settings.search.switch_penalty_for(&world.vehicle);
        for (escape, join) in [(&escape, join_escape as Join), (&start_escape, join_start_escape)] {
            if let (Ok(found), Some(escape)) = (&mut result, escape)
                && let Err(kind) = join(found, escape, &settings.search, switch_m)
            {
                let stats = found.stats.clone();
                result = Err(PlanFailure { kind, stats });
            }
        }
        let stats = stats_of(&result);
        debug!(
            heuristic_ms = stats.heuristic_time.as_secs_f64() * 1e3,
            search_ms = stats.search_time.as_secs_f64() * 1e3,
            expanded = stats.expanded,
            status = status_name(&result),
            "searched"
        );
        let mut timings = Timings {
            pocket: pocket_time_s,
            heuristic: stats.heuristic_time.as_secs_f64(),
            search: stats.search_time.as_secs_f64(),
            ..Timings::default()
        };
        let (mut smoothed, mut driven, mut polyline_driven) = (None, None, None);
        if let Ok(found) = &result {
            let done = {
                let _span = debug_span!("smoothing").entered();
                let left = (budget - t.elapsed().as_secs_f64()).max(0.0);
                let smoother = SmootherConfig {
                    time_budget_s: Some(settings.smoother.time_budget_s.map_or(left, |own| own.min(left))),
                    ..settings.smoother.clone()
                };
                let problem = kinopath_smoother::Problem {
                    grid: self.grid(),
                    ..smoothing_problem(world, &self.field, &found.poses)
                };
                smooth(&problem, &smoother)?
            };
            timings.smoothing = done.stats.time.as_secs_f64();
            debug!(ms = timings.smoothing * 1e3, iterations = done.stats.iterations, "smoothed");
            let paths = [smoothed_points(&done), polyline_points(found)];
            let [a, b] = paths.map(|path| drive_timed(world, &path, &settings.profile, &settings.tracker));
            let (a, b) = (a?, b?);
            timings.profile = a.1 + b.1;
            timings.tracking = a.2 + b.2;
            debug!(profile_ms = timings.profile * 1e3, tracking_ms = timings.tracking * 1e3, "profiled and driven");
            smoothed = Some(done);
            driven = Some(a.0);
            polyline_driven = Some(b.0);
        }
        timings.total = t.elapsed().as_secs_f64();
        Ok(Outcome {
            field: Arc::clone(&self.field),
            start,
            goal,
            escape,
            start_escape,
            result,
            smoothed,
            driven,
            polyline_driven,
            timings,
        })
    }

    /// Whether `goal` (or a start: any pose) is in a pocket (and the
    /// scenario allows the escape), so that the way out was searched for, and
    /// that way when one was found, driven from its exit into the pose. Only
    /// a goal wholly on the map is looked at. The strokes are checked against
    /// the obstacles as given, or on an occupancy image against its cells
    /// exactly ([`CollisionChecker::grid_clearance_m`]); a start or goal
    /// nearer an obstacle than the search's sweep margin is always in one.
    fn escape(&self, checker: &CollisionChecker<'_>, goal: &Pose2) -> (bool, Option<Escape>) {
        let (world, settings) = (self.world, &self.world.scenario.planner);
        let pocket = &settings.pocket;
        if !pocket.enabled
            || !checker.footprint_on_grid(goal)
            || !pocket::goal_is_pocketed(checker, &world.vehicle, goal, pocket.probe_m)
        {
            return (false, None);
        }
        let spacing = settings.search.path_spacing_m;
        let found = if matches!(world.scenario.map, MapSource::Obstacles { .. }) && !self.edited {
            let exact = ExactObstacles::new(&world.map.obstacles);
            let footprint = Footprint::of(&world.vehicle);
            let spec = world.map.grid.spec();
            // The scenario's own margin is kept from the obstacles as given
            // too, and the map's edge counts as an obstacle (the body is
            // convex, so its corners come nearest to it).
            let clearance = |p: &PlacedPose| {
                let corners = footprint.corners_at_placed(p);
                let edge = corners.iter().fold(Real::INFINITY, |m, &c| m.min(spec.edge_distance_m(c)));
                (exact.clearance_at(&footprint, p) - settings.margin_m).min(edge.max(0.0))
            };
            pocket::escape(checker, &world.vehicle, goal, pocket, spacing, clearance)
        } else {
            // Beyond the exit's clearance, more room tells the search nothing.
            let cap = 2.0 * pocket.exit_clearance_m;
            pocket::escape(checker, &world.vehicle, goal, pocket, spacing, |p: &PlacedPose| {
                checker.grid_clearance_m(p, cap)
            })
        };
        debug!(found = found.is_some(), strokes = found.as_ref().map(|e| e.strokes.len()), "goal pocket");
        (true, found)
    }
}

/// Joins a pocket's strokes to a path planned to (or from) its exit.
type Join = fn(&mut Plan, &Escape, &SearchConfig, Real) -> Result<(), FailureKind>;

/// Appends the drive out of the goal's pocket, from its exit into the goal,
/// to a path planned to that exit.
fn join_escape(plan: &mut Plan, escape: &Escape, search: &SearchConfig, switch_m: Real) -> Result<(), FailureKind> {
    // The search ends on the exit up to rounding: the join is on it exactly.
    if let Some(last) = plan.poses.last_mut() {
        last.pose = escape.exit;
    }
    let mut poses = std::mem::take(&mut plan.poses);
    poses.extend_from_slice(&escape.poses[1..]);
    let reverse_m = escape.strokes.iter().filter(|s| s.reverse).map(|s| s.length_m).sum();
    with_strokes(plan, poses, escape.length_m, reverse_m, search, switch_m)
}

/// Puts the drive out of the start's pocket before a path planned from its
/// exit: the escape's poses in the opposite order, each motion in the other
/// gear (the motion into pose `k` is the one that left pose `k` inwards).
fn join_start_escape(
    plan: &mut Plan,
    escape: &Escape,
    search: &SearchConfig,
    switch_m: Real,
) -> Result<(), FailureKind> {
    let mut poses = driven_backwards(&escape.poses);
    // The search starts on the exit exactly; the exit keeps the gear of the
    // last stroke into it.
    poses.extend_from_slice(plan.poses.get(1..).unwrap_or_default());
    let reverse_m = escape.strokes.iter().filter(|s| !s.reverse).map(|s| s.length_m).sum();
    with_strokes(plan, poses, escape.length_m, reverse_m, search, switch_m)
}

/// Gives `plan` the joined `poses` and counts the strokes' `length_m`, of
/// which `reverse_m` in reverse, as the search counts a path's cost (length,
/// ν per metre in reverse, σ = `switch_m` per change of direction, the join
/// included), without its Voronoi and steering terms.
fn with_strokes(
    plan: &mut Plan,
    poses: Vec<PathPose>,
    length_m: Real,
    reverse_m: Real,
    search: &SearchConfig,
    switch_m: Real,
) -> Result<(), FailureKind> {
    let switches_before = plan.cusps.len();
    plan.poses = poses;
    plan.cusps = kinopath_hybrid_astar::cusps(&plan.poses);
    plan.length_m += length_m;
    plan.cost +=
        length_m + search.reverse_penalty * reverse_m + switch_m * (plan.cusps.len() - switches_before) as Real;
    if plan.poses.len() > search.max_path_poses {
        return Err(FailureKind::PathTooLong { poses: plan.poses.len(), limit: search.max_path_poses });
    }
    Ok(())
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
    drive_timed(world, path, profile_config, tracker).map(|(d, ..)| d)
}

/// [`drive`] with the time of the profile and of the drive, s.
fn drive_timed(
    world: &World,
    path: &[PathPoint],
    profile_config: &ProfileConfig,
    tracker: &TrackerConfig,
) -> Result<(Driven, Real, Real), PipelineError> {
    let t = Instant::now();
    let trajectory = {
        let _span = debug_span!("profile").entered();
        profile(path, &world.vehicle, profile_config)?
    };
    let profiled = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let drive = {
        let _span = debug_span!("tracking").entered();
        track(&trajectory, &world.vehicle, tracker)?
    };
    Ok((Driven { trajectory, drive }, profiled, t.elapsed().as_secs_f64()))
}

/// The search statistics of a result, found or not.
#[must_use]
pub fn stats_of(result: &Result<Plan, PlanFailure>) -> &SearchStats {
    match result {
        Ok(p) => &p.stats,
        Err(f) => &f.stats,
    }
}

/// `plan.json`'s status when a path was found but the simulated drive
/// along it gave up before the goal (`planner.tracker.max_time_s`).
pub const DRIVE_MISSED_GOAL: &str = "drive_missed_goal";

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
            FailureKind::PathTooLong { .. } => "path_too_long",
            FailureKind::FieldOfAnotherGrid => "field_of_another_grid",
            _ => "failed",
        },
    }
}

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
        let stats = stats_of(&outcome.result);
        let (path, cost, length_m, cusps, mut message) = match &outcome.result {
            Ok(p) => (
                p.poses.iter().map(|q| JsonPose::of(frame, q.pose, q.reverse)).collect(),
                Some(p.cost),
                Some(p.length_m),
                p.cusps.clone(),
                format!("path found: {:.1} m, {} direction changes", p.length_m, p.cusps.len()),
            ),
            Err(f) => (Vec::new(), None, None, Vec::new(), f.kind.to_string()),
        };
        let mut status = status_name(&outcome.result);
        if let Some(missed) = outcome.driven.as_ref().filter(|d| !d.drive.metrics.reached_goal) {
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
                from: if stats.from_goal { "goal" } else { "start" },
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
                    .map(|q| {
                        let JsonPose { x, y, theta, reverse } = JsonPose::of(frame, q.pose, q.reverse);
                        JsonSmoothedPose { x, y, theta, reverse, kappa: q.kappa }
                    })
                    .collect()
            }),
            trajectory: outcome.driven.as_ref().map_or_else(Vec::new, |d| {
                d.trajectory.points.iter().map(|p| JsonTrajectoryPoint::of(frame, p)).collect()
            }),
            tracking: outcome.driven.as_ref().map(|d| JsonTracking::of(frame, d)),
            polyline_tracking: outcome.polyline_driven.as_ref().map(|d| JsonTracking::of(frame, d)),
        }
    }
}
