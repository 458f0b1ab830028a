//! The control laws: the steering command from the errors against the path
//! (the PID or rear-wheel feedback, and the angle a last hook is held on),
//! and the speed from the profile, the braking curves and the wheels' lag.

use crate::config::{CREEP_ZONE_M, SWING_RAD};
use crate::stretch::{OnPath, Stretch};
use crate::{Controller, TrackerConfig};
use kinopath_vehicle_model::{Pose2, Real, VehicleParams, normalize_angle, steer_from_curvature};
use kinopath_velocity_profile::TrajectoryPoint;

/// The share of the deceleration limit the tracker brakes at on its own
/// braking curves, leaving the rest for the speed loop to catch up with.
const BRAKING: Real = 0.7;

/// The lateral loop's gains at one speed.
struct Gains {
    /// Spatial natural frequency `ω`, 1/m.
    omega: Real,
    /// The PID's gains over distance on `e` (rad/m), `de/ds` (rad) and `∫e ds` (rad/m²).
    kp: Real,
    kd: Real,
    ki: Real,
}

impl Gains {
    /// The gains from `ω` and `ζ`, with `ω` lowered at speed so that `ω v`
    /// stays under its ceiling (gain scheduling) and the rate-limited
    /// steering can keep up.
    fn at_speed(vehicle: &VehicleParams, config: &TrackerConfig, speed: Real) -> Self {
        let omega = config.natural_frequency_per_m.min(config.max_natural_frequency_radps / speed.abs().max(1e-6));
        let wheelbase = vehicle.wheelbase_m();
        let (kp, kd) = (wheelbase * omega * omega, 2.0 * config.damping * omega * wheelbase);
        // `K_i` is a share of this step's `K_p`, so a term wound up at low
        // speed does not outlast the gain it was sized against.
        let ki = config.integral_ratio_per_m * kp;
        Self { omega, kp, kd, ki }
    }
}

/// The lateral controller over one stretch.
#[derive(Default)]
pub(crate) struct Lateral {
    /// The integral state `∫e ds`, m².
    integral: Real,
    /// The angle a last hook is driven on, set at its first step, rad.
    held: Option<Real>,
}

impl Lateral {
    /// The steering command, rad, for the vehicle at `at` on `stretch`, seen
    /// at `measured`, moving at `speed` (signed, m/s).
    pub(crate) fn command(
        &mut self,
        vehicle: &VehicleParams,
        config: &TrackerConfig,
        stretch: &Stretch<'_>,
        at: &OnPath,
        measured: &Pose2,
        speed: Real,
    ) -> Real {
        let gains = Gains::at_speed(vehicle, config, speed);
        let sign = stretch.sign;
        // In reverse the same law runs in the frame of travel, its steering flipped.
        let travel_heading = if stretch.reverse { measured.theta() + std::f64::consts::PI } else { measured.theta() };
        let theta_e = normalize_angle(travel_heading - at.path_heading);
        let integral_term = self.integrate(config, &gains, at.e, speed.abs() * config.dt_s);
        let kappa_ref = stretch.curvature(at);
        // In the frame of travel the heading turns by `sign·κ` per metre.
        let travel_steer = match config.controller {
            Controller::Pid => {
                let feed_forward = sign * steer_from_curvature(vehicle.wheelbase_m(), kappa_ref);
                // de/ds is the sine of the heading error in the frame of travel.
                feed_forward - (gains.kp * at.e + integral_term + gains.kd * theta_e.sin())
            }
            Controller::RearWheelFeedback => {
                let turn = rear_wheel_feedback(config.damping, &gains, sign * kappa_ref, at.e, theta_e);
                (vehicle.wheelbase_m() * turn).atan() - integral_term
            }
        };
        let max = vehicle.max_steer_rad();
        let command = (sign * travel_steer).clamp(-max, max);
        if !stretch.hook {
            return command;
        }
        // A last hook is driven on one angle, the one that turns the heading
        // onto the stop's over what is left: the path's feedback would only
        // wobble the wheels over a few centimetres.
        *self.held.get_or_insert_with(|| {
            let kappa = normalize_angle(stretch.stop.theta() - measured.theta()) / (sign * at.remaining_m.max(1e-3));
            steer_from_curvature(vehicle.wheelbase_m(), kappa).clamp(-max, max)
        })
    }

