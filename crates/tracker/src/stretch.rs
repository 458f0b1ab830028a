//! The trajectory as stretches the vehicle drives from one stop to the next
//! (a gear's, split before its last hooks), and where on its stretch the
//! vehicle stands.

use crate::TrackerConfig;
use crate::config::{CREEP_ZONE_M, SWING_RAD};
use kinopath_vehicle_model::{Pose2, Real, VehicleParams, arc_curvature, normalize_angle, steer_from_curvature};
use kinopath_velocity_profile::{Trajectory, TrajectoryPoint};

/// The stretches of `trajectory` in order, each ending at a stop. Empty
/// stretches (a cusp on the goal, a one-point trajectory) are left out.
pub(crate) fn stretches<'a>(
    trajectory: &'a Trajectory,
    vehicle: &VehicleParams,
    config: &TrackerConfig,
) -> impl Iterator<Item = Stretch<'a>> {
    let pts = &trajectory.points;
    let gears: Vec<usize> =
        std::iter::once(0).chain(trajectory.cusps.iter().copied()).chain(std::iter::once(pts.len() - 1)).collect();
    // Each gear's stretch, split before its last hooks (see `final_hooks`):
    // the vehicle stops there, swings its wheels at rest and drives the hook.
    let mut bounds = vec![0];
    for pair in gears.windows(2) {
        bounds.extend(final_hooks(trajectory, vehicle, config, pair[0], pair[1]));
        bounds.push(pair[1]);
    }
    let pairs: Vec<(usize, usize)> =
        bounds.windows(2).map(|pair| (pair[0], pair[1])).filter(|(lo, hi)| hi != lo).collect();
    pairs.into_iter().map(move |(lo, hi)| Stretch::new(trajectory, &gears, lo, hi))
}

/// Where the stretch `lo..=hi` of one gear ends in hooks: within
/// [`CREEP_ZONE_M`] of its end and more than the stop tolerance from it, each
/// point where the path's steering (of the curvature of the arcs between its
/// poses, exact for a path of arcs) turns by more than a swing
/// ([`SWING_RAD`]), in order.
///
/// A hook that short is over before the wheels, turning at their rate, have
/// swung into it while the vehicle creeps on, and the heading it turns is
/// lost at the goal. Stopping before it instead, the wheels are swung at
/// rest, as at a cusp, to the angle that turns the heading onto the hook's
/// end over its length, and held there. The last strokes into a pocket are
/// such hooks one after another. Without [`TrackerConfig::align_at_rest_rad`]
/// nothing is swung at rest, so no stretch is split.
fn final_hooks(
    trajectory: &Trajectory,
    vehicle: &VehicleParams,
    config: &TrackerConfig,
    lo: usize,
    hi: usize,
) -> Vec<usize> {
    if config.align_at_rest_rad.is_none() {
        return Vec::new();
    }
    let pts = &trajectory.points;
    let pose = |k: usize| Pose2::new(pts[k].x, pts[k].y, pts[k].theta);
    // The wheel angle of the arc from point `k` to the next, signed as the
    // profile's curvature is (per signed distance).
    let steer = |k: usize| {
        let sign = if pts[k + 1].reverse { -1.0 } else { 1.0 };
        steer_from_curvature(vehicle.wheelbase_m(), sign * arc_curvature(&pose(k), &pose(k + 1)))
    };
    let mut hooks: Vec<usize> = ((lo + 1)..hi)
        .rev()
        .take_while(|&k| pts[hi].s_m - pts[k].s_m < CREEP_ZONE_M)
        .filter(|&k| pts[hi].s_m - pts[k].s_m > config.stop_tolerance_m)
        .filter(|&k| (steer(k) - steer(k - 1)).abs() > SWING_RAD)
        .collect();
    hooks.reverse();
    hooks
}

