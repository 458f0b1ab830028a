//! Settings in and reports out as Python dicts, through JSON: a dict
//! mirrors the RON `planner` section (the same keys, nested sections as
//! dicts, enum variants as their names), a report is what `plan.json`
//! holds.

use crate::errors::ScenarioError;
use kinopath::PlannerSettings;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// `value` (a dict of plain data) read as `T`; the error names `what`.
pub(crate) fn from_py<T: DeserializeOwned>(what: &str, value: &Bound<'_, PyAny>) -> PyResult<T> {
    let json = value.py().import("json")?;
    let kwargs = PyDict::new(value.py());
    kwargs.set_item("allow_nan", false)?;
    let text = json
        .call_method("dumps", (value,), Some(&kwargs))
        .map_err(|e| ScenarioError::new_err(format!("{what}: {}", e.value(value.py()))))?;
    let text: String = text.extract()?;
    serde_json::from_str(&text).map_err(|e| ScenarioError::new_err(format!("{what}: {}", without_position(&e))))
}

/// `serde_json`'s message without its "at line 1 column N": the text was made
/// here, not by the caller.
fn without_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    text.rsplit_once(" at line ").map_or(text.clone(), |(message, _)| message.to_owned())
}

/// `value` as Python data (dicts, lists, numbers, strings).
pub(crate) fn to_py<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).expect("reports and settings always serialise");
    py.import("json")?.call_method1("loads", (text,))
}

/// The planner settings from a dict and keyword arguments (a keyword wins),
/// validated as a scenario's are.
pub(crate) fn planner_settings(
    settings: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
) -> PyResult<PlannerSettings> {
    let py = keywords.map_or_else(|| settings.map(Bound::py), |k| Some(k.py()));
    let Some(py) = py else { return Ok(PlannerSettings::default()) };
    let merged = PyDict::new(py);
    if let Some(settings) = settings.filter(|s| !s.is_none()) {
        let dict = settings
            .cast::<PyDict>()
            .map_err(|_| ScenarioError::new_err("settings: must be a dict mirroring the RON `planner` section"))?;
        merged.update(dict.as_mapping())?;
    }
    if let Some(keywords) = keywords {
        merged.update(keywords.as_mapping())?;
    }
    let planner: PlannerSettings = from_py("planner", merged.as_any())?;
    planner.validate().map_err(|e| crate::errors::scenario_error(&e))?;
    Ok(planner)
}
