//! Real maps: seeded pairs certainly solvable by a disc route
//! (`kinopath::queries`) on Nav2's depot SLAM map and a synthetic office
//! floor, for the small robot and the TPCAP car, with default settings and
//! one planner per map: every pair is planned, every pose of the raw and the
//! smoothed path clear of the map's own pixels, and the ends exact.

use kinopath::pipeline::Planner;
use kinopath::queries::{DiscRoutes, MIN_DISTANCE_M};
use kinopath::scenario::{MapSource, PlannerSettings, Scenario, VehicleChoice};
use kinopath::vehicle_model::{Footprint, VehicleParams};
use std::path::Path;

fn plan_pairs(yaml: &Path, vehicle: &str, pairs: usize) {
    let params = VehicleParams::preset(vehicle).unwrap();
    let source = MapSource::RosMap { yaml: yaml.to_owned() };
    let settings = PlannerSettings::default();
    let map = source.resolve("map", &settings, Path::new("")).unwrap();
    let drawn = DiscRoutes::new(&map, &params).unwrap().pairs(pairs, 3, MIN_DISTANCE_M);
    assert_eq!(drawn.len(), pairs, "{}: room for {vehicle}", yaml.display());
    let (start, goal) = drawn[0];
    let scenario = Scenario {
        name: "map".into(),
        map: source,
        start,
        goal,
        vehicle: VehicleChoice::Preset(vehicle.into()),
        planner: settings,
    };
    let world = kinopath::World { scenario, vehicle: params, start, goal, map };
    let planner = Planner::new(&world).unwrap();
    let footprint = Footprint::of(&world.vehicle);
    for (i, &(start, goal)) in drawn.iter().enumerate() {
        let outcome = planner.plan(start, goal).unwrap();
        let what = format!("{} {vehicle} pair {i}: {start:?} -> {goal:?}", yaml.display());
        let found = outcome.result.as_ref().unwrap_or_else(|f| panic!("{what}: {}", f.kind));
        let (plan, smoothed) = (&found.plan, &found.smoothed);
        for pose in plan.poses.iter().map(|p| p.pose).chain(smoothed.poses.iter().map(|p| p.pose)) {
            assert!(
                !world.map.grid.convex_polygon_hits(&footprint.corners_at(&pose)),
                "{what}: {pose:?} meets a pixel"
            );
        }
        for poses in
            [plan.poses.iter().map(|p| p.pose).collect::<Vec<_>>(), smoothed.poses.iter().map(|p| p.pose).collect()]
        {
            assert_eq!(poses[0], start, "{what}");
            assert_eq!(*poses.last().unwrap(), goal, "{what}");
        }
    }
}

#[test]
fn nav2_depot_for_the_robot_and_the_car() {
    let depot = super::fixtures().join("nav2/depot.yaml");
    plan_pairs(&depot, "delivery_robot", 8);
    plan_pairs(&depot, "tpcap", 8);
}

#[test]
fn an_office_floor_of_thin_walls_and_scan_gaps_for_the_robot() {
    let dir = std::env::temp_dir().join(format!("kinopath-tests-{}-office", std::process::id()));
    let yaml = kinopath::building::building(5).write(&dir).unwrap();
    plan_pairs(&yaml, "delivery_robot", 8);
}
