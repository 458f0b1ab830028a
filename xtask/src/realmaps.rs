//! `cargo xtask realmaps`: plans seeded, certainly solvable start and goal
//! pairs ([`kinopath::queries`], Nav2's benchmark protocol) on real SLAM
//! maps and Nav2's planner-benchmark maps, for a small robot, the TPCAP car
//! and the bus where the map has room for it, with default settings and the
//! field built once per map and vehicle. Every found plan is checked against
//! the map's own pixels by the exact footprint test, pose by pose, and its
//! ends against the query. Writes `target/bench/realmaps.json`.

use anyhow::{Context, Result, bail};
use kinopath::pipeline::{Found, Outcome, Planner};
use kinopath::queries::{DiscRoutes, MIN_DISTANCE_M};
use kinopath::scenario::{MapSource, PlannerSettings, Scenario, VehicleChoice};
use kinopath::vehicle_model::{Footprint, Pose2, VehicleParams};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The vehicles planned for, smallest first.
const VEHICLES: [&str; 3] = ["delivery_robot", "tpcap", "gaz_a65r32"];

/// Threads of the pool every query runs in.
const THREADS: usize = 2;

/// Options of `cargo xtask realmaps`.
pub struct Settings {
    /// Pairs per map and vehicle.
    pub pairs: usize,
    /// The seed of the pairs.
    pub seed: u64,
    /// Folders whose `*.yaml` maps are planned on, and single maps.
    pub maps: Vec<PathBuf>,
    /// Only maps whose name contains this.
    pub only: Option<String>,
    /// Only this vehicle.
    pub vehicle: Option<String>,
    /// Synthetic office floors ([`kinopath::building`]) planned on too, by seed.
    pub buildings: Vec<u64>,
    /// The `--maps` given, when not the default.
    maps_given: Option<String>,
}

impl Settings {
    /// Parses `[--pairs N] [--seed S] [--maps DIR_OR_YAML,…] [--buildings A-B] [--only NAME] [--vehicle PRESET]`.
    pub fn parse(args: &[String]) -> Result<Self> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut settings = Self {
            pairs: 30,
            seed: 1,
            maps: Self::default_maps(&root),
            only: None,
            vehicle: None,
            buildings: (1..=8).collect(),
            maps_given: None,
        };
        let mut it = args.iter();
        while let Some(flag) = it.next() {
            let value = it.next().with_context(|| format!("{flag}: expected a value after it"))?;
            match flag.as_str() {
                "--pairs" => {
                    settings.pairs = value.parse().ok().filter(|&n| n > 0).context("--pairs: a whole number ≥ 1")?;
                }
                "--seed" => settings.seed = value.parse().context("--seed: a whole number")?,
                "--maps" => {
                    settings.maps = value.split(',').map(PathBuf::from).collect();
                    settings.maps_given = Some(value.clone());
                }
                "--only" => settings.only = Some(value.clone()),
                "--vehicle" => settings.vehicle = Some(value.clone()),
                "--buildings" => {
                    let (a, b) = value.split_once('-').unwrap_or((value, value));
                    let (a, b): (u64, u64) =
                        (a.parse().context("--buildings: A-B")?, b.parse().context("--buildings: A-B")?);
                    settings.buildings = (a..=b).collect();
                }
                other => bail!("cargo xtask realmaps: unknown option `{other}`"),
            }
        }
        Ok(settings)
    }

    /// Nav2's maps from the project's benchmark material when it is beside
    /// the checkout (the 4 M-cell planner-benchmark maps are only there),
    /// else the copies under `fixtures/nav2`; and the project's own ROS map.
    fn default_maps(root: &Path) -> Vec<PathBuf> {
        let shared = root.join("../shared/benchmarks/nav2");
        let nav2 = if shared.is_dir() { shared } else { root.join("fixtures/nav2") };
        vec![nav2, root.join("fixtures/ros/warehouse.yaml")]
    }

    /// The maps' YAML files, in name order within each folder.
    fn yaml_files(&self) -> Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        for entry in &self.maps {
            if entry.is_dir() {
                let mut found: Vec<PathBuf> = std::fs::read_dir(entry)
                    .with_context(|| format!("reading {}", entry.display()))?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
                    .collect();
                found.sort();
                files.extend(found);
            } else if entry.exists() {
                files.push(entry.clone());
            } else {
                eprintln!("skipping {}: not found", entry.display());
            }
        }
        let dir = Path::new("target/bench/buildings");
        for &seed in &self.buildings {
            files.push(
                kinopath::building::building(seed).write(dir).with_context(|| format!("writing {}", dir.display()))?,
            );
        }
        if let Some(only) = &self.only {
            files.retain(|f| f.file_stem().is_some_and(|s| s.to_string_lossy().contains(only.as_str())));
        }
        Ok(files)
    }
}

