#![doc = include_str!("../README.md")]
//!
//! # The limits
//!
//! The path is split into segments at cusps (where the direction of travel
//! changes); the vehicle is at rest at the start, at every cusp and at the goal.
//! Within a segment the speed at each point is the least of
//!
//! - the global limit (the vehicle's forward or reverse limit, or a lower one
//!   from [`ProfileConfig::speed_limit_mps`]);
//! - the curvature limit of equation (6), `sqrt(a_lat,max / κ)`, with `κ` the
//!   turn of the path at the point over the spacing, measured from the path's
//!   geometry, so a raw polyline gets slow corners;
//! - the deceleration limit of equation (7), `sqrt(v_next² + 2 a_dec Δs)`, run
//!   backwards from the end of the segment;
//! - the acceleration limit, the same run forwards from its start;
//! - (beyond the paper, on by default) the steering-rate limit: between two
//!   points the front wheels turn by `Δδ = |atan(L κ₂) − atan(L κ₁)|` (signed
//!   curvatures, `L` the wheelbase) while the vehicle covers `Δs`, so both
//!   points' speeds are held to `δ̇_max Δs / Δδ`, and a vehicle steering no
//!   faster than its actuator allows still follows the path's curvature. A
//!   kink of a raw polyline (the steering jumps within one step) is crossed at
//!   a crawl; a smooth path is not slowed. The first and last points of a
//!   segment take their neighbour's curvature here, because the vehicle sets
//!   its steering while at rest there.
//!
//! Between points the acceleration is constant, which gives each point's time.

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]

use kinopath_vehicle_model::{check, stretch_curvatures};

// Types this crate's API takes, re-exported so that one dependency is enough.
#[doc(no_inline)]
pub use kinopath_vehicle_model::check::Invalid;
#[doc(no_inline)]
pub use kinopath_vehicle_model::{Pose2, Real, VehicleError, VehicleParams, VehicleSpec};

/// One point of the input path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// The rear-axle pose.
    pub pose: Pose2,
    /// Whether the vehicle drives in reverse on the way to this point.
    pub reverse: bool,
}

/// Settings of the profile. What each setting trades is in `docs/tuning.md`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
#[non_exhaustive]
pub struct ProfileConfig {
    /// A global speed limit below the vehicle's own, m/s (0.01 … 100); `None`,
    /// the default, keeps the vehicle's forward and reverse limits.
    pub speed_limit_mps: Option<Real>,
    /// Hold the speed so the steering never has to turn faster than the
    /// vehicle's `max_steer_rate_radps` (see the crate documentation).
    /// Default `true`; `false` gives the paper's three limits alone.
    pub limit_steering_rate: bool,
}

impl ProfileConfig {
    /// Checks every value; the error names the bad field.
    pub fn validate(&self) -> Result<(), ProfileError> {
        // The vehicle's own speeds' range: a limit of 1e-300 m/s would never arrive.
        if let Some(limit) = self.speed_limit_mps {
            check::within("speed_limit_mps", limit, 0.01, 100.0, "must be finite and in [0.01, 100] m/s")?;
        }
        Ok(())
    }
}

impl Default for ProfileConfig {
    fn default() -> Self {
        Self { speed_limit_mps: None, limit_steering_rate: true }
    }
}

/// Why no profile could be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// A configuration value out of range.
    #[error("profile config {0}")]
    InvalidConfig(#[from] check::Invalid),
    /// A path pose with a NaN or infinite component.
    #[error("path pose {index} ({x}, {y}, {theta}) is not finite")]
    NonFinitePose {
        /// Its index.
        index: usize,
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
        /// Heading, rad.
        theta: Real,
    },
}

