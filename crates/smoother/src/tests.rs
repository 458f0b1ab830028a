//! Properties of [`smooth`] on worlds built here: perturbed straight and
//! curved paths, with and without cusps, among obstacles; and degenerate input.

use crate::config::{Method, SmoothError, SmootherConfig};
use crate::curve::Sample;
use crate::driver::{no_more_reversals, smooth};
use crate::gauge::ClearanceGauge;
use crate::problem::{Problem, Smoothed, SmoothedPose};
use crate::safety::CURVATURE_ROUNDING;
use crate::segment::{Segment, SegmentResult, split, steering_curvatures};
use kinopath_collision::CollisionChecker;
use kinopath_grid::OccupancyGrid;
use kinopath_grid::{GridSpec, Outline};
use kinopath_vehicle_model::check::Invalid;
use kinopath_vehicle_model::{Footprint, PathPose, Point2, Pose2, Real, VehicleParams, cusps};
use kinopath_vehicle_model::{SteeringReversals, arc_pose};
use kinopath_voronoi_field::FieldConfig;
use kinopath_voronoi_field::VoronoiField;
use proptest::prelude::*;

struct World {
    vehicle: VehicleParams,
    grid: OccupancyGrid,
    field: VoronoiField,
}

/// A 60 m × 30 m yard at 0.2 m with walls and the given boxes (x0, y0, x1, y1).
fn world(boxes: &[(Real, Real, Real, Real)]) -> World {
    let spec = GridSpec::new(Point2::new(0.0, 0.0), 0.2, 300, 150).unwrap();
    let mut grid = OccupancyGrid::new_free(spec);
    let mut rect = |x0: Real, y0: Real, x1: Real, y1: Real| {
        let corners = [Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)];
        grid.fill_polygon(&corners, Outline::Conservative).unwrap();
    };
    rect(0.0, 0.0, 60.0, 0.5);
    rect(0.0, 29.5, 60.0, 30.0);
    for &(x0, y0, x1, y1) in boxes {
        rect(x0, y0, x1, y1);
    }
    let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
    World { vehicle: VehicleParams::tpcap(), grid, field }
}

/// Poses along consecutive arcs (curvature, length; negative length reverses)
/// from `start`, 0.1 m apart, as the search gives them.
fn arcs(start: Pose2, pieces: &[(Real, Real)]) -> Vec<PathPose> {
    let mut out = vec![PathPose { pose: start, reverse: pieces.first().is_some_and(|p| p.1 < 0.0) }];
    let mut pose = start;
    for &(kappa, length) in pieces {
        let steps = (length.abs() / 0.1).ceil().max(1.0) as usize;
        let d = length / steps as Real;
        for _ in 0..steps {
            pose = arc_pose(pose, kappa, d);
            out.push(PathPose { pose, reverse: length < 0.0 });
        }
    }
    out
}

/// Adds a lateral wiggle of `amplitude` and `wavelength` to every pose but
/// the ends and the cusps, as a kinked search path would have.
fn wiggle(path: &[PathPose], amplitude: Real, wavelength: Real, seed: u64) -> Vec<PathPose> {
    let n = path.len();
    let fixed = |k: usize| k == 0 || k + 1 >= n || path[k].reverse != path[k + 1].reverse;
    let mut s = 0.0;
    let moved: Vec<PathPose> = path
        .iter()
        .enumerate()
        .map(|(k, p)| {
            if k > 0 {
                s += p.pose.distance_to(&path[k - 1].pose);
            }
            if fixed(k) {
                return *p;
            }
            let phase = (seed % 97) as Real * 0.1;
            let off =
                amplitude * (std::f64::consts::TAU * s / wavelength + phase).sin() * (0.6 + 0.4 * (s * 0.7).sin());
            let t = p.pose.theta();
            PathPose { pose: Pose2::new(p.pose.x() - off * t.sin(), p.pose.y() + off * t.cos(), t), reverse: p.reverse }
        })
        .collect();
    // Headings along the moved positions, as a path's must be.
    (0..n)
        .map(|k| {
            if fixed(k) || moved[k - 1].pose.distance_to(&moved[k + 1].pose) == 0.0 {
                return moved[k];
            }
            let (a, b) = (moved[k - 1].pose, moved[k + 1].pose);
            let phi = (b.y() - a.y()).atan2(b.x() - a.x());
            let theta = if moved[k].reverse { phi + std::f64::consts::PI } else { phi };
            PathPose { pose: Pose2::new(moved[k].pose.x(), moved[k].pose.y(), theta), reverse: moved[k].reverse }
        })
        .collect()
}