/// What one query gave.
struct Query {
    found: bool,
    status: &'static str,
    /// Pocket, heuristic, search and smoothing, s.
    planning_s: f64,
    expanded: usize,
    /// Successors generated, and analytic shots tried.
    generated: usize,
    shots: usize,
    /// Obstacle-heuristic cells settled.
    heuristic_cells: usize,
    search_s: f64,
    length_ratio: f64,
    clearance_m: f64,
    /// What was wrong with a found plan: a pose in collision, an end off.
    violation: Option<String>,
}

/// The checks of a found plan against the map's own pixels and the query.
fn check(world: &kinopath::World, outcome: &Outcome, start: &Pose2, goal: &Pose2) -> Option<String> {
    let Found { plan, smoothed, .. } = outcome.found()?;
    let footprint = Footprint::of(&world.vehicle);
    let raw = plan.poses.iter().map(|p| p.pose);
    let smooth = smoothed.poses.iter().map(|p| p.pose);
    for (i, pose) in raw.chain(smooth).enumerate() {
        if world.map.grid.convex_polygon_hits(&footprint.corners_at(&pose)) {
            return Some(format!(
                "pose {i} ({:.3}, {:.3}, {:.3}) meets an occupied pixel",
                pose.x(),
                pose.y(),
                pose.theta()
            ));
        }
    }
    for (name, poses) in [
        ("raw", plan.poses.iter().map(|p| p.pose).collect::<Vec<_>>()),
        ("smoothed", smoothed.poses.iter().map(|p| p.pose).collect()),
    ] {
        let (first, last) = (poses[0], poses[poses.len() - 1]);
        if first.distance_to(start) > 0.01 || first.heading_error_to(start) > 1f64.to_radians() {
            return Some(format!("the {name} path starts {:.3} m off", first.distance_to(start)));
        }
        if last.distance_to(goal) > 0.01 || last.heading_error_to(goal) > 1f64.to_radians() {
            return Some(format!(
                "the {name} path ends {:.3} m, {:.2}° off the goal",
                last.distance_to(goal),
                last.heading_error_to(goal).to_degrees()
            ));
        }
    }
    None
}

fn query(planner: &Planner<'_>, world: &kinopath::World, start: Pose2, goal: Pose2) -> Result<Query> {
    let outcome = planner.plan(start, goal)?;
    let t = outcome.timings;
    let stats = outcome.stats();
    let (length_ratio, clearance_m) = match outcome.found() {
        Some(Found { smoothed: s, .. }) => {
            let radius = world.vehicle.min_turning_radius_m();
            let bound = kinopath::hybrid_astar::reeds_shepp::distance_m(&start, &goal, radius).unwrap_or(f64::NAN);
            (s.stats.after.length_m / bound, s.stats.after.min_clearance_m)
        }
        None => (f64::NAN, f64::NAN),
    };
    Ok(Query {
        found: outcome.result.is_ok(),
        status: outcome.status(),
        planning_s: t.pocket + t.heuristic + t.search + t.smoothing,
        expanded: stats.expanded,
        generated: stats.generated,
        shots: stats.analytic_attempts,
        heuristic_cells: stats.heuristic_cells,
        search_s: stats.search_time.as_secs_f64(),
        length_ratio,
        clearance_m,
        violation: check(world, &outcome, &start, &goal),
    })
}

fn quantile(values: &[f64], q: f64) -> f64 {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    if sorted.is_empty() { f64::NAN } else { crate::report::quantile(&sorted, q) }
}

/// The table's heading.
/// The section of `docs/benchmarks.md` this command writes.
pub(crate) const SECTION: crate::report::Section = crate::report::Section {
    name: "realmaps",
    title: "## Real maps",
    headers: &[
        "| map | cells | vehicle | found | planning ms: median / p95 / worst | field ms | cold ms: median / worst | expansions (median) | expansions/s | length / Reeds–Shepp | least clearance m |",
    ],
};

const HEADING: &str = "map                   vehicle         pairs found  plan ms: median    p95  worst | field ms | cold median  worst | expanded  exp/s  | length/RS  least clearance m";

