//! ROS `map_server` maps: a YAML file (`image`, `resolution`, `origin`,
//! `negate`, `occupied_thresh`, `free_thresh`, `mode`) naming a PGM image.
//!
//! Pixels follow `map_server`'s rule: with `negate: 0` the occupancy probability
//! is `(max − value) / max`, so dark is occupied. A pixel is free below
//! `free_thresh`, occupied above `occupied_thresh`, and unknown in between;
//! unknown counts as occupied, so nothing is planned through unseen space,
//! unless the scenario says otherwise ([`UnknownSpace::Free`], Nav2's
//! `allow_unknown`).
//! Image row 0 is the top of the map, which is grid row `height − 1`.

use super::{YAML_LIMIT, read_text};
use crate::error::{LoadError, excerpt};
use crate::frame::LocalFrame;
pub use crate::scenario::UnknownSpace;
use crate::scenario::{COORDINATE_LIMIT_M, MAX_GRID_CELLS, MapSource, PlannerSettings, Scenario, VehicleChoice};
use kinopath_grid::{Cell, GridSpec, OccupancyGrid};
use kinopath_vehicle_model::{Point2, Pose2, Real};
use std::path::{Path, PathBuf};

/// The contents of a map YAML file.
#[derive(Clone, Debug, PartialEq)]
pub struct MapYaml {
    /// The image path as written.
    pub image: PathBuf,
    /// Cell size, m.
    pub resolution_m: Real,
    /// World pose of the lower-left pixel: x, y, yaw.
    pub origin: [Real; 3],
    /// Whether white means occupied.
    pub negate: bool,
    /// Above this probability a pixel is occupied.
    pub occupied_thresh: Real,
    /// Below this probability a pixel is free.
    pub free_thresh: Real,
}

/// `map_server`'s `occupied_thresh` when a map's YAML gives none.
pub const DEFAULT_OCCUPIED_THRESH: Real = 0.65;
/// `map_server`'s `free_thresh` when a map's YAML gives none.
pub const DEFAULT_FREE_THRESH: Real = 0.196;

/// Whether a cell of a ROS `nav_msgs/OccupancyGrid` message blocks: `value`
/// is its occupancy in percent (0 … 100), or -1 when unknown. It is judged
/// as a map file's pixel of that probability with the default thresholds:
/// occupied above [`DEFAULT_OCCUPIED_THRESH`], free below
/// [`DEFAULT_FREE_THRESH`], unknown in between or at -1.
#[must_use]
pub fn message_cell_blocks(value: i8, unknown: UnknownSpace) -> bool {
    let p = Real::from(value) / 100.0;
    match unknown {
        UnknownSpace::Blocked => value < 0 || p >= DEFAULT_FREE_THRESH,
        UnknownSpace::Free => p > DEFAULT_OCCUPIED_THRESH,
    }
}

impl MapYaml {
    /// Whether a pixel of value `sample` (of `maxval`) blocks: an occupied
    /// pixel (probability above `occupied_thresh`) always does; an unknown
    /// one (not below `free_thresh`) does unless `unknown` is free.
    #[must_use]
    pub fn blocks(&self, sample: u16, maxval: u16, unknown: UnknownSpace) -> bool {
        let (value, max) = (Real::from(sample), Real::from(maxval));
        let p = if self.negate { value / max } else { (max - value) / max };
        match unknown {
            UnknownSpace::Blocked => p >= self.free_thresh,
            UnknownSpace::Free => p > self.occupied_thresh,
        }
    }
}

impl MapYaml {
    /// The YAML text `map_server` reads back as this (trinary mode).
    #[must_use]
    pub fn to_text(&self) -> String {
        format!(
            "image: {}\nmode: trinary\nresolution: {}\norigin: [{}, {}, {}]\nnegate: {}\noccupied_thresh: {}\nfree_thresh: {}\n",
            self.image.display(),
            self.resolution_m,
            self.origin[0],
            self.origin[1],
            self.origin[2],
            u8::from(self.negate),
            self.occupied_thresh,
            self.free_thresh
        )
    }
}

/// A scenario whose map is the given YAML file.
pub fn scenario_for_map(path: &Path, start: Pose2, goal: Pose2, vehicle: VehicleChoice) -> Result<Scenario, LoadError> {
    // Parse now, so a bad file is reported at load time, not later.
    parse_yaml(path, &read_text(path, YAML_LIMIT)?)?;
    Ok(Scenario {
        name: map_name(path),
        map: MapSource::RosMap { yaml: path.to_owned() },
        start,
        goal,
        vehicle,
        planner: PlannerSettings::default(),
    })
}

