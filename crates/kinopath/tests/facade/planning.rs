//! Planning on the committed scenes, every pose checked against the obstacles
//! as given with parry, independently of the grid the planner used.

use super::clearance;
use kinopath::load::{self, LoadOptions};
use kinopath::pipeline;
use kinopath::smoother::CURVATURE_ROUNDING;
use kinopath::vehicle_model::Footprint;

/// Plans `source` and checks the path: found, collision-free by the exact
/// polygon test, ending exactly at the goal, poses at most 0.1 m apart.
/// Returns the number of cusps.
fn plan_and_check(source: &str) -> usize {
    let world = load::load_world(source, &LoadOptions::default()).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    let plan = match &outcome.result {
        Ok(found) => &found.plan,
        Err(f) => panic!("{source}: {} after {} expansions", f.kind, f.stats.expanded),
    };
    let fp = Footprint::of(&world.vehicle);
    for (i, p) in plan.poses.iter().enumerate() {
        let c = clearance(&world.map.obstacles, &fp, &p.pose);
        assert!(c > 0.0, "{source}: pose {i} {:?} touches an obstacle", p.pose);
    }
    for w in plan.poses.windows(2) {
        assert!(w[0].pose.distance_to(&w[1].pose) <= 0.1 + 1e-9, "{source}: poses too far apart");
    }
    let end = plan.poses.last().unwrap().pose;
    assert!(
        end.distance_to(&world.goal) < 1e-6 && end.heading_error_to(&world.goal) < 1e-6,
        "{source}: ends at {end:?}"
    );
    assert_eq!(plan.poses[0].pose, world.start);
    check_smoothed(source, &world, &outcome);
    plan.cusps.len()
}

/// The smoothed path: every pose clear of the obstacles as given (parry),
/// the ends and every cusp exactly where the search put them, no curvature
/// beyond the vehicle's, and the objective not raised.
fn check_smoothed(source: &str, world: &kinopath::World, outcome: &pipeline::Outcome) {
    let found = outcome.found().expect("a path was found");
    let (plan, smoothed) = (&found.plan, &found.smoothed);
    let fp = Footprint::of(&world.vehicle);
    for (i, p) in smoothed.poses.iter().enumerate() {
        let c = clearance(&world.map.obstacles, &fp, &p.pose);
        assert!(c > 0.0, "{source}: smoothed pose {i} {:?} touches an obstacle", p.pose);
        assert!(
            p.kappa.abs() <= world.vehicle.kappa_max() * (1.0 + CURVATURE_ROUNDING),
            "{source}: pose {i} curvature {}",
            p.kappa
        );
    }
    assert_eq!(smoothed.poses[0].pose, plan.poses[0].pose);
    assert_eq!(smoothed.poses.last().unwrap().pose, plan.poses.last().unwrap().pose);
    assert_eq!(smoothed.cusps.len(), plan.cusps.len(), "{source}: cusps");
    for (&s, &r) in smoothed.cusps.iter().zip(&plan.cusps) {
        assert_eq!(smoothed.poses[s].pose, plan.poses[r].pose, "{source}: a cusp moved");
    }
    let stats = &smoothed.stats;
    assert!(stats.objective_after <= stats.objective_before, "{source}: objective rose");
    let floor = world.scenario.planner.smoother.clearance_floor_m.min(stats.before.min_clearance_m);
    assert!(stats.after.min_clearance_m >= floor - 0.01, "{source}: nearer to obstacles: {stats:?}");
    assert!(
        stats.after.max_curvature
            <= stats.before.max_curvature.max(world.vehicle.kappa_max()) * (1.0 + CURVATURE_ROUNDING)
    );
}

#[test]
fn smoothing_moves_random_scenes_away_from_obstacles() {
    // The paper's point: the smoothed path keeps to the middle of free space
    // and bends less than the search's chain of arcs.
    let world = load::load_world("random-100:1", &LoadOptions::default()).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    let stats = &outcome.found().unwrap().smoothed.stats;
    assert!(stats.after.min_clearance_m > 2.0 * stats.before.min_clearance_m, "{stats:?}");
    assert!(stats.after.max_curvature < 0.8 * stats.before.max_curvature, "{stats:?}");
    assert!(stats.objective_after < 0.1 * stats.objective_before, "{stats:?}");
}

