//! `cargo xtask tpcap`: plans the 20 TPCAP parking cases with the `tpcap`
//! vehicle and judges each as the competition does: the path checked against
//! the obstacle polygons exactly (parry, not the grid), its goal error, and
//! the simulated drive's goal error, time and cost terms. Writes
//! `target/bench/tpcap.json`.

use anyhow::{Context, Result};
use kinopath::LoadOptions;
use kinopath::geometry::footprint_clearance_m;
use kinopath::pipeline::{self, Found};
use kinopath::tracker::{Disturbance, DrivenState};
use kinopath::vehicle_model::{Footprint, VehicleParams};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// The obstacle-free Reeds–Shepp length of each case (a lower bound on any
/// feasible path), from `fixtures/tpcap/tpcap_summary_with_rs_lower_bound.csv`.
fn rs_lower_bounds(dir: &Path) -> Result<Vec<f64>> {
    let path = dir.join("tpcap_summary_with_rs_lower_bound.csv");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, line)| {
            line.rsplit(',')
                .next()
                .and_then(|v| v.trim().parse::<f64>().ok())
                .with_context(|| format!("{}:{}: no lower bound", path.display(), i + 2))
        })
        .collect()
}

/// The competition's cost terms of a drive: `10·∫(a² + (vω)²) dt` with `a` the
/// longitudinal acceleration and `vω` the lateral one (ω the yaw rate,
/// `v·tan φ / L`), `10·∫φ² dt` with φ the front-wheel angle, `5·gear changes`
/// and `100·t_f`.
fn cost_terms(states: &[DrivenState], vehicle: &VehicleParams, gear_changes: usize) -> [f64; 4] {
    let (mut accel, mut steer) = (0.0, 0.0);
    for w in states.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        if dt <= 0.0 {
            continue;
        }
        let a = (w[1].speed_mps - w[0].speed_mps) / dt;
        let v = w[1].speed_mps;
        let yaw_rate = v * w[1].steer_rad.tan() / vehicle.wheelbase_m();
        accel += (a * a + (v * yaw_rate).powi(2)) * dt;
        steer += w[1].steer_rad * w[1].steer_rad * dt;
    }
    let t_f = states.last().map_or(0.0, |s| s.t_s);
    [10.0 * accel, 10.0 * steer, 5.0 * gear_changes as f64, 100.0 * t_f]
}

/// The planning times of one case over its repeats, s.
struct Timed {
    median: f64,
    worst: f64,
    /// Medians per stage: field, search (heuristic included), smoothing.
    stages: [f64; 3],
}

/// Plans `world` `repeats` times (at least once) in `pool`: the last outcome and the times.
fn plan_repeatedly(
    pool: &rayon::ThreadPool,
    world: &kinopath::World,
    repeats: u64,
) -> Result<(pipeline::Outcome, Timed)> {
    let mut times = Vec::new();
    let mut stages: [Vec<f64>; 3] = Default::default();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let outcome = pool.install(|| pipeline::run(world))?;
        let t = outcome.timings;
        times.push(t.field + t.pocket + t.heuristic + t.search + t.smoothing);
        for (stage, value) in stages.iter_mut().zip([t.field, t.pocket + t.heuristic + t.search, t.smoothing]) {
            stage.push(value);
        }
        last = Some(outcome);
    }
    let outcome = last.context("no runs")?;
    let median_of = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        crate::report::quantile(&v, 0.5)
    };
    let worst = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok((outcome, Timed { median: median_of(times), worst, stages: stages.map(median_of) }))
}

/// The metrics of the smoothed path driven with the default disturbances.
fn noisy_drive(
    pool: &rayon::ThreadPool,
    world: &kinopath::World,
    smoothed: &kinopath::smoother::Smoothed,
) -> Result<kinopath::tracker::Metrics> {
    let settings = &world.scenario.planner;
    let mut tracker = settings.tracker.clone();
    tracker.disturbance = Some(Disturbance::default_noise(1));
    let path = pipeline::smoothed_points(smoothed);
    Ok(pool.install(|| pipeline::drive(world, &path, &settings.profile, &tracker))?.drive.metrics)
}

