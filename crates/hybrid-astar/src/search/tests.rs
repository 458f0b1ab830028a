//! Tests of the search: whole searches on small yards and rooms.

use super::Search;
use super::config::{Motion, SearchConfig, SearchFrom};
use super::problem::{End, FailureKind, Plan, PlanFailure, Problem, SearchStats};
use super::store::KeyMap;
use super::{plan, plan_cached};
use crate::obstacle_heuristic::{CostGrid, HeuristicCache, ObstacleHeuristic, ObstacleHeuristicParams};
use kinopath_collision::CollisionChecker;
use kinopath_grid::OccupancyGrid;
use kinopath_grid::{GridSpec, Outline};
use kinopath_vehicle_model::{Point2, Pose2, Real, VehicleParams, cusps};
use kinopath_voronoi_field::FieldConfig;
use kinopath_voronoi_field::VoronoiField;
use std::collections::BinaryHeap;

/// A 40 m × 30 m yard with a wall in the middle that leaves a gap at the top.
fn yard(closed: bool) -> OccupancyGrid {
    let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 400, 300).unwrap());
    let top = if closed { 30.0 } else { 22.0 };
    grid.fill_polygon(
        &[Point2::new(19.0, 0.0), Point2::new(21.0, 0.0), Point2::new(21.0, top), Point2::new(19.0, top)],
        Outline::Conservative,
    )
    .unwrap();
    grid
}

fn solve(grid: &OccupancyGrid, start: Pose2, goal: Pose2, config: &SearchConfig) -> Result<Plan, PlanFailure> {
    let field = VoronoiField::build(grid, &FieldConfig::default()).unwrap();
    let car = VehicleParams::tpcap();
    plan(&Problem { vehicle: &car, grid, field: &field, start, goal }, config)
}

#[test]
fn a_car_across_an_aisle_a_metre_longer_than_itself_turns_round() {
    // An aisle along y, 5.7 m wide between walls (5.6 m as rasterised),
    // and the 4.69 m car across it, to be turned to drive along it: only
    // steps of an eighth of the first (12 cm) fit the turns, and every
    // refinement's full-lock step must still change the heading bin, or
    // the search closes its few states and gives up (it did, after 74
    // expansions).
    let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 80, 250).unwrap());
    for x in [(0.0, 0.3), (6.0, 8.0)] {
        let wall = [Point2::new(x.0, 0.0), Point2::new(x.1, 0.0), Point2::new(x.1, 25.0), Point2::new(x.0, 25.0)];
        grid.fill_polygon(&wall, Outline::Conservative).unwrap();
    }
    let start = Pose2::new(4.47, 8.0, std::f64::consts::PI);
    let goal = Pose2::new(3.15, 16.0, std::f64::consts::FRAC_PI_2);
    let p = solve(&grid, start, goal, &SearchConfig::default()).unwrap();
    assert!(!p.cusps.is_empty());
    assert_drivable(&grid, &p, start, goal);
}

#[test]
fn in_a_room_where_the_car_must_back_and_fill_failing_shots_back_off() {
    // A closed room 9 m × 7 m and the 4.69 m car to be turned round in
    // it: every shot fails until the car has worked its way round.
    let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 100, 80).unwrap());
    for wall in [(0.0, 0.0, 10.0, 0.5), (0.0, 7.5, 10.0, 8.0), (0.0, 0.0, 0.5, 8.0), (9.5, 0.0, 10.0, 8.0)] {
        let (x0, y0, x1, y1) = wall;
        let corners = [Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)];
        grid.fill_polygon(&corners, Outline::Conservative).unwrap();
    }
    let start = Pose2::new(3.5, 4.0, 0.0);
    let goal = Pose2::new(6.5, 4.0, std::f64::consts::PI);
    let every = SearchConfig { shot_backoff: 0, search_from: SearchFrom::Start, ..SearchConfig::default() };
    let paced = SearchConfig { search_from: SearchFrom::Start, ..SearchConfig::default() };
    let (every, paced) = (solve(&grid, start, goal, &every).unwrap(), solve(&grid, start, goal, &paced).unwrap());
    for p in [&every, &paced] {
        assert!(p.cusps.len() >= 2, "{} cusps", p.cusps.len());
        assert_drivable(&grid, p, start, goal);
    }
    // The whole room is within two turning radii of the goal: without
    // the backoff every expansion shoots (1 735 of 1 735), with it a
    // third fewer do (1 171 of 1 760).
    let (e, p) = (&every.stats, &paced.stats);
    assert_eq!(e.analytic_attempts, e.expanded);
    assert!(4 * p.analytic_attempts < 3 * p.expanded, "{} shots in {} expansions", p.analytic_attempts, p.expanded);
}

