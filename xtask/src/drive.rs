//! `cargo xtask drive`: how exactly the simulated drive ends where the path
//! does, on the 20 TPCAP cases and their 180 turned and mirrored variants
//! (nine each: turned by 45° to 315°, and mirrored about either axis), the
//! paper's `parking`, the depot's other 23 bays (`parking:BAY`) and
//! `random-100` seeds 1–20. Each scene is planned once;
//! the smoothed path is driven without and with the default disturbances
//! (2 cm and 0.5° of measurement noise, a 50 ms steering delay), the raw
//! polyline without. Reported per scene: the tracked goal error (position and
//! heading) both ways, the worst stop at a cusp, the largest cross-track
//! error, and the direction corrections of the smoothed path against the
//! polyline's; and the targets any scene misses. Writes
//! `target/bench/drive.json` and, over the whole set, its table into
//! `docs/benchmarks.md`.

use anyhow::{Context, Result, bail};
use kinopath::generate;
use kinopath::pipeline::{self, Found};
use kinopath::scenario::Scenario;
use kinopath::tracker::{Controller, Disturbance, Metrics, SteeringReversals};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// The targets a drive is held to.
const GOAL_M: f64 = 0.02;
const GOAL_DEG: f64 = 0.5;
const NOISY_GOAL_M: f64 = 0.05;
const CROSS_TRACK_M: f64 = 0.05;

/// One scene's drives.
struct Row {
    name: String,
    clean: Metrics,
    noisy: Metrics,
    polyline: Metrics,
    /// Steering reversals the smoothed path and the polyline themselves ask
    /// for (of their profiled curvature), counted as the drive's are.
    asked: [usize; 2],
}

impl Row {
    fn misses(&self) -> Vec<String> {
        let mut out = Vec::new();
        let (c, n) = (&self.clean, &self.noisy);
        if c.goal_position_error_m > GOAL_M || c.goal_heading_error_rad.to_degrees() > GOAL_DEG {
            out.push(format!(
                "goal {:.1} mm / {:.2}°",
                1e3 * c.goal_position_error_m,
                c.goal_heading_error_rad.to_degrees()
            ));
        }
        if n.goal_position_error_m > NOISY_GOAL_M {
            out.push(format!("goal with noise {:.1} mm", 1e3 * n.goal_position_error_m));
        }
        if c.max_cross_track_m > CROSS_TRACK_M {
            out.push(format!("cross-track {:.1} mm", 1e3 * c.max_cross_track_m));
        }
        if c.direction_corrections > self.polyline.direction_corrections {
            out.push(format!(
                "{} corrections, the polyline {}",
                c.direction_corrections, self.polyline.direction_corrections
            ));
        }
        if !(c.reached_goal && n.reached_goal) {
            out.push("did not reach the goal".into());
        }
        out
    }
}

/// The scenes: each TPCAP case, then (with `variants`) its nine turned and
/// mirrored copies, then `parking`, the depot's other bays
/// (`parking:BAY`) and `random-100:1` … `random-100:20`.
fn scenes(variants: bool) -> Result<Vec<Scenario>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/tpcap");
    let mut out = Vec::new();
    for case in 1..=20 {
        let file = dir.join(format!("Case{case}.csv"));
        let scenario = kinopath::load::load(&file.to_string_lossy(), &kinopath::LoadOptions::default())?.scenario;
        out.push(scenario.clone());
        if variants {
            // Mirrored about the x axis, and about the y axis (the x mirror turned by π).
            let turns = (1..8).map(|k| (f64::from(k) * std::f64::consts::FRAC_PI_4, false));
            let mirrors = [(0.0, true), (std::f64::consts::PI, true)];
            out.extend(turns.chain(mirrors).map(|(angle, mirror)| generate::turned(&scenario, angle, mirror)));
        }
    }
    let parking = generate::parking();
    // The depot's other bays, each backed into as `parking`'s is.
    let others: Vec<Scenario> = (0..).map_while(generate::parking_bay).filter(|s| s.goal != parking.goal).collect();
    out.push(parking);
    out.extend(others);
    out.extend((1..=20).map(generate::random_100));
    Ok(out)
}

fn drive_scene(scenario: &Scenario, controller: Controller) -> Result<Row> {
    let mut scenario = scenario.clone();
    scenario.planner.tracker.controller = controller;
    let world = scenario.resolve(Path::new("")).with_context(|| scenario.name.clone())?;
    let outcome = pipeline::run(&world)?;
    let Some(Found { smoothed, driven, polyline_driven: polyline, .. }) = outcome.found() else {
        bail!("{}: no path ({})", scenario.name, outcome.status());
    };
    let settings = &world.scenario.planner;
    let mut noisy_tracker = settings.tracker.clone();
    noisy_tracker.disturbance = Some(Disturbance::default_noise(1));
    let noisy = pipeline::drive(&world, &pipeline::smoothed_points(smoothed), &settings.profile, &noisy_tracker)?;
    let asked = [driven, polyline].map(|d| {
        let kappas = d.trajectory.points.iter().map(|p| p.kappa);
        let band = settings.tracker.correction_dead_band_rad;
        SteeringReversals::of_curvatures_from_straight(kappas, world.vehicle.wheelbase_m(), band)
    });
    Ok(Row {
        name: scenario.name.clone(),
        clean: driven.drive.metrics.clone(),
        noisy: noisy.drive.metrics,
        polyline: polyline.drive.metrics.clone(),
        asked,
    })
}