/// A map's name: its YAML file's stem.
#[must_use]
pub fn map_name(path: &Path) -> String {
    path.file_stem().and_then(|s| s.to_str()).unwrap_or("map").to_owned()
}

/// Reads the YAML file and its image into an occupancy grid, unknown pixels
/// as `unknown` says, in the working frame chosen for the map's extent
/// ([`LocalFrame::for_extent`]).
pub fn load_grid(path: &Path, unknown: UnknownSpace) -> Result<(LocalFrame, OccupancyGrid), LoadError> {
    let yaml = parse_yaml(path, &read_text(path, YAML_LIMIT)?)?;
    let image_path = if yaml.image.is_absolute() {
        yaml.image.clone()
    } else {
        path.parent().unwrap_or(Path::new("")).join(&yaml.image)
    };
    let image = read_pgm(&image_path)?;
    let [x, y] = [yaml.origin[0], yaml.origin[1]];
    let size = [image.width as Real * yaml.resolution_m, image.height as Real * yaml.resolution_m];
    let frame = LocalFrame::for_extent([x, y], [x + size[0], y + size[1]]);
    Ok((frame, grid_of(&yaml, &image, &image_path, &frame, unknown)?))
}

/// The occupancy grid of a parsed map and its image (read from `image_path`,
/// which errors name) in `frame`'s working frame, the image's top row at the
/// grid's top; which pixels block is [`MapYaml::blocks`].
pub fn grid_of(
    yaml: &MapYaml,
    image: &Pgm,
    image_path: &Path,
    frame: &LocalFrame,
    unknown: UnknownSpace,
) -> Result<OccupancyGrid, LoadError> {
    let err = |message: String| LoadError::Pgm { path: image_path.to_owned(), message };
    if image.samples.len() != image.width * image.height || image.maxval == 0 {
        return Err(err(format!(
            "{} samples with maxval {} for a {}x{} image",
            image.samples.len(),
            image.maxval,
            image.width,
            image.height
        )));
    }
    let origin = frame.point_to_working(Point2::new(yaml.origin[0], yaml.origin[1]));
    let spec = GridSpec::new(origin, yaml.resolution_m, image.width, image.height).map_err(|e| err(e.to_string()))?;
    let mut grid = OccupancyGrid::new_free(spec);
    for row in 0..image.height {
        for col in 0..image.width {
            if yaml.blocks(image.samples[row * image.width + col], image.maxval, unknown) {
                grid.set(Cell { ix: col, iy: image.height - 1 - row }, true);
            }
        }
    }
    Ok(grid)
}

/// The resolutions a ROS map may have, m per pixel, inclusive.
pub const RESOLUTION_RANGE_M: (Real, Real) = (1e-4, 1e3);