#[test]
fn parking_is_entered_in_reverse() {
    let world = load::load_world("parking", &LoadOptions::default()).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    let plan = &outcome.found().unwrap().plan;
    // The last stretch into the bay is driven in reverse.
    assert!(plan.poses.last().unwrap().reverse, "the bus must back into the bay");
    assert!(!plan.cusps.is_empty());
    plan_and_check("parking");
}

#[test]
fn random_scenes_are_solved_without_collision() {
    for seed in [1, 2, 3] {
        plan_and_check(&format!("random-100:{seed}"));
    }
}

#[test]
fn replanning_reuses_the_field_and_plans_the_same() {
    // Planning again on the same map to another goal, on the kept field: the
    // same answer as planning that scenario from scratch.
    let world = load::load_world("parking", &LoadOptions::default()).unwrap();
    let planner = pipeline::Planner::new(&world).unwrap();
    let goal = kinopath::vehicle_model::Pose2::new(50.0, 20.0, 0.0);
    let again = planner.plan(world.start, goal).unwrap();
    let options = LoadOptions::default().with_goal(goal);
    let fresh = pipeline::run(&load::load_world("parking", &options).unwrap()).unwrap();
    let (a, b) = (again.found().unwrap(), fresh.found().unwrap());
    assert_eq!(a.plan.poses, b.plan.poses);
    assert_eq!(a.smoothed.poses, b.smoothed.poses);
    assert!(a.plan.poses.last().unwrap().pose.distance_to(&goal) < 1e-9);
    assert!(a.driven.drive.metrics.reached_goal);
}

#[test]
fn the_query_budget_bounds_the_search_below_its_own() {
    // The search stops at the sooner of its own budget and the query's.
    let mut world = load::load_world("parking", &LoadOptions::default()).unwrap();
    world.scenario.planner.query_budget_s = 1e-6;
    let outcome = pipeline::run(&world).unwrap();
    let failure = outcome.result.as_ref().unwrap_err();
    assert_eq!(failure.kind, kinopath::hybrid_astar::FailureKind::TimeLimit(1e-6));
    assert_eq!(outcome.status(), "time_limit");
    assert!(outcome.found().is_none() && outcome.timings.smoothing == 0.0);
    world.scenario.planner.query_budget_s = 0.0;
    let refused = world.scenario.validate().unwrap_err().to_string();
    assert!(refused.contains("planner.query_budget_s") && refused.contains('0'), "{refused}");
}

#[test]
fn a_start_in_a_tight_pocket_is_backed_out_of() {
    // TPCAP case 20 starts 0.15 m from its obstacles: the path backs out
    // and reaches the goal, clear of every polygon. (That refinements find
    // what the first cells cannot is the search's own aisle test.)
    let cusps = plan_and_check(&super::fixture("tpcap/Case20.csv"));
    assert!(cusps >= 1);
}

/// TPCAP case `case` turned by `degrees` about its start (mirrored first
/// across the start's x axis when `mirror`), written as a TPCAP file: the same
/// problem in another frame, with the polygons wound the other way when
/// mirrored.
fn turned_case(case: usize, degrees: f64, mirror: bool) -> String {
    let text = std::fs::read_to_string(super::fixtures().join(format!("tpcap/Case{case}.csv"))).unwrap();
    let v: Vec<f64> = text.trim().split(',').map(|t| t.trim().parse().unwrap()).collect();
    let (s, c) = degrees.to_radians().sin_cos();
    let (ox, oy) = (v[0], v[1]);
    let flip = if mirror { -1.0 } else { 1.0 };
    let place = |x: f64, y: f64| {
        let (dx, dy) = (x - ox, flip * (y - oy));
        (ox + c * dx - s * dy, oy + s * dx + c * dy)
    };
    let mut w = v.clone();
    for pose in [0, 3] {
        (w[pose], w[pose + 1]) = place(v[pose], v[pose + 1]);
        w[pose + 2] = flip * v[pose + 2] + degrees.to_radians();
    }
    let m = v[6] as usize;
    let first = 7 + m;
    for k in 0..v[7..first].iter().map(|&n| n as usize).sum::<usize>() {
        (w[first + 2 * k], w[first + 2 * k + 1]) = place(v[first + 2 * k], v[first + 2 * k + 1]);
    }
    let line = w.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
    super::scratch("turned", &format!("Case{case}_{degrees}_{mirror}.csv"), line.as_bytes())
}