#[test]
fn finds_a_detour_that_ends_exactly_at_the_goal() {
    let grid = yard(false);
    let goal = Pose2::new(33.0, 5.0, -1.0);
    let p = solve(&grid, Pose2::new(6.0, 5.0, 0.3), goal, &SearchConfig::default()).unwrap();
    let end = p.poses.last().unwrap().pose;
    assert!(end.distance_to(&goal) < 1e-9 && end.heading_error_to(&goal) < 1e-9);
    // Around the wall: the path climbs above its top.
    assert!(p.poses.iter().any(|q| q.pose.y() > 22.0));
    assert!(p.poses.windows(2).all(|w| w[0].pose.distance_to(&w[1].pose) <= 0.1 + 1e-9));
    let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
    let car = VehicleParams::tpcap();
    let check = CollisionChecker::new(&car, &grid, &field);
    assert!(p.poses.iter().all(|q| check.pose_is_free(&q.pose)));
    assert!(p.length_m > (goal.position() - Point2::new(6.0, 5.0)).norm());
    assert!(p.cost >= p.length_m);
}

/// The analytic heuristic at `at` of a search of `config` to `goal`
/// (from the goal when `backward`) for the TPCAP car, with its cheap
/// lower bound.
fn analytic_heuristics(at: Pose2, goal: Pose2, backward: bool, config: &SearchConfig) -> (Real, Real) {
    let grid = yard(false);
    let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
    let car = VehicleParams::tpcap();
    let checker = CollisionChecker::new(&car, &grid, &field);
    let params = ObstacleHeuristicParams { clearance_m: 0.0, factor: 10, voronoi_penalty: 0.0 };
    let cells = std::sync::Arc::new(CostGrid::new(&grid, field.obstacle_distances(), &[], &params));
    let heuristic = ObstacleHeuristic::new(cells, goal.position(), at.position());
    let search = Search {
        problem: Problem { vehicle: &car, grid: &grid, field: &field, start: at, goal },
        from: if backward { End::Goal } else { End::Start },
        race: None,
        config,
        resolved: config.resolve(&car, 1e4),
        checker,
        heuristic,
        nodes: Vec::new(),
        best: KeyMap::default(),
        open: BinaryHeap::new(),
        shots: Vec::new(),
        shot_order: Vec::new(),
        stats: SearchStats::default(),
    };
    (search.h_analytic(&at), search.h_analytic_bound(&at))
}