/// Parses the flat `key: value` YAML that `map_server` writes.
pub fn parse_yaml(path: &Path, text: &str) -> Result<MapYaml, LoadError> {
    let err = |line: usize, message: String| LoadError::Yaml { path: path.to_owned(), line, message };
    let mut image = None;
    let mut resolution = None;
    let mut origin = None;
    let mut negate = false;
    let mut occupied_thresh = DEFAULT_OCCUPIED_THRESH;
    let mut free_thresh = DEFAULT_FREE_THRESH;
    let mut seen: Vec<(&str, usize)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = strip_comment(raw).trim();
        if line.is_empty() || line == "---" {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(err(line_no, format!("expected `key: value`, found `{}`", excerpt(line))));
        };
        let (key, value) = (key.trim(), unquote(value.trim()));
        // `map_server`'s YAML reader would take the last; a map whose
        // author wrote a key twice means one of them, and we cannot tell which.
        if let Some(first) = seen.iter().find_map(|&(k, n)| (k == key).then_some(n)) {
            return Err(err(line_no, format!("`{}` is given twice (first on line {first})", excerpt(key))));
        }
        seen.push((key, line_no));
        let number = |v: &str| -> Result<Real, LoadError> {
            v.parse::<Real>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(line_no, format!("`{}`: `{}` is not a finite number", excerpt(key), excerpt(v))))
        };
        match key {
            "image" => {
                if value.is_empty() {
                    return Err(err(line_no, "`image` is empty".into()));
                }
                if value.chars().count() > super::PATH_CHARS {
                    return Err(err(
                        line_no,
                        format!(
                            "`image`: `{}` is {} characters long, more than a path may be ({})",
                            excerpt(value),
                            value.chars().count(),
                            super::PATH_CHARS
                        ),
                    ));
                }
                image = Some(PathBuf::from(value));
            }
            "resolution" => {
                let r = number(value)?;
                if !(RESOLUTION_RANGE_M.0..=RESOLUTION_RANGE_M.1).contains(&r) {
                    return Err(err(line_no, format!("`resolution`: {r:?} must be in [0.0001, 1000] m")));
                }
                resolution = Some(r);
            }
            "origin" => origin = Some(parse_origin(value, &number).map_err(|m| err(line_no, m))?),
            "negate" => {
                negate = match value {
                    "0" | "false" => false,
                    "1" | "true" => true,
                    other => return Err(err(line_no, format!("`negate`: `{}` must be 0 or 1", excerpt(other)))),
                };
            }
            "occupied_thresh" | "free_thresh" => {
                let t = number(value)?;
                if !(0.0..=1.0).contains(&t) {
                    return Err(err(line_no, format!("`{key}`: {t} must be in [0, 1]")));
                }
                if key == "occupied_thresh" {
                    occupied_thresh = t;
                } else {
                    free_thresh = t;
                }
            }
            "mode" => match value {
                "trinary" | "scale" => {}
                other => {
                    return Err(err(
                        line_no,
                        format!("`mode`: `{}` is not supported (trinary or scale)", excerpt(other)),
                    ));
                }
            },
            other => return Err(err(line_no, format!("unknown key `{}`", excerpt(other)))),
        }
    }
    let missing = |key: &str| err(0, format!("missing required key `{key}`"));
    if free_thresh > occupied_thresh {
        return Err(err(0, format!("`free_thresh` {free_thresh} is above `occupied_thresh` {occupied_thresh}")));
    }
    Ok(MapYaml {
        image: image.ok_or_else(|| missing("image"))?,
        resolution_m: resolution.ok_or_else(|| missing("resolution"))?,
        origin: origin.ok_or_else(|| missing("origin"))?,
        negate,
        occupied_thresh,
        free_thresh,
    })
}

/// A map's `origin: [x, y, yaw]`, its numbers read by `number`; the error's
/// message otherwise.
fn parse_origin(value: &str, number: &dyn Fn(&str) -> Result<Real, LoadError>) -> Result<[Real; 3], String> {
    let inner = value
        .strip_prefix('[')
        .and_then(|v| v.strip_suffix(']'))
        .ok_or_else(|| format!("`origin`: `{}` is not a list [x, y, yaw]", excerpt(value)))?;
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("`origin`: expected 3 numbers [x, y, yaw], found {}", parts.len()));
    }
    let mut o = [0.0; 3];
    for (v, part) in o.iter_mut().zip(&parts) {
        *v = number(part).map_err(|e| match e {
            LoadError::Yaml { message, .. } => message,
            other => other.to_string(),
        })?;
    }
    if let Some(far) = o[..2].iter().find(|v| v.abs() > COORDINATE_LIMIT_M) {
        return Err(format!("`origin`: {far:?} is beyond ±1e10 m, the largest coordinate"));
    }
    if o[2] != 0.0 {
        return Err(format!("`origin`: yaw {} is not supported (only 0); rotate the image instead", o[2]));
    }
    Ok(o)
}

fn strip_comment(line: &str) -> &str {
    // A `#` starts a comment unless it sits inside quotes.
    let mut quote = None;
    for (i, c) in line.char_indices() {
        match (c, quote) {
            ('"' | '\'', None) => quote = Some(c),
            (q, Some(open)) if q == open => quote = None,
            ('#', None) => return &line[..i],
            _ => {}
        }
    }
    line
}

fn unquote(v: &str) -> &str {
    for q in ['"', '\''] {
        if let Some(inner) = v.strip_prefix(q).and_then(|s| s.strip_suffix(q)) {
            return inner;
        }
    }
    v
}

/// A greyscale image.
#[derive(Clone, Debug, PartialEq)]
pub struct Pgm {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The largest sample value.
    pub maxval: u16,
    /// Samples, row 0 (the top) first.
    pub samples: Vec<u16>,
}

impl Pgm {
    /// The image as a binary (`P5`) PGM file.
    #[must_use]
    pub fn to_p5(&self) -> Vec<u8> {
        let mut bytes = format!("P5\n{} {}\n{}\n", self.width, self.height, self.maxval).into_bytes();
        if self.maxval < 256 {
            bytes.extend(self.samples.iter().map(|&s| s as u8));
        } else {
            bytes.extend(self.samples.iter().flat_map(|s| s.to_be_bytes()));
        }
        bytes
    }
}