/// The table's last line: how many were planned, and the median and worst
/// planning times.
fn summary(mut plan_times: Vec<f64>) -> String {
    plan_times.sort_by(f64::total_cmp);
    match (plan_times.get(plan_times.len() / 2), plan_times.last()) {
        (Some(&med), Some(&max)) => format!(
            "{} of 20 planned; planning time median {:.1} ms, worst {:.1} ms\n",
            plan_times.len(),
            med * 1e3,
            max * 1e3
        ),
        _ => String::new(),
    }
}

/// The section of `docs/benchmarks.md` this command writes.
pub(crate) const SECTION: crate::report::Section = crate::report::Section {
    name: "tpcap",
    title: "## TPCAP",
    headers: &[
        "case  status      plan ms (median, max)  length m  / RS bound  gears  clearance m  goal mm / °    drive: goal mm / °  noisy mm / °  time s   10∫(a²+(vω)²)  10∫φ²   5·gears  100·t_f   field  search  smooth ms  expanded",
    ],
};

/// The printed table as the section of `docs/benchmarks.md`.
fn section_text(table: &str) -> String {
    format!(
        "{}\n\n{}: the 20 cases with the `tpcap` vehicle and the `parking` preset, median of {DEFAULT_REPEATS} plans each; every smoothed pose judged against the obstacle polygons exactly, the drive with and without the default disturbances, and the competition's cost terms.\n\n```text\n{table}```\n",
        SECTION.title,
        SECTION.head(2)
    )
}

/// Plans per case when `--repeats` is not given; only such a run writes
/// its table into `docs/benchmarks.md`.
pub const DEFAULT_REPEATS: u64 = 5;

