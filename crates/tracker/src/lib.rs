//! Closed-loop tracking of a timed trajectory by a simulated car: the
//! kinematic bicycle of `kinopath-vehicle-model` at a fixed step, a steering
//! actuator limited in angle and rate, the paper's PID on the cross-track
//! error (equation 5) with a curvature feed-forward (or, chosen in
//! [`TrackerConfig::controller`], rear-wheel feedback), and a PI speed loop.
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
//!
//! ```
//! use kinopath_tracker::{TrackerConfig, track};
//! use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};
//! use kinopath_vehicle_model::{Pose2, VehicleParams};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let car = VehicleParams::tpcap();
//! let path: Vec<PathPoint> = (0..=300).map(|i| PathPoint { pose: Pose2::new(0.1 * f64::from(i), 0.0, 0.0), reverse: false }).collect();
//! let trajectory = profile(&path, &car, &ProfileConfig::default())?;
//! let drive = track(&trajectory, &car, &TrackerConfig::for_vehicle(&car))?;
//! assert!(drive.metrics.goal_position_error_m < 0.05);
//! # Ok(())
//! # }
//! ```

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]

pub use kinopath_vehicle_model::SteeringReversals;
use kinopath_vehicle_model::{
    BicycleInput, Pose2, Real, VehicleParams, arc_curvature, normalize_angle, simulate_step, steer_from_curvature,
};
use kinopath_velocity_profile::{Trajectory, TrajectoryPoint};

/// Within this distance of leaving or reaching a stop the vehicle may creep
/// faster than the profile (which is 0 there), m.
const CREEP_ZONE_M: Real = 0.3;

/// Wheels this far behind their command are swinging (from lock to lock,
/// say) and hold the speed down ([`TrackerConfig::wheel_lag_m`]), rad; a
/// smaller lag, such as a noisy command's jitter, does not.
const SWING_RAD: Real = 0.05;

/// Seeded disturbances, to judge tracking under imperfect sensing.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Disturbance {
    /// Seed of the noise.
    pub seed: u64,
    /// Standard deviation of the noise on the measured position, m.
    pub position_noise_m: Real,
    /// Standard deviation of the noise on the measured heading, rad.
    pub heading_noise_rad: Real,
    /// Delay between the steering command and the actuator, s.
    pub steering_delay_s: Real,
}

impl Disturbance {
    /// The default disturbances: 2 cm and 0.5° of measurement noise and a
    /// 50 ms steering delay.
    #[must_use]
    pub fn default_noise(seed: u64) -> Self {
        Self { seed, position_noise_m: 0.02, heading_noise_rad: 0.5_f64.to_radians(), steering_delay_s: 0.05 }
    }
}

/// The lateral controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Controller {
    /// The paper's PID on the cross-track error, with a curvature
    /// feed-forward (equation 5; see the crate documentation).
    #[default]
    Pid,
    /// Rear-wheel feedback (Samson 1995): the path's curvature carried over
    /// the lateral and heading errors, and feedback on both, the gains from
    /// the same `ω` and `ζ` as the PID's.
    RearWheelFeedback,
}

/// Settings of the simulation and the controllers.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct TrackerConfig {
    /// Simulation step, s (0.0001 … 1).
    pub dt_s: Real,
    /// The lateral controller: the paper's PID (default) or rear-wheel feedback.
    pub controller: Controller,
    /// Spatial natural frequency ω of the lateral loop at low speed, 1/m.
    pub natural_frequency_per_m: Real,
    /// Ceiling on the loop's natural frequency in time, rad/s: above
    /// `max_rate / ω` m/s the spatial frequency is lowered to it, so the
    /// steering never has to move faster than its actuator can.
    pub max_natural_frequency_radps: Real,
    /// Damping ratio ζ of the lateral loop.
    pub damping: Real,
    /// Integral gain as a fraction of the (scheduled) proportional gain, 1/m.
    pub integral_ratio_per_m: Real,
    /// The integral term is clamped to ± this, rad (anti-windup).
    pub integral_limit_rad: Real,
    /// Proportional gain of the speed loop, 1/s.
    pub speed_kp_per_s: Real,
    /// Integral gain of the speed loop, 1/s².
    pub speed_ki_per_s2: Real,
    /// Speed at which the vehicle creeps to a stop point, m/s.
    pub creep_speed_mps: Real,
    /// A stop point (a cusp, the goal, or the start of a last hook) is
    /// reached when the vehicle is at rest within this of it, m. It creeps
    /// on until one step of creeping (`creep_speed_mps × dt_s`) is left, or
    /// this if less, and brakes there.
    pub stop_tolerance_m: Real,
    /// Before moving off from rest (at the start, at every cusp and before a
    /// last hook of a segment, see the crate documentation) the
    /// vehicle turns its wheels to within this of the steering command, rad,
    /// so a segment that begins on a curve is not entered with the wheels
    /// still on the last one's; `None` moves off at once.
    pub align_at_rest_rad: Option<Real>,
    /// How far the vehicle may go while its wheels catch up with their
    /// command, m: when they are `Δ` behind it, more than 0.05 rad, the speed
    /// is held to `wheel_lag_m × max_steer_rate / Δ` (not below a tenth of
    /// the creep speed), so a swing from lock to lock is made nearly at rest
    /// rather than driven through, leaving the heading behind the path's
    /// (which a path at full lock cannot take back). 0.01 m by default.
    pub wheel_lag_m: Real,
    /// A change of steering direction smaller than this is not counted as a
    /// direction correction, rad.
    pub correction_dead_band_rad: Real,
    /// Time constant of the pose estimate, s: each step the estimate is
    /// predicted by the vehicle model from the wheels' angle and the speed,
    /// then moved `dt / τ` of the way to the measured pose (a complementary
    /// filter). Without noise the prediction is exact and the estimate is the
    /// true pose; with noise it passes `≈ √(dt / 2τ)` of it (16 % at the defaults).
    pub pose_filter_time_constant_s: Real,
    /// The simulation gives up after this long, s: at most
    /// [`Self::MAX_STEPS`] steps of `dt_s`.
    pub max_time_s: Real,
    /// Record the driven pose every this many steps (≥ 1).
    pub record_every: usize,
    /// Optional disturbances.
    pub disturbance: Option<Disturbance>,
}

