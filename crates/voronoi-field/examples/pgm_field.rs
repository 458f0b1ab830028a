//! The Voronoi field of an occupancy image in ROS `map_server` style (a binary
//! P5 PGM, dark = occupied): the PGM is parsed here, turned into an
//! `OccupancyGrid` (image row 0 at the top of the map) and given to
//! `VoronoiField::build`; the example prints the map's size, its obstacles, the
//! GVD, the build time and `d_O` / `ρ_V` at a few points, and can write `ρ_V`
//! back out as a PGM.
//!
//! ```text
//! cargo run --release -p kinopath-voronoi-field --example pgm_field
//! cargo run --release -p kinopath-voronoi-field --example pgm_field -- MAP.pgm [RESOLUTION_M] [--out FIELD.pgm]
//! ```
//!
//! Without a map it reads the workspace's `fixtures/ros/warehouse.pgm`. The
//! resolution (and origin and thresholds) come from a `.yaml` of the same
//! name beside the image when there is one, else from `RESOLUTION_M`
//! (default 0.05 m). A pixel's occupancy probability is
//! `(maxval − value) / maxval` (`value / maxval` with `negate: 1`); it is free
//! below `free_thresh` and blocks otherwise (unknown space counts as occupied,
//! as in kinopath's own ROS loader). `--out` writes `255 · (1 − ρ_V)`: black on
//! obstacles, white on the GVD and far from everything.

use kinopath_voronoi_field::{Cell, FieldConfig, GridSpec, OccupancyGrid, Point2, VoronoiField};
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

type Result<T, E = Box<dyn Error>> = std::result::Result<T, E>;

/// The map read when none is given.
const DEFAULT_MAP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/ros/warehouse.pgm");
/// The cell size when neither the command line nor a `.yaml` gives one, m.
const DEFAULT_RESOLUTION_M: f64 = 0.05;
/// The largest image file read, bytes (a 16k × 16k 16-bit map).
const MAX_FILE_BYTES: u64 = 512 << 20;

const USAGE: &str = "usage: pgm_field [MAP.pgm [RESOLUTION_M]] [--out FIELD.pgm]";

/// A decoded grey image: `samples[row * width + col]`, row 0 at the top.
struct Pgm {
    width: usize,
    height: usize,
    maxval: u16,
    samples: Vec<u16>,
}

/// Where the map lies and which pixels block, from the `.yaml` or defaults.
struct MapInfo {
    resolution_m: f64,
    origin: Point2,
    negate: bool,
    free_thresh: f64,
    /// Where the resolution came from, for the report.
    source: String,
}

/// Parses a binary PGM (P5): magic, width, height and maxval as whitespace-
/// separated decimal tokens with `#` comments between them, one whitespace
/// byte, then `width × height` samples of one byte (maxval < 256) or two
/// big-endian bytes (maxval < 65536).
fn parse_pgm(bytes: &[u8]) -> Result<Pgm, String> {
    match bytes.get(..2) {
        Some(b"P5") => {}
        Some(b"P2") => return Err("an ASCII (P2) PGM; only binary P5 is read".into()),
        _ => return Err("not a binary PGM: it does not start with `P5`".into()),
    }
    let mut at = 2;
    let mut token = |name: &str| -> Result<usize, String> {
        // Skip whitespace and comments (a `#` to the end of its line).
        loop {
            match bytes.get(at) {
                Some(b) if b.is_ascii_whitespace() => at += 1,
                Some(b'#') => {
                    while bytes.get(at).is_some_and(|&b| b != b'\n' && b != b'\r') {
                        at += 1;
                    }
                }
                _ => break,
            }
        }
        let start = at;
        while bytes.get(at).is_some_and(u8::is_ascii_digit) {
            at += 1;
        }
        let text = std::str::from_utf8(&bytes[start..at]).unwrap_or_default();
        if text.is_empty() {
            return Err(format!("the header ends where the {name} should be (byte {start})"));
        }
        text.parse().map_err(|_| format!("the {name} `{text}` is too large"))
    };
    let width = token("width")?;
    let height = token("height")?;
    let maxval = token("maxval")?;
    if width == 0 || height == 0 {
        return Err(format!("an empty image ({width} x {height})"));
    }
    let maxval = u16::try_from(maxval).ok().filter(|&m| m > 0).ok_or(format!("maxval {maxval} is not in 1..=65535"))?;
    // Exactly one whitespace byte separates the header from the samples.
    if !bytes.get(at).is_some_and(u8::is_ascii_whitespace) {
        return Err(format!("no whitespace after maxval (byte {at})"));
    }
    let raster = &bytes[at + 1..];
    let bytes_per_sample = if maxval < 256 { 1 } else { 2 };
    let needed = width
        .checked_mul(height)
        .and_then(|n| n.checked_mul(bytes_per_sample))
        .ok_or(format!("an image of {width} x {height} is too large"))?;
    if raster.len() < needed {
        return Err(format!(
            "truncated: {width} x {height} at maxval {maxval} needs {needed} bytes of samples, the file has {}",
            raster.len()
        ));
    }
    let samples: Vec<u16> = if bytes_per_sample == 1 {
        raster[..needed].iter().map(|&b| u16::from(b)).collect()
    } else {
        raster[..needed].chunks_exact(2).map(|p| u16::from_be_bytes([p[0], p[1]])).collect()
    };
    if let Some(i) = samples.iter().position(|&s| s > maxval) {
        return Err(format!(
            "sample {} at row {}, column {} exceeds maxval {maxval}",
            samples[i],
            i / width,
            i % width
        ));
    }
    Ok(Pgm { width, height, maxval, samples })
}