fn problem<'a>(w: &'a World, path: &'a [PathPose]) -> Problem<'a> {
    Problem { vehicle: &w.vehicle, grid: &w.grid, field: &w.field, path }
}

fn is_free(w: &World, path: &[PathPose]) -> bool {
    let checker = CollisionChecker::new(&w.vehicle, &w.grid, &w.field);
    path.iter().all(|p| checker.pose_is_free(&p.pose))
}

/// Every motion between two output poses is free by the search's check.
fn motions_free(w: &World, out: &Smoothed) -> bool {
    let checker = CollisionChecker::new(&w.vehicle, &w.grid, &w.field);
    out.poses.windows(2).all(|p| {
        let d = p[0].pose.distance_to(&p[1].pose);
        checker.arc_is_free(&p[0].pose, p[0].kappa, if p[1].reverse { -d } else { d })
    })
}

fn config(method: Method) -> SmootherConfig {
    SmootherConfig { method, ..SmootherConfig::default() }
}

/// The properties every smoothing must have.
fn check(w: &World, path: &[PathPose], out: &Smoothed) -> Result<(), TestCaseError> {
    let (first, last) = (path[0].pose, path[path.len() - 1].pose);
    prop_assert_eq!(out.poses[0].pose, first);
    prop_assert_eq!(out.poses[out.poses.len() - 1].pose, last);
    let given = cusps(path);
    prop_assert_eq!(out.cusps.len(), given.len());
    for (&o, &i) in out.cusps.iter().zip(&given) {
        prop_assert_eq!(out.poses[o].pose, path[i].pose, "cusp moved");
        prop_assert!(out.poses[o].reverse != out.poses[o + 1].reverse);
    }
    prop_assert!(out.poses.iter().all(|p| p.pose.is_finite() && p.kappa.is_finite()));
    prop_assert!(out.stats.objective_after <= out.stats.objective_before);
    let input_max = out.stats.before.max_curvature.max(w.vehicle.kappa_max());
    prop_assert!(
        out.stats.after.max_curvature <= input_max * (1.0 + CURVATURE_ROUNDING),
        "curvature {}",
        out.stats.after.max_curvature
    );
    prop_assert!(motions_free(w, out), "the output collides");
    // Never nearer to an obstacle than the floor, or than the input was.
    let floor = SmootherConfig::default().clearance_floor_m.min(out.stats.before.min_clearance_m);
    prop_assert!(
        out.stats.after.min_clearance_m >= floor - 0.01 - 1e-9,
        "clearance {} from {}",
        out.stats.after.min_clearance_m,
        out.stats.before.min_clearance_m
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Straight, curved and cusped paths with random wiggles, among boxes.
    #[test]
    fn smoothing_keeps_every_promise(
        kind in 0..3_usize,
        share in 0.0..1.0_f64,
        wavelength in 2.0..8.0_f64,
        seed in 0..1000_u64,
        box_x in 15.0..45.0_f64,
        box_above in proptest::bool::ANY,
    ) {
        let kmax = VehicleParams::tpcap().kappa_max();
        let base = match kind {
            0 => arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 50.0)]),
            1 => arcs(Pose2::new(5.0, 8.0, 0.2), &[(0.4 * kmax, 8.0), (0.0, 20.0), (-0.5 * kmax, 9.0), (0.0, 12.0)]),
            _ => arcs(Pose2::new(8.0, 12.0, 0.0), &[(0.0, 15.0), (kmax, 4.0), (-0.6 * kmax, -8.0), (0.0, -6.0), (0.3 * kmax, 14.0)]),
        };
        let (y0, y1) = if box_above { (20.0, 29.0) } else { (1.0, 6.5) };
        let w = world(&[(box_x, y0, box_x + 3.0, y1)]);
        // Wiggles a car could drive: curvature up to about κ_max more than
        // the path's own, as the steering flips of a search path give.
        let amplitude = share * kmax * (wavelength / std::f64::consts::TAU).powi(2);
        let path = wiggle(&base, amplitude, wavelength, seed);
        prop_assume!(is_free(&w, &path));
        let lm = smooth(&problem(&w, &path), &config(Method::LevenbergMarquardt)).unwrap();
        check(&w, &path, &lm)?;
        let gd = smooth(&problem(&w, &path), &config(Method::GradientDescent)).unwrap();
        check(&w, &path, &gd)?;
        // Both reach the same objective, within 2 % of where they started
        // (plus 0.01, a millimetre-scale change of ∫ρ ds: on nearly straight
        // paths far from obstacles gradient descent creeps for thousands of
        // iterations over differences no vehicle would notice).
        prop_assert!(
            (gd.stats.objective_after - lm.stats.objective_after).abs() <= 0.02 * lm.stats.objective_before + 0.01,
            "GD {} vs LM {} (from {})", gd.stats.objective_after, lm.stats.objective_after, lm.stats.objective_before
        );
    }
}