    /// Integrates `e` over `ds` and returns the integral term, rad.
    fn integrate(&mut self, config: &TrackerConfig, gains: &Gains, e: Real, ds: Real) -> Real {
        // Only near the path, so joining it from afar winds nothing up.
        if e.abs() < 0.1 {
            self.integral += e * ds;
        }
        // The state is held where the term meets its limit (anti-windup).
        if gains.ki > 0.0 {
            let most = config.integral_limit_rad / gains.ki;
            self.integral = self.integral.clamp(-most, most);
        }
        gains.ki * self.integral
    }
}

/// Samson's rear-wheel feedback in the frame of travel: the rate of turn
/// per metre, 1/m, for the path's `kappa_t`, the lateral error `e` and the
/// heading error `theta_e`.
fn rear_wheel_feedback(damping: Real, gains: &Gains, kappa_t: Real, e: Real, theta_e: Real) -> Real {
    // The path's turn carried over the errors, less K_θ θ_e and K_e e sinc θ_e,
    // with K_e = ω² and K_θ = 2ζω, so that near the path it is the PID's
    // second-order loop.
    let omega = gains.omega;
    let sinc = if theta_e.abs() < 1e-9 { 1.0 } else { theta_e.sin() / theta_e };
    let carried = kappa_t * theta_e.cos() / (1.0 - kappa_t * e).max(0.1);
    carried - 2.0 * damping * omega * theta_e - omega * omega * e * sinc
}

/// The speed controller over one stretch.
pub(crate) struct Longitudinal {
    /// The speeds to brake to from each of the stretch's points ([`braking_ahead`]), m/s.
    ahead: Vec<Real>,
    /// The speed loop's integral state, m.
    integral: Real,
    /// Whether the wheels are still being set at rest before moving off.
    aligning: bool,
}

impl Longitudinal {
    /// At rest at the start of `stretch`.
    pub(crate) fn new(stretch: &Stretch<'_>, vehicle: &VehicleParams, config: &TrackerConfig) -> Self {
        Self {
            ahead: braking_ahead(stretch.points(), BRAKING * vehicle.max_decel_mps2()),
            integral: 0.0,
            aligning: config.align_at_rest_rad.is_some(),
        }
    }

    /// The next signed speed, m/s, from `speed`, the vehicle at `at` with its
    /// wheels `behind` their command by that much, rad.
    pub(crate) fn speed(
        &mut self,
        vehicle: &VehicleParams,
        config: &TrackerConfig,
        stretch: &Stretch<'_>,
        at: &OnPath,
        behind: Real,
        speed: Real,
    ) -> Real {
        // At rest before the stretch, the wheels turn in place until they are there.
        if self.aligning {
            self.aligning = config.align_at_rest_rad.is_some_and(|tolerance| behind > tolerance);
        }
        let v_profile = stretch.profile_speed(at);
        let v_ref = self.reference(vehicle, config, stretch, at, v_profile, behind);
        let (dt, creep) = (config.dt_s, config.creep_speed_mps);
        let err_v = v_ref - speed.abs();
        self.integral = (self.integral + err_v * dt).clamp(-1.0, 1.0);
        // The profile's own acceleration as feed-forward, so the speed does
        // not lag behind it into the stop; only while both the profile and
        // the vehicle are above creeping speed, or its braking could hold a
        // slow vehicle short of the stop point.
        let following = v_profile > creep && speed.abs() > creep;
        let accel_ff = if following { stretch.point(at.next).a_mps2 } else { 0.0 };
        let decel = vehicle.max_decel_mps2();
        let mut accel = (accel_ff + config.speed_kp_per_s * err_v + config.speed_ki_per_s2 * self.integral)
            .clamp(-decel, vehicle.max_accel_mps2());
        // At the stop point: brake fully, and forget the speed loop's history.
        if v_ref == 0.0 {
            accel = -decel;
            self.integral = 0.0;
        }
        // Near the stop point, brake exactly as hard as stopping there needs.
        let to_go = at.remaining_m.max(1e-3);
        let needed = speed * speed / (2.0 * to_go);
        if needed >= 0.8 * decel {
            accel = accel.min(-needed.min(decel));
        }
        let magnitude = (speed.abs() + accel * dt).max(0.0);
        if self.aligning {
            self.integral = 0.0;
            return 0.0;
        }
        stretch.sign * if v_ref == 0.0 && magnitude < decel * dt { 0.0 } else { magnitude }
    }

