//! `cargo xtask bench`: the paper's Tables 1 and 2 reproduced on this machine,
//! side by side with the paper's figures, plus the field's time against grid
//! size on 1 and 2 threads and the time of re-planning on a warm field.
//!
//! Everything runs inside a rayon pool of [`THREADS`] threads (the machine's
//! cores), so the field is built in parallel as in `kinopath plan`. Times are
//! wall-clock medians and 90th percentiles over repeated runs of the whole
//! pipeline; the machine is shared, so compare figures from one run.

use crate::report::quantile;
use anyhow::{Context, Result, bail};
use kinopath::pipeline::{self, Outcome, Planner, Timings};
use kinopath::scenario::MapSource;
use kinopath::tracker::{Disturbance, Metrics};
use kinopath::vehicle_model::Pose2;
use kinopath::voronoi_field::VoronoiField;
use kinopath::{LoadOptions, World};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The pool's threads: the machine's two cores.
const THREADS: usize = 2;

/// The paper's Table 1, s: GVD (grid, GVD and field), heuristic, Hybrid A*,
/// smoothing, total; random scene and parking scene.
const PAPER_TABLE_1: [(&str, f64, f64); 5] = [
    ("field", 0.391, 0.375),
    ("heuristic", 0.016, 0.004),
    ("search", 0.516, 0.328),
    ("smoothing", 0.344, 0.031),
    ("total", 1.267, 0.738),
];

/// Settings of one `cargo xtask bench` run.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Runs of the whole pipeline per scene (per seed for random-100).
    pub repeats: usize,
    /// The random-100 seeds, first to last.
    pub seeds: (u64, u64),
    /// Grid sides for the field's scaling, cells.
    pub sides: Vec<usize>,
}

impl Default for Settings {
    fn default() -> Self {
        Self { repeats: 7, seeds: (1, 20), sides: vec![250, 500, 1000, 2000, 4000] }
    }
}

impl Settings {
    /// Parses `--repeats N`, `--seeds A-B` and `--sides A,B,…`.
    pub fn parse(args: &[String]) -> Result<Self> {
        let mut s = Self::default();
        let mut it = args.iter();
        while let Some(flag) = it.next() {
            let value = it.next().with_context(|| format!("{flag} needs a value"))?;
            match flag.as_str() {
                "--repeats" => {
                    s.repeats = value
                        .parse()
                        .ok()
                        .filter(|&n| n > 0)
                        .with_context(|| format!("--repeats `{value}`: expected a whole number of at least 1"))?;
                }
                "--seeds" => {
                    let (a, b) = value.split_once('-').with_context(|| format!("--seeds `{value}`: expected A-B"))?;
                    let parse =
                        |t: &str| t.parse::<u64>().with_context(|| format!("--seeds `{value}`: `{t}` is not a seed"));
                    s.seeds = (parse(a)?, parse(b)?);
                    if s.seeds.0 > s.seeds.1 {
                        bail!("--seeds `{value}`: the first seed is after the last");
                    }
                }
                "--sides" => {
                    s.sides = value
                        .split(',')
                        .map(|t| {
                            t.parse::<usize>()
                                .ok()
                                .filter(|&n| (2..=8000).contains(&n))
                                .with_context(|| format!("--sides `{value}`: `{t}` is not a side in 2..=8000"))
                        })
                        .collect::<Result<_>>()?;
                }
                _ => bail!("unknown option `{flag}` (expected --repeats N, --seeds A-B, --sides A,B,…)"),
            }
        }
        Ok(s)
    }
}

/// Median and 90th percentile (nearest rank) of `values`.
fn median_p90(values: &[f64]) -> (f64, f64) {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    (quantile(&v, 0.5), quantile(&v, 0.9))
}

/// The stages of Table 1 from one run's timings, s.
fn stages(t: &Timings) -> [f64; 5] {
    // The paper's total is planning: field, heuristic, search and smoothing.
    [t.field, t.heuristic, t.search, t.smoothing, t.field + t.heuristic + t.search + t.smoothing]
}