proptest::proptest! {
    /// The cheap bound never exceeds the analytic heuristic it stands
    /// for, whichever search and heuristic (so the order of expansions
    /// is the full heuristic's), and is the heuristic itself, but for
    /// its millionth, straight ahead or on the spot.
    #[test]
    fn the_cheap_bound_is_below_the_analytic_heuristic(
        at in (-30.0..30.0_f64, -30.0..30.0_f64, -3.2..3.2_f64),
        goal in (-30.0..30.0_f64, -30.0..30.0_f64, -3.2..3.2_f64),
        backward in proptest::bool::ANY,
        which in 0..3_u8,
    ) {
        let config = match which {
            0 => SearchConfig::default(),
            1 => SearchConfig { gear_rate_heuristic_from_start: true, ..SearchConfig::default() },
            _ => SearchConfig { motion: Motion::ForwardOnly, ..SearchConfig::default() },
        };
        let backward = backward && config.motion == Motion::ForwardAndReverse;
        let (at, goal) = (Pose2::new(at.0, at.1, at.2), Pose2::new(goal.0, goal.1, goal.2));
        let (h, bound) = analytic_heuristics(at, goal, backward, &config);
        proptest::prop_assert!(bound >= 0.0 && bound < h || h == 0.0 && bound == 0.0, "{} against {}", bound, h);
        let ahead = Pose2::new(at.x() + 7.0 * at.theta().cos(), at.y() + 7.0 * at.theta().sin(), at.theta());
        let (h, bound) = analytic_heuristics(at, ahead, false, &SearchConfig::default());
        proptest::prop_assert!(bound < h && bound > h * (1.0 - 2e-6), "{} against {}", bound, h);
        let turned = Pose2::new(at.x(), at.y(), at.theta() + 1.0);
        let (h, bound) = analytic_heuristics(at, turned, false, &SearchConfig::default());
        proptest::prop_assert!(bound < h, "{} against {}", bound, h);
        // A goal micrometres away, where the words' own rounding shows.
        for near in [1e-6, 2e-7, 1e-11] {
            let close = Pose2::new(at.x() + near * goal.x().signum(), at.y() + near * 0.5, at.theta());
            let (h, bound) = analytic_heuristics(at, close, backward, &config);
            proptest::prop_assert!((0.0..=h).contains(&bound), "{} against {} at {} m", bound, h, near);
        }
    }
}

#[test]
fn the_analytic_heuristic_charges_reversing_as_the_search_does() {
    let from = Pose2::new(12.0, 10.0, 0.0);
    let behind = Pose2::new(4.0, 10.0, 0.0);
    let h = |at: Pose2, goal: Pose2, backward: bool, config: &SearchConfig| {
        analytic_heuristics(at, goal, backward, config).0
    };
    let both = SearchConfig { gear_rate_heuristic_from_start: true, ..SearchConfig::default() };
    // 8 m straight back: dear for the search from the start, which
    // reverses; the search from the goal's reverse motions are driven
    // forwards, at the plain rate.
    let back = h(from, behind, false, &both);
    assert!(back > 8.0 + 1e-6 && back <= (1.0 + both.reverse_penalty) * 8.0 + 1e-9, "{back}");
    assert!((h(from, behind, true, &both) - 8.0).abs() < 1e-9);
    // 8 m straight ahead: the search from the goal's forward motions are
    // driven in reverse, and charged; by default only that search charges.
    let defaults = SearchConfig::default();
    assert!(h(behind, from, true, &defaults) > 8.0 + 1e-6);
    assert!((h(behind, from, false, &defaults) - 8.0).abs() < 1e-9);
    assert!((h(from, behind, false, &defaults) - 8.0).abs() < 1e-9);
    // Off, the length alone, whichever search.
    let off = SearchConfig { gear_rate_heuristic_from_goal: false, ..SearchConfig::default() };
    assert!((h(behind, from, true, &off) - 8.0).abs() < 1e-9);
}

#[test]
fn forward_only_never_reverses() {
    let grid = yard(false);
    let config = SearchConfig { motion: Motion::ForwardOnly, ..SearchConfig::default() };
    let p = solve(&grid, Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 8.0, 3.0), &config).unwrap();
    assert!(p.poses.iter().all(|q| !q.reverse) && p.cusps.is_empty());
    let end = p.poses.last().unwrap().pose;
    assert!(end.distance_to(&Pose2::new(33.0, 8.0, 3.0)) < 1e-9);
}

