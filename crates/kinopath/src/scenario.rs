//! Scenarios: the world, its obstacles or occupancy map, the start and goal poses,
//! the vehicle and optional planner settings. Stored as RON; `docs/scenario-format.md`
//! documents every field.
//!
//! A [`Scenario`] is plain data exactly as the user wrote it. [`Scenario::resolve`]
//! validates it and turns it into a [`World`]: the validated vehicle, the start
//! and goal, and its [`Map`] (the obstacles and the rasterised occupancy grid),
//! all in the working frame ([`LocalFrame`]), which is the input's own unless
//! the map lies far from the origin. A map without poses or a vehicle
//! resolves on its own ([`MapSource::resolve`]).

use crate::frame::LocalFrame;
use crate::load::LoadError;
use crate::load::movingai;
use crate::load::rosmap::{self, UnknownSpace};
use kinopath_grid::{GridError, GridSpec, OccupancyGrid, Outline};
use kinopath_hybrid_astar::pocket::PocketConfig;
use kinopath_hybrid_astar::{FailureKind, SearchConfig};
use kinopath_smoother::{SmoothError, SmootherConfig};
use kinopath_tracker::{TrackError, TrackerConfig};
use kinopath_vehicle_model::{Point2, Pose2, Real, VehicleError, VehicleParams, VehicleSpec};
use kinopath_velocity_profile::{ProfileConfig, ProfileError};
use kinopath_voronoi_field::{FieldConfig, FieldError, VoronoiField};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The default for [`PlannerSettings::max_grid_cells`], cells (about 2 GB of
/// field data later in the pipeline at 20 bytes a cell); also the ceiling on
/// a ROS map's image, checked before it is read.
pub const MAX_GRID_CELLS: usize = 100_000_000;

/// The most [`PlannerSettings::max_grid_cells`] may be raised to: 2²⁷ cells
/// (134 M), a map of 580 m × 580 m at 5 cm, which the whole pipeline plans
/// on in under 4 GB (3 × 10⁸ cells took 4.3 GB).
pub const GRID_CELLS_CEILING: usize = 1 << 27;

/// A planning problem as the user wrote it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name used in reports and file names.
    pub name: String,
    /// Where the obstacles come from, and the world's extent and resolution.
    pub map: MapSource,
    /// Start pose of the rear-axle centre (m, m, rad).
    pub start: Pose2,
    /// Goal pose of the rear-axle centre (m, m, rad).
    pub goal: Pose2,
    /// The vehicle: a preset name or a full specification.
    pub vehicle: VehicleChoice,
    /// Planner settings; every field has a default.
    #[serde(default)]
    pub planner: PlannerSettings,
}

/// Where the occupancy comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MapSource {
    /// Obstacles given as geometry, rasterised onto a grid over `bounds`.
    Obstacles {
        /// The world rectangle the grid covers, m.
        bounds: Bounds,
        /// Side of a grid cell, m (> 0).
        resolution_m: Real,
        /// The obstacles.
        obstacles: Vec<Obstacle>,
    },
    /// A ROS `map_server` map: a YAML file naming a PGM image. A relative path is
    /// taken from the scenario file's folder.
    RosMap {
        /// Path of the map's YAML file.
        yaml: PathBuf,
    },
    /// A Moving AI benchmark map (`.map`, Sturtevant 2012), its cells
    /// `cell_m` on a side with the lower-left corner at the origin and the
    /// file's top row at the top. A relative path is taken from the scenario
    /// file's folder.
    MovingAi {
        /// Path of the `.map` file.
        map: PathBuf,
        /// Side of a cell, m (0.0001 … 1000).
        cell_m: Real,
    },
}

/// An axis-aligned world rectangle, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower x, m.
    pub min_x: Real,
    /// Lower y, m.
    pub min_y: Real,
    /// Upper x, m.
    pub max_x: Real,
    /// Upper y, m.
    pub max_y: Real,
}

