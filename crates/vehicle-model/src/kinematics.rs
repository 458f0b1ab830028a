//! The kinematic bicycle model of the rear-axle centre: exact integration along
//! constant-curvature arcs, and a fixed time step for simulation.

use crate::{Point2, Pose2, Real, VehicleParams};

/// Below this |κ·s| an arc is integrated as a straight line plus its second-order
/// correction, which is exact to rounding there and avoids dividing by κ ≈ 0.
const STRAIGHT_TURN_RAD: Real = 1e-9;

/// The curvature at each pose of one gear's stretch of a path, from its
/// geometry (equation 6 of the paper): the change of the direction of motion
/// at a pose over the spacing, signed positive turning left as the poses run
/// (negate it for a stretch driven in reverse to have the steering's sign).
/// Repeated poses are looked past, to the nearest distinct one either side;
/// the first and last pose carry their neighbour's, and a stretch of one step
/// the curvature of the arc its two poses' headings give. This is what the
/// velocity profile times the wheels by, and so what a tracker is asked to
/// steer.
#[must_use]
pub fn stretch_curvatures(poses: &[Pose2]) -> Vec<Real> {
    match poses.len() {
        0 => Vec::new(),
        1 => vec![0.0],
        2 => vec![arc_curvature(&poses[0], &poses[1]); 2],
        n => (0..n).map(|i| turn_curvature(poses, i.clamp(1, n - 2))).collect(),
    }
}

/// Equation 6 at `poses[i]`, an inner pose; 0 where no distinct pose lies on
/// one side.
fn turn_curvature(poses: &[Pose2], i: usize) -> Real {
    let b = poses[i];
    let distinct = |k: &usize| poses[*k].distance_to(&b) > 0.0;
    let (Some(before), Some(after)) = ((0..i).rev().find(distinct), (i + 1..poses.len()).find(distinct)) else {
        return 0.0;
    };
    let (a, c) = (poses[before], poses[after]);
    let (d1x, d1y) = (b.x() - a.x(), b.y() - a.y());
    let (d2x, d2y) = (c.x() - b.x(), c.y() - b.y());
    let (l1, l2) = (d1x.hypot(d1y), d2x.hypot(d2y));
    let turn = (d1x * d2y - d1y * d2x).atan2(d1x * d2x + d1y * d2y);
    turn / (0.5 * (l1 + l2))
}

/// The curvature of the arc from `a` to `b`, tangent to both headings,
/// signed positive turning left as the poses run (negate it for a step
/// driven in reverse to have the steering's sign): the arc turns by `Δθ`
/// over `chord · (Δθ/2) / sin(Δθ/2)`. A stretch of one step has no three
/// poses to give equation 6, but the headings are there; a parking stroke
/// of a few centimetres at full lock is no straight line.
#[must_use]
pub fn arc_curvature(a: &Pose2, b: &Pose2) -> Real {
    let turn = crate::normalize_angle(b.theta() - a.theta());
    let chord = a.distance_to(b);
    if chord == 0.0 || turn == 0.0 {
        return 0.0;
    }
    let half = 0.5 * turn;
    turn / (chord * half / half.sin())
}

/// Path curvature (1/m, positive to the left) of a bicycle with front-wheel angle
/// `steer_rad`.
#[must_use]
pub fn curvature_from_steer(wheelbase_m: Real, steer_rad: Real) -> Real {
    steer_rad.tan() / wheelbase_m
}

/// The front-wheel angle (rad) that drives curvature `kappa` (1/m).
#[must_use]
pub fn steer_from_curvature(wheelbase_m: Real, kappa: Real) -> Real {
    (kappa * wheelbase_m).atan()
}

/// The pose after moving the rear-axle centre `distance_m` along an arc of
/// curvature `kappa` (1/m, positive to the left when driving forward).
/// A negative distance drives in reverse along the same circle, so
/// `arc_pose(arc_pose(p, k, s), k, -s)` is `p` again.
#[must_use]
pub fn arc_pose(pose: Pose2, kappa: Real, distance_m: Real) -> Pose2 {
    let (s0, c0) = pose.theta().sin_cos();
    arc_from(pose, (s0, c0), kappa, distance_m).0
}

