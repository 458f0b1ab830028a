//! NumPy in and out: occupancy arrays to grids (read in place, never
//! copied or changed), poses from any sequence of three numbers, and the
//! per-cell and per-pose arrays handed back.

use crate::errors::{invalid, scenario_error};
use kinopath::formats::rosmap::{UnknownSpace, message_cell_blocks};
use kinopath::grid::{Cell, GridSpec, OccupancyGrid};
use kinopath::scenario::COORDINATE_LIMIT_M;
use kinopath::scenario::{check_cell_side, check_pose};
use kinopath::vehicle_model::{Point2, Pose2, Real};
use kinopath::voronoi_field::VoronoiField;
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{IntoPyArray, PyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString};

/// A pose from `(x, y, theta)`: any sequence of three numbers, checked as
/// the facade checks a scenario's poses (the error names `field.x`, …).
pub(crate) fn pose(field: &str, value: &Bound<'_, PyAny>) -> PyResult<Pose2> {
    let numbers: Vec<Real> = numbers(value).map_err(|_| {
        invalid(field, &short_repr(value), "must be a sequence of three numbers (x, y, theta), m and rad")
    })?;
    let [x, y, theta] = numbers[..] else {
        return Err(invalid(
            field,
            &short_repr(value),
            &format!("must have three numbers (x, y, theta), not {}", numbers.len()),
        ));
    };
    let pose = Pose2::new(x, y, theta);
    check_pose(field, &pose).map_err(|e| scenario_error(&e))?;
    Ok(pose)
}

/// The numbers of a sequence (a tuple, a list, a 1-D array); a string or
/// bytes, which are sequences too, is not one.
fn numbers(value: &Bound<'_, PyAny>) -> PyResult<Vec<Real>> {
    if value.is_instance_of::<PyString>() || value.is_instance_of::<PyBytes>() {
        return Err(pyo3::exceptions::PyTypeError::new_err("a string is not a sequence of numbers"));
    }
    value.extract()
}

/// A pose as Python's `(x, y, theta)`.
pub(crate) fn pose_tuple(pose: &Pose2) -> (Real, Real, Real) {
    (pose.x(), pose.y(), pose.theta())
}

/// A point from `(x, y)`, finite.
pub(crate) fn point(field: &str, value: &Bound<'_, PyAny>) -> PyResult<Point2> {
    let numbers: Vec<Real> = numbers(value)
        .map_err(|_| invalid(field, &short_repr(value), "must be a sequence of two numbers (x, y), m"))?;
    let near = |v: Real| v.abs() <= COORDINATE_LIMIT_M;
    match numbers[..] {
        [x, y] if near(x) && near(y) => Ok(Point2::new(x, y)),
        [x, y] => Err(invalid(field, &format!("({x:?}, {y:?})"), "must be finite and within ±1e10 m")),
        _ => Err(invalid(field, &short_repr(value), &format!("must have two numbers (x, y), not {}", numbers.len()))),
    }
}

/// A resolution, checked as a map file's cell side is.
pub(crate) fn resolution(value: Real) -> PyResult<Real> {
    check_cell_side("resolution", value).map_err(|e| scenario_error(&e))?;
    Ok(value)
}

/// Checks that a `rows × columns` map fits the field (each side at most
/// `VoronoiField::MAX_SIDE`) and `max_cells`, before any cell is allocated.
pub(crate) fn check_size(rows: usize, columns: usize, max_cells: usize) -> PyResult<()> {
    let side = VoronoiField::MAX_SIDE;
    let shape = format!("an array of shape ({rows}, {columns})");
    if rows > side || columns > side {
        return Err(invalid("occupancy", &shape, &format!("must be at most {side} cells a side")));
    }
    if rows * columns > max_cells {
        return Err(invalid(
            "occupancy",
            &shape,
            &format!("has {} cells, more than planner.max_grid_cells = {max_cells}", rows * columns),
        ));
    }
    Ok(())
}

fn short_repr(value: &Bound<'_, PyAny>) -> String {
    let text = value.repr().map_or_else(|_| "<unprintable>".to_owned(), |r| r.to_string());
    if text.chars().count() > 60 { format!("{}…", text.chars().take(60).collect::<String>()) } else { text }
}

