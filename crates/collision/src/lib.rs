#![doc = include_str!("../README.md")]
//!
//! # How the checks work
//!
//! A pose is free when no occupied cell (and no point off the grid) meets the
//! footprint rectangle: exact with respect to the grid
//! ([`OccupancyGrid::convex_polygon_hits`], scanned first on a coarse layer of
//! 8 × 8 cells, [`CoarseOccupancy`], with the same verdict: a footprint at
//! 5 cm cells spans about a hundred rows, of which a nearby obstacle reaches a
//! few). Most poses are far from obstacles,
//! so a disc cover is tried first against the distance map: when every disc is
//! clear by more than a cell diagonal (the distance map measures between cell
//! centres), the body is clear too and the exact test is skipped.
//!
//! A motion is checked with the body grown by a margin `m` (half the sweep
//! step: 5 cm, or a quarter of a cell on coarser grids): the whole swept body,
//! grown by `m`, must meet no occupied cell. Far from obstacles the check
//! strides along the arc by the distance map's clearance bound. Near them it
//! cuts the arc into pieces short enough that every body point's own arc over
//! a piece stays within a sagitta `e` of its chord (1 cm, from the body corner
//! farthest from the turning centre), and tests two convex polygons per piece,
//! one for the body ahead of the rear axle and one for the body behind it:
//! the hull of the slice's two end rectangles, each grown by `m + e`. Every
//! chord lies in the hull of the end rectangles, so the grown hulls hold the
//! swept body grown by `m`, exactly with respect to the grid; a straight piece
//! is swept exactly. On the inside of a turn the hull cuts across the sweep's
//! inward-curving edge, by about 2 cm for a car at full lock (a hull of the
//! whole body would by 10 cm). A full-lock step of the search is three pieces
//! where it was twenty grown rectangles.

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]

use kinopath_grid::CoarseOccupancy;
use kinopath_vehicle_model::DiscCover;
use std::cell::OnceCell;
use std::num::NonZeroUsize;

mod coarse_pass;
mod pose;
mod sweep;
#[cfg(test)]
mod tests;

pub use coarse_pass::FanOut;

// Types this crate's API takes, re-exported so that one dependency is enough.
#[doc(no_inline)]
pub use kinopath_grid::{Cell, GridError, GridSpec, OccupancyGrid, Outline};
#[doc(no_inline)]
pub use kinopath_vehicle_model::{
    Footprint, PlacedPose, Point2, Pose2, Real, VehicleError, VehicleParams, VehicleSpec,
};
#[doc(no_inline)]
pub use kinopath_voronoi_field::{FieldConfig, FieldError, VoronoiField};

/// A motion from `start` along an arc of curvature `kappa` (1/m) for
/// `distance_m` (negative in reverse), as [`CollisionChecker::arc_is_free`]
/// takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcMotion {
    /// The rear-axle pose it starts from.
    pub start: Pose2,
    /// Signed curvature, 1/m.
    pub kappa: Real,
    /// Distance driven, m; negative in reverse.
    pub distance_m: Real,
}

/// A pose motions start from, with what each check of a motion from it
/// finds at its start, found at the first check that needs it and kept for
/// the others ([`CollisionChecker::arc_is_free_from`]): a search checks its
/// every successor from the same pose.
#[derive(Clone, Debug)]
pub struct MotionStart {
    placed: PlacedPose,
    /// Whether the body there certainly meets an obstacle.
    certainly_hits: OnceCell<bool>,
    /// Whether the body there, grown by the sweep's margin, is on the grid.
    on_grid: OnceCell<bool>,
    /// The clearance bound there.
    clearance_m: OnceCell<Real>,
    /// Room about the body's middle there: its clearance less the body's
    /// circumscribed radius and the sweep's margin.
    room_m: OnceCell<Real>,
}

impl MotionStart {
    /// Motions from `pose`.
    #[must_use]
    pub fn new(pose: Pose2) -> Self {
        Self::placed(PlacedPose::new(pose))
    }

    /// Motions from a placed pose.
    #[must_use]
    pub fn placed(placed: PlacedPose) -> Self {
        Self {
            placed,
            certainly_hits: OnceCell::new(),
            on_grid: OnceCell::new(),
            clearance_m: OnceCell::new(),
            room_m: OnceCell::new(),
        }
    }
}

/// Checks footprints and motions of one vehicle on one grid.
#[derive(Clone, Debug)]
pub struct CollisionChecker<'a> {
    grid: &'a OccupancyGrid,
    /// The grid's coarse layer, for the exact polygon tests.
    coarse: CoarseOccupancy<'a>,
    field: &'a VoronoiField,
    footprint: Footprint,
    cover: DiscCover,
    /// Smaller discs in two rows, for a tighter bound near obstacles.
    rows: DiscCover,
    /// Twice the margin motions are checked with, m.
    sweep_step_m: Real,
    /// Centres (vehicle frame) of discs of radius half the width that lie
    /// inside the body: an obstacle cell centre in one of them is a certain hit.
    inscribed: Vec<Point2>,
    /// How near a disc centre's cell must be to an occupied cell centre by
    /// the distance map for a certain hit, m: half the width less half a
    /// cell diagonal (the map value is between cell centres).
    certain_reach_m: Real,
}

impl<'a> CollisionChecker<'a> {
    /// A checker whose motions are checked with the body grown by half of
    /// [`Self::SWEEP_STEP_M`] or a quarter of a cell, whichever is more.
    #[must_use]
    pub fn new(vehicle: &VehicleParams, grid: &'a OccupancyGrid, field: &'a VoronoiField) -> Self {
        let footprint = Footprint::of(vehicle);
        let sweep_step_m = Self::SWEEP_STEP_M.max(0.5 * grid.spec().resolution_m());
        let half_width = 0.5 * footprint.width_m();
        let (first, last) = (-footprint.rear_m() + half_width, footprint.front_m() - half_width);
        let n = ((last - first) / half_width).ceil().max(0.0) as usize + 1;
        let inscribed = (0..n)
            .map(|i| {
                Point2::new(if n == 1 { first } else { first + (last - first) * i as Real / (n - 1) as Real }, 0.0)
            })
            .collect();
        // Slices of a quarter of the width: discs of about 0.56 of the half width.
        let rows = footprint.two_row_disc_cover((2.0 * footprint.length_m() / half_width).ceil() as usize);
        let coarse = CoarseOccupancy::new(grid, Self::COARSE_FACTOR);
        let certain_reach_m = half_width - 0.5 * grid.spec().resolution_m() * std::f64::consts::SQRT_2;
        Self {
            grid,
            coarse,
            field,
            cover: footprint.default_disc_cover(),
            rows,
            footprint,
            sweep_step_m,
            inscribed,
            certain_reach_m,
        }
    }

    /// Grid cells per side of the coarse cells the exact polygon tests scan
    /// first ([`CoarseOccupancy`]): 8, 0.4 m at TPCAP's 5 cm cells.
    pub const COARSE_FACTOR: NonZeroUsize = NonZeroUsize::new(8).expect("8 is not 0");

    /// The smallest sweep step, m: 0.1. Motions are checked with the body grown by
    /// half of it (5 cm), or by a quarter of a cell where that is more.
    pub const SWEEP_STEP_M: Real = 0.1;

    /// The vehicle's footprint.
    #[must_use]
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The grid checked against.
    #[must_use]
    pub fn grid(&self) -> &OccupancyGrid {
        self.grid
    }
}
