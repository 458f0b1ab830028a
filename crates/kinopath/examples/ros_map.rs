//! A ROS `map_server` map planned end to end through the facade:
//! `kinopath::load_world` reads the YAML and its PGM with a start, a goal and
//! a vehicle given as `LoadOptions`; `kinopath::pipeline::run` builds the
//! Voronoi field, searches, smooths, profiles the speed and simulates the
//! drive; the example prints the figures and writes `plan.json`
//! (`kinopath::report::PlanJson`) and `plan.svg` (`kinopath::render`).
//!
//! ```text
//! cargo run --release -p kinopath --example ros_map
//! cargo run --release -p kinopath --example ros_map -- MAP.yaml X0 Y0 TH0 X1 Y1 TH1 [VEHICLE] [--out DIR]
//! ```
//!
//! Poses are the rear axle's, in the map's coordinates (m, rad); `VEHICLE` is
//! a preset (`tpcap`, the default, `gaz_a65r32` or `delivery_robot`). Without
//! a map it plans the workspace's `fixtures/ros/warehouse.yaml` between the
//! poses of `fixtures/ros/warehouse.ron`. `DIR` defaults to
//! `out/example-ros-map`. It exits with an error when no path is found or
//! the simulated drive misses the goal. The `kinopath plan` command does the
//! same with more options.

use kinopath::pipeline;
use kinopath::report::PlanJson;
use kinopath::vehicle_model::Pose2;
use kinopath::{LoadOptions, VehicleChoice};
use std::error::Error;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

type Result<T, E = Box<dyn Error>> = std::result::Result<T, E>;

/// The map planned when none is given; its start and goal are those of
/// `fixtures/ros/warehouse.ron`: up the west aisle, down the east one.
const DEFAULT_MAP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/ros/warehouse.yaml");
const DEFAULT_START: (f64, f64, f64) = (2.5, 7.0, FRAC_PI_2);
const DEFAULT_GOAL: (f64, f64, f64) = (21.5, 7.0, -FRAC_PI_2);

const USAGE: &str = "usage: ros_map [MAP.yaml X0 Y0 TH0 X1 Y1 TH1 [VEHICLE]] [--out DIR]";

/// The command line, parsed.
struct Args {
    map: String,
    start: Pose2,
    goal: Pose2,
    vehicle: String,
    out: PathBuf,
}

fn parse_args() -> Result<Args> {
    let mut positional = Vec::new();
    let mut out = PathBuf::from("out/example-ros-map");
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => out = args.next().ok_or(format!("--out needs a folder\n{USAGE}"))?.into(),
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            _ => positional.push(arg),
        }
    }
    let number = |i: usize| -> Result<f64> {
        let text = &positional[i];
        Ok(text.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or(format!("`{text}` is not a finite number"))?)
    };
    match positional.len() {
        0 => {
            let map =
                std::fs::canonicalize(DEFAULT_MAP).map_or_else(|_| DEFAULT_MAP.into(), |p| p.display().to_string());
            let pose = |(x, y, theta)| Pose2::new(x, y, theta);
            Ok(Args { map, start: pose(DEFAULT_START), goal: pose(DEFAULT_GOAL), vehicle: "tpcap".into(), out })
        }
        7 | 8 => Ok(Args {
            map: positional[0].clone(),
            start: Pose2::new(number(1)?, number(2)?, number(3)?),
            goal: Pose2::new(number(4)?, number(5)?, number(6)?),
            vehicle: positional.get(7).cloned().unwrap_or_else(|| "tpcap".into()),
            out,
        }),
        n => Err(format!("expected no arguments or 7 or 8, got {n}\n{USAGE}").into()),
    }
}

/// Writes `bytes` to `dir/name`, naming the file in any error.
fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    Ok(())
}

fn run() -> Result<()> {
    let args = parse_args()?;
    // A ROS map has no poses or vehicle of its own: the options give them.
    let options = LoadOptions::default()
        .with_start(args.start)
        .with_goal(args.goal)
        .with_vehicle(VehicleChoice::Preset(args.vehicle));
    let world = kinopath::load_world(&args.map, &options)?;
    let spec = world.map.grid.spec();
    println!(
        "map        {}: {} x {} cells at {} m, vehicle {}",
        args.map,
        spec.width(),
        spec.height(),
        spec.resolution_m(),
        world.vehicle.name()
    );

    let outcome = pipeline::run(&world)?;
    // The report gives poses in the map's own frame, as plan.json holds them.
    let report = PlanJson::new(&world, &outcome);
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: cannot create: {e}", args.out.display()))?;
    write(&args.out, "plan.json", serde_json::to_string_pretty(&report)?.as_bytes())?;
    write(&args.out, "plan.svg", kinopath::render::render_plan(&world, &outcome).as_bytes())?;

    println!("status     {}: {}", report.status, report.message);
    if let Some(found) = outcome.found() {
        let (raw, smooth) = (&found.plan, &found.smoothed.stats);
        println!("path       {:.2} m raw, {:.2} m smoothed", raw.length_m, smooth.after.length_m);
        println!("cusps      {} (gear changes)", raw.cusps.len());
        println!("expansions {}", raw.stats.expanded);
        println!(
            "smoothing  {} iterations; max curvature {:.3} -> {:.3} 1/m, min clearance {:.3} -> {:.3} m",
            smooth.iterations,
            smooth.before.max_curvature,
            smooth.after.max_curvature,
            smooth.before.min_clearance_m,
            smooth.after.min_clearance_m
        );
        let m = &found.driven.drive.metrics;
        println!(
            "drive      {:.1} s, max cross-track {:.0} mm, goal error {:.0} mm / {:.2}°, reached: {}",
            m.travel_time_s,
            m.max_cross_track_m * 1e3,
            m.goal_position_error_m * 1e3,
            m.goal_heading_error_rad.to_degrees(),
            m.reached_goal
        );
    }
    let t = &outcome.timings;
    let stages: Vec<String> = t.stages().iter().map(|(name, s)| format!("{name} {:.1}", s * 1e3)).collect();
    println!("time       {:.1} ms in all: {} ms", t.total * 1e3, stages.join(", "));
    println!("wrote      {}/plan.json, plan.svg", args.out.display());
    if report.status != "found" {
        return Err(format!("no plan driven to the goal ({})", report.status).into());
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // The error and any cause its own message does not already quote.
            let mut message = e.to_string();
            let mut cause = e.source();
            while let Some(c) = cause {
                let text = c.to_string();
                if !message.contains(&text) {
                    message = format!("{message}: {text}");
                }
                cause = c.source();
            }
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
