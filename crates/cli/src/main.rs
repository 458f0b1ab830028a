//! The `kinopath` command: thin glue over the `kinopath` library that parses
//! arguments, calls the library and prints.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use kinopath::vehicle_model::Pose2;
use kinopath::{LoadOptions, VehicleChoice};
use std::path::PathBuf;
use std::process::ExitCode;

/// Global motion planning for car-like vehicles among obstacles.
#[derive(Parser, Debug)]
#[command(name = "kinopath", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Draw a scenario as SVG: the world, its obstacles as given, the occupied
    /// grid cells, and the vehicle footprint at start and goal, with a scale bar.
    Render {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Where to write the SVG picture.
        #[arg(long, value_name = "FILE.svg")]
        out: PathBuf,
    },
}

/// Which scenario to load, and what to override in it.
#[derive(Args, Debug)]
struct ScenarioArgs {
    /// A `.ron` scenario, a `.csv` TPCAP case, a `.yaml` ROS map (needs --start,
    /// --goal and --vehicle), or a built-in: `parking`, `random-100`, `random-100:SEED`.
    #[arg(value_name = "SCENARIO")]
    source: String,
    /// Replace the start pose: x,y in metres and heading in radians.
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true)]
    start: Option<String>,
    /// Replace the goal pose: x,y in metres and heading in radians.
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true)]
    goal: Option<String>,
    /// Replace the vehicle with a preset: `gaz_a65r32` or `tpcap`.
    #[arg(long, value_name = "PRESET")]
    vehicle: Option<String>,
}

fn parse_pose(flag: &str, text: &str) -> Result<Pose2> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("--{flag} `{text}`: expected X,Y,THETA (three numbers separated by commas)");
    }
    let mut v = [0.0; 3];
    for (slot, (part, name)) in v.iter_mut().zip(parts.iter().zip(["X", "Y", "THETA"])) {
        *slot = part
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .with_context(|| format!("--{flag} `{text}`: {name} = `{part}` is not a finite number"))?;
    }
    Ok(Pose2::new(v[0], v[1], v[2]))
}

impl ScenarioArgs {
    fn options(&self) -> Result<LoadOptions> {
        Ok(LoadOptions {
            start: self.start.as_deref().map(|s| parse_pose("start", s)).transpose()?,
            goal: self.goal.as_deref().map(|s| parse_pose("goal", s)).transpose()?,
            vehicle: self.vehicle.clone().map(VehicleChoice::Preset),
        })
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render { scenario, out } => {
            let world = kinopath::load_world(&scenario.source, &scenario.options()?)?;
            let svg = kinopath::render::render_world(&world);
            std::fs::write(&out, svg).with_context(|| format!("{}: cannot write the picture", out.display()))?;
            let spec = world.grid.spec();
            println!(
                "{}: {} x {} cells at {} m, {} occupied; wrote {}",
                world.scenario.name,
                spec.width(),
                spec.height(),
                spec.resolution_m(),
                world.grid.occupied_count(),
                out.display()
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
