//! A planned path's poses, each with the gear driven into it, and what the
//! stages after the search read from them.

use crate::Pose2;

/// One pose of a planned path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPose {
    /// The rear-axle pose.
    pub pose: Pose2,
    /// Whether the vehicle drives in reverse on the way to this pose.
    pub reverse: bool,
}

/// Indices of the poses of `poses` where the direction of travel changes:
/// `k` such that the motion into pose `k` and the motion out of it differ.
#[must_use]
pub fn cusps(poses: &[PathPose]) -> Vec<usize> {
    (1..poses.len().saturating_sub(1)).filter(|&k| poses[k].reverse != poses[k + 1].reverse).collect()
}

/// `poses` driven the other way: in the opposite order, each motion in the
/// other gear (the motion into pose `k` is the one that left pose `k`), the
/// first pose flagged with the gear of the first motion, as a path's is.
#[must_use]
pub fn driven_backwards(poses: &[PathPose]) -> Vec<PathPose> {
    let m = poses.len();
    let mut out: Vec<PathPose> =
        (0..m).map(|k| PathPose { pose: poses[m - 1 - k].pose, reverse: k > 0 && !poses[m - k].reverse }).collect();
    if out.len() > 1 {
        out[0].reverse = out[1].reverse;
    }
    out
}