impl TrackerConfig {
    /// The finest simulation step, s.
    pub const MIN_DT_S: Real = 1e-4;
    /// The most steps a simulation may take (`max_time_s / dt_s`): 5.5
    /// hours of driving at the default step, some 10 s of simulation (10⁷
    /// steps took over 30 s).
    pub const MAX_STEPS: Real = 2e6;

    /// The default settings for `vehicle` (see [`TrackerConfig::default`]):
    /// the gains follow from them and the vehicle's wheelbase at every step,
    /// so one set serves every vehicle.
    #[must_use]
    pub fn for_vehicle(vehicle: &VehicleParams) -> Self {
        let _ = vehicle;
        Self::default()
    }

    /// Checks every value; the error names the first bad field.
    pub fn validate(&self) -> Result<(), TrackError> {
        check("dt_s", self.dt_s, true)?;
        check("natural_frequency_per_m", self.natural_frequency_per_m, true)?;
        check("max_natural_frequency_radps", self.max_natural_frequency_radps, true)?;
        check("damping", self.damping, true)?;
        check("integral_ratio_per_m", self.integral_ratio_per_m, false)?;
        check("integral_limit_rad", self.integral_limit_rad, false)?;
        check("speed_kp_per_s", self.speed_kp_per_s, false)?;
        check("speed_ki_per_s2", self.speed_ki_per_s2, false)?;
        check("creep_speed_mps", self.creep_speed_mps, true)?;
        check("stop_tolerance_m", self.stop_tolerance_m, true)?;
        if let Some(tolerance) = self.align_at_rest_rad {
            check("align_at_rest_rad", tolerance, true)?;
        }
        check("wheel_lag_m", self.wheel_lag_m, true)?;
        check("correction_dead_band_rad", self.correction_dead_band_rad, false)?;
        check("pose_filter_time_constant_s", self.pose_filter_time_constant_s, true)?;
        check("max_time_s", self.max_time_s, true)?;
        let invalid = |field, value, requirement| Err(TrackError::InvalidConfig { field, value, requirement });
        if !(self.dt_s >= Self::MIN_DT_S && self.dt_s <= 1.0) {
            return invalid("dt_s", self.dt_s, "in [0.0001, 1] s");
        }
        // The simulation's work and memory grow with its steps.
        let steps = self.max_time_s / self.dt_s;
        if steps > Self::MAX_STEPS {
            return invalid("max_time_s", self.max_time_s, "at most 2e6 steps of dt_s");
        }
        if self.record_every == 0 {
            return invalid("record_every", 0.0, "at least 1");
        }
        if let Some(d) = &self.disturbance {
            check("disturbance.position_noise_m", d.position_noise_m, false)?;
            check("disturbance.heading_noise_rad", d.heading_noise_rad, false)?;
            check("disturbance.steering_delay_s", d.steering_delay_s, false)?;
            // Past these the drive is no longer a drive: noise of metres,
            // headings noisier than a half turn, a delay of more than 10 s.
            for (field, value, max, requirement) in [
                ("disturbance.position_noise_m", d.position_noise_m, 10.0, "at most 10 m"),
                ("disturbance.heading_noise_rad", d.heading_noise_rad, std::f64::consts::PI, "at most pi rad"),
                ("disturbance.steering_delay_s", d.steering_delay_s, 10.0, "at most 10 s"),
            ] {
                if value > max {
                    return invalid(field, value, requirement);
                }
            }
        }
        Ok(())
    }
}

