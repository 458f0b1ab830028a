//! The race of the two ends: the searches from the start and from the goal, run side by side, the first to finish winning.

use super::assemble::turned_round;
use super::config::{Motion, SearchConfig, SearchFrom};
use super::problem::{End, FailureKind, Plan, PlanFailure, Problem, SearchStats};
use super::store::KeyMap;
use super::{Halt, Race, Search};
use crate::obstacle_heuristic::{CellsSource, CostGrid, HeuristicCache, ObstacleHeuristic, ObstacleHeuristicParams};
use kinopath_collision::CollisionChecker;
use kinopath_vehicle_model::{Pose2, Real};
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;
use std::time::Instant;

/// Plans a path from `problem.start` to exactly `problem.goal`.
///
/// Each call builds the obstacle heuristic's cells over the whole map
/// again, a pass linear in the map's cells (about 146 M instructions on a
/// 2000 × 2000 map, as much as a typical query's search there): to plan several
/// queries on one map, keep a [`HeuristicCache`] and call [`plan_cached`].
pub fn plan(problem: &Problem<'_>, config: &SearchConfig) -> Result<Plan, PlanFailure> {
    plan_cached(problem, config, &HeuristicCache::new())
}

/// [`plan`], with the obstacle heuristics kept in `cache` from query to
/// query: the heuristic's cells are built once, at the first query, and a
/// query to a goal planned to before, on the same map, grows that goal's
/// heuristic further instead of starting it again. A query of another grid
/// (or the same one changed), field configuration or vehicle builds new
/// cells, so the cache is never stale; it pays on one map and vehicle.
///
/// Refused with [`FailureKind::FieldOfAnotherGrid`] when `problem.field` was
/// not built from `problem.grid` as it is now.
pub fn plan_cached(problem: &Problem<'_>, config: &SearchConfig, cache: &HeuristicCache) -> Result<Plan, PlanFailure> {
    let fail = PlanFailure::new;
    config.validate().map_err(|k| fail(k, SearchStats::default()))?;
    if !problem.field.is_of(problem.grid) {
        return Err(fail(FailureKind::FieldOfAnotherGrid, SearchStats::default()));
    }
    let grid_fingerprint = problem.grid.fingerprint();
    let checker = CollisionChecker::new(problem.vehicle, problem.grid, problem.field);
    let (start, goal) = (problem.start, problem.goal);
    let off_map = |p: &Pose2| !checker.footprint_on_grid(p);
    if off_map(&start) {
        return Err(fail(FailureKind::StartOutsideMap { x: start.x(), y: start.y() }, SearchStats::default()));
    }
    if off_map(&goal) {
        return Err(fail(FailureKind::GoalOutsideMap { x: goal.x(), y: goal.y() }, SearchStats::default()));
    }
    if !checker.pose_is_free(&start) {
        return Err(fail(FailureKind::StartInCollision { x: start.x(), y: start.y() }, SearchStats::default()));
    }
    if !checker.pose_is_free(&goal) {
        return Err(fail(FailureKind::GoalInCollision { x: goal.x(), y: goal.y() }, SearchStats::default()));
    }
    let started = Instant::now();
    // The heuristic's cells serve both ends: built here, before the race,
    // their build has the query's threads to itself.
    let source = CellsSource { grid_fingerprint, field: *problem.field.config() };
    let heuristics = Heuristics { cells: heuristic_cells(problem, config, &checker, cache, &source), cache };
    let cells_time = started.elapsed();
    let one = |from, race| search_one(problem, config, &checker, started, from, race, &heuristics);
    let (outcome, other_expanded) = match (config.search_from, config.motion) {
        (SearchFrom::Start, _) | (SearchFrom::Both, Motion::ForwardOnly) => (one(End::Start, None), 0),
        (SearchFrom::Goal, _) => (one(End::Goal, None), 0),
        (SearchFrom::Both, Motion::ForwardAndReverse) => {
            let race = Race { found_after: [AtomicUsize::new(usize::MAX), AtomicUsize::new(usize::MAX)] };
            let (forward, backward) = rayon::join(|| one(End::Start, Some(&race)), || one(End::Goal, Some(&race)));
            race_winner(&race, forward, backward)
        }
    };
    match outcome {
        Ok(mut found) => {
            found.stats.other_expanded = other_expanded;
            found.stats.heuristic_time += cells_time;
            Ok(found)
        }
        Err((Halt::Failed(kind), mut stats)) => {
            stats.other_expanded = other_expanded;
            stats.heuristic_time += cells_time;
            Err(PlanFailure { kind, stats })
        }
        // Only a search that lost to a found path is outrun, and then the
        // found path is the outcome.
        Err((Halt::Outrun, stats)) => Err(PlanFailure { kind: FailureKind::Exhausted, stats }),
    }
}

/// One search's outcome: its path, or why it stopped and what it had done
/// (boxed, as in [`PlanFailure`]).
pub(super) type Outcome = Result<Plan, (Halt, Box<SearchStats>)>;

/// The outcome of [`SearchFrom::Both`] and the expansions of the other search:
/// the path of fewer expansions (the one from the start on a tie), else the
/// failure of the search from the start. The other's expansions are counted
/// up to where it could no longer win, so the count does not depend on how
/// far it got before it saw that.
pub(super) fn race_winner(race: &Race, forward: Outcome, backward: Outcome) -> (Outcome, usize) {
    let expanded = |o: &Outcome| match o {
        Ok(p) => p.stats.expanded,
        Err((_, stats)) => stats.expanded,
    };
    let (f, b) = (expanded(&forward), expanded(&backward));
    let backward_wins = match (&forward, &backward) {
        (Ok(_), Ok(_)) => b < f,
        (Err(_), Ok(_)) | (Err((Halt::Outrun, _)), Err(_)) => true,
        (Ok(_) | Err(_), Err(_)) => false,
    };
    if backward_wins { (backward, f.min(race.limit(End::Start))) } else { (forward, b.min(race.limit(End::Goal))) }
}

