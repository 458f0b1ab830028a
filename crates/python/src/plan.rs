//! `Plan` and `Drive`: one query's result, held as the `plan.json` report
//! (every pose in the input's frame) and handed out as arrays and dicts.

use crate::arrays::rows_array;
use crate::errors::NoPathError;
use crate::settings::to_py;
use crate::vehicle::Vehicle;
use kinopath::World;
use kinopath::pipeline::Outcome;
use kinopath::report::{JsonTracking, PlanJson};
use kinopath::vehicle_model::{Real, VehicleParams};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// Columns of `Plan.path`.
pub(crate) const PATH_COLUMNS: [&str; 4] = ["x", "y", "theta", "reverse"];
/// Columns of `Plan.smoothed`.
pub(crate) const SMOOTHED_COLUMNS: [&str; 5] = ["x", "y", "theta", "reverse", "kappa"];
/// Columns of `Plan.trajectory`.
pub(crate) const TRAJECTORY_COLUMNS: [&str; 8] = ["t", "s", "x", "y", "theta", "kappa", "v", "reverse"];
/// Columns of `Drive.states`.
pub(crate) const DRIVE_COLUMNS: [&str; 7] = ["t", "x", "y", "theta", "v", "steer", "cross_track"];

fn flag(reverse: bool) -> Real {
    if reverse { 1.0 } else { 0.0 }
}

/// One planning query's result.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct Plan {
    report: Arc<PlanJson>,
    vehicle: VehicleParams,
}

impl Plan {
    pub(crate) fn new(world: &World, outcome: &Outcome) -> Self {
        Self { report: Arc::new(PlanJson::new(world, outcome)), vehicle: world.vehicle.clone() }
    }
}

#[pymethods]
impl Plan {
    /// `found`, `drive_missed_goal`, or why no path was found.
    #[getter]
    fn status(&self) -> &'static str {
        self.report.status
    }

    #[getter]
    fn message(&self) -> &str {
        &self.report.message
    }

    /// Whether a path was found.
    #[getter]
    fn found(&self) -> bool {
        !self.report.path.is_empty()
    }

    /// The search's path, N × 4: x, y, theta, reverse.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Real>> {
        rows_array(py, 4, self.report.path.iter().map(|p| vec![p.x, p.y, p.theta, flag(p.reverse)]))
    }

    /// The smoothed path, N × 5: x, y, theta, reverse, kappa.
    #[getter]
    fn smoothed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Real>> {
        rows_array(py, 5, self.report.smoothed.iter().map(|p| vec![p.x, p.y, p.theta, flag(p.reverse), p.kappa]))
    }

    /// The speed profile, N × 8: t, s, x, y, theta, kappa, v, reverse.
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Real>> {
        rows_array(
            py,
            8,
            self.report.trajectory.iter().map(|p| vec![p.t, p.s, p.x, p.y, p.theta, p.kappa, p.v, flag(p.reverse)]),
        )
    }

    /// The simulated drive along the smoothed path.
    #[getter]
    fn drive(&self) -> Option<Drive> {
        self.report.tracking.is_some().then(|| Drive { report: Arc::clone(&self.report), polyline: false })
    }

    /// The simulated drive along the raw polyline.
    #[getter]
    fn polyline_drive(&self) -> Option<Drive> {
        self.report.polyline_tracking.is_some().then(|| Drive { report: Arc::clone(&self.report), polyline: true })
    }

    /// Length of the search's path, m.
    #[getter]
    fn length_m(&self) -> Option<Real> {
        self.report.search.length_m
    }

    /// Indices into `path` where the gear changes.
    #[getter]
    fn cusps(&self) -> Vec<usize> {
        self.report.search.cusps.clone()
    }

    /// Wall time of each stage and the total, s.
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let timings = PyDict::new(py);
        for (name, seconds) in self.report.timings_s.stages() {
            timings.set_item(name, seconds)?;
        }
        timings.set_item("total", self.report.timings_s.total)?;
        Ok(timings)
    }

    /// The search's statistics, as `plan.json` holds them.
    #[getter]
    fn search<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.report.search)
    }

    #[getter]
    fn vehicle(&self) -> Vehicle {
        Vehicle::of(&self.vehicle)
    }

    /// The document `kinopath plan` writes as `plan.json`.
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&*self.report).expect("a report always serialises")
    }

    /// The document as Python data.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &*self.report)
    }

    /// The plan when a path was found; else raises `NoPathError`.
    fn raise_for_status(slf: Bound<'_, Self>) -> PyResult<Bound<'_, Self>> {
        if slf.get().found() {
            return Ok(slf);
        }
        let py = slf.py();
        let err = NoPathError::new_err(format!("{}: {}", slf.get().report.status, slf.get().report.message));
        err.value(py).setattr("plan", &slf)?;
        Err(err)
    }

    fn __repr__(&self) -> String {
        match self.report.search.length_m {
            Some(length) => {
                format!("Plan(status={:?}, {} poses, {length:.2} m)", self.report.status, self.report.path.len())
            }
            None => format!("Plan(status={:?})", self.report.status),
        }
    }
}

/// A simulated drive.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct Drive {
    report: Arc<PlanJson>,
    polyline: bool,
}

impl Drive {
    fn tracking(&self) -> &JsonTracking {
        let t = if self.polyline { &self.report.polyline_tracking } else { &self.report.tracking };
        t.as_ref().expect("a Drive is made only for a drive the report has")
    }
}

#[pymethods]
impl Drive {
    /// The driven states, N × 7: `t`, `x`, `y`, `theta`, `v`, `steer`, `cross_track`.
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Real>> {
        rows_array(
            py,
            7,
            self.tracking().driven.iter().map(|s| vec![s.t, s.x, s.y, s.theta, s.v, s.steer, s.cross_track]),
        )
    }

    /// The drive's metrics, as `plan.json` holds them.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.tracking().metrics)
    }

    #[getter]
    fn reached_goal(&self) -> bool {
        self.tracking().metrics.reached_goal
    }

    fn __repr__(&self) -> String {
        let m = &self.tracking().metrics;
        format!(
            "Drive(reached_goal={}, goal_position_error_m={:.4})",
            if m.reached_goal { "True" } else { "False" },
            m.goal_position_error_m
        )
    }
}
