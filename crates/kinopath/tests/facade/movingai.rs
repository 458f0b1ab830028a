//! The Moving AI oracle: the 2-D grid Dijkstra under the heuristic
//! (8-connected, diagonals √2, no corner cutting) reproduces every optimal
//! length of the shipped `.scen` file to 1e-6, on the map loaded as an
//! occupancy grid; and the loaders name what is wrong with bad files.

use super::fixtures;
use kinopath::grid::Cell;
use kinopath::hybrid_astar::heuristic::{CornerRule, grid_distances};
use kinopath::load::LoadError;
use kinopath::load::movingai::{self, MovingAiMap};
use std::collections::BTreeMap;
use std::path::Path;

#[test]
fn the_grid_heuristic_reproduces_every_optimal_length() {
    let dir = fixtures().join("movingai");
    let map = movingai::load_map(&dir.join("Berlin_0_256.map")).unwrap();
    let queries = movingai::load_scen(&dir.join("Berlin_0_256.map.scen")).unwrap();
    assert_eq!((map.width, map.height), (256, 256));
    assert_eq!(queries.len(), 930);
    // Through the occupancy grid, 1 m cells, north up: row r of the file is
    // grid row height − 1 − r.
    let grid = map.to_grid(1.0).unwrap();
    let (w, h) = (map.width, map.height);
    let blocked: Vec<bool> = (0..w * h).map(|i| grid.is_occupied(Cell { ix: i % w, iy: i / w })).collect();
    let index = |(x, row): (usize, usize)| (h - 1 - row) * w + x;
    // One Dijkstra per distinct start.
    let mut by_start: BTreeMap<(usize, usize), Vec<&movingai::ScenQuery>> = BTreeMap::new();
    for q in &queries {
        assert_eq!(q.size, (w, h));
        assert!(!map.is_blocked(q.start) && !map.is_blocked(q.goal));
        by_start.entry(q.start).or_default().push(q);
    }
    let mut worst: f64 = 0.0;
    for (start, qs) in by_start {
        let dist = grid_distances(&blocked, w, h, index(start), CornerRule::NoCornerCutting);
        for q in qs {
            let error = (dist[index(q.goal)] - q.optimal).abs();
            assert!(error <= 1e-6, "{start:?} → {:?}: {} against {}", q.goal, dist[index(q.goal)], q.optimal);
            worst = worst.max(error);
        }
    }
    // The file rounds to 8 decimals; its own sums differ from ours by less.
    assert!(worst <= 1e-7, "{worst}");
}

#[test]
fn corner_cutting_would_give_shorter_lengths() {
    // The oracle distinguishes the rules: cutting corners is shorter somewhere.
    let dir = fixtures().join("movingai");
    let map = movingai::load_map(&dir.join("Berlin_0_256.map")).unwrap();
    let queries = movingai::load_scen(&dir.join("Berlin_0_256.map.scen")).unwrap();
    let index = |(x, row): (usize, usize)| row * map.width + x;
    let shorter = queries.iter().rev().take(40).any(|q| {
        let dist = grid_distances(&map.blocked, map.width, map.height, index(q.start), CornerRule::CutCorners);
        dist[index(q.goal)] < q.optimal - 1e-6
    });
    assert!(shorter);
}

fn map_error(text: &str) -> String {
    movingai::parse_map(Path::new("bad.map"), text).unwrap_err().to_string()
}

#[test]
fn malformed_files_are_named_by_line() {
    let good = "type octile\nheight 2\nwidth 3\nmap\n.@.\nG.S\n";
    let map = movingai::parse_map(Path::new("ok.map"), good).unwrap();
    assert_eq!(map, MovingAiMap { width: 3, height: 2, blocked: vec![false, true, false, false, false, false] });
    let grid = map.to_grid(0.5).unwrap();
    assert!(grid.is_occupied(Cell { ix: 1, iy: 1 }) && !grid.is_occupied(Cell { ix: 1, iy: 0 }));
    for (text, expected) in [
        ("type hex\nheight 2\nwidth 3\nmap\n...\n...\n", "bad.map:1: type `hex`"),
        ("type octile\nheight x\nwidth 3\nmap\n", "bad.map:2: height `x`"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "bad.map:6: row 1 has 2 cells"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n", "the map has 1 rows"),
        ("type octile\nheight 1\nwidth 3\nmap\n...\n@@@\n", "bad.map:6: text after"),
        ("type octile\nwidth 3\n", "bad.map:2: expected `height"),
    ] {
        let message = map_error(text);
        assert!(message.contains(expected), "{message}");
    }
    let scen = |text: &str| movingai::parse_scen(Path::new("bad.scen"), text);
    assert!(scen("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.41421356\n").unwrap()[0].optimal > 2.414);
    for (text, expected) in [
        ("", "the file is empty"),
        ("version 2\n", "bad.scen:1: expected `version 1`"),
        ("version 1\n0\tm.map\t3\n", "bad.scen:2: expected 9 tab-separated fields, found 3"),
        ("version 1\n0\tm.map\t3\t2\tx\t0\t2\t1\t2.0\n", "bad.scen:2: start x `x`"),
        ("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\tnan\n", "bad.scen:2: optimal length `nan`"),
    ] {
        let e = scen(text).unwrap_err();
        assert!(matches!(e, LoadError::MovingAi { .. }) && e.to_string().contains(expected), "{e}");
    }
}

#[test]
fn a_scenario_names_a_moving_ai_map_and_its_cell_size() {
    let dir = std::env::temp_dir().join(format!("kinopath-movingai-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map_path = fixtures().join("movingai/Berlin_0_256.map");
    let ron = format!(
        "Scenario(name: \"berlin\", map: MovingAi(map: {map_path:?}, cell_m: 0.5), start: (x: 75.0, y: 120.0, theta: 0.0), goal: (x: 120.0, y: 120.0, theta: 0.0), vehicle: Preset(\"delivery_robot\"))"
    );
    let file = dir.join("berlin.ron");
    std::fs::write(&file, &ron).unwrap();
    let world = kinopath::load_world(file.to_str().unwrap(), &kinopath::load::LoadOptions::default()).unwrap();
    let spec = world.map.grid.spec();
    assert_eq!((spec.width(), spec.height(), spec.resolution_m()), (256, 256, 0.5));
    // The file's cells, north up, at half a metre.
    let map = movingai::load_map(&map_path).unwrap();
    let expect = map.to_grid(0.5).unwrap();
    assert_eq!(world.map.grid.to_cells(), expect.to_cells());
    // The scenario survives its own RON.
    let again = kinopath::load::ronfile::parse(&file, &world.scenario.to_ron()).unwrap();
    assert_eq!(again, world.scenario);
    // A cell size out of range is named.
    std::fs::write(&file, ron.replace("cell_m: 0.5", "cell_m: -1.0")).unwrap();
    let e = kinopath::load_world(file.to_str().unwrap(), &kinopath::load::LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("map.cell_m"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