/// Plans the pairs of one map and vehicle: a line of the table and a row of
/// the report, with every failure and violation added to `problems`.
fn plan_pairs(
    pool: &rayon::ThreadPool,
    settings: &Settings,
    yaml: &Path,
    vehicle: &str,
    out: &mut String,
    problems: &mut Vec<String>,
) -> Result<serde_json::Value> {
    let params = VehicleParams::preset(vehicle)?;
    let source = MapSource::RosMap { yaml: yaml.to_owned() };
    let planner_settings = PlannerSettings::default();
    let map = source
        .resolve(&kinopath::load::rosmap::map_name(yaml), &planner_settings, Path::new(""))
        .with_context(|| format!("loading {}", yaml.display()))?;
    let routes = DiscRoutes::new(&map, &params)?;
    let pairs = routes.pairs(settings.pairs, settings.seed, MIN_DISTANCE_M);
    // The folder too: two maps of one name may come from two places.
    let folder = yaml.parent().and_then(Path::file_name).map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    let name = format!("{folder}/{}", map.name);
    if pairs.len() < settings.pairs {
        let _ =
            writeln!(out, "{name:<21} {vehicle:<15} does not fit: {} of {} pairs drawn", pairs.len(), settings.pairs);
        return Ok(json!({ "map": name, "vehicle": vehicle, "fits": false, "pairs": pairs.len() }));
    }
    // The world of the first pair; the planner plans every pair on its field.
    let scenario = Scenario {
        name: name.clone(),
        map: source,
        start: map.frame.to_input(pairs[0].0),
        goal: map.frame.to_input(pairs[0].1),
        vehicle: VehicleChoice::Preset(vehicle.to_owned()),
        planner: planner_settings,
    };
    let world = kinopath::World { scenario, vehicle: params, start: pairs[0].0, goal: pairs[0].1, map };
    let (planner, field_s) = pool.install(|| -> Result<_> {
        let t = Instant::now();
        let planner = Planner::new(&world)?;
        Ok((planner, t.elapsed().as_secs_f64()))
    })?;
    let mut queries = Vec::new();
    for (i, &(start, goal)) in pairs.iter().enumerate() {
        let q = pool.install(|| query(&planner, &world, start, goal))?;
        if !q.found {
            problems.push(format!("{name} {vehicle} pair {i}: {} ({start:?} → {goal:?})", q.status));
        }
        if let Some(v) = &q.violation {
            problems.push(format!("{name} {vehicle} pair {i}: {v}"));
        }
        queries.push(q);
    }
    let found: Vec<&Query> = queries.iter().filter(|q| q.found).collect();
    let planning: Vec<f64> = queries.iter().map(|q| q.planning_s).collect();
    let cold: Vec<f64> = planning.iter().map(|p| p + field_s).collect();
    let expanded: Vec<f64> = queries.iter().map(|q| q.expanded as f64).collect();
    // Searches of a few expansions are timed mostly by their set-up.
    let rate: Vec<f64> = queries
        .iter()
        .filter(|q| q.search_s > 0.0 && q.expanded > 100)
        .map(|q| q.expanded as f64 / q.search_s)
        .collect();
    let ratio: Vec<f64> = found.iter().map(|q| q.length_ratio).collect();
    let least = found.iter().map(|q| q.clearance_m).fold(f64::INFINITY, f64::min);
    let ms = |v: f64| v * 1e3;
    let _ = writeln!(
        out,
        "{name:<21} {vehicle:<15} {:5} {:5}  {:14.1} {:6.1} {:6.1} | {:8.1} | {:11.1} {:6.1} | {:8.0} {:6.0}k | {:9.2}  {:6.3}",
        queries.len(),
        found.len(),
        ms(quantile(&planning, 0.5)),
        ms(quantile(&planning, 0.95)),
        ms(quantile(&planning, 1.0)),
        ms(field_s),
        ms(quantile(&cold, 0.5)),
        ms(quantile(&cold, 1.0)),
        quantile(&expanded, 0.5),
        quantile(&rate, 0.5) / 1e3,
        quantile(&ratio, 0.5),
        least
    );
    let spread = |v: &[f64]| json!({ "median": quantile(v, 0.5), "p95": quantile(v, 0.95), "worst": quantile(v, 1.0) });
    Ok(json!({
        "map": name, "vehicle": vehicle, "fits": true,
        "cells": world.map.grid.spec().cell_count(), "resolution_m": world.map.grid.spec().resolution_m(),
        "pairs": queries.len(), "found": found.len(), "field_s": field_s,
        "planning_s": spread(&planning), "cold_s": spread(&cold),
        "expanded_median": quantile(&expanded, 0.5), "expansions_per_s_median": quantile(&rate, 0.5),
        "length_over_rs_median": quantile(&ratio, 0.5), "least_clearance_m": least,
        "queries": queries.iter().zip(&pairs).map(|(q, (s, g))| json!({
            "start": [s.x(), s.y(), s.theta()], "goal": [g.x(), g.y(), g.theta()],
            "status": q.status, "planning_s": q.planning_s, "expanded": q.expanded,
            "generated": q.generated, "shots": q.shots, "heuristic_cells": q.heuristic_cells,
            "search_s": q.search_s, "length_over_rs": q.length_ratio, "clearance_m": q.clearance_m,
            "violation": q.violation,
        })).collect::<Vec<_>>(),
    }))
}