/// Every motion of `p` goes the way its gear says, and it runs exactly
/// from `start` to `goal` on free poses.
fn assert_drivable(grid: &OccupancyGrid, p: &Plan, start: Pose2, goal: Pose2) {
    assert_eq!(p.poses.first().unwrap().pose, start);
    assert_eq!(p.poses.last().unwrap().pose, goal);
    assert_eq!(p.cusps, cusps(&p.poses));
    let field = VoronoiField::build(grid, &FieldConfig::default()).unwrap();
    let car = VehicleParams::tpcap();
    let checker = CollisionChecker::new(&car, grid, &field);
    for pair in p.poses.windows(2) {
        let (a, b) = (pair[0].pose, pair[1].pose);
        assert!(checker.pose_is_free(&b));
        let along = (b.x() - a.x()) * a.theta().cos() + (b.y() - a.y()) * a.theta().sin();
        assert!(if pair[1].reverse { along < 0.0 } else { along > 0.0 }, "{pair:?} drives against its gear");
    }
}

/// Length of `p` driven in reverse, m.
fn reversed_m(p: &Plan) -> Real {
    p.poses.windows(2).filter(|w| w[1].reverse).map(|w| w[0].pose.distance_to(&w[1].pose)).sum()
}

#[test]
fn the_search_from_the_goal_is_turned_round() {
    let grid = yard(false);
    let from_goal = SearchConfig { search_from: SearchFrom::Goal, ..SearchConfig::default() };
    // Into a bay backwards, and around the wall.
    for (start, goal) in [
        (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0)),
        (Pose2::new(6.0, 5.0, 0.0), Pose2::new(10.0, 12.0, -1.5)),
        (Pose2::new(33.0, 20.0, 3.0), Pose2::new(6.0, 5.0, 1.5)),
    ] {
        let p = solve(&grid, start, goal, &from_goal).unwrap();
        assert_eq!(p.stats.from, End::Goal);
        assert_drivable(&grid, &p, start, goal);
    }
}

#[test]
fn the_search_from_the_goal_charges_reversing_to_the_motions_driven_in_reverse() {
    let grid = yard(false);
    let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
    // Reversing dear: the vehicle drives forwards round the wall. Were the
    // penalty charged to the search's own reverse motions, the path from
    // the goal would be driven backwards.
    let config = SearchConfig { search_from: SearchFrom::Goal, reverse_penalty: 20.0, ..SearchConfig::default() };
    let p = solve(&grid, start, goal, &config).unwrap();
    assert_drivable(&grid, &p, start, goal);
    assert!(reversed_m(&p) < 0.05 * p.length_m, "{} of {} m reversed", reversed_m(&p), p.length_m);
}

#[test]
fn a_patient_search_costs_no_more_and_stops_in_time() {
    // (On a real map it passes over a first shot that reverses a long
    // way: the facade's `patience_spares_random_100_its_reversing`.)
    let grid = yard(false);
    for (start, goal) in [
        (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0)),
        (Pose2::new(6.0, 5.0, 0.3), Pose2::new(10.0, 12.0, -1.5)),
    ] {
        let with =
            |shot_patience| SearchConfig { search_from: SearchFrom::Start, shot_patience, ..SearchConfig::default() };
        let hasty = solve(&grid, start, goal, &with(0.0)).unwrap();
        for patience in [0.5, 1.0, Real::INFINITY] {
            let patient = solve(&grid, start, goal, &with(patience)).unwrap();
            assert_drivable(&grid, &patient, start, goal);
            assert!(patient.cost <= hasty.cost, "{patience}: {} against {}", patient.cost, hasty.cost);
            let limit = (1.0 + patience) * hasty.stats.expanded as Real;
            assert!(patient.stats.expanded as Real <= limit.ceil() + 1.0, "{patience}: {}", patient.stats.expanded);
        }
    }
    for bad in [-0.5, Real::NAN] {
        let error = SearchConfig { shot_patience: bad, ..SearchConfig::default() }.validate().unwrap_err().to_string();
        assert!(error.contains("shot_patience"), "{error}");
        let config = SearchConfig { shot_patience_from_goal: bad, ..SearchConfig::default() };
        assert!(config.validate().unwrap_err().to_string().contains("shot_patience_from_goal"));
    }
}