    /// The speed to follow, m/s (unsigned): the profile's, under the braking
    /// curves and the wheels' lag, above a creeping floor, 0 at the stop.
    fn reference(
        &self,
        vehicle: &VehicleParams,
        config: &TrackerConfig,
        stretch: &Stretch<'_>,
        at: &OnPath,
        v_profile: Real,
        behind: Real,
    ) -> Real {
        let (remaining, creep) = (at.remaining_m, config.creep_speed_mps);
        let top = if stretch.reverse { vehicle.max_reverse_speed_mps() } else { vehicle.max_forward_speed_mps() };
        // A braking curve short of the deceleration limit towards the stop,
        // leaving the rest for the speed loop to catch up with.
        let decel = vehicle.max_decel_mps2();
        let braking = (2.0 * BRAKING * decel * remaining).sqrt();
        // The same curve runs towards each of the profile's slower points
        // ahead, so that a kink is braked for from afar.
        let next = stretch.point(at.next);
        let from_next = (self.ahead[at.next - stretch.lo].powi(2)
            + 2.0 * BRAKING * decel * (next.s_m - stretch.clamped_s(at)))
        .sqrt();
        let braking = braking.min(from_next);
        // Creeping only to leave a stop and to reach one: in between the
        // profile's own low speeds (a steering-rate limit at a kink) hold,
        // above a floor that keeps the vehicle from stalling.
        let progress = (at.s_m - stretch.point(stretch.lo).s_m).max(0.0);
        let floor = if progress.min(remaining) < CREEP_ZONE_M { creep } else { 0.1 * creep };
        // Wheels still swinging: slow down so that the vehicle goes no more
        // than `wheel_lag_m` before they are there, or the heading falls
        // behind the path's, which a path at full lock cannot take back.
        let catch_up = if behind > SWING_RAD {
            config.wheel_lag_m * vehicle.max_steer_rate_radps() / behind
        } else {
            Real::INFINITY
        };
        // Braking from creeping speed at a step's distance from the stop
        // point, the vehicle stops within millimetres of it.
        if remaining <= (creep * config.dt_s).min(config.stop_tolerance_m) {
            0.0
        } else {
            v_profile.max(floor).min(braking).min(top).min(catch_up.max(0.1 * creep))
        }
    }
}

