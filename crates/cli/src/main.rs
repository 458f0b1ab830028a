//! The `kinopath` command: thin glue over the `kinopath` library that parses
//! arguments, calls the library and prints.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use kinopath::npy;
use kinopath::pipeline::{self, Found};
use kinopath::report::PlanJson;
use kinopath::vehicle_model::Pose2;
use kinopath::voronoi_field::VoronoiField;
use kinopath::{LoadOptions, PlannerPreset, Scene, VehicleChoice};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Plans, smooths and drives global motion paths for car-like vehicles among
/// obstacles (Hybrid A* over a Voronoi field, after Sinodkin et al. 2021 and
/// Dolgov et al. 2008), on built-in scenes, RON scenarios, TPCAP parking cases
/// and ROS maps. Without a command, plans the built-in `parking` scene into
/// `./out`.
#[derive(Parser, Debug)]
#[command(name = "kinopath", version, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// The examples `kinopath --help` ends with; a test runs each of them.
const EXAMPLES: &str = "\
Examples:
  kinopath
  kinopath plan fixtures/tpcap/Case7.csv --out case7
  kinopath plan fixtures/ros/warehouse.yaml --start 2.5,7,1.57 --goal 21.5,7,-1.57 --vehicle tpcap --out warehouse
  kinopath render fixtures/ros/warehouse.yaml --out warehouse.svg
  kinopath field random-100:7 --out field
  kinopath reeds-shepp --radius 5 0 0 0 10 3 3.14";

#[derive(Subcommand, Debug)]
enum Command {
    /// Draw a scenario or a map as SVG: the occupied grid cells, the obstacles
    /// as given, the vehicle footprint at start and goal (a map given without
    /// poses has none) and a scale bar; the title gives the map's extent in
    /// the input's coordinates.
    Render {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Where to write the SVG picture.
        #[arg(long, value_name = "FILE.svg")]
        out: PathBuf,
    },
    /// Plan, smooth, profile and drive a scenario and write `DIR/plan.json`
    /// (schema in docs/plan-format.md), `DIR/plan.svg` (the field, the expanded
    /// nodes, the raw and smoothed paths with reverse in orange, the simulated
    /// drive, footprints, cusps) and `DIR/profile.svg` (speed, steering angle
    /// and cross-track error against time). Exits with 1 when no path is
    /// found or the simulated drive does not reach the goal, 2 on bad
    /// input, 3 on an internal error (see docs/errors.md).
    /// `RUST_LOG=kinopath=debug` logs each stage's time.
    Plan {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Folder to write into (created if missing).
        #[arg(long, value_name = "DIR", default_value = "out")]
        out: PathBuf,
    },
    /// Reeds–Shepp shortest paths for a car with turning radius R. With a pose
    /// pair on the command line, print the path's words, segment lengths and
    /// total length; without one, read `X0 Y0 TH0 X1 Y1 TH1` per line from
    /// stdin and print one length per line.
    ReedsShepp {
        /// Minimum turning radius, m.
        #[arg(long, value_name = "R")]
        radius: f64,
        /// Start and goal: x0 y0 theta0 x1 y1 theta1 (m, rad).
        #[arg(value_name = "POSES", num_args = 6, allow_hyphen_values = true)]
        poses: Vec<f64>,
    },
    /// Build the obstacle distance map, generalized Voronoi diagram and Voronoi
    /// field of a scenario's or a map's grid (no poses or vehicle needed),
    /// write them as NumPy arrays and a picture, and print the time of each
    /// sub-stage.
    ///
    /// Writes `occupancy.npy` (u8, 1 = occupied), `obstacle_distance.npy` and
    /// `voronoi_distance.npy` (f32, metres, inf where there is nothing to be
    /// near), `voronoi_field.npy` (f32, unitless in [0, 1]), all with row = y
    /// index from the grid origin and column = x index; `grid.json` (the
    /// grid's origin in the input's coordinates, resolution and size); and
    /// `field.png` (the field in colour, obstacles black, GVD white, north up).
    Field {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Folder to write into (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Threads for the field's construction (default: one per core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
    },
}

/// Which scenario to load, and what to override in it.
#[derive(Args, Debug)]
struct ScenarioArgs {
    /// A `.ron` scenario, a `.csv` TPCAP case, a `.yaml` ROS map or a `.map`
    /// Moving AI map (planning needs --start, --goal and --vehicle; `render`
    /// and `field` take them without), a Moving AI `.scen` (planning needs
    /// --vehicle; --query picks the query), or a built-in: `parking`,
    /// `parking:BAY` (bay 0–23 empty), `random-100`, `random-100:SEED`.
    #[arg(value_name = "SCENARIO")]
    source: String,
    /// Replace the start pose: x,y in metres and heading in radians.
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true)]
    start: Option<String>,
    /// Replace the goal pose: x,y in metres and heading in radians.
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true)]
    goal: Option<String>,
    /// Replace the vehicle with a preset: `gaz_a65r32` (the paper's bus), `tpcap` (the
    /// TPCAP car) or `delivery_robot` (0.8 m × 0.5 m).
    #[arg(long, value_name = "PRESET")]
    vehicle: Option<String>,
    /// Replace the planner settings with a preset: `default`, or `parking`
    /// (which also grids a map of obstacles at 5 cm; an image map keeps its
    /// cells). TPCAP cases and the built-in `parking` are planned with `parking`.
    #[arg(long, value_name = "PRESET")]
    preset: Option<String>,
    /// The side of a Moving AI `.map`'s cells, in metres (the format has no
    /// scale; default 1).
    #[arg(long = "cell-m", value_name = "METRES")]
    cell_m: Option<f64>,
    /// Which query of a Moving AI `.scen` to plan, from 0 (default 0): its
    /// cells' centres, both headed from the start towards the goal.
    #[arg(long, value_name = "N")]
    query: Option<usize>,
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
            .with_context(|| format!("--{flag}: {name} = `{part}` is not a finite number"))?;
    }
    Ok(Pose2::new(v[0], v[1], v[2]))
}

