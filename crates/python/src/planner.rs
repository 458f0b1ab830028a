//! `Planner`: a map of the caller's array with its field built once.
//!
//! The planner sits behind a lock that queries share and `update` takes
//! alone. The lock is taken only with the GIL released and let go before
//! the GIL is taken again, so a thread waiting for it never holds the GIL
//! that the holder needs; what never changes (the map's geometry, the
//! vehicle, the settings) is kept beside it, read without the lock.

use crate::arrays::{Occupancy, check_size, point, pose};
use crate::errors::{PlanningError, invalid, pipeline_error, scenario_error};
use crate::field::Field;
use crate::plan::Plan;
use crate::scenario::Scenario;
use crate::settings::{planner_settings, to_py};
use crate::vehicle::Vehicle;
use kinopath::grid::GridSpec;
use kinopath::vehicle_model::{Pose2, Real};
use kinopath::{PlannerSettings, World, pipeline};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{PoisonError, RwLock};

/// A map with its Voronoi field, planned on many times.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct Planner {
    /// Queries read it together; `update` writes it.
    inner: RwLock<pipeline::Planner<'static>>,
    /// The map's geometry, with its origin in the caller's frame.
    spec: GridSpec,
    vehicle: Vehicle,
    settings: PlannerSettings,
    field_time_s: Real,
}

/// Why `update` failed, told once the GIL is back.
enum UpdateError {
    Scenario(kinopath::ScenarioError),
    Pipeline(pipeline::PipelineError),
}

impl Planner {
    fn build(py: Python<'_>, world: World) -> PyResult<Self> {
        let grid = *world.map.grid.spec();
        let spec = GridSpec::new(world.input_origin(), grid.resolution_m(), grid.width(), grid.height())
            .map_err(|e| PlanningError::new_err(format!("the map's geometry: {e}")))?;
        let (vehicle, settings) = (Vehicle::of(&world.vehicle), world.scenario.planner.clone());
        let planner = py.detach(|| pipeline::Planner::owned(world)).map_err(|e| pipeline_error(&e))?;
        let field_time_s = planner.field_time_s();
        Ok(Self { inner: RwLock::new(planner), spec, vehicle, settings, field_time_s })
    }
}

#[pymethods]
impl Planner {
    /// A planner over `occupancy` (2-D, bool, uint8 or int8, `[iy, ix]`
    /// with row 0 at `origin`) of cells `resolution` m on a side.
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
        let settings = planner_settings(py, settings, planner)?;
        let (rows, columns) = occupancy.shape();
        check_size(rows, columns, settings.max_grid_cells)?;
        let spec = GridSpec::new(origin, resolution, columns, rows)
            .map_err(|e| invalid("occupancy", &format!("{rows} x {columns} cells"), &e.to_string()))?;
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
            let planner = self.inner.read().unwrap_or_else(PoisonError::into_inner);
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
        let (rows, columns) = occupancy.shape();
        if (rows, columns) != (self.spec.height(), self.spec.width()) {
            return Err(invalid(
                "occupancy",
                &format!("an array of shape ({rows}, {columns})"),
                &format!("must have the map's shape ({}, {})", self.spec.height(), self.spec.width()),
            ));
        }
        let grid = occupancy.to_grid(py, self.spec, self.settings.unknown_space);
        let updated = py.detach(|| {
            let working = {
                let planner = self.inner.read().unwrap_or_else(PoisonError::into_inner);
                planner.world().working_grid(grid).map_err(UpdateError::Scenario)?
            };
            let mut planner = self.inner.write().unwrap_or_else(PoisonError::into_inner);
            planner.update_grid(&working).map_err(UpdateError::Pipeline)
        });
        match updated {
            Ok(stats) => Ok(stats.changed_cells),
            Err(UpdateError::Scenario(e)) => Err(scenario_error(&e)),
            Err(UpdateError::Pipeline(e)) => Err(pipeline_error(&e)),
        }
    }

    /// The map's distance map, GVD and Voronoi field.
    fn field(&self, py: Python<'_>) -> Field {
        let field = py.detach(|| self.inner.read().unwrap_or_else(PoisonError::into_inner).shared_field());
        Field::of(py, &field, self.spec.origin())
    }

    #[getter]
    fn vehicle(&self) -> Vehicle {
        self.vehicle.clone()
    }

    #[getter]
    fn resolution(&self) -> Real {
        self.spec.resolution_m()
    }

    /// Lower-left corner of cell (0, 0), in the caller's frame.
    #[getter]
    fn origin(&self) -> (Real, Real) {
        (self.spec.origin().x, self.spec.origin().y)
    }

    /// `(rows, columns)`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.spec.height(), self.spec.width())
    }

    /// The planner settings, as the RON `planner` section holds them.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.settings)
    }

    /// Seconds the field took to build.
    #[getter]
    fn field_time_s(&self) -> Real {
        self.field_time_s
    }

    fn __repr__(&self) -> String {
        format!(
            "Planner({} x {} cells of {} m, vehicle {:?})",
            self.spec.height(),
            self.spec.width(),
            self.spec.resolution_m(),
            self.vehicle.params.name()
        )
    }
}