/// One obstacle, in world coordinates (m, rad).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Obstacle {
    /// A closed polygon, either winding, convex or concave; at least 3 vertices.
    Polygon {
        /// Vertices in order; the last connects back to the first.
        vertices: Vec<[Real; 2]>,
    },
    /// An oriented rectangle.
    Rectangle {
        /// Centre, m.
        centre: [Real; 2],
        /// Side along the heading, m (> 0).
        length_m: Real,
        /// Side across the heading, m (> 0).
        width_m: Real,
        /// Direction of the length side, rad from the x axis.
        heading_rad: Real,
    },
    /// A wall of no thickness.
    Segment {
        /// One end, m.
        a: [Real; 2],
        /// The other end, m.
        b: [Real; 2],
    },
    /// A disc.
    Circle {
        /// Centre, m.
        centre: [Real; 2],
        /// Radius, m (≥ 0).
        radius_m: Real,
    },
}

/// The vehicle of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum VehicleChoice {
    /// A named preset: `gaz_a65r32` or `tpcap`.
    Preset(String),
    /// A full specification.
    Custom(VehicleSpec),
}

/// Settings for the pipeline. Only what the stages built so far use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSettings {
    /// Extra padding around every obstacle, m (≥ 0). The vehicle footprint is
    /// checked exactly, so 0 is safe; a margin adds a safety distance.
    pub margin_m: Real,
    /// How obstacle outlines are rasterised: `Conservative` (every touched cell)
    /// or `Bresenham` (the paper's line tracing).
    pub outline: Outline,
    /// What a ROS map's unknown pixels are: `Blocked` (the default) or
    /// `Free` (Nav2's `allow_unknown`).
    pub unknown_space: UnknownSpace,
    /// The Voronoi field's fall-off `alpha_m` and range `d_o_max_m`, m;
    /// unset, they scale with the vehicle's width.
    pub field: FieldSettings,
    /// The Hybrid A* search: cells, steering, penalties, budgets.
    pub search: SearchConfig,
    /// Getting out of a goal pocket too tight for the search's own motions:
    /// short strokes checked against the obstacles as given.
    pub pocket: PocketConfig,
    /// The smoother: method, weights, spacings.
    pub smoother: SmootherConfig,
    /// The speed profile: an optional global speed limit, the steering-rate limit.
    pub profile: ProfileConfig,
    /// The simulated drive: step, controller gains, optional disturbances.
    pub tracker: TrackerConfig,
    /// The largest grid the map may make, cells (1 ..= [`GRID_CELLS_CEILING`]);
    /// a scenario asking for more is refused before anything is allocated.
    pub max_grid_cells: usize,
    /// Wall-clock budget of one query, s (> 0; 60 by default, a safety net
    /// above what the default expansion limit takes): the pocket search, the
    /// heuristic, the search and the smoothing together (the pocket search is
    /// bounded by its expansions, not the clock). The search stops at the
    /// sooner of what is left and its own `search.time_budget_s`; the smoother
    /// gets what is left then and, when it runs out, returns its path as far
    /// as it got, checked like any other.
    /// The profile and the simulated drive are not counted.
    pub query_budget_s: Real,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            margin_m: 0.0,
            outline: Outline::Conservative,
            unknown_space: UnknownSpace::Blocked,
            field: FieldSettings::default(),
            search: SearchConfig::default(),
            pocket: PocketConfig::default(),
            smoother: SmootherConfig::default(),
            profile: ProfileConfig::default(),
            tracker: TrackerConfig::default(),
            max_grid_cells: MAX_GRID_CELLS,
            query_budget_s: SearchConfig::DEFAULT_TIME_BUDGET_S,
        }
    }
}

/// The Voronoi field's settings, m; each unset value scales with the
/// vehicle ([`FieldConfig::for_width`]: a range of 2.5 widths, α 0.4 of the
/// range), or for a map alone is [`FieldConfig::default`]'s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FieldSettings {
    /// Fall-off rate α, m (> 0).
    pub alpha_m: Option<Real>,
    /// Range `d_O^max`, m (> 0): beyond it from every obstacle the field is 0.
    pub d_o_max_m: Option<Real>,
}