/// [`arc_pose`] given the sine and cosine of the start's heading, with the
/// sine and cosine of the end's raw heading (before it is brought into
/// (−π, π]) where they were taken.
fn arc_from(pose: Pose2, (s0, c0): (Real, Real), kappa: Real, distance_m: Real) -> (Pose2, Option<(Real, Real)>) {
    let theta0 = pose.theta();
    let turn = kappa * distance_m;
    if turn.abs() < STRAIGHT_TURN_RAD {
        // sin(θ+δ) − sin θ ≈ δ cos θ − δ²/2 sin θ, divided by κ.
        let half = 0.5 * turn;
        let end = Pose2::new(
            pose.x() + distance_m * (c0 - half * s0),
            pose.y() + distance_m * (s0 + half * c0),
            theta0 + turn,
        );
        return (end, None);
    }
    let theta1 = theta0 + turn;
    let (s1, c1) = theta1.sin_cos();
    let end = Pose2::new(pose.x() + (s1 - s0) / kappa, pose.y() - (c1 - c0) / kappa, theta1);
    (end, (end.theta().to_bits() == theta1.to_bits()).then_some((s1, c1)))
}

/// A pose with the sine and cosine of its heading, taken once: for the
/// many body points and arcs placed from one pose. Every value is the same,
/// bit for bit, as [`Pose2::point_transform`] and [`arc_pose`] give.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedPose {
    /// The pose.
    pub pose: Pose2,
    sin: Real,
    cos: Real,
}

impl PlacedPose {
    /// `pose`, its heading's sine and cosine taken.
    #[must_use]
    pub fn new(pose: Pose2) -> Self {
        let (sin, cos) = pose.theta().sin_cos();
        Self { pose, sin, cos }
    }

    /// The sine and cosine of the heading.
    #[must_use]
    pub fn sin_cos(&self) -> (Real, Real) {
        (self.sin, self.cos)
    }

    /// A point of the vehicle's frame in the world, as [`Pose2::transform_point`].
    #[must_use]
    pub fn to_world(&self, p: Point2) -> Point2 {
        let (s, c) = (self.sin, self.cos);
        Point2::new(self.pose.x() + c * p.x - s * p.y, self.pose.y() + s * p.x + c * p.y)
    }

    /// [`arc_pose`] from this pose, placed: the end's sine and cosine are
    /// those the arc took where its heading needed no bringing into range.
    #[must_use]
    pub fn along_arc(&self, kappa: Real, distance_m: Real) -> Self {
        match arc_from(self.pose, (self.sin, self.cos), kappa, distance_m) {
            (pose, Some((sin, cos))) => Self { pose, sin, cos },
            (pose, None) => Self::new(pose),
        }
    }
}

/// One simulation input: the commanded front-wheel angle and the signed speed
/// (negative in reverse).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BicycleInput {
    /// Front-wheel angle, rad, positive to the left.
    pub steer_rad: Real,
    /// Signed speed of the rear-axle centre, m/s (negative when reversing).
    pub speed_mps: Real,
}

/// Advances `pose` by `dt_s` seconds at constant input. The wheel angle is held
/// to the vehicle's mechanical stop (±`max_steer_rad`); rate limits belong to the
/// actuator model of the caller. The step is exact for constant input.
#[must_use]
pub fn simulate_step(vehicle: &VehicleParams, pose: Pose2, input: BicycleInput, dt_s: Real) -> Pose2 {
    let steer = input.steer_rad.clamp(-vehicle.max_steer_rad(), vehicle.max_steer_rad());
    arc_pose(pose, curvature_from_steer(vehicle.wheelbase_m(), steer), input.speed_mps * dt_s)
}

/// Counts the reversals of a steering angle's motion, as the tracker's
/// direction corrections count the wheels': each time the angle turns back
/// by more than the dead band from its last turning point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteeringReversals {
    dead_band_rad: Real,
    /// The last turning point, or the start until the angle first moves
    /// beyond the dead band.
    extreme: Real,
    /// The direction of motion since the last turning point (0 before the first).
    trend: Real,
    count: usize,
}

impl SteeringReversals {
    /// A counter starting at angle `start_rad`.
    #[must_use]
    pub fn new(start_rad: Real, dead_band_rad: Real) -> Self {
        Self { dead_band_rad, extreme: start_rad, trend: 0.0, count: 0 }
    }