#[test]
fn every_bay_of_the_depot_is_backed_into() {
    // The depot with each of its 24 bays in turn the empty one (either row,
    // from the entrance to the far wall): every one is reached exactly,
    // entered in reverse, clear of every box and wall as given.
    for bay in 0..24 {
        let source = format!("parking:{bay}");
        let cusps = plan_and_check(&source);
        assert!(cusps >= 1, "{source}: no change of gear");
        let world = load::load_world(&source, &LoadOptions::default()).unwrap();
        let outcome = pipeline::run(&world).unwrap();
        assert!(outcome.found().unwrap().plan.poses.last().unwrap().reverse, "{source}: a bay entered nose first");
        let goal = world.goal;
        let facing = if bay < 12 { 1.0 } else { -1.0 };
        assert!((goal.theta() - facing * std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{source}");
    }
    for bad in ["parking:24", "parking:05", "parking:+5", "parking:"] {
        let refused = load::load(bad, &LoadOptions::default()).unwrap_err().to_string();
        assert!(refused.contains(bad) && refused.contains("0..=23"), "{refused}");
    }
}

#[test]
fn tpcap_cases_turned_and_mirrored_are_planned_as_well() {
    // The planner knows no preferred frame: quick cases (a bay entered in
    // reverse, an angled slot, a parallel one) turned by 30° and mirrored and
    // turned by 135° are planned with every check of the cases as given, to
    // lengths within a tenth of the case's own.
    for case in [4, 14, 17] {
        let own = pipeline::run(
            &load::load_world(&super::fixture(&format!("tpcap/Case{case}.csv")), &LoadOptions::default()).unwrap(),
        )
        .unwrap();
        let own_m = own.found().unwrap().plan.length_m;
        for (degrees, mirror) in [(30.0, false), (135.0, true)] {
            let source = turned_case(case, degrees, mirror);
            plan_and_check(&source);
            let world = load::load_world(&source, &LoadOptions::default()).unwrap();
            let length = pipeline::run(&world).unwrap().result.unwrap().plan.length_m;
            assert!(
                (length - own_m).abs() <= 0.1 * own_m,
                "case {case} at {degrees}° (mirrored {mirror}): {length} m against {own_m} m"
            );
        }
    }
}

#[test]
fn a_start_in_a_tight_parallel_slot_is_left_by_strokes_out_of_it() {
    // TPCAP case 7 the other way round: the car starts in the slot, where
    // no motion of the search leaves it on the grid. The pipeline finds the
    // strokes out (as for a goal), plans from their exit and drives them
    // outwards first.
    let source = super::fixture("tpcap/Case7.csv");
    let case = load::load_world(&source, &LoadOptions::default()).unwrap();
    let options = LoadOptions::default().with_start(case.scenario.goal).with_goal(case.scenario.start);
    let world = load::load_world(&source, &options).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    assert!(outcome.escape.is_none());
    let escape = outcome.start_escape.as_ref().expect("the start is in a pocket");
    let plan = &outcome.found().unwrap().plan;
    assert_eq!(plan.poses[0].pose, world.start);
    let end = plan.poses.last().unwrap().pose;
    assert!(end.distance_to(&world.goal) < 1e-6 && end.heading_error_to(&world.goal) < 1e-6);
    // The strokes begin the path, up to their exit, each clear by the margin.
    assert_eq!(plan.poses[escape.poses.len() - 1].pose, escape.exit);
    let fp = Footprint::of(&world.vehicle);
    let margin = world.scenario.planner.pocket.margin_m;
    for p in &plan.poses[..escape.poses.len()] {
        let c = clearance(&world.map.obstacles, &fp, &p.pose);
        assert!(c >= margin - 1e-9, "stroke pose {:?} is {c} m from the polygons", p.pose);
    }
    for (i, p) in plan.poses.iter().enumerate() {
        assert!(clearance(&world.map.obstacles, &fp, &p.pose) > 0.0, "pose {i} touches");
    }
    // Each stroke is driven out in the gear opposite to the one it is driven in by.
    let first_out = escape.strokes.last().unwrap();
    assert_eq!(plan.poses[1].reverse, !first_out.reverse);
    check_smoothed(&source, &world, &outcome);
    let json = serde_json::to_value(kinopath::report::PlanJson::new(&world, &outcome)).unwrap();
    assert_eq!(json["start_pocket"]["strokes"], escape.strokes.len());
    assert!(json["pocket"].is_null());
}

#[test]
fn a_goal_in_a_tight_parallel_slot_is_reached_by_strokes_out_of_it() {
    // TPCAP case 7 ends in a parallel slot 0.5 m longer than the car, 0.17 m
    // from the curb: on the conservative grid no motion of the search gets
    // in. The pipeline finds short strokes out of the slot, checked against
    // the polygons, plans to where they come out and drives them back in.
    let source = super::fixture("tpcap/Case7.csv");
    let cusps = plan_and_check(&source);
    let world = load::load_world(&source, &LoadOptions::default()).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    let escape = outcome.escape.as_ref().expect("the goal is in a pocket");
    let plan = &outcome.found().unwrap().plan;
    let fp = Footprint::of(&world.vehicle);
    let margin = world.scenario.planner.pocket.margin_m;
    for p in &escape.poses {
        let c = clearance(&world.map.obstacles, &fp, &p.pose);
        assert!(c >= margin - 1e-9, "stroke pose {:?} is {c} m from the polygons", p.pose);
    }
    // The strokes end the path, from their exit on.
    let at = plan.poses.iter().rposition(|p| p.pose == escape.exit).expect("the path passes the exit");
    assert_eq!(plan.poses[at..].len(), escape.poses.len());
    assert!(
        cusps
            >= escape.strokes.iter().zip(escape.strokes.iter().skip(1)).filter(|(a, b)| a.reverse != b.reverse).count()
    );
    // An open goal takes no strokes.
    let open = pipeline::run(&load::load_world(&super::fixture("tpcap/Case1.csv"), &LoadOptions::default()).unwrap());
    assert!(open.unwrap().escape.is_none());
}

#[test]
fn goals_the_pocket_search_must_not_take() {
    use kinopath::vehicle_model::Pose2;
    let status = |world: &kinopath::World| {
        let outcome = pipeline::run(world).unwrap();
        (outcome.status(), outcome.escape.is_some())
    };
    // An occupancy image has no exact measure: a goal on a shelf of the ROS
    // map stays in collision rather than being shuffled out of by strokes.
    let options = LoadOptions::default()
        .with_start(Pose2::new(12.5, 13.5, 0.0))
        .with_goal(Pose2::new(2.8, 6.8, 0.0))
        .with_vehicle(kinopath::VehicleChoice::Preset("tpcap".into()));
    let world = load::load_world(&super::fixture("ros/warehouse.yaml"), &options).unwrap();
    assert_eq!(status(&world), ("goal_in_collision", false));
    // A goal hanging off the map stays off it.
    let mut world = load::load_world(&super::fixture("tpcap/Case7.csv"), &LoadOptions::default()).unwrap();
    let origin = world.map.grid.spec().origin();
    world.goal = Pose2::new(origin.x + 0.5, origin.y + 10.0, 0.0);
    assert_eq!(status(&world), ("goal_outside_map", false));
    // A pocket search that spends the whole query budget ends the query.
    let mut world = load::load_world(&super::fixture("tpcap/Case7.csv"), &LoadOptions::default()).unwrap();
    world.scenario.planner.query_budget_s = 1e-5;
    let outcome = pipeline::run(&world).unwrap();
    assert_eq!(outcome.result.unwrap_err().kind, kinopath::hybrid_astar::FailureKind::TimeLimit(1e-5));
}

#[test]
fn plans_are_bit_identical_on_one_and_two_threads_and_across_runs() {
    for source in ["random-100", "parking"] {
        let world = load::load_world(source, &LoadOptions::default()).unwrap();
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| pipeline::run(&world).unwrap())
        };
        let (one, two, again) = (on(1), on(2), on(2));
        for other in [&two, &again] {
            let (a, b) = (one.found().unwrap(), other.found().unwrap());
            assert_eq!(a.plan.poses, b.plan.poses, "{source}: path");
            assert_eq!(a.smoothed.poses, b.smoothed.poses, "{source}: smoothed");
            assert_eq!(a.driven.trajectory, b.driven.trajectory, "{source}: profile");
            assert_eq!(a.driven.drive, b.driven.drive, "{source}: drive");
            assert_eq!(one.field.obstacle_distances(), other.field.obstacle_distances(), "{source}: field");
        }
    }
}