impl ScenarioArgs {
    fn options(&self) -> Result<LoadOptions> {
        let mut options = LoadOptions::default();
        options.start = self.start.as_deref().map(|s| parse_pose("start", s)).transpose()?;
        options.goal = self.goal.as_deref().map(|s| parse_pose("goal", s)).transpose()?;
        options.vehicle = self.vehicle.clone().map(VehicleChoice::Preset);
        options.preset = self
            .preset
            .as_deref()
            .map(|name| {
                PlannerPreset::from_name(name).with_context(|| {
                    format!("--preset `{name}`: no such preset; expected one of {}", PlannerPreset::names())
                })
            })
            .transpose()?;
        options.movingai_cell_m = self.cell_m;
        options.movingai_query = self.query;
        Ok(options)
    }
}

/// A run's output files, each written beside its final name and all renamed
/// into place together by [`Outputs::commit`]: a run that fails part way
/// (a picture that cannot be written) leaves the folder as it was, and a
/// symlink at a final name is replaced, not followed. Staged files not
/// committed are removed.
#[derive(Default)]
struct Outputs {
    /// Each staged file and its final name.
    staged: Vec<(PathBuf, PathBuf)>,
    /// Files to remove at the commit (outputs of an earlier run that this
    /// one does not make).
    stale: Vec<PathBuf>,
}