/// One stretch of the trajectory, `points[lo..=hi]`, driven in one gear
/// without stopping.
pub(crate) struct Stretch<'a> {
    trajectory: &'a Trajectory,
    /// Indices of its first and last points.
    pub(crate) lo: usize,
    pub(crate) hi: usize,
    /// Whether it is driven in reverse, and the sign of its speed.
    pub(crate) reverse: bool,
    pub(crate) sign: Real,
    /// Whether it is a last hook (it starts at no change of gear), driven on
    /// one steering angle set at rest.
    pub(crate) hook: bool,
    /// Whether it ends a gear (at a cusp or the goal), where the stop is reported.
    pub(crate) ends_gear: bool,
    /// The pose it ends at.
    pub(crate) stop: Pose2,
}

/// Where the vehicle stands on its stretch in one step.
pub(crate) struct OnPath {
    /// The path step the vehicle is on (from point `i` to point `next`).
    pub(crate) i: usize,
    pub(crate) next: usize,
    /// The fraction along it; beyond [0, 1] before the stretch's start or past its end.
    pub(crate) frac: Real,
    /// Signed lateral error of the measured pose, left of travel, m.
    pub(crate) e: Real,
    /// Heading of travel along the path there, rad.
    pub(crate) path_heading: Real,
    /// Signed lateral error of the true pose, m, for the metrics.
    pub(crate) true_e: Real,
    /// How far along the path the vehicle stands, m.
    pub(crate) s_m: Real,
    /// Distance along the path left to the stretch's end, m (≥ 0).
    pub(crate) remaining_m: Real,
}

impl<'a> Stretch<'a> {
    /// The stretch `lo..=hi` (`lo < hi`) of `trajectory`, whose changes of gear are at `gears`.
    fn new(trajectory: &'a Trajectory, gears: &[usize], lo: usize, hi: usize) -> Self {
        let pts = &trajectory.points;
        let reverse = pts[(lo + 1).min(hi)].reverse;
        Self {
            trajectory,
            lo,
            hi,
            reverse,
            sign: if reverse { -1.0 } else { 1.0 },
            hook: !gears.contains(&lo),
            ends_gear: gears.contains(&hi),
            stop: Pose2::new(pts[hi].x, pts[hi].y, pts[hi].theta),
        }
    }

    /// The stretch's points.
    pub(crate) fn points(&self) -> &'a [TrajectoryPoint] {
        &self.trajectory.points[self.lo..=self.hi]
    }

    /// The trajectory's point `k` (any of them, not only the stretch's).
    pub(crate) fn point(&self, k: usize) -> &'a TrajectoryPoint {
        &self.trajectory.points[k]
    }

    /// Where the vehicle stands: `measured` (what the controllers see) and
    /// `pose` (the truth, for the metrics), searched from the path step `from`.
    pub(crate) fn locate(&self, from: usize, measured: &Pose2, pose: &Pose2) -> OnPath {
        let (lo, hi) = (self.lo, self.hi);
        let (i, frac, e, path_heading) = nearest_on_segment(self.trajectory, lo, hi, from, measured);
        let (_, _, true_e, _) = nearest_on_segment(self.trajectory, lo, hi, i.saturating_sub(2).max(lo), pose);
        let next = (i + 1).min(hi);
        let (a, b) = (self.point(i), self.point(next));
        let s_m = a.s_m + frac * (b.s_m - a.s_m);
        let remaining_m: Real = (self.point(hi).s_m - s_m).max(0.0);
        OnPath { i, next, frac, e, path_heading, true_e, s_m, remaining_m }
    }

    /// The distance along the path at `at`, its fraction held within the step, m.
    pub(crate) fn clamped_s(&self, at: &OnPath) -> Real {
        let (a, b) = (self.point(at.i), self.point(at.next));
        a.s_m + at.frac.clamp(0.0, 1.0) * (b.s_m - a.s_m)
    }

    /// The profile's speed at `at`, interpolated along the step, m/s.
    pub(crate) fn profile_speed(&self, at: &OnPath) -> Real {
        let (a, b) = (self.point(at.i), self.point(at.next));
        a.v_mps + at.frac * (b.v_mps - a.v_mps)
    }

    /// The profile's curvature at `at` (signed per signed distance), interpolated
    /// along the step, so the wheels turn as the profile timed them.
    pub(crate) fn curvature(&self, at: &OnPath) -> Real {
        let (lo, hi) = (self.lo, self.hi);
        // The stretch's first point takes the stretch's own curvature: a cusp
        // carries the one of the motion into it.
        let kappa_at = |k: usize| self.point(if k == lo { (lo + 1).min(hi) } else { k }).kappa;
        kappa_at(at.i) + at.frac.clamp(0.0, 1.0) * (kappa_at(at.next) - kappa_at(at.i))
    }
}