/// `repeats` runs of the pipeline on `world`; the last outcome and every
/// run's stage times.
fn repeat_runs(world: &World, repeats: usize) -> Result<(Outcome, Vec<[f64; 5]>)> {
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let outcome = pipeline::run(world)?;
        if let Err(f) = &outcome.result {
            bail!("{}: no path ({})", world.scenario.name, f.kind);
        }
        times.push(stages(&outcome.timings));
        last = Some(outcome);
    }
    Ok((last.context("no runs")?, times))
}

fn column(times: &[[f64; 5]], stage: usize) -> Vec<f64> {
    times.iter().map(|t| t[stage]).collect()
}

fn ms(s: f64) -> String {
    format!("{:8.2}", s * 1e3)
}

/// Table 1: per-stage medians and 90th percentiles, with the paper's figures.
fn table_1(settings: &Settings, out: &mut String, report: &mut serde_json::Value) -> Result<()> {
    let parking = kinopath::load_world("parking", &LoadOptions::default())?;
    let (_, parking_times) = repeat_runs(&parking, settings.repeats)?;
    let mut all_random = Vec::new();
    let mut per_seed = Vec::new();
    let _ = writeln!(out, "\n## Table 1, per seed: random-100, median of {} runs each, ms", settings.repeats);
    let _ = writeln!(out, "{}", SECTION.headers[0]);
    for seed in settings.seeds.0..=settings.seeds.1 {
        let world = kinopath::load_world(&format!("random-100:{seed}"), &LoadOptions::default())?;
        let (outcome, times) = repeat_runs(&world, settings.repeats)?;
        let medians: Vec<f64> = (0..5).map(|k| median_p90(&column(&times, k)).0).collect();
        let expanded = outcome.stats().expanded;
        let _ = writeln!(
            out,
            "{seed:4}  {}   {}   {}   {}   {}  {expanded:8}",
            ms(medians[0]),
            ms(medians[1]),
            ms(medians[2]),
            ms(medians[3]),
            ms(medians[4])
        );
        per_seed.push(json!({ "seed": seed, "median_s": medians, "expanded": expanded }));
        all_random.extend(times);
    }
    let _ = writeln!(
        out,
        "\n## Table 1: planning time per stage ({THREADS} threads; random-100 over seeds {}–{}, {} runs each; parking {} runs)",
        settings.seeds.0, settings.seeds.1, settings.repeats, settings.repeats
    );
    let _ = writeln!(out, "{}", SECTION.headers[1]);
    let mut rows = Vec::new();
    for (k, (name, paper_random, paper_parking)) in PAPER_TABLE_1.iter().enumerate() {
        let (rm, rp) = median_p90(&column(&all_random, k));
        let (pm, pp) = median_p90(&column(&parking_times, k));
        let _ = writeln!(
            out,
            "{name:<10}  {} ms {} ms {:6.3} s {:8.1}× | {} ms {} ms {:6.3} s {:8.1}×",
            ms(rm),
            ms(rp),
            paper_random,
            paper_random / rm,
            ms(pm),
            ms(pp),
            paper_parking,
            paper_parking / pm
        );
        rows.push(json!({ "stage": name, "random_median_s": rm, "random_p90_s": rp, "random_paper_s": paper_random,
            "parking_median_s": pm, "parking_p90_s": pp, "parking_paper_s": paper_parking }));
    }
    report["table_1"] = json!({ "rows": rows, "random_per_seed": per_seed });
    Ok(())
}