#[test]
fn a_wiggled_straight_line_comes_out_straight() {
    let w = world(&[]);
    let base = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 40.0)]);
    let path = wiggle(&base, 0.3, 3.0, 1);
    let out = smooth(&problem(&w, &path), &SmootherConfig::default()).unwrap();
    check(&w, &path, &out).unwrap();
    let worst = out.poses.iter().map(|p| (p.pose.y() - 15.0).abs()).fold(0.0, Real::max);
    assert!(worst < 0.05, "lateral deviation {worst}");
    assert!(out.stats.after.max_curvature < 0.1 * out.stats.before.max_curvature);
    // Uniform spacing of at most 0.1 m.
    let steps: Vec<Real> = out.poses.windows(2).map(|p| p[0].pose.distance_to(&p[1].pose)).collect();
    let (lo, hi) = steps.iter().fold((Real::INFINITY, 0.0_f64), |(a, b), &s| (a.min(s), b.max(s)));
    assert!(hi <= 0.1 + 1e-9 && hi - lo < 1e-3, "spacing {lo} to {hi}");
}

#[test]
fn a_path_beside_a_wall_moves_towards_the_middle() {
    // A straight run 3 m from the bottom wall of a 30 m yard: the Voronoi
    // field pulls it up towards the centre line, within its fixed ends.
    // (Moving over asks the steering to swing left, right and back, which
    // the straight input does not: the rule against added reversals is off
    // here, and the next test holds it.)
    let w = world(&[]);
    let path = arcs(Pose2::new(5.0, 3.5, 0.0), &[(0.0, 50.0)]);
    let config = SmootherConfig { steering_dead_band_rad: None, ..SmootherConfig::default() };
    let out = smooth(&problem(&w, &path), &config).unwrap();
    check(&w, &path, &out).unwrap();
    let middle = out.poses[out.poses.len() / 2].pose;
    assert!(middle.y() > 4.0, "middle of the path at y = {}", middle.y());
    // Turning away from the wall swings the rear overhang towards it a
    // little near the fixed ends, but never close.
    assert!(out.stats.after.min_clearance_m > 1.0, "clearance {}", out.stats.after.min_clearance_m);
}

/// The reversals of the steering a path asks for, counted as the tracker
/// counts the wheels' (its default dead band).
fn asked_reversals(poses: &[SmoothedPose], car: &VehicleParams) -> usize {
    SteeringReversals::of_curvatures(poses.iter().map(|p| p.kappa), car.wheelbase_m(), 0.01)
}

#[test]
fn smoothing_adds_no_steering_reversals() {
    // The straight run beside the wall: centring it would ask for three
    // reversals of the steering, so by default it is given back as it was.
    let w = world(&[]);
    let path = arcs(Pose2::new(5.0, 3.5, 0.0), &[(0.0, 50.0)]);
    let out = smooth(&problem(&w, &path), &SmootherConfig::default()).unwrap();
    check(&w, &path, &out).unwrap();
    assert_eq!(out.stats.unchanged_segments, 1);
    assert_eq!(asked_reversals(&out.poses, &w.vehicle), 0);
    let centred = SmootherConfig { steering_dead_band_rad: None, ..SmootherConfig::default() };
    let free = smooth(&problem(&w, &path), &centred).unwrap();
    assert!(asked_reversals(&free.poses, &w.vehicle) > 0, "the rule had nothing to refuse");
}

