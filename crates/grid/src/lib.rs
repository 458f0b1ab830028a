#![doc = include_str!("../README.md")]
//!
//! # Contents
//!
//! A [`GridSpec`] maps world metres to [`Cell`]s; an [`OccupancyGrid`] holds one
//! bit per cell and rasterises polygons, rectangles, segments and circles with an
//! [`Outline`]; [`CoarseOccupancy`] summarises it in 8 × 8 blocks for fast
//! scans; [`bresenham_line`] walks the cells of a segment.
//!
//! Cell `(0, 0)` has its lower-left corner at the grid origin; `ix` grows with x
//! and `iy` (the row) grows with y. Out-of-range queries return `None`.
//!
//! **Naming.** A method that takes a cell takes a [`Cell`] (`usize` indices),
//! and one that takes signed `i64` indices, for arithmetic that may step off
//! the grid, says so with `_signed` ([`GridSpec::cell_signed`],
//! [`OccupancyGrid::get_signed`], [`OccupancyGrid::fill_span_signed`]); world
//! points are [`Point2`]s in metres, mapped to their cell by
//! [`GridSpec::cell_of`], and row-major indices by [`GridSpec::index_of`] and
//! [`GridSpec::cell_at_index`]; every length is a [`Real`] in metres.

// Tests compare floats exactly where exactness is the property (round trips, determinism).
#![cfg_attr(test, allow(clippy::float_cmp))]

mod bresenham;
mod coarse;
mod occupancy;
mod raster;
mod spec;

pub use bresenham::{BresenhamLine, bresenham_line};
pub use coarse::CoarseOccupancy;
pub use occupancy::{OccupancyGrid, Row, set_bits};
pub use raster::Outline;
pub use spec::{Cell, GridSpec};

/// The geometry types this crate's API takes, from `kinopath-vehicle-model`.
pub use kinopath_vehicle_model::{Point2, Real};

/// Why a grid could not be made or an obstacle could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// The resolution is not finite and positive.
    #[error("grid resolution_m = {0} is invalid: must be finite and > 0")]
    InvalidResolution(Real),
    /// The origin is not finite.
    #[error("grid origin ({x}, {y}) is invalid: both coordinates must be finite")]
    InvalidOrigin {
        /// x of the origin given, m.
        x: Real,
        /// y of the origin given, m.
        y: Real,
    },
    /// Width × height does not fit in memory's index type.
    #[error("grid of {width} x {height} cells is too large to index")]
    TooLarge {
        /// Cells along x.
        width: usize,
        /// Cells along y.
        height: usize,
    },
    /// Bounds that are empty, inverted or not finite.
    #[error("grid bounds [{min_x}, {max_x}] x [{min_y}, {max_y}] are invalid: need finite min < max")]
    InvalidBounds {
        /// Lower x bound, m.
        min_x: Real,
        /// Lower y bound, m.
        min_y: Real,
        /// Upper x bound, m.
        max_x: Real,
        /// Upper y bound, m.
        max_y: Real,
    },
    /// A polygon with fewer than three vertices.
    #[error("polygon has {0} vertices; a polygon needs at least 3")]
    TooFewVertices(usize),
    /// A coordinate of an obstacle that is NaN or infinite.
    #[error("obstacle coordinate {0} is not finite")]
    NonFiniteCoordinate(Real),
    /// A circle radius that is negative or not finite.
    #[error("circle radius_m = {0} is invalid: must be finite and >= 0")]
    InvalidRadius(Real),
    /// A padding margin that is negative or not finite.
    #[error("margin_m = {0} is invalid: must be finite and >= 0")]
    InvalidMargin(Real),
    /// Cell data whose length does not match the grid.
    #[error("cell data has {got} entries but the grid has {expected} cells")]
    CellCountMismatch {
        /// Cells in the grid.
        expected: usize,
        /// Entries given.
        got: usize,
    },
}