    /// The reversals of a whole sequence of angles, counted from its first
    /// (0 for an empty one).
    pub fn of(angles: impl IntoIterator<Item = Real>, dead_band_rad: Real) -> usize {
        let mut angles = angles.into_iter();
        let Some(first) = angles.next() else { return 0 };
        let mut counter = Self::new(first, dead_band_rad);
        angles.for_each(|a| counter.push(a));
        counter.count()
    }

    /// The reversals of the steering a path of these curvatures asks for
    /// (of `atan(L·κ)`, [`steer_from_curvature`]), counted from the first.
    pub fn of_curvatures(kappas: impl IntoIterator<Item = Real>, wheelbase_m: Real, dead_band_rad: Real) -> usize {
        Self::of(kappas.into_iter().map(|k| steer_from_curvature(wheelbase_m, k)), dead_band_rad)
    }

    /// [`Self::of_curvatures`] of a path driven from rest with the wheels
    /// straight, as a drive starts: counted from a straight wheel, so that a
    /// path whose first turn the wheels must swing to, and then back from,
    /// is charged that reversal as the tracker's corrections are.
    pub fn of_curvatures_from_straight(
        kappas: impl IntoIterator<Item = Real>,
        wheelbase_m: Real,
        dead_band_rad: Real,
    ) -> usize {
        Self::of_curvatures(std::iter::once(0.0).chain(kappas), wheelbase_m, dead_band_rad)
    }

    /// Takes the next angle.
    pub fn push(&mut self, angle_rad: Real) {
        let moved = angle_rad - self.extreme;
        if self.trend == 0.0 {
            if moved.abs() > self.dead_band_rad {
                self.trend = moved.signum();
                self.extreme = angle_rad;
            }
        } else if moved * self.trend > 0.0 {
            self.extreme = angle_rad;
        } else if moved.abs() > self.dead_band_rad {
            self.count += 1;
            self.trend = -self.trend;
            self.extreme = angle_rad;
        }
    }

    /// Takes the steering angles (`atan(L·κ)`, [`steer_from_curvature`]) of
    /// these curvatures, in order.
    pub fn push_curvatures(&mut self, kappas: impl IntoIterator<Item = Real>, wheelbase_m: Real) {
        for k in kappas {
            self.push(steer_from_curvature(wheelbase_m, k));
        }
    }