#[test]
fn reversals_are_counted_on_from_where_the_wheels_are() {
    let car = VehicleParams::tpcap();
    let band = 0.01;
    let kappa = |steer: Real| steer.tan() / car.wheelbase_m();
    // A path that turns right from the start, then backs up: the first
    // segment is counted from straight wheels, the second on from the first.
    let forward = arcs(Pose2::new(5.0, 10.0, 0.0), &[(-0.1, 3.0)]);
    let end = forward[forward.len() - 1].pose;
    let backward = arcs(end, &[(0.1, -3.0)]);
    let path: Vec<PathPose> = forward.iter().copied().chain(backward.iter().skip(1).copied()).collect();
    let segments = split(&path, car.wheelbase_m(), band);
    assert_eq!(segments.len(), 2);
    assert_eq!(segments[0].entry, SteeringReversals::new(0.0, band));
    let mut after_first = SteeringReversals::new(0.0, band);
    after_first.push_curvatures(steering_curvatures(&segments[0].raw, false), car.wheelbase_m());
    assert_eq!(segments[1].entry, after_first);
    // Poses along `length` m from `start`, each step on the curvature
    // `f(t)` gives at its share `t` of the way: samples that curve as given.
    let curving = |start: Pose2, length: Real, reverse: bool, f: &dyn Fn(Real) -> Real| -> Vec<Sample> {
        let n = 30;
        let step = if reverse { -length / Real::from(n) } else { length / Real::from(n) };
        let mut pose = start;
        let mut out = vec![Sample { pose, kappa: f(0.0), interval: 0 }];
        for k in 1..=n {
            let t = Real::from(k) / Real::from(n);
            // The curvature per signed distance: the steering's, in either gear.
            pose = arc_pose(pose, f(t), step);
            out.push(Sample { pose, kappa: f(t), interval: k as usize });
        }
        out
    };
    // Curving left first and then right asks the wheels, straight at the
    // start, to turn back once; the given segment (right all along) never.
    // Counted from its own first value the smoothed one would look as good.
    let first = &segments[0];
    let samples = curving(first.raw[0], 3.0, false, &|t| 0.05 - 0.15 * t);
    assert_eq!(SteeringReversals::of_curvatures(samples.iter().map(|a| a.kappa), car.wheelbase_m(), band), 0);
    assert!(first.asks_more_reversals(&samples, &car));
    assert!(!first.asks_more_reversals(&curving(first.raw[0], 3.0, false, &|t| -0.05 - 0.05 * t), &car));
    // After a cusp the count goes on with the way the wheels were turning:
    // right, to -0.10 rad. A segment given from there on to -0.20 asks for
    // no reversal, one smoothed back to -0.05 for one (counted afresh from
    // -0.10 it would be none). The counts are of the curvature the poses
    // curve by, as the velocity profile finds it, not of the samples' own.
    let mut turning_right = SteeringReversals::new(0.0, band);
    for a in [-0.05, -0.10] {
        turning_right.push(a);
    }
    let cusp = segments[1].raw[0];
    let given_samples = curving(cusp, 1.0, true, &|t| kappa(-0.10 - 0.10 * t));
    let raw: Vec<Pose2> = given_samples.iter().map(|a| a.pose).collect();
    let given = Segment {
        raw_steering: steering_curvatures(&raw, true).collect(),
        raw,
        raw_kappa: given_samples.iter().map(|a| a.kappa).collect(),
        reverse: true,
        entry: turning_right,
    };
    let back = curving(cusp, 1.0, true, &|t| kappa(-0.10 + 0.05 * t));
    assert_eq!(SteeringReversals::of_curvatures(back.iter().map(|a| a.kappa), car.wheelbase_m(), band), 0);
    assert!(given.asks_more_reversals(&back, &car));
    assert!(!given.asks_more_reversals(&curving(cusp, 1.0, true, &|t| kappa(-0.10 - 0.05 * t)), &car));
    // Samples whose own curvatures say nothing of their poses are judged by
    // the poses: the same poses under a steady curvature still ask for one.
    let relabelled: Vec<Sample> = back.iter().map(|a| Sample { kappa: kappa(-0.10), ..*a }).collect();
    assert!(given.asks_more_reversals(&relabelled, &car));
}

