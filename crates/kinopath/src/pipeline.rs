//! The pipeline over a [`World`]: Voronoi field, Hybrid A*, smoothing, the
//! speed profile and a simulated drive of the smoothed path and of the raw
//! polyline, with the wall time of each stage. The report `kinopath plan`
//! writes as `plan.json` is [`crate::report`]'s.
//!
//! [`run`] does it all once. A [`Planner`] keeps the field of its world, so
//! planning again on the same map to another start or goal redoes only the
//! heuristic, the search and what follows them. Each stage runs in a
//! `tracing` span at debug level (`RUST_LOG=kinopath=debug kinopath plan …`).
//!
//! An [`Outcome`] is in the world's working frame (`world.map.frame`, the
//! input's own unless the map lies far from the origin); the report
//! (`report::PlanJson`) is in the input's.

use crate::geometry::ExactObstacles;
use crate::scenario::MapSource;
use crate::scenario::World;
use kinopath_collision::CollisionChecker;
use kinopath_grid::{GridError, GridSpec, OccupancyGrid};
use kinopath_hybrid_astar::obstacle_heuristic::HeuristicCache;
use kinopath_hybrid_astar::pocket::{self, Escape};
use kinopath_hybrid_astar::{
    FailureKind, PathPose, Plan, PlanFailure, Problem, SearchConfig, SearchStats, driven_backwards, plan_cached,
};
use kinopath_smoother::{SmoothError, Smoothed, smooth};
use kinopath_tracker::{Drive, TrackError, TrackerConfig, track};
use kinopath_vehicle_model::{Footprint, PlacedPose, Pose2, Real, VehicleError};
use kinopath_velocity_profile::{PathPoint, ProfileConfig, ProfileError, Trajectory, profile};
use kinopath_voronoi_field::{FieldError, UpdateStats, VoronoiField};
use serde::Serialize;
use std::borrow::Cow;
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
    /// planned to its exit, and the found path ends with its strokes.
    pub escape: Option<Escape>,
    /// The way out of the start's pocket, when the start was in one, as
    /// [`pocket::escape`] gives it (driven from its exit into the start): the
    /// search planned from its exit, and the found path begins with its
    /// strokes driven outwards, each in the other gear.
    pub start_escape: Option<Escape>,
    /// The path with what followed it, or why there is none.
    pub result: Result<Found, PlanFailure>,
    /// Wall time of each stage.
    pub timings: Timings,
}

/// A path found, smoothed, profiled and driven.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    /// The search's path, pocket strokes joined.
    pub plan: Plan,
    /// The smoothed path.
    pub smoothed: Smoothed,
    /// The smoothed path profiled and driven.
    pub driven: Driven,
    /// The search's raw polyline profiled and driven (the paper's Table 2
    /// compares the two).
    pub polyline_driven: Driven,
}

impl Outcome {
    /// The path and what followed it, when one was found.
    #[must_use]
    pub fn found(&self) -> Option<&Found> {
        self.result.as_ref().ok()
    }

    /// The search statistics, found or not.
    #[must_use]
    pub fn stats(&self) -> &SearchStats {
        match &self.result {
            Ok(found) => &found.plan.stats,
            Err(failure) => &failure.stats,
        }
    }

    /// A short machine-readable name for how the search ended: `found`, or
    /// why no path was (`no_path`, `time_limit`, …).
    #[must_use]
    pub fn status(&self) -> &'static str {
        status_of(&self.result)
    }
}

