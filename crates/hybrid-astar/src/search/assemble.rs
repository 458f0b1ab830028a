//! Path assembly: the poses of a found path from its nodes and final shot, turned round when found from the goal.

use super::Search;
use super::analytic::{Shot, shot_segments};
use super::problem::{Plan, Problem, SearchStats};
use super::store::NO_PARENT;
use crate::reeds_shepp;
use kinopath_vehicle_model::{PathPose, Real, arc_pose, curvature_from_steer, cusps, driven_backwards};

/// A path found from the goal back to the start, as the path from the start:
/// the poses in the opposite order, each motion driven the other way (the
/// motion into pose `k` is the one that left pose `k` in the search's path).
/// The ends are the problem's own poses exactly.
pub(super) fn turned_round(found: Plan, problem: &Problem<'_>) -> Plan {
    let mut poses = driven_backwards(&found.poses);
    if let Some(first) = poses.first_mut() {
        first.pose = problem.start;
    }
    if let Some(last) = poses.last_mut() {
        last.pose = problem.goal;
    }
    let cusps = cusps(&poses);
    Plan { poses, cusps, ..found }
}

impl Search<'_> {
    /// How many poses [`Self::assemble`] makes of the path ending at node
    /// `last` and `shot`, counted without making them (saturating).
    pub(super) fn pose_count(&self, last: u32, shot: &Shot) -> usize {
        let mut arcs = 0_usize;
        let mut i = last;
        while self.nodes[i as usize].parent != NO_PARENT {
            arcs += 1;
            i = self.nodes[i as usize].parent;
        }
        let (r, spacing) = (self.resolved.radius_m, self.config.path_spacing_m);
        let pieces = (self.resolved.step_m / spacing).ceil().max(1.0);
        let pieces = if pieces < usize::MAX as Real { pieces as usize } else { usize::MAX };
        let shot_poses = match shot {
            Shot::ReedsShepp(p) => p.sample_count(r, spacing),
            Shot::Dubins(p) => p.sample_count(r, spacing),
        };
        // The shot's first pose is the chain's last.
        arcs.saturating_mul(pieces).saturating_add(shot_poses)
    }

    /// The path from the start through `last` and the analytic shot, sampled.
    pub(super) fn assemble(&self, last: u32, shot: &Shot, stats: SearchStats) -> Plan {
        let c = self.config;
        let r = self.resolved.radius_m;
        let mut chain = Vec::new();
        let mut i = last;
        while i != NO_PARENT {
            chain.push(i);
            i = self.nodes[i as usize].parent;
        }
        chain.reverse();
        let start_node = self.nodes[chain[0] as usize];
        let mut poses = vec![PathPose { pose: self.problem.start, reverse: start_node.reverse }];
        let mut length = 0.0;
        // Each node was reached by one arc from its parent: redraw it finely.
        for pair in chain.windows(2) {
            let (from, to) = (self.nodes[pair[0] as usize], self.nodes[pair[1] as usize]);
            let kappa = curvature_from_steer(self.problem.vehicle.wheelbase_m(), to.steer);
            let step = self.resolved.step_m;
            let signed = if to.reverse { -step } else { step };
            let pieces = (step / c.path_spacing_m).ceil().max(1.0) as usize;
            for j in 1..=pieces {
                poses.push(PathPose {
                    pose: arc_pose(from.placed.pose, kappa, signed * j as Real / pieces as Real),
                    reverse: to.reverse,
                });
            }
            length += step;
        }
        let tail = self.nodes[last as usize].placed.pose;
        let (shot_poses, shot_len): (Vec<PathPose>, Real) = match shot {
            Shot::ReedsShepp(p) => (
                p.sample(&tail, r, c.path_spacing_m)
                    .into_iter()
                    .skip(1)
                    .map(|(pose, gear)| PathPose { pose, reverse: gear == reeds_shepp::Gear::Backward })
                    .collect(),
                p.length_m(),
            ),
            Shot::Dubins(p) => (
                p.sample(&tail, r, c.path_spacing_m)
                    .into_iter()
                    .skip(1)
                    .map(|pose| PathPose { pose, reverse: false })
                    .collect(),
                p.length_m(),
            ),
        };
        poses.extend(shot_poses);
        // The shot ends on the goal up to rounding; the path ends on it exactly.
        if let Some(last) = poses.last_mut() {
            last.pose = self.problem.goal;
        }
        length += shot_len;
        // The first pose drives the way the path first moves.
        if poses.len() > 1 {
            poses[0].reverse = poses[1].reverse;
        }
        let cusps = cusps(&poses);
        let cost =
            self.nodes[last as usize].g + self.shot_cost(&self.nodes[last as usize], &shot_segments(shot, r), true);
        Plan { poses, cusps, cost, length_m: length, stats }
    }
}