#[test]
fn the_whole_path_asks_for_no_more_reversals_than_given() {
    // Given: right at a steady 0.33 rad for 3 m, then in reverse on to
    // 0.40 rad: the wheels only ever turn one way. A smoothed first segment
    // that turns on to 0.45 rad asks for no reversal itself, but the second,
    // given from 0.33 rad, then turns the wheels back: over the whole path
    // one reversal more than given, and the first segment is given back.
    let car = VehicleParams::tpcap();
    let band = 0.01;
    let kappa = |steer: Real| steer.tan() / car.wheelbase_m();
    let curving = |start: Pose2, length: Real, reverse: bool, f: &dyn Fn(Real) -> Real| -> Vec<Pose2> {
        let n = 30;
        let step = if reverse { -length / Real::from(n) } else { length / Real::from(n) };
        let mut pose = start;
        let mut out = vec![pose];
        for k in 1..=n {
            let t = Real::from(k) / Real::from(n);
            pose = arc_pose(pose, f(t), step);
            out.push(pose);
        }
        out
    };
    let forward = curving(Pose2::new(5.0, 10.0, 0.0), 3.0, false, &|_| kappa(-0.33));
    let backward = curving(forward[forward.len() - 1], 2.0, true, &|t| kappa(-0.33 - 0.07 * t));
    let path: Vec<PathPose> = forward
        .iter()
        .map(|&pose| PathPose { pose, reverse: false })
        .chain(backward.iter().skip(1).map(|&pose| PathPose { pose, reverse: true }))
        .collect();
    let segments = split(&path, car.wheelbase_m(), band);
    assert_eq!(segments.len(), 2);
    let result = |samples: Vec<Pose2>, unchanged: bool| SegmentResult {
        samples: samples.into_iter().enumerate().map(|(k, pose)| Sample { pose, kappa: 0.0, interval: k }).collect(),
        iterations: 1,
        free: 1,
        before: 1.0,
        after: 0.5,
        pulled_back: 0,
        unchanged,
        input_least: Real::INFINITY,
    };
    let further = curving(forward[0], 3.0, false, &|t| kappa(-0.33 - 0.12 * t));
    assert!(!segments[0].asks_more_reversals(&result(further.clone(), false).samples, &car));
    let kept = |first: Vec<Pose2>| {
        let results = vec![result(first, false), result(segments[1].raw.clone(), true)];
        no_more_reversals(&segments, results, car.wheelbase_m(), band).iter().map(|r| r.unchanged).collect::<Vec<_>>()
    };
    assert_eq!(kept(further), [true, true]);
    // Smoothed to the same steady turn, it is kept.
    assert_eq!(kept(curving(forward[0], 3.0, false, &|_| kappa(-0.33))), [false, true]);
}

#[test]
fn levenberg_marquardt_needs_far_fewer_iterations() {
    let w = world(&[(30.0, 1.0, 33.0, 6.5)]);
    let base = arcs(Pose2::new(5.0, 8.0, 0.0), &[(0.0, 20.0), (0.1, 10.0), (0.0, 15.0)]);
    let path = wiggle(&base, 0.25, 2.5, 3);
    let lm = smooth(&problem(&w, &path), &config(Method::LevenbergMarquardt)).unwrap();
    let gd = smooth(&problem(&w, &path), &config(Method::GradientDescent)).unwrap();
    assert!(lm.stats.iterations * 10 < gd.stats.iterations, "LM {} vs GD {}", lm.stats.iterations, gd.stats.iterations);
}

#[test]
fn the_output_starts_on_the_input_pose_exactly_at_any_heading() {
    // The first pose's heading is not taken back from the spline's tangent,
    // whose atan2 may differ from the given heading in the last bit (as it
    // did at −0.189 759 322 412 322 18 rad, a TPCAP case turned by 30°).
    let w = world(&[]);
    for k in 0..48 {
        let heading = -0.189_759_322_412_322_18 + 0.1309 * Real::from(k);
        let start = Pose2::new(30.0, 15.0, heading);
        let path = wiggle(&arcs(start, &[(0.0, 6.0), (0.05, 4.0)]), 0.1, 2.0, k as u64);
        assert_free(&w, &path);
        let out = smooth(&problem(&w, &path), &SmootherConfig::default()).unwrap();
        assert_eq!(out.poses[0].pose, path[0].pose, "heading {heading}");
        assert_eq!(out.poses.last().unwrap().pose, path.last().unwrap().pose, "heading {heading}");
    }
}

