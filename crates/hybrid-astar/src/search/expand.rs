//! One end of the search: its state, the expansion loop and the successors of a node.

use super::analytic::Shot;
use super::config::Motion;
use super::problem::{End, FailureKind};
use super::store::{Key, NO_PARENT, Node, Open, STEER_EPSILON_RAD, Stage};
use super::{Halt, Search};
use crate::shot_pacing::ShotPacing;
use crate::{dubins, reeds_shepp};
use kinopath_collision::MotionStart;
use kinopath_vehicle_model::{PlacedPose, Point2, Pose2, Real, normalize_angle};
use std::time::{Duration, Instant};

impl Search<'_> {
    pub(super) fn key(&self, pose: &Pose2, reverse: bool) -> Key {
        let origin = self.problem.grid.spec().origin();
        let cx = ((pose.x() - origin.x) / self.resolved.cell_m).floor() as i32;
        let cy = ((pose.y() - origin.y) / self.resolved.cell_m).floor() as i32;
        let bins = self.resolved.heading_bins;
        let turn = (pose.theta() + std::f64::consts::PI) / std::f64::consts::TAU;
        let bin = ((turn * bins as Real).floor() as usize).min(bins - 1) as u16;
        (cx, cy, bin, reverse)
    }

    /// `ρ_V` where the vehicle is: at the middle of its body.
    pub(super) fn field_at(&self, pose: &PlacedPose) -> Real {
        let centre = pose.to_world(Point2::new(self.checker.footprint().centre_offset_m(), 0.0));
        self.problem.field.field_at_point(centre).value
    }

    /// The analytic heuristic: the obstacle-free Reeds–Shepp (or Dubins)
    /// length to the goal; or, where this search's
    /// `gear_rate_heuristic_from_*` says so, the cheapest Reeds–Shepp word
    /// with each metre charged at its gear's rate as the search charges it (a
    /// metre in reverse costs `1 + reverse_penalty`;
    /// [`reeds_shepp::cheapest_m`]). Gear changes are not charged: a longer
    /// path can often do without them.
    pub(super) fn h_analytic(&self, pose: &Pose2) -> Real {
        let rates = if self.from == End::Goal {
            self.config.gear_rate_heuristic_from_goal
        } else {
            self.config.gear_rate_heuristic_from_start
        };
        let analytic = match self.config.motion {
            Motion::ForwardAndReverse if !rates => {
                reeds_shepp::distance_m(pose, &self.problem.goal, self.resolved.radius_m)
            }
            Motion::ForwardAndReverse => reeds_shepp::cheapest_m(
                pose,
                &self.problem.goal,
                self.resolved.radius_m,
                1.0 + self.reverse_charge(false),
                1.0 + self.reverse_charge(true),
            ),
            Motion::ForwardOnly => dubins::distance_m(pose, &self.problem.goal, self.resolved.radius_m),
        };
        analytic.unwrap_or(0.0)
    }

    /// A lower bound on [`Self::h_analytic`], cheap: every Reeds–Shepp (or
    /// Dubins) path is at least as long as the straight line to the goal
    /// and turns the heading, at radius `r`, by at least the wrapped
    /// difference of the headings, and no metre costs less than 1. It is
    /// shortened by a millionth and by a billionth of the radius (the
    /// words drop pieces below 1e-12 radii and round by about 1e-16 radii,
    /// which a goal micrometres away would feel) so that rounding never lifts
    /// it above the heuristic it bounds: the order of expansions stays the
    /// full one.
    pub(super) fn h_analytic_bound(&self, pose: &Pose2) -> Real {
        let goal = &self.problem.goal;
        let r = self.resolved.radius_m;
        let straight = pose.distance_to(goal);
        let turn = r * normalize_angle(goal.theta() - pose.theta()).abs();
        let bound = straight.max(turn) * (1.0 - 1e-6) - 1e-9 * r;
        if bound.is_finite() { bound.max(0.0) } else { 0.0 }
    }

    /// Queues a node on the cheap 2-D heuristic; the analytic one is added
    /// when the node reaches the front of the queue (lazy evaluation: most
    /// queued nodes are never expanded, so most analytic lengths are never
    /// needed). The order of expansions is that of the full heuristic.
    pub(super) fn push(&mut self, node: Node) {
        let centre = node.placed.to_world(Point2::new(self.checker.footprint().centre_offset_m(), 0.0));
        let f = node.g + self.config.heuristic_weight * self.heuristic.cost_m(centre);
        if !f.is_finite() {
            return;
        }
        let index = self.nodes.len() as u32;
        self.best.insert(node.key, index);
        self.nodes.push(node);
        self.open.push(Open { f, g: node.g, node: index, stage: Stage::Planar });
    }

    pub(super) fn run(&mut self, started: Instant) -> Result<(u32, Shot), Halt> {
        let start = self.problem.start;
        // Both directions at the start: the first motion may go either way
        // without a switch penalty.
        let directions: &[bool] = match self.config.motion {
            Motion::ForwardAndReverse => &[false, true],
            Motion::ForwardOnly => &[false],
        };
        for &reverse in directions {
            let key = self.key(&start, reverse);
            self.push(Node {
                placed: PlacedPose::new(start),
                reverse,
                steer: 0.0,
                turning: 0,
                g: 0.0,
                parent: NO_PARENT,
                key,
            });
        }
        // A budget beyond what a Duration holds (about 5.8e11 years) is no budget.
        let budget = Duration::try_from_secs_f64(self.config.time_budget_s).unwrap_or(Duration::MAX);
        let deadline = started.checked_add(budget);
        let near_goal = 2.0 * self.resolved.radius_m;
        // After the first shot that gets through, the search goes on for a
        // cheaper path (see `SearchConfig::shot_patience`): the cheapest so
        // far, as (cost, node, shot), and when to stop looking.
        let patience =
            if self.from == End::Goal { self.config.shot_patience_from_goal } else { self.config.shot_patience };
        let mut found: Option<(Real, u32, Shot)> = None;
        let mut give_up_at = usize::MAX;
        let mut pacing = ShotPacing::new(near_goal, self.config.shot_backoff, self.config.analytic_interval);
        while let Some(Open { f, g, node, stage }) = self.open.pop() {
            if let Some((cost, _, _)) = &found
                && (f >= *cost || self.stats.expanded >= give_up_at)
            {
                break;
            }
            let current = self.nodes[node as usize];
            // Skip entries superseded by a cheaper arrival in the same cell.
            if g > current.g || self.best.get(&current.key) != Some(&node) {
                continue;
            }
            // The analytic heuristic costs dozens of arctangents: a node
            // whose cheap bound on it already puts it behind the front goes
            // back on that bound, and most such are never taken out again.
            if stage == Stage::Planar {
                let with_bound = current.g + self.config.heuristic_weight * self.h_analytic_bound(&current.placed.pose);
                if with_bound > f {
                    self.open.push(Open { f: with_bound, g, node, stage: Stage::Bound });
                    continue;
                }
            }
            if stage != Stage::Full {
                let with_analytic = current.g + self.config.heuristic_weight * self.h_analytic(&current.placed.pose);
                if with_analytic > f {
                    self.open.push(Open { f: with_analytic, g, node, stage: Stage::Full });
                    continue;
                }
            }
            // Out of budget with a path in hand, the path is the answer.
            if self.stats.expanded >= self.resolved.max_expansions {
                if found.is_some() {
                    break;
                }
                return Err(Halt::Failed(FailureKind::ExpansionLimit(self.resolved.max_expansions)));
            }
            if self.stats.expanded.is_multiple_of(64) && started.elapsed() > budget {
                if found.is_some() {
                    break;
                }
                return Err(Halt::Failed(FailureKind::TimeLimit(self.config.time_budget_s)));
            }
            if let Some(race) = self.race
                && self.stats.expanded >= race.limit(self.from)
            {
                return Err(Halt::Outrun);
            }
            self.stats.expanded += 1;
            self.stats.explored.push(current.placed.pose.position());
            // Shots from far away rarely get through; try them less often the
            // farther the node is (every `analytic_interval` expansions per
            // ten turning circles of distance), and near the goal as
            // `ShotPacing` says: at every expansion, but where they keep failing.
            let distance = current.placed.pose.distance_to(&self.problem.goal);
            let circles = (distance / (10.0 * self.resolved.radius_m)) as usize;
            let interval = self.config.analytic_interval.saturating_mul(circles.saturating_add(1)).max(1);
            let ceiling = found.as_ref().map_or(Real::INFINITY, |(cost, _, _)| cost - current.g);
            let near = pacing.near_shot(self.stats.expanded, distance, found.is_some());
            let shot = (near || self.stats.expanded % interval == 1)
                .then(|| self.analytic(&current, ceiling, deadline))
                .flatten();
            if near && found.is_none() && shot.is_none() {
                pacing.failed(self.stats.expanded);
            }
            if let Some((cost, shot)) = shot {
                if found.is_none() {
                    let more = patience * self.stats.expanded as Real;
                    // A float beyond usize saturates in the cast; the sum too.
                    give_up_at = self.stats.expanded.saturating_add(more.ceil() as usize);
                }
                found = Some((current.g + cost, node, shot));
            }
            self.expand(node, &current);
        }
        match found {
            Some((_, node, shot)) => Ok((node, shot)),
            None => Err(Halt::Failed(FailureKind::Exhausted)),
        }
    }

    pub(super) fn expand(&mut self, index: u32, current: &Node) {
        let c = self.config;
        let directions: &[bool] = match c.motion {
            Motion::ForwardAndReverse => &[false, true],
            Motion::ForwardOnly => &[false],
        };
        // The successors all start here: what their checks find here is kept.
        let from = MotionStart::placed(current.placed);
        for &reverse in directions {
            for k in 0..self.resolved.kappas.len() {
                let (kappa, steer) = (self.resolved.kappas[k], self.resolved.steers[k]);
                let step = self.resolved.step_m;
                let distance = if reverse { -step } else { step };
                let placed = current.placed.along_arc(kappa, distance);
                let pose = placed.pose;
                let switch = current.parent != NO_PARENT && reverse != current.reverse;
                let rev = self.reverse_charge(reverse);
                let switch_m = if switch { self.resolved.switch_m } else { 0.0 };
                let (turning, reversal_m) = self.steer_reversal(current.turning, steer - current.steer);
                let steering_m = self.resolved.steer_change_m * (steer - current.steer).abs() + reversal_m;
                // A successor no cheaper than what its cell holds is dropped
                // whether or not it collides: test that first, as the motion's
                // collision check costs a hundred times more. The cost without
                // the field's term is tested before the field is sampled (the
                // term is never negative, and rounding keeps the order).
                let key = self.key(&pose, reverse);
                let held = self.best.get(&key).map(|&other| self.nodes[other as usize].g);
                let g_without_field =
                    current.g + step * (1.0 + rev + c.steer_penalty * steer.abs()) + switch_m + steering_m;
                if held.is_some_and(|held| held <= g_without_field) {
                    continue;
                }
                // The field is charged where the driven motion ends: here, for
                // a motion of the search from the goal.
                let driven_to = if self.from == End::Goal { &current.placed } else { &placed };
                let g = current.g
                    + step * (1.0 + rev + c.voronoi_penalty * self.field_at(driven_to) + c.steer_penalty * steer.abs())
                    + switch_m
                    + steering_m;
                if held.is_some_and(|held| held <= g) {
                    continue;
                }
                if !self.checker.arc_is_free_from(&from, kappa, distance) {
                    continue;
                }
                self.stats.generated += 1;
                self.push(Node { placed, reverse, steer, turning, g, parent: index, key });
            }
        }
    }

    /// The sign of the steering's last change after a change of `change`
    /// from a path whose last change had sign `turning`, and the cost of the
    /// change: the reversal penalty when it turns the wheels back.
    pub(super) fn steer_reversal(&self, turning: i8, change: Real) -> (i8, Real) {
        // A shot's turns and the motions at full lock differ by rounding.
        let sign = if change > STEER_EPSILON_RAD {
            1
        } else if change < -STEER_EPSILON_RAD {
            -1
        } else {
            return (turning, 0.0);
        };
        (sign, if turning == -sign { self.resolved.steer_reversal_m } else { 0.0 })
    }

    /// The reverse penalty per metre of a motion this search makes in gear
    /// `reverse`: searched from the goal, every motion is driven the other way.
    pub(super) fn reverse_charge(&self, reverse: bool) -> Real {
        if reverse == (self.from == End::Goal) { 0.0 } else { self.config.reverse_penalty }
    }
}