impl Default for TrackerConfig {
    /// Spatial natural frequency 0.5 /m (at most 1 rad/s in time), damping
    /// 0.9 (see the crate documentation), 0.01 s steps, no disturbances.
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            controller: Controller::Pid,
            natural_frequency_per_m: 0.5,
            max_natural_frequency_radps: 1.0,
            damping: 0.9,
            integral_ratio_per_m: 0.02,
            integral_limit_rad: 0.02,
            speed_kp_per_s: 3.0,
            speed_ki_per_s2: 0.3,
            creep_speed_mps: 0.3,
            stop_tolerance_m: 0.02,
            align_at_rest_rad: Some(0.02),
            wheel_lag_m: 0.01,
            correction_dead_band_rad: 0.01,
            pose_filter_time_constant_s: 0.2,
            max_time_s: 600.0,
            record_every: 10,
            disturbance: None,
        }
    }
}

/// Why a simulation could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    /// A configuration value out of range.
    #[error("tracker config `{field}` = {value:?} is invalid: must be finite and {requirement}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// The value.
        value: Real,
        /// What it must be.
        requirement: &'static str,
    },
}

/// How well the drive followed the path.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Metrics {
    /// Largest cross-track error, m.
    pub max_cross_track_m: Real,
    /// Mean absolute cross-track error, m.
    pub mean_cross_track_m: Real,
    /// Root-mean-square cross-track error, m.
    pub rms_cross_track_m: Real,
    /// Distance from the final rear-axle position to the goal's, m.
    pub goal_position_error_m: Real,
    /// Heading difference at the end, rad.
    pub goal_heading_error_rad: Real,
    /// Time to the final stop, s.
    pub travel_time_s: Real,
    /// Distance driven over travel time, m/s.
    pub average_speed_mps: Real,
    /// Times the wheels (the steering actuator) reversed their direction of
    /// motion by more than the dead band.
    pub direction_corrections: usize,
    /// Whether the simulation ended at the goal (not by the time limit).
    pub reached_goal: bool,
    /// Where the vehicle stopped at the end of each segment driven in one
    /// gear (at each cusp, then the goal), against the path's pose there.
    pub segment_stops: Vec<StopError>,
}

/// How far from its stop point a segment of the drive ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct StopError {
    /// Distance of the rear axle from the stop point's, m.
    pub position_m: Real,
    /// Heading difference, rad.
    pub heading_rad: Real,
}

/// One recorded state of the drive.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DrivenState {
    /// Time, s.
    pub t_s: Real,
    /// True rear-axle pose.
    pub pose: Pose2,
    /// Signed speed, m/s (negative in reverse).
    pub speed_mps: Real,
    /// Front-wheel angle, rad.
    pub steer_rad: Real,
    /// Signed cross-track error, m.
    pub cross_track_m: Real,
}

/// The simulated drive.
#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    /// Recorded states.
    pub states: Vec<DrivenState>,
    /// Summary.
    pub metrics: Metrics,
}

/// Gaussian noise from a seeded `SplitMix64` (Box–Muller), the same on every platform.
struct Noise(u64);