#[test]
fn the_race_takes_the_search_of_fewer_expansions_on_any_number_of_threads() {
    let grid = yard(false);
    let config = |search_from| SearchConfig { search_from, ..SearchConfig::default() };
    for (start, goal) in [
        (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0)),
        (Pose2::new(6.0, 5.0, 0.0), Pose2::new(10.0, 12.0, -1.5)),
        (Pose2::new(33.0, 20.0, 3.0), Pose2::new(6.0, 5.0, 1.5)),
    ] {
        let one = |search_from| solve(&grid, start, goal, &config(search_from)).unwrap();
        let (forward, backward) = (one(SearchFrom::Start), one(SearchFrom::Goal));
        let on = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| one(SearchFrom::Both))
        };
        let raced = on(2);
        let mut expected = if backward.stats.expanded < forward.stats.expanded { backward } else { forward };
        assert_eq!(raced.stats.from, expected.stats.from);
        assert_eq!(
            (&raced.poses, raced.cost, raced.stats.expanded),
            (&expected.poses, expected.cost, expected.stats.expanded)
        );
        expected = on(1);
        assert_eq!(
            (&raced.poses, raced.stats.expanded, raced.stats.other_expanded),
            (&expected.poses, expected.stats.expanded, expected.stats.other_expanded)
        );
    }
}

#[test]
fn queries_planned_at_once_on_one_cache_plan_as_one_at_a_time() {
    // The cells are built in a parallel loop, outside the cache's lock:
    // a thread waiting in it may take up another query on the cache.
    use rayon::prelude::*;
    let grid = yard(false);
    let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
    let car = VehicleParams::tpcap();
    let pairs: Vec<(Pose2, Pose2)> = (0..8)
        .map(|k| (Pose2::new(6.0, 4.0 + Real::from(k), 0.0), Pose2::new(33.0, 5.0 + 0.5 * Real::from(k), 0.3)))
        .collect();
    let plan_all = |cache: &HeuristicCache, parallel: bool| {
        let one = |&(start, goal): &(Pose2, Pose2)| {
            let problem = Problem { vehicle: &car, grid: &grid, field: &field, start, goal };
            plan_cached(&problem, &SearchConfig::default(), cache).unwrap()
        };
        if parallel { pairs.par_iter().map(one).collect::<Vec<_>>() } else { pairs.iter().map(one).collect() }
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let at_once = pool.install(|| plan_all(&HeuristicCache::new(), true));
    let in_turn = plan_all(&HeuristicCache::new(), false);
    for (a, b) in at_once.iter().zip(&in_turn) {
        assert_eq!((&a.poses, a.cost, a.stats.expanded), (&b.poses, b.cost, b.stats.expanded));
    }
}

#[test]
fn a_forward_only_vehicle_is_searched_from_the_start() {
    let grid = yard(false);
    let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 8.0, 3.0));
    let only = |search_from| SearchConfig { motion: Motion::ForwardOnly, search_from, ..SearchConfig::default() };
    let error = only(SearchFrom::Goal).validate().unwrap_err().to_string();
    assert!(error.contains("search_from") && error.contains("Goal"), "{error}");
    let p = solve(&grid, start, goal, &only(SearchFrom::Both)).unwrap();
    assert!(p.stats.from == End::Start && p.stats.other_expanded == 0);
    assert_eq!(p.poses, solve(&grid, start, goal, &only(SearchFrom::Start)).unwrap().poses);
}

