//! `Planner`: a map of the caller's array with its field built once.

use crate::arrays::{Occupancy, point, pose};
use crate::errors::{invalid, pipeline_error, scenario_error};
use crate::field::Field;
use crate::plan::Plan;
use crate::scenario::Scenario;
use crate::settings::{planner_settings, to_py};
use crate::vehicle::Vehicle;
use kinopath::World;
use kinopath::grid::GridSpec;
use kinopath::pipeline;
use kinopath::vehicle_model::{Pose2, Real};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::RwLock;

/// A map with its Voronoi field, planned on many times.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct Planner {
    /// Queries read it together; `update` writes it.
    inner: RwLock<pipeline::Planner<'static>>,
}

impl Planner {
    fn build(py: Python<'_>, world: World) -> PyResult<Self> {
        let planner = py.detach(|| pipeline::Planner::owned(world)).map_err(|e| pipeline_error(&e))?;
        Ok(Self { inner: RwLock::new(planner) })
    }

    fn read(&self) -> std::sync::RwLockReadGuard<'_, pipeline::Planner<'static>> {
        // A panic inside a query cannot leave the planner half-changed: only
        // `update` writes, and the field update is all or nothing.
        self.inner.read().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

#[pymethods]
impl Planner {
    /// A planner over `occupancy` (2-D, bool or uint8, nonzero occupied,
    /// `[iy, ix]` with row 0 at `origin`) of cells `resolution` m on a side.
    #[new]
    #[allow(clippy::too_many_arguments)] // Python's signature: keywords with defaults
    #[pyo3(signature = (occupancy, resolution, origin = None, *, vehicle, settings = None, name = "grid", **planner))]
    fn new(
        py: Python<'_>,
        occupancy: &Bound<'_, PyAny>,
        resolution: Real,
        origin: Option<&Bound<'_, PyAny>>,
        vehicle: &Bound<'_, PyAny>,
        settings: Option<&Bound<'_, PyAny>>,
        name: &str,
        planner: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let occupancy = Occupancy::extract(occupancy)?;
        let resolution = crate::arrays::resolution(resolution)?;
        let origin = origin.filter(|o| !o.is_none()).map(|o| point("origin", o)).transpose()?.unwrap_or_default();
        let vehicle = Vehicle::from_arg(vehicle)?;
        let settings = planner_settings(settings, planner)?;
        let (rows, columns) = occupancy.shape();
        let spec = GridSpec::new(origin, resolution, columns, rows)
            .map_err(|e| invalid("occupancy", &format!("{rows} x {columns} cells"), &e.to_string()))?;
        let cells = rows.saturating_mul(columns);
        if cells > settings.max_grid_cells {
            return Err(invalid(
                "occupancy",
                &format!("{rows} x {columns} cells"),
                &format!("has more than planner.max_grid_cells = {}", settings.max_grid_cells),
            ));
        }
        let grid = occupancy.to_grid(py, spec, settings.unknown_space);
        // The world's own poses are not planned: each query brings its own.
        let here = Pose2::new(origin.x, origin.y, 0.0);
        let world =
            World::from_grid(name, grid, vehicle.choice(), here, here, settings).map_err(|e| scenario_error(&e))?;
        Self::build(py, world)
    }

    /// A planner over a loaded scenario's map, vehicle and settings.
    #[staticmethod]
    fn from_scenario(py: Python<'_>, scenario: &Bound<'_, Scenario>) -> PyResult<Self> {
        Self::build(py, World::clone(&scenario.get().world))
    }

    /// Plans from `start` to `goal` (x, y, theta in the map's frame) on the
    /// kept field, with the GIL released.
    fn plan(&self, py: Python<'_>, start: &Bound<'_, PyAny>, goal: &Bound<'_, PyAny>) -> PyResult<Plan> {
        let (start, goal) = (pose("start", start)?, pose("goal", goal)?);
        py.detach(|| {
            let planner = self.read();
            let world = planner.world();
            let frame = &world.map.frame;
            let outcome = planner.plan(frame.to_working(start), frame.to_working(goal))?;
            Ok(Plan::new(world, &outcome))
        })
        .map_err(|e: pipeline::PipelineError| pipeline_error(&e))
    }

    /// Brings the field up to date after cells of the map changed (the same
    /// shape); returns how many changed.
    fn update(&self, py: Python<'_>, occupancy: &Bound<'_, PyAny>) -> PyResult<usize> {
        let occupancy = Occupancy::extract(occupancy)?;
        let grid = {
            let planner = self.read();
            let map = planner.grid().spec();
            let (rows, columns) = occupancy.shape();
            if (rows, columns) != (map.height(), map.width()) {
                return Err(invalid(
                    "occupancy",
                    &format!("an array of shape ({rows}, {columns})"),
                    &format!("must have the map's shape ({}, {})", map.height(), map.width()),
                ));
            }
            let spec = GridSpec::new(Self::origin_point(&planner), map.resolution_m(), columns, rows)
                .expect("the map's own geometry");
            planner
                .world()
                .working_grid(occupancy.to_grid(py, spec, planner.world().scenario.planner.unknown_space))
                .map_err(|e| scenario_error(&e))?
        };
        let stats = py
            .detach(|| {
                let mut planner = self.inner.write().unwrap_or_else(std::sync::PoisonError::into_inner);
                planner.update_grid(&grid)
            })
            .map_err(|e| pipeline_error(&e))?;
        Ok(stats.changed_cells)
    }

    /// The map's distance map, GVD and Voronoi field.
    fn field(&self, py: Python<'_>) -> Field {
        let planner = self.read();
        let origin = Self::origin_point(&planner);
        Field::of(py, planner.field(), origin)
    }

    #[getter]
    fn vehicle(&self) -> Vehicle {
        Vehicle::of(&self.read().world().vehicle)
    }

    #[getter]
    fn resolution(&self) -> Real {
        self.read().grid().spec().resolution_m()
    }

    /// Lower-left corner of cell (0, 0), in the caller's frame.
    #[getter]
    fn origin(&self) -> (Real, Real) {
        let o = Self::origin_point(&self.read());
        (o.x, o.y)
    }

    /// `(rows, columns)`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        let planner = self.read();
        let spec = planner.grid().spec();
        (spec.height(), spec.width())
    }

    /// The planner settings, as the RON `planner` section holds them.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.read().world().scenario.planner)
    }

    /// Seconds the field took to build.
    #[getter]
    fn field_time_s(&self) -> Real {
        self.read().field_time_s()
    }

    fn __repr__(&self) -> String {
        let planner = self.read();
        let spec = planner.grid().spec();
        format!(
            "Planner({} x {} cells of {} m, vehicle {:?})",
            spec.height(),
            spec.width(),
            spec.resolution_m(),
            planner.world().vehicle.name()
        )
    }
}

impl Planner {
    /// The map's origin in the caller's frame: as given for an array, else
    /// the working origin moved back.
    fn origin_point(planner: &pipeline::Planner<'static>) -> kinopath::vehicle_model::Point2 {
        let world = planner.world();
        match world.scenario.map {
            kinopath::MapSource::Grid { origin, .. } => kinopath::vehicle_model::Point2::new(origin[0], origin[1]),
            _ => world.map.frame.point_to_input(world.map.grid.spec().origin()),
        }
    }
}