impl FieldSettings {
    /// The field's parameters for a vehicle `width_m` wide (`None`: a map alone).
    #[must_use]
    pub fn resolve(&self, width_m: Option<Real>) -> FieldConfig {
        let scaled = width_m.map_or_else(FieldConfig::default, FieldConfig::for_width);
        FieldConfig {
            alpha_m: self.alpha_m.unwrap_or(scaled.alpha_m),
            d_o_max_m: self.d_o_max_m.unwrap_or(scaled.d_o_max_m),
        }
    }
}

/// Why a scenario is invalid. Each message names the field and the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A field with a bad value.
    #[error("scenario field `{field}` = {value} is invalid: {requirement}")]
    InvalidField {
        /// Path of the field, such as `map.obstacles[3].radius_m`.
        field: String,
        /// The value given, as text.
        value: String,
        /// What it must satisfy.
        requirement: String,
    },
    /// The vehicle specification or preset is invalid.
    #[error("scenario field `vehicle`: {0}")]
    Vehicle(#[from] VehicleError),
    /// The grid the scenario asks for cannot be made.
    #[error("scenario grid: {0}")]
    Grid(#[from] GridError),
    /// The Voronoi field settings are invalid.
    #[error("scenario field `planner.field`: {0}")]
    Field(#[from] FieldError),
    /// The search settings are invalid.
    #[error("scenario field `planner.search`: {0}")]
    Search(#[from] FailureKind),
    /// The smoother settings are invalid.
    #[error("scenario field `planner.smoother`: {0}")]
    Smoother(#[from] SmoothError),
    /// The speed profile settings are invalid.
    #[error("scenario field `planner.profile`: {0}")]
    Profile(#[from] ProfileError),
    /// The tracker settings are invalid.
    #[error("scenario field `planner.tracker`: {0}")]
    Tracker(#[from] TrackError),
    /// The ROS map the scenario names could not be read.
    #[error("scenario map: {0}")]
    Map(#[from] Box<LoadError>),
}

/// A map ready for the Voronoi field and for pictures, in the working frame.
#[derive(Clone, Debug)]
pub struct Map {
    /// A short name for reports and pictures.
    pub name: String,
    /// Where the working frame sits in the input's; every coordinate below is
    /// in the working frame.
    pub frame: LocalFrame,
    /// The obstacles as given, moved to the working frame; empty for image maps.
    pub obstacles: Vec<Obstacle>,
    /// The rasterised occupancy, after the margin.
    pub grid: OccupancyGrid,
}

/// A validated scenario ready for the pipeline, in the working frame
/// (`map.frame`): the input's own unless the map lies far from the origin.
#[derive(Clone, Debug)]
pub struct World {
    /// The scenario as given, in the input's frame.
    pub scenario: Scenario,
    /// The validated vehicle.
    pub vehicle: VehicleParams,
    /// The start pose, in the working frame.
    pub start: Pose2,
    /// The goal pose, in the working frame.
    pub goal: Pose2,
    /// The map, in the working frame.
    pub map: Map,
}

fn invalid(field: impl Into<String>, value: &dyn std::fmt::Display, requirement: &str) -> ScenarioError {
    ScenarioError::InvalidField { field: field.into(), value: value.to_string(), requirement: requirement.to_owned() }
}

/// The most rasterisation work a map of obstacles may ask for, in steps of
/// about a nanosecond ([`MapSource::validate`]).
pub const RASTER_WORK: Real = 5e9;
/// What an edge costs on a row it spans, against a word of the row filled.
const RASTER_WORK_PER_EDGE: Real = 32.0;

/// The largest coordinate a scenario may give, m, either way: TPCAP's cases
/// lie near 5·10⁹ m, and are worked on in a moved frame ([`crate::frame`]);
/// past 10¹⁰ m a double no longer resolves a tenth of a millimetre.
pub const COORDINATE_LIMIT_M: Real = 1e10;

fn finite(field: &str, v: Real) -> Result<(), ScenarioError> {
    if v.is_finite() { Ok(()) } else { Err(invalid(field, &format!("{v:?}"), "must be finite")) }
}

/// A coordinate: finite and within [`COORDINATE_LIMIT_M`] of 0.
pub(crate) fn coordinate(field: &str, v: Real) -> Result<(), ScenarioError> {
    if v.is_finite() && v.abs() <= COORDINATE_LIMIT_M {
        Ok(())
    } else {
        Err(invalid(field, &format!("{v:?}"), "must be finite and within ±1e10 m"))
    }
}

fn finite_point(field: &str, p: [Real; 2]) -> Result<(), ScenarioError> {
    coordinate(&format!("{field}[0]"), p[0])?;
    coordinate(&format!("{field}[1]"), p[1])
}

fn positive(field: &str, v: Real) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(invalid(field, &format!("{v:?}"), "must be finite and > 0")) }
}

impl Obstacle {
    /// The obstacle's outline as polygon vertices (rectangles: 4 corners, anticlockwise).
    /// Segments and circles have no polygon and return `None`.
    #[must_use]
    pub fn polygon(&self) -> Option<Vec<Point2>> {
        match self {
            Obstacle::Polygon { vertices } => Some(vertices.iter().map(|v| Point2::new(v[0], v[1])).collect()),
            Obstacle::Rectangle { centre, length_m, width_m, heading_rad } => {
                let (s, c) = heading_rad.sin_cos();
                let (hl, hw) = (0.5 * length_m, 0.5 * width_m);
                Some(
                    [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)]
                        .iter()
                        .map(|&(u, v)| Point2::new(centre[0] + c * u - s * v, centre[1] + s * u + c * v))
                        .collect(),
                )
            }
            Obstacle::Segment { .. } | Obstacle::Circle { .. } => None,
        }
    }

    fn validate(&self, field: &str) -> Result<(), ScenarioError> {
        match self {
            Obstacle::Polygon { vertices } => {
                if vertices.len() < 3 {
                    return Err(invalid(
                        format!("{field}.vertices"),
                        &format!("{} vertices", vertices.len()),
                        "a polygon needs at least 3 vertices",
                    ));
                }
                for (i, v) in vertices.iter().enumerate() {
                    finite_point(&format!("{field}.vertices[{i}]"), *v)?;
                }
            }
            Obstacle::Rectangle { centre, length_m, width_m, heading_rad } => {
                finite_point(&format!("{field}.centre"), *centre)?;
                positive(&format!("{field}.length_m"), *length_m)?;
                positive(&format!("{field}.width_m"), *width_m)?;
                finite(&format!("{field}.heading_rad"), *heading_rad)?;
            }
            Obstacle::Segment { a, b } => {
                finite_point(&format!("{field}.a"), *a)?;
                finite_point(&format!("{field}.b"), *b)?;
            }
            Obstacle::Circle { centre, radius_m } => {
                finite_point(&format!("{field}.centre"), *centre)?;
                if !(radius_m.is_finite() && *radius_m >= 0.0) {
                    return Err(invalid(format!("{field}.radius_m"), &radius_m, "must be finite and >= 0"));
                }
            }
        }
        Ok(())
    }

    /// The obstacle moved from the input frame to `frame`'s working frame.
    #[must_use]
    pub fn moved_to(&self, frame: &LocalFrame) -> Obstacle {
        let m = |p: &[Real; 2]| frame.xy_to_working(*p);
        match self {
            Obstacle::Polygon { vertices } => Obstacle::Polygon { vertices: vertices.iter().map(m).collect() },
            Obstacle::Rectangle { centre, length_m, width_m, heading_rad } => Obstacle::Rectangle {
                centre: m(centre),
                length_m: *length_m,
                width_m: *width_m,
                heading_rad: *heading_rad,
            },
            Obstacle::Segment { a, b } => Obstacle::Segment { a: m(a), b: m(b) },
            Obstacle::Circle { centre, radius_m } => Obstacle::Circle { centre: m(centre), radius_m: *radius_m },
        }
    }

    /// The lowest and highest y the obstacle reaches, m, and its edges (a
    /// circle counts as one).
    fn row_span_m(&self) -> (Real, Real, usize) {
        match self {
            Obstacle::Segment { a, b } => (a[1].min(b[1]), a[1].max(b[1]), 1),
            Obstacle::Circle { centre, radius_m } => (centre[1] - radius_m, centre[1] + radius_m, 1),
            Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => {
                let vertices = self.polygon().unwrap_or_default();
                let (lo, hi) = vertices
                    .iter()
                    .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), p| (lo.min(p.y), hi.max(p.y)));
                (lo, hi, vertices.len())
            }
        }
    }

    /// Draws the obstacle onto the grid.
    pub fn rasterise(&self, grid: &mut OccupancyGrid, outline: Outline) -> Result<(), GridError> {
        match self {
            Obstacle::Segment { a, b } => grid.draw_segment(Point2::new(a[0], a[1]), Point2::new(b[0], b[1]), outline),
            Obstacle::Circle { centre, radius_m } => grid.fill_circle(Point2::new(centre[0], centre[1]), *radius_m),
            Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => match self.polygon() {
                Some(vertices) => grid.fill_polygon(&vertices, outline),
                None => Ok(()),
            },
        }
    }
}

impl World {
    /// The Voronoi field of the grid with the scenario's settings, on the
    /// current rayon pool.
    pub fn voronoi_field(&self) -> Result<VoronoiField, FieldError> {
        VoronoiField::build(&self.map.grid, &self.field_config())
    }

    /// The Voronoi field's parameters: the scenario's, else scaled with the vehicle.
    #[must_use]
    pub fn field_config(&self) -> FieldConfig {
        self.scenario.planner.field.resolve(Some(self.vehicle.width_m()))
    }
}

impl VehicleChoice {
    /// The validated vehicle.
    pub fn params(&self) -> Result<VehicleParams, VehicleError> {
        match self {
            VehicleChoice::Preset(name) => VehicleParams::preset(name),
            VehicleChoice::Custom(spec) => VehicleParams::new(spec.clone()),
        }
    }
}

impl PlannerSettings {
    /// Checks every setting; errors name the field under `planner.`.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if !(1..=GRID_CELLS_CEILING).contains(&self.max_grid_cells) {
            return Err(invalid("planner.max_grid_cells", &self.max_grid_cells, "must be in 1..=134217728 (2^27)"));
        }
        if !(self.query_budget_s.is_finite() && self.query_budget_s > 0.0) {
            return Err(invalid("planner.query_budget_s", &self.query_budget_s, "must be finite and > 0"));
        }
        if !(self.margin_m.is_finite() && self.margin_m >= 0.0) {
            return Err(invalid("planner.margin_m", &self.margin_m, "must be finite and >= 0"));
        }
        self.field.resolve(None).validate()?;
        self.search.validate()?;
        // The pocket's checks name their fields `pocket.…`: said as what
        // they are, `planner.pocket.…`, not as the search's.
        self.pocket.validate().map_err(|kind| match kind {
            FailureKind::InvalidConfig { field, value, requirement } => ScenarioError::InvalidField {
                field: format!("planner.{field}"),
                value,
                requirement: requirement.to_owned(),
            },
            other => ScenarioError::Search(other),
        })?;
        self.smoother.validate()?;
        self.profile.validate()?;
        self.tracker.validate()?;
        Ok(())
    }
}