/// Why the pipeline could not run (as opposed to finding no path).
///
/// Every lower crate's error converts into it (`From`), so `?` works in code
/// that runs the stages itself: [`VehicleError`], [`GridError`],
/// [`FieldError`], [`PlanFailure`] (and a bare [`FailureKind`], as
/// `SearchConfig::validate` gives it), [`SmoothError`], [`ProfileError`] and
/// [`TrackError`]. [`run`] and [`Planner`] give no `Vehicle`, `Grid` or
/// `Search` error themselves: a [`World`] has a valid vehicle and grid, and
/// a search that finds no path is an [`Outcome`], not an error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The vehicle's specification is invalid.
    #[error("vehicle: {0}")]
    Vehicle(#[from] VehicleError),
    /// The grid cannot be made or drawn on.
    #[error("grid: {0}")]
    Grid(#[from] GridError),
    /// The Voronoi field could not be built.
    #[error("voronoi field: {0}")]
    Field(#[from] FieldError),
    /// The search found no path, or refused its problem or settings.
    #[error("search: {0}")]
    Search(#[from] PlanFailure),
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

/// A search refused before it ran, with empty statistics.
impl From<FailureKind> for PipelineError {
    fn from(kind: FailureKind) -> Self {
        PipelineError::Search(PlanFailure::from(kind))
    }
}

impl PipelineError {
    /// Whether the error is a property of the input, not a fault of the
    /// planner: a grid too large for the field, a smoothed path longer
    /// than the settings allow, an invalid vehicle or grid, or a search
    /// that found no path. The command line exits with 2 on these (bad
    /// input) and with 3 on the others.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            PipelineError::Vehicle(_)
                | PipelineError::Grid(_)
                | PipelineError::Search(_)
                | PipelineError::Field(FieldError::GridTooLarge { .. })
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

impl Timings {
    /// Each stage's name and time, s, in the order the pipeline runs them
    /// (without the total), for reports that list them.
    #[must_use]
    pub fn stages(&self) -> [(&'static str, Real); 7] {
        [
            ("field", self.field),
            ("pocket", self.pocket),
            ("heuristic", self.heuristic),
            ("search", self.search),
            ("smoothing", self.smoothing),
            ("profile", self.profile),
            ("tracking", self.tracking),
        ]
    }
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
    /// Borrowed ([`Planner::new`]) or owned ([`Planner::owned`]).
    world: Cow<'w, World>,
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
        Self::over(Cow::Borrowed(world))
    }

    /// Builds the Voronoi field of `world` and keeps the world: a planner
    /// that borrows nothing, to store or hand to another thread.
    pub fn owned(world: World) -> Result<Planner<'static>, PipelineError> {
        Planner::over(Cow::Owned(world))
    }

    fn over(world: Cow<'w, World>) -> Result<Self, PipelineError> {
        let _span = debug_span!("field").entered();
        let t = Instant::now();
        let field = Arc::new(world.voronoi_field()?);
        let field_time_s = t.elapsed().as_secs_f64();
        debug!(ms = field_time_s * 1e3, obstacles = field.obstacle_count(), "field built");
        Ok(Self { world, edited: false, field, field_time_s, heuristics: HeuristicCache::new() })
    }

    /// The world planned in.
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Seconds the field took to build.
    #[must_use]
    pub fn field_time_s(&self) -> Real {
        self.field_time_s
    }

    /// The field, shared with every outcome.
    #[must_use]
    pub fn field(&self) -> &VoronoiField {
        &self.field
    }

    /// The field, shared: kept as it is by its holder when
    /// [`Planner::update_grid`] later changes the planner's.
    #[must_use]
    pub fn shared_field(&self) -> Arc<VoronoiField> {
        Arc::clone(&self.field)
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
        let world = &*self.world;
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
            let mut search = settings.search.clone();
            search.time_budget_s = search.time_budget_s.min(budget_left);
            if budget_left > 0.0 {
                plan_cached(&problem, &search, &self.heuristics)
            } else {
                // The pocket search spent the whole budget.
                Err(PlanFailure::from(FailureKind::TimeLimit(budget)))
            }
        };
        // The goal's strokes are joined after the path, then the start's before it.
        let switch_m = settings.search.switch_penalty_for(&world.vehicle);
        for (escape, join) in [(&escape, join_escape as Join), (&start_escape, join_start_escape)] {
            if let (Ok(plan), Some(escape)) = (&mut result, escape)
                && let Err(kind) = join(plan, escape, &settings.search, switch_m)
            {
                result = Err(PlanFailure::new(kind, plan.stats.clone()));
            }
        }
        let stats = match &result {
            Ok(plan) => &plan.stats,
            Err(failure) => &failure.stats,
        };
        debug!(
            heuristic_ms = stats.heuristic_time.as_secs_f64() * 1e3,
            search_ms = stats.search_time.as_secs_f64() * 1e3,
            expanded = stats.expanded,
            status = status_of(&result),
            "searched"
        );
        let mut timings = Timings {
            pocket: pocket_time_s,
            heuristic: stats.heuristic_time.as_secs_f64(),
            search: stats.search_time.as_secs_f64(),
            ..Timings::default()
        };
        let result = match result {
            Ok(plan) => Ok(self.finish(plan, t, &mut timings)?),
            Err(failure) => Err(failure),
        };
        timings.total = t.elapsed().as_secs_f64();
        Ok(Outcome { field: Arc::clone(&self.field), start, goal, escape, start_escape, result, timings })
    }

    /// Smooths, profiles and drives the path `plan` of a query begun at `t`,
    /// timing the stages in `timings`.
    fn finish(&self, plan: Plan, t: Instant, timings: &mut Timings) -> Result<Found, PipelineError> {
        let world = &*self.world;
        let settings = &world.scenario.planner;
        let budget = settings.query_budget_s;
        let smoothed = {
            let _span = debug_span!("smoothing").entered();
            let left = (budget - t.elapsed().as_secs_f64()).max(0.0);
            let mut smoother = settings.smoother.clone();
            smoother.time_budget_s = Some(smoother.time_budget_s.map_or(left, |own| own.min(left)));
            let problem =
                kinopath_smoother::Problem { grid: self.grid(), ..smoothing_problem(world, &self.field, &plan.poses) };
            smooth(&problem, &smoother)?
        };
        timings.smoothing = smoothed.stats.time.as_secs_f64();
        debug!(ms = timings.smoothing * 1e3, iterations = smoothed.stats.iterations, "smoothed");
        let paths = [smoothed_points(&smoothed), polyline_points(&plan)];
        let [a, b] = paths.map(|path| drive_timed(world, &path, &settings.profile, &settings.tracker));
        let (a, b) = (a?, b?);
        timings.profile = a.1 + b.1;
        timings.tracking = a.2 + b.2;
        debug!(profile_ms = timings.profile * 1e3, tracking_ms = timings.tracking * 1e3, "profiled and driven");
        Ok(Found { plan, smoothed, driven: a.0, polyline_driven: b.0 })
    }

    /// Whether `goal` (or a start: any pose) is in a pocket (and the
    /// scenario allows the escape), so that the way out was searched for, and
    /// that way when one was found, driven from its exit into the pose. Only
    /// a goal wholly on the map is looked at. The strokes are checked against
    /// the obstacles as given, or on an occupancy image against its cells
    /// exactly ([`CollisionChecker::grid_clearance_m`]); a start or goal
    /// nearer an obstacle than the search's sweep margin is always in one.
    fn escape(&self, checker: &CollisionChecker<'_>, goal: &Pose2) -> (bool, Option<Escape>) {
        let (world, settings) = (&*self.world, &self.world.scenario.planner);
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

/// A short machine-readable name for how a search ended, found or not.
fn status_of<T>(result: &Result<T, PlanFailure>) -> &'static str {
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
