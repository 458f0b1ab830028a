//! One simulated drive: the vehicle's state, stepped through sensing,
//! steering, the actuator, the speed and the bicycle model, stretch by
//! stretch, until the goal or the time limit.

use crate::TrackerConfig;
use crate::controller::{Lateral, Longitudinal};
use crate::metrics::{Drive, DrivenState, Tally};
use crate::sensing::Sensor;
use crate::stretch::{OnPath, Stretch, stretches};
use kinopath_vehicle_model::{BicycleInput, Pose2, Real, VehicleParams, simulate_step};
use kinopath_velocity_profile::Trajectory;
use std::collections::VecDeque;

/// The steering actuator: the command delayed, then followed at a limited
/// rate and held at the steering stops.
struct Actuator {
    /// Commands still on their way to the wheels, oldest first.
    pending: VecDeque<Real>,
    /// The wheels' angle, rad.
    angle: Real,
}

impl Actuator {
    /// Wheels straight, with the configured delay.
    fn new(config: &TrackerConfig) -> Self {
        let delay_steps =
            config.disturbance.as_ref().map_or(0, |d| (d.steering_delay_s / config.dt_s).round() as usize);
        Self { pending: std::iter::repeat_n(0.0, delay_steps).collect(), angle: 0.0 }
    }

    /// Moves the wheels one step towards the command given a delay ago; returns their angle.
    fn actuate(&mut self, command: Real, vehicle: &VehicleParams, dt_s: Real) -> Real {
        self.pending.push_back(command);
        let target = self.pending.pop_front().unwrap_or(command);
        let max_change = vehicle.max_steer_rate_radps() * dt_s;
        self.angle = (self.angle + (target - self.angle).clamp(-max_change, max_change))
            .clamp(-vehicle.max_steer_rad(), vehicle.max_steer_rad());
        self.angle
    }
}

/// The state of one stretch's drive.
struct Leg<'a> {
    stretch: Stretch<'a>,
    /// The path step the search for the nearest point starts from.
    index: usize,
    lateral: Lateral,
    longitudinal: Longitudinal,
}

/// A drive in progress.
pub(crate) struct Simulation<'a> {
    trajectory: &'a Trajectory,
    vehicle: &'a VehicleParams,
    config: &'a TrackerConfig,
    /// The true rear-axle pose.
    pose: Pose2,
    /// Signed speed, m/s.
    speed: Real,
    /// Time since the start, s.
    t: Real,
    sensor: Sensor,
    steering: Actuator,
    tally: Tally,
    /// False once the time limit has ended the drive.
    reached: bool,
}

impl<'a> Simulation<'a> {
    /// The vehicle at rest at `start`, the wheels straight, about to drive
    /// `trajectory` (which has at least one point).
    pub(crate) fn new(
        trajectory: &'a Trajectory,
        vehicle: &'a VehicleParams,
        config: &'a TrackerConfig,
        start: Pose2,
    ) -> Self {
        Self {
            trajectory,
            vehicle,
            config,
            pose: start,
            speed: 0.0,
            t: 0.0,
            sensor: Sensor::new(config, start),
            steering: Actuator::new(config),
            tally: Tally::new(config),
            reached: true,
        }
    }

    /// Drives every stretch in turn, stopping at the end of each, and sums the drive up.
    pub(crate) fn run(mut self) -> Drive {
        for stretch in stretches(self.trajectory, self.vehicle, self.config) {
            self.drive(stretch);
            if !self.reached {
                break;
            }
        }
        let last = self.trajectory.points[self.trajectory.points.len() - 1];
        let goal = Pose2::new(last.x, last.y, last.theta);
        let end = self.state(self.tally.last_error());
        self.tally.finish(end, &goal, self.reached)
    }

    /// Drives `stretch` to a stop at its end, or to the time limit.
    fn drive(&mut self, stretch: Stretch<'a>) {
        let mut leg = Leg {
            index: stretch.lo,
            lateral: Lateral::default(),
            longitudinal: Longitudinal::new(&stretch, self.vehicle, self.config),
            stretch,
        };
        while self.step(&mut leg) {}
        // Only a gear's end is reported: a stop before a last hook is not a segment's.
        if self.reached && leg.stretch.ends_gear {
            self.tally.stopped(&self.pose, &leg.stretch.stop);
        }
    }

    /// One step of `dt_s`: false, without moving, once the stretch is over.
    fn step(&mut self, leg: &mut Leg<'a>) -> bool {
        let (vehicle, config) = (self.vehicle, self.config);
        let measured = self.sensor.measure(&self.pose);
        let at = leg.stretch.locate(leg.index, &measured, &self.pose);
        leg.index = at.i;
        if self.stopped_at_end(&leg.stretch, &at) {
            return false;
        }
        if self.t > config.max_time_s {
            self.reached = false;
            return false;
        }
        let command = leg.lateral.command(vehicle, config, &leg.stretch, &at, &measured, self.speed);
        let steer = self.steering.actuate(command, vehicle, config.dt_s);
        let behind = (command - steer).abs();
        self.speed = leg.longitudinal.speed(vehicle, config, &leg.stretch, &at, behind, self.speed);
        self.advance(at.true_e);
        true
    }

    /// Whether the vehicle is at rest at the end of `stretch`.
    fn stopped_at_end(&self, stretch: &Stretch<'_>, at: &OnPath) -> bool {
        let tolerance = self.config.stop_tolerance_m;
        let to_stop = self.pose.distance_to(&stretch.stop);
        (at.remaining_m <= tolerance || to_stop <= tolerance) && self.speed.abs() < 1e-3
    }

    /// Moves the vehicle (and the pose estimate) one step at the wheels'
    /// angle and the speed, and records the step, `cross_track_m` off the path.
    fn advance(&mut self, cross_track_m: Real) {
        let dt = self.config.dt_s;
        let input = BicycleInput { steer_rad: self.steering.angle, speed_mps: self.speed };
        self.pose = simulate_step(self.vehicle, self.pose, input, dt);
        self.sensor.predict(self.vehicle, input, dt);
        self.t += dt;
        self.tally.step(self.state(cross_track_m), dt);
    }

    /// The vehicle's state now, `cross_track_m` off the path.
    fn state(&self, cross_track_m: Real) -> DrivenState {
        DrivenState {
            t_s: self.t,
            pose: self.pose,
            speed_mps: self.speed,
            steer_rad: self.steering.angle,
            cross_track_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::test_paths::{arc_path, run};
    use crate::{TrackerConfig, track};
    use kinopath_vehicle_model::{Pose2, VehicleParams, arc_pose};
    use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};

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
}