/// The value of `key: value` in flat `map_server` YAML, comments stripped.
fn yaml_value<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines().find_map(|line| {
        let line = line.split('#').next().unwrap_or_default();
        let (k, v) = line.split_once(':')?;
        (k.trim() == key).then(|| v.trim())
    })
}

/// A finite number from the YAML or the command line.
fn number(what: &str, text: &str) -> Result<f64, String> {
    text.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or(format!("{what}: `{text}` is not a finite number"))
}

/// The map's geometry: `resolution` from the command line, else from the
/// `.yaml` beside the image, else the default; origin and thresholds from the
/// `.yaml` when there is one.
fn map_info(image: &Path, resolution_arg: Option<&str>) -> Result<MapInfo> {
    let mut info = MapInfo {
        resolution_m: DEFAULT_RESOLUTION_M,
        origin: Point2::new(0.0, 0.0),
        negate: false,
        free_thresh: 0.196,
        source: format!("the default {DEFAULT_RESOLUTION_M} m"),
    };
    let yaml_path = image.with_extension("yaml");
    if let Ok(text) = std::fs::read_to_string(&yaml_path) {
        let name = yaml_path.display();
        if let Some(r) = yaml_value(&text, "resolution") {
            info.resolution_m = number(&format!("{name}: resolution"), r)?;
            info.source = format!("{name}");
        }
        if let Some(o) = yaml_value(&text, "origin") {
            let inner = o.trim_start_matches('[').trim_end_matches(']');
            let xy: Vec<f64> = inner
                .split(',')
                .take(2)
                .map(|t| number(&format!("{name}: origin"), t.trim()))
                .collect::<Result<_, _>>()?;
            if let [x, y] = xy[..] {
                info.origin = Point2::new(x, y);
            } else {
                return Err(format!("{name}: origin `{o}` is not [x, y, yaw]").into());
            }
        }
        if let Some(n) = yaml_value(&text, "negate") {
            info.negate = n == "1" || n.eq_ignore_ascii_case("true");
        }
        if let Some(t) = yaml_value(&text, "free_thresh") {
            info.free_thresh = number(&format!("{name}: free_thresh"), t)?;
        }
    }
    if let Some(r) = resolution_arg {
        info.resolution_m = number("RESOLUTION_M", r)?;
        info.source = "the command line".into();
    }
    if info.resolution_m <= 0.0 {
        return Err(format!("resolution {} m (from {}) must be > 0", info.resolution_m, info.source).into());
    }
    Ok(info)
}

/// The occupancy grid of the image: image row 0 is the map's top, grid row
/// `height − 1`.
fn grid_of(image: &Pgm, info: &MapInfo) -> Result<OccupancyGrid> {
    let spec = GridSpec::new(info.origin, info.resolution_m, image.width, image.height)?;
    let mut grid = OccupancyGrid::new_free(spec);
    let max = f64::from(image.maxval);
    for (i, &sample) in image.samples.iter().enumerate() {
        let value = f64::from(sample);
        let p_occupied = if info.negate { value / max } else { (max - value) / max };
        if p_occupied >= info.free_thresh {
            grid.set(Cell { ix: i % image.width, iy: image.height - 1 - i / image.width }, true);
        }
    }
    Ok(grid)
}

/// `ρ_V` as an 8-bit P5 PGM, north up: `255 · (1 − ρ_V)`.
fn field_pgm(field: &VoronoiField) -> Vec<u8> {
    let spec = field.spec();
    let (w, h) = (spec.width(), spec.height());
    let mut out = format!("P5\n# kinopath Voronoi field: 255 * (1 - rho_V)\n{w} {h}\n255\n").into_bytes();
    let values = field.field_values();
    for iy in (0..h).rev() {
        out.extend(values[iy * w..(iy + 1) * w].iter().map(|&rho| (255.0 * (1.0 - rho.clamp(0.0, 1.0))).round() as u8));
    }
    out
}