/// One point of the timed trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TrajectoryPoint {
    /// Time from the start, s.
    pub t_s: Real,
    /// Distance driven from the start, m (always increasing, reverse included).
    pub s_m: Real,
    /// Rear-axle x, m.
    pub x: Real,
    /// Rear-axle y, m.
    pub y: Real,
    /// Heading, rad.
    pub theta: Real,
    /// Curvature from the path's geometry (equation 6), 1/m, signed as
    /// `dθ/dσ` with `σ` the signed distance driven: positive means steering
    /// left in either direction. Equation 6 uses its magnitude. The first and
    /// last point of a segment carry their neighbour's; a segment of one
    /// step, which has no three points, takes the arc's between its poses'
    /// headings.
    pub kappa: Real,
    /// Speed, m/s (a magnitude; `reverse` gives the direction).
    pub v_mps: Real,
    /// Rate of change of the speed on the way to this point, m/s².
    pub a_mps2: Real,
    /// Driving in reverse on the way to this point.
    pub reverse: bool,
}

/// A timed trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Points in order, one per input pose.
    pub points: Vec<TrajectoryPoint>,
    /// Indices of the cusps (where the direction changes; speed 0 there).
    pub cusps: Vec<usize>,
}

impl Trajectory {
    /// Total time, s.
    #[must_use]
    pub fn duration_s(&self) -> Real {
        self.points.last().map_or(0.0, |p| p.t_s)
    }

    /// Total distance driven, m.
    #[must_use]
    pub fn length_m(&self) -> Real {
        self.points.last().map_or(0.0, |p| p.s_m)
    }

    /// Mean speed over the whole trajectory, m/s (0 for an empty or instant one).
    #[must_use]
    pub fn average_speed_mps(&self) -> Real {
        let t = self.duration_s();
        if t > 0.0 { self.length_m() / t } else { 0.0 }
    }
}

/// The steering-rate limit on the speeds of `v[lo..=hi]`: over each step the
/// wheels turn by `Δδ` in the time `2 Δs / (v₀ + v₁)`, so both ends are held
/// to `δ̇_max Δs / Δδ`. Steps of no length are left out (they take no time).
fn limit_steering_rate(signed: &[Real], step: &[Real], v: &mut [Real], lo: usize, hi: usize, vehicle: &VehicleParams) {
    if hi < lo + 2 {
        return;
    }
    let wheelbase = vehicle.wheelbase_m();
    // The vehicle sets its steering at rest at `lo`: its first step starts on
    // the segment's own curvature.
    let steer = |i: usize| (wheelbase * signed[i.max(lo + 1)]).atan();
    for i in lo..hi {
        let turn = (steer(i + 1) - steer(i)).abs();
        if turn > 0.0 && step[i + 1] > 0.0 {
            let bound = vehicle.max_steer_rate_radps() * step[i + 1] / turn;
            v[i] = v[i].min(bound);
            v[i + 1] = v[i + 1].min(bound);
        }
    }
}

