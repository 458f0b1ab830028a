//! What each fuzz target checks, as plain functions of the input bytes.
//!
//! `cargo fuzz run <target>` calls these through `fuzz_targets/*.rs`; the
//! regression test `crates/kinopath/tests/facade/fuzz_regressions.rs` includes
//! this file and replays every input committed under `fuzz/regressions/`, so a
//! crash once found stays fixed on every CI run. A function returns quietly
//! when the input is rejected with an error and panics when a promise breaks:
//! a panic inside the planner, a scenario that does not survive its own RON,
//! a grid that disagrees with the file it came from, a found path that
//! touches an obstacle or misses the goal.

use kinopath::hybrid_astar::heuristic::{CornerRule, grid_distances};
use kinopath::load::{movingai, ronfile, rosmap, tpcap};
use kinopath::scenario::{Bounds, MapSource, Obstacle, PlannerSettings, Scenario, VehicleChoice};
use kinopath::soak::{self, SoakOutcome};
use kinopath::vehicle_model::Pose2;
use kinopath::voronoi_field::{FieldConfig, VoronoiField};
use std::path::Path;

/// Grids larger than this are refused by the fuzzed scenarios' own limit, so
/// one input costs milliseconds, not seconds (the limit itself is fuzzed too).
const FUZZ_MAX_CELLS: usize = 1 << 20;

/// Fields are built for grids up to this size.
const FUZZ_FIELD_CELLS: usize = 1 << 16;

/// The two parts of an input that carries two files, split at the first NUL.
fn split(data: &[u8]) -> (&[u8], &[u8]) {
    match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[]),
    }
}

/// Validates, rasterises and builds the field of a scenario whose map is
/// given inline; a ROS map would name files outside the input.
fn resolve_inline(scenario: &mut Scenario) {
    if !matches!(scenario.map, MapSource::Obstacles { .. }) {
        return;
    }
    scenario.planner.max_grid_cells = scenario.planner.max_grid_cells.min(FUZZ_MAX_CELLS);
    if let Ok(world) = scenario.resolve(Path::new("")) {
        let cells = world.map.grid.spec().width() * world.map.grid.spec().height();
        assert!(cells <= FUZZ_MAX_CELLS, "{cells} cells passed a limit of {FUZZ_MAX_CELLS}");
        if cells <= FUZZ_FIELD_CELLS {
            let _ = world.voronoi_field();
        }
    }
}

/// A RON scenario: parsed, written back and parsed again to the same text,
/// then validated and rasterised.
pub fn ron_scenario(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.ron");
    let Ok(mut scenario) = ronfile::parse(path, text) else { return };
    let written = scenario.to_ron();
    let again = ronfile::parse(path, &written)
        .unwrap_or_else(|e| panic!("a parsed scenario's own RON does not parse: {e}\n{written}"));
    assert_eq!(again.to_ron(), written, "the scenario changed on its way through RON");
    resolve_inline(&mut scenario);
}

/// A TPCAP case CSV: parsed, then validated and rasterised.
pub fn tpcap_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut scenario) = tpcap::parse(Path::new("Case.csv"), text) else { return };
    resolve_inline(&mut scenario);
}

/// A ROS map: the YAML text, a NUL, then the PGM bytes. The grid must have
/// the image's size and block exactly the pixels that are not clearly free.
pub fn ros_map(data: &[u8]) {
    let (yaml, pgm) = split(data);
    let Ok(yaml) = std::str::from_utf8(yaml) else { return };
    let (Ok(map), Ok(image)) =
        (rosmap::parse_yaml(Path::new("map.yaml"), yaml), rosmap::parse_pgm(Path::new("map.pgm"), pgm))
    else {
        return;
    };
    let unknown = if data.len().is_multiple_of(2) { rosmap::UnknownSpace::Blocked } else { rosmap::UnknownSpace::Free };
    let Ok(grid) = rosmap::grid_of(&map, &image, Path::new("map.pgm"), &kinopath::LocalFrame::INPUT, unknown) else {
        return;
    };
    let spec = grid.spec();
    assert_eq!((spec.width(), spec.height()), (image.width, image.height));
    for (i, &sample) in image.samples.iter().enumerate() {
        let (col, row) = (i % image.width, i / image.width);
        let cell = kinopath::grid::Cell { ix: col, iy: image.height - 1 - row };
        assert_eq!(
            grid.is_occupied(cell),
            map.blocks(sample, image.maxval, unknown),
            "pixel ({col}, {row}) = {sample}"
        );
    }
    if spec.width() * spec.height() <= FUZZ_FIELD_CELLS {
        let _ = VoronoiField::build(&grid, &FieldConfig::default());
    }
}

