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

pub use crate::error::ScenarioError;
use crate::frame::LocalFrame;
use kinopath_grid::{GridError, OccupancyGrid, Outline};
use kinopath_hybrid_astar::SearchConfig;
use kinopath_hybrid_astar::pocket::PocketConfig;
use kinopath_smoother::SmootherConfig;
use kinopath_tracker::TrackerConfig;
use kinopath_vehicle_model::{Point2, Pose2, Real, VehicleError, VehicleParams, VehicleSpec};
use kinopath_velocity_profile::ProfileConfig;
use kinopath_voronoi_field::{FieldConfig, FieldError, VoronoiField};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
pub use validate::{check_cell_side, check_pose};

/// The default for [`PlannerSettings::max_grid_cells`], cells: 10⁸; also the
/// ceiling on a ROS map's image, checked before it is read.
pub const MAX_GRID_CELLS: usize = 100_000_000;

/// The most [`PlannerSettings::max_grid_cells`] may be raised to: 2²⁷ cells
/// (134 M), a map of 580 m × 580 m at 5 cm.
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
    /// An occupancy grid handed over in memory ([`World::from_grid`]: a
    /// library caller's grid, the Python bindings' array), `width × height`
    /// cells of `resolution_m` with the lower-left corner of cell (0, 0) at
    /// `origin`. The cells are kept in the world's map, not here, so a
    /// scenario file cannot name one.
    Grid {
        /// Lower-left corner of the grid, m.
        origin: [Real; 2],
        /// Side of a cell, m (> 0).
        resolution_m: Real,
        /// Cells along x.
        width: usize,
        /// Cells along y.
        height: usize,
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

/// Settings for the pipeline. Only what the stages built so far use. What each
/// setting trades is in `docs/tuning.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct PlannerSettings {
    /// Extra padding around every obstacle, m (≥ 0); default 0.
    pub margin_m: Real,
    /// How obstacle outlines are rasterised: `Conservative` (every touched cell,
    /// the default) or `Bresenham` (the paper's line tracing).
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
    /// default [`MAX_GRID_CELLS`]. A scenario asking for more is refused before
    /// anything is allocated.
    pub max_grid_cells: usize,
    /// Wall-clock budget of one query, s (> 0); default 60: the pocket search, the
    /// heuristic, the search and the smoothing together, not the profile or the drive.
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

/// What a map's unknown pixels (between `free_thresh` and
/// `occupied_thresh`) are planned as.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum UnknownSpace {
    /// Occupied: nothing is planned through space the map has not seen.
    #[default]
    Blocked,
    /// Free, as Nav2's `allow_unknown`: only pixels above `occupied_thresh`
    /// block.
    Free,
}

/// The Voronoi field's settings, m; each unset value scales with the
/// vehicle ([`FieldConfig::for_width`]: a range of 2.5 widths, α 0.4 of the
/// range), or for a map alone is [`FieldConfig::default`]'s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct FieldSettings {
    /// Fall-off rate α, m (> 0); `None`, the default, means 0.4 of the range.
    pub alpha_m: Option<Real>,
    /// Range `d_O^max`, m (> 0): beyond it from every obstacle the field is 0;
    /// `None`, the default, means 2.5 vehicle widths, or 5 m for a map alone.
    pub d_o_max_m: Option<Real>,
}

impl FieldSettings {
    /// The field's parameters for a vehicle `width_m` wide (`None`: a map alone).
    #[must_use]
    pub fn resolve(&self, width_m: Option<Real>) -> FieldConfig {
        let scaled = width_m.map_or_else(FieldConfig::default, FieldConfig::for_width);
        FieldConfig::new(self.alpha_m.unwrap_or(scaled.alpha_m), self.d_o_max_m.unwrap_or(scaled.d_o_max_m))
    }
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

/// The most rasterisation work a map of obstacles may ask for, in steps of
/// about a nanosecond ([`MapSource::validate`]).
pub const RASTER_WORK: Real = 5e9;
/// What an edge costs on a row it spans, against a word of the row filled.
const RASTER_WORK_PER_EDGE: Real = 32.0;

/// The largest coordinate a scenario may give, m, either way: 10¹⁰ (a map far
/// from the origin is worked on in a moved frame, [`crate::frame`]).
pub const COORDINATE_LIMIT_M: Real = 1e10;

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

impl Scenario {
    /// The scenario as pretty RON, as the fixtures store it.
    #[must_use]
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new().depth_limit(4).indentor("  ".to_owned());
        let mut text = ron::ser::to_string_pretty(self, config).expect("a scenario always serialises");
        text.push('\n');
        text
    }
}

pub(crate) mod validate;

#[cfg(test)]
mod tests;
