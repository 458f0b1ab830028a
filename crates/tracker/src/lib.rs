#![doc = include_str!("../README.md")]
//!
//! # Control
//!
//! **Lateral control.** The error `e` is the signed distance of the rear-axle
//! centre from the reference path, positive to the left of the direction of
//! travel. The PID runs over distance travelled rather than time,
//! `δ = atan(L κ_ref) − (K_p e + K_i ∫e ds + K_d de/ds)`, so its behaviour does
//! not change with speed: near the path it is `e'' + (K_d e' + K_p e)/L = 0`,
//! a second-order system with spatial natural frequency `ω = √(K_p / L)` and
//! damping `ζ = K_d / (2 ω L)`. The gains are set from `ω` and `ζ` at every
//! step: `ω = 0.5 /m` by default (a 12.6 m wavelength, a couple of bus
//! lengths), lowered at speed so that `ω v` stays under 1 rad/s and the
//! rate-limited steering can keep up (gain scheduling), and `ζ = 0.9`. `de/ds`
//! is the sine of the heading error against the path's interpolated tangent.
//! The integral term is small, `K_i ∫e ds` with `K_i` a fixed fraction of
//! the scheduled `K_p` (so it is lowered at speed with the other gains),
//! integrates only within 0.1 m of the path, and its state is held where the
//! term meets its limit (anti-windup). In reverse the rear axle leads and the
//! steered wheels trail: in the frame of travel the model is the forward one
//! with the steering angle negated, so the same law runs with `δ` flipped.
//!
//! **Longitudinal control.** A PI loop with the profile's acceleration as
//! feed-forward follows the profile's speed within the acceleration limits,
//! under braking curves at 70 % of the deceleration limit towards the stop
//! and towards every slower point of the profile ahead (a kink, where the
//! wheels swing), and creeps at the end of each segment until one step of
//! creeping is left to the cusp or goal, braking there just as hard as
//! stopping needs; it stops before changing direction, and before moving
//! off it turns the wheels at rest to the curvature the segment begins with
//! ([`TrackerConfig::align_at_rest_rad`]). A segment that ends in short
//! hooks (its steering turning by a swing within the last 0.3 m, as an exact
//! ending or the last strokes into a pocket do) is stopped before each hook
//! as at a cusp (when [`TrackerConfig::align_at_rest_rad`] is set, as by
//! default); the wheels are set at rest to the one angle that turns the
//! heading onto the hook's end over its length, and held there to its end.

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]

mod config;
mod controller;
mod metrics;
mod sensing;
mod simulation;
mod stretch;
#[cfg(test)]
mod test_paths;

pub use config::{Controller, Disturbance, TrackError, TrackerConfig};
pub use kinopath_vehicle_model::SteeringReversals;
pub use metrics::{Drive, DrivenState, Metrics, StopError};

// Types this crate's API takes, re-exported so that one dependency is enough.
// The trajectory a drive follows is a speed profile's: `profile` and its
// path and settings come with it.
#[doc(no_inline)]
pub use kinopath_vehicle_model::check::Invalid;
#[doc(no_inline)]
pub use kinopath_vehicle_model::{Pose2, Real, VehicleError, VehicleParams, VehicleSpec};
#[doc(no_inline)]
pub use kinopath_velocity_profile::{PathPoint, ProfileConfig, ProfileError, Trajectory, TrajectoryPoint, profile};

use simulation::Simulation;

/// Simulates the vehicle driving `trajectory` from its first pose.
pub fn track(trajectory: &Trajectory, vehicle: &VehicleParams, config: &TrackerConfig) -> Result<Drive, TrackError> {
    let start = trajectory.points.first().map(|p| Pose2::new(p.x, p.y, p.theta));
    track_from(trajectory, vehicle, config, start)
}

/// Simulates the vehicle driving `trajectory` from `start` (the trajectory's
/// first pose when `None`), such as a pose off the path, to see it converge.
pub fn track_from(
    trajectory: &Trajectory,
    vehicle: &VehicleParams,
    config: &TrackerConfig,
    start: Option<Pose2>,
) -> Result<Drive, TrackError> {
    config.validate()?;
    let Some(first) = trajectory.points.first() else {
        // Nothing to drive: the vehicle is at the goal.
        return Ok(Drive { states: Vec::new(), metrics: Metrics { reached_goal: true, ..Metrics::default() } });
    };
    let start = start.unwrap_or(Pose2::new(first.x, first.y, first.theta));
    Ok(Simulation::new(trajectory, vehicle, config, start).run())
}