/// A Moving AI `.map`, a NUL, then a `.scen`. The grid blocks what the map
/// blocks; for queries on the map, grid distances are symmetric and never
/// shorter than the octile distance.
pub fn movingai(data: &[u8]) {
    let (map_bytes, scen_bytes) = split(data);
    let Ok(map_text) = std::str::from_utf8(map_bytes) else { return };
    let Ok(map) = movingai::parse_map(Path::new("fuzz.map"), map_text) else { return };
    let (w, h) = (map.width, map.height);
    if w * h > FUZZ_MAX_CELLS {
        return;
    }
    let grid = map.to_grid(1.0).expect("a parsed map makes a grid");
    for row in 0..h {
        for x in 0..w {
            let cell = kinopath::grid::Cell { ix: x, iy: h - 1 - row };
            assert_eq!(grid.is_occupied(cell), map.is_blocked((x, row)), "cell ({x}, {row})");
        }
    }
    let Ok(scen_text) = std::str::from_utf8(scen_bytes) else { return };
    let Ok(queries) = movingai::parse_scen(Path::new("fuzz.scen"), scen_text) else { return };
    let index = |(x, row): (usize, usize)| row * w + x;
    for q in queries.iter().filter(|q| q.start.0 < w && q.start.1 < h && q.goal.0 < w && q.goal.1 < h).take(4) {
        let there = grid_distances(&map.blocked, w, h, index(q.start), CornerRule::NoCornerCutting)[index(q.goal)];
        let back = grid_distances(&map.blocked, w, h, index(q.goal), CornerRule::NoCornerCutting)[index(q.start)];
        let both_unreachable = there.is_infinite() && back.is_infinite();
        let close = (there - back).abs() <= 1e-9 * there.min(back).max(1.0);
        assert!(both_unreachable || close, "{q:?}: {there} there, {back} back");
        let (dx, dy) = (q.start.0.abs_diff(q.goal.0) as f64, q.start.1.abs_diff(q.goal.1) as f64);
        let octile = dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy);
        assert!(there >= octile - 1e-9, "{q:?}: {there} is shorter than the octile {octile}");
    }
}

/// Reads a fuzz input a byte at a time, zeros once it runs out.
struct Bytes<'a>(std::slice::Iter<'a, u8>);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        self.0.next().copied().unwrap_or(0)
    }

    /// A value in `[lo, hi]` in 256 steps.
    fn within(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * f64::from(self.byte()) / 255.0
    }
}

/// A small world from the bytes, planned end to end: obstacles of every
/// kind, start and goal anywhere (on or off the map, in collision or not),
/// either vehicle. Every answer must be a typed no-path or a path whose every
/// pose clears the obstacles as given and that ends exactly on the goal.
pub fn plan(data: &[u8]) {
    let scenario = small_world(data);
    match soak::check(&scenario) {
        SoakOutcome::Found | SoakOutcome::NoPath(_) | SoakOutcome::Invalid(_) => {}
        SoakOutcome::Error(e) | SoakOutcome::Violation(e) => panic!("{e}\n{}", scenario.to_ron()),
    }
}

/// Values a fuzzed setting takes: the edges of every range the settings
/// have, and far past them.
const REALS: [&str; 16] = [
    "0.0", "-1.0", "1e-300", "1e-9", "0.0001", "0.001", "0.01", "0.5", "1.0", "3.0", "100.0", "1000.0", "1e9", "1e300",
    "inf", "NaN",
];
const COUNTS: [&str; 10] = ["0", "1", "2", "3", "16", "100", "65535", "10000000", "4294967296", "18446744073709551615"];