/// The reference point nearest to `pose` on the polyline `points[lo..=hi]`,
/// searched forward from `from`: (index of the segment start, fraction along
/// it, signed lateral error to the left of travel, heading of travel there).
fn nearest_on_segment(traj: &Trajectory, lo: usize, hi: usize, from: usize, pose: &Pose2) -> (usize, Real, Real, Real) {
    let pts = &traj.points;
    let mut best = (from, 0.0, Real::INFINITY, 0.0);
    // Squared distances pick the nearest; only it takes a square root.
    let mut best_d2 = Real::INFINITY;
    // A window ahead is enough: the vehicle moves a few centimetres per step.
    let start = from.clamp(lo, hi - 1);
    for i in start..(start + 200).min(hi) {
        let (a, b) = (pts[i], pts[i + 1]);
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let len2 = dx * dx + dy * dy;
        // The first and last steps extend beyond their ends, so a vehicle
        // slightly before the start or past the stop still gets a lateral error.
        let (t_min, t_max) =
            (if i == lo { Real::NEG_INFINITY } else { 0.0 }, if i + 1 == hi { Real::INFINITY } else { 1.0 });
        let t =
            if len2 > 0.0 { (((pose.x() - a.x) * dx + (pose.y() - a.y) * dy) / len2).clamp(t_min, t_max) } else { 0.0 };
        let (px, py) = (a.x + t * dx, a.y + t * dy);
        let (ex, ey) = (pose.x() - px, pose.y() - py);
        let d2 = ex * ex + ey * ey;
        if d2 < best_d2 {
            best_d2 = d2;
            let d = ex.hypot(ey);
            // Side: against the step's direction. Heading of travel: the path's
            // own tangent, interpolated, so it does not jump from step to step.
            let chord = if len2 > 0.0 { dy.atan2(dx) } else { a.theta };
            let cross = chord.cos() * (pose.y() - py) - chord.sin() * (pose.x() - px);
            let tangent = a.theta + t.clamp(0.0, 1.0) * normalize_angle(b.theta - a.theta);
            let heading = if b.reverse { tangent + std::f64::consts::PI } else { tangent };
            best = (i, t, if cross >= 0.0 { d } else { -d }, heading);
        }
    }
    if best.2.is_infinite() {
        let p = pts[hi];
        let heading = if p.reverse { p.theta + std::f64::consts::PI } else { p.theta };
        best = (hi, 0.0, 0.0, heading);
    }
    best
}