/// Plans every map and vehicle, prints the table and writes the report.
pub fn run(settings: &Settings, write_docs: bool) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(THREADS).build().context("building the rayon pool")?;
    let started = Instant::now();
    let mut out = format!("{HEADING}\n");
    let mut rows = Vec::new();
    let mut problems = Vec::new();
    for yaml in settings.yaml_files()? {
        for vehicle in VEHICLES {
            if settings.vehicle.as_deref().is_none_or(|v| v == vehicle) {
                rows.push(plan_pairs(&pool, settings, &yaml, vehicle, &mut out, &mut problems)?);
            }
        }
    }
    let _ = writeln!(
        out,
        "\n(all in {:.0} s, rayon pool of {THREADS} threads, seed {}, {} pairs per map and vehicle)",
        started.elapsed().as_secs_f64(),
        settings.seed,
        settings.pairs
    );
    print!("{out}");
    for p in &problems {
        println!("  {p}");
    }
    std::fs::create_dir_all("target/bench").context("creating target/bench")?;
    let machine = crate::report::machine();
    // Only a run over every map and vehicle stands for the table.
    let whole = settings.only.is_none() && settings.vehicle.is_none() && settings.maps_given.is_none();
    SECTION.write(write_docs, whole, &markdown(settings, &rows))?;
    let report = json!({
        "threads": THREADS, "seed": settings.seed, "pairs": settings.pairs, "machine": machine,
        "rows": rows, "problems": problems,
    });
    std::fs::write("target/bench/realmaps.json", serde_json::to_string_pretty(&report)?)
        .context("writing target/bench/realmaps.json")?;
    println!("wrote target/bench/realmaps.json");
    Ok(())
}

/// The table of `rows` as Markdown, with how it was made at its head.
fn markdown(settings: &Settings, rows: &[serde_json::Value]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}\n", SECTION.title);
    let _ = writeln!(
        out,
        "{}, default settings, {} pairs per map and vehicle (seed {}), drawn by Nav2's protocol and kept only where a disc holding the whole footprint fits all along some route (`kinopath::queries`). Planning is the pocket search, heuristic, search and smoothing with the map's field kept; cold adds the field's build. Every found plan is checked pose by pose against the map's pixels. Nav2's maps are its `depot` and `warehouse` SLAM maps and its 2000 × 2000 planner-benchmark maps; `ros/warehouse` is the project's own; `buildings/building-N` are synthetic office floors (`kinopath::building`).\n",
        SECTION.head(THREADS),
        settings.pairs,
        settings.seed
    );
    let _ = writeln!(out, "{}", SECTION.headers[0]);
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    let ms = |v: &serde_json::Value| v.as_f64().map_or_else(|| "–".to_owned(), |s| format!("{:.1}", s * 1e3));
    for r in rows {
        if r["fits"] != json!(true) {
            let _ = writeln!(
                out,
                "| {} | | {} | no room: {} pairs drawn | | | | | | | |",
                r["map"].as_str().unwrap_or(""),
                r["vehicle"].as_str().unwrap_or(""),
                r["pairs"]
            );
            continue;
        }
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} / {} | {} / {} / {} | {} | {} / {} | {:.0} | {:.0} k | {:.2} | {:.3} |",
            r["map"].as_str().unwrap_or(""),
            r["cells"],
            r["vehicle"].as_str().unwrap_or(""),
            r["found"],
            r["pairs"],
            ms(&r["planning_s"]["median"]),
            ms(&r["planning_s"]["p95"]),
            ms(&r["planning_s"]["worst"]),
            ms(&r["field_s"]),
            ms(&r["cold_s"]["median"]),
            ms(&r["cold_s"]["worst"]),
            r["expanded_median"].as_f64().unwrap_or(f64::NAN),
            r["expansions_per_s_median"].as_f64().unwrap_or(f64::NAN) / 1e3,
            r["length_over_rs_median"].as_f64().unwrap_or(f64::NAN),
            r["least_clearance_m"].as_f64().unwrap_or(f64::NAN),
        );
    }
    out
}