/// Plans every case `repeats` times, prints the table and writes
/// `target/bench/tpcap.json` (and, at the default repeats, the table into
/// `docs/benchmarks.md`).
pub fn run(repeats: u64, write_docs: bool) -> Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/tpcap");
    let bounds = rs_lower_bounds(&dir)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().context("building the rayon pool")?;
    let mut out = String::new();
    let _ = writeln!(out, "{}", SECTION.headers[0]);
    let mut rows = Vec::new();
    let mut plan_times = Vec::new();
    for case in 1..=20 {
        let file = dir.join(format!("Case{case}.csv"));
        let mut world = kinopath::load_world(&file.to_string_lossy(), &LoadOptions::default())?;
        world.scenario.planner.tracker.record_every = 1;
        let (outcome, Timed { median, worst, stages: [field, search, smoothing] }) =
            plan_repeatedly(&pool, &world, repeats)?;
        let expanded = outcome.stats().expanded;
        let status = outcome.status();
        let bound = bounds.get(case - 1).copied().unwrap_or(f64::NAN);
        let Some(Found { plan, smoothed, driven, .. }) = outcome.found() else {
            let _ = writeln!(
                out,
                "{case:4}  {status:<10}  {:8.1} {:8.1}{:>141}  {:6.1}  {:6.1}  {:9.1}  {expanded:8}",
                median * 1e3,
                worst * 1e3,
                "",
                field * 1e3,
                search * 1e3,
                smoothing * 1e3
            );
            rows.push(json!({
                "case": case, "status": status, "plan_median_s": median, "plan_max_s": worst,
                "stage_median_s": { "field": field, "search": search, "smoothing": smoothing }, "expanded": expanded,
            }));
            continue;
        };
        plan_times.push(median);
        let footprint = Footprint::of(&world.vehicle);
        let clearance = smoothed
            .poses
            .iter()
            .map(|p| footprint_clearance_m(&world.map.obstacles, &footprint, &p.pose))
            .fold(f64::INFINITY, f64::min);
        let end = smoothed.poses.last().map_or(plan.poses[0].pose, |p| p.pose);
        let goal = world.goal;
        let m = &driven.drive.metrics;
        let noisy = noisy_drive(&pool, &world, smoothed)?;
        let n = &noisy;
        let gears = plan.cusps.len();
        let costs = cost_terms(&driven.drive.states, &world.vehicle, gears);
        let length = smoothed.stats.after.length_m;
        let _ = writeln!(
            out,
            "{case:4}  {status:<10}  {:8.1} {:8.1}       {length:8.2}  {:6.2}    {gears:5}  {clearance:11.3}  {:6.2} / {:5.3}   {:8.1} / {:4.2}  {:6.1} / {:4.2}  {:7.1}   {:12.1}  {:6.1}  {:7.0}  {:7.0}  {:6.1}  {:6.1}  {:9.1}  {expanded:8}",
            median * 1e3,
            worst * 1e3,
            length / bound,
            end.distance_to(&goal) * 1e3,
            end.heading_error_to(&goal).to_degrees(),
            m.goal_position_error_m * 1e3,
            m.goal_heading_error_rad.to_degrees(),
            n.goal_position_error_m * 1e3,
            n.goal_heading_error_rad.to_degrees(),
            m.travel_time_s,
            costs[0],
            costs[1],
            costs[2],
            costs[3],
            field * 1e3,
            search * 1e3,
            smoothing * 1e3
        );
        rows.push(json!({
            "case": case, "status": status, "plan_median_s": median, "plan_max_s": worst,
            "length_m": length, "rs_lower_bound_m": bound, "gear_changes": gears,
            "min_clearance_m": clearance,
            "goal_error_m": end.distance_to(&goal), "goal_heading_error_rad": end.heading_error_to(&goal),
            "drive": m, "drive_with_noise": n, "cost_terms": { "acceleration": costs[0], "steering": costs[1], "gears": costs[2], "time": costs[3] },
            "stage_median_s": { "field": field, "search": search, "smoothing": smoothing }, "expanded": expanded,
        }));
    }
    out.push_str(&summary(plan_times));
    print!("{out}");
    SECTION.write(write_docs, repeats == DEFAULT_REPEATS, &section_text(&out))?;
    std::fs::create_dir_all("target/bench").context("creating target/bench")?;
    std::fs::write(
        "target/bench/tpcap.json",
        serde_json::to_string_pretty(&json!({ "repeats": repeats, "cases": rows }))?,
    )
    .context("writing target/bench/tpcap.json")?;
    println!("wrote target/bench/tpcap.json");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lower_bounds_are_read_for_all_twenty_cases() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/tpcap");
        let bounds = rs_lower_bounds(&dir).unwrap();
        assert_eq!(bounds.len(), 20);
        assert!((bounds[0] - 6.011_675).abs() < 1e-9);
    }

    #[test]
    fn cost_terms_of_a_steady_turn() {
        let car = VehicleParams::tpcap();
        // 10 s at 1 m/s and 0.1 rad of steering: no longitudinal acceleration.
        let states: Vec<DrivenState> = (0..=1000)
            .map(|i| DrivenState {
                t_s: 0.01 * f64::from(i),
                pose: kinopath::vehicle_model::Pose2::new(0.0, 0.0, 0.0),
                speed_mps: 1.0,
                steer_rad: 0.1,
                cross_track_m: 0.0,
            })
            .collect();
        let [a, s, g, t] = cost_terms(&states, &car, 2);
        let lateral = 0.1_f64.tan() / car.wheelbase_m();
        assert!((a - 10.0 * lateral * lateral * 10.0).abs() < 1e-9, "{a}");
        assert!((s - 10.0 * 0.01 * 10.0).abs() < 1e-9 && (g - 10.0).abs() < 1e-12 && (t - 1000.0).abs() < 1e-9);
    }
}
