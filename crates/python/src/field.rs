//! `Field` and `field()`: the distance map, GVD and Voronoi field of an
//! array, as arrays.

use crate::arrays::{Occupancy, cell_array, check_size, point, resolution};
use crate::errors::invalid;
use kinopath::formats::rosmap::UnknownSpace;
use kinopath::grid::{Cell, GridSpec};
use kinopath::scenario::MAX_GRID_CELLS;
use kinopath::vehicle_model::{Point2, Real};
use kinopath::voronoi_field::{FieldConfig, VoronoiField};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

/// The obstacle distance map, the GVD and the Voronoi field of a grid.
#[pyclass(frozen, module = "kinopath")]
pub(crate) struct Field {
    /// `d_O`, m.
    #[pyo3(get)]
    obstacle_distance: Py<PyArray2<f32>>,
    /// `d_V`, m.
    #[pyo3(get)]
    voronoi_distance: Py<PyArray2<f32>>,
    /// The GVD's cells.
    #[pyo3(get)]
    gvd: Py<PyArray2<bool>>,
    /// `ρ_V` in [0, 1].
    #[pyo3(get)]
    values: Py<PyArray2<f32>>,
    /// Side of a cell, m.
    #[pyo3(get)]
    resolution: Real,
    /// Lower-left corner of cell (0, 0), in the caller's frame.
    #[pyo3(get)]
    origin: (Real, Real),
    /// Fall-off α, m.
    #[pyo3(get)]
    alpha_m: Real,
    /// Range `d_O^max`, m.
    #[pyo3(get)]
    d_o_max_m: Real,
}

impl Field {
    /// The arrays of `field`, whose grid's origin is `origin` in the caller's frame.
    pub(crate) fn of(py: Python<'_>, field: &VoronoiField, origin: Point2) -> Self {
        let spec = *field.spec();
        let (voronoi, gvd) = py.detach(|| {
            let gvd = Array2::from_shape_fn((spec.height(), spec.width()), |(iy, ix)| field.is_gvd(Cell { ix, iy }));
            (field.voronoi_distances(), gvd)
        });
        Self {
            obstacle_distance: cell_array(py, &spec, field.obstacle_distances()).unbind(),
            voronoi_distance: Array2::from_shape_vec((spec.height(), spec.width()), voronoi)
                .expect("a per-cell array has one value a cell")
                .into_pyarray(py)
                .unbind(),
            gvd: gvd.into_pyarray(py).unbind(),
            values: cell_array(py, &spec, field.field_values()).unbind(),
            resolution: spec.resolution_m(),
            origin: (origin.x, origin.y),
            alpha_m: field.config().alpha_m,
            d_o_max_m: field.config().d_o_max_m,
        }
    }
}

#[pymethods]
impl Field {
    /// `(rows, columns)`.
    #[getter]
    fn shape(&self, py: Python<'_>) -> (usize, usize) {
        use numpy::PyUntypedArrayMethods;
        let shape = self.values.bind(py).shape();
        (shape[0], shape[1])
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let (rows, columns) = self.shape(py);
        format!(
            "Field({rows} x {columns} cells of {} m, alpha_m={}, d_o_max_m={})",
            self.resolution, self.alpha_m, self.d_o_max_m
        )
    }
}

/// The field of an occupancy array (nonzero occupied, `[iy, ix]`, row 0 at
/// `origin`); unset parameters are a map alone's defaults.
#[pyfunction]
#[pyo3(signature = (occupancy, resolution, origin = None, *, alpha_m = None, d_o_max_m = None, unknown_space = "Blocked"))]
pub(crate) fn field(
    py: Python<'_>,
    occupancy: &Bound<'_, PyAny>,
    resolution: Real,
    origin: Option<&Bound<'_, PyAny>>,
    alpha_m: Option<Real>,
    d_o_max_m: Option<Real>,
    unknown_space: &str,
) -> PyResult<Field> {
    let occupancy = Occupancy::extract(occupancy)?;
    let resolution = self::resolution(resolution)?;
    let origin = origin.filter(|o| !o.is_none()).map(|o| point("origin", o)).transpose()?.unwrap_or_default();
    let defaults = FieldConfig::default();
    let config = FieldConfig::new(alpha_m.unwrap_or(defaults.alpha_m), d_o_max_m.unwrap_or(defaults.d_o_max_m));
    config.validate().map_err(|e| crate::errors::ScenarioError::new_err(format!("field: {e}")))?;
    let (rows, columns) = occupancy.shape();
    check_size(rows, columns, MAX_GRID_CELLS)?;
    let spec = GridSpec::new(origin, resolution, columns, rows)
        .map_err(|e| invalid("occupancy", &format!("{rows} x {columns} cells"), &e.to_string()))?;
    // Its variants' names, as the RON `planner` section spells them.
    let unknown: UnknownSpace = serde_json::from_value(unknown_space.into())
        .map_err(|e| crate::errors::ScenarioError::new_err(format!("unknown_space: {e}")))?;
    let grid = occupancy.to_grid(py, spec, unknown);
    let built = py
        .detach(|| VoronoiField::build(&grid, &config))
        .map_err(|e| crate::errors::ScenarioError::new_err(format!("field: {e}")))?;
    Ok(Field::of(py, &built, origin))
}
