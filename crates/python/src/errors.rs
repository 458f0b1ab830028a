//! The exceptions: bad input is a `ValueError` (`InputError`, and under it
//! `LoadError` and `ScenarioError`), a fault on valid input a
//! `PlanningError`, a plan without a path a `NoPathError` when asked for
//! one. Each carries the Rust error's own message.

use kinopath::pipeline::PipelineError;
use kinopath::{LoadError as RustLoadError, ScenarioError as RustScenarioError};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(kinopath, InputError, PyValueError, "Bad input; the message names the field and value.");
pyo3::create_exception!(kinopath, LoadError, InputError, "A source that cannot be read or parsed.");
pyo3::create_exception!(kinopath, ScenarioError, InputError, "A field with a bad value.");
pyo3::create_exception!(kinopath, PlanningError, PyRuntimeError, "A stage failed on valid input.");
pyo3::create_exception!(kinopath, NoPathError, PyRuntimeError, "A plan that found no path.");

pub(crate) fn register(py: Python<'_>, m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("LoadError", py.get_type::<LoadError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("PlanningError", py.get_type::<PlanningError>())?;
    m.add("NoPathError", py.get_type::<NoPathError>())?;
    Ok(())
}

/// A bad value of `field`: the facade's wording for a scenario's fields.
pub(crate) fn invalid(field: &str, value: &dyn std::fmt::Display, requirement: &str) -> PyErr {
    scenario_error(&RustScenarioError::InvalidField {
        field: field.to_owned(),
        value: value.to_string(),
        requirement: requirement.to_owned(),
    })
}

pub(crate) fn scenario_error(e: &RustScenarioError) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

pub(crate) fn load_error(e: &RustLoadError) -> PyErr {
    match e {
        // A file that reads but holds a bad value is a bad field, as a
        // scenario built in Python would be.
        RustLoadError::Scenario { .. } => ScenarioError::new_err(e.to_string()),
        // The command line's words name its option; here it is an argument.
        RustLoadError::MissingField { path, which } => LoadError::new_err(format!(
            "{}: a map file (ROS or Moving AI) has no {which} of its own; give one with {which}=",
            path.display()
        )),
        _ => LoadError::new_err(e.to_string()),
    }
}

pub(crate) fn pipeline_error(e: &PipelineError) -> PyErr {
    if e.is_bad_input() { ScenarioError::new_err(e.to_string()) } else { PlanningError::new_err(e.to_string()) }
}