impl Noise {
    fn unit(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as Real / (1u64 << 53) as Real
    }
    fn gaussian(&mut self) -> Real {
        let u = self.unit().max(1e-300);
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The share of the deceleration limit the tracker brakes at on its own
/// braking curves, leaving the rest for the speed loop to catch up with.
const BRAKING: Real = 0.7;

/// For each point of one gear's stretch, the highest speed from which the
/// vehicle, braking at `decel`, comes down to the profile's speed at every
/// point after it (and at it) by the time it gets there: the profile's
/// slower points ahead (where the wheels swing at a kink) seen from afar.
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

/// Where the stretch `lo..=hi` of one gear ends in hooks: within
/// [`CREEP_ZONE_M`] of its end and more than the stop tolerance from it, each
/// point where the path's steering (of the curvature of the arcs between its
/// poses, exact for a path of arcs) turns by more than a swing
/// ([`SWING_RAD`]), in order. A hook that short is over before the wheels,
/// turning at their rate, have swung into it while the vehicle creeps on,
/// and the heading it turns is lost at the goal; stopping before it, the
/// wheels are swung at rest (as at a cusp) to the angle that turns the
/// heading onto the hook's end over its length, and held (the path's
/// feedback would only wobble them over a few centimetres). The last
/// strokes into a pocket are such hooks one after another. Without
/// [`TrackerConfig::align_at_rest_rad`] nothing is swung at rest, and no
/// stretch is split.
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

fn check(field: &'static str, value: Real, positive: bool) -> Result<(), TrackError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        Err(TrackError::InvalidConfig { field, value, requirement: if positive { "> 0" } else { ">= 0" } })
    }
}

/// Simulates the vehicle driving `trajectory` from its first pose.
pub fn track(trajectory: &Trajectory, vehicle: &VehicleParams, config: &TrackerConfig) -> Result<Drive, TrackError> {
    let start = trajectory.points.first().map(|p| Pose2::new(p.x, p.y, p.theta));
    track_from(trajectory, vehicle, config, start)
}

/// Simulates the vehicle driving `trajectory` from `start` (the trajectory's
/// first pose when `None`), such as a pose off the path, to see it converge.
// One simulation loop whose stages (sense, steer, actuate, drive, measure)
// read best in order; splitting it is left for when a second controller
// (Stanley or pure pursuit) shares the loop.
#[allow(clippy::too_many_lines)]
pub fn track_from(
    trajectory: &Trajectory,
    vehicle: &VehicleParams,
    config: &TrackerConfig,
    start: Option<Pose2>,
) -> Result<Drive, TrackError> {
    config.validate()?;
    let pts = &trajectory.points;
    let Some(first) = pts.first() else {
        return Ok(Drive { states: Vec::new(), metrics: Metrics { reached_goal: true, ..Metrics::default() } });
    };
    let last = pts[pts.len() - 1];
    let goal = Pose2::new(last.x, last.y, last.theta);
    let gears: Vec<usize> =
        std::iter::once(0).chain(trajectory.cusps.iter().copied()).chain(std::iter::once(pts.len() - 1)).collect();
    // Each gear's stretch, split before its last hooks (see `final_hooks`):
    // the vehicle stops there, swings its wheels at rest and drives the hook.
    let mut bounds = vec![0];
    for pair in gears.windows(2) {
        bounds.extend(final_hooks(trajectory, vehicle, config, pair[0], pair[1]));
        bounds.push(pair[1]);
    }
    let mut noise = config.disturbance.as_ref().map(|d| Noise(d.seed));
    let delay_steps = config.disturbance.as_ref().map_or(0, |d| (d.steering_delay_s / config.dt_s).round() as usize);
    let mut pending: std::collections::VecDeque<Real> = std::iter::repeat_n(0.0, delay_steps).collect();

    let mut pose = start.unwrap_or(Pose2::new(first.x, first.y, first.theta));
    let mut estimate = pose;
    let gain = (config.dt_s / config.pose_filter_time_constant_s).min(1.0);
    let (mut steer, mut speed) = (0.0_f64, 0.0_f64);
    let (mut t, mut travelled) = (0.0, 0.0);
    let mut states = Vec::new();
    let (mut sum_e, mut sum_e2, mut max_e, mut samples) = (0.0, 0.0, 0.0_f64, 0usize);
    let mut corrections = SteeringReversals::new(steer, config.correction_dead_band_rad);
    let mut reached = true;
    let mut step_count = 0usize;
    let mut last_error = 0.0;
    let mut segment_stops = Vec::new();
    for pair in bounds.windows(2) {
        let (lo, hi) = (pair[0], pair[1]);
        if hi == lo {
            continue;
        }
        let reverse = pts[(lo + 1).min(hi)].reverse;
        let sign = if reverse { -1.0 } else { 1.0 };
        let (mut index, mut integral) = (lo, 0.0);
        let ahead = braking_ahead(&pts[lo..=hi], BRAKING * vehicle.max_decel_mps2());
        let mut speed_integral = 0.0;
        let mut aligning = config.align_at_rest_rad.is_some();
        // A last hook is driven on one steering angle, set at rest: the
        // one that turns the heading onto the stop's over what is left.
        let (hook, mut held) = (!gears.contains(&lo), None);
        let stop = Pose2::new(pts[hi].x, pts[hi].y, pts[hi].theta);
        loop {
            // What the controller sees: the pose estimate, corrected towards
            // the (noisy) measurement.
            let measured = match (&mut noise, &config.disturbance) {
                (Some(n), Some(d)) => {
                    let z = Pose2::new(
                        pose.x() + d.position_noise_m * n.gaussian(),
                        pose.y() + d.position_noise_m * n.gaussian(),
                        pose.theta() + d.heading_noise_rad * n.gaussian(),
                    );
                    estimate = Pose2::new(
                        estimate.x() + gain * (z.x() - estimate.x()),
                        estimate.y() + gain * (z.y() - estimate.y()),
                        estimate.theta() + gain * normalize_angle(z.theta() - estimate.theta()),
                    );
                    estimate
                }
                _ => pose,
            };
            let (i, frac, e, path_heading) = nearest_on_segment(trajectory, lo, hi, index, &measured);
            index = i;
            let (_, _, true_e, _) = nearest_on_segment(trajectory, lo, hi, index.saturating_sub(2).max(lo), &pose);
            let next = (i + 1).min(hi);
            // How far along the path the vehicle stands, m.
            let s_here = pts[i].s_m + frac * (pts[next].s_m - pts[i].s_m);
            let remaining: Real = (pts[hi].s_m - s_here).max(0.0);
            let to_stop = pose.distance_to(&stop);
            // Stopped at the end of the segment: on to the next one.
            if (remaining <= config.stop_tolerance_m || to_stop <= config.stop_tolerance_m) && speed.abs() < 1e-3 {
                break;
            }
            if t > config.max_time_s {
                reached = false;
                break;
            }
            // Lateral: PID over distance travelled, with curvature feed-forward.
            // Gains from ω and ζ, with ω lowered at speed (gain scheduling).
            let ds = speed.abs() * config.dt_s;
            let omega = config.natural_frequency_per_m.min(config.max_natural_frequency_radps / speed.abs().max(1e-6));
            let wheelbase = vehicle.wheelbase_m();
            let (kp, kd) = (wheelbase * omega * omega, 2.0 * config.damping * omega * wheelbase);
            // de/ds is the sine of the heading error in the frame of travel.
            let travel_heading = if reverse { measured.theta() + std::f64::consts::PI } else { measured.theta() };
            let de_ds = normalize_angle(travel_heading - path_heading).sin();
            // Integrate only near the path, so joining it from afar winds nothing up.
            // The state is `∫e ds` and the term is scheduled with the gains,
            // `K_i ∫e ds` with `K_i` the ratio times this step's `K_p`: a term
            // wound up at low speed does not outlast the proportional gain it
            // was sized against when the gains are lowered at speed. The
            // state is held where the term meets its limit (anti-windup).
            let ki = config.integral_ratio_per_m * kp;
            if e.abs() < 0.1 {
                integral += e * ds;
            }
            if ki > 0.0 {
                let most = config.integral_limit_rad / ki;
                integral = integral.clamp(-most, most);
            }
            let integral_term = ki * integral;
            // The profile's curvature (signed per signed distance), interpolated
            // along the step, so the wheels turn as the profile timed them; the
            // segment's first point takes the segment's own (a cusp carries
            // the one of the motion into it).
            let kappa_at = |k: usize| pts[if k == lo { (lo + 1).min(hi) } else { k }].kappa;
            let kappa_ref = kappa_at(i) + frac.clamp(0.0, 1.0) * (kappa_at(next) - kappa_at(i));
            // In the frame of travel the heading turns by `sign·κ` per metre.
            let travel_steer = match config.controller {
                Controller::Pid => {
                    let feed_forward = sign * steer_from_curvature(vehicle.wheelbase_m(), kappa_ref);
                    feed_forward - (kp * e + integral_term + kd * de_ds)
                }
                Controller::RearWheelFeedback => {
                    // Samson's law in the frame of travel, per metre: the
                    // path's turn carried over the errors, less K_θ θ_e and
                    // K_e e sinc θ_e, with K_e = ω² and K_θ = 2ζω so that
                    // near the path it is the PID's second-order loop.
                    let theta_e = normalize_angle(travel_heading - path_heading);
                    let kappa_t = sign * kappa_ref;
                    let sinc = if theta_e.abs() < 1e-9 { 1.0 } else { theta_e.sin() / theta_e };
                    let carried = kappa_t * theta_e.cos() / (1.0 - kappa_t * e).max(0.1);
                    let turn = carried - 2.0 * config.damping * omega * theta_e - omega * omega * e * sinc;
                    (wheelbase * turn).atan() - integral_term
                }
            };
            let mut command = (sign * travel_steer).clamp(-vehicle.max_steer_rad(), vehicle.max_steer_rad());
            if hook {
                command = *held.get_or_insert_with(|| {
                    let kappa = normalize_angle(stop.theta() - measured.theta()) / (sign * remaining.max(1e-3));
                    steer_from_curvature(wheelbase, kappa).clamp(-vehicle.max_steer_rad(), vehicle.max_steer_rad())
                });
            }
            // The actuator: delayed, rate-limited, held at its stops.
            pending.push_back(command);
            let target = pending.pop_front().unwrap_or(command);
            let max_change = vehicle.max_steer_rate_radps() * config.dt_s;
            steer = (steer + (target - steer).clamp(-max_change, max_change))
                .clamp(-vehicle.max_steer_rad(), vehicle.max_steer_rad());
            // Direction corrections: reversals of the wheels' motion
            // by more than the dead band, counted from the last turning point.
            corrections.push(steer);
            // At rest before the segment: steer in place until the wheels are there.
            if aligning {
                aligning = config.align_at_rest_rad.is_some_and(|tolerance| (command - steer).abs() > tolerance);
            }

            // Longitudinal: follow the profile, creep to the stop point, brake at it.
            let v_profile = pts[i].v_mps + frac * (pts[next].v_mps - pts[i].v_mps);
            let top = if reverse { vehicle.max_reverse_speed_mps() } else { vehicle.max_forward_speed_mps() };
            // A braking curve at 70 % of the deceleration limit, leaving the rest
            // for the speed loop to catch up with.
            let decel = vehicle.max_decel_mps2();
            let braking = (2.0 * BRAKING * decel * remaining).sqrt();
            // The same curve towards each of the profile's slower points
            // ahead ([`braking_ahead`]).
            let s_now = pts[i].s_m + frac.clamp(0.0, 1.0) * (pts[next].s_m - pts[i].s_m);
            let braking =
                braking.min((ahead[next - lo].powi(2) + 2.0 * BRAKING * decel * (pts[next].s_m - s_now)).sqrt());
            // Creeping only to leave a stop and to reach one: in between the
            // profile's own low speeds (a steering-rate limit at a kink) hold,
            // above a floor that keeps the vehicle from stalling.
            let progress = (s_here - pts[lo].s_m).max(0.0);
            let floor = if progress.min(remaining) < CREEP_ZONE_M {
                config.creep_speed_mps
            } else {
                0.1 * config.creep_speed_mps
            };
            // Wheels behind their command (a swing from lock to lock the
            // actuator is still making): slow down so that the vehicle goes
            // no more than `lag_m` before they are there, or the heading falls
            // behind the path's, which a path at full lock cannot take back.
            let behind = (command - steer).abs();
            let catch_up = if behind > SWING_RAD {
                config.wheel_lag_m * vehicle.max_steer_rate_radps() / behind
            } else {
                Real::INFINITY
            };
            // Braking from creeping speed at a step's distance from the stop
            // point, the vehicle stops within millimetres of it.
            let v_ref = if remaining <= (config.creep_speed_mps * config.dt_s).min(config.stop_tolerance_m) {
                0.0
            } else {
                v_profile.max(floor).min(braking).min(top).min(catch_up.max(0.1 * config.creep_speed_mps))
            };
            let err_v = v_ref - speed.abs();
            speed_integral = (speed_integral + err_v * config.dt_s).clamp(-1.0, 1.0);
            // The profile's own acceleration as feed-forward, so the speed does
            // not lag behind it into the stop; only while both the profile and
            // the vehicle are above creeping speed, or its braking could hold a
            // slow vehicle short of the stop point.
            let following = v_profile > config.creep_speed_mps && speed.abs() > config.creep_speed_mps;
            let accel_ff = if following { pts[next].a_mps2 } else { 0.0 };
            let mut accel = (accel_ff + config.speed_kp_per_s * err_v + config.speed_ki_per_s2 * speed_integral)
                .clamp(-vehicle.max_decel_mps2(), vehicle.max_accel_mps2());
            // At the stop point: brake fully, and forget the speed loop's history.
            if v_ref == 0.0 {
                accel = -vehicle.max_decel_mps2();
                speed_integral = 0.0;
            }
            // Near the stop point, brake exactly as hard as stopping there needs.
            let to_go = remaining.max(1e-3);
            let needed = speed * speed / (2.0 * to_go);
            if needed >= 0.8 * vehicle.max_decel_mps2() {
                accel = accel.min(-needed.min(vehicle.max_decel_mps2()));
            }
            let magnitude = (speed.abs() + accel * config.dt_s).max(0.0);
            speed = if aligning {
                speed_integral = 0.0;
                0.0
            } else {
                sign * if v_ref == 0.0 && magnitude < vehicle.max_decel_mps2() * config.dt_s { 0.0 } else { magnitude }
            };

            let input = BicycleInput { steer_rad: steer, speed_mps: speed };
            pose = simulate_step(vehicle, pose, input, config.dt_s);
            if noise.is_some() {
                estimate = simulate_step(vehicle, estimate, input, config.dt_s);
            }
            t += config.dt_s;
            travelled += speed.abs() * config.dt_s;
            sum_e += true_e.abs();
            sum_e2 += true_e * true_e;
            max_e = max_e.max(true_e.abs());
            last_error = true_e;
            samples += 1;
            if step_count.is_multiple_of(config.record_every.max(1)) {
                states.push(DrivenState { t_s: t, pose, speed_mps: speed, steer_rad: steer, cross_track_m: true_e });
            }
            step_count += 1;
        }
        if !reached {
            break;
        }
        if gears.contains(&hi) {
            segment_stops
                .push(StopError { position_m: pose.distance_to(&stop), heading_rad: pose.heading_error_to(&stop) });
        }
    }
    states.push(DrivenState { t_s: t, pose, speed_mps: speed, steer_rad: steer, cross_track_m: last_error });
    let n = samples.max(1) as Real;
    let metrics = Metrics {
        max_cross_track_m: max_e,
        mean_cross_track_m: sum_e / n,
        rms_cross_track_m: (sum_e2 / n).sqrt(),
        goal_position_error_m: pose.distance_to(&goal),
        goal_heading_error_rad: pose.heading_error_to(&goal),
        travel_time_s: t,
        average_speed_mps: if t > 0.0 { travelled / t } else { 0.0 },
        direction_corrections: corrections.count(),
        reached_goal: reached,
        segment_stops,
    };
    Ok(Drive { states, metrics })
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::arc_pose;
    use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};