#[test]
fn soak_three_hundred_random_worlds() {
    // Random polygons, circles, narrow gaps, random start and goal poses with
    // random headings, both vehicles: every answer is a checked path or a
    // typed no-path status. `cargo xtask soak --cases N` runs thousands.
    use kinopath::soak::{SoakOutcome, soak_case};
    let mut found = 0;
    for seed in 0..300 {
        match soak_case(seed) {
            SoakOutcome::Found => found += 1,
            SoakOutcome::NoPath(_) => {}
            other => panic!("soak:{seed}: {other:?}"),
        }
    }
    assert!(found >= 150, "only {found} of 300 found");
}

#[test]
fn a_map_far_from_the_origin_plans_as_it_does_at_the_origin() {
    use kinopath::vehicle_model::Pose2;
    // The warehouse with its origin at UTM-sized coordinates: the same plan,
    // smoothed and driven the same, to rounding.
    let (east, north) = (512_000.0, 5_412_000.0);
    let pgm = std::fs::read(super::fixtures().join("ros/warehouse.pgm")).unwrap();
    let yaml = std::fs::read_to_string(super::fixtures().join("ros/warehouse.yaml")).unwrap();
    let moved = yaml.replace("origin: [0.0, 0.0, 0.0]", &format!("origin: [{east:.1}, {north:.1}, 0.0]"));
    assert_ne!(moved, yaml, "the fixture's origin line");
    super::scratch("far", "warehouse.pgm", &pgm);
    let far = super::scratch("far", "warehouse.yaml", moved.as_bytes());
    let run = |source: &str, dx: f64, dy: f64| {
        let options = LoadOptions::default()
            .with_start(Pose2::new(dx + 2.5, dy + 7.0, 1.57))
            .with_goal(Pose2::new(dx + 21.5, dy + 7.0, -1.57))
            .with_vehicle(kinopath::VehicleChoice::Preset("tpcap".into()));
        let world = load::load_world(source, &options).unwrap();
        (pipeline::run(&world).unwrap(), world.map.frame)
    };
    let ((near, _), (far, far_frame)) = (run(&super::fixture("ros/warehouse.yaml"), 0.0, 0.0), run(&far, east, north));
    // The far map is worked on near the origin.
    assert!(!far_frame.is_input());
    let (near, far) = (near.found().unwrap(), far.found().unwrap());
    let (a, b) = (&near.smoothed, &far.smoothed);
    assert_eq!(a.poses.len(), b.poses.len());
    assert_eq!(a.stats.pulled_back_vertices, b.stats.pulled_back_vertices);
    for (p, q) in a.poses.iter().zip(&b.poses) {
        let q_in_input = far_frame.to_input(q.pose);
        let moved = Pose2::new(q_in_input.x() - east, q_in_input.y() - north, q.pose.theta());
        assert!(p.pose.distance_to(&moved) < 1e-6, "{:?} vs {:?}", p.pose, moved);
        assert!((p.kappa - q.kappa).abs() < 1e-6, "{} vs {}", p.kappa, q.kappa);
    }
    let (a, b) = (&near.driven.drive.metrics, &far.driven.drive.metrics);
    assert_eq!(a.direction_corrections, b.direction_corrections);
    assert!((a.max_cross_track_m - b.max_cross_track_m).abs() < 1e-3, "{a:?} vs {b:?}");
}

