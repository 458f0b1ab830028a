//! The paper's Table 2 in spirit: the smoothed path and the search's raw
//! polyline of the same plan, each profiled and driven by the tracker, on
//! random-100 (seed 1) and parking; and the tracking accuracy targets.
//! Beside each drive's direction corrections the table prints the steering
//! reversals the path itself asks for (of the steering angle of its profiled
//! curvature), so a count can be told apart into the path's and the
//! controller's.
//!
//! Two profiles: ours (the default, which also limits the speed by the
//! steering rate, so a polyline's kinks are crossed at a crawl and it is
//! tracked closely but slowly) and the paper's three limits alone (under
//! which a polyline's kinks are taken too fast to follow).

use kinopath::load::{self, LoadOptions};
use kinopath::pipeline::{self, Driven};
use kinopath::tracker::{Disturbance, Metrics, SteeringReversals, TrackerConfig};
use kinopath::velocity_profile::{ProfileConfig, Trajectory};

/// The drives of one scene: `[smoothed, polyline]` for each case.
struct Table {
    /// Our profile, no disturbances.
    ours: [Driven; 2],
    /// The steering reversals each path asks for under our profile.
    asked: [usize; 2],
    /// Our profile, the default measurement noise and steering delay.
    noisy: [Driven; 2],
    /// The paper's profile, no disturbances.
    paper: [Driven; 2],
}

/// The reversals of the steering the path itself asks for: of the steering
/// angle of each profiled point's curvature, counted as the tracker counts the
/// wheels' (from straight wheels at the start). The drive's corrections less
/// these are the controller's own.
fn asked_reversals(trajectory: &Trajectory, wheelbase_m: f64, dead_band_rad: f64) -> usize {
    SteeringReversals::of_curvatures_from_straight(
        trajectory.points.iter().map(|p| p.kappa),
        wheelbase_m,
        dead_band_rad,
    )
}

fn drive_both(source: &str) -> Table {
    let world = load::load_world(source, &LoadOptions::default()).unwrap();
    let outcome = pipeline::run(&world).unwrap();
    let found = outcome.found().unwrap();
    let smoothed = pipeline::smoothed_points(&found.smoothed);
    let polyline = pipeline::polyline_points(&found.plan);
    let clean = TrackerConfig::for_vehicle(&world.vehicle);
    let mut noisy = clean.clone();
    noisy.disturbance = Some(Disturbance::default_noise(1));
    let profile = ProfileConfig::default();
    let mut paper = ProfileConfig::default();
    paper.limit_steering_rate = false;
    let both = |profile: &ProfileConfig, tracker: &TrackerConfig| {
        [&smoothed, &polyline].map(|path| pipeline::drive(&world, path, profile, tracker).unwrap())
    };
    let ours = both(&profile, &clean);
    let asked = ours
        .each_ref()
        .map(|d| asked_reversals(&d.trajectory, world.vehicle.wheelbase_m(), clean.correction_dead_band_rad));
    let table = Table { ours, asked, noisy: both(&profile, &noisy), paper: both(&paper, &clean) };
    for (case, drives) in [("ours", &table.ours), ("ours, noise", &table.noisy), ("paper's profile", &table.paper)] {
        for (path, d) in ["smoothed", "polyline"].iter().zip(drives) {
            let m = &d.drive.metrics;
            let asked = asked_reversals(&d.trajectory, world.vehicle.wheelbase_m(), clean.correction_dead_band_rad);
            eprintln!(
                "{source:>12} {case:<15} {path:<8} time {:6.1} s  speed {:5.2} m/s  corrections {:3} (the path asks {asked:3})  max error {:6.3} m  goal {:6.3} m",
                m.travel_time_s,
                m.average_speed_mps,
                m.direction_corrections,
                m.max_cross_track_m,
                m.goal_position_error_m
            );
        }
    }
    table
}