/// Table 2: the smoothed path against the raw polyline, driven.
fn table_2(out: &mut String, report: &mut serde_json::Value) -> Result<()> {
    // The paper's Table 2 and its positioning accuracy: travel time s, speed
    // km/h, corrections; smoothed, polyline.
    let paper = [
        ("random-100:1", [64.0, 16.0, 8.0], [77.0, 11.0, 27.0], "50–250"),
        ("parking", [22.0, 8.0, 3.0], [24.0, 7.0, 12.0], "50–105"),
    ];
    let _ = writeln!(out, "\n## Table 2: driving the smoothed path and the raw polyline of the same plan");
    let _ = writeln!(out, "{}", SECTION.headers[2]);
    let mut rows = Vec::new();
    for (source, paper_smoothed, paper_polyline, accuracy) in paper {
        let world = kinopath::load_world(source, &LoadOptions::default())?;
        let outcome = pipeline::run(&world)?;
        let found = outcome.result.as_ref().map_err(|f| anyhow::anyhow!("{source}: no path ({})", f.kind))?;
        let smoothed = pipeline::smoothed_points(&found.smoothed);
        let polyline = pipeline::polyline_points(&found.plan);
        let settings = &world.scenario.planner;
        let mut noisy = settings.tracker.clone();
        noisy.disturbance = Some(Disturbance::default_noise(1));
        for (name, path, paper_row) in
            [("smoothed", &smoothed, paper_smoothed), ("polyline", &polyline, paper_polyline)]
        {
            for (noise, tracker) in [("none", &settings.tracker), ("noise+delay", &noisy)] {
                let driven = pipeline::drive(&world, path, &settings.profile, tracker)?;
                let m: &Metrics = &driven.drive.metrics;
                let _ = writeln!(
                    out,
                    "{source:<12}  {name:<8}  {noise:<12}  {:7.1}  ({:4.0}  {:5.2}×)     {:5.1} ({:4.0})   {:5}       ({:3.0})     {:10.0}  {:6.1} / {:4.2}",
                    m.travel_time_s,
                    paper_row[0],
                    paper_row[0] / m.travel_time_s,
                    m.average_speed_mps * 3.6,
                    paper_row[1],
                    m.direction_corrections,
                    paper_row[2],
                    m.max_cross_track_m * 1e3,
                    m.goal_position_error_m * 1e3,
                    m.goal_heading_error_rad.to_degrees()
                );
                rows.push(json!({ "scene": source, "path": name, "disturbances": noise, "metrics": m }));
            }
        }
        let _ = writeln!(out, "{source:<12}  the paper's positioning accuracy: {accuracy} mm");
    }
    report["table_2"] = json!(rows);
    Ok(())
}

/// `world` rasterised again with `side × side` cells over the same bounds.
fn at_side(world: &World, side: usize) -> Result<World> {
    let mut scenario = world.scenario.clone();
    let MapSource::Obstacles { bounds, resolution_m, .. } = &mut scenario.map else {
        bail!("{}: not an obstacle map", scenario.name);
    };
    *resolution_m = (bounds.max_x - bounds.min_x).max(bounds.max_y - bounds.min_y) / side as f64;
    Ok(scenario.resolve(Path::new("."))?)
}

/// The field's time against grid size, on 1 and on 2 threads.
fn field_scaling(settings: &Settings, out: &mut String, report: &mut serde_json::Value) -> Result<()> {
    let base = kinopath::load_world("random-100:1", &LoadOptions::default())?;
    let _ = writeln!(
        out,
        "\n## The whole field against grid size: random-100 (200 m × 200 m), median of {} builds",
        settings.repeats.min(5)
    );
    let _ = writeln!(out, "{}   (the field keeps {} bytes a cell)", SECTION.headers[3], VoronoiField::BYTES_PER_CELL);
    let mut rows = Vec::new();
    for &side in &settings.sides {
        let world = at_side(&base, side)?;
        let mut medians = [0.0; 2];
        for (slot, threads) in [1, 2].into_iter().enumerate() {
            let times: Vec<f64> = (0..settings.repeats.min(5))
                .map(|_| {
                    let t = Instant::now();
                    VoronoiField::build_with_threads(&world.map.grid, &world.field_config(), threads)
                        .map(|_| t.elapsed().as_secs_f64())
                })
                .collect::<Result<_, _>>()?;
            medians[slot] = median_p90(&times).0;
        }
        let cells = side * side;
        let _ = writeln!(
            out,
            "{:>10}   {}      {}      {:5.2}×   {:8.1}",
            format!("{side}²"),
            ms(medians[0]),
            ms(medians[1]),
            medians[0] / medians[1],
            medians[1] * 1e9 / cells as f64
        );
        rows.push(json!({ "side": side, "one_thread_s": medians[0], "two_threads_s": medians[1] }));
    }
    report["field_scaling"] = json!(rows);
    Ok(())
}