/// A PGM header: the format, the size, and where the pixels begin.
#[derive(Clone, Copy, Debug)]
struct PgmHeader {
    binary: bool,
    width: usize,
    height: usize,
    maxval: usize,
    /// Offset of the first pixel byte (past the one whitespace byte that
    /// ends a `P5` header; at the whitespace for `P2`).
    data_start: usize,
}

impl PgmHeader {
    /// The most bytes a file with this header is read to: a `P5` raster
    /// exactly; a `P2` one at up to 8 bytes a sample (5 digits and
    /// whitespace, generously), and a mebibyte more.
    fn file_limit(&self) -> u64 {
        let cells = (self.width * self.height) as u64;
        if self.binary {
            self.data_start as u64 + cells * if self.maxval < 256 { 1 } else { 2 }
        } else {
            self.data_start as u64 + 8 * cells + (1 << 20)
        }
    }
}

/// The most bytes a PGM header (magic, size, maxval and comments) may take.
const PGM_HEADER_LIMIT: usize = 64 << 10;

/// Parses a PGM header, its size checked against [`MAX_GRID_CELLS`].
fn parse_pgm_header(path: &Path, bytes: &[u8]) -> Result<PgmHeader, LoadError> {
    let err = |message: String| LoadError::Pgm { path: path.to_owned(), message };
    // Checked before anything is read as a token: a file that is not a PGM
    // is not quoted.
    let binary = match bytes {
        [b'P', b'5' | b'2', rest @ ..] if rest.first().is_none_or(|&b| b.is_ascii_whitespace() || b == b'#') => {
            bytes[1] == b'5'
        }
        // Another Netpbm image (P1–P7): its two-byte magic is no foreign text.
        [b'P', digit @ b'1'..=b'7', rest @ ..]
            if rest.first().is_none_or(|&b| b.is_ascii_whitespace() || b == b'#') =>
        {
            let kind = if *digit == b'3' || *digit == b'6' { "a colour PPM" } else { "another Netpbm image" };
            return Err(err(format!("magic number P{} is {kind}, not a PGM (P5 or P2)", char::from(*digit))));
        }
        _ => return Err(err("not a PGM image: it does not begin with the magic number P5 or P2".into())),
    };
    let mut pos = 2;
    // Reads one whitespace-separated header token, skipping `#` comments.
    let mut token = |what: &str| -> Result<String, LoadError> {
        loop {
            while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            if pos < bytes.len() && bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
            } else {
                break;
            }
        }
        let start = pos;
        // A `#` ends a token too: a comment may follow one directly.
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() && bytes[pos] != b'#' {
            pos += 1;
        }
        if start == pos {
            return Err(err(if bytes.len() >= PGM_HEADER_LIMIT {
                format!("the header is longer than {PGM_HEADER_LIMIT} bytes before the {what}")
            } else {
                format!("the file ends before the {what}")
            }));
        }
        Ok(String::from_utf8_lossy(&bytes[start..pos]).into_owned())
    };
    let mut dim = |what: &str| -> Result<usize, LoadError> {
        let t = token(what)?;
        t.parse::<usize>().map_err(|_| err(format!("{what} `{}` is not a whole number", excerpt(&t))))
    };
    let width = dim("width")?;
    let height = dim("height")?;
    let maxval = dim("maxval")?;
    if maxval == 0 || maxval > 65535 {
        return Err(err(format!("maxval {maxval} must be in 1..=65535")));
    }
    if width == 0 || height == 0 {
        return Err(err(format!("a {width} x {height} image has no pixels")));
    }
    let side = kinopath_voronoi_field::VoronoiField::MAX_SIDE;
    if width.max(height) > side {
        return Err(err(format!("a {width} x {height} image has a side of more than the field's {side} cells")));
    }
    width
        .checked_mul(height)
        .filter(|&n| n <= MAX_GRID_CELLS)
        .ok_or_else(|| err(format!("{width} x {height} pixels exceeds the limit of {MAX_GRID_CELLS} cells")))?;
    // Exactly one whitespace byte separates a binary header from the raster.
    // The raster follows the one whitespace byte that ends the maxval.
    if binary && bytes.get(pos).is_some_and(|b| !b.is_ascii_whitespace()) {
        return Err(err("the maxval must be followed by one whitespace byte before the pixels".into()));
    }
    let data_start = if binary { pos + 1 } else { pos };
    Ok(PgmHeader { binary, width, height, maxval, data_start })
}