#[test]
fn patience_spares_random_100_its_reversing() {
    // Open maps, where the first Reeds–Shepp shot to get through often backs
    // a long way from far off: with `shot_patience` 0 (take the first shot)
    // the paths of these seeds reverse tens of metres; with the default they
    // drive forwards only, at a lower cost.
    for seed in [1, 4] {
        let mut world = load::load_world(&format!("random-100:{seed}"), &LoadOptions::default()).unwrap();
        let patient = pipeline::run(&world).unwrap().result.unwrap().plan;
        world.scenario.planner.search.shot_patience = 0.0;
        let hasty = pipeline::run(&world).unwrap().result.unwrap().plan;
        let reversed = |p: &kinopath::hybrid_astar::Plan| -> f64 {
            p.poses.windows(2).filter(|w| w[1].reverse).map(|w| w[0].pose.distance_to(&w[1].pose)).sum()
        };
        assert!(reversed(&hasty) > 20.0, "seed {seed}: the first shot reversed only {} m", reversed(&hasty));
        assert!(
            reversed(&patient) == 0.0 && patient.cusps.is_empty(),
            "seed {seed}: {} m reversed",
            reversed(&patient)
        );
        assert!(patient.cost < hasty.cost, "seed {seed}: {} against {}", patient.cost, hasty.cost);
    }
}