/// Paths of the heading sweep stay in the yard's middle: free by construction.
fn assert_free(w: &World, path: &[PathPose]) {
    assert!(is_free(w, path), "a test path collides");
}

#[test]
fn segments_smoothed_on_two_threads_give_what_one_thread_gives() {
    // Three segments (two cusps), smoothed side by side on a pool of two
    // threads and one after the other on a pool of one: the same poses, bit
    // for bit, and the same statistics.
    let w = world(&[(30.0, 1.0, 33.0, 6.5)]);
    let base = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 15.0), (0.1, 6.0), (0.0, -8.0), (-0.05, 10.0)]);
    let path = wiggle(&base, 0.2, 2.5, 5);
    assert!(is_free(&w, &base), "base");
    assert!(is_free(&w, &path), "wiggled");
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| smooth(&problem(&w, &path), &SmootherConfig::default()).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.stats.segments, 3);
    assert_eq!(one.cusps, two.cusps);
    assert_eq!(one.poses, two.poses);
    assert_eq!(
        (one.stats.iterations, one.stats.objective_after.to_bits(), one.stats.after.min_clearance_m.to_bits()),
        (two.stats.iterations, two.stats.objective_after.to_bits(), two.stats.after.min_clearance_m.to_bits())
    );
    check(&w, &path, &two).unwrap();
}

#[test]
fn a_spent_time_budget_returns_the_input_checked() {
    // With no time left the minimisers take no step: the output is the
    // input resampled, and keeps every promise.
    let w = world(&[]);
    let base = arcs(Pose2::new(5.0, 8.0, 0.0), &[(0.0, 20.0), (0.1, 10.0), (0.0, 15.0)]);
    let path = wiggle(&base, 0.25, 2.5, 3);
    for method in [Method::LevenbergMarquardt, Method::GradientDescent] {
        let spent = SmootherConfig { time_budget_s: Some(0.0), ..config(method) };
        let out = smooth(&problem(&w, &path), &spent).unwrap();
        assert_eq!(out.stats.iterations, 0, "{method:?}");
        assert!((out.stats.objective_after - out.stats.objective_before).abs() <= 1e-9 * out.stats.objective_before);
        check(&w, &path, &out).unwrap();
        // A budget longer than a `Duration` holds is no budget.
        let endless = SmootherConfig { time_budget_s: Some(1e300), ..config(method) };
        assert!(smooth(&problem(&w, &path), &endless).unwrap().stats.iterations > 0);
    }
}

#[test]
fn an_output_longer_than_the_pose_limit_is_refused() {
    let w = world(&[]);
    let path = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 40.0)]);
    let out = smooth(&problem(&w, &path), &SmootherConfig::default()).unwrap();
    let limit = out.poses.len() - 1;
    let short = SmootherConfig { max_poses: limit, ..SmootherConfig::default() };
    assert_eq!(smooth(&problem(&w, &path), &short).unwrap_err(), SmoothError::TooManyPoses { poses: 401, limit });
    let enough = SmootherConfig { max_poses: out.poses.len(), ..SmootherConfig::default() };
    assert_eq!(smooth(&problem(&w, &path), &enough).unwrap().poses.len(), out.poses.len());
}

