//! `Scenario` (a loaded, validated world), `load` and the one-shot `plan`.

use crate::arrays::{grid_array, pose, pose_tuple};
use crate::errors::{ScenarioError, load_error, pipeline_error};
use crate::plan::Plan;
use crate::settings::to_py;
use crate::vehicle::Vehicle;
use kinopath::vehicle_model::Real;
use kinopath::{LoadOptions, PlannerPreset, World, pipeline};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// A scenario loaded and validated: its map rasterised, poses, vehicle and
/// planner settings.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct Scenario {
    pub(crate) world: Arc<World>,
}

#[pymethods]
impl Scenario {
    #[getter]
    fn name(&self) -> &str {
        &self.world.scenario.name
    }

    /// The start pose, in the input's frame.
    #[getter]
    fn start(&self) -> (Real, Real, Real) {
        pose_tuple(&self.world.scenario.start)
    }

    /// The goal pose, in the input's frame.
    #[getter]
    fn goal(&self) -> (Real, Real, Real) {
        pose_tuple(&self.world.scenario.goal)
    }

    #[getter]
    fn vehicle(&self) -> Vehicle {
        Vehicle::of(&self.world.vehicle)
    }

    /// The grid planned on (after the margin), `[iy, ix]`, row 0 at `origin`.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        grid_array(py, &self.world.map.grid)
    }

    /// Side of a cell, m.
    #[getter]
    fn resolution(&self) -> Real {
        self.world.map.grid.spec().resolution_m()
    }

    /// Lower-left corner of cell (0, 0), in the input's frame.
    #[getter]
    fn origin(&self) -> (Real, Real) {
        let o = self.world.input_origin();
        (o.x, o.y)
    }

    /// The planner settings, as the RON `planner` section holds them.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.world.scenario.planner)
    }

    /// The scenario as RON, as a scenario file holds it.
    fn to_ron(&self) -> String {
        self.world.scenario.to_ron()
    }

    fn __repr__(&self) -> String {
        let spec = self.world.map.grid.spec();
        format!(
            "Scenario({:?}, {} x {} cells of {} m, vehicle {:?})",
            self.world.scenario.name,
            spec.width(),
            spec.height(),
            spec.resolution_m(),
            self.world.vehicle.name()
        )
    }
}

/// Loads any source the CLI takes; `start`, `goal`, `vehicle` and `preset`
/// replace the scenario's.
#[pyfunction]
#[pyo3(signature = (source, *, start = None, goal = None, vehicle = None, preset = None))]
pub(crate) fn load(
    py: Python<'_>,
    source: &Bound<'_, PyAny>,
    start: Option<&Bound<'_, PyAny>>,
    goal: Option<&Bound<'_, PyAny>>,
    vehicle: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
) -> PyResult<Scenario> {
    let source: std::path::PathBuf = py.import("os")?.call_method1("fspath", (source,))?.extract()?;
    let source = source.to_str().ok_or_else(|| ScenarioError::new_err("source: must be valid UTF-8"))?.to_owned();
    let mut options = LoadOptions::default();
    if let Some(start) = start.filter(|s| !s.is_none()) {
        options = options.with_start(pose("start", start)?);
    }
    if let Some(goal) = goal.filter(|g| !g.is_none()) {
        options = options.with_goal(pose("goal", goal)?);
    }
    if let Some(vehicle) = vehicle.filter(|v| !v.is_none()) {
        options = options.with_vehicle(Vehicle::from_arg(vehicle)?.choice());
    }
    if let Some(name) = preset {
        let preset = PlannerPreset::from_name(name).ok_or_else(|| {
            ScenarioError::new_err(format!("preset: unknown preset `{name}`; expected {}", PlannerPreset::names()))
        })?;
        options = options.with_preset(preset);
    }
    let world = py.detach(|| kinopath::load_world(&source, &options)).map_err(|e| load_error(&e))?;
    Ok(Scenario { world: Arc::new(world) })
}

/// Plans a scenario once; a path or name is loaded first.
#[pyfunction]
#[pyo3(signature = (scenario, **load_options))]
pub(crate) fn plan(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    load_options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Plan> {
    let world = if let Ok(loaded) = scenario.cast::<Scenario>() {
        if load_options.is_some_and(|o| !o.is_empty()) {
            return Err(ScenarioError::new_err(
                "plan: load options apply to a source to load, not to a Scenario already loaded",
            ));
        }
        Arc::clone(&loaded.get().world)
    } else {
        let load = py.import("kinopath")?.getattr("load")?;
        let loaded = load.call((scenario,), load_options)?;
        Arc::clone(&loaded.cast::<Scenario>()?.get().world)
    };
    let outcome = py.detach(|| pipeline::run(&world)).map_err(|e| pipeline_error(&e))?;
    Ok(Plan::new(&world, &outcome))
}
