//! The end-to-end soak: random worlds ([`crate::generate::soak`]) planned
//! and every answer checked independently of the planner: each pose of the
//! raw and the smoothed path against the obstacles as given (exact polygon
//! test), the path ending exactly on the goal when it says found.

use crate::geometry::footprint_clearance_m;
use crate::pipeline;
use crate::scenario::Scenario;
use kinopath_vehicle_model::{Footprint, Pose2};
use std::path::Path;

/// What one soak case came to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SoakOutcome {
    /// A path was found and passed every check.
    Found,
    /// No path, with the typed reason (`plan.json`'s `status`).
    NoPath(&'static str),
    /// The scenario was refused as invalid (a generated soak world never is),
    /// or the pipeline refused it for a property of its own (a grid too large
    /// for the field, a smoothed path over `max_poses`).
    Invalid(String),
    /// The pipeline returned an error.
    Error(String),
    /// A found path broke a promise.
    Violation(String),
}

/// Plans soak world `seed` and checks the answer.
#[must_use]
pub fn soak_case(seed: u64) -> SoakOutcome {
    check(&crate::generate::soak(seed))
}

/// Plans any scenario whose map is given as obstacles and checks the answer
/// against those obstacles (the fuzz target `plan` feeds it fuzzed worlds).
#[must_use]
pub fn check(scenario: &Scenario) -> SoakOutcome {
    check_timed(scenario).0
}

/// [`check`], with the wall time the query's budget covers (heuristic,
/// search and smoothing) when the pipeline ran, s.
#[must_use]
pub fn check_timed(scenario: &Scenario) -> (SoakOutcome, Option<f64>) {
    let world = match scenario.resolve(Path::new(".")) {
        Ok(w) => w,
        Err(e) => return (SoakOutcome::Invalid(e.to_string()), None),
    };
    let outcome = match pipeline::run(&world) {
        Ok(o) => o,
        // What the command line calls bad input (exit code 2).
        Err(e) if e.is_bad_input() => return (SoakOutcome::Invalid(e.to_string()), None),
        Err(e) => return (SoakOutcome::Error(e.to_string()), None),
    };
    let t = outcome.timings;
    (judge(&world, &outcome), Some(t.heuristic + t.search + t.smoothing))
}

/// The checks on one outcome.
fn judge(world: &crate::scenario::World, outcome: &pipeline::Outcome) -> SoakOutcome {
    let name = &world.scenario.name;
    let Some(found) = outcome.found() else {
        return SoakOutcome::NoPath(outcome.status());
    };
    let fp = Footprint::of(&world.vehicle);
    let (start, goal) = (world.start, world.goal);
    let check_path = |path: &str, poses: &[Pose2]| -> Result<(), String> {
        if poses.is_empty() {
            return Err(format!("{name}: a found path with no {path} poses"));
        }
        for (i, p) in poses.iter().enumerate() {
            if footprint_clearance_m(&world.map.obstacles, &fp, p) <= 0.0 {
                return Err(format!("{name}: {path} pose {i} {p:?} touches an obstacle"));
            }
        }
        let (first, last) = (poses[0], poses[poses.len() - 1]);
        if first.distance_to(&start) > 1e-9 || last.distance_to(&goal) > 1e-6 || last.heading_error_to(&goal) > 1e-6 {
            return Err(format!("{name}: {path} runs from {first:?} to {last:?}, not {start:?} to {goal:?}"));
        }
        Ok(())
    };
    let raw: Vec<Pose2> = found.plan.poses.iter().map(|p| p.pose).collect();
    let smoothed: Vec<Pose2> = found.smoothed.poses.iter().map(|p| p.pose).collect();
    match check_path("raw", &raw).and_then(|()| check_path("smoothed", &smoothed)) {
        Ok(()) => SoakOutcome::Found,
        Err(message) => SoakOutcome::Violation(message),
    }
}