fn metrics(d: &[Driven; 2]) -> (&Metrics, &Metrics) {
    (&d[0].drive.metrics, &d[1].drive.metrics)
}

/// Every drive reaches the goal; the smoothed path is driven faster and at a
/// higher average speed under our profile, with and without disturbances,
/// and no less accurately (or within 5 mm); with no more corrections under both profiles and
/// with disturbances (where the smoother gives a segment back as the search
/// made it, to keep it no worse, the two drive alike there); it asks for no
/// more steering reversals than the polyline.
/// (Under the paper's profile, which does not slow for the steering's rate,
/// a polyline is taken faster than it can be followed, so its time says
/// little: `parking`'s is 0.2 s shorter than the smoothed path's, tracked to
/// 0.80 m against 0.31 m.)
fn check_common(source: &str, table: &Table) {
    for d in table.ours.iter().chain(&table.noisy).chain(&table.paper) {
        assert!(d.drive.metrics.reached_goal, "{source}");
    }
    for (case, drives) in [("ours", &table.ours), ("noisy", &table.noisy)] {
        let (s, p) = metrics(drives);
        assert!(s.travel_time_s <= p.travel_time_s, "{source} {case}: {} s vs {} s", s.travel_time_s, p.travel_time_s);
        assert!(s.average_speed_mps >= p.average_speed_mps, "{source} {case}");
    }
    // Tracked no less closely, or both within 5 mm: a polyline crawled
    // through its kinks is followed within millimetres too.
    let (s, p) = metrics(&table.ours);
    assert!(s.max_cross_track_m < p.max_cross_track_m.max(0.005), "{source}: {s:?} vs {p:?}");
    for drives in [&table.ours, &table.noisy, &table.paper] {
        let (s, p) = metrics(drives);
        assert!(s.direction_corrections <= p.direction_corrections, "{source}: {s:?} vs {p:?}");
    }
    // The smoothed path asks for no more steering reversals than the search's.
    let asked = table.asked;
    assert!(asked[0] <= asked[1], "{source}: the smoothed path asks {} reversals, the polyline {}", asked[0], asked[1]);
}

#[test]
fn random_scene_smoothed_against_polyline() {
    let table = drive_both("random-100:1");
    check_common("random-100:1", &table);
    let (s, p) = metrics(&table.ours);
    assert!(s.max_cross_track_m < 0.1 && s.goal_position_error_m < 0.05, "{s:?}");
    // Half the time: the smoothed path is taken at speed.
    assert!(2.0 * s.travel_time_s < 1.05 * p.travel_time_s, "{s:?} vs {p:?}");
    // Under the paper's profile too the smoothed path is the faster and the
    // more accurate: its curvature changes slowly enough that the steering
    // keeps up at speed.
    let (s, p) = metrics(&table.paper);
    assert!(s.travel_time_s <= p.travel_time_s && s.average_speed_mps >= p.average_speed_mps, "{s:?} vs {p:?}");
    assert!(s.max_cross_track_m < p.max_cross_track_m, "{s:?} vs {p:?}");
}

#[test]
fn parking_smoothed_against_polyline() {
    let table = drive_both("parking");
    check_common("parking", &table);
    let (s, _) = metrics(&table.ours);
    assert!(s.max_cross_track_m < 0.05 && s.goal_position_error_m < 0.05, "{s:?}");
    // In reverse into the bay as accurately: within a degree of the goal heading.
    assert!(s.goal_heading_error_rad < 1_f64.to_radians(), "{s:?}");
    // The paper's three direction corrections: round to the bay, back into
    // it, straighten (the search charges each turn back of the wheels).
    assert!(s.direction_corrections <= 3 && table.asked[0] <= 3, "{s:?}, the path asks {}", table.asked[0]);
    // Under the paper's profile, which does not slow for the steering's rate,
    // a swing from lock to lock is taken faster than the wheels can turn, and
    // neither path is followed to our accuracy: why our profile limits the
    // rate.
}