    /// Reversals so far.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pose() -> impl Strategy<Value = Pose2> {
        (-100.0..100.0_f64, -100.0..100.0_f64, -3.2..3.2_f64).prop_map(|(x, y, t)| Pose2::new(x, y, t))
    }

    proptest! {
        #[test]
        fn forward_then_backward_returns(p in pose(), kappa in -0.5..0.5_f64, s in -30.0..30.0_f64) {
            let q = arc_pose(arc_pose(p, kappa, s), kappa, -s);
            prop_assert!(p.distance_to(&q) < 1e-9, "{p:?} -> {q:?}");
            prop_assert!(p.heading_error_to(&q) < 1e-9);
        }

        #[test]
        fn arc_keeps_distance_to_its_centre(p in pose(), kappa in 0.01..0.5_f64, s in -30.0..30.0_f64) {
            // The centre of the turning circle lies 1/κ to the left of the heading.
            let r = 1.0 / kappa;
            let cx = p.x() - r * p.theta().sin();
            let cy = p.y() + r * p.theta().cos();
            let q = arc_pose(p, kappa, s);
            prop_assert!(((q.x() - cx).hypot(q.y() - cy) - r).abs() < 1e-8);
        }

        #[test]
        fn a_placed_pose_gives_what_the_pose_gives_bit_for_bit(
            p in pose(),
            kappa in prop_oneof![Just(0.0), Just(1e-12), -0.5..0.5_f64],
            s in -30.0..30.0_f64,
            (u, v) in (-6.0..6.0_f64, -3.0..3.0_f64),
        ) {
            // Along arcs that wrap past ±π too, from a placed pose and from
            // the end's own placing: the same poses and body points.
            // Bits, so that a zero of the other sign counts as different.
            let bits = |q: &Pose2| [q.x().to_bits(), q.y().to_bits(), q.theta().to_bits()];
            let point_bits = |q: Point2| [q.x.to_bits(), q.y.to_bits()];
            let placed = PlacedPose::new(p);
            let point = Point2::new(u, v);
            prop_assert_eq!(point_bits(placed.to_world(point)), point_bits(p.transform_point(point)));
            let end = placed.along_arc(kappa, s);
            let q = arc_pose(p, kappa, s);
            prop_assert_eq!(bits(&end.pose), bits(&q));
            prop_assert_eq!(point_bits(end.to_world(point)), point_bits(q.transform_point(point)));
            let again = end.along_arc(kappa, 0.5 * s);
            let r = arc_pose(q, kappa, 0.5 * s);
            prop_assert_eq!(bits(&again.pose), bits(&r));
            prop_assert_eq!(point_bits(again.to_world(point)), point_bits(r.transform_point(point)));
        }

        #[test]
        fn tiny_curvature_matches_straight_line(p in pose(), s in -10.0..10.0_f64) {
            let q = arc_pose(p, 1e-13, s);
            prop_assert!((q.x() - (p.x() + s * p.theta().cos())).abs() < 1e-9);
            prop_assert!((q.y() - (p.y() + s * p.theta().sin())).abs() < 1e-9);
        }
    }

    #[test]
    fn full_steer_arc_has_minimum_turning_radius() {
        for vehicle in [VehicleParams::gaz_a65r32(), VehicleParams::tpcap()] {
            let start = Pose2::new(0.0, 0.0, 0.0);
            let r = vehicle.min_turning_radius_m();
            // Half a turn at full steer ends one diameter to the left, heading back.
            let input = BicycleInput { steer_rad: vehicle.max_steer_rad(), speed_mps: 1.0 };
            let mut pose = start;
            let steps = 10_000;
            let dt = std::f64::consts::PI * r / f64::from(steps);
            for _ in 0..steps {
                pose = simulate_step(&vehicle, pose, input, dt);
            }
            assert!(pose.x().abs() < 1e-6, "{pose:?}");
            assert!((pose.y() - 2.0 * r).abs() < 1e-6, "{pose:?}");
            assert!((pose.theta().abs() - std::f64::consts::PI).abs() < 1e-6);
        }
    }

    #[test]
    fn steering_is_held_at_the_mechanical_stop() {
        let v = VehicleParams::tpcap();
        let p = Pose2::new(0.0, 0.0, 0.0);
        let over = simulate_step(&v, p, BicycleInput { steer_rad: 1.5, speed_mps: 2.0 }, 0.5);
        let at = simulate_step(&v, p, BicycleInput { steer_rad: v.max_steer_rad(), speed_mps: 2.0 }, 0.5);
        assert_eq!(over, at);
    }

    #[test]
    fn steer_and_curvature_are_inverse() {
        let k = curvature_from_steer(2.8, 0.3);
        assert!((steer_from_curvature(2.8, k) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn steering_reversals_are_its_turning_points_beyond_the_dead_band() {
        // Left, back through straight to the right, back to straight: two.
        assert_eq!(SteeringReversals::of([0.0, 0.1, 0.2, 0.1, 0.0, -0.1, -0.2, -0.1, 0.0], 0.01), 2);
        // A wobble within the dead band is none; one beyond it is two.
        assert_eq!(SteeringReversals::of([0.0, 0.3, 0.295, 0.3, 0.3], 0.01), 0);
        assert_eq!(SteeringReversals::of([0.0, 0.3, 0.28, 0.3, 0.3], 0.01), 2);
        // Counted from the start: a first move within the dead band sets no trend.
        assert_eq!(SteeringReversals::of([0.0, 0.005, 0.0, 0.005], 0.01), 0);
        assert_eq!(SteeringReversals::of([], 0.01), 0);
        // A path that starts at full left lock and straightens asks for none
        // from its own start, but one from straight wheels, which swing left
        // to it and then back.
        let kappas = [0.2, 0.2, 0.1, 0.0];
        assert_eq!(SteeringReversals::of_curvatures(kappas, 2.8, 0.01), 0);
        assert_eq!(SteeringReversals::of_curvatures_from_straight(kappas, 2.8, 0.01), 1);
        // Straight from the start, or turning one way all along: no more.
        assert_eq!(SteeringReversals::of_curvatures_from_straight([0.0, 0.1, 0.2], 2.8, 0.01), 0);
    }
}