/// The search from one end, refinements included; a path found from the goal
/// is returned turned round, from the start.
pub(super) fn search_one(
    problem: &Problem<'_>,
    config: &SearchConfig,
    checker: &CollisionChecker<'_>,
    started: Instant,
    from: End,
    race: Option<&Race>,
    heuristics: &Heuristics<'_>,
) -> Outcome {
    let seen =
        if from == End::Goal { Problem { start: problem.goal, goal: problem.start, ..*problem } } else { *problem };
    let t = Instant::now();
    let heuristic = obstacle_heuristic(&seen, checker, heuristics);
    let mut stats = SearchStats { heuristic_time: t.elapsed(), from, ..SearchStats::default() };
    let settled_before = heuristic.settled();
    let t = Instant::now();
    let free_area_m2 = seen.grid.free_count() as Real * seen.grid.spec().resolution_m().powi(2);
    let mut resolved = config.resolve(seen.vehicle, free_area_m2);
    let mut heuristic = Some(heuristic);
    let mut round = 0;
    loop {
        let mut search = Search {
            problem: seen,
            from,
            race,
            config,
            resolved: resolved.clone(),
            checker: checker.clone(),
            heuristic: heuristic.take().expect("the heuristic is handed back after every round"),
            nodes: Vec::new(),
            best: KeyMap::default(),
            open: BinaryHeap::new(),
            shots: Vec::new(),
            shot_order: Vec::new(),
            // The expansion limit is shared by the rounds.
            stats: SearchStats { expanded: stats.expanded, ..SearchStats::default() },
        };
        let outcome = search.run(started);
        stats.expanded = search.stats.expanded;
        stats.generated += search.stats.generated;
        stats.analytic_attempts += search.stats.analytic_attempts;
        stats.explored.append(&mut search.stats.explored);
        stats.search_time = t.elapsed();
        stats.heuristic_cells = search.heuristic.settled() - settled_before;
        match outcome {
            Ok((node, shot)) => {
                // Counted before a pose is made: a fine spacing on a long
                // path would otherwise allocate without bound.
                let poses = search.pose_count(node, &shot);
                if poses > config.max_path_poses {
                    heuristics.cache.put(search.heuristic);
                    let kind = FailureKind::PathTooLong { poses, limit: config.max_path_poses };
                    return Err((Halt::Failed(kind), Box::new(stats)));
                }
                let found = search.assemble(node, &shot, stats);
                heuristics.cache.put(search.heuristic);
                debug_assert_eq!(found.poses.len(), poses);
                // Only a path that is returned counts in the race.
                if let Some(race) = race {
                    race.finish(from, found.stats.expanded);
                }
                return Ok(if from == End::Goal { turned_round(found, problem) } else { found });
            }
            Err(Halt::Failed(FailureKind::Exhausted)) if round < config.refinements => {
                round += 1;
                resolved.refine_for(config);
                heuristic = Some(search.heuristic);
            }
            Err(halt) => {
                heuristics.cache.put(search.heuristic);
                return Err((halt, Box::new(stats)));
            }
        }
    }
}

/// A query's obstacle heuristics: the cache they are kept in, and the
/// cells of its map, which both ends search over.
pub(super) struct Heuristics<'a> {
    pub(super) cells: Arc<CostGrid>,
    pub(super) cache: &'a HeuristicCache,
}

/// The obstacle heuristic of `seen`'s goal, heading for its start: the one
/// the cache keeps for that goal, or a new one over the cells.
pub(super) fn obstacle_heuristic(
    seen: &Problem<'_>,
    checker: &CollisionChecker<'_>,
    heuristics: &Heuristics<'_>,
) -> ObstacleHeuristic {
    let footprint = checker.footprint();
    let (goal, start) = (footprint.centre_at(&seen.goal), footprint.centre_at(&seen.start));
    match heuristics.cache.take(&heuristics.cells, goal) {
        Some(mut kept) => {
            kept.head_for(start);
            kept
        }
        None => ObstacleHeuristic::new(Arc::clone(&heuristics.cells), goal, start),
    }
}

/// The obstacle heuristic's cells for `problem`'s map and vehicle: the ones
/// `cache` keeps, or new ones (then kept).
pub(super) fn heuristic_cells(
    problem: &Problem<'_>,
    config: &SearchConfig,
    checker: &CollisionChecker<'_>,
    cache: &HeuristicCache,
    source: &CellsSource,
) -> Arc<CostGrid> {
    let footprint = checker.footprint();
    let resolution = problem.grid.spec().resolution_m();
    let factor = config.heuristic_cell_m.map_or_else(
        || ObstacleHeuristicParams::wall_keeping_factor(footprint.width_m(), resolution),
        |cell| (cell / resolution).round().max(1.0) as usize,
    );
    let params = ObstacleHeuristicParams {
        clearance_m: footprint.inscribed_radius_m(),
        factor,
        voronoi_penalty: config.voronoi_penalty,
    };
    cache.cells(&params, source, || {
        CostGrid::new(problem.grid, problem.field.obstacle_distances(), problem.field.field_values(), &params)
    })
}
