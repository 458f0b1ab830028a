//! `?` turns every lower crate's error into the facade's: code that runs the
//! stages itself returns a `PipelineError`, and code that checks settings
//! itself a `ScenarioError`, with no `map_err`.

use kinopath::ScenarioError;
use kinopath::grid::{GridSpec, OccupancyGrid, Outline};
use kinopath::hybrid_astar::{FailureKind, Problem, SearchConfig, plan};
use kinopath::pipeline::PipelineError;
use kinopath::smoother::{SmootherConfig, smooth};
use kinopath::tracker::{Drive, TrackerConfig, track};
use kinopath::vehicle_model::{Point2, Pose2, VehicleParams};
use kinopath::velocity_profile::{PathPoint, ProfileConfig, profile};
use kinopath::voronoi_field::{FieldConfig, VoronoiField};

/// The stage given a bad value, or none.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fault {
    None,
    Vehicle,
    Grid,
    Field,
    SearchConfig,
    Search,
    Smoother,
    Profile,
    Tracker,
}

const FAULTS: [Fault; 8] = [
    Fault::Vehicle,
    Fault::Grid,
    Fault::Field,
    Fault::SearchConfig,
    Fault::Search,
    Fault::Smoother,
    Fault::Profile,
    Fault::Tracker,
];

/// Every stage run by hand, each lower crate's result taken with `?`. The
/// settings are set on their defaults, not written as struct literals: they
/// may become `#[non_exhaustive]`.
fn every_stage(fault: Fault) -> Result<Drive, PipelineError> {
    let mut spec = VehicleParams::tpcap().spec().clone();
    if fault == Fault::Vehicle {
        spec.wheelbase_m = -1.0;
    }
    let car = VehicleParams::new(spec)?; // VehicleError
    let resolution_m = if fault == Fault::Grid { 0.0 } else { 0.2 };
    // A 40 m × 20 m yard with a wall along y = 2 m.
    let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), resolution_m, 200, 100)?); // GridError
    grid.draw_segment(Point2::new(0.0, 2.0), Point2::new(40.0, 2.0), Outline::Conservative)?; // GridError
    let mut field_config = FieldConfig::default();
    if fault == Fault::Field {
        field_config.alpha_m = -1.0;
    }
    let field = VoronoiField::build(&grid, &field_config)?; // FieldError
    let mut search = SearchConfig::default();
    if fault == Fault::SearchConfig {
        search.heading_bins = 0;
    }
    search.validate()?; // FailureKind
    // From the wall itself when the search is to fail.
    let start = if fault == Fault::Search { Pose2::new(5.0, 2.0, 0.0) } else { Pose2::new(5.0, 10.0, 0.0) };
    let problem = Problem { vehicle: &car, grid: &grid, field: &field, start, goal: Pose2::new(30.0, 10.0, 0.0) };
    let found = plan(&problem, &search)?; // PlanFailure
    let mut smoother = SmootherConfig::default();
    if fault == Fault::Smoother {
        smoother.max_poses = 0;
    }
    let smoothing = kinopath::smoother::Problem { vehicle: &car, grid: &grid, field: &field, path: &found.poses };
    let smoothed = smooth(&smoothing, &smoother)?; // SmoothError
    let path: Vec<PathPoint> = smoothed.poses.iter().map(|p| PathPoint { pose: p.pose, reverse: p.reverse }).collect();
    let mut limit = ProfileConfig::default();
    if fault == Fault::Profile {
        limit.speed_limit_mps = Some(-1.0);
    }
    let trajectory = profile(&path, &car, &limit)?; // ProfileError
    let mut tracker = TrackerConfig::for_vehicle(&car);
    if fault == Fault::Tracker {
        tracker.dt_s = -1.0;
    }
    Ok(track(&trajectory, &car, &tracker)?) // TrackError
}

