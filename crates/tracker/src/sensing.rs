//! What the controllers see: the true pose measured with seeded noise, and
//! the complementary filter that estimates the pose from those measurements.

use crate::TrackerConfig;
use kinopath_vehicle_model::{BicycleInput, Pose2, Real, VehicleParams, normalize_angle, simulate_step};

/// Gaussian noise from a seeded `SplitMix64` (Box–Muller), the same on every platform.
struct Noise(u64);

impl Noise {
    /// A uniform sample in [0, 1).
    fn unit(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as Real / (1u64 << 53) as Real
    }

    /// A standard normal sample.
    fn gaussian(&mut self) -> Real {
        let u = self.unit().max(1e-300);
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The source of the measurement noise and its standard deviations.
struct Measurement {
    noise: Noise,
    position_m: Real,
    heading_rad: Real,
}

/// The pose the controllers see.
pub(crate) struct Sensor {
    /// `None` without disturbances: the true pose is seen as it is.
    measurement: Option<Measurement>,
    /// The filtered pose.
    estimate: Pose2,
    /// The share of the way to each measurement the estimate moves, `dt / τ`.
    gain: Real,
}

impl Sensor {
    /// A sensor for a vehicle starting at `start`.
    pub(crate) fn new(config: &TrackerConfig, start: Pose2) -> Self {
        let measurement = config.disturbance.as_ref().map(|d| Measurement {
            noise: Noise(d.seed),
            position_m: d.position_noise_m,
            heading_rad: d.heading_noise_rad,
        });
        Self { measurement, estimate: start, gain: (config.dt_s / config.pose_filter_time_constant_s).min(1.0) }
    }

    /// The pose estimate, corrected towards a noisy measurement of `pose`.
    pub(crate) fn measure(&mut self, pose: &Pose2) -> Pose2 {
        let Some(m) = &mut self.measurement else {
            return *pose;
        };
        let z = Pose2::new(
            pose.x() + m.position_m * m.noise.gaussian(),
            pose.y() + m.position_m * m.noise.gaussian(),
            pose.theta() + m.heading_rad * m.noise.gaussian(),
        );
        let (estimate, gain) = (self.estimate, self.gain);
        self.estimate = Pose2::new(
            estimate.x() + gain * (z.x() - estimate.x()),
            estimate.y() + gain * (z.y() - estimate.y()),
            estimate.theta() + gain * normalize_angle(z.theta() - estimate.theta()),
        );
        self.estimate
    }

    /// Predicts the estimate by the vehicle model from the wheels' angle and
    /// the speed; without noise the true pose is seen, so there is none to move.
    pub(crate) fn predict(&mut self, vehicle: &VehicleParams, input: BicycleInput, dt_s: Real) {
        if self.measurement.is_some() {
            self.estimate = simulate_step(vehicle, self.estimate, input, dt_s);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::test_paths::arc_path;
    use crate::{Disturbance, TrackerConfig, track};
    use kinopath_vehicle_model::VehicleParams;
    use kinopath_velocity_profile::{ProfileConfig, profile};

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
}
