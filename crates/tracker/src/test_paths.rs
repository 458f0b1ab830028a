//! Paths and a drive shared by the tests: arcs, strokes of arcs, and a run
//! on the default settings.

use crate::{Drive, TrackerConfig, track_from};
use kinopath_vehicle_model::{Pose2, Real, VehicleParams, arc_pose};
use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};

/// An arc of curvature `kappa` and `length` from (0, 0) at 0.3 rad, sampled every 0.1 m.
pub(crate) fn arc_path(kappa: Real, length: Real, reverse: bool) -> Vec<PathPoint> {
    let n = (length / 0.1).round() as usize;
    let mut pose = Pose2::new(0.0, 0.0, 0.3);
    let mut out = vec![PathPoint { pose, reverse }];
    for _ in 0..n {
        pose = arc_pose(pose, kappa, if reverse { -0.1 } else { 0.1 });
        out.push(PathPoint { pose, reverse });
    }
    out
}

/// `path` profiled and driven on the default settings from `start`.
pub(crate) fn run(path: &[PathPoint], vehicle: &VehicleParams, start: Option<Pose2>) -> Drive {
    let traj = profile(path, vehicle, &ProfileConfig::default()).unwrap();
    track_from(&traj, vehicle, &TrackerConfig::for_vehicle(vehicle), start).unwrap()
}

/// An arc of curvature `kappa` and `length` from `start`, sampled every 0.1 m.
pub(crate) fn arc_from(start: Pose2, kappa: Real, length: Real, reverse: bool) -> Vec<PathPoint> {
    let n = (length / 0.1).round() as usize;
    let mut pose = start;
    let mut out = vec![PathPoint { pose, reverse }];
    for _ in 0..n {
        pose = arc_pose(pose, kappa, if reverse { -0.1 } else { 0.1 });
        out.push(PathPoint { pose, reverse });
    }
    out
}

/// Strokes of `(curvature, length)` in turn, each sampled every
/// `spacing` or closer, gears alternating from forwards, from `start`.
pub(crate) fn strokes(start: Pose2, gears: &[&[(Real, Real)]], spacing: Real) -> Vec<PathPoint> {
    let mut out = vec![PathPoint { pose: start, reverse: false }];
    for (g, gear) in gears.iter().enumerate() {
        let reverse = g % 2 == 1;
        for &(kappa, length) in *gear {
            let from = out.last().unwrap().pose;
            let n = (length / spacing).ceil();
            for k in 1..=n as usize {
                let s = length * k as Real / n;
                out.push(PathPoint { pose: arc_pose(from, kappa, if reverse { -s } else { s }), reverse });
            }
        }
    }
    out
}