/// The speed profile and timing of `path` for `vehicle`.
pub fn profile(
    path: &[PathPoint],
    vehicle: &VehicleParams,
    config: &ProfileConfig,
) -> Result<Trajectory, ProfileError> {
    config.validate()?;
    for (index, p) in path.iter().enumerate() {
        if !p.pose.is_finite() {
            return Err(ProfileError::NonFinitePose { index, x: p.pose.x(), y: p.pose.y(), theta: p.pose.theta() });
        }
    }
    let n = path.len();
    if n == 0 {
        return Ok(Trajectory { points: Vec::new(), cusps: Vec::new() });
    }
    // Direction of the motion into each point; the first point moves as the second.
    let reverse: Vec<bool> =
        (0..n).map(|i| if i == 0 { path.get(1).is_some_and(|p| p.reverse) } else { path[i].reverse }).collect();
    let cusps: Vec<usize> = (1..n.saturating_sub(1)).filter(|&i| reverse[i] != reverse[i + 1]).collect();
    let step: Vec<Real> =
        (0..n).map(|i| if i == 0 { 0.0 } else { path[i].pose.distance_to(&path[i - 1].pose) }).collect();

    let poses: Vec<Pose2> = path.iter().map(|p| p.pose).collect();
    let mut signed = vec![0.0; n];
    let mut v = vec![0.0; n];
    // Segments [lo, hi] between the start, the cusps and the goal.
    let bounds: Vec<usize> =
        std::iter::once(0).chain(cusps.iter().copied()).chain(std::iter::once(n.saturating_sub(1))).collect();
    let (a_lat, a_acc, a_dec) = (vehicle.max_lat_accel_mps2(), vehicle.max_accel_mps2(), vehicle.max_decel_mps2());
    for pair in bounds.windows(2) {
        let (lo, hi) = (pair[0], pair[1]);
        let backwards = reverse[(lo + 1).min(hi)];
        let mut top = if backwards { vehicle.max_reverse_speed_mps() } else { vehicle.max_forward_speed_mps() };
        if let Some(limit) = config.speed_limit_mps {
            top = top.min(limit);
        }
        // The ends carry their neighbour's curvature; a cusp keeps the one of
        // the motion into it, as its other fields do.
        let kappas = stretch_curvatures(&poses[lo..=hi]);
        for (i, &kappa) in (lo..=hi).zip(&kappas) {
            if i > lo || lo == 0 {
                signed[i] = kappa;
            }
            v[i] = if kappa == 0.0 { top } else { top.min((a_lat / kappa.abs()).sqrt()) };
        }
        if config.limit_steering_rate {
            limit_steering_rate(&signed, &step, &mut v, lo, hi, vehicle);
        }
        // At rest at both ends of the segment.
        v[lo] = 0.0;
        v[hi] = 0.0;
        // Equation (7) backwards: slow down in time for what comes next.
        for i in (lo..hi).rev() {
            v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * a_dec * step[i + 1]).sqrt());
        }
        // And the acceleration limit forwards.
        for i in lo + 1..=hi {
            v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * a_acc * step[i]).sqrt());
        }
    }

    let mut points = Vec::with_capacity(n);
    let (mut t, mut s) = (0.0, 0.0);
    for i in 0..n {
        let mut a = 0.0;
        if i > 0 && step[i] > 0.0 {
            let (v0, v1) = (v[i - 1], v[i]);
            let dt = if v0 + v1 > 0.0 {
                2.0 * step[i] / (v0 + v1)
            } else {
                // A single step from rest to rest: accelerate, then brake.
                let peak = (2.0 * step[i] * a_acc * a_dec / (a_acc + a_dec)).sqrt();
                peak / a_acc + peak / a_dec
            };
            a = (v1 * v1 - v0 * v0) / (2.0 * step[i]);
            t += dt;
            s += step[i];
        }
        let p = path[i].pose;
        points.push(TrajectoryPoint {
            t_s: t,
            s_m: s,
            x: p.x(),
            y: p.y(),
            theta: p.theta(),
            kappa: if reverse[i] { -signed[i] } else { signed[i] },
            v_mps: v[i],
            a_mps2: a,
            reverse: reverse[i],
        });
    }
    Ok(Trajectory { points, cusps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::arc_pose;
    use proptest::prelude::*;

    fn line(n: usize, spacing: Real, reverse: bool) -> Vec<PathPoint> {
        let sign = if reverse { -1.0 } else { 1.0 };
        (0..n).map(|i| PathPoint { pose: Pose2::new(sign * spacing * i as Real, 0.0, 0.0), reverse }).collect()
    }

    /// A path of arcs of random curvature and direction, 0.1 m apart.
    fn wiggly() -> impl Strategy<Value = Vec<PathPoint>> {
        proptest::collection::vec((-0.3..0.3_f64, 1..60_usize, any::<bool>()), 1..6).prop_map(|pieces| {
            let mut pose = Pose2::new(0.0, 0.0, 0.0);
            let mut out = vec![PathPoint { pose, reverse: pieces[0].2 }];
            for (kappa, steps, reverse) in pieces {
                for _ in 0..steps {
                    pose = arc_pose(pose, kappa, if reverse { -0.1 } else { 0.1 });
                    out.push(PathPoint { pose, reverse });
                }
            }
            out
        })
    }

    proptest! {
        #[test]
        fn speeds_respect_every_limit(
            path in wiggly(),
            limit in prop::option::of(0.2..20.0_f64),
            limit_steering_rate in any::<bool>(),
        ) {
            let bus = VehicleParams::gaz_a65r32();
            let config = ProfileConfig { speed_limit_mps: limit, limit_steering_rate };
            let tr = profile(&path, &bus, &config).unwrap();
            prop_assert_eq!(tr.points.len(), path.len());
            let eps = 1e-9;
            for (i, p) in tr.points.iter().enumerate() {
                let top = if p.reverse { bus.max_reverse_speed_mps() } else { bus.max_forward_speed_mps() };
                prop_assert!(p.v_mps >= 0.0 && p.v_mps <= top + eps);
                if let Some(l) = limit {
                    prop_assert!(p.v_mps <= l + eps);
                }
                if p.kappa != 0.0 {
                    prop_assert!(p.v_mps * p.v_mps * p.kappa.abs() <= bus.max_lat_accel_mps2() + 1e-6, "lateral limit at {i}");
                }
                prop_assert!(p.a_mps2 <= bus.max_accel_mps2() + 1e-6 && p.a_mps2 >= -bus.max_decel_mps2() - 1e-6, "a = {} at {i}", p.a_mps2);
                prop_assert!(p.v_mps.is_finite() && p.t_s.is_finite());
                if i > 0 {
                    prop_assert!(p.t_s >= tr.points[i - 1].t_s && p.s_m >= tr.points[i - 1].s_m);
                }
            }
            prop_assert_eq!(tr.points[0].v_mps, 0.0);
            prop_assert_eq!(tr.points.last().unwrap().v_mps, 0.0);
            for &c in &tr.cusps {
                prop_assert_eq!(tr.points[c].v_mps, 0.0);
            }
            if limit_steering_rate {
                // The wheels follow the path's curvature, steering no faster
                // than the actuator over the time each step takes.
                let bounds: Vec<usize> = std::iter::once(0).chain(tr.cusps.iter().copied()).chain(std::iter::once(path.len() - 1)).collect();
                for w in bounds.windows(2) {
                    let (lo, hi) = (w[0], w[1]);
                    if hi < lo + 2 {
                        continue;
                    }
                    let steer = |i: usize| (bus.wheelbase_m() * tr.points[i.max(lo + 1)].kappa).atan();
                    for i in lo..hi {
                        let (a, b) = (&tr.points[i], &tr.points[i + 1]);
                        let dt = b.t_s - a.t_s;
                        let turn = (steer(i + 1) - steer(i)).abs();
                        prop_assert!(turn <= bus.max_steer_rate_radps() * dt * (1.0 + 1e-9) + 1e-12, "steering {turn} rad in {dt} s at {i}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_kink_is_crossed_at_a_crawl_and_a_gentle_curve_is_not_slowed() {
        let bus = VehicleParams::gaz_a65r32();
        // 20 m straight, then 20 m of an arc at the full steering angle.
        let mut path = line(201, 0.1, false);
        let mut pose = path.last().unwrap().pose;
        for _ in 0..200 {
            pose = arc_pose(pose, bus.kappa_max(), 0.1);
            path.push(PathPoint { pose, reverse: false });
        }
        let limited = profile(&path, &bus, &ProfileConfig::default()).unwrap();
        let free =
            profile(&path, &bus, &ProfileConfig { limit_steering_rate: false, ..ProfileConfig::default() }).unwrap();
        // At the kink the wheels turn by the full angle within two steps (the
        // geometric curvature at the joint is half the arc's).
        let crawl = bus.max_steer_rate_radps() * 2.0 * 0.1 / bus.max_steer_rad();
        assert!(limited.points[200].v_mps <= crawl * 1.01, "{}", limited.points[200].v_mps);
        assert!(free.points[200].v_mps > 5.0 * crawl);
        assert!(limited.duration_s() > free.duration_s());
        // A gentle constant arc: the steering does not move, nothing changes.
        let mut arc = vec![PathPoint { pose: Pose2::new(0.0, 0.0, 0.0), reverse: false }];
        for _ in 0..300 {
            arc.push(PathPoint { pose: arc_pose(arc.last().unwrap().pose, 0.02, 0.1), reverse: false });
        }
        let a = profile(&arc, &bus, &ProfileConfig::default()).unwrap();
        let b = profile(&arc, &bus, &ProfileConfig { limit_steering_rate: false, ..ProfileConfig::default() }).unwrap();
        for (p, q) in a.points.iter().zip(&b.points) {
            assert!((p.v_mps - q.v_mps).abs() <= 1e-6 * q.v_mps.max(1.0));
        }
    }

    #[test]
    fn a_stroke_of_one_step_keeps_its_arc_curvature() {
        // A pocket's strokes: 1 m back at full lock, then 5 cm forward and
        // 5 cm back at full lock each way, one step each. The single-step
        // strokes' curvature comes from their headings, signed as dθ/dσ.
        let car = VehicleParams::tpcap();
        let k = car.kappa_max();
        let mut pose = Pose2::new(0.0, 0.0, 0.3);
        let mut path = vec![PathPoint { pose, reverse: true }];
        for _ in 0..10 {
            pose = arc_pose(pose, k, -0.1);
            path.push(PathPoint { pose, reverse: true });
        }
        for (kappa, d, reverse) in [(-k, 0.05, false), (k, -0.05, true)] {
            pose = arc_pose(pose, kappa, d);
            path.push(PathPoint { pose, reverse });
        }
        let tr = profile(&path, &car, &ProfileConfig::default()).unwrap();
        assert_eq!(tr.cusps, vec![10, 11]);
        let (forth, back) = (&tr.points[11], &tr.points[12]);
        assert!((forth.kappa + k).abs() < 1e-9 && (back.kappa - k).abs() < 1e-9, "{forth:?} {back:?}");
        // The cusp keeps the curvature of the motion into it.
        assert!((tr.points[10].kappa - k).abs() < 1e-3 * k, "{:?}", tr.points[10]);
    }

    #[test]
    fn a_long_straight_reaches_the_limit_and_stops() {
        let car = VehicleParams::tpcap();
        let tr = profile(&line(1001, 0.1, false), &car, &ProfileConfig::default()).unwrap();
        let top = tr.points.iter().map(|p| p.v_mps).fold(0.0, f64::max);
        assert!((top - car.max_forward_speed_mps()).abs() < 1e-9);
        // 100 m: 3.125 m speeding up at 1 m/s² to 2.5 m/s, the same slowing down.
        let expected = 2.0 * 2.5 + (100.0 - 2.0 * 3.125) / 2.5;
        assert!((tr.duration_s() - expected).abs() < 0.02, "{} vs {expected}", tr.duration_s());
        assert!((tr.length_m() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn tight_corners_of_a_polyline_are_slow() {
        let bus = VehicleParams::gaz_a65r32();
        // 50 m east, a 90° corner, 50 m north, 1 m apart.
        let mut path: Vec<PathPoint> =
            (0..=50).map(|i| PathPoint { pose: Pose2::new(f64::from(i), 0.0, 0.0), reverse: false }).collect();
        path.extend((1..=50).map(|i| PathPoint { pose: Pose2::new(50.0, f64::from(i), 1.57), reverse: false }));
        let paper = ProfileConfig { limit_steering_rate: false, ..ProfileConfig::default() };
        let tr = profile(&path, &bus, &paper).unwrap();
        let corner = &tr.points[50];
        // κ = (π/2) / 1 m: sqrt(0.5 / 1.571) = 0.56 m/s.
        assert!((corner.kappa - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert!((corner.v_mps - (0.5 / std::f64::consts::FRAC_PI_2).sqrt()).abs() < 1e-9);
        assert!(tr.points[25].v_mps > 3.0 * corner.v_mps);
        // The steering swings to its stop and back within 2 m: slower still.
        let limited = profile(&path, &bus, &ProfileConfig::default()).unwrap();
        assert!(limited.points[50].v_mps < corner.v_mps && limited.duration_s() > tr.duration_s());
    }

    #[test]
    fn cusps_stop_the_vehicle_and_reverse_uses_its_limit() {
        let bus = VehicleParams::gaz_a65r32();
        let mut path = line(101, 0.1, false);
        let turn = path.last().unwrap().pose;
        path.extend(
            (1..=100).map(|i| PathPoint { pose: Pose2::new(turn.x() - 0.1 * f64::from(i), 0.0, 0.0), reverse: true }),
        );
        let tr = profile(&path, &bus, &ProfileConfig::default()).unwrap();
        assert_eq!(tr.cusps, vec![100]);
        assert_eq!(tr.points[100].v_mps, 0.0);
        let back = tr.points[101..].iter().map(|p| p.v_mps).fold(0.0, f64::max);
        assert!(back <= bus.max_reverse_speed_mps() + 1e-12 && back > 1.0);
        assert!(tr.points[150].reverse && !tr.points[50].reverse);
    }

    #[test]
    fn degenerate_paths_are_defined() {
        let car = VehicleParams::tpcap();
        let empty = profile(&[], &car, &ProfileConfig::default()).unwrap();
        assert!(empty.points.is_empty() && empty.duration_s() == 0.0 && empty.average_speed_mps() == 0.0);
        let one = profile(&line(1, 0.1, false), &car, &ProfileConfig::default()).unwrap();
        assert_eq!(one.points.len(), 1);
        assert_eq!((one.points[0].v_mps, one.points[0].t_s), (0.0, 0.0));
        // Two poses: from rest to rest over one step, in a finite time.
        let two = profile(&line(2, 0.5, false), &car, &ProfileConfig::default()).unwrap();
        assert!(two.duration_s() > 0.0 && two.duration_s().is_finite());
        // Duplicate points cost no time and no distance.
        let mut dup = line(10, 0.1, false);
        dup.insert(5, dup[5]);
        let tr = profile(&dup, &car, &ProfileConfig::default()).unwrap();
        assert!(tr.points.iter().all(|p| p.v_mps.is_finite() && p.a_mps2.is_finite()));
        assert_eq!(tr.points[6].t_s, tr.points[5].t_s);
        // Consecutive cusps: back and forth one step each.
        let zig = vec![
            PathPoint { pose: Pose2::new(0.0, 0.0, 0.0), reverse: false },
            PathPoint { pose: Pose2::new(0.1, 0.0, 0.0), reverse: false },
            PathPoint { pose: Pose2::new(0.0, 0.0, 0.0), reverse: true },
            PathPoint { pose: Pose2::new(0.1, 0.0, 0.0), reverse: false },
        ];
        let tr = profile(&zig, &car, &ProfileConfig::default()).unwrap();
        assert_eq!(tr.cusps, vec![1, 2]);
        assert!(tr.points.iter().all(|p| p.v_mps == 0.0) && tr.duration_s() > 0.0);
    }

    #[test]
    fn bad_input_is_named() {
        let car = VehicleParams::tpcap();
        for bad in [0.0, -1.0, f64::NAN, 1e-300, 1e300] {
            let err = profile(
                &line(3, 0.1, false),
                &car,
                &ProfileConfig { speed_limit_mps: Some(bad), ..ProfileConfig::default() },
            )
            .unwrap_err();
            assert!(err.to_string().contains("speed_limit_mps"), "{err}");
        }
        let mut path = line(3, 0.1, false);
        path[1].pose = Pose2::new(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            profile(&path, &car, &ProfileConfig::default()),
            Err(ProfileError::NonFinitePose { index: 1, .. })
        ));
    }
}