#[test]
fn invalid_config_names_the_field() {
    let w = world(&[]);
    let path = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 10.0)]);
    let bad = SmootherConfig { output_spacing_m: -0.1, ..SmootherConfig::default() };
    let err = smooth(&problem(&w, &path), &bad).unwrap_err();
    assert!(err.to_string().contains("output_spacing_m") && err.to_string().contains("-0.1"), "{err}");
    let bad = SmootherConfig { curvature_margin: 1.5, ..SmootherConfig::default() };
    assert!(matches!(
        smooth(&problem(&w, &path), &bad),
        Err(SmoothError::InvalidConfig(Invalid { field: "curvature_margin", .. }))
    ));
    for (bad, field) in [
        (SmootherConfig { time_budget_s: Some(-1.0), ..SmootherConfig::default() }, "time_budget_s"),
        (SmootherConfig { time_budget_s: Some(Real::NAN), ..SmootherConfig::default() }, "time_budget_s"),
        (SmootherConfig { max_poses: 1, ..SmootherConfig::default() }, "max_poses"),
        (SmootherConfig { max_poses: usize::MAX, ..SmootherConfig::default() }, "max_poses"),
    ] {
        assert!(
            matches!(smooth(&problem(&w, &path), &bad), Err(SmoothError::InvalidConfig(Invalid { field: f, .. })) if f == field)
        );
    }
    // A field of the yard without its box is not this yard's.
    let boxed = world(&[(20.0, 12.0, 24.0, 18.0)]);
    let stale = Problem { field: &w.field, ..problem(&boxed, &path) };
    assert_eq!(smooth(&stale, &SmootherConfig::default()).unwrap_err(), SmoothError::FieldOfAnotherGrid);
    let mut nan = path.clone();
    nan[3].pose = Pose2::new(Real::NAN, 1.0, 0.0);
    assert!(matches!(
        smooth(&problem(&w, &nan), &SmootherConfig::default()),
        Err(SmoothError::NonFinitePose { index: 3, .. })
    ));
}

#[test]
fn degenerate_paths_have_defined_results() {
    let w = world(&[]);
    let p = |x: Real, reverse: bool| PathPose { pose: Pose2::new(x, 15.0, 0.0), reverse };
    for method in [Method::LevenbergMarquardt, Method::GradientDescent] {
        let c = config(method);
        assert!(smooth(&problem(&w, &[]), &c).unwrap().poses.is_empty());
        let one = smooth(&problem(&w, &[p(5.0, false)]), &c).unwrap();
        assert_eq!(one.poses.len(), 1);
        let two = smooth(&problem(&w, &[p(5.0, false), p(5.1, false)]), &c).unwrap();
        assert_eq!(two.poses.iter().map(|q| q.pose).collect::<Vec<_>>(), vec![p(5.0, false).pose, p(5.1, false).pose]);
        // Duplicate poses, in a run and in the middle of a path.
        let mut dup = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 6.0)]);
        for k in [0, 10, 10, 10, 30] {
            dup.insert(k, dup[k]);
        }
        let out = smooth(&problem(&w, &dup), &c).unwrap();
        check(&w, &dup, &out).unwrap();
        let same = vec![p(5.0, false); 12];
        let out = smooth(&problem(&w, &same), &c).unwrap();
        assert!(out.poses.iter().all(|q| q.pose == same[0].pose && q.kappa.is_finite()));
        // Consecutive cusps: forward, one step in reverse, forward.
        let cusped = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 5.0), (0.0, -0.1), (0.2, 5.0), (0.0, -0.1), (0.0, 3.0)]);
        assert_eq!(cusps(&cusped).len(), 4);
        let out = smooth(&problem(&w, &cusped), &c).unwrap();
        check(&w, &cusped, &out).unwrap();
    }
}

#[test]
fn a_path_through_a_narrow_gap_is_never_pushed_into_its_sides() {
    // A gap only a little wider than the car; the obstacle and Voronoi terms
    // would like more room than there is, and the safety check must hold.
    // Conservative rasterising takes up to a cell from each side.
    let half = 0.5 * VehicleParams::tpcap().width_m() + 0.5;
    let w = world(&[(28.0, 0.5, 32.0, 15.0 - half), (28.0, 15.0 + half, 32.0, 29.5)]);
    let base = arcs(Pose2::new(5.0, 15.0, 0.0), &[(0.0, 50.0)]);
    let path = wiggle(&base, 0.02, 4.0, 5);
    let checker = CollisionChecker::new(&w.vehicle, &w.grid, &w.field);
    let hit: Vec<_> = path.iter().filter(|p| !checker.pose_is_free(&p.pose)).map(|p| p.pose).take(3).collect();
    assert!(hit.is_empty(), "the test's input must be free: {hit:?}");
    for method in [Method::LevenbergMarquardt, Method::GradientDescent] {
        let out = smooth(&problem(&w, &path), &config(method)).unwrap();
        check(&w, &path, &out).unwrap();
    }
}

