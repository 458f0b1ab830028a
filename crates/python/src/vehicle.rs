//! `Vehicle`: a preset or a custom specification, validated by
//! vehicle-model.

use crate::errors::{ScenarioError, invalid, scenario_error};
use crate::settings::{from_py, to_py};
use kinopath::VehicleChoice;
use kinopath::scenario::check_pose;
use kinopath::vehicle_model::{Footprint, Pose2, Real, VehicleParams, VehicleSpec};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A validated vehicle.
#[pyclass(frozen, module = "kinopath")]
#[derive(Clone)]
pub(crate) struct Vehicle {
    pub(crate) params: VehicleParams,
    /// Whether it is a preset as given (a scenario names it), not a custom
    /// specification.
    pub(crate) preset: bool,
}

impl Vehicle {
    pub(crate) fn of(params: &VehicleParams) -> Self {
        let preset = VehicleParams::preset(params.name()).is_ok_and(|p| p.spec() == params.spec());
        Self { params: params.clone(), preset }
    }

    /// The scenario's vehicle: the preset's name, or the specification.
    pub(crate) fn choice(&self) -> VehicleChoice {
        if self.preset {
            VehicleChoice::Preset(self.params.name().to_owned())
        } else {
            VehicleChoice::Custom(self.params.spec().clone())
        }
    }

    /// A vehicle given as a preset's name or a `Vehicle`.
    pub(crate) fn from_arg(value: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(vehicle) = value.cast::<Vehicle>() {
            return Ok(vehicle.get().clone());
        }
        let name: String = value.extract().map_err(|_| {
            invalid(
                "vehicle",
                &value.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
                "must be a preset's name or a Vehicle",
            )
        })?;
        preset(&name)
    }
}

/// The preset `name`.
pub(crate) fn preset(name: &str) -> PyResult<Vehicle> {
    let params = VehicleParams::preset(name).map_err(|e| ScenarioError::new_err(format!("vehicle: {e}")))?;
    Ok(Vehicle { params, preset: true })
}

#[pymethods]
impl Vehicle {
    /// `Vehicle("tpcap")`, a preset; with keyword arguments a custom vehicle
    /// (every field of the specification) or a preset with some fields
    /// replaced.
    #[new]
    #[pyo3(signature = (preset = None, /, **fields))]
    fn new(preset: Option<&str>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let base = preset.map(self::preset).transpose()?;
        let Some(fields) = fields.filter(|f| !f.is_empty()) else {
            return base.ok_or_else(|| {
                ScenarioError::new_err(format!(
                    "vehicle: give a preset ({}) or every field of a custom vehicle",
                    VehicleParams::PRESETS.join(", ")
                ))
            });
        };
        let py = fields.py();
        let merged = PyDict::new(py);
        if let Some(base) = &base {
            merged.update(to_py(py, base.params.spec())?.cast::<PyDict>()?.as_mapping())?;
        }
        merged.update(fields.as_mapping())?;
        let spec: VehicleSpec = from_py("vehicle", merged.as_any())?;
        let params = VehicleParams::new(spec).map_err(|e| ScenarioError::new_err(format!("vehicle: {e}")))?;
        Ok(Vehicle::of(&params))
    }

    /// The preset's name, or `custom`.
    #[getter]
    fn name(&self) -> &str {
        self.params.name()
    }

    /// The fields of the specification, as a RON `Custom(...)` vehicle has them.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, self.params.spec())
    }

    /// Smallest turning radius of the rear-axle centre, m.
    #[getter]
    fn min_turning_radius_m(&self) -> Real {
        self.params.min_turning_radius_m()
    }

    /// Body length, bumper to bumper, m.
    #[getter]
    fn length_m(&self) -> Real {
        Footprint::of(&self.params).length_m()
    }

    /// Body width, m.
    #[getter]
    fn width_m(&self) -> Real {
        self.params.width_m()
    }

    /// The body's corners (4 × 2) at `pose`, anticlockwise from the rear right.
    fn footprint<'py>(&self, py: Python<'py>, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<Real>>> {
        let pose = crate::arrays::pose("pose", pose)?;
        let corners = Footprint::of(&self.params).corners_at(&pose);
        let rows: Vec<Vec<Real>> = corners.iter().map(|c| vec![c.x, c.y]).collect();
        Ok(PyArray2::from_vec2(py, &rows)?)
    }

    /// The corners (N × 4 × 2) at each row (x, y, theta, …) of an N × ≥ 3 array.
    fn footprints<'py>(&self, py: Python<'py>, poses: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray3<Real>>> {
        let array = py.import("numpy")?.call_method1("asarray", (poses, "float64"))?;
        let shape_error = || {
            let shape =
                array.getattr("shape").and_then(|s| s.repr()).map_or_else(|_| "?".to_owned(), |r| r.to_string());
            invalid("poses", &format!("an array of shape {shape}"), "must be N × 3 or wider (x, y, theta, …)")
        };
        let poses: PyReadonlyArray2<'py, Real> = array.extract().map_err(|_| shape_error())?;
        let poses = poses.as_array();
        if poses.ncols() < 3 {
            return Err(shape_error());
        }
        // 64 bytes of corners a pose: refused past what fits in memory
        // rather than aborting on the allocation.
        let mut corners = Vec::new();
        corners.try_reserve_exact(poses.nrows().saturating_mul(8)).map_err(|_| {
            PyMemoryError::new_err(format!("poses: {} poses need more memory than there is", poses.nrows()))
        })?;
        let footprint = Footprint::of(&self.params);
        for (i, row) in poses.rows().into_iter().enumerate() {
            let pose = Pose2::new(row[0], row[1], row[2]);
            check_pose(&format!("poses[{i}]"), &pose).map_err(|e| scenario_error(&e))?;
            corners.extend(footprint.corners_at(&pose).iter().flat_map(|c| [c.x, c.y]));
        }
        let out = Array3::from_shape_vec((poses.nrows(), 4, 2), corners).expect("four corners of two numbers a pose");
        Ok(out.into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        if self.preset {
            format!("Vehicle({:?})", self.params.name())
        } else {
            let s = self.params.spec();
            format!("Vehicle(wheelbase_m={}, width_m={}, …)", s.wheelbase_m, s.width_m)
        }
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Vehicle>().is_ok_and(|o| o.get().params.spec() == self.params.spec())
    }
}
