//! Committed fixtures, every loader on shipped examples, and the documented
//! errors for malformed input.

use super::{clearance, fixture, fixtures, scratch};
use kinopath::generate;
use kinopath::load::{self, LoadError, LoadOptions};
use kinopath::scenario::{MapSource, Scenario, ScenarioError};
use kinopath::vehicle_model::{Footprint, Point2, Pose2, VehicleParams};
use std::path::Path;

#[test]
fn committed_scenes_regenerate_unchanged() {
    for (file, scenario) in
        [("random-100.ron", generate::random_100(generate::DEFAULT_SEED)), ("parking.ron", generate::parking())]
    {
        let path = fixtures().join(file);
        let text = scenario.to_ron();
        if std::env::var_os("KINOPATH_BLESS").is_some() {
            std::fs::write(&path, &text).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == text,
            "{file} differs from its generator; rerun with KINOPATH_BLESS=1 if the change is intended"
        );
        // And the committed text loads back to the same scenario.
        let loaded = load::load(&path.to_string_lossy(), &LoadOptions::default()).unwrap();
        assert_eq!(loaded.scenario, scenario);
    }
}

#[test]
fn builtin_names_and_files_agree() {
    let from_name = load::load("random-100", &LoadOptions::default()).unwrap().scenario;
    let from_file = load::load(&fixture("random-100.ron"), &LoadOptions::default()).unwrap().scenario;
    assert_eq!(from_name, from_file);
    let world = load::load_world("random-100:3", &LoadOptions::default()).unwrap();
    assert_eq!(world.scenario.name, "random-100:3");
    assert_eq!((world.map.grid.spec().width(), world.map.grid.spec().height()), (1000, 1000));
}

