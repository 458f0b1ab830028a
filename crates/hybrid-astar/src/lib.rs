#![doc = include_str!("../README.md")]
//!
//! # Modules
//!
//! - [`reeds_shepp`] and [`dubins`]: exact shortest paths for a car that can
//!   (or cannot) reverse, usable on their own.
//! - The footprint test of poses and motions is `kinopath-collision`'s, shared
//!   with the smoother.
//! - [`obstacle_heuristic`]: the obstacle-aware, cost-aware 2-D heuristic of
//!   the body's middle, grown on demand and kept per goal;
//!   [`heuristic`]: plain grid distances.
//! - [`plan`]: the search.
//! - [`pocket`]: the way out of a goal too tightly enclosed for the search's
//!   own motions, over short strokes checked by an exact clearance.

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]

pub mod dubins;
pub mod heuristic;
pub mod obstacle_heuristic;
pub mod pocket;
mod radix_heap;
pub mod reeds_shepp;
mod search;
mod shot_pacing;
#[cfg(test)]
mod test_support;

pub use kinopath_vehicle_model::{PathPose, cusps, driven_backwards};
pub use search::{
    End, FailureKind, Motion, Plan, PlanFailure, Problem, SearchConfig, SearchFrom, SearchStats, plan, plan_cached,
};

// Types this crate's API takes, re-exported so that one dependency is enough.
#[doc(no_inline)]
pub use kinopath_collision::CollisionChecker;
#[doc(no_inline)]
pub use kinopath_grid::{Cell, GridError, GridSpec, OccupancyGrid, Outline};
#[doc(no_inline)]
pub use kinopath_vehicle_model::{PlacedPose, Point2, Pose2, Real, VehicleError, VehicleParams, VehicleSpec};
#[doc(no_inline)]
pub use kinopath_voronoi_field::{FieldConfig, FieldError, VoronoiField};
