#![doc = include_str!("../README.md")]
//!
//! # Definitions
//!
//! - `d_O`: the exact Euclidean distance from each cell centre to the nearest
//!   occupied cell centre (Felzenszwalb–Huttenlocher), with the feature
//!   transform (which occupied cell is nearest).
//! - Obstacles are the 8-connected components of occupied cells; the GVD is the
//!   set of free cells whose nearest obstacle differs from a 4-neighbour's, so a
//!   single obstacle's concave corner grows no spur.
//! - `d_V`: the distance to the nearest GVD cell, by the same transform.
//! - `ρ_V = α/(α + d_O) · d_V/(d_O + d_V) · (d_O − d_O^max)²/(d_O^max)²` for
//!   `d_O ≤ d_O^max`, else 0: 1 on obstacles, 0 on the GVD.
//!
//! The result is the same bit for bit on any number of threads.
//!
//! **Naming.** A structure computed from a grid is made by `build(grid)`
//! ([`DistanceMap::build`], [`VoronoiField::build`]), and a quantity has one
//! name on both: [`VoronoiField::obstacle_distances`] and
//! [`DistanceMap::obstacle_distances`] are the same `d_O`. A method ending
//! in `_at` takes a [`Cell`] and reads that cell's value; one ending in
//! `_at_point` takes a world [`Point2`] and interpolates (a [`Sample`]: the
//! value and its gradient); [`VoronoiField::nearest_obstacle_cell`] and
//! [`VoronoiField::nearest_obstacle_point`] are named for what they return,
//! and take the same kind.
//!
//! **Float types.** The per-cell arrays ([`VoronoiField::obstacle_distances`],
//! [`VoronoiField::field_values`], [`VoronoiField::voronoi_distances`],
//! [`DistanceMap::obstacle_distances`]) hold `f32`, for memory; every scalar
//! query (`*_at`, `*_at_point`, [`VoronoiField::cover_bound_m`]) returns
//! [`Real`] (`f64`), the cell's `f32` value widened exactly.
//!
//! **Memory.** The finished field keeps 12.25 bytes per cell
//! ([`VoronoiField::BYTES_PER_CELL`]): `d_O` and `ρ_V` as `f32`, the nearest
//! obstacle cell as `u32`, a GVD bit and a bit of the grid it describes;
//! 12 MB for a 1000 × 1000 grid. `d_V`
//! is computed a band of rows at a time for `ρ_V` and not kept
//! ([`VoronoiField::voronoi_distances`] computes it again, bit for bit, when
//! asked): fewer fresh pages make a fresh build faster. Building needs only
//! small per-thread buffers beyond that (a band of 32 rows): the obstacle
//! labels of the occupied cells borrow the `ρ_V` buffer until `ρ_V` is
//! written, so a rebuild on the same size of grid allocates no per-cell
//! memory. Distances are computed exactly in integers, scaled to metres in `f64`
//! and rounded once to `f32`: a relative error of at most 2⁻²⁴ (6·10⁻⁸), under
//! 0.1 mm for any distance below 1.6 km.
//!
//! **Updates.** [`VoronoiField::update`] brings a field up to date after
//! some cells of its grid changed, computing again only the rows whose
//! values can change, and equals a fresh build bit for bit.
//!
//! **Empty cases.** On a grid without obstacles `d_O` and `d_V` are infinite
//! (not capped) and `ρ_V` is 0 everywhere; on a grid with one obstacle there is
//! no GVD, `d_V` is infinite and its factor is taken as 1; a fully occupied
//! grid has `d_O = 0` and `ρ_V` = 1 everywhere. Empty and 1 × N grids work.

// Tests compare floats exactly where exactness is the property (brute-force equality, determinism).
#![cfg_attr(test, allow(clippy::float_cmp))]

mod edt;
mod field;
mod labels;
mod rect;

pub use field::{FieldTimings, Sample, UpdateStats, VoronoiField};

/// The grid types this crate's API takes, from `kinopath-grid`, so that a
/// grid can be made and drawn on with this crate alone.
pub use kinopath_grid::{Cell, GridError, GridSpec, OccupancyGrid, Outline};
/// The geometry types this crate's API takes, from `kinopath-vehicle-model`.
pub use kinopath_vehicle_model::{Point2, Real, Vector2};

use kinopath_vehicle_model::check::{Invalid, positive};

/// The exact Euclidean distance and feature transform of an occupancy grid on
/// its own, for users who need only that (the [`VoronoiField`] computes it
/// too, with the same values and the same accessors).
#[derive(Clone, Debug)]
pub struct DistanceMap {
    spec: GridSpec,
    obstacle_distance_m: Vec<f32>,
    nearest_obstacle: Vec<u32>,
}

impl DistanceMap {
    /// Distances from every cell centre to the nearest occupied cell centre, on
    /// the current rayon pool, in linear time.
    pub fn build(grid: &OccupancyGrid) -> Result<Self, FieldError> {
        field::check_size(grid)?;
        let spec = *grid.spec();
        let t = edt::transform(edt::Sites::of_grid(grid), spec.resolution_m(), true);
        Ok(Self { spec, obstacle_distance_m: t.distance, nearest_obstacle: t.feature })
    }