    fn arc_path(kappa: Real, length: Real, reverse: bool) -> Vec<PathPoint> {
        let n = (length / 0.1).round() as usize;
        let mut pose = Pose2::new(0.0, 0.0, 0.3);
        let mut out = vec![PathPoint { pose, reverse }];
        for _ in 0..n {
            pose = arc_pose(pose, kappa, if reverse { -0.1 } else { 0.1 });
            out.push(PathPoint { pose, reverse });
        }
        out
    }

    fn run(path: &[PathPoint], vehicle: &VehicleParams, start: Option<Pose2>) -> Drive {
        let traj = profile(path, vehicle, &ProfileConfig::default()).unwrap();
        track_from(&traj, vehicle, &TrackerConfig::for_vehicle(vehicle), start).unwrap()
    }

    fn arc_from(start: Pose2, kappa: Real, length: Real, reverse: bool) -> Vec<PathPoint> {
        let n = (length / 0.1).round() as usize;
        let mut pose = start;
        let mut out = vec![PathPoint { pose, reverse }];
        for _ in 0..n {
            pose = arc_pose(pose, kappa, if reverse { -0.1 } else { 0.1 });
            out.push(PathPoint { pose, reverse });
        }
        out
    }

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

    /// Strokes of `(curvature, length)` in turn, each sampled every
    /// `spacing` or closer, gears alternating from forwards, from `start`.
    fn strokes(start: Pose2, gears: &[&[(Real, Real)]], spacing: Real) -> Vec<PathPoint> {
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

    #[test]
    fn the_wheels_are_set_at_rest_before_moving_off() {
        // An arc at 90 % of the full steering angle from the start: moving off
        // with the wheels straight leaves the vehicle behind the curve.
        let bus = VehicleParams::gaz_a65r32();
        let path = arc_path(0.9 * bus.kappa_max(), 30.0, false);
        let traj = profile(&path, &bus, &ProfileConfig::default()).unwrap();
        let aligned = track(&traj, &bus, &TrackerConfig::for_vehicle(&bus)).unwrap();
        let at_once =
            track(&traj, &bus, &TrackerConfig { align_at_rest_rad: None, ..TrackerConfig::for_vehicle(&bus) }).unwrap();
        assert!(aligned.metrics.max_cross_track_m < 0.005, "{}", aligned.metrics.max_cross_track_m);
        assert!(at_once.metrics.max_cross_track_m > 3.0 * aligned.metrics.max_cross_track_m);
        // The wheels turned while the bus stood still.
        let first_move = aligned.states.iter().find(|s| s.speed_mps != 0.0).unwrap();
        assert!(first_move.steer_rad > 0.5 * bus.max_steer_rad());
    }

    #[test]
    fn the_pose_filter_keeps_noise_out_of_the_wheels() {
        let bus = VehicleParams::gaz_a65r32();
        let traj = profile(&arc_path(0.05, 60.0, false), &bus, &ProfileConfig::default()).unwrap();
        let noisy =
            TrackerConfig { disturbance: Some(Disturbance::default_noise(3)), ..TrackerConfig::for_vehicle(&bus) };
        let filtered = track(&traj, &bus, &noisy).unwrap();
        // A time constant of one step: the raw measurement.
        let raw =
            track(&traj, &bus, &TrackerConfig { pose_filter_time_constant_s: noisy.dt_s, ..noisy.clone() }).unwrap();
        assert!(
            5 * filtered.metrics.direction_corrections < raw.metrics.direction_corrections,
            "{} vs {}",
            filtered.metrics.direction_corrections,
            raw.metrics.direction_corrections
        );
        assert!(filtered.metrics.max_cross_track_m < 0.1, "{}", filtered.metrics.max_cross_track_m);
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
    fn steering_never_exceeds_its_angle_or_rate() {
        let car = VehicleParams::tpcap();
        // A kinked polyline: straight, sharp 60° corner, straight.
        let mut path: Vec<PathPoint> =
            (0..=100).map(|i| PathPoint { pose: Pose2::new(0.1 * f64::from(i), 0.0, 0.0), reverse: false }).collect();
        let (c, s) = (1.047_f64.cos(), 1.047_f64.sin());
        path.extend((1..=100).map(|i| PathPoint {
            pose: Pose2::new(10.0 + 0.1 * f64::from(i) * c, 0.1 * f64::from(i) * s, 1.047),
            reverse: false,
        }));
        let traj = profile(&path, &car, &ProfileConfig::default()).unwrap();
        let config = TrackerConfig { record_every: 1, ..TrackerConfig::for_vehicle(&car) };
        let drive = track(&traj, &car, &config).unwrap();
        let rate = car.max_steer_rate_radps() * config.dt_s + 1e-12;
        for w in drive.states.windows(2) {
            assert!(w[1].steer_rad.abs() <= car.max_steer_rad() + 1e-12);
            assert!((w[1].steer_rad - w[0].steer_rad).abs() <= rate, "{} -> {}", w[0].steer_rad, w[1].steer_rad);
        }
        assert!(drive.metrics.direction_corrections >= 1);
        assert!(drive.metrics.reached_goal);
    }

    #[test]
    fn cusps_stop_and_change_direction() {
        let car = VehicleParams::tpcap();
        let mut path = arc_path(0.1, 15.0, false);
        let turn = path.last().unwrap().pose;
        let mut pose = turn;
        for _ in 0..150 {
            pose = arc_pose(pose, -0.15, -0.1);
            path.push(PathPoint { pose, reverse: true });
        }
        let drive = run(&path, &car, None);
        assert!(drive.metrics.reached_goal);
        assert!(drive.metrics.goal_position_error_m < 0.05, "{}", drive.metrics.goal_position_error_m);
        assert!(drive.states.iter().any(|s| s.speed_mps > 0.5) && drive.states.iter().any(|s| s.speed_mps < -0.5));
    }

    #[test]
    fn disturbances_are_seeded_and_bounded() {
        let bus = VehicleParams::gaz_a65r32();
        let traj = profile(&arc_path(0.05, 60.0, false), &bus, &ProfileConfig::default()).unwrap();
        let config =
            TrackerConfig { disturbance: Some(Disturbance::default_noise(7)), ..TrackerConfig::for_vehicle(&bus) };
        let a = track(&traj, &bus, &config).unwrap();
        let b = track(&traj, &bus, &config).unwrap();
        assert_eq!(a, b);
        assert!(a.metrics.max_cross_track_m < 0.3, "{}", a.metrics.max_cross_track_m);
        assert!(a.metrics.reached_goal);
    }

    #[test]
    fn degenerate_input_is_defined() {
        let car = VehicleParams::tpcap();
        let empty =
            track(&profile(&[], &car, &ProfileConfig::default()).unwrap(), &car, &TrackerConfig::for_vehicle(&car))
                .unwrap();
        assert!(empty.states.is_empty() && empty.metrics.reached_goal);
        let one = track(
            &profile(&arc_path(0.0, 0.0, false), &car, &ProfileConfig::default()).unwrap(),
            &car,
            &TrackerConfig::for_vehicle(&car),
        )
        .unwrap();
        assert!(one.metrics.goal_position_error_m == 0.0 && one.metrics.travel_time_s == 0.0);
        let bad = TrackerConfig { dt_s: 0.0, ..TrackerConfig::for_vehicle(&car) };
        let err = track(&profile(&arc_path(0.0, 1.0, false), &car, &ProfileConfig::default()).unwrap(), &car, &bad)
            .unwrap_err();
        assert!(err.to_string().contains("dt_s"));
        // Steps, and the states recorded, are bounded before the drive.
        let base = TrackerConfig::for_vehicle(&car);
        for (bad, field) in [
            (TrackerConfig { dt_s: 1e-9, ..base.clone() }, "dt_s"),
            (TrackerConfig { dt_s: 2.0, ..base.clone() }, "dt_s"),
            (TrackerConfig { max_time_s: 1e300, ..base.clone() }, "max_time_s"),
            (TrackerConfig { dt_s: 1e-4, max_time_s: 1e3, ..base.clone() }, "max_time_s"),
            (TrackerConfig { max_time_s: 1e5, ..base.clone() }, "max_time_s"),
            (TrackerConfig { record_every: 0, ..base.clone() }, "record_every"),
        ] {
            let err = bad.validate().unwrap_err().to_string();
            assert!(err.contains(&format!("`{field}`")), "{err}");
        }
        TrackerConfig { dt_s: 1e-4, max_time_s: 200.0, record_every: 1, ..base }.validate().unwrap();
    }
}
