//! Settings in and reports out as Python dicts, through JSON: a dict
//! mirrors the RON `planner` section (the same keys, nested sections as
//! dicts, enum variants as their names), a report is what `plan.json`
//! holds.

use crate::errors::ScenarioError;
use crate::errors::invalid;
use kinopath::PlannerSettings;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// `value` (a dict of plain data) read as `T`; an error names the field
/// under `what` (`planner.search.heading_bins`) and what is wrong with it.
pub(crate) fn from_py<T: DeserializeOwned>(what: &str, value: &Bound<'_, PyAny>) -> PyResult<T> {
    let py = value.py();
    let plain = plain(value, what)?;
    let text: String = py.import("json")?.call_method1("dumps", (plain,))?.extract()?;
    let mut deserializer = serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { what.to_owned() } else { format!("{what}.{path}") };
        ScenarioError::new_err(format!("{field}: {}", without_position(e.inner())))
    })
}

/// `value` as JSON's plain data, field by field: NumPy scalars and arrays
/// become Python numbers and lists, a mapping a dict; a number that is not
/// finite, or a value of no JSON type, is an error naming `path`.
fn plain<'py>(value: &Bound<'py, PyAny>, path: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = value.py();
    if value.is_none()
        || value.is_instance_of::<PyBool>()
        || value.is_instance_of::<PyInt>()
        || value.is_instance_of::<PyString>()
    {
        return Ok(value.clone());
    }
    if let Ok(number) = value.cast::<PyFloat>() {
        let v = number.value();
        return if v.is_finite() {
            Ok(value.clone())
        } else {
            Err(invalid(path, &format!("{v:?}"), "must be a finite number"))
        };
    }
    let numpy = py.import("numpy")?;
    if value.is_instance(&numpy.getattr("generic")?)? || value.is_instance(&numpy.getattr("ndarray")?)? {
        return plain(&value.call_method0("tolist")?, path);
    }
    if let Ok(mapping) = value.cast::<PyMapping>() {
        let dict = PyDict::new(py);
        for item in mapping.items()?.iter() {
            let (key, item): (Bound<'py, PyAny>, Bound<'py, PyAny>) = item.extract()?;
            let Ok(name) = key.extract::<String>() else {
                return Err(invalid(path, &key.repr()?.to_string(), "has a key that is not a string"));
            };
            dict.set_item(&name, plain(&item, &format!("{path}.{name}"))?)?;
        }
        return Ok(dict.into_any());
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let list = PyList::empty(py);
        for (i, item) in value.try_iter()?.enumerate() {
            list.append(plain(&item?, &format!("{path}[{i}]"))?)?;
        }
        return Ok(list.into_any());
    }
    let type_name = value.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
    Err(invalid(path, &format!("a {type_name}"), "must be a number, a string, a bool, None, a list or a dict"))
}

/// `serde_json`'s message without its "at line 1 column N": the text was
/// made here, not by the caller.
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
    py: Python<'_>,
    settings: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
) -> PyResult<PlannerSettings> {
    let merged = PyDict::new(py);
    if let Some(settings) = settings.filter(|s| !s.is_none()) {
        let mapping = settings
            .cast::<PyMapping>()
            .map_err(|_| ScenarioError::new_err("settings: must be a dict mirroring the RON `planner` section"))?;
        merged.update(mapping)?;
    }
    if let Some(keywords) = keywords {
        merged.update(keywords.as_mapping())?;
    }
    let planner: PlannerSettings = from_py("planner", merged.as_any())?;
    planner.validate().map_err(|e| crate::errors::scenario_error(&e))?;
    Ok(planner)
}