impl MapSource {
    /// Checks the map's own fields (a ROS map's file is checked when read),
    /// with at most `max_grid_cells` cells.
    pub fn validate(&self, max_grid_cells: usize) -> Result<(), ScenarioError> {
        if let MapSource::MovingAi { cell_m, .. } = self
            && !(1e-4..=1e3).contains(cell_m)
        {
            return Err(invalid("map.cell_m", &format!("{cell_m:?}"), "must be finite and in [0.0001, 1000] m"));
        }
        let MapSource::Obstacles { bounds, resolution_m, obstacles } = self else { return Ok(()) };
        positive("map.resolution_m", *resolution_m)?;
        for (name, v) in
            [("min_x", bounds.min_x), ("min_y", bounds.min_y), ("max_x", bounds.max_x), ("max_y", bounds.max_y)]
        {
            coordinate(&format!("map.bounds.{name}"), v)?;
        }
        if bounds.max_x <= bounds.min_x {
            return Err(invalid("map.bounds.max_x", &bounds.max_x, &format!("must be > min_x = {}", bounds.min_x)));
        }
        if bounds.max_y <= bounds.min_y {
            return Err(invalid("map.bounds.max_y", &bounds.max_y, &format!("must be > min_y = {}", bounds.min_y)));
        }
        let sides = [(bounds.max_x - bounds.min_x) / resolution_m, (bounds.max_y - bounds.min_y) / resolution_m]
            .map(Real::ceil);
        if let Some(long) = sides.iter().find(|&&side| side > VoronoiField::MAX_SIDE as Real) {
            return Err(invalid(
                "map.resolution_m",
                &resolution_m,
                &format!("gives a side of {long:.0} cells, more than the field's {} a side", VoronoiField::MAX_SIDE),
            ));
        }
        let cells = sides[0] * sides[1];
        if cells > max_grid_cells as Real {
            return Err(invalid(
                "map.resolution_m",
                &resolution_m,
                &format!(
                    "gives {cells:.0} cells, more than planner.max_grid_cells = {max_grid_cells}; use a coarser resolution"
                ),
            ));
        }
        for (i, o) in obstacles.iter().enumerate() {
            o.validate(&format!("map.obstacles[{i}]"))?;
        }
        // Rasterising walks every row an obstacle spans once per edge, and
        // fills it word by word: refused before the walk when that passes
        // RASTER_WORK (about 5 s); 10 000 rectangles the size of a 1 km map
        // at 0.1 m are 1.6 × 10¹⁰, and took 16 s.
        let words = sides[0] / 64.0 + 1.0;
        let mut work = 0.0;
        for o in obstacles {
            let (lo, hi, edges) = o.row_span_m();
            let rows = ((hi.min(bounds.max_y) - lo.max(bounds.min_y)) / resolution_m).max(0.0).min(sides[1]) + 1.0;
            work += rows * (RASTER_WORK_PER_EDGE * edges as Real + words);
        }
        if work > RASTER_WORK {
            return Err(invalid(
                "map.obstacles",
                &format!("{} obstacles", obstacles.len()),
                &format!(
                    "would take {work:.1e} steps to rasterise (rows spanned × edges and row words), more than {RASTER_WORK:.0e}; \
                     use fewer or smaller obstacles, or a coarser resolution"
                ),
            ));
        }
        Ok(())
    }