impl Outputs {
    /// Stages `bytes` for `path`.
    fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        use std::io::Write as _;
        let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let staged = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let cannot = || format!("{}: cannot write", path.display());
        // Whatever a crashed run left under this name (even a symlink) goes;
        // `create_new` then never follows a link.
        let _ = std::fs::remove_file(&staged);
        let mut file = std::fs::OpenOptions::new().write(true).create_new(true).open(&staged).with_context(cannot)?;
        self.staged.push((staged, path.to_owned()));
        file.write_all(bytes).and_then(|()| file.sync_data()).with_context(cannot)
    }

    /// Removes `path` at the commit, if it is there.
    fn remove(&mut self, path: &Path) {
        self.stale.push(path.to_owned());
    }

    /// Renames every staged file into place and removes the stale ones;
    /// returns the final names written.
    fn commit(mut self) -> Result<Vec<PathBuf>> {
        // Only a regular file or a symlink is replaced: a folder would fail
        // its rename half way through the set, and a device or a FIFO (say
        // `--out /dev/null`) is no output to replace. Refused before any file
        // is replaced.
        for (_, path) in &self.staged {
            if let Ok(meta) = std::fs::symlink_metadata(path)
                && !(meta.is_file() || meta.file_type().is_symlink())
            {
                let what = if meta.is_dir() { "a folder" } else { "something that is not a regular file" };
                bail!("{}: cannot write: {what} is in the way", path.display());
            }
        }
        let mut written = Vec::new();
        for (staged, path) in std::mem::take(&mut self.staged) {
            std::fs::rename(&staged, &path).with_context(|| format!("{}: cannot write", path.display()))?;
            written.push(path);
        }
        for path in std::mem::take(&mut self.stale) {
            if std::fs::symlink_metadata(&path).is_ok() {
                std::fs::remove_file(&path)
                    .with_context(|| format!("{}: cannot remove the old file", path.display()))?;
            }
        }
        Ok(written)
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for (staged, _) in &self.staged {
            let _ = std::fs::remove_file(staged);
        }
    }
}

fn ms(d: Duration) -> String {
    format!("{:8.3} ms", d.as_secs_f64() * 1e3)
}

fn field(scenario: &ScenarioArgs, out: &Path, threads: Option<usize>) -> Result<()> {
    let t = Instant::now();
    let scene = kinopath::load_scene(&scenario.source, &scenario.options()?)?;
    let load_time = t.elapsed();
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let map = scene.map();
    let field = VoronoiField::build_with_threads(&map.grid, &scene.field_config(), threads)
        .with_context(|| scenario.source.clone())?;
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create the folder", out.display()))?;
    let spec = map.grid.spec();
    let (rows, cols) = (spec.height(), spec.width());
    let occupancy: Vec<u8> = map.grid.to_cells().into_iter().map(u8::from).collect();
    let mut outputs = Outputs::default();
    outputs.write(&out.join("occupancy.npy"), &npy::encode_2d(rows, cols, &occupancy).map_err(anyhow::Error::msg)?)?;
    let voronoi_distances = field.voronoi_distances();
    for (name, data) in [
        ("obstacle_distance.npy", field.obstacle_distances()),
        ("voronoi_distance.npy", &voronoi_distances),
        ("voronoi_field.npy", field.field_values()),
    ] {
        outputs.write(&out.join(name), &npy::encode_2d(rows, cols, data).map_err(anyhow::Error::msg)?)?;
    }
    let grid_json = serde_json::to_string_pretty(&npy::GridJson::of(map)).context("encoding grid.json")?;
    outputs.write(&out.join("grid.json"), grid_json.as_bytes())?;
    outputs.write(&out.join("field.png"), &kinopath::render::field_png(&map.grid, &field))?;
    outputs.commit()?;
    let timings = field.timings();
    println!(
        "{}: {cols} x {rows} cells at {} m, {} obstacles, {} GVD cells, {threads} thread(s)",
        map.name,
        spec.resolution_m(),
        field.obstacle_count(),
        field.gvd_count()
    );
    println!("  load + rasterise   {}", ms(load_time));
    println!("  obstacle labels    {}", ms(timings.labels));
    println!("  obstacle distance  {}", ms(timings.obstacle_distance));
    println!("  GVD                {}", ms(timings.gvd));
    println!("  Voronoi distance   {} (with the Voronoi field)", ms(timings.voronoi_distance));
    println!("  field total        {}", ms(timings.total));
    println!("wrote {}", out.display());
    Ok(())
}

