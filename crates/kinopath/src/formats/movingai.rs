//! Moving AI grid benchmarks (N. Sturtevant, "Benchmarks for Grid-Based
//! Pathfinding", 2012): `.map` files (an `octile` header, then rows of
//! characters, `.`, `G` and `S` free and everything else blocked) and `.scen`
//! files (a `version 1` line, then one query per line: bucket, map, width,
//! height, start x, start y, goal x, goal y, optimal length; x the column and
//! y the row from the top-left, 8-connected, diagonals √2, no corner cutting).

use super::LoadError;
use crate::error::excerpt;
use crate::scenario::{MapSource, PlannerSettings, Scenario, VehicleChoice};
use kinopath_grid::{Cell, GridSpec, OccupancyGrid};
use kinopath_vehicle_model::{Point2, Pose2, Real};
use std::path::{Path, PathBuf};

/// A Moving AI map: blocked cells row by row, the first row the map's top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MovingAiMap {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width × height` flags, row-major from the top row.
    pub blocked: Vec<bool>,
}

/// One query of a `.scen` file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenQuery {
    /// The difficulty bucket.
    pub bucket: u32,
    /// The map's file name, as written.
    pub map: String,
    /// The map's size as the scenario gives it (columns, rows).
    pub size: (usize, usize),
    /// Start (column, row from the top).
    pub start: (usize, usize),
    /// Goal (column, row from the top).
    pub goal: (usize, usize),
    /// The optimal 8-connected length, in cells.
    pub optimal: Real,
}

fn error(path: &Path, line: usize, message: String) -> LoadError {
    LoadError::MovingAi { path: path.to_owned(), line, message }
}

impl MovingAiMap {
    /// Whether a cell (column, row from the top) is blocked; off the map counts as blocked.
    #[must_use]
    pub fn is_blocked(&self, (x, y): (usize, usize)) -> bool {
        x >= self.width || y >= self.height || self.blocked[y * self.width + x]
    }

    /// The map as an occupancy grid with `cell_m` cells and its lower-left
    /// corner at the origin: the file's top row becomes the grid's last row,
    /// so north stays up.
    pub fn to_grid(&self, cell_m: Real) -> Result<OccupancyGrid, kinopath_grid::GridError> {
        self.to_grid_at(Point2::new(0.0, 0.0), cell_m)
    }

    /// [`Self::to_grid`] with the lower-left corner at `origin`.
    pub fn to_grid_at(&self, origin: Point2, cell_m: Real) -> Result<OccupancyGrid, kinopath_grid::GridError> {
        let spec = GridSpec::new(origin, cell_m, self.width, self.height)?;
        let mut grid = OccupancyGrid::new_free(spec);
        for (i, _) in self.blocked.iter().enumerate().filter(|(_, b)| **b) {
            let (x, row) = (i % self.width, i / self.width);
            grid.set(Cell { ix: x, iy: self.height - 1 - row }, true);
        }
        Ok(grid)
    }
}

/// Parses a `.map` file.
pub fn parse_map(path: &Path, text: &str) -> Result<MovingAiMap, LoadError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let mut header = |key: &str| -> Result<String, LoadError> {
        let (n, line) = lines.next().ok_or_else(|| error(path, 0, format!("the file ends before the `{key}` line")))?;
        let mut words = line.split_whitespace();
        match (words.next(), words.next(), words.next()) {
            (Some(k), value, None) if k == key => Ok(value.unwrap_or_default().to_owned()),
            _ => Err(error(
                path,
                n,
                format!("expected `{key}{}`, found `{}`", if key == "map" { "" } else { " …" }, excerpt(line)),
            )),
        }
    };
    let kind = header("type")?;
    if kind != "octile" {
        return Err(error(path, 1, format!("type `{}`: only `octile` maps are supported", excerpt(&kind))));
    }
    let number = |key: &str, text: String, line: usize| -> Result<usize, LoadError> {
        text.parse::<usize>()
            .ok()
            .filter(|&n| (1..=1 << 15).contains(&n))
            .ok_or_else(|| error(path, line, format!("{key} `{}` is not a whole number in 1..=32768", excerpt(&text))))
    };
    let height = number("height", header("height")?, 2)?;
    let width = number("width", header("width")?, 3)?;
    header("map")?;
    let mut blocked = Vec::with_capacity(width * height);
    for row in 0..height {
        let (n, line) = lines
            .next()
            .ok_or_else(|| error(path, 5 + row, format!("the map has {row} rows; its header says {height}")))?;
        if line.chars().count() != width {
            return Err(error(
                path,
                n,
                format!("row {row} has {} cells; the header says {width}", line.chars().count()),
            ));
        }
        blocked.extend(line.chars().map(|c| !matches!(c, '.' | 'G' | 'S')));
    }
    if let Some((n, extra)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(error(path, n, format!("text after the {height} rows of the map: `{}`", excerpt(extra))));
    }
    Ok(MovingAiMap { width, height, blocked })
}