/// For each point of one stretch, the highest speed from which the vehicle,
/// braking at `decel`, comes down to the profile's speed at every point
/// after it (and at it) by the time it gets there: the profile's slower
/// points ahead (where the wheels swing at a kink) seen from afar.
///
/// Braking into a kink on the speed loop alone, the vehicle comes in fast,
/// the wheels swing late, and the heading lost has the feedback steer past
/// the path's angle (to the lock) and back: a correction the path never
/// asked for.
fn braking_ahead(pts: &[TrajectoryPoint], decel: Real) -> Vec<Real> {
    // An interval is entered at the lower of its ends' speeds: the wheels'
    // command, interpolated along it, swings from its start.
    let mut out: Vec<Real> =
        pts.iter().zip(pts.iter().skip(1).chain(pts.last())).map(|(p, next)| p.v_mps.min(next.v_mps)).collect();
    for k in (0..pts.len().saturating_sub(1)).rev() {
        let from_next = (out[k + 1] * out[k + 1] + 2.0 * decel * (pts[k + 1].s_m - pts[k].s_m)).sqrt();
        out[k] = out[k].min(from_next);
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::test_paths::{arc_from, arc_path, run, strokes};
    use crate::{Controller, DrivenState, TrackerConfig, track, track_from};
    use kinopath_vehicle_model::{Pose2, Real, VehicleParams, steer_from_curvature};
    use kinopath_velocity_profile::{ProfileConfig, profile};

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
        /// A straight line or a constant-radius arc, forwards or in reverse,
        /// joined from a pose off it: the error dies away, the goal is
        /// reached, and the wheels never pass their angle or rate.
        #[test]
        fn lines_and_arcs_are_joined_and_held(
            tpcap in proptest::bool::ANY,
            reverse in proptest::bool::ANY,
            fraction in -0.7..0.7_f64,
            straight in proptest::bool::ANY,
            lateral in -0.3..0.3_f64,
            heading in -0.05..0.05_f64,
        ) {
            let vehicle = if tpcap { VehicleParams::tpcap() } else { VehicleParams::gaz_a65r32() };
            let kappa = if straight { 0.0 } else { fraction * vehicle.kappa_max() };
            let start = Pose2::new(1.0, 2.0, 0.4);
            let path = arc_from(start, kappa, 100.0, reverse);
            let traj = profile(&path, &vehicle, &ProfileConfig::default()).unwrap();
            let config = TrackerConfig { record_every: 1, ..TrackerConfig::for_vehicle(&vehicle) };
            let off = Pose2::new(start.x() - lateral * start.theta().sin(), start.y() + lateral * start.theta().cos(), start.theta() + heading);
            let drive = track_from(&traj, &vehicle, &config, Some(off)).unwrap();
            let m = &drive.metrics;
            proptest::prop_assert!(m.reached_goal);
            proptest::prop_assert!(m.goal_position_error_m < 0.05, "goal error {}", m.goal_position_error_m);
            // At speed the loop is slowed (ω·v ≤ 1 rad/s), so the error dies
            // away over tens of metres; by the last stretch it is gone.
            let worst = |from: f64, to: f64| {
                drive.states.iter().filter(|s| s.t_s >= from * m.travel_time_s && s.t_s <= to * m.travel_time_s)
                    .map(|s| s.cross_track_m.abs()).fold(0.0, f64::max)
            };
            let (early, late) = (worst(0.0, 0.5), worst(0.85, 1.0));
            proptest::prop_assert!(late < 0.02 && late <= 0.25 * early + 0.005, "error {early} early, {late} late");
            let rate = vehicle.max_steer_rate_radps() * config.dt_s * (1.0 + 1e-9);
            for w in drive.states.windows(2) {
                proptest::prop_assert!(w[1].steer_rad.abs() <= vehicle.max_steer_rad() + 1e-12);
                proptest::prop_assert!((w[1].steer_rad - w[0].steer_rad).abs() <= rate);
            }
        }
    }

    #[test]
    fn rear_wheel_feedback_joins_an_arc_from_an_offset_forwards_and_in_reverse() {
        // The TPCAP car started 0.3 m beside an arc at half lock, each way:
        // the error dies away and the goal is reached within a few centimetres.
        let car = VehicleParams::tpcap();
        let config = TrackerConfig { controller: Controller::RearWheelFeedback, ..TrackerConfig::for_vehicle(&car) };
        for reverse in [false, true] {
            let path = arc_path(0.5 * car.kappa_max(), 25.0, reverse);
            let traj = profile(&path, &car, &ProfileConfig::default()).unwrap();
            let beside = Pose2::new(0.3 * (-0.3_f64).sin(), 0.3 * 0.3_f64.cos(), 0.3);
            let drive = track_from(&traj, &car, &config, Some(beside)).unwrap();
            assert!(drive.metrics.reached_goal, "reverse {reverse}");
            assert!(drive.metrics.goal_position_error_m < 0.03, "reverse {reverse}: {:?}", drive.metrics);
            let late = drive.states.iter().filter(|s| s.t_s > 0.5 * drive.metrics.travel_time_s);
            assert!(late.map(|s| s.cross_track_m.abs()).fold(0.0, Real::max) < 0.02, "reverse {reverse}");
        }
    }

    #[test]
    fn a_straight_line_is_joined_from_an_offset_and_held() {
        let bus = VehicleParams::gaz_a65r32();
        let path = arc_path(0.0, 120.0, false);
        let offset = Pose2::new(0.5 * (-0.3_f64).sin(), 0.5 * 0.3_f64.cos(), 0.3);
        let drive = run(&path, &bus, Some(offset));
        assert!(drive.metrics.reached_goal);
        // The last half of the drive is on the line.
        let late: Vec<&DrivenState> =
            drive.states.iter().filter(|s| s.t_s > 0.5 * drive.metrics.travel_time_s).collect();
        assert!(
            late.iter().all(|s| s.cross_track_m.abs() < 0.01),
            "{:?}",
            late.iter().map(|s| s.cross_track_m).fold(0.0, f64::max)
        );
        assert!(drive.metrics.goal_position_error_m < 0.05, "{}", drive.metrics.goal_position_error_m);
    }

    #[test]
    fn arcs_forward_and_reverse_are_tracked_closely() {
        for vehicle in [VehicleParams::gaz_a65r32(), VehicleParams::tpcap()] {
            for reverse in [false, true] {
                let kappa = 0.5 * vehicle.kappa_max();
                let drive = run(&arc_path(kappa, 40.0, reverse), &vehicle, None);
                let m = &drive.metrics;
                assert!(m.reached_goal);
                assert!(
                    m.max_cross_track_m < 0.05,
                    "{} reverse={reverse}: max error {}",
                    vehicle.name(),
                    m.max_cross_track_m
                );
                assert!(
                    m.goal_position_error_m < 0.05,
                    "{} reverse={reverse}: goal error {}",
                    vehicle.name(),
                    m.goal_position_error_m
                );
                assert!(drive.states.iter().all(|s| s.steer_rad.abs() <= vehicle.max_steer_rad() + 1e-12));
                if reverse {
                    assert!(drive.states.iter().all(|s| s.speed_mps <= 0.0));
                }
            }
        }
    }

    #[test]
    fn a_kink_is_braked_for_and_the_wheels_swing_onto_the_new_arc() {
        // The bus on 8 m at 90 % of full lock one way and 8 m the other: the
        // wheels swing lock to lock at the kink. Braking into it on the speed
        // loop alone, the bus came in fast, the wheels swung late, and the
        // feedback caught the lost heading by steering 0.042 rad past the new
        // arc's angle; braked for from afar, it is 0.014 rad.
        let bus = VehicleParams::gaz_a65r32();
        let kappa = 0.9 * bus.kappa_max();
        let path = strokes(Pose2::new(0.0, 0.0, 0.0), &[&[(kappa, 8.0), (-kappa, 8.0)]], 0.1);
        let traj = profile(&path, &bus, &ProfileConfig::default()).unwrap();
        let drive = track(&traj, &bus, &TrackerConfig { record_every: 1, ..TrackerConfig::for_vehicle(&bus) }).unwrap();
        let m = &drive.metrics;
        assert!(m.reached_goal && m.goal_position_error_m < 0.005, "{m:?}");
        let arc = steer_from_curvature(bus.wheelbase_m(), -kappa);
        let past = drive.states.iter().map(|s| arc - s.steer_rad).fold(Real::NEG_INFINITY, Real::max);
        assert!(past < 0.02, "the wheels went {past} rad past the arc's angle");
    }
}
