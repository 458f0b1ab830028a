//! Analytic expansion: Reeds–Shepp (or Dubins) shots from a node to the exact goal, costed as the search costs motions.

use super::Search;
use super::config::Motion;
use super::problem::End;
use super::store::{NO_PARENT, Node};
use crate::{dubins, reeds_shepp};
use kinopath_vehicle_model::{PlacedPose, Pose2, Real, arc_pose, steer_from_curvature};
use std::time::Instant;

/// An analytic path tried from a node: its motions (reverse, curvature,
/// length; at most five), its length, its cost without the field, and the
/// path it came from.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tried {
    pub(super) motions: [(bool, Real, Real); 5],
    pub(super) count: usize,
    pub(super) length_m: Real,
    pub(super) bound: Real,
    pub(super) source: ShotSource,
}

impl Tried {
    pub(super) fn new(source: ShotSource, r: Real) -> Self {
        let mut tried = Self { motions: [(false, 0.0, 0.0); 5], count: 0, length_m: 0.0, bound: 0.0, source };
        let mut add = |back: bool, kappa: Real, length: Real| {
            tried.motions[tried.count] = (back, kappa, length);
            tried.count += 1;
        };
        match source {
            ShotSource::ReedsShepp(candidate) => {
                for s in candidate.segments() {
                    add(s.gear == reeds_shepp::Gear::Backward, rs_curvature(s.steer, r), s.length_m);
                }
                tried.length_m = candidate.length_m();
            }
            ShotSource::Dubins(path) => {
                for (&kappa, l) in dubins_curvatures(path.word, r).iter().zip(path.lengths_m) {
                    if l > 0.0 {
                        add(false, kappa, l);
                    }
                }
                tried.length_m = path.length_m();
            }
        }
        tried
    }

    pub(super) fn legs(&self) -> &[(bool, Real, Real)] {
        &self.motions[..self.count]
    }
}

/// Where a tried analytic path came from.
#[derive(Clone, Copy, Debug)]
pub(super) enum ShotSource {
    ReedsShepp(reeds_shepp::Candidate),
    Dubins(dubins::Path),
}

/// An analytic expansion's path to the goal.
pub(super) enum Shot {
    ReedsShepp(reeds_shepp::Path),
    Dubins(dubins::Path),
}