#[test]
fn bad_poses_are_typed_outcomes() {
    let grid = yard(false);
    let kind = |start, goal| solve(&grid, start, goal, &SearchConfig::default()).unwrap_err().kind;
    let free = Pose2::new(6.0, 5.0, 0.0);
    assert!(matches!(kind(Pose2::new(18.0, 5.0, 0.0), free), FailureKind::StartInCollision { .. }));
    assert!(matches!(kind(free, Pose2::new(20.0, 5.0, 1.0)), FailureKind::GoalInCollision { .. }));
    assert!(matches!(kind(Pose2::new(0.5, 5.0, 0.0), free), FailureKind::StartOutsideMap { .. }));
    assert!(matches!(kind(free, Pose2::new(45.0, 5.0, 0.0)), FailureKind::GoalOutsideMap { .. }));
    assert!(matches!(kind(Pose2::new(f64::NAN, 5.0, 0.0), free), FailureKind::StartOutsideMap { .. }));
}

#[test]
fn a_walled_off_goal_is_reported_at_once() {
    // The 2-D heuristic is infinite where the goal cannot be reached, so
    // no successor is even queued: the search ends after the start.
    let grid = yard(true);
    let failure =
        solve(&grid, Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0), &SearchConfig::default()).unwrap_err();
    assert_eq!(failure.kind, FailureKind::Exhausted);
    assert!(failure.stats.expanded <= 2, "{}", failure.stats.expanded);
}

#[test]
fn budgets_stop_the_search_with_its_statistics() {
    let grid = yard(false);
    let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
    let tight = SearchConfig { max_expansions: Some(5), ..SearchConfig::default() };
    let failure = solve(&grid, start, goal, &tight).unwrap_err();
    assert_eq!(failure.kind, FailureKind::ExpansionLimit(5));
    assert_eq!(failure.stats.expanded, 5);
    assert!(failure.stats.generated > 0 && failure.stats.explored.len() == 5);
    // The clock starts before the heuristic: a budget the heuristic alone
    // spends stops the search before its first expansion.
    let instant = SearchConfig { time_budget_s: 1e-9, ..SearchConfig::default() };
    let failure = solve(&grid, start, goal, &instant).unwrap_err();
    assert_eq!(failure.kind, FailureKind::TimeLimit(1e-9));
    assert_eq!(failure.stats.expanded, 0);
    // A budget too long for a `Duration` is no budget, not a panic.
    let endless = SearchConfig { time_budget_s: 1e300, ..SearchConfig::default() };
    assert!(solve(&grid, start, goal, &endless).is_ok());
}

#[test]
fn a_path_longer_than_the_pose_limit_is_refused() {
    let grid = yard(false);
    let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
    let from_start = SearchConfig { search_from: SearchFrom::Start, ..SearchConfig::default() };
    let found = solve(&grid, start, goal, &from_start).unwrap();
    let limit = found.poses.len() - 1;
    let short = SearchConfig { max_path_poses: limit, ..from_start.clone() };
    let failure = solve(&grid, start, goal, &short).unwrap_err();
    assert_eq!(failure.kind, FailureKind::PathTooLong { poses: found.poses.len(), limit });
    assert_eq!(failure.stats.expanded, found.stats.expanded);
    let exact = SearchConfig { max_path_poses: found.poses.len(), ..from_start };
    assert_eq!(solve(&grid, start, goal, &exact).unwrap().poses, found.poses);
    // In the race, a path refused as too long does not win: the other
    // search's path is returned where it fits, else the refusal of the
    // search from the start.
    let both = SearchConfig { max_path_poses: limit, ..SearchConfig::default() };
    let from_goal = SearchConfig { search_from: SearchFrom::Goal, ..both.clone() };
    match (solve(&grid, start, goal, &both), solve(&grid, start, goal, &from_goal)) {
        (Ok(raced), Ok(alone)) => {
            assert!(raced.stats.from == End::Goal && raced.poses.len() <= limit);
            assert_eq!((raced.poses, raced.stats.expanded), (alone.poses, alone.stats.expanded));
        }
        (Err(raced), Err(alone)) => {
            assert!(matches!(alone.kind, FailureKind::PathTooLong { .. }));
            assert_eq!(raced.kind, FailureKind::PathTooLong { poses: found.poses.len(), limit });
        }
        (raced, alone) => panic!("the race gave {raced:?}, the search from the goal {alone:?}"),
    }
    for poses in [1, SearchConfig::MAX_PATH_POSES + 1, usize::MAX] {
        let config = SearchConfig { max_path_poses: poses, ..SearchConfig::default() };
        assert!(config.validate().unwrap_err().to_string().contains("max_path_poses"));
    }
    // The finest spacing on a path too long for it is refused by the
    // count, before a pose is made.
    let fine = SearchConfig { path_spacing_m: 1e-4, max_path_poses: 100_000, ..from_start };
    match solve(&grid, start, goal, &fine).unwrap_err().kind {
        FailureKind::PathTooLong { poses, .. } => assert!(poses > 100_000, "{poses}"),
        other => panic!("expected PathTooLong, got {other:?}"),
    }
}

