//! The tracker's settings: the simulation, the controllers and the
//! disturbances, and how they are validated. Why each default is what it is
//! lives in the tuning notes, not here.

use kinopath_vehicle_model::check::{Invalid, non_negative, positive};
use kinopath_vehicle_model::{Real, VehicleParams};

/// Within this distance of leaving or reaching a stop the vehicle may creep
/// faster than the profile (which is 0 there), m.
pub(crate) const CREEP_ZONE_M: Real = 0.3;

/// Wheels this far behind their command are swinging (from lock to lock,
/// say) and hold the speed down ([`TrackerConfig::wheel_lag_m`]), rad; a
/// smaller lag, such as a noisy command's jitter, does not.
pub(crate) const SWING_RAD: Real = 0.05;

/// Seeded disturbances, to judge tracking under imperfect sensing.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[non_exhaustive]
pub struct Disturbance {
    /// Seed of the noise; [`Disturbance::default_noise`] takes it as given.
    pub seed: u64,
    /// Standard deviation of the noise on the measured position, m (0 … 10);
    /// 0.02 in [`Disturbance::default_noise`].
    pub position_noise_m: Real,
    /// Standard deviation of the noise on the measured heading, rad (0 … π);
    /// 0.5° in [`Disturbance::default_noise`].
    pub heading_noise_rad: Real,
    /// Delay between the steering command and the actuator, s (0 … 10),
    /// rounded to whole steps; 0.05 in [`Disturbance::default_noise`].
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
#[non_exhaustive]
pub struct TrackerConfig {
    /// Simulation step, s (0.0001 … 1); 0.01 by default.
    pub dt_s: Real,
    /// The lateral controller; [`Controller::Pid`] by default.
    pub controller: Controller,
    /// Spatial natural frequency `ω` of the lateral loop at low speed, 1/m;
    /// 0.5 by default.
    pub natural_frequency_per_m: Real,
    /// Ceiling on `ω v`, the lateral loop's natural frequency in time, rad/s:
    /// above it `ω` is lowered with speed; 1 by default.
    pub max_natural_frequency_radps: Real,
    /// Damping ratio `ζ` of the lateral loop; 0.9 by default.
    pub damping: Real,
    /// Integral gain of the lateral loop as a fraction of the (scheduled)
    /// proportional gain, 1/m; 0.02 by default.
    pub integral_ratio_per_m: Real,
    /// Limit of the lateral integral term, ± rad (anti-windup); 0.02 by default.
    pub integral_limit_rad: Real,
    /// Proportional gain of the speed loop, 1/s; 3 by default.
    pub speed_kp_per_s: Real,
    /// Integral gain of the speed loop, 1/s²; 0.3 by default.
    pub speed_ki_per_s2: Real,
    /// Speed at which the vehicle creeps off and on to a stop point, m/s;
    /// 0.3 by default.
    pub creep_speed_mps: Real,
    /// Distance within which a stop point (a cusp, the goal or the start of a
    /// last hook) counts as reached at rest, m; 0.02 by default.
    pub stop_tolerance_m: Real,
    /// Before moving off from rest, the wheels are turned to within this of
    /// their command, rad; `None` moves off at once. `Some(0.02)` by default.
    pub align_at_rest_rad: Option<Real>,
    /// How far the vehicle may go while its wheels catch up with a swing of
    /// their command, m; 0.01 by default.
    pub wheel_lag_m: Real,
    /// Smallest reversal of the wheels' motion counted as a direction
    /// correction, rad; 0.01 by default.
    pub correction_dead_band_rad: Real,
    /// Time constant of the complementary filter on the measured pose, s;
    /// 0.2 by default.
    pub pose_filter_time_constant_s: Real,
    /// Simulated time after which the drive is given up, s (at most
    /// [`Self::MAX_STEPS`] steps of `dt_s`); 600 by default.
    pub max_time_s: Real,
    /// Record the driven state every this many steps (≥ 1); 10 by default.
    pub record_every: usize,
    /// Optional disturbances; `None` by default.
    pub disturbance: Option<Disturbance>,
}

impl TrackerConfig {
    /// The finest simulation step, s.
    pub const MIN_DT_S: Real = 1e-4;
    /// The most steps a simulation may take (`max_time_s / dt_s`).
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
        positive("dt_s", self.dt_s)?;
        positive("natural_frequency_per_m", self.natural_frequency_per_m)?;
        positive("max_natural_frequency_radps", self.max_natural_frequency_radps)?;
        positive("damping", self.damping)?;
        non_negative("integral_ratio_per_m", self.integral_ratio_per_m)?;
        non_negative("integral_limit_rad", self.integral_limit_rad)?;
        non_negative("speed_kp_per_s", self.speed_kp_per_s)?;
        non_negative("speed_ki_per_s2", self.speed_ki_per_s2)?;
        positive("creep_speed_mps", self.creep_speed_mps)?;
        positive("stop_tolerance_m", self.stop_tolerance_m)?;
        if let Some(tolerance) = self.align_at_rest_rad {
            positive("align_at_rest_rad", tolerance)?;
        }
        positive("wheel_lag_m", self.wheel_lag_m)?;
        non_negative("correction_dead_band_rad", self.correction_dead_band_rad)?;
        positive("pose_filter_time_constant_s", self.pose_filter_time_constant_s)?;
        positive("max_time_s", self.max_time_s)?;
        let invalid = |field, value: Real, requirement| Err(Invalid::new(field, value, requirement).into());
        if !(self.dt_s >= Self::MIN_DT_S && self.dt_s <= 1.0) {
            return invalid("dt_s", self.dt_s, "must be finite and in [0.0001, 1] s");
        }
        // The simulation's work and memory grow with its steps.
        let steps = self.max_time_s / self.dt_s;
        if steps > Self::MAX_STEPS {
            return invalid("max_time_s", self.max_time_s, "must be at most 2e6 steps of dt_s");
        }
        if self.record_every == 0 {
            return Err(Invalid::new("record_every", 0, "must be at least 1").into());
        }
        if let Some(d) = &self.disturbance {
            non_negative("disturbance.position_noise_m", d.position_noise_m)?;
            non_negative("disturbance.heading_noise_rad", d.heading_noise_rad)?;
            non_negative("disturbance.steering_delay_s", d.steering_delay_s)?;
            // Past these the drive is no longer a drive: noise of metres,
            // headings noisier than a half turn, a delay of more than 10 s.
            for (field, value, max, requirement) in [
                ("disturbance.position_noise_m", d.position_noise_m, 10.0, "must be at most 10 m"),
                ("disturbance.heading_noise_rad", d.heading_noise_rad, std::f64::consts::PI, "must be at most pi rad"),
                ("disturbance.steering_delay_s", d.steering_delay_s, 10.0, "must be at most 10 s"),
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
    #[error("tracker config {0}")]
    InvalidConfig(#[from] Invalid),
}

#[cfg(test)]
mod tests {
    use crate::test_paths::arc_path;
    use crate::{TrackerConfig, track};
    use kinopath_vehicle_model::VehicleParams;
    use kinopath_velocity_profile::{ProfileConfig, profile};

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
