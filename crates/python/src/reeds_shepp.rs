//! `reeds_shepp()`: the shortest Reeds–Shepp path between two poses.

use crate::arrays::{pose, rows_array};
use crate::errors::invalid;
use kinopath::hybrid_astar::reeds_shepp::{Gear, Path, shortest_path};
use kinopath::vehicle_model::{Pose2, Real};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// A shortest Reeds–Shepp path.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct ReedsSheppPath {
    path: Path,
    start: Pose2,
    radius_m: Real,
    step_m: Real,
}

fn positive(field: &str, value: Real, unit: &str) -> PyResult<Real> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(field, &format!("{value:?}"), &format!("must be finite and > 0 {unit}")))
    }
}

#[pymethods]
impl ReedsSheppPath {
    /// Such as `L+S+R-`.
    #[getter]
    fn word(&self) -> String {
        self.path.word()
    }

    /// Each segment's length, m.
    #[getter]
    fn lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Real>> {
        PyArray1::from_iter(py, self.path.segments.iter().map(|s| s.length_m))
    }

    #[getter]
    fn length_m(&self) -> Real {
        self.path.length_m()
    }

    #[getter]
    fn radius_m(&self) -> Real {
        self.radius_m
    }

    /// Poses every at most `step_m` (the one `reeds_shepp` was given), N × 4.
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Real>> {
        self.sampled(py, self.step_m)
    }

    /// Poses every at most `step_m` metres, N × 4: x, y, theta, reverse.
    fn sample<'py>(&self, py: Python<'py>, step_m: Real) -> PyResult<Bound<'py, PyArray2<Real>>> {
        Ok(self.sampled(py, positive("step_m", step_m, "m")?))
    }

    fn __repr__(&self) -> String {
        format!("ReedsSheppPath({:?}, {:.4} m)", self.path.word(), self.path.length_m())
    }
}

impl ReedsSheppPath {
    fn sampled<'py>(&self, py: Python<'py>, step_m: Real) -> Bound<'py, PyArray2<Real>> {
        let poses = self.path.sample(&self.start, self.radius_m, step_m);
        rows_array(
            py,
            4,
            poses
                .iter()
                .map(|(p, gear)| vec![p.x(), p.y(), p.theta(), if *gear == Gear::Backward { 1.0 } else { 0.0 }]),
        )
    }
}

/// The shortest Reeds–Shepp path from `start` to `goal` for turning radius
/// `radius` m, sampled every at most `step_m`.
#[pyfunction]
#[pyo3(signature = (start, goal, radius, step_m = 0.1))]
pub(crate) fn reeds_shepp(
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    radius: Real,
    step_m: Real,
) -> PyResult<ReedsSheppPath> {
    let (start, goal) = (pose("start", start)?, pose("goal", goal)?);
    let radius_m = positive("radius", radius, "m")?;
    let step_m = positive("step_m", step_m, "m")?;
    let path = shortest_path(&start, &goal, radius_m)
        .ok_or_else(|| invalid("radius", &radius_m, "gives no Reeds–Shepp path between these poses"))?;
    Ok(ReedsSheppPath { path, start, radius_m, step_m })
}