impl Search<'_> {
    /// Cost of an analytic path from `from` under the search's cost; without
    /// the Voronoi term (a lower bound) unless `with_field`.
    pub(super) fn shot_cost(&self, from: &Node, segments: &[(bool, Real, Real)], with_field: bool) -> Real {
        let c = self.config;
        let mut cost = 0.0;
        let mut reverse = from.reverse;
        let mut pose = from.placed.pose;
        let first = from.parent == NO_PARENT;
        let (mut turning, mut last_steer) = (from.turning, from.steer);
        for (i, &(back, kappa, length)) in segments.iter().enumerate() {
            if back != reverse && !(first && i == 0) {
                cost += self.resolved.switch_m;
            }
            reverse = back;
            // Voronoi cost sampled every metre along the segment: the field
            // varies over metres, and shots are long.
            let pieces = length.ceil().max(1.0) as usize;
            let signed = if back { -length } else { length };
            let mut field_sum = 0.0;
            if with_field {
                // At the end of each piece as it is driven: from the goal,
                // the pieces are driven towards their start.
                let ends = if self.from == End::Goal { 0..pieces } else { 1..pieces + 1 };
                let placed = PlacedPose::new(pose);
                for j in ends {
                    field_sum += self.field_at(&placed.along_arc(kappa, signed * j as Real / pieces as Real));
                }
            }
            // A shot's turns are all at the search's radius, whose wheel angle is kept.
            let steer = if kappa.abs().to_bits() == (1.0 / self.resolved.radius_m).to_bits() {
                self.resolved.shot_steer_rad
            } else {
                steer_from_curvature(self.problem.vehicle.wheelbase_m(), kappa).abs()
            };
            let signed_steer = if kappa == 0.0 { 0.0 } else { steer.copysign(kappa) };
            let (now_turning, reversal_m) = self.steer_reversal(turning, signed_steer - last_steer);
            cost += reversal_m;
            (turning, last_steer) = (now_turning, signed_steer);
            cost += length * (1.0 + self.reverse_charge(back) + c.steer_penalty * steer)
                + c.voronoi_penalty * field_sum * length / pieces as Real;
            if with_field {
                pose = arc_pose(pose, kappa, signed);
            }
        }
        cost
    }

    /// Tries the analytic paths from `node` to the goal and gives the
    /// collision-free one of least cost (the first in the order of their
    /// costs without the field, then of their lengths, on an exact tie), with
    /// its cost; only those costing less than `ceiling` are tried, and none
    /// once `deadline` has passed (a shot's sweep is the longest piece of
    /// work between two looks at the clock).
    pub(super) fn analytic(&mut self, node: &Node, ceiling: Real, deadline: Option<Instant>) -> Option<(Real, Shot)> {
        self.stats.analytic_attempts += 1;
        let r = self.resolved.radius_m;
        let goal = self.problem.goal;
        let min_seg = self.config.min_segment_m;
        // The candidates are weighed in a buffer kept from attempt to
        // attempt: near the goal they come at most `analytic_interval`
        // expansions apart.
        let mut candidates = std::mem::take(&mut self.shots);
        candidates.clear();
        match self.config.motion {
            Motion::ForwardAndReverse => {
                reeds_shepp::for_each_candidate(&node.placed.pose, &goal, r, |candidate| {
                    if candidate.segments().iter().all(|s| s.length_m >= min_seg) {
                        candidates.push(Tried::new(ShotSource::ReedsShepp(*candidate), r));
                    }
                });
            }
            Motion::ForwardOnly => {
                for path in dubins::all_paths(&node.placed.pose, &goal, r) {
                    if path.lengths_m.iter().all(|&l| l >= min_seg || l == 0.0) {
                        candidates.push(Tried::new(ShotSource::Dubins(path), r));
                    }
                }
            }
        }
        // The cost without the Voronoi term is a lower bound on the full cost:
        // candidates are taken in its order until it reaches the full cost of
        // the cheapest free one so far (or the ceiling). Most attempts find
        // none free, so until one is found a candidate is checked first and
        // costed (sampling the field along it) only when free; after, it is
        // costed first and checked only when it would be cheaper. Either way
        // the outcome is the free candidate of least full cost.
        for c in &mut candidates {
            c.bound = self.shot_cost(node, c.legs(), false);
        }
        // Their indices are sorted, not the candidates (a few hundred bytes each).
        let mut order = std::mem::take(&mut self.shot_order);
        order.clear();
        order.extend(0..candidates.len());
        order.sort_by(|&a, &b| {
            let (a, b) = (&candidates[a], &candidates[b]);
            a.bound.total_cmp(&b.bound).then(a.length_m.total_cmp(&b.length_m))
        });
        let checker = &self.checker;
        // The cheap certain-hit pass over the whole path first (most shots
        // fail, most within their first motion), then the sweep. The first
        // motions all start at the node: each curvature and direction is
        // stepped once for all the candidates that begin with it.
        let mut fan = checker.fan_out(node.placed);
        let mut is_free = |segments: &[(bool, Real, Real)]| {
            let Some(&(back, kappa, length)) = segments.first() else { return true };
            !fan.certainly_hits(kappa, if back { -length } else { length })
                && !legs(node.placed.pose, segments)
                    .skip(1)
                    .any(|(pose, kappa, signed)| checker.arc_certainly_hits(&pose, kappa, signed))
                && legs(node.placed.pose, segments)
                    .all(|(pose, kappa, signed)| checker.arc_sweep_is_free(&pose, kappa, signed))
        };
        let mut best: Option<(Real, usize)> = None;
        for &i in &order {
            let tried = &candidates[i];
            let beat = best.map_or(ceiling, |(cost, _)| cost);
            if tried.bound >= beat || deadline.is_some_and(|d| Instant::now() > d) {
                break;
            }
            if best.is_some() {
                let cost = self.shot_cost(node, tried.legs(), true);
                if cost < beat && is_free(tried.legs()) {
                    best = Some((cost, i));
                }
            } else if is_free(tried.legs()) {
                let cost = self.shot_cost(node, tried.legs(), true);
                if cost < beat {
                    best = Some((cost, i));
                }
            }
        }
        let found = best.map(|(cost, i)| {
            let shot = match candidates[i].source {
                ShotSource::ReedsShepp(candidate) => Shot::ReedsShepp(candidate.to_path()),
                ShotSource::Dubins(path) => Shot::Dubins(path),
            };
            (cost, shot)
        });
        self.shots = candidates;
        self.shot_order = order;
        found
    }
}

/// Each motion of an analytic path from `start`: the pose it starts from, its
/// curvature and its signed length.
pub(super) fn legs(start: Pose2, segments: &[(bool, Real, Real)]) -> impl Iterator<Item = (Pose2, Real, Real)> + '_ {
    segments.iter().scan(start, |pose, &(back, kappa, length)| {
        let signed = if back { -length } else { length };
        let from = *pose;
        *pose = arc_pose(from, kappa, signed);
        Some((from, kappa, signed))
    })
}

pub(super) fn dubins_curvatures(word: dubins::Word, r: Real) -> [Real; 3] {
    let (l, s, rt) = (1.0 / r, 0.0, -1.0 / r);
    match word {
        dubins::Word::Lsl => [l, s, l],
        dubins::Word::Rsr => [rt, s, rt],
        dubins::Word::Lsr => [l, s, rt],
        dubins::Word::Rsl => [rt, s, l],
        dubins::Word::Rlr => [rt, l, rt],
        dubins::Word::Lrl => [l, rt, l],
    }
}

/// The signed curvature of a Reeds–Shepp steer at radius `r`.
pub(super) fn rs_curvature(steer: reeds_shepp::Steer, r: Real) -> Real {
    match steer {
        reeds_shepp::Steer::Left => 1.0 / r,
        reeds_shepp::Steer::Straight => 0.0,
        reeds_shepp::Steer::Right => -1.0 / r,
    }
}

pub(super) fn shot_segments(shot: &Shot, r: Real) -> Vec<(bool, Real, Real)> {
    match shot {
        Shot::ReedsShepp(p) => p
            .segments
            .iter()
            .map(|s| (s.gear == reeds_shepp::Gear::Backward, rs_curvature(s.steer, r), s.length_m))
            .collect(),
        Shot::Dubins(p) => dubins_curvatures(p.word, r)
            .iter()
            .zip(p.lengths_m)
            .filter(|(_, l)| *l > 0.0)
            .map(|(&k, l)| (false, k, l))
            .collect(),
    }
}
