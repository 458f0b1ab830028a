//! Python bindings of kinopath: the module `kinopath._kinopath`, which the
//! package `kinopath` re-exports. Each Python type wraps the facade's own
//! (`World`, `pipeline::Planner`, `report::PlanJson`, `VoronoiField`,
//! `VehicleParams`, a Reeds–Shepp path); poses and arrays come in and go out
//! in the caller's frame. Planning and field building run with the GIL
//! released.

mod arrays;
mod errors;
mod field;
mod plan;
mod planner;
mod reeds_shepp;
mod scenario;
mod settings;
mod vehicle;

use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The native module.
#[pymodule]
fn _kinopath(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PRESETS", PyTuple::new(py, kinopath::vehicle_model::VehicleParams::PRESETS)?)?;
    m.add("PATH_COLUMNS", PyTuple::new(py, plan::PATH_COLUMNS)?)?;
    m.add("SMOOTHED_COLUMNS", PyTuple::new(py, plan::SMOOTHED_COLUMNS)?)?;
    m.add("TRAJECTORY_COLUMNS", PyTuple::new(py, plan::TRAJECTORY_COLUMNS)?)?;
    m.add("DRIVE_COLUMNS", PyTuple::new(py, plan::DRIVE_COLUMNS)?)?;
    errors::register(py, m)?;
    m.add_class::<vehicle::Vehicle>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<plan::Drive>()?;
    m.add_class::<planner::Planner>()?;
    m.add_class::<field::Field>()?;
    m.add_class::<reeds_shepp::ReedsSheppPath>()?;
    m.add_function(wrap_pyfunction!(scenario::load, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::plan, m)?)?;
    m.add_function(wrap_pyfunction!(field::field, m)?)?;
    m.add_function(wrap_pyfunction!(reeds_shepp::reeds_shepp, m)?)?;
    Ok(())
}
