//! Checks of a scenario's every field, each error naming the field and the
//! value.

use super::GRID_CELLS_CEILING;
use super::{
    COORDINATE_LIMIT_M, MapSource, Obstacle, PlannerSettings, RASTER_WORK, RASTER_WORK_PER_EDGE, Scenario,
    ScenarioError,
};
use crate::error::excerpt;
use kinopath_hybrid_astar::FailureKind;
use kinopath_vehicle_model::check::{self, Invalid};
use kinopath_vehicle_model::{Pose2, Real, VehicleParams};
use kinopath_voronoi_field::VoronoiField;

pub(crate) fn invalid(field: impl Into<String>, value: &dyn std::fmt::Display, requirement: &str) -> ScenarioError {
    ScenarioError::InvalidField { field: field.into(), value: value.to_string(), requirement: requirement.to_owned() }
}

/// The shared check's verdict on a value of a field whose name is made at
/// run time (`map.obstacles[3].radius_m`): the check's own words, this name.
fn named(field: &str, checked: Result<Real, Invalid>) -> Result<(), ScenarioError> {
    checked.map(drop).map_err(|e| invalid(field, &e.value, e.requirement))
}

pub(crate) fn finite(field: &str, v: Real) -> Result<(), ScenarioError> {
    named(field, check::finite("", v))
}

/// A coordinate: finite and within [`COORDINATE_LIMIT_M`] of 0.
pub(crate) fn coordinate(field: &str, v: Real) -> Result<(), ScenarioError> {
    named(field, check::within("", v, -COORDINATE_LIMIT_M, COORDINATE_LIMIT_M, "must be finite and within ±1e10 m"))
}

pub(crate) fn finite_point(field: &str, p: [Real; 2]) -> Result<(), ScenarioError> {
    coordinate(&format!("{field}[0]"), p[0])?;
    coordinate(&format!("{field}[1]"), p[1])
}

pub(crate) fn positive(field: &str, v: Real) -> Result<(), ScenarioError> {
    named(field, check::positive("", v))
}

/// Checks the side of a map's cells named `field`: finite and in
/// [0.0001, 1000] m, for every map whose cells are given rather than made.
pub fn check_cell_side(field: &str, v: Real) -> Result<(), ScenarioError> {
    named(field, check::within("", v, 1e-4, 1e3, "must be finite and in [0.0001, 1000] m"))
}

/// Checks a pose named `field` (`start`, `goal`, a query's): finite, its
/// position within ±1e10 m of 0; the error names `field.x`, `field.y` or
/// `field.theta`.
pub fn check_pose(field: &str, pose: &Pose2) -> Result<(), ScenarioError> {
    coordinate(&format!("{field}.x"), pose.x())?;
    coordinate(&format!("{field}.y"), pose.y())?;
    finite(&format!("{field}.theta"), pose.theta())
}

impl Obstacle {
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
                named(&format!("{field}.radius_m"), check::non_negative("", *radius_m))?;
            }
        }
        Ok(())
    }
}

impl PlannerSettings {
    /// Checks every setting; errors name the field under `planner.`.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if !(1..=GRID_CELLS_CEILING).contains(&self.max_grid_cells) {
            return Err(invalid("planner.max_grid_cells", &self.max_grid_cells, "must be in 1..=134217728 (2^27)"));
        }
        positive("planner.query_budget_s", self.query_budget_s)?;
        named("planner.margin_m", check::non_negative("", self.margin_m))?;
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
        if let MapSource::MovingAi { cell_m, .. } = self {
            check_cell_side("map.cell_m", *cell_m)?;
        }
        if let MapSource::Grid { origin, resolution_m, width, height } = *self {
            finite_point("map.origin", origin)?;
            check_cell_side("map.resolution_m", resolution_m)?;
            for (name, side) in [("map.width", width), ("map.height", height)] {
                if !(1..=VoronoiField::MAX_SIDE).contains(&side) {
                    return Err(invalid(name, &side, &format!("must be in 1..={} cells", VoronoiField::MAX_SIDE)));
                }
            }
            let cells = width * height;
            if cells > max_grid_cells {
                return Err(invalid(
                    "map",
                    &format!("{width} × {height} cells"),
                    &format!("has {cells} cells, more than planner.max_grid_cells = {max_grid_cells}"),
                ));
            }
            for (name, far) in [
                ("map.width", origin[0] + width as Real * resolution_m),
                ("map.height", origin[1] + height as Real * resolution_m),
            ] {
                coordinate(name, far)
                    .map_err(|_| invalid(name, &far, "reaches past ±1e10 m from 0 with the origin and resolution"))?;
            }
            return Ok(());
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
            return Err(invalid("name", &format!("{:?}", excerpt(&self.name)), "must not contain control characters"));
        }
        check_pose("start", &self.start)?;
        check_pose("goal", &self.goal)?;
        self.planner.validate()?;
        self.map.validate(self.planner.max_grid_cells)?;
        Ok(self.vehicle.params()?)
    }
}