fn worst_cusp(m: &Metrics) -> (f64, f64) {
    let cusps = &m.segment_stops[..m.segment_stops.len().saturating_sub(1)];
    cusps.iter().fold((0.0, 0.0), |(p, h), s| (f64::max(p, s.position_m), f64::max(h, s.heading_rad)))
}

/// Options of `cargo xtask drive`.
pub struct Settings {
    /// With TPCAP's turned and mirrored variants.
    pub variants: bool,
    /// The lateral controller.
    pub controller: Controller,
}

impl Settings {
    /// Parses `[--no-variants] [--controller pid|rear-wheel-feedback]`.
    pub fn parse(args: &[String]) -> Result<Self> {
        let mut settings = Self { variants: true, controller: Controller::Pid };
        let mut it = args.iter();
        while let Some(flag) = it.next() {
            match flag.as_str() {
                "--no-variants" => settings.variants = false,
                "--controller" => {
                    settings.controller = match it.next().map(String::as_str) {
                        Some("pid") => Controller::Pid,
                        Some("rear-wheel-feedback") => Controller::RearWheelFeedback,
                        other => bail!("--controller {other:?}: expected pid or rear-wheel-feedback"),
                    }
                }
                other => bail!("cargo xtask drive: unknown option `{other}`"),
            }
        }
        Ok(settings)
    }
}

/// The section of `docs/benchmarks.md` this command writes.
pub(crate) const SECTION: crate::report::Section = crate::report::Section {
    name: "drive",
    title: "## Driving to the goal",
    headers: &[
        "| scene | goal mm / ° | with noise mm / ° | worst cusp stop mm / ° | max cross-track mm | corrections: smoothed / polyline | asked by the path from straight wheels: smoothed / polyline |",
    ],
};

/// Drives every scene and prints the table.
pub fn run(settings: &Settings, write_docs: bool) -> Result<()> {
    let variants = settings.variants;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().context("building the rayon pool")?;
    let scenes = scenes(variants)?;
    let rows: Vec<Row> =
        pool.install(|| scenes.iter().map(|s| drive_scene(s, settings.controller)).collect::<Result<_>>())?;
    let mut out = String::new();
    let _ = writeln!(out, "{}", SECTION.headers[0]);
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    let mut misses = Vec::new();
    for r in &rows {
        let (cp, ch) = worst_cusp(&r.clean);
        let _ = writeln!(
            out,
            "| {} | {:.1} / {:.2} | {:.1} / {:.2} | {:.1} / {:.2} | {:.1} | {} / {} | {} / {} |",
            r.name,
            1e3 * r.clean.goal_position_error_m,
            r.clean.goal_heading_error_rad.to_degrees(),
            1e3 * r.noisy.goal_position_error_m,
            r.noisy.goal_heading_error_rad.to_degrees(),
            1e3 * cp,
            ch.to_degrees(),
            1e3 * r.clean.max_cross_track_m,
            r.clean.direction_corrections,
            r.polyline.direction_corrections,
            r.asked[0],
            r.asked[1]
        );
        misses.extend(r.misses().into_iter().map(|m| format!("{}: {m}", r.name)));
    }
    let worst = |f: &dyn Fn(&Row) -> f64| rows.iter().map(f).fold(0.0, f64::max);
    let summary = format!(
        "{} scenes: worst goal {:.1} mm / {:.2}°, with noise {:.1} mm / {:.2}°, worst cross-track {:.1} mm; {} targets missed",
        rows.len(),
        1e3 * worst(&|r| r.clean.goal_position_error_m),
        worst(&|r| r.clean.goal_heading_error_rad).to_degrees(),
        1e3 * worst(&|r| r.noisy.goal_position_error_m),
        worst(&|r| r.noisy.goal_heading_error_rad).to_degrees(),
        1e3 * worst(&|r| r.clean.max_cross_track_m),
        misses.len()
    );
    print!("{out}");
    println!("{summary}");
    for m in &misses {
        println!("  missed: {m}");
    }
    let section = format!(
        "{}\n\n{}: each scene planned once with its own settings, the smoothed path driven without and with the default disturbances (2 cm and 0.5° of measurement noise, a 50 ms steering delay) and the raw polyline without. Targets: the goal within {:.0} mm and {:.1}° ({:.0} mm with noise), cross-track within {:.0} mm, no more direction corrections than the polyline's.\n\n{summary}.\n\n{out}",
        SECTION.title,
        SECTION.head(2),
        1e3 * GOAL_M,
        GOAL_DEG,
        1e3 * NOISY_GOAL_M,
        1e3 * CROSS_TRACK_M
    );
    SECTION.write(write_docs, variants && settings.controller == Controller::Pid, &section)?;
    std::fs::create_dir_all("target/bench").context("creating target/bench")?;
    let report: Vec<_> = rows
        .iter()
        .map(|r| json!({ "scene": r.name, "clean": r.clean, "noisy": r.noisy, "polyline": r.polyline }))
        .collect();
    std::fs::write(
        "target/bench/drive.json",
        serde_json::to_string_pretty(&json!({ "scenes": report, "missed": misses }))?,
    )
    .context("writing target/bench/drive.json")?;
    println!("wrote target/bench/drive.json");
    Ok(())
}