#[cfg(test)]
mod tests {
    use crate::test_paths::{arc_path, strokes};
    use crate::{TrackerConfig, track, track_from};
    use kinopath_vehicle_model::{Pose2, Real, VehicleParams, arc_pose};
    use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};

    #[test]
    fn a_last_hook_is_driven_from_rest_and_the_goal_heading_met() {
        // 10 m at 90 % of full lock, then 0.15 m at 90 % the other way: as
        // the search's exact ending can be. Creeping into the hook while the
        // wheels swing from lock to lock, they arrive when it is over.
        for (car, reverse) in [(VehicleParams::tpcap(), false), (VehicleParams::gaz_a65r32(), true)] {
            let kappa = 0.9 * car.kappa_max();
            let mut path = arc_path(kappa, 10.0, reverse);
            let end = path.last().unwrap().pose;
            let sign = if reverse { -1.0 } else { 1.0 };
            path.extend(
                (1..=3).map(|k| PathPoint { pose: arc_pose(end, -kappa, sign * 0.05 * Real::from(k)), reverse }),
            );
            let traj = profile(&path, &car, &ProfileConfig::default()).unwrap();
            let config = TrackerConfig { record_every: 1, ..TrackerConfig::for_vehicle(&car) };
            let drive = track_from(&traj, &car, &config, None).unwrap();
            let m = &drive.metrics;
            assert!(m.reached_goal, "{m:?}");
            assert!(m.goal_position_error_m < 0.02 && m.goal_heading_error_rad < 0.5_f64.to_radians(), "{m:?}");
            // One gear, one stop reported: the stop before the hook is not a segment's.
            assert_eq!(m.segment_stops.len(), 1);
            // From the stop before the hook on, the wheels only finish their
            // swing (within the alignment's tolerance) onto one angle, the
            // hook's way, and keep it: no correction wobbles them.
            let states = &drive.states;
            let moving = |k: usize| states[k].speed_mps != 0.0;
            let last_stop = (1..states.len() - 1).rev().find(|&k| !moving(k) && moving(k + 1)).unwrap();
            let held = states[states.len() - 1].steer_rad;
            let off: Vec<Real> = states[last_stop..].iter().map(|s| (s.steer_rad - held).abs()).collect();
            assert!(off[0] <= 0.03 && off.windows(2).all(|w| w[1] <= w[0]), "the wheels moved on the hook: {off:?}");
            assert!(held * kappa < 0.0, "{held}");
            // Without alignment at rest nothing is split: the hook is driven
            // on the path's feedback, and the goal is still reached.
            let moving_off = TrackerConfig { align_at_rest_rad: None, ..config.clone() };
            let drive = track_from(&traj, &car, &moving_off, None).unwrap();
            assert!(drive.metrics.reached_goal && drive.metrics.goal_position_error_m < 0.05, "{:?}", drive.metrics);
        }
    }

    #[test]
    fn the_last_strokes_into_a_pocket_are_each_driven_as_a_hook() {
        // A pocket's way in: after an approach, gears of a few centimetres
        // to a few decimetres, each of strokes at full lock one way, straight
        // and full lock the other way, as the pocket search gives them. Each
        // stroke within the last 0.3 m of its gear is driven on its own
        // angle from rest, and each gear crept to within a step of its end:
        // every stop within 1.2 mm and 0.012° (with one hook a gear, stopped
        // when 2 cm were left, 4.8 mm and 0.1°).
        let car = VehicleParams::tpcap();
        let k = car.kappa_max();
        let shuffle: &[(Real, Real)] = &[(k, 0.12), (0.0, 0.05), (-k, 0.15)];
        let back: &[(Real, Real)] = &[(-k, 0.1), (k, 0.14)];
        let approach: &[(Real, Real)] = &[(0.0, 3.0), (k, 0.12), (-k, 0.12)];
        let mut gears = vec![approach];
        for _ in 0..6 {
            gears.extend([back, shuffle]);
        }
        let path = strokes(Pose2::new(0.0, 0.0, 0.3), &gears, 0.07);
        let traj = profile(&path, &car, &ProfileConfig::default()).unwrap();
        let drive = track(&traj, &car, &TrackerConfig::for_vehicle(&car)).unwrap();
        let m = &drive.metrics;
        assert!(m.reached_goal, "{m:?}");
        assert_eq!(m.segment_stops.len(), gears.len());
        for (g, stop) in m.segment_stops.iter().enumerate() {
            assert!(stop.position_m < 0.002 && stop.heading_rad < 0.05_f64.to_radians(), "gear {g}: {stop:?}");
        }
    }
}
