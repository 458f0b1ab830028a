//! What a drive records: its states, how well it followed the path, and the
//! running sums those metrics are made from.

use crate::TrackerConfig;
use kinopath_vehicle_model::{Pose2, Real, SteeringReversals};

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

/// The running record of a drive, a step at a time.
pub(crate) struct Tally {
    /// Every this many steps a state is recorded.
    record_every: usize,
    /// Steps taken so far.
    steps: usize,
    states: Vec<DrivenState>,
    /// Distance driven, m.
    travelled: Real,
    /// Sums of the absolute and the squared cross-track error, m and m².
    sum_e: Real,
    sum_e2: Real,
    max_e: Real,
    samples: usize,
    /// The cross-track error of the last step, m, for the final state.
    last_error: Real,
    corrections: SteeringReversals,
    segment_stops: Vec<StopError>,
}

impl Tally {
    /// An empty record; the wheels start straight.
    pub(crate) fn new(config: &TrackerConfig) -> Self {
        Self {
            record_every: config.record_every.max(1),
            steps: 0,
            states: Vec::new(),
            travelled: 0.0,
            sum_e: 0.0,
            sum_e2: 0.0,
            max_e: 0.0,
            samples: 0,
            last_error: 0.0,
            corrections: SteeringReversals::new(0.0, config.correction_dead_band_rad),
            segment_stops: Vec::new(),
        }
    }

    /// Counts one step of `dt_s` that ended in `state`.
    pub(crate) fn step(&mut self, state: DrivenState, dt_s: Real) {
        // Direction corrections: reversals of the wheels' motion by more
        // than the dead band, counted from the last turning point.
        self.corrections.push(state.steer_rad);
        self.travelled += state.speed_mps.abs() * dt_s;
        let e = state.cross_track_m;
        self.sum_e += e.abs();
        self.sum_e2 += e * e;
        self.max_e = self.max_e.max(e.abs());
        self.last_error = e;
        self.samples += 1;
        if self.steps.is_multiple_of(self.record_every) {
            self.states.push(state);
        }
        self.steps += 1;
    }

    /// The cross-track error of the last step, m (0 before the first).
    pub(crate) fn last_error(&self) -> Real {
        self.last_error
    }

    /// Records where a gear's stretch of the drive ended, against its stop point.
    pub(crate) fn stopped(&mut self, pose: &Pose2, stop: &Pose2) {
        self.segment_stops
            .push(StopError { position_m: pose.distance_to(stop), heading_rad: pose.heading_error_to(stop) });
    }

    /// The drive, ended in `end` (recorded whatever the step), against `goal`.
    pub(crate) fn finish(mut self, end: DrivenState, goal: &Pose2, reached_goal: bool) -> Drive {
        self.states.push(end);
        let n = self.samples.max(1) as Real;
        let t = end.t_s;
        let metrics = Metrics {
            max_cross_track_m: self.max_e,
            mean_cross_track_m: self.sum_e / n,
            rms_cross_track_m: (self.sum_e2 / n).sqrt(),
            goal_position_error_m: end.pose.distance_to(goal),
            goal_heading_error_rad: end.pose.heading_error_to(goal),
            travel_time_s: t,
            average_speed_mps: if t > 0.0 { self.travelled / t } else { 0.0 },
            direction_corrections: self.corrections.count(),
            reached_goal,
            segment_stops: self.segment_stops,
        };
        Drive { states: self.states, metrics }
    }
}