/// How a run ended, for the exit code: 0 done (a path found and driven to
/// the goal), 1 no path, or a drive that did not reach the goal; every
/// error (bad input, a file that cannot be written) exits with 2.
enum Ended {
    Done,
    NoPath,
}

fn plan(scenario: &ScenarioArgs, out: &Path) -> Result<Ended> {
    let world = kinopath::load_world(&scenario.source, &scenario.options()?)?;
    let outcome = pipeline::run(&world).with_context(|| scenario.source.clone())?;
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create the folder", out.display()))?;
    let report = PlanJson::new(&world, &outcome);
    let json = serde_json::to_string_pretty(&report).context("encoding plan.json")?;
    let mut outputs = Outputs::default();
    outputs.write(&out.join("plan.json"), json.as_bytes())?;
    outputs.write(&out.join("plan.svg"), kinopath::render::render_plan(&world, &outcome).as_bytes())?;
    let profile_svg = out.join("profile.svg");
    if let Some(svg) = kinopath::render::render_profile(&world, &outcome) {
        outputs.write(&profile_svg, svg.as_bytes())?;
    } else {
        // No drive this time: a picture from an earlier run would mislead.
        outputs.remove(&profile_svg);
    }
    let written = outputs.commit()?;
    print!("{}", summary(&world, &outcome, &report));
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    println!("wrote {}", names.join(", "));
    Ok(if report.status == "found" { Ended::Done } else { Ended::NoPath })
}

/// The terminal summary: one short table.
fn summary(world: &kinopath::World, outcome: &pipeline::Outcome, report: &PlanJson) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "{}: {}", world.scenario.name, report.message);
    let row = |s: &mut String, key: &str, value: String| {
        let _ = writeln!(s, "  {key:<22} {value}");
    };
    row(&mut s, "status", report.status.to_owned());
    if let Some(Found { plan: p, smoothed: sm, .. }) = outcome.found() {
        let (b, a) = (&sm.stats.before, &sm.stats.after);
        row(&mut s, "length", format!("{:8.2} m   (raw {:.2} m)", a.length_m, p.length_m));
        row(&mut s, "cusps", format!("{:8}", p.cusps.len()));
        row(&mut s, "max curvature", format!("{:8.3} 1/m (raw {:.3})", a.max_curvature, b.max_curvature));
        row(&mut s, "min clearance", format!("{:8.3} m   (raw {:.3})", a.min_clearance_m, b.min_clearance_m));
    }
    row(
        &mut s,
        "expanded",
        format!(
            "{:8} nodes, searched from the {} (the other search: {})",
            report.search.expanded, report.search.from, report.search.other_expanded
        ),
    );
    if let Some(p) = &report.pocket {
        row(&mut s, "goal pocket", format!("{:8} strokes, {:.2} m, {} states", p.strokes, p.length_m, p.expanded));
    }
    let t = outcome.timings;
    for (name, secs) in t.stages().into_iter().chain([("total", t.total)]) {
        row(&mut s, &format!("time: {name}"), ms(Duration::from_secs_f64(secs)));
    }
    if let Some(found) = outcome.found() {
        for (name, d) in [("drive", &found.driven), ("drive, raw polyline", &found.polyline_driven)] {
            let m = &d.drive.metrics;
            row(
                &mut s,
                name,
                format!(
                    "{:8.1} s, max cross-track {:.0} mm, goal {:.0} mm / {:.2}°, {} corrections",
                    m.travel_time_s,
                    m.max_cross_track_m * 1e3,
                    m.goal_position_error_m * 1e3,
                    m.goal_heading_error_rad.to_degrees(),
                    m.direction_corrections
                ),
            );
        }
    }
    s
}