    /// Validates the map and `settings`, reads the map's file when it names
    /// one (relative paths from `base_dir`), chooses the working frame and
    /// rasterises the map in it, with `settings`' outline and margin.
    pub fn resolve(&self, name: &str, settings: &PlannerSettings, base_dir: &Path) -> Result<Map, ScenarioError> {
        settings.validate()?;
        self.validate(settings.max_grid_cells)?;
        self.build(name, settings, base_dir)
    }

    /// [`MapSource::resolve`] of a map and settings already validated.
    fn build(&self, name: &str, settings: &PlannerSettings, base_dir: &Path) -> Result<Map, ScenarioError> {
        let (frame, mut grid, obstacles) = match self {
            MapSource::Obstacles { bounds, resolution_m, obstacles } => {
                let frame = LocalFrame::for_extent([bounds.min_x, bounds.min_y], [bounds.max_x, bounds.max_y]);
                let obstacles: Vec<Obstacle> = obstacles.iter().map(|o| o.moved_to(&frame)).collect();
                let min = frame.xy_to_working([bounds.min_x, bounds.min_y]);
                let max = frame.xy_to_working([bounds.max_x, bounds.max_y]);
                let spec = GridSpec::covering(Point2::new(min[0], min[1]), Point2::new(max[0], max[1]), *resolution_m)?;
                let mut grid = OccupancyGrid::new_free(spec);
                for o in &obstacles {
                    o.rasterise(&mut grid, settings.outline)?;
                }
                (frame, grid, obstacles)
            }
            MapSource::RosMap { yaml } => {
                let path = if yaml.is_absolute() { yaml.clone() } else { base_dir.join(yaml) };
                let (frame, grid) = rosmap::load_grid(&path, settings.unknown_space).map_err(Box::new)?;
                (frame, grid, Vec::new())
            }
            MapSource::MovingAi { map, cell_m } => {
                let path = if map.is_absolute() { map.clone() } else { base_dir.join(map) };
                let parsed = movingai::load_map(&path).map_err(Box::new)?;
                let cells = parsed.width * parsed.height;
                if cells > settings.max_grid_cells {
                    return Err(invalid(
                        "map.map",
                        &path.display(),
                        &format!("has {cells} cells, more than planner.max_grid_cells = {}", settings.max_grid_cells),
                    ));
                }
                let size = [parsed.width as Real * cell_m, parsed.height as Real * cell_m];
                let frame = LocalFrame::for_extent([0.0, 0.0], size);
                let grid = parsed.to_grid_at(frame.point_to_working(Point2::new(0.0, 0.0)), *cell_m)?;
                (frame, grid, Vec::new())
            }
        };
        grid.dilate(settings.margin_m)?;
        Ok(Map { name: name.to_owned(), frame, obstacles, grid })
    }
}