/// Parses a `.scen` file.
pub fn parse_scen(path: &Path, text: &str) -> Result<Vec<ScenQuery>, LoadError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    match lines.next() {
        Some((_, first)) if first.split_whitespace().collect::<Vec<_>>() == ["version", "1"] => {}
        Some((_, first)) => return Err(error(path, 1, format!("expected `version 1`, found `{}`", excerpt(first)))),
        None => return Err(error(path, 0, "the file is empty; expected `version 1`".into())),
    }
    let mut queries = Vec::new();
    for (n, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != 9 {
            return Err(error(path, n, format!("expected 9 tab-separated fields, found {}", fields.len())));
        }
        let whole = |k: usize, name: &str| -> Result<usize, LoadError> {
            fields[k]
                .trim()
                .parse::<usize>()
                .map_err(|_| error(path, n, format!("{name} `{}` is not a whole number", excerpt(fields[k]))))
        };
        let optimal =
            fields[8].trim().parse::<Real>().ok().filter(|v| v.is_finite() && *v >= 0.0).ok_or_else(|| {
                error(path, n, format!("optimal length `{}` is not a finite number ≥ 0", excerpt(fields[8])))
            })?;
        queries.push(ScenQuery {
            bucket: u32::try_from(whole(0, "bucket")?).map_err(|_| error(path, n, "bucket too large".into()))?,
            map: fields[1].to_owned(),
            size: (whole(2, "width")?, whole(3, "height")?),
            start: (whole(4, "start x")?, whole(5, "start y")?),
            goal: (whole(6, "goal x")?, whole(7, "goal y")?),
            optimal,
        });
    }
    Ok(queries)
}

/// A scenario whose map is the given `.map` file, its cells `cell_m` on a
/// side; the file is read now, so that a bad one is reported at load time.
pub fn scenario_for_map(
    path: &Path,
    cell_m: Real,
    start: Pose2,
    goal: Pose2,
    vehicle: VehicleChoice,
) -> Result<Scenario, LoadError> {
    load_map(path)?;
    Ok(Scenario {
        name: path.file_stem().and_then(|s| s.to_str()).unwrap_or("map").to_owned(),
        map: MapSource::MovingAi { map: path.to_owned(), cell_m },
        start,
        goal,
        vehicle,
        planner: PlannerSettings::default(),
    })
}

/// Query `index` of a `.scen` file as a scenario: its map (named by the
/// query, from the `.scen`'s folder) at `cell_m` a cell and the poses
/// [`query_poses`] gives, named after the map and the query.
pub fn scenario_for_query(
    path: &Path,
    index: usize,
    cell_m: Real,
    vehicle: VehicleChoice,
) -> Result<Scenario, LoadError> {
    let (map_path, start, goal) = query_poses(path, index, cell_m)?;
    Ok(Scenario {
        name: format!("{}#{index}", map_path.file_stem().and_then(|s| s.to_str()).unwrap_or("map")),
        map: MapSource::MovingAi { map: map_path, cell_m },
        start,
        goal,
        vehicle,
        planner: PlannerSettings::default(),
    })
}

/// Query `index` of a `.scen` file: the path of the map it names (from the
/// `.scen`'s folder), and the start and the goal at the centres of its
/// cells with `cell_m` cells, both headed from the start towards the goal
/// (the benchmark has no headings; 0 when the cells are the same).
pub fn query_poses(path: &Path, index: usize, cell_m: Real) -> Result<(PathBuf, Pose2, Pose2), LoadError> {
    let queries = load_scen(path)?;
    let Some(q) = queries.get(index) else {
        return Err(error(
            path,
            0,
            format!("query {index}: the file has {} queries (0 to {})", queries.len(), queries.len().saturating_sub(1)),
        ));
    };
    if q.map.chars().count() > super::PATH_CHARS {
        return Err(error(
            path,
            index + 2,
            format!(
                "query {index}: the map `{}` is {} characters long, more than a path may be ({})",
                excerpt(&q.map),
                q.map.chars().count(),
                super::PATH_CHARS
            ),
        ));
    }
    let map_path = path.parent().unwrap_or(Path::new("")).join(&q.map);
    let map = load_map(&map_path)?;
    if q.size != (map.width, map.height) {
        return Err(error(
            path,
            index + 2,
            format!(
                "query {index} is for a {} x {} map; {} is {} x {}",
                q.size.0, q.size.1, q.map, map.width, map.height
            ),
        ));
    }
    for (which, (x, y)) in [("start", q.start), ("goal", q.goal)] {
        if x >= map.width || y >= map.height {
            return Err(error(
                path,
                index + 2,
                format!("query {index}: {which} cell ({x}, {y}) is off the {} x {} map", map.width, map.height),
            ));
        }
    }
    // Column x, row y from the top, as a cell centre in metres, north up.
    let centre = |(x, y): (usize, usize)| [(x as Real + 0.5) * cell_m, ((map.height - 1 - y) as Real + 0.5) * cell_m];
    let (a, b) = (centre(q.start), centre(q.goal));
    let heading = if q.start == q.goal { 0.0 } else { (b[1] - a[1]).atan2(b[0] - a[0]) };
    Ok((map_path, Pose2::new(a[0], a[1], heading), Pose2::new(b[0], b[1], heading)))
}

/// Reads and parses a `.map` file.
pub fn load_map(path: &Path) -> Result<MovingAiMap, LoadError> {
    let text = super::read_text(path, super::MOVINGAI_LIMIT)?;
    parse_map(path, &text)
}

/// Reads and parses a `.scen` file.
pub fn load_scen(path: &Path) -> Result<Vec<ScenQuery>, LoadError> {
    let text = super::read_text(path, super::SCENARIO_LIMIT)?;
    parse_scen(path, &text)
}
