//! Tests of scenarios: resolving, round trips through RON, and errors naming the bad field.

use super::*;
use std::path::Path;

fn small() -> Scenario {
    Scenario {
        name: "small".into(),
        map: MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 20.0, max_y: 10.0 },
            resolution_m: 0.5,
            obstacles: vec![
                Obstacle::Polygon { vertices: vec![[8.0, 2.0], [12.0, 2.0], [10.0, 6.0]] },
                Obstacle::Rectangle { centre: [3.0, 8.0], length_m: 2.0, width_m: 1.0, heading_rad: 0.3 },
                Obstacle::Segment { a: [15.0, 1.0], b: [18.0, 4.0] },
                Obstacle::Circle { centre: [16.0, 8.0], radius_m: 1.0 },
            ],
        },
        start: Pose2::new(2.0, 2.0, 0.0),
        goal: Pose2::new(18.0, 6.0, 1.0),
        vehicle: VehicleChoice::Preset("tpcap".into()),
        planner: PlannerSettings::default(),
    }
}

#[test]
fn resolves_and_round_trips() {
    let s = small();
    let world = s.resolve(Path::new(".")).unwrap();
    assert_eq!(world.map.grid.spec().width(), 40);
    assert!(world.map.grid.occupied_count() > 0);
    let text = s.to_ron();
    let back: Scenario = ron::from_str(&text).unwrap();
    assert_eq!(back, s);
}

#[test]
fn bad_fields_are_named() {
    let mut s = small();
    if let MapSource::Obstacles { obstacles, .. } = &mut s.map {
        obstacles[3] = Obstacle::Circle { centre: [1.0, 1.0], radius_m: -2.0 };
    }
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("map.obstacles[3].radius_m") && e.contains("-2"), "{e}");

    let mut s = small();
    if let MapSource::Obstacles { obstacles, .. } = &mut s.map {
        obstacles[0] = Obstacle::Polygon { vertices: vec![[0.0, 0.0], [1.0, 1.0]] };
    }
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("map.obstacles[0].vertices") && e.contains("2 vertices"), "{e}");

    let mut s = small();
    s.map = MapSource::Obstacles {
        bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 10.0, max_y: 10.0 },
        resolution_m: -0.1,
        obstacles: vec![],
    };
    assert!(s.validate().unwrap_err().to_string().contains("map.resolution_m"));

    let mut s = small();
    s.map = MapSource::Obstacles {
        bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 1e4, max_y: 1e4 },
        resolution_m: 0.01,
        obstacles: vec![],
    };
    assert!(s.validate().unwrap_err().to_string().contains("planner.max_grid_cells"));
    // Rasterising work past RASTER_WORK is refused before it starts:
    // 2 000 rectangles covering a 1 km map at 0.1 m (5.7e9 steps), not 1 000.
    let covering = |n: usize| {
        let mut s = small();
        s.map = MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 1000.0, max_y: 1000.0 },
            resolution_m: 0.1,
            obstacles: (0..n)
                .map(|i| Obstacle::Rectangle {
                    centre: [500.0, 500.0],
                    length_m: 1e4,
                    width_m: 1e4,
                    heading_rad: i as Real * 1e-3,
                })
                .collect(),
        };
        s.validate()
    };
    assert!(covering(2000).unwrap_err().to_string().contains("map.obstacles"));
    assert!(covering(1000).is_ok());
    // A side past the field's 2^20 cells is refused by the resolution's name.
    let mut s = small();
    s.map = MapSource::Obstacles {
        bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 1e6, max_y: 1.0 },
        resolution_m: 0.5,
        obstacles: vec![],
    };
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("map.resolution_m") && e.contains("2000000 cells"), "{e}");

    let mut s = small();
    s.name = "red \u{1b}[31m".into();
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("`name`") && e.contains("control") && !e.contains('\u{1b}'), "{e}");

    let mut s = small();
    s.start = Pose2::new(f64::NAN, 0.0, 0.0);
    assert!(s.validate().unwrap_err().to_string().contains("start.x"));

    let mut s = small();
    s.vehicle = VehicleChoice::Preset("tank".into());
    assert!(s.validate().unwrap_err().to_string().contains("tank"));
}