impl Scenario {
    /// Checks every field and returns the validated vehicle.
    pub fn validate(&self) -> Result<VehicleParams, ScenarioError> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", &"\"\"", "must not be empty"));
        }
        // The name is printed and written into file names and pictures: no
        // terminal escapes or line breaks.
        if self.name.chars().any(char::is_control) {
            return Err(invalid(
                "name",
                &format!("{:?}", crate::load::excerpt(&self.name)),
                "must not contain control characters",
            ));
        }
        for (field, pose) in [("start", &self.start), ("goal", &self.goal)] {
            coordinate(&format!("{field}.x"), pose.x())?;
            coordinate(&format!("{field}.y"), pose.y())?;
            finite(&format!("{field}.theta"), pose.theta())?;
        }
        self.planner.validate()?;
        self.map.validate(self.planner.max_grid_cells)?;
        Ok(self.vehicle.params()?)
    }

    /// Validates the scenario, reads its map when it names one (relative paths
    /// from `base_dir`), and rasterises it in the working frame, where the
    /// start and goal are moved too.
    pub fn resolve(&self, base_dir: &Path) -> Result<World, ScenarioError> {
        let vehicle = self.validate()?;
        let map = self.map.build(&self.name, &self.planner, base_dir)?;
        let (start, goal) = (map.frame.to_working(self.start), map.frame.to_working(self.goal));
        Ok(World { scenario: self.clone(), vehicle, start, goal, map })
    }

    /// The scenario as pretty RON, as the fixtures store it.
    #[must_use]
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new().depth_limit(4).indentor("  ".to_owned());
        let mut text = ron::ser::to_string_pretty(self, config).expect("a scenario always serialises");
        text.push('\n');
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Scenario {
        Scenario {
            name: "small".into(),
            map: MapSource::Obstacles {
                bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 20.0, max_y: 10.0 },
                resolution_m: 0.5,
                obstacles: vec![
                    Obstacle::Polygon { vertices: vec![[8.0, 2.0], [12.0, 2.0], [10.0, 6.0]] },
                    Obstacle::Rectangle { centre: [3.0, 8.0], length_m: 2.0, width_m: 1.0, heading_rad: 0.3 },
                    Obstacle::Segment { a: [15.0, 1.0], b: [18.0, 4.0] },
                    Obstacle::Circle { centre: [16.0, 8.0], radius_m: 1.0 },
                ],
            },
            start: Pose2::new(2.0, 2.0, 0.0),
            goal: Pose2::new(18.0, 6.0, 1.0),
            vehicle: VehicleChoice::Preset("tpcap".into()),
            planner: PlannerSettings::default(),
        }
    }

    #[test]
    fn resolves_and_round_trips() {
        let s = small();
        let world = s.resolve(Path::new(".")).unwrap();
        assert_eq!(world.map.grid.spec().width(), 40);
        assert!(world.map.grid.occupied_count() > 0);
        let text = s.to_ron();
        let back: Scenario = ron::from_str(&text).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn bad_fields_are_named() {
        let mut s = small();
        if let MapSource::Obstacles { obstacles, .. } = &mut s.map {
            obstacles[3] = Obstacle::Circle { centre: [1.0, 1.0], radius_m: -2.0 };
        }
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("map.obstacles[3].radius_m") && e.contains("-2"), "{e}");

        let mut s = small();
        if let MapSource::Obstacles { obstacles, .. } = &mut s.map {
            obstacles[0] = Obstacle::Polygon { vertices: vec![[0.0, 0.0], [1.0, 1.0]] };
        }
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("map.obstacles[0].vertices") && e.contains("2 vertices"), "{e}");

        let mut s = small();
        s.map = MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 10.0, max_y: 10.0 },
            resolution_m: -0.1,
            obstacles: vec![],
        };
        assert!(s.validate().unwrap_err().to_string().contains("map.resolution_m"));

        let mut s = small();
        s.map = MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 1e4, max_y: 1e4 },
            resolution_m: 0.01,
            obstacles: vec![],
        };
        assert!(s.validate().unwrap_err().to_string().contains("planner.max_grid_cells"));
        // Rasterising work past RASTER_WORK is refused before it starts:
        // 2 000 rectangles covering a 1 km map at 0.1 m (5.7e9 steps), not 1 000.
        let covering = |n: usize| {
            let mut s = small();
            s.map = MapSource::Obstacles {
                bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 1000.0, max_y: 1000.0 },
                resolution_m: 0.1,
                obstacles: (0..n)
                    .map(|i| Obstacle::Rectangle {
                        centre: [500.0, 500.0],
                        length_m: 1e4,
                        width_m: 1e4,
                        heading_rad: i as Real * 1e-3,
                    })
                    .collect(),
            };
            s.validate()
        };
        assert!(covering(2000).unwrap_err().to_string().contains("map.obstacles"));
        assert!(covering(1000).is_ok());
        // A side past the field's 2^20 cells is refused by the resolution's name.
        let mut s = small();
        s.map = MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: 1e6, max_y: 1.0 },
            resolution_m: 0.5,
            obstacles: vec![],
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("map.resolution_m") && e.contains("2000000 cells"), "{e}");

        let mut s = small();
        s.name = "red \u{1b}[31m".into();
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("`name`") && e.contains("control") && !e.contains('\u{1b}'), "{e}");

        let mut s = small();
        s.start = Pose2::new(f64::NAN, 0.0, 0.0);
        assert!(s.validate().unwrap_err().to_string().contains("start.x"));

        let mut s = small();
        s.vehicle = VehicleChoice::Preset("tank".into());
        assert!(s.validate().unwrap_err().to_string().contains("tank"));
    }
}