/// A small world from the first part of the input (as [`plan`] makes it),
/// with its every planner setting (search, pocket, field, smoother,
/// profile, tracker and the budgets) replaced by a value the second part
/// picks: a number at an edge of its range or far past it. The scenario
/// is written to RON, its `planner` section's numbers replaced, and read
/// back; one that reads must be refused by validation or planned without a
/// panic, and what is found must be clear of the obstacles and on the
/// goal. The work caps are then held to what one input may cost (the
/// search's and the pocket's expansions, the smoother's iterations, the
/// drive's simulated time), as the clock is set aside; every other value is
/// as picked.
pub fn settings(data: &[u8]) {
    let (world, picks) = split(data);
    let mut scenario = small_world(world);
    // The clock decides nothing here either: a crash must reproduce.
    scenario.planner.query_budget_s = 1e6;
    scenario.planner.search.time_budget_s = 1e6;
    let text = scenario.to_ron();
    let Some(at) = text.find("planner:") else { return };
    let mut b = Bytes(picks.iter());
    let mut out = String::with_capacity(text.len());
    out.push_str(&text[..at]);
    for line in text[at..].split_inclusive('\n') {
        out.push_str(&fuzz_setting(line, &mut b));
    }
    let Ok(mut fuzzed) = ronfile::parse(Path::new("fuzz.ron"), &out) else { return };
    let p = &mut fuzzed.planner;
    p.max_grid_cells = p.max_grid_cells.min(FUZZ_MAX_CELLS);
    p.search.max_expansions = Some(p.search.max_expansions.map_or(5_000, |m| m.min(5_000)));
    p.pocket.max_expansions = p.pocket.max_expansions.min(5_000);
    p.smoother.max_iterations = Some(p.smoother.max_iterations.unwrap_or(500).min(500));
    // Comparisons, not `min`: a NaN stays for validation to refuse.
    if p.tracker.max_time_s > 300.0 {
        p.tracker.max_time_s = 300.0;
    }
    match soak::check(&fuzzed) {
        SoakOutcome::Found | SoakOutcome::NoPath(_) | SoakOutcome::Invalid(_) => {}
        SoakOutcome::Error(e) | SoakOutcome::Violation(e) => panic!("{e}\n{out}"),
    }
}

/// `line` with the number after `key:` replaced by a pick from `b` (a zero
/// byte keeps it), integers by counts and reals by reals.
fn fuzz_setting(line: &str, b: &mut Bytes) -> String {
    let Some((key, rest)) = line.split_once(": ") else { return line.to_owned() };
    let value = rest.trim_end().trim_end_matches(',');
    let (inner, wrap) = match value.strip_prefix("Some(").and_then(|v| v.strip_suffix(')')) {
        Some(inner) => (inner, true),
        None => (value, false),
    };
    let pick = usize::from(b.byte());
    if pick == 0 {
        return line.to_owned();
    }
    let new = if inner.parse::<u64>().is_ok() {
        COUNTS[pick % COUNTS.len()]
    } else if inner.parse::<f64>().is_ok() {
        REALS[pick % REALS.len()]
    } else {
        return line.to_owned();
    };
    let end = &rest[rest.trim_end().trim_end_matches(',').len()..];
    if wrap { format!("{key}: Some({new}){end}") } else { format!("{key}: {new}{end}") }
}

/// The world [`plan`] makes of its input (public for the regression test's messages).
#[must_use]
pub fn small_world(data: &[u8]) -> Scenario {
    let mut b = Bytes(data.iter());
    let size = b.within(10.0, 30.0).round();
    let resolution_m = [0.1, 0.2, 0.25][usize::from(b.byte() % 3)];
    let vehicle = if b.byte() % 2 == 0 { "tpcap" } else { "gaz_a65r32" };
    let count = usize::from(b.byte() % 7);
    let mut obstacles = Vec::with_capacity(count);
    for _ in 0..count {
        let centre = [b.within(-2.0, size + 2.0), b.within(-2.0, size + 2.0)];
        obstacles.push(match b.byte() % 3 {
            0 => Obstacle::Circle { centre, radius_m: b.within(0.0, 4.0) },
            1 => Obstacle::Rectangle {
                centre,
                length_m: b.within(0.05, 12.0),
                width_m: b.within(0.05, 6.0),
                heading_rad: b.within(0.0, std::f64::consts::PI),
            },
            _ => {
                let n = 3 + usize::from(b.byte() % 5);
                let vertices =
                    (0..n).map(|_| [centre[0] + b.within(-4.0, 4.0), centre[1] + b.within(-4.0, 4.0)]).collect();
                Obstacle::Polygon { vertices }
            }
        });
    }
    let pose = |b: &mut Bytes| {
        let (x, y) = (b.within(-1.0, size + 1.0), b.within(-1.0, size + 1.0));
        Pose2::new(x, y, b.within(-std::f64::consts::PI, std::f64::consts::PI))
    };
    let (start, goal) = (pose(&mut b), pose(&mut b));
    // Bounded by expansions and iterations, never by the clock, so that a
    // crash reproduces on any machine and under any sanitizer.
    let mut planner = PlannerSettings::default();
    planner.query_budget_s = 1e6;
    planner.search.time_budget_s = 1e6;
    planner.search.max_expansions = Some(5_000);
    Scenario {
        name: "fuzz:plan".into(),
        map: MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: size, max_y: size },
            resolution_m,
            obstacles,
        },
        start,
        goal,
        vehicle: VehicleChoice::Preset(vehicle.into()),
        planner,
    }
}