fn reeds_shepp(radius: f64, poses: &[f64]) -> Result<()> {
    if !(radius.is_finite() && radius > 0.0) {
        bail!("--radius {radius}: must be a finite number > 0");
    }
    let pair = |v: &[f64]| (Pose2::new(v[0], v[1], v[2]), Pose2::new(v[3], v[4], v[5]));
    // The formulas work in turning radii; finite poses fail only where
    // their distance in radii overflows a double.
    let unsolvable = |a: &Pose2, b: &Pose2| {
        format!(
            "no Reeds–Shepp path with --radius {radius:?}: the poses are {:?} turning radii apart, past what its formulas resolve in a double",
            a.distance_to(b) / radius
        )
    };
    if poses.len() == 6 {
        if let Some(bad) = poses.iter().find(|v| !v.is_finite()) {
            bail!("pose value {bad} is not finite");
        }
        let (a, b) = pair(poses);
        let path =
            kinopath::hybrid_astar::reeds_shepp::shortest_path(&a, &b, radius).with_context(|| unsolvable(&a, &b))?;
        println!(
            "word    {}",
            if path.segments.is_empty() { "(none: start equals goal)".to_owned() } else { path.word() }
        );
        for s in &path.segments {
            println!("segment {:?} {:?} {:.9} m", s.steer, s.gear, s.length_m);
        }
        println!("length  {:.9} m", path.length_m());
        return Ok(());
    }
    for (n, line) in std::io::stdin().lines().enumerate() {
        let line = line.context("reading stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let values: Vec<f64> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|t| !t.is_empty())
            .map(|t| {
                t.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .with_context(|| format!("stdin:{}: `{t}` is not a finite number", n + 1))
            })
            .collect::<Result<_>>()?;
        if values.len() != 6 {
            bail!("stdin:{}: expected 6 numbers (x0 y0 theta0 x1 y1 theta1), found {}", n + 1, values.len());
        }
        let (a, b) = pair(&values);
        let length = kinopath::hybrid_astar::reeds_shepp::distance_m(&a, &b, radius)
            .with_context(|| format!("stdin:{}: {}", n + 1, unsolvable(&a, &b)))?;
        println!("{length:.12}");
    }
    Ok(())
}

fn run(cli: Cli) -> Result<Ended> {
    let command = cli.command.unwrap_or_else(|| Command::Plan {
        scenario: ScenarioArgs {
            source: "parking".into(),
            start: None,
            goal: None,
            vehicle: None,
            preset: None,
            cell_m: None,
            query: None,
        },
        out: PathBuf::from("out"),
    });
    match command {
        Command::Plan { scenario, out } => plan(&scenario, &out),
        Command::ReedsShepp { radius, poses } => reeds_shepp(radius, &poses).map(|()| Ended::Done),
        Command::Field { scenario, out, threads } => field(&scenario, &out, threads).map(|()| Ended::Done),
        Command::Render { scenario, out } => {
            let scene = kinopath::load_scene(&scenario.source, &scenario.options()?)?;
            let svg = match &scene {
                Scene::World(world) => kinopath::render::render_world(world),
                Scene::Map { map, .. } => kinopath::render::render_map(map),
            };
            let mut outputs = Outputs::default();
            outputs.write(&out, svg.as_bytes())?;
            outputs.commit()?;
            let map = scene.map();
            let spec = map.grid.spec();
            println!(
                "{}: {} x {} cells at {} m, {} occupied; wrote {}",
                map.name,
                spec.width(),
                spec.height(),
                spec.resolution_m(),
                map.grid.occupied_count(),
                out.display()
            );
            Ok(Ended::Done)
        }
    }
}

/// Exit code 3 for an error that is the planner's fault, not the input's:
/// the pipeline refusing a stage's output after the scenario was validated.
/// Everything else that fails (a file that does not load, a value out of
/// range, a folder that cannot be written) is the input's: 2.
fn exit_code_of(error: &anyhow::Error) -> u8 {
    match error.downcast_ref::<kinopath::pipeline::PipelineError>() {
        Some(e) if !e.is_bad_input() => 3,
        _ => 2,
    }
}

/// The error and its causes, each said once: a cause whose text its
/// context already quotes (a `thiserror` message that embeds its source) is
/// not repeated. What it quotes from the input is kept short ([`shortened`]).
fn message_of(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    shortened(&message)
}

/// Longest quotation (between backticks) a message keeps, and longest
/// message, in characters.
const QUOTE_CHARS: usize = 40;
const MESSAGE_CHARS: usize = 1000;

/// `message` with every backtick quotation longer than [`QUOTE_CHARS`] cut
/// to that and `…`, and the whole cut at [`MESSAGE_CHARS`]: a field name, a
/// token or a path taken from a file or the command line may be megabytes.
fn shortened(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4 * MESSAGE_CHARS));
    for (i, part) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        // Odd parts are inside backticks.
        if i % 2 == 1 && part.chars().count() > QUOTE_CHARS {
            out.extend(part.chars().take(QUOTE_CHARS));
            out.push('…');
        } else {
            out.push_str(part);
        }
    }
    if out.chars().count() > MESSAGE_CHARS {
        out = out.chars().take(MESSAGE_CHARS).collect();
        out.push('…');
    }
    out
}