/// The command line: `[MAP.pgm [RESOLUTION_M]] [--out FILE]`.
struct Args {
    map: PathBuf,
    resolution: Option<String>,
    out: Option<PathBuf>,
}

fn parse_args() -> Result<Args> {
    let mut positional = Vec::new();
    let mut out = None;
    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        match arg.to_str() {
            Some("--out") => out = Some(PathBuf::from(args.next().ok_or(format!("--out needs a file\n{USAGE}"))?)),
            Some("-h" | "--help") => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            Some(flag) if flag.starts_with('-') && number("", flag).is_err() => {
                return Err(format!("unknown option `{flag}`\n{USAGE}").into());
            }
            _ => positional.push(arg),
        }
    }
    if positional.len() > 2 {
        return Err(format!("too many arguments\n{USAGE}").into());
    }
    let mut positional = positional.into_iter();
    // The default, shown without the `crates/voronoi-field/../..` detour.
    let default = || std::fs::canonicalize(DEFAULT_MAP).unwrap_or_else(|_| PathBuf::from(DEFAULT_MAP));
    let map = positional.next().map_or_else(default, PathBuf::from);
    let resolution = positional.next().map(|r| r.to_string_lossy().into_owned());
    Ok(Args { map, resolution, out })
}

fn run() -> Result<()> {
    let args = parse_args()?;
    let path = &args.map;
    let cannot_read = |e: std::io::Error| format!("{}: cannot read: {e}", path.display());
    let size = std::fs::metadata(path).map_err(cannot_read)?.len();
    if size > MAX_FILE_BYTES {
        return Err(
            format!("{}: {size} bytes, more than the {MAX_FILE_BYTES} this example reads", path.display()).into()
        );
    }
    let bytes = std::fs::read(path).map_err(cannot_read)?;
    let image = parse_pgm(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    let info = map_info(path, args.resolution.as_deref())?;
    let grid = grid_of(&image, &info)?;
    let spec = *grid.spec();

    // The crate's default parameters: α = 2 m, d_O^max = 5 m.
    let config = FieldConfig::default();
    let t = Instant::now();
    let field = VoronoiField::build(&grid, &config)?;
    // Wall time also counts the buffers' allocation and, on first use, starting rayon's pool.
    let wall = t.elapsed();

    println!("map        {} ({} x {} px, maxval {})", path.display(), image.width, image.height, image.maxval);
    println!(
        "grid       {} x {} cells at {} m (from {}), {:.1} x {:.1} m from ({}, {})",
        spec.width(),
        spec.height(),
        spec.resolution_m(),
        info.source,
        spec.width_m(),
        spec.height_m(),
        spec.origin().x,
        spec.origin().y
    );
    println!(
        "occupied   {} cells ({:.1} %)",
        grid.occupied_count(),
        100.0 * grid.occupied_count() as f64 / spec.cell_count() as f64
    );
    println!("obstacles  {} (8-connected components)", field.obstacle_count());
    println!("GVD        {} cells", field.gvd_count());
    let tm = field.timings();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "build      {:.2} ms wall (labels {:.2}, d_O {:.2}, GVD {:.2}, d_V + ρ_V {:.2} ms)",
        ms(wall),
        ms(tm.labels),
        ms(tm.obstacle_distance),
        ms(tm.gvd),
        ms(tm.voronoi_distance)
    );

    // The map's centre, its quarter points, and the cell farthest from any obstacle.
    let (o, (w, h)) = (spec.origin(), (spec.width_m(), spec.height_m()));
    let at = |fx: f64, fy: f64| Point2::new(o.x + fx * w, o.y + fy * h);
    let freest = field
        .obstacle_distances()
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .and_then(|(i, _)| spec.cell_at_index(i))
        .map(|c| spec.cell_centre(c));
    let mut points = vec![("centre", at(0.5, 0.5)), ("SW quarter", at(0.25, 0.25)), ("NE quarter", at(0.75, 0.75))];
    points.extend(freest.map(|p| ("farthest", p)));
    println!("{:<12} {:>8} {:>8} {:>9} {:>7}", "point", "x m", "y m", "d_O m", "ρ_V");
    for (name, p) in points {
        let (d_o, rho) = (field.obstacle_distance_at_point(p).value, field.field_at_point(p).value);
        println!("{name:<12} {:>8.2} {:>8.2} {d_o:>9.3} {rho:>7.3}", p.x, p.y);
    }

    if let Some(out) = &args.out {
        std::fs::write(out, field_pgm(&field)).map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
        println!("wrote      {}", out.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