/// Reads a PGM image: the header first, then no more than it says the
/// pixels take (the header's `file_limit`), from a regular file only.
pub fn read_pgm(path: &Path) -> Result<Pgm, LoadError> {
    use std::io::Read;
    let io = |source| LoadError::Io { path: path.to_owned(), source };
    let (file, len) = super::open_bounded(path, u64::MAX)?;
    let mut bytes = Vec::new();
    let mut file = file;
    (&mut file).take(PGM_HEADER_LIMIT as u64).read_to_end(&mut bytes).map_err(io)?;
    let header = parse_pgm_header(path, &bytes)?;
    let limit = header.file_limit();
    if header.binary && len < limit {
        let needed = limit - header.data_start as u64;
        let found = len.saturating_sub(header.data_start as u64);
        return Err(LoadError::Pgm {
            path: path.to_owned(),
            message: format!(
                "pixel data is truncated: {} x {} needs {needed} bytes, found {found}",
                header.width, header.height
            ),
        });
    }
    if !header.binary && len > limit {
        return Err(LoadError::Pgm {
            path: path.to_owned(),
            message: format!("{len} bytes, more than a {} x {} plain PGM takes", header.width, header.height),
        });
    }
    // A binary raster's trailing bytes, if any, are not read.
    let rest = limit.saturating_sub(bytes.len() as u64);
    file.take(rest).read_to_end(&mut bytes).map_err(io)?;
    parse_pgm(path, &bytes)
}

/// Parses a binary (`P5`) or plain (`P2`) PGM image.
pub fn parse_pgm(path: &Path, bytes: &[u8]) -> Result<Pgm, LoadError> {
    let err = |message: String| LoadError::Pgm { path: path.to_owned(), message };
    let PgmHeader { binary, width, height, maxval, data_start } = parse_pgm_header(path, bytes)?;
    let cells = width * height;
    let maxval = maxval as u16;
    let samples = if binary {
        let data = bytes.get(data_start..).unwrap_or(&[]);
        let bytes_per = if maxval < 256 { 1 } else { 2 };
        if data.len() < cells * bytes_per {
            return Err(err(format!(
                "pixel data is truncated: {width} x {height} needs {} bytes, found {}",
                cells * bytes_per,
                data.len()
            )));
        }
        if bytes_per == 1 {
            data[..cells].iter().map(|&b| u16::from(b)).collect()
        } else {
            data[..2 * cells].chunks_exact(2).map(|c| u16::from_be_bytes([c[0], c[1]])).collect()
        }
    } else {
        let text = String::from_utf8_lossy(bytes.get(data_start..).unwrap_or(&[]));
        let mut samples = Vec::with_capacity(cells);
        for t in text.split_ascii_whitespace().take(cells) {
            samples.push(t.parse::<u16>().map_err(|_| err(format!("sample `{}` is not a whole number", excerpt(t))))?);
        }
        if samples.len() < cells {
            return Err(err(format!(
                "pixel data is truncated: {width} x {height} needs {cells} samples, found {}",
                samples.len()
            )));
        }
        samples
    };
    if let Some(bad) = samples.iter().find(|&&s| s > maxval) {
        return Err(err(format!("sample {bad} exceeds maxval {maxval}")));
    }
    Ok(Pgm { width, height, maxval, samples })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_cell_blocks_as_a_pixel_of_its_probability() {
        let yaml = MapYaml {
            image: PathBuf::new(),
            resolution_m: 0.05,
            origin: [0.0; 3],
            negate: false,
            occupied_thresh: DEFAULT_OCCUPIED_THRESH,
            free_thresh: DEFAULT_FREE_THRESH,
        };
        for unknown in [UnknownSpace::Blocked, UnknownSpace::Free] {
            for v in 0..=100_i8 {
                // A pixel of value 100 - v in an image whose white is 100 is v % occupied.
                let pixel = yaml.blocks(100 - v as u16, 100, unknown);
                assert_eq!(message_cell_blocks(v, unknown), pixel, "{v} % with unknown space {unknown:?}");
            }
        }
        assert!(message_cell_blocks(-1, UnknownSpace::Blocked));
        assert!(!message_cell_blocks(-1, UnknownSpace::Free));
        let free: Vec<i8> = (0..=100).filter(|&v| !message_cell_blocks(v, UnknownSpace::Blocked)).collect();
        assert_eq!((free.first(), free.last()), (Some(&0), Some(&19)));
    }
}