/// Updating the field after an edit of the grid against building it afresh:
/// squares of 1, 100 and 10 000 cells set down at seeded random places on a
/// 2000 × 2000 map (each taken away again, untimed, before the next).
fn field_updates(settings: &Settings, out: &mut String, report: &mut serde_json::Value) -> Result<()> {
    let side = 2000;
    let world = at_side(&kinopath::load_world("random-100:1", &LoadOptions::default())?, side)?;
    let config = world.field_config();
    let mut grid = world.map.grid.clone();
    let builds: Vec<f64> = (0..settings.repeats.min(5))
        .map(|_| {
            let t = Instant::now();
            VoronoiField::build(&grid, &config).map(|_| t.elapsed().as_secs_f64())
        })
        .collect::<Result<_, _>>()?;
    let build = median_p90(&builds).0;
    let mut field = VoronoiField::build(&grid, &config)?;
    let _ = writeln!(
        out,
        "\n## Updating the field after an edit: random-100 at {side}², a square set down at {} random places, medians",
        2 * settings.repeats
    );
    let _ = writeln!(out, "{}", SECTION.headers[4]);
    let mut rng = kinopath::generate::SplitMix64::new(1);
    let mut next = |n: usize| (rng.next_u64() % n as u64) as usize;
    let mut rows = Vec::new();
    let mut prepare = None;
    for edge in [1, 10, 100] {
        let (mut times, mut obstacle_cells, mut field_cells) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..2 * settings.repeats {
            let (x0, y0) = (next(side - edge), next(side - edge));
            let before = grid.clone();
            for iy in y0..y0 + edge {
                for ix in x0..x0 + edge {
                    grid.set(kinopath::grid::Cell { ix, iy }, true);
                }
            }
            let stats = field.update(&grid)?;
            prepare.get_or_insert(stats.prepare.as_secs_f64());
            times.push(stats.total.saturating_sub(stats.prepare).as_secs_f64());
            obstacle_cells.push(stats.obstacle_cells as f64);
            field_cells.push(stats.field_cells as f64);
            grid = before;
            field.update(&grid)?;
        }
        let t = median_p90(&times).0;
        let _ = writeln!(
            out,
            "{:>10}   {}   {:>15.0} / {:<15.0}  {}      {:6.3}",
            edge * edge,
            ms(t),
            median_p90(&obstacle_cells).0,
            median_p90(&field_cells).0,
            ms(build),
            t / build
        );
        rows.push(json!({
            "cells": edge * edge,
            "update_s": t,
            "build_s": build,
            "obstacle_cells": median_p90(&obstacle_cells).0,
            "field_cells": median_p90(&field_cells).0,
        }));
    }
    let prepare = prepare.unwrap_or_default();
    let _ = writeln!(
        out,
        "(the first update after a build also prepares what later ones keep: {} ms, {:.2} of a build, untimed above)",
        ms(prepare).trim(),
        prepare / build
    );
    report["field_updates"] = json!({ "edits": rows, "prepare_s": prepare });
    Ok(())
}

/// Re-planning on a warm field against planning from scratch.
fn replanning(settings: &Settings, out: &mut String, report: &mut serde_json::Value) -> Result<()> {
    let _ = writeln!(
        out,
        "\n## Re-planning on the same map: a kept field against a fresh run, median of {} runs",
        settings.repeats
    );
    let _ = writeln!(out, "{}", SECTION.headers[5]);
    let mut rows = Vec::new();
    // A second goal on each map: the far end of the aisle, or the scene's own.
    for (source, goal) in [("random-100:1", None), ("parking", Some(Pose2::new(50.0, 20.0, 0.0)))] {
        let world = kinopath::load_world(source, &LoadOptions::default())?;
        let goal = goal.unwrap_or(world.goal);
        // From scratch: the same scene with that goal.
        let mut options = LoadOptions::default();
        options.goal = Some(goal);
        let scratch = kinopath::load_world(source, &options)?;
        let fresh: Vec<f64> = (0..settings.repeats)
            .map(|_| pipeline::run(&scratch).map(|o| o.timings.total))
            .collect::<Result<_, _>>()?;
        let planner = Planner::new(&world)?;
        let warm: Vec<f64> = (0..settings.repeats)
            .map(|_| planner.plan(world.start, goal).map(|o| o.timings.total))
            .collect::<Result<_, _>>()?;
        let (f, w) = (median_p90(&fresh).0, median_p90(&warm).0);
        let _ = writeln!(out, "{source:<14}  {}     {}   {:5.1} %", ms(f), ms(w), 100.0 * (1.0 - w / f));
        rows.push(json!({ "scene": source, "fresh_s": f, "replan_s": w }));
    }
    report["replanning"] = json!(rows);
    Ok(())
}