    /// The grid geometry the map was built on.
    #[must_use]
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Distance from each cell centre to the nearest occupied cell centre, m,
    /// row-major (`iy * width + ix`); 0 on occupied cells, `f32::INFINITY` on
    /// a grid without obstacles. As [`VoronoiField::obstacle_distances`].
    #[must_use]
    pub fn obstacle_distances(&self) -> &[f32] {
        &self.obstacle_distance_m
    }

    /// `d_O` at a cell, m (infinite on a grid without obstacles, 0 off the
    /// grid). As [`VoronoiField::obstacle_distance_at`].
    #[must_use]
    #[inline]
    pub fn obstacle_distance_at(&self, cell: Cell) -> Real {
        self.spec.index_of(cell).map_or(0.0, |i| Real::from(self.obstacle_distance_m[i]))
    }

    /// The occupied cell nearest to `cell` (its feature), `None` off the grid
    /// or when there is no obstacle. As [`VoronoiField::nearest_obstacle_cell`].
    #[must_use]
    pub fn nearest_obstacle_cell(&self, cell: Cell) -> Option<Cell> {
        let f = self.nearest_obstacle[self.spec.index_of(cell)?];
        (f != edt::NONE).then(|| self.spec.cell_at_index(f as usize)).flatten()
    }
}

/// Why a field could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FieldError {
    /// A configuration value out of range (named as in [`FieldConfig`]).
    #[error("field config {0}")]
    InvalidConfig(#[from] Invalid),
    /// A grid too long on one side for the transform's exact arithmetic.
    #[error("grid of {width} x {height} cells is too long: each side may have at most {max_side} cells")]
    GridTooLarge {
        /// Cells along x.
        width: usize,
        /// Cells along y.
        height: usize,
        /// The limit per side.
        max_side: usize,
    },
    /// A thread count of zero, or more than [`VoronoiField::MAX_THREADS`].
    #[error("threads = {0} is invalid: must be in 1..=1024")]
    InvalidThreads(usize),
    /// The thread pool could not be made.
    #[error("cannot build a thread pool: {0}")]
    ThreadPool(String),
}

/// Parameters of Dolgov's Voronoi field (what they trade: `docs/tuning.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
#[non_exhaustive]
pub struct FieldConfig {
    /// Fall-off rate α of `α / (α + d_O)`, m (> 0); default 2 m.
    pub alpha_m: Real,
    /// Range `d_O^max`, m (> 0): the field is 0 farther from every obstacle;
    /// default 5 m.
    pub d_o_max_m: Real,
}

impl Default for FieldConfig {
    fn default() -> Self {
        Self { alpha_m: 2.0, d_o_max_m: 5.0 }
    }
}

impl FieldConfig {
    /// Range `d_O^max` per metre of vehicle width in [`FieldConfig::for_width`].
    pub const RANGE_PER_WIDTH: Real = 2.5;
    /// Fall-off α per metre of range in [`FieldConfig::for_width`].
    pub const ALPHA_PER_RANGE: Real = 0.4;

    /// A field of fall-off `alpha_m` and range `d_o_max_m` (checked when a
    /// field is built).
    #[must_use]
    pub const fn new(alpha_m: Real, d_o_max_m: Real) -> Self {
        Self { alpha_m, d_o_max_m }
    }

    /// The field for a vehicle `width_m` wide: a range of
    /// [`Self::RANGE_PER_WIDTH`] widths and α [`Self::ALPHA_PER_RANGE`] of it.
    #[must_use]
    pub fn for_width(width_m: Real) -> Self {
        let d_o_max_m = Self::RANGE_PER_WIDTH * width_m;
        Self { alpha_m: Self::ALPHA_PER_RANGE * d_o_max_m, d_o_max_m }
    }

    /// Checks that both parameters are finite and positive.
    pub fn validate(&self) -> Result<(), FieldError> {
        positive("alpha_m", self.alpha_m)?;
        positive("d_o_max_m", self.d_o_max_m)?;
        Ok(())
    }

    /// `ρ_V` from `d_O` and `d_V` (m), Dolgov's equation 1: in the per-cell
    /// arrays' `f32`, since this is what fills [`VoronoiField::field_values`]
    /// (computed in `f64`, rounded once).
    #[must_use]
    #[inline]
    pub fn rho(&self, occupied: bool, d_o_m: f32, d_v_m: f32) -> f32 {
        let (d_o, d_v) = (f64::from(d_o_m), f64::from(d_v_m));
        // Every case is computed and the right one picked, without branches, so
        // a loop over cells vectorises; NaN from a case not picked is harmless.
        // Without a GVD (one obstacle), d_V is infinite and d_V/(d_O + d_V) → 1.
        let share = if d_v.is_finite() { d_v / (d_o + d_v) } else { 1.0 };
        let reach = (d_o - self.d_o_max_m) / self.d_o_max_m;
        let inside = (self.alpha_m / (self.alpha_m + d_o) * share * reach * reach) as f32;
        let free = if d_o > self.d_o_max_m { 0.0 } else { inside };
        if occupied { 1.0 } else { free }
    }
}
