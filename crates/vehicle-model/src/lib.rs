#![doc = include_str!("../README.md")]
//!
//! # Contents
//!
//! - [`Pose2`]: a rear-axle pose; [`PathPose`] adds the direction driven.
//! - [`VehicleParams`]: validated parameters, from a [`VehicleSpec`] or a named
//!   preset ([`VehicleParams::PRESETS`]).
//! - [`Footprint`] and [`DiscCover`]: the body's rectangle and its cover of discs.
//! - [`arc_pose`]: the kinematic bicycle model's motion along an arc.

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