#[test]
fn parking_goal_is_an_empty_bay_entered_in_reverse() {
    let world = load::load_world("parking", &LoadOptions::default()).unwrap();
    let fp = Footprint::of(&world.vehicle);
    for pose in [world.start, world.goal] {
        assert!(clearance(&world.map.obstacles, &fp, &pose) > 0.3, "{pose:?}");
    }
    // The goal's nose points out of the bay, toward the aisle (+y from the bottom row).
    assert!((world.goal.theta() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!(world.goal.y() < 9.3);
}

fn csv_rows(rel: &str) -> Vec<Vec<String>> {
    std::fs::read_to_string(fixtures().join(rel))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.trim().split(',').map(str::to_owned).collect())
        .collect()
}

#[test]
fn all_tpcap_cases_load_and_match_their_published_summary() {
    let summary = csv_rows("tpcap/tpcap_summary_with_rs_lower_bound.csv");
    let geometry = csv_rows("tpcap/tpcap_geometry_check.csv");
    let fp = Footprint::of(&VehicleParams::tpcap());
    for case in 1..=20 {
        let loaded = load::load(&fixture(&format!("tpcap/Case{case}.csv")), &LoadOptions::default()).unwrap();
        let s = &loaded.scenario;
        let row = &summary[case - 1];
        let num = |i: usize| row[i].parse::<f64>().unwrap();
        // Poses in the file's frame equal the summary's to the data's own precision.
        let tol = 1e-6 * num(1).abs().max(1.0);
        assert!((s.start.x() - num(1)).abs() <= tol && (s.start.y() - num(2)).abs() <= tol, "case {case}");
        assert!((s.goal.x() - num(4)).abs() <= tol && (s.goal.y() - num(5)).abs() <= tol, "case {case}");
        assert!(s.start.heading_error_to(&Pose2::new(0.0, 0.0, num(3))) < 1e-12);
        let MapSource::Obstacles { obstacles, .. } = &s.map else { panic!("TPCAP cases are polygons") };
        assert_eq!(obstacles.len(), row[7].parse::<usize>().unwrap(), "case {case}");
        // The footprint convention (rear-axle pose, overhangs) reproduces the
        // published start and goal clearances.
        let g = &geometry[case - 1];
        let start_clear = clearance(obstacles, &fp, &s.start);
        let goal_clear = clearance(obstacles, &fp, &s.goal);
        assert!(
            (start_clear - g[4].parse::<f64>().unwrap()).abs() < 2e-4,
            "case {case}: start clearance {start_clear} vs {}",
            g[4]
        );
        assert!(
            (goal_clear - g[5].parse::<f64>().unwrap()).abs() < 2e-4,
            "case {case}: goal clearance {goal_clear} vs {}",
            g[5]
        );
        // The grid holds both footprints. The cases near 5e9 m are worked on
        // near the origin, where their precision is kept, and the poses come
        // back as they were given.
        let world = loaded.resolve().unwrap();
        assert!(world.start.x().abs() < 200.0 && world.start.y().abs() < 200.0, "case {case}");
        assert_eq!(world.map.frame.to_input(world.start), s.start, "case {case}");
        assert_eq!(world.map.frame.to_input(world.goal), s.goal, "case {case}");
        for p in fp.corners_at(&world.start).into_iter().chain(fp.corners_at(&world.goal)) {
            assert!(world.map.grid.spec().cell_of(p).is_some(), "case {case}: {p:?} is off the grid");
        }
    }
}

#[test]
fn presets_replace_the_planner_settings_and_grid_an_obstacle_map_finer() {
    use kinopath::PlannerPreset;
    let resolution = |s: &Scenario| match &s.map {
        MapSource::Obstacles { resolution_m, .. } => Some(*resolution_m),
        MapSource::RosMap { .. } | MapSource::MovingAi { .. } | MapSource::Grid { .. } => None,
    };
    // TPCAP cases and the built-in `parking` come with the parking preset.
    let case = load::load(&fixture("tpcap/Case3.csv"), &LoadOptions::default()).unwrap().scenario;
    assert_eq!(case.planner, PlannerPreset::Parking.settings());
    assert_eq!(resolution(&case), PlannerPreset::Parking.resolution_m());
    assert_eq!(resolution(&generate::parking()), PlannerPreset::Parking.resolution_m());
    // Asked for, a preset replaces what the scenario said, and nothing else.
    let mut own = generate::random_100(3);
    own.planner.search.heading_bins = 36;
    own.planner.query_budget_s = 0.5;
    let path = scratch("preset", "own.ron", own.to_ron().as_bytes());
    let as_given = load::load(&path, &LoadOptions::default()).unwrap().scenario;
    assert_eq!((as_given.planner.search.heading_bins, resolution(&as_given)), (36, Some(0.2)));
    let options = LoadOptions::default().with_preset(PlannerPreset::Parking);
    let parked = load::load(&path, &options).unwrap().scenario;
    assert_eq!(parked.planner, PlannerPreset::Parking.settings());
    assert_eq!(resolution(&parked), Some(0.05));
    assert_eq!((parked.start, parked.goal, &parked.vehicle), (own.start, own.goal, &own.vehicle));
    let options = LoadOptions::default().with_preset(PlannerPreset::Default);
    let reset = load::load(&path, &options).unwrap().scenario;
    assert_eq!((reset.planner.search.heading_bins, resolution(&reset)), (72, Some(0.2)));
    // An image map keeps its cells.
    let options = LoadOptions::default()
        .with_start(Pose2::new(2.5, 7.0, 1.0))
        .with_goal(Pose2::new(21.5, 7.0, 0.0))
        .with_vehicle(kinopath::VehicleChoice::Preset("tpcap".into()))
        .with_preset(PlannerPreset::Parking);
    let ros = load::load_world(&fixture("ros/warehouse.yaml"), &options).unwrap();
    assert_eq!(ros.scenario.planner, PlannerPreset::Parking.settings());
    let mut without_preset = options.clone();
    without_preset.preset = None;
    let plain = load::load_world(&fixture("ros/warehouse.yaml"), &without_preset).unwrap();
    assert_eq!(ros.map.grid, plain.map.grid);
}

#[test]
fn ros_map_loads_with_the_image_upside_down() {
    let world = load::load_world(&fixture("ros/warehouse.ron"), &LoadOptions::default()).unwrap();
    let spec = *world.map.grid.spec();
    assert_eq!((spec.width(), spec.height(), spec.resolution_m()), (240, 160, 0.1));
    let at = |x: f64, y: f64| world.map.grid.is_occupied(spec.cell_of(Point2::new(x, y)).unwrap());
    // Shelves at x 6..7.2, y 3..11 (world y up); free aisles between.
    assert!(at(6.5, 5.0) && at(6.5, 10.9));
    assert!(!at(6.5, 2.5) && !at(6.5, 11.5) && !at(8.5, 7.0));
    // The unmapped corner counts as occupied; the walls are walls.
    assert!(at(3.0, 14.0) && at(0.1, 8.0) && at(12.0, 15.9));
    // A bare YAML needs the poses and the vehicle from the caller.
    let yaml = fixture("ros/warehouse.yaml");
    let err = load::load(&yaml, &LoadOptions::default()).unwrap_err();
    assert!(matches!(err, LoadError::MissingField { which: "start", .. }), "{err}");
    let options = LoadOptions::default()
        .with_start(Pose2::new(2.5, 7.0, 1.0))
        .with_goal(Pose2::new(21.5, 7.0, 0.0))
        .with_vehicle(kinopath::VehicleChoice::Preset("tpcap".into()));
    let bare = load::load_world(&yaml, &options).unwrap();
    assert_eq!(bare.map.grid, world.map.grid);
}

fn load_err(path: &str) -> String {
    match load::load_world(path, &LoadOptions::default()) {
        Ok(_) => panic!("{path} loaded but should not have"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn malformed_tpcap_gives_positioned_errors() {
    let t = "tpcap";
    let good = std::fs::read_to_string(fixtures().join("tpcap/Case1.csv")).unwrap();
    let truncated = scratch(t, "truncated.csv", &good.as_bytes()[..good.len() / 2]);
    let e = load_err(&truncated);
    assert!(e.contains("truncated.csv:1:") && e.contains("vertex counts call for"), "{e}");

    let header_only = scratch(t, "short.csv", b"1,2,3,4\n");
    assert!(load_err(&header_only).contains("header needs 7"));

    let wrong_count = scratch(t, "wrong.csv", good.replacen(",3,4,4,4,", ",3,4,2,4,", 1).as_bytes());
    let e = load_err(&wrong_count);
    assert!(e.contains("value 9") && e.contains("vertex count of obstacle 2"), "{e}");

    let nan = scratch(t, "nan.csv", good.replacen("-16.0199004975124", "NaN", 1).as_bytes());
    let e = load_err(&nan);
    assert!(e.contains("value 1") && e.contains("NaN"), "{e}");

    let word = scratch(t, "word.csv", good.replacen(",3,", ",three,", 1).as_bytes());
    assert!(load_err(&word).contains("`three` is not a number"));

    let empty = scratch(t, "empty.csv", b"");
    assert!(load_err(&empty).contains("exactly one line"));
}

const HEAD: &str =
    "Scenario(name: \"x\", map: Obstacles(bounds: (min_x: 0.0, min_y: 0.0, max_x: 10.0, max_y: 10.0), resolution_m: ";
const TAIL: &str = ", start: (x: 1.0, y: 1.0, theta: 0.0), goal: (x: 5.0, y: 5.0, theta: 0.0), vehicle: ";

fn ron_scenario(resolution: &str, obstacles: &str, vehicle: &str) -> Vec<u8> {
    format!("{HEAD}{resolution}, obstacles: [{obstacles}]){TAIL}{vehicle})").into_bytes()
}

#[test]
fn malformed_ron_gives_line_and_field() {
    let t = "ron";
    let unknown = scratch(
        t,
        "unknown.ron",
        b"Scenario(\n  name: \"x\",\n  map: Obstacles(bounds: (min_x: 0.0, min_y: 0.0, max_x: 10.0, max_y: 10.0), resolution_m: 0.1, obstacles: []),\n  start: (x: 1.0, y: 1.0, theta: 0.0),\n  goal: (x: 5.0, y: 5.0, theta: 0.0),\n  vehicle: Preset(\"tpcap\"),\n  colour: \"red\",\n)\n",
    );
    let e = load_err(&unknown);
    assert!(e.contains("unknown.ron:7:") && e.contains("colour"), "{e}");

    let negative = scratch(t, "negative.ron", &ron_scenario("-0.1", "", "Preset(\"tpcap\")"));
    let e = load_err(&negative);
    assert!(e.contains("negative.ron") && e.contains("map.resolution_m") && e.contains("-0.1"), "{e}");

    let nan_vertex = scratch(
        t,
        "nan.ron",
        &ron_scenario("0.1", "Polygon(vertices: [(1.0, 1.0), (NaN, 2.0), (3.0, 1.0)])", "Preset(\"tpcap\")"),
    );
    let e = load_err(&nan_vertex);
    assert!(e.contains("map.obstacles[0].vertices[1][0]") && e.contains("NaN"), "{e}");

    let two_vertices =
        scratch(t, "two.ron", &ron_scenario("0.1", "Polygon(vertices: [(1.0, 1.0), (3.0, 1.0)])", "Preset(\"tpcap\")"));
    assert!(load_err(&two_vertices).contains("2 vertices"));

    let vehicle = "Custom((wheelbase_m: 2.8, front_overhang_m: 0.9, rear_overhang_m: 0.9, width_m: 1.9, max_steer_rad: 2.0, max_steer_rate_radps: 0.5, max_forward_speed_mps: 2.0, max_reverse_speed_mps: 1.0, max_accel_mps2: 1.0, max_decel_mps2: 1.0, max_lat_accel_mps2: 1.0))";
    let bad_vehicle = scratch(t, "vehicle.ron", &ron_scenario("0.1", "", vehicle));
    let e = load_err(&bad_vehicle);
    assert!(e.contains("max_steer_rad") && e.contains("= 2"), "{e}");

    let good_vehicle = scratch(
        t,
        "good-vehicle.ron",
        &ron_scenario(
            "0.1",
            "Circle(centre: (5.0, 2.0), radius_m: 1.0)",
            &vehicle.replace("max_steer_rad: 2.0", "max_steer_rad: 0.6"),
        ),
    );
    let world = load::load_world(&good_vehicle, &LoadOptions::default()).unwrap();
    assert_eq!(world.vehicle.name(), "custom");
    assert!(world.map.grid.occupied_count() > 0);

    let missing = scratch(t, "missing.ron", b"Scenario(name: \"x\")");
    assert!(load_err(&missing).contains("missing.ron:1:"));
}

#[test]
fn malformed_ros_maps_give_the_documented_errors() {
    let t = "ros";
    let pgm = std::fs::read(fixtures().join("ros/warehouse.pgm")).unwrap();
    let with_map = |yaml: &str, image: Option<&[u8]>| -> Result<(), String> {
        let y = scratch(t, "bad.yaml", yaml.as_bytes());
        if let Some(bytes) = image {
            scratch(t, "bad.pgm", bytes);
        }
        let ron = format!(
            "Scenario(name: \"m\", map: RosMap(yaml: {y:?}), start: (x: 1.0, y: 1.0, theta: 0.0), goal: (x: 2.0, y: 2.0, theta: 0.0), vehicle: Preset(\"tpcap\"))"
        );
        let path = scratch(t, "bad-map.ron", ron.as_bytes());
        load::load_world(&path, &LoadOptions::default()).map(|_| ()).map_err(|e| e.to_string())
    };
    let e = with_map("image: missing-image.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", None).unwrap_err();
    assert!(e.contains("missing-image.pgm") && e.contains("cannot read"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: -0.1\norigin: [0, 0, 0]\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("bad.yaml:2:") && e.contains("-0.1"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: 0.1\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("missing required key `origin`"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("bad.yaml:3:") && e.contains("yaw"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfavourite: 3\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("bad.yaml:4:") && e.contains("favourite"), "{e}");
    let e =
        with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", Some(&pgm[..pgm.len() - 100])).unwrap_err();
    assert!(e.contains("bad.pgm") && e.contains("truncated"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", Some(b"P6\n2 2\n255\n")).unwrap_err();
    assert!(e.contains("P6"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("free_thresh"), "{e}");
    // A file that is not an image is not quoted; a long line is quoted in part.
    let e =
        with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", Some(b"root:x:0:0:root:/root:/bin/bash\n"))
            .unwrap_err();
    assert!(e.contains("not a PGM") && !e.contains("root"), "{e}");
    let long = format!("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n{}\n", "x".repeat(100_000));
    let e = with_map(&long, Some(&pgm)).unwrap_err();
    assert!(e.contains("bad.yaml:4:") && e.len() < 300, "{e}");
    // A missing key has no line; a key given twice is refused at its second line.
    let e = with_map("image: bad.pgm\nresolution: 0.1\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("bad.yaml: missing"), "{e}");
    let e = with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nresolution: 0.2\n", Some(&pgm)).unwrap_err();
    assert!(e.contains("bad.yaml:4:") && e.contains("twice") && e.contains("line 2"), "{e}");
    for (resolution, origin) in [("1e-300", "0"), ("1e300", "0"), ("0.1", "1e308")] {
        let yaml = format!("image: bad.pgm\nresolution: {resolution}\norigin: [{origin}, 0, 0]\n");
        let e = with_map(&yaml, Some(&pgm)).unwrap_err();
        assert!(e.contains(if origin == "0" { resolution } else { origin }), "{e}");
    }
    let e = with_map("image: bad.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", Some(b"P5\n0 0\n255\n")).unwrap_err();
    assert!(e.contains("0 x 0"), "{e}");
    // Only a regular file is read: not a device, a folder or a FIFO (which
    // would block the read).
    for image in ["/dev/zero", "/tmp"] {
        let e = with_map(&format!("image: {image}\nresolution: 0.1\norigin: [0, 0, 0]\n"), None).unwrap_err();
        assert!(e.contains("not a regular file"), "{e}");
    }
    // The same file with good values loads.
    with_map("image: bad.pgm   # the image\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nmode: scale\n", Some(&pgm))
        .unwrap();
}

#[test]
fn plain_pgm_maps_rows_top_down() {
    let y = scratch("plain", "tiny.yaml", b"image: \"tiny.pgm\"\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\n");
    scratch("plain", "tiny.pgm", b"P2\n# a comment\n3 2\n255\n0 254 254\n254 254 0\n");
    let options = LoadOptions::default()
        .with_start(Pose2::new(0.0, 0.0, 0.0))
        .with_goal(Pose2::new(0.0, 0.0, 0.0))
        .with_vehicle(kinopath::VehicleChoice::Preset("tpcap".into()));
    let world = load::load_world(&y, &options).unwrap();
    // Image row 0 (top) is grid row 1.
    assert_eq!(world.map.grid.to_cells(), vec![false, false, true, true, false, false]);
    // A comment may follow the magic number or a token with no space.
    scratch("plain", "tiny.pgm", b"P2# made by hand\n3 2#size\n255\n0 254 254\n254 254 0\n");
    let again = load::load_world(&y, &options).unwrap();
    assert_eq!(again.map.grid.to_cells(), world.map.grid.to_cells());
    // In a binary image the maxval ends at one whitespace byte, not a comment.
    scratch("plain", "tiny.pgm", b"P5\n3 2\n255#c\n\x00\xfe\xfe\xfe\xfe\x00");
    let e = load::load_world(&y, &options).unwrap_err().to_string();
    assert!(e.contains("one whitespace byte"), "{e}");
    assert_eq!(world.map.grid.spec().origin(), Point2::new(1.0, 2.0));
}

#[test]
fn unknown_sources_are_explained() {
    let e = load_err("no-such-scene");
    assert!(e.contains("no-such-scene") && e.contains("random-100"), "{e}");
    let e = load_err("random-100:abc");
    assert!(e.contains("abc"), "{e}");
    let e = load_err("/nonexistent/scene.ron");
    assert!(e.contains("/nonexistent/scene.ron") && e.contains("cannot read"), "{e}");
}

#[test]
fn scenario_errors_are_typed() {
    let mut s: Scenario = generate::parking();
    s.planner.margin_m = -1.0;
    assert!(matches!(s.validate(), Err(ScenarioError::InvalidField { ref field, .. }) if field == "planner.margin_m"));
}

#[test]
fn the_documented_example_scenario_loads() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenario-format.md")).unwrap();
    let start = doc.find("```ron\n").expect("the format doc has a RON example") + "```ron\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let path = scratch("doc", "example.ron", &doc.as_bytes()[start..end]);
    let world = load::load_world(&path, &LoadOptions::default()).unwrap();
    assert_eq!(world.scenario.name, "small-yard");
    assert_eq!(world.map.obstacles.len(), 4);
    assert_eq!((world.map.grid.spec().width(), world.map.grid.spec().height()), (400, 200));
}

#[test]
fn the_grid_limit_is_a_setting_checked_before_allocating() {
    // Parking is 1200 × 800 = 960 000 cells: under a limit of 900 000 it is
    // refused, by name; at 960 000 it is made.
    let refused = |scenario: &Scenario| scenario.resolve(Path::new(".")).err().map(|e| e.to_string());
    let mut scenario = generate::parking();
    scenario.planner.max_grid_cells = 900_000;
    let err = refused(&scenario).expect("over the limit");
    assert!(err.contains("map.resolution_m") && err.contains("planner.max_grid_cells = 900000"), "{err}");
    scenario.planner.max_grid_cells = 960_000;
    assert_eq!(refused(&scenario), None);
    scenario.planner.max_grid_cells = 0;
    assert!(refused(&scenario).expect("a zero limit").contains("planner.max_grid_cells"));
    // A world of 10¹² cells is refused at once, not allocated.
    let mut huge = generate::random_100(1);
    if let MapSource::Obstacles { resolution_m, .. } = &mut huge.map {
        *resolution_m = 0.0002;
    }
    assert!(refused(&huge).expect("too many cells").contains("more than planner.max_grid_cells"));
}

#[test]
fn unknown_space_blocks_unless_allowed_and_negate_flips_the_image() {
    use kinopath::load::rosmap::UnknownSpace;
    use kinopath::scenario::{MapSource, PlannerSettings};
    let t = "unknown";
    // One row: free (254), unknown (205), occupied (0), free; a second map
    // the same with negate: 1, whose white is occupied.
    let pgm = [b"P5\n4 1\n255\n".as_slice(), &[254, 205, 0, 254]].concat();
    scratch(t, "row.pgm", &pgm);
    let negated = [b"P5\n4 1\n255\n".as_slice(), &[1, 50, 255, 1]].concat();
    scratch(t, "neg.pgm", &negated);
    let yaml = |image: &str, negate: u8| {
        format!(
            "image: {image}\nmode: trinary\nresolution: 0.5\norigin: [0.0, 0.0, 0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        )
    };
    for (name, image, negate) in [("row.yaml", "row.pgm", 0), ("neg.yaml", "neg.pgm", 1)] {
        let path = scratch(t, name, yaml(image, negate).as_bytes());
        let source = MapSource::RosMap { yaml: path.into() };
        let cells = |unknown_space| {
            let mut settings = PlannerSettings::default();
            settings.unknown_space = unknown_space;
            let map = source.resolve("row", &settings, Path::new("")).unwrap();
            map.grid.to_cells()
        };
        assert_eq!(cells(UnknownSpace::Blocked), [false, true, true, false], "{name}");
        assert_eq!(cells(UnknownSpace::Free), [false, false, true, false], "{name}");
    }
}