fn main() -> ExitCode {
    // `RUST_LOG=kinopath=debug` shows each stage's span and time on stderr.
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_span_events(tracing_subscriber::fmt::format::FmtSpan::CLOSE)
        .with_writer(std::io::stderr)
        .init();
    match run(Cli::parse()) {
        Ok(Ended::Done) => ExitCode::SUCCESS,
        Ok(Ended::NoPath) => ExitCode::from(1),
        Err(e) => {
            let code = exit_code_of(&e);
            eprintln!("{}: {}", if code == 3 { "internal error" } else { "error" }, message_of(&e));
            ExitCode::from(code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath::pipeline::PipelineError;
    use kinopath::smoother::SmoothError;
    use kinopath::voronoi_field::FieldError;

    #[test]
    fn long_quotations_and_messages_are_cut() {
        let long = "z".repeat(100_000);
        let cut = shortened(&format!("f.ron:1:2: Unexpected field named `{long}`, expected `name`"));
        assert_eq!(cut, format!("f.ron:1:2: Unexpected field named `{}…`, expected `name`", "z".repeat(40)));
        let cut = shortened(&format!("{long}.pgm: cannot read"));
        assert_eq!(cut.chars().count(), MESSAGE_CHARS + 1);
        assert_eq!(shortened("a `short` one"), "a `short` one");
    }

    #[test]
    fn each_cause_is_said_once() {
        #[derive(Debug, thiserror::Error)]
        #[error("inner `x` = 1")]
        struct Inner;
        #[derive(Debug, thiserror::Error)]
        #[error("outer: {0}")]
        struct Outer(#[source] Inner);
        let e = anyhow::Error::new(Outer(Inner)).context("reading FILE");
        assert_eq!(message_of(&e), "reading FILE: outer: inner `x` = 1");
        let plain = anyhow::Error::new(Inner).context("reading FILE");
        assert_eq!(message_of(&plain), "reading FILE: inner `x` = 1");
    }

    #[test]
    fn exit_codes_tell_bad_input_from_internal_errors() {
        let internal = anyhow::Error::from(PipelineError::Smoothing(SmoothError::NonFinitePose {
            index: 3,
            x: f64::NAN,
            y: 0.0,
            theta: 0.0,
        }));
        assert_eq!(exit_code_of(&internal), 3);
        let too_large =
            anyhow::Error::from(PipelineError::Field(FieldError::GridTooLarge { width: 1, height: 1, max_side: 0 }));
        assert_eq!(exit_code_of(&too_large), 2);
        assert_eq!(exit_code_of(&anyhow::anyhow!("--start `x`: not a number")), 2);
        // Context on top of an internal error keeps it internal.
        assert_eq!(exit_code_of(&internal.context("planning parking")), 3);
    }
}