/// The least interpolated distance over every outline point, looked up one
/// by one: what the gauge's skipping must reproduce.
fn outline_min_by_brute_force(gauge: &ClearanceGauge<'_>, pose: &Pose2) -> Real {
    gauge
        .outline
        .iter()
        .map(|&q| gauge.field.obstacle_distance_at_point(pose.transform_point(q)).value)
        .fold(Real::INFINITY, Real::min)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Paths wandering among boxes and off the yard's edge, with random
    /// caps: the gauge's carried bounds and skipped outline points give the
    /// brute-force clearance wherever it is below the cap, and nowhere a
    /// value below the cap where it is not.
    #[test]
    fn the_gauge_gives_the_clearance_of_every_outline_point(
        boxes in proptest::collection::vec((2.0..56.0_f64, 2.0..26.0_f64, 0.3..4.0_f64, 0.3..4.0_f64), 0..6),
        start in (-2.0..62.0_f64, -2.0..32.0_f64, -3.2..3.2_f64),
        steps in proptest::collection::vec((-0.3..0.3_f64, -0.2..0.2_f64, 0.0..1.0_f64), 1..150),
        cap in 0.0..1.5_f64,
    ) {
        let boxes: Vec<_> = boxes.iter().map(|&(x, y, w, h)| (x, y, x + w, y + h)).collect();
        let w = world(&boxes);
        let footprint = Footprint::of(&w.vehicle);
        let gauge = ClearanceGauge::new(&footprint, &w.field);
        let mut pose = Pose2::new(start.0, start.1, start.2);
        let mut poses = Vec::new();
        // One cap along the path, now and then another, as the limits are.
        for &(kappa, step, other) in &steps {
            poses.push((pose, if other < 0.1 { 10.0 * other } else { cap }));
            pose = arc_pose(pose, kappa, step);
        }
        for first in [false, true] {
            let got = gauge.below_along(poses.iter().copied(), first);
            for (&(pose, cap), &value) in poses.iter().zip(&got) {
                let exact = outline_min_by_brute_force(&gauge, &pose);
                if exact < cap {
                    prop_assert!(value < cap, "{pose:?}: {value} for {exact} under cap {cap}");
                    if !first {
                        prop_assert_eq!(value, exact, "at {:?}", pose);
                    }
                } else {
                    prop_assert!(value >= cap, "{pose:?}: {value} for {exact} over cap {cap}");
                }
            }
        }
        // The least over the path is the least of every outline point of every pose.
        let path: Vec<(Pose2, Real)> = poses.iter().map(|&(p, _)| (p, 0.0)).collect();
        let exact = path.iter().map(|(p, _)| outline_min_by_brute_force(&gauge, p)).fold(Real::INFINITY, Real::min);
        prop_assert_eq!(gauge.least(&path), exact);
        // And under a cap, the least below it, or the cap.
        let raw: Vec<Pose2> = poses.iter().map(|&(p, _)| p).collect();
        let below = if cap <= 0.0 { cap } else { exact.min(cap) };
        prop_assert_eq!(gauge.least_below(&raw, cap), below);
    }
}

#[test]
fn on_a_map_without_obstacles_the_edge_still_counts() {
    // No occupied cell: every distance is infinite, and a pose hanging off
    // the map has outline points that read 0 there.
    let spec = GridSpec::new(Point2::new(0.0, 0.0), 0.2, 100, 60).unwrap();
    let grid = OccupancyGrid::new_free(spec);
    let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
    let footprint = Footprint::of(&VehicleParams::tpcap());
    let gauge = ClearanceGauge::new(&footprint, &field);
    let inside = Pose2::new(10.0, 6.0, 0.3);
    // Its rear corner on the map, its front off it.
    let hanging = Pose2::new(18.5, 6.0, 0.0);
    assert_eq!(outline_min_by_brute_force(&gauge, &hanging), 0.0);
    for first in [false, true] {
        let got = gauge.below_along([(inside, 0.5), (hanging, 0.5)], first);
        assert!(got[0] >= 0.5, "{got:?}");
        assert!(got[1] < 0.5, "{got:?}");
    }
    assert_eq!(gauge.least(&[(inside, 0.0)]), Real::INFINITY);
    assert_eq!(gauge.least(&[(inside, 0.0), (hanging, 0.0)]), 0.0);
}