/// The section of `docs/benchmarks.md` this command writes.
pub(crate) const SECTION: crate::report::Section = crate::report::Section {
    name: "bench",
    title: "## The paper's tables",
    headers: &[
        "seed      field  heuristic     search  smoothing      total  expanded",
        "stage        random-100: median    p90   paper   paper/ours |  parking: median    p90   paper   paper/ours",
        "scene         path      disturbances   time s  (paper  paper/ours)   km/h (paper)   corrections (paper)   max error mm   goal mm / °",
        "     cells   1 thread ms  2 threads ms  speed-up   ns per cell (2 threads)",
        "edit cells   update ms   cells of d_O / of ρ_V recomputed   build ms   update / build",
        "scene           fresh run ms   re-plan ms   saved",
    ],
};

/// Runs every table and writes `target/bench/bench.json` (and, with the
/// with `--write-docs` at the default settings, the tables into
/// `docs/benchmarks.md`).
pub fn run(settings: &Settings, write_docs: bool) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(THREADS).build().context("building the rayon pool")?;
    let started = Instant::now();
    let mut out = String::new();
    let mut report = json!({ "threads": THREADS, "repeats": settings.repeats });
    pool.install(|| -> Result<()> {
        table_1(settings, &mut out, &mut report)?;
        table_2(&mut out, &mut report)?;
        field_scaling(settings, &mut out, &mut report)?;
        field_updates(settings, &mut out, &mut report)?;
        replanning(settings, &mut out, &mut report)
    })?;
    let _ = writeln!(out, "\n(all in {:.0} s, rayon pool of {THREADS} threads)", started.elapsed().as_secs_f64());
    print!("{out}");
    let section = format!(
        "{}\n\n{}: the paper's Tables 1 and 2 on this machine beside the paper's own figures, the field's time against grid size on 1 and 2 threads, updating the field after an edit, and re-planning on a kept field.\n\n```text\n{out}```\n",
        SECTION.title,
        SECTION.head(THREADS)
    );
    SECTION.write(write_docs, *settings == Settings::default(), &section)?;
    std::fs::create_dir_all("target/bench").context("creating target/bench")?;
    std::fs::write("target/bench/bench.json", serde_json::to_string_pretty(&report)?)
        .context("writing target/bench/bench.json")?;
    println!("wrote target/bench/bench.json");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(median_p90(&v), (5.0, 9.0));
        assert_eq!(median_p90(&[3.0]), (3.0, 3.0));
        assert!(median_p90(&[]).0.is_nan());
    }

    #[test]
    fn options_are_parsed_and_bad_ones_named() {
        let args = |s: &str| s.split_whitespace().map(str::to_owned).collect::<Vec<_>>();
        let s = Settings::parse(&args("--repeats 3 --seeds 2-4 --sides 100,200")).unwrap();
        assert_eq!((s.repeats, s.seeds, s.sides), (3, (2, 4), vec![100, 200]));
        for bad in ["--repeats 0", "--seeds 5-2", "--sides 1", "--frobnicate 1", "--repeats"] {
            let err = Settings::parse(&args(bad)).unwrap_err().to_string();
            assert!(err.contains(bad.split_whitespace().next().unwrap()), "{bad}: {err}");
        }
    }

    #[test]
    fn a_world_is_rasterised_at_another_size() {
        let world = kinopath::load_world("random-100:1", &LoadOptions::default()).unwrap();
        let small = at_side(&world, 250).unwrap();
        assert_eq!((small.map.grid.spec().width(), small.map.grid.spec().height()), (250, 250));
    }
}
