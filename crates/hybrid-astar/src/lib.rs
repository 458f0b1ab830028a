//! Hybrid A* for car-like vehicles (Dolgov et al. 2008; Sinodkin et al. 2021):
//! a search over continuous poses with a discretised closed set, from a start
//! pose to the exact goal pose, forwards and in reverse, preferring the centre
//! of free space through the Voronoi field.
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
//!
//! ```
//! use kinopath_grid::{GridSpec, OccupancyGrid, Outline};
//! use kinopath_hybrid_astar::{Problem, SearchConfig, plan};
//! use kinopath_vehicle_model::{Point2, Pose2, VehicleParams};
//! use kinopath_voronoi_field::{FieldConfig, VoronoiField};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.2, 200, 150)?);
//! grid.fill_polygon(&[Point2::new(18.0, 0.0), Point2::new(22.0, 0.0), Point2::new(22.0, 18.0), Point2::new(18.0, 18.0)], Outline::Conservative)?;
//! let field = VoronoiField::build(&grid, &FieldConfig::default())?;
//! let car = VehicleParams::tpcap();
//! let problem = Problem { vehicle: &car, grid: &grid, field: &field, start: Pose2::new(5.0, 5.0, 0.0), goal: Pose2::new(35.0, 5.0, 0.0) };
//! let path = plan(&problem, &SearchConfig::default())?;
//! let end = path.poses.last().expect("a path has poses").pose;
//! assert!(end.distance_to(&problem.goal) < 1e-9);
//! # Ok(())
//! # }
//! ```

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