#[test]
fn bad_config_names_the_field() {
    let grid = yard(false);
    let config = SearchConfig { heading_bins: 0, ..SearchConfig::default() };
    let err = solve(&grid, Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0), &config).unwrap_err();
    assert!(err.to_string().contains("heading_bins"), "{err}");
    let config = SearchConfig { reverse_penalty: f64::NAN, ..SearchConfig::default() };
    assert!(config.validate().unwrap_err().to_string().contains("reverse_penalty"));
    let config = SearchConfig { heuristic_weight: 0.5, ..SearchConfig::default() };
    assert!(config.validate().is_err());
    let config = SearchConfig { steer_reversal_penalty_m: Some(-1.0), ..SearchConfig::default() };
    assert!(config.validate().unwrap_err().to_string().contains("steer_reversal_penalty_m"));
}

/// The reversals of the wheels a path asks for, of the arcs between its
/// poses, from straight wheels.
fn steering_reversals(plan: &Plan, car: &VehicleParams) -> usize {
    let kappas = plan.poses.windows(2).map(|w| {
        let sign = if w[1].reverse { -1.0 } else { 1.0 };
        sign * kinopath_vehicle_model::arc_curvature(&w[0].pose, &w[1].pose)
    });
    kinopath_vehicle_model::SteeringReversals::of_curvatures_from_straight(kappas, car.wheelbase_m(), 0.01)
}

#[test]
fn turning_the_wheels_back_is_charged() {
    // Round the end of a wall to the far side of the yard: without the
    // charge the search wanders between its steering angles; with it
    // (the default) the path asks the wheels to turn back less often
    // (4 times against 8).
    let grid = yard(false);
    let car = VehicleParams::tpcap();
    let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
    let free = SearchConfig { steer_reversal_penalty_m: Some(0.0), ..SearchConfig::default() };
    let wandering = solve(&grid, start, goal, &free).unwrap();
    let charged = solve(&grid, start, goal, &SearchConfig::default()).unwrap();
    let (w, c) = (steering_reversals(&wandering, &car), steering_reversals(&charged, &car));
    assert!(c < w, "{c} reversals charged, {w} without");
}

#[test]
fn the_default_expansion_limit_scales_with_the_free_area_and_the_cells() {
    let car = VehicleParams::tpcap();
    let config = SearchConfig::default();
    // A 20 m × 20 m yard at cells of a third of the car's width, 72 bins,
    // two gears: 2 × 400 / 0.647² × 144 ≈ 275 k expansions.
    let mut small = config.resolve(&car, 400.0);
    let states = 400.0 / small.cell_m.powi(2) * 72.0 * 2.0;
    assert_eq!(small.max_expansions, (2.0 * states) as usize);
    assert!(small.max_expansions < SearchConfig::DEFAULT_MAX_EXPANSIONS);
    // A refinement's cells are half as large: four times the states, capped.
    small.refine_for(&config);
    assert_eq!(small.max_expansions, SearchConfig::DEFAULT_MAX_EXPANSIONS);
    let forward = SearchConfig { motion: Motion::ForwardOnly, ..config.clone() }.resolve(&car, 100.0);
    assert_eq!(forward.max_expansions, (2.0 * 100.0 / forward.cell_m.powi(2) * 72.0) as usize);
    assert_eq!(config.resolve(&car, 1e9).max_expansions, SearchConfig::DEFAULT_MAX_EXPANSIONS);
    assert_eq!(config.resolve(&car, 0.0).max_expansions, 1);
    // A limit given is kept, on every round.
    let given = SearchConfig { max_expansions: Some(1234), ..config };
    let mut resolved = given.resolve(&car, 1e9);
    resolved.refine_for(&given);
    assert_eq!(resolved.max_expansions, 1234);
}

