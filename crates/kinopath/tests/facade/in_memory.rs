//! A map handed over in memory (`World::from_grid`, what the Python bindings
//! use): it plans as the same map read from its file, in the frame it was
//! given in, and a scenario file cannot name one.

use super::fixture;
use kinopath::grid::OccupancyGrid;
use kinopath::pipeline::{self, Planner};
use kinopath::report::PlanJson;
use kinopath::vehicle_model::{Point2, Pose2};
use kinopath::{LoadOptions, MapSource, PlannerSettings, VehicleChoice, World};

fn start() -> Pose2 {
    Pose2::new(2.5, 7.0, std::f64::consts::FRAC_PI_2)
}

fn goal() -> Pose2 {
    Pose2::new(21.5, 7.0, -std::f64::consts::FRAC_PI_2)
}

/// The warehouse map read from its file, and its cells in the input's frame.
fn warehouse() -> (World, OccupancyGrid) {
    let options = LoadOptions::default()
        .with_start(start())
        .with_goal(goal())
        .with_vehicle(VehicleChoice::Preset("tpcap".into()));
    let world = kinopath::load_world(&fixture("ros/warehouse.yaml"), &options).unwrap();
    let grid = world.map.grid.clone().with_origin(world.input_origin()).unwrap();
    (world, grid)
}

/// `plan.json` without its wall times.
fn report(world: &World, outcome: &pipeline::Outcome) -> serde_json::Value {
    let mut json = serde_json::to_value(PlanJson::new(world, outcome)).unwrap();
    json.as_object_mut().unwrap().remove("timings_s");
    json
}

#[test]
fn a_grid_in_memory_plans_as_the_same_map_read_from_its_file() {
    let (file, grid) = warehouse();
    let memory = World::from_grid(
        &file.scenario.name,
        grid,
        file.scenario.vehicle.clone(),
        start(),
        goal(),
        file.scenario.planner.clone(),
    )
    .unwrap();
    assert!(
        matches!(memory.scenario.map, MapSource::Grid { width: 240, height: 160, .. }),
        "{:?}",
        memory.scenario.map
    );
    let (a, b) = (pipeline::run(&file).unwrap(), pipeline::run(&memory).unwrap());
    assert_eq!(a.status(), "found");
    assert_eq!(report(&file, &a), report(&memory, &b));
    // An owning planner plans as a borrowing one.
    let owned = Planner::owned(memory.clone()).unwrap().plan(memory.start, memory.goal).unwrap();
    assert_eq!(report(&memory, &owned), report(&memory, &b));
}

#[test]
fn a_grid_far_out_plans_in_its_own_frame() {
    let (file, grid) = warehouse();
    let offset = [4.0e5, -2.5e5];
    let shift = |p: Pose2| Pose2::new(p.x() + offset[0], p.y() + offset[1], p.theta());
    let far = grid.clone().with_origin(Point2::new(offset[0], offset[1])).unwrap();
    let vehicle = file.scenario.vehicle.clone();
    let world =
        World::from_grid("far", far, vehicle, shift(start()), shift(goal()), PlannerSettings::default()).unwrap();
    assert!(!world.map.frame.is_input(), "a map 400 km out is planned in a working frame near 0");
    let near = pipeline::run(&file).unwrap();
    let moved = pipeline::run(&world).unwrap();
    let (near, moved) = (PlanJson::new(&file, &near), PlanJson::new(&world, &moved));
    assert_eq!(near.path.len(), moved.path.len());
    for (a, b) in near.path.iter().zip(&moved.path) {
        assert!((a.x + offset[0] - b.x).abs() < 1e-6 && (a.y + offset[1] - b.y).abs() < 1e-6, "{a:?} vs {b:?}");
        assert_eq!(a.reverse, b.reverse);
    }
    assert_eq!(moved.path.first().map(|p| (p.x, p.y)), Some((start().x() + offset[0], start().y() + offset[1])));
}

#[test]
fn an_edit_must_have_the_maps_geometry() {
    let (file, grid) = warehouse();
    let vehicle = file.scenario.vehicle.clone();
    let world = World::from_grid("w", grid.clone(), vehicle, start(), goal(), PlannerSettings::default()).unwrap();
    assert_eq!(world.working_grid(grid.clone()).unwrap(), world.map.grid);
    let moved = grid.with_origin(Point2::new(1.0, 0.0)).unwrap();
    let e = world.working_grid(moved).unwrap_err().to_string();
    assert!(e.contains("`grid`") && e.contains("from (1, 0)") && e.contains("map's geometry"), "{e}");
}

#[test]
fn a_scenario_file_cannot_name_a_grid_in_memory() {
    let ron = r#"(
        name: "g",
        map: Grid(origin: (0.0, 0.0), resolution_m: 0.1, width: 10, height: 10),
        start: (x: 0.5, y: 0.5, theta: 0.0),
        goal: (x: 0.6, y: 0.5, theta: 0.0),
        vehicle: Preset("tpcap"),
    )"#;
    let path = super::scratch("grid-scenario", "g.ron", ron.as_bytes());
    let e = kinopath::load_world(&path, &LoadOptions::default()).unwrap_err().to_string();
    assert!(e.contains("`map`") && e.contains("held in memory"), "{e}");
}

#[test]
fn a_grid_in_memory_is_validated_as_a_scenario() {
    let (file, grid) = warehouse();
    let vehicle = || file.scenario.vehicle.clone();
    let nan = Pose2::new(f64::NAN, 0.0, 0.0);
    let e = World::from_grid("w", grid.clone(), vehicle(), nan, goal(), PlannerSettings::default()).unwrap_err();
    assert!(e.to_string().contains("`start.x` = NaN"), "{e}");
    let mut small = PlannerSettings::default();
    small.max_grid_cells = 1000;
    let e = World::from_grid("w", grid.clone(), vehicle(), start(), goal(), small).unwrap_err();
    assert!(e.to_string().contains("38400 cells, more than planner.max_grid_cells = 1000"), "{e}");
    let e = World::from_grid("", grid, vehicle(), start(), goal(), PlannerSettings::default()).unwrap_err();
    assert!(e.to_string().contains("`name`"), "{e}");
}

#[test]
fn a_failure_far_out_is_told_in_the_maps_own_frame() {
    let (file, grid) = warehouse();
    let offset = [4.0e5, -2.5e5];
    let far = grid.with_origin(Point2::new(offset[0], offset[1])).unwrap();
    // The start on the shelf at (7, 7) of the map's own coordinates.
    let inside = Pose2::new(offset[0] + 6.5, offset[1] + 7.0, 0.0);
    let goal = Pose2::new(goal().x() + offset[0], goal().y() + offset[1], goal().theta());
    let world =
        World::from_grid("far", far, file.scenario.vehicle.clone(), inside, goal, PlannerSettings::default()).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    let report = PlanJson::new(&world, &outcome);
    assert_eq!(report.status, "start_in_collision");
    assert!(report.message.contains("(400006.5, -249993)"), "{}", report.message);
}
