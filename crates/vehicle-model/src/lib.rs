//! The vehicle at the bottom of the kinopath pipeline: poses, validated vehicle
//! parameters with named presets, the footprint rectangle (exact, as a parry shape,
//! and as a conservative cover of discs) and the kinematic bicycle model.
//!
//! Every other kinopath crate takes its `Real`, its geometry aliases and its
//! vehicle from here, so nalgebra and parry types agree across the workspace.
//!
//! ```
//! use kinopath_vehicle_model::{Pose2, VehicleParams, arc_pose};
//!
//! # fn main() -> Result<(), kinopath_vehicle_model::VehicleError> {
//! let bus = VehicleParams::gaz_a65r32();
//! let start = Pose2::new(0.0, 0.0, 0.0);
//! // Drive 10 m forward at full left steer, then the same distance in reverse.
//! let there = arc_pose(start, bus.kappa_max(), 10.0);
//! let back = arc_pose(there, bus.kappa_max(), -10.0);
//! assert!((back.x() - start.x()).abs() < 1e-9 && (back.y() - start.y()).abs() < 1e-9);
//! // A hand-made vehicle is validated field by field.
//! let mut spec = bus.spec().clone();
//! spec.wheelbase_m = -1.0;
//! assert!(VehicleParams::new(spec).is_err());
//! # Ok(())
//! # }
//! ```

// Tests compare floats exactly where exactness is the property (round trips, determinism).
#![cfg_attr(test, allow(clippy::float_cmp))]

pub mod check;
mod footprint;
mod kinematics;
mod params;
mod path;
mod pose;

pub use footprint::{DiscCover, Footprint};
pub use kinematics::{
    BicycleInput, PlacedPose, SteeringReversals, arc_curvature, arc_pose, curvature_from_steer, simulate_step,
    steer_from_curvature, stretch_curvatures,
};
pub use params::{VehicleError, VehicleParams, VehicleSpec};
pub use path::{PathPose, cusps, driven_backwards};
pub use pose::{Pose2, normalize_angle};

/// The one scalar type of kinopath: metres, radians and seconds are all `f64`.
pub type Real = f64;
/// A point in a 2-D frame (world or vehicle; the variable name says which).
pub type Point2 = nalgebra::Point2<Real>;
/// A vector in a 2-D frame.
pub type Vector2 = nalgebra::Vector2<Real>;
/// A rigid transform in 2-D, as parry uses it (`world_from_vehicle`, …).
pub type Isometry2 = nalgebra::Isometry2<Real>;

/// Re-exported so downstream crates use exactly the parry build this crate uses.
pub use parry2d_f64 as parry;