#[test]
fn an_obstacle_dropped_on_the_path_is_driven_around_after_updating_the_field() {
    use kinopath::grid::Cell;
    use kinopath::scenario::Obstacle;
    use kinopath::voronoi_field::VoronoiField;
    // A crate of 3 m × 3 m set down on the middle of the planned path.
    let world = load::load_world("random-100:1", &LoadOptions::default()).unwrap();
    let mut planner = pipeline::Planner::new(&world).unwrap();
    let first = planner.plan(world.start, world.goal).unwrap();
    let poses = &first.found().unwrap().plan.poses;
    let middle = poses[poses.len() / 2].pose;
    let (cx, cy, half) = (middle.x(), middle.y(), 1.5);
    let mut grid = planner.grid().clone();
    let spec = *grid.spec();
    for iy in 0..spec.height() {
        for ix in 0..spec.width() {
            let c = spec.cell_centre(Cell { ix, iy });
            if (c.x - cx).abs() <= half && (c.y - cy).abs() <= half {
                grid.set(Cell { ix, iy }, true);
            }
        }
    }
    assert!(poses.iter().any(|p| (p.pose.x() - cx).abs() < half && (p.pose.y() - cy).abs() < half));
    let stats = planner.update_grid(&grid).unwrap();
    assert!(stats.changed_cells > 0 && !stats.rebuilt, "{stats:?}");
    // The field updated in place is the field built afresh on the new map.
    let fresh = VoronoiField::build(&grid, &world.field_config()).unwrap();
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(planner.field().obstacle_distances()), bits(fresh.obstacle_distances()));
    assert_eq!(bits(planner.field().field_values()), bits(fresh.field_values()));
    assert!(planner.field().is_of(&grid));
    // The new plan keeps clear of the pallet, and is the plan of a planner
    // made afresh on the edited map.
    let second = planner.plan(world.start, world.goal).unwrap();
    let Some(found) = second.found() else { panic!("no path around the crate: {}", second.status()) };
    let path = &found.plan.poses;
    let pallet = Obstacle::Rectangle { centre: [cx, cy], length_m: 2.0 * half, width_m: 2.0 * half, heading_rad: 0.0 };
    let fp = Footprint::of(&world.vehicle);
    for p in path {
        assert!(clearance(std::slice::from_ref(&pallet), &fp, &p.pose) > 0.0, "{:?} is on the crate", p.pose);
    }
    let mut edited = world.clone();
    edited.map.grid = grid;
    let again = pipeline::Planner::new(&edited).unwrap().plan(world.start, world.goal).unwrap();
    assert_eq!(again.found().map(|f| &f.plan.poses), Some(path));
    // A grid of another size is refused, by name.
    let other = kinopath::grid::OccupancyGrid::new_free(
        kinopath::grid::GridSpec::new(spec.origin(), spec.resolution_m(), spec.width() + 1, spec.height()).unwrap(),
    );
    let e = planner.update_grid(&other).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("update_grid"), "{e}");
}