/// Every lower crate's settings checked by hand, each taken with `?`.
fn every_check(fault: Fault) -> Result<(), ScenarioError> {
    let mut spec = VehicleParams::tpcap().spec().clone();
    if fault == Fault::Vehicle {
        spec.wheelbase_m = -1.0;
    }
    let car = VehicleParams::new(spec)?; // VehicleError
    GridSpec::new(Point2::new(0.0, 0.0), if fault == Fault::Grid { 0.0 } else { 0.2 }, 10, 10)?; // GridError
    let mut field = FieldConfig::default();
    if fault == Fault::Field {
        field.alpha_m = -1.0;
    }
    field.validate()?; // FieldError
    let mut search = SearchConfig::default();
    if fault == Fault::SearchConfig {
        search.heading_bins = 0;
    }
    search.validate()?; // FailureKind
    let mut smoother = SmootherConfig::default();
    if fault == Fault::Smoother {
        smoother.max_poses = 0;
    }
    smoother.validate()?; // SmoothError
    let mut limit = ProfileConfig::default();
    if fault == Fault::Profile {
        limit.speed_limit_mps = Some(-1.0);
    }
    limit.validate()?; // ProfileError
    let mut tracker = TrackerConfig::for_vehicle(&car);
    if fault == Fault::Tracker {
        tracker.dt_s = -1.0;
    }
    tracker.validate()?; // TrackError
    Ok(())
}

#[test]
fn question_mark_turns_each_stages_error_into_a_pipeline_error() {
    let drive = every_stage(Fault::None).expect("the yard has a path");
    assert!(drive.metrics.reached_goal, "{:?}", drive.metrics);
    for fault in FAULTS {
        let error = every_stage(fault).expect_err("a bad value is refused");
        let variant_is_the_stages = match fault {
            Fault::Vehicle => matches!(error, PipelineError::Vehicle(_)),
            Fault::Grid => matches!(error, PipelineError::Grid(_)),
            Fault::Field => matches!(error, PipelineError::Field(_)),
            Fault::SearchConfig => matches!(
                &error,
                PipelineError::Search(f)
                    if matches!(f.kind, FailureKind::InvalidConfig { field: "heading_bins", .. }) && f.stats.expanded == 0
            ),
            Fault::Search => {
                matches!(&error, PipelineError::Search(f) if matches!(f.kind, FailureKind::StartInCollision { .. }))
            }
            Fault::Smoother => matches!(error, PipelineError::Smoothing(_)),
            Fault::Profile => matches!(error, PipelineError::Profile(_)),
            Fault::Tracker => matches!(error, PipelineError::Tracking(_)),
            Fault::None => unreachable!(),
        };
        assert!(variant_is_the_stages, "{fault:?}: {error:?}");
        // Each is the input's fault, except a bad field, smoother, profile or
        // tracker setting: a scenario's validation refuses those before the
        // pipeline runs, so from the pipeline they would be its own fault.
        let input = !matches!(fault, Fault::Field | Fault::Smoother | Fault::Profile | Fault::Tracker);
        assert_eq!(error.is_bad_input(), input, "{fault:?}: {error}");
    }
}

#[test]
fn question_mark_turns_each_settings_error_into_a_scenario_error() {
    every_check(Fault::None).expect("the defaults are valid");
    for fault in FAULTS.into_iter().filter(|&f| f != Fault::Search) {
        let error = every_check(fault).expect_err("a bad value is refused");
        let variant_is_the_stages = match fault {
            Fault::Vehicle => matches!(error, ScenarioError::Vehicle(_)),
            Fault::Grid => matches!(error, ScenarioError::Grid(_)),
            Fault::Field => matches!(error, ScenarioError::Field(_)),
            Fault::SearchConfig => matches!(error, ScenarioError::Search(_)),
            Fault::Smoother => matches!(error, ScenarioError::Smoother(_)),
            Fault::Profile => matches!(error, ScenarioError::Profile(_)),
            Fault::Tracker => matches!(error, ScenarioError::Tracker(_)),
            Fault::None | Fault::Search => unreachable!(),
        };
        assert!(variant_is_the_stages, "{fault:?}: {error:?}");
    }
}

#[test]
fn the_facades_errors_are_small_enough_to_return() {
    // Under clippy's `result_large_err` threshold of 128 bytes.
    for (name, bytes) in [
        ("PipelineError", std::mem::size_of::<PipelineError>()),
        ("ScenarioError", std::mem::size_of::<ScenarioError>()),
        ("LoadError", std::mem::size_of::<kinopath::LoadError>()),
    ] {
        assert!(bytes <= 128, "{name}: {bytes} bytes");
    }
}