#[test]
fn a_cache_handed_another_grid_builds_its_cells_anew() {
    // The open yard, then the same yard with its gap closed, on one
    // cache: the second query must not route by the first's cells.
    let car = VehicleParams::tpcap();
    let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
    let config = SearchConfig { search_from: SearchFrom::Start, ..SearchConfig::default() };
    let cache = HeuristicCache::new();
    let run = |grid: &OccupancyGrid, cache: &HeuristicCache| {
        let field = VoronoiField::build(grid, &FieldConfig::default()).unwrap();
        plan_cached(&Problem { vehicle: &car, grid, field: &field, start, goal }, &config, cache)
    };
    let (open, closed) = (yard(false), yard(true));
    let outcome = |r: Result<Plan, PlanFailure>| r.map(|p| p.poses).map_err(|f| (f.kind, f.stats.expanded));
    // The closed yard's cells shut the way; the open yard must not be
    // judged by them, nor the closed yard by the open one's.
    assert!(run(&closed, &cache).is_err(), "the closed yard has no way through");
    let shared = outcome(run(&open, &cache));
    assert!(shared.is_ok(), "{shared:?}");
    assert_eq!(shared, outcome(run(&open, &HeuristicCache::new())));
    assert_eq!(outcome(run(&closed, &cache)), outcome(run(&closed, &HeuristicCache::new())));
}

#[test]
fn a_field_of_another_grid_is_refused() {
    // The wall of the yard, with the field of an empty yard of the same
    // size: the search would pass through the wall.
    let walled = yard(true);
    let empty = OccupancyGrid::new_free(*walled.spec());
    let car = VehicleParams::tpcap();
    let (start, goal) = (Pose2::new(6.0, 15.0, 0.0), Pose2::new(33.0, 15.0, 0.0));
    let config = SearchConfig::default();
    let stale = VoronoiField::build(&empty, &FieldConfig::default()).unwrap();
    let refused = plan(&Problem { vehicle: &car, grid: &walled, field: &stale, start, goal }, &config).unwrap_err();
    assert_eq!(refused.kind, FailureKind::FieldOfAnotherGrid);
    // Nor a field of the grid before one cell changed.
    let mut edited = empty.clone();
    edited.fill_span_signed(20, 20, 20);
    let refused = plan(&Problem { vehicle: &car, grid: &edited, field: &stale, start, goal }, &config).unwrap_err();
    assert_eq!(refused.kind, FailureKind::FieldOfAnotherGrid);
    // The field of the walled grid itself is taken: the wall is closed.
    let own = VoronoiField::build(&walled, &FieldConfig::default()).unwrap();
    let closed = plan(&Problem { vehicle: &car, grid: &walled, field: &own, start, goal }, &config);
    assert!(!matches!(closed, Err(PlanFailure { kind: FailureKind::FieldOfAnotherGrid, .. })));
}

#[test]
fn a_failure_is_small_enough_to_return() {
    // Under clippy's `result_large_err` threshold of 128 bytes, whatever the
    // statistics hold: they are boxed.
    assert!(std::mem::size_of::<PlanFailure>() <= 128, "{} bytes", std::mem::size_of::<PlanFailure>());
    let failure = PlanFailure::from(FailureKind::Exhausted);
    assert_eq!((failure.kind, *failure.stats), (FailureKind::Exhausted, SearchStats::default()));
}