/// An occupancy array, read where it lies: 2-D, `bool` or `uint8`
/// (nonzero occupied), or `int8` as a ROS `nav_msgs/OccupancyGrid`'s data
/// (percent, -1 unknown).
pub(crate) enum Occupancy<'py> {
    Byte(numpy::PyReadonlyArray2<'py, u8>),
    Ros(numpy::PyReadonlyArray2<'py, i8>),
}

impl<'py> Occupancy<'py> {
    /// Checks `value`'s type, dimensions and dtype; the error names
    /// `occupancy` and what it got.
    pub(crate) fn extract(value: &Bound<'py, PyAny>) -> PyResult<Self> {
        // A list of rows becomes an array (a copy); an array is read in place.
        let converted;
        let value = if value.cast::<PyUntypedArray>().is_ok() {
            value
        } else {
            let type_name = value.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
            converted = value.py().import("numpy")?.call_method1("asarray", (value,)).map_err(|_| {
                invalid("occupancy", &format!("a {type_name}"), "must be a 2-D array of bool, uint8 or int8")
            })?;
            &converted
        };
        let array = value.cast::<PyUntypedArray>()?;
        if array.ndim() != 2 {
            return Err(invalid(
                "occupancy",
                &format!("an array of shape {:?}", array.shape()),
                "must be 2-D, indexed [row, column] with row 0 at the origin",
            ));
        }
        let dtype = array.dtype();
        let (rows, columns) = (array.shape()[0], array.shape()[1]);
        if rows == 0 || columns == 0 {
            return Err(invalid(
                "occupancy",
                &format!("an array of shape ({rows}, {columns})"),
                "must have at least one cell",
            ));
        }
        if value.extract::<numpy::PyReadonlyArray2<'py, bool>>().is_ok() {
            // Read as bytes, nonzero occupied: a numpy bool may hold any
            // byte (`array.view(np.bool_)`), which a Rust `bool` may not.
            let bytes = value.call_method1("view", ("u1",))?;
            return Ok(Occupancy::Byte(bytes.extract()?));
        }
        if let Ok(a) = value.extract::<numpy::PyReadonlyArray2<'py, u8>>() {
            return Ok(Occupancy::Byte(a));
        }
        if let Ok(a) = value.extract::<numpy::PyReadonlyArray2<'py, i8>>() {
            return Ok(Occupancy::Ros(a));
        }
        let name = dtype.str().map_or_else(|_| "?".to_owned(), |s| s.to_string());
        Err(invalid(
            "occupancy",
            &format!("an array of dtype {name}"),
            "must be of dtype bool or uint8 (nonzero is occupied), or int8 (a ROS OccupancyGrid's percent, -1 unknown); \
             convert with a comparison such as `array > 0`",
        ))
    }

    /// `(rows, columns)`.
    pub(crate) fn shape(&self) -> (usize, usize) {
        let shape = match self {
            Occupancy::Byte(a) => a.shape().to_vec(),
            Occupancy::Ros(a) => a.shape().to_vec(),
        };
        (shape[0], shape[1])
    }

    /// The grid of the array's cells over `spec`, built with the GIL
    /// released; `unknown` says what a ROS array's unknown cells are.
    pub(crate) fn to_grid(&self, py: Python<'_>, spec: GridSpec, unknown: UnknownSpace) -> OccupancyGrid {
        match self {
            Occupancy::Byte(a) => {
                let view = a.as_array();
                py.detach(|| rasterise(&view, spec, |&b| b != 0))
            }
            Occupancy::Ros(a) => {
                let view = a.as_array();
                py.detach(|| rasterise(&view, spec, |&v| message_cell_blocks(v, unknown)))
            }
        }
    }
}

/// The grid with `occupied(view[iy, ix])` set, row spans at a time.
fn rasterise<T>(view: &ArrayView2<'_, T>, spec: GridSpec, occupied: impl Fn(&T) -> bool) -> OccupancyGrid {
    let mut grid = OccupancyGrid::new_free(spec);
    for (iy, row) in view.rows().into_iter().enumerate() {
        let mut run: Option<usize> = None;
        for (ix, value) in row.iter().enumerate() {
            match (occupied(value), run) {
                (true, None) => run = Some(ix),
                (false, Some(start)) => {
                    grid.fill_span_signed(iy as i64, start as i64, ix as i64 - 1);
                    run = None;
                }
                _ => {}
            }
        }
        if let Some(start) = run {
            grid.fill_span_signed(iy as i64, start as i64, row.len() as i64 - 1);
        }
    }
    grid
}

/// The grid as an H × W bool array, `[iy, ix]`.
pub(crate) fn grid_array<'py>(py: Python<'py>, grid: &OccupancyGrid) -> Bound<'py, PyArray2<bool>> {
    let spec = grid.spec();
    let cells = Array2::from_shape_fn((spec.height(), spec.width()), |(iy, ix)| grid.is_occupied(Cell { ix, iy }));
    cells.into_pyarray(py)
}

/// A row-major per-cell slice as an H × W array.
pub(crate) fn cell_array<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    spec: &GridSpec,
    values: &[T],
) -> Bound<'py, PyArray2<T>> {
    Array2::from_shape_vec((spec.height(), spec.width()), values.to_vec())
        .expect("a per-cell array has one value a cell")
        .into_pyarray(py)
}

/// Rows of `columns` numbers as an N × `columns` float array.
pub(crate) fn rows_array(
    py: Python<'_>,
    columns: usize,
    rows: impl Iterator<Item = Vec<Real>>,
) -> Bound<'_, PyArray2<Real>> {
    let flat: Vec<Real> = rows.flatten().collect();
    Array2::from_shape_vec((flat.len() / columns, columns), flat)
        .expect("every row has the same columns")
        .into_pyarray(py)
}
