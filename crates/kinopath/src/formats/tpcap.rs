//! TPCAP parking cases (`Case1.csv` … `Case20.csv`): one comma-separated line
//! of numbers. As a flat vector V (1-based): V1..V3 start x, y, θ; V4..V6 goal;
//! V7 the obstacle count m; V8..V(7+m) each obstacle's vertex count; then each
//! obstacle's vertices as interleaved x, y pairs.
//!
//! The scenario keeps the file's coordinates; the cases near 5·10⁹ m are
//! worked on in a moved frame when resolved ([`crate::frame`]), and their
//! outputs come back in the file's coordinates.

use super::LoadError;
use crate::preset::{PARKING_RESOLUTION_M, PlannerPreset};
use crate::scenario::{Bounds, COORDINATE_LIMIT_M, MapSource, Obstacle, PlannerSettings, Scenario, VehicleChoice};
use kinopath_vehicle_model::{Footprint, Pose2, Real, VehicleParams};
use std::path::Path;

/// The preset TPCAP cases are planned with, all 20 alike: its settings, and
/// its grid resolution.
pub const PRESET: PlannerPreset = PlannerPreset::Parking;

/// Free space around the obstacles and both footprints, m: about a vehicle
/// length, room for a manoeuvre that swings past the outermost obstacle.
pub const PADDING_M: Real = 5.0;

/// Parses one TPCAP case.
pub fn parse(path: &Path, text: &str) -> Result<Scenario, LoadError> {
    let err = |position: usize, what: &str, message: String| LoadError::Tpcap {
        path: path.to_owned(),
        line: 1,
        position,
        what: what.to_owned(),
        message,
    };
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.len() != 1 {
        return Err(LoadError::Tpcap {
            path: path.to_owned(),
            line: lines.len().min(2),
            position: 0,
            what: "the whole case".into(),
            message: format!("expected exactly one line of numbers, found {}", lines.len()),
        });
    }
    let mut values = Vec::new();
    for (i, token) in lines[0].split(',').enumerate() {
        let token = token.trim();
        let v: Real = token
            .parse()
            .map_err(|_| err(i + 1, "a number", format!("`{}` is not a number", crate::error::excerpt(token))))?;
        if !v.is_finite() {
            return Err(err(i + 1, "a number", format!("`{}` is not finite", crate::error::excerpt(token))));
        }
        // Every value is a coordinate or a count: none is this large.
        if v.abs() > COORDINATE_LIMIT_M {
            return Err(err(i + 1, "a number", format!("{v:?} is beyond ±1e10 m, the largest coordinate")));
        }
        values.push(v);
    }
    if values.len() < 7 {
        return Err(err(
            values.len() + 1,
            "start, goal and obstacle count",
            format!("the file ends after {} values; the header needs 7", values.len()),
        ));
    }
    let as_count = |i: usize, what: &str, min: usize| -> Result<usize, LoadError> {
        let v = values[i];
        if v.fract() != 0.0 || v < min as Real {
            return Err(err(i + 1, what, format!("{v} is not a whole number >= {min}")));
        }
        if v > 1e6 {
            return Err(err(i + 1, what, format!("{v} is more than the limit of 1000000")));
        }
        Ok(v as usize)
    };
    let m = as_count(6, "obstacle count", 0)?;
    if values.len() < 7 + m {
        return Err(err(
            values.len() + 1,
            "vertex count",
            format!("the file ends after {} values; {m} obstacles need {} vertex counts", values.len(), m),
        ));
    }
    let counts: Vec<usize> =
        (0..m).map(|k| as_count(7 + k, &format!("vertex count of obstacle {}", k + 1), 3)).collect::<Result<_, _>>()?;
    let expected = 7 + m + 2 * counts.iter().sum::<usize>();
    if values.len() != expected {
        return Err(err(
            values.len().min(expected) + 1,
            "obstacle vertices",
            format!("the vertex counts call for {expected} values in all, the file has {}", values.len()),
        ));
    }

    let start = Pose2::new(values[0], values[1], values[2]);
    let goal = Pose2::new(values[3], values[4], values[5]);
    let mut next = 7 + m;
    let mut obstacles = Vec::with_capacity(m);
    for &n in &counts {
        let vertices = (0..n).map(|j| [values[next + 2 * j], values[next + 2 * j + 1]]).collect();
        next += 2 * n;
        obstacles.push(Obstacle::Polygon { vertices });
    }

    let bounds = bounds_around(&obstacles, &start, &goal);
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("tpcap").to_owned();
    // The grid's resolution and the planner's settings are the preset's.
    let mut scenario = Scenario {
        name,
        map: MapSource::Obstacles { bounds, resolution_m: PARKING_RESOLUTION_M, obstacles },
        start,
        goal,
        vehicle: VehicleChoice::Preset("tpcap".into()),
        planner: PlannerSettings::default(),
    };
    PRESET.apply(&mut scenario);
    Ok(scenario)
}

/// Every obstacle and both footprints, with [`PADDING_M`] to spare.
fn bounds_around(obstacles: &[Obstacle], start: &Pose2, goal: &Pose2) -> Bounds {
    let footprint = Footprint::of(&VehicleParams::tpcap());
    let points = obstacles
        .iter()
        .filter_map(Obstacle::polygon)
        .flatten()
        .chain(footprint.corners_at(start))
        .chain(footprint.corners_at(goal));
    let (mut min, mut max) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
    for p in points {
        min = [min[0].min(p.x), min[1].min(p.y)];
        max = [max[0].max(p.x), max[1].max(p.y)];
    }
    Bounds {
        min_x: min[0] - PADDING_M,
        min_y: min[1] - PADDING_M,
        max_x: max[0] + PADDING_M,
        max_y: max[1] + PADDING_M,
    }
}
