//! The driver: the path split at its cusps, every segment smoothed in
//! parallel, and segments given back where the whole path would ask the
//! wheels to turn back more often than the given one.

use crate::config::{SmoothError, SmootherConfig};
use crate::fit::{SegmentJob, smooth_segment};
use crate::gauge::{ClearanceGauge, metrics};
use crate::problem::{Problem, SmoothStats, Smoothed, SmoothedPose};
use crate::safety::{Check, input_clearances};
use crate::segment::{Counts, Layout, Segment, SegmentResult, split, steering_curvatures};
use kinopath_collision::CollisionChecker;
use kinopath_vehicle_model::{Footprint, Pose2, Real, SteeringReversals};
use rayon::prelude::*;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Smooths `problem.path`. The output starts and ends at the input's first
/// and last poses exactly, keeps every cusp pose, and is collision-free by
/// the search's check wherever it differs from the input.
pub fn smooth(problem: &Problem<'_>, config: &SmootherConfig) -> Result<Smoothed, SmoothError> {
    let started = Instant::now();
    config.validate()?;
    if !problem.field.is_of(problem.grid) {
        return Err(SmoothError::FieldOfAnotherGrid);
    }
    for (index, p) in problem.path.iter().enumerate() {
        if !p.pose.is_finite() {
            let q = p.pose;
            return Err(SmoothError::NonFinitePose { index, x: q.x(), y: q.y(), theta: q.theta() });
        }
    }
    // The output has about the input's length over the spacing, plus one.
    // Smoothing may shorten a wiggly input or lengthen it a little, so this
    // only refuses, before the work, an input clearly too long (over the
    // limit by a tenth); the output itself is counted below.
    let length: Real = problem.path.windows(2).map(|w| w[0].pose.distance_to(&w[1].pose)).sum();
    // The vertices the smoothing works on are counted alike, at their own spacing.
    let finest = config.output_spacing_m.min(config.vertex_spacing_m);
    let estimate = (length / finest - 1e-9).ceil().max(0.0) + 1.0;
    let too_many = |poses: Real| SmoothError::TooManyPoses { poses: poses as usize, limit: config.max_poses };
    if estimate > 1.1 * config.max_poses as Real {
        return Err(too_many(estimate));
    }
    let deadline = config.time_budget_s.and_then(|t| started.checked_add(Duration::try_from_secs_f64(t).ok()?));
    let checker = CollisionChecker::new(problem.vehicle, problem.grid, problem.field);
    let footprint = Footprint::of(problem.vehicle);
    let body_offsets = axis_points(&footprint);
    let d_max =
        config.obstacle_distance_m.unwrap_or_else(|| body_reach(&footprint, &body_offsets) + config.clearance_floor_m);
    let gauge = ClearanceGauge::new(&footprint, problem.field);
    let band = config.steering_dead_band_rad.unwrap_or(0.0);
    let segments = split(problem.path, problem.vehicle.wheelbase_m(), band);
    let check = Check { collision: &checker, clearance: &gauge, floor_m: config.clearance_floor_m };
    let mut input_samples: Vec<(Pose2, Real)> = Vec::with_capacity(problem.path.len());
    for (i, segment) in segments.iter().enumerate() {
        let skip = usize::from(i > 0);
        input_samples.extend(segment.raw.iter().zip(&segment.raw_kappa).skip(skip).map(|(p, k)| (*p, *k)));
    }
    // Segments are independent (their ends are fixed): they are smoothed on
    // the current rayon pool's threads, longest first, and joined in order,
    // so the result does not depend on the number of threads. A segment's
    // check first needs the input's clearances after its first minimisation:
    // they are offered to the pool first, longest first, so that a thread
    // that is free measures them while the segments are minimised.
    let layouts: Vec<Layout> = segments.iter().map(|s| Layout::of(s, config.vertex_spacing_m)).collect();
    let measured: Vec<OnceLock<Vec<Real>>> = segments.iter().map(|_| OnceLock::new()).collect();
    let mut order: Vec<usize> = (0..segments.len()).collect();
    order.sort_by(|&a, &b| layouts[b].length.total_cmp(&layouts[a].length));
    let input = |i: usize| &measured[i];
    let results: Vec<SegmentResult> = rayon::scope(|scope| {
        for &i in &order {
            if layouts[i].vertex_raw.is_some() {
                let (segment, layout, check) = (&segments[i], &layouts[i], &check);
                scope.spawn(move |_| {
                    input(i).get_or_init(|| input_clearances(segment, layout, check));
                });
            }
        }
        let mut done: Vec<(usize, SegmentResult)> = order
            .par_iter()
            .map(|&i| {
                let job = SegmentJob { segment: &segments[i], layout: &layouts[i], measured: input(i) };
                (i, smooth_segment(job, problem, &check, config, (d_max, deadline), &body_offsets))
            })
            .collect();
        done.sort_by_key(|&(i, _)| i);
        done.into_iter().map(|(_, r)| r).collect()
    });
    let results = match config.steering_dead_band_rad {
        Some(band) => no_more_reversals(&segments, results, problem.vehicle.wheelbase_m(), band),
        None => results,
    };
    // The input's clearances are known wherever they are below the floor.
    let input_least = results.iter().fold(Real::INFINITY, |a, r| a.min(r.input_least));
    let mut stats = SmoothStats { segments: segments.len(), ..SmoothStats::default() };
    let mut poses: Vec<SmoothedPose> = Vec::with_capacity(problem.path.len());
    let mut cusps = Vec::new();
    for (i, (segment, result)) in segments.iter().zip(results).enumerate() {
        stats.iterations += result.iterations;
        stats.free_vertices += result.free;
        stats.objective_before += result.before;
        stats.objective_after += result.after;
        stats.pulled_back_vertices += result.pulled_back;
        stats.unchanged_segments += usize::from(result.unchanged);
        if i > 0 {
            cusps.push(poses.len() - 1);
        }
        let skip = usize::from(i > 0);
        poses.extend(result.samples.iter().skip(skip).map(|s| SmoothedPose {
            pose: s.pose,
            reverse: segment.reverse,
            kappa: s.kappa,
        }));
    }
    if poses.len() > config.max_poses {
        return Err(too_many(poses.len() as Real));
    }
    if let (Some(first), Some(given)) = (poses.first_mut(), problem.path.first()) {
        first.reverse = given.reverse;
    }
    stats.time = started.elapsed();
    let measuring = Instant::now();
    let output: Vec<(Pose2, Real)> = poses.iter().map(|p| (p.pose, p.kappa)).collect();
    (stats.before, stats.after) = rayon::join(
        || metrics(&input_samples, &gauge, (input_least < config.clearance_floor_m).then_some(input_least)),
        || metrics(&output, &gauge, None),
    );
    stats.metrics_time = measuring.elapsed();
    Ok(Smoothed { poses, cusps, stats })
}

/// Where the obstacle term looks, along the body's axis from the rear axle, m:
/// bumper to bumper, at most half the width apart, so every point of the body
/// is within [`body_reach`] (at most `√(1 + ¼)·w/2 ≈ 1.12·w/2`) of one of them.
pub(crate) fn axis_points(footprint: &Footprint) -> Vec<Real> {
    let half_width = 0.5 * footprint.width_m();
    let gaps = (footprint.length_m() / half_width).ceil().max(1.0) as usize;
    let step = footprint.length_m() / gaps as Real;
    (0..=gaps).map(|i| -footprint.rear_m() + i as Real * step).collect()
}

/// The farthest any point of the body is from its nearest axis point: half the
/// width across, half the points' spacing along. With `d_max` this plus the
/// clearance floor, a path the obstacle term is content with keeps its whole
/// outline, corners too, as far from obstacles as the safety check asks.
pub(crate) fn body_reach(footprint: &Footprint, axis: &[Real]) -> Real {
    let step = if axis.len() > 1 { axis[1] - axis[0] } else { 0.0 };
    (0.5 * footprint.width_m()).hypot(0.5 * step)
}

/// The segments' results, smoothed ones given back as they were until,
/// counted over the whole path as driven (from straight wheels at the
/// start), the path up to the end of each segment asks for no more steering
/// reversals than the given path up to there: first the segment itself, then
/// the smoothed ones before it, latest first. Each segment is first held to
/// no more than the given one from where the given path stands as it starts
/// ([`Segment::asks_more_reversals`]); a smoothed segment may still end with
/// its wheels turning another way than the given one's, which the next
/// segment then pays for.
pub(crate) fn no_more_reversals(
    segments: &[Segment],
    results: Vec<SegmentResult>,
    wheelbase_m: Real,
    band: Real,
) -> Vec<SegmentResult> {
    let smoothed: Vec<Vec<Real>> = segments
        .iter()
        .zip(&results)
        .map(|(s, r)| {
            let poses: Vec<Pose2> = r.samples.iter().map(|a| a.pose).collect();
            steering_curvatures(&poses, s.reverse).collect()
        })
        .collect();
    let mut kept: Vec<bool> = results.iter().map(|r| !r.unchanged).collect();
    // The reversals over segments `..=j`, each as kept or as given.
    let driven = |kept: &[bool], j: usize| {
        let mut counter = SteeringReversals::new(0.0, band);
        for (i, segment) in segments.iter().enumerate().take(j + 1) {
            let kappas = if kept[i] { &smoothed[i] } else { &segment.raw_steering };
            counter.push_curvatures(kappas.iter().copied(), wheelbase_m);
        }
        counter.count()
    };
    let mut given = SteeringReversals::new(0.0, band);
    for (j, segment) in segments.iter().enumerate() {
        given.push_curvatures(segment.raw_steering.iter().copied(), wheelbase_m);
        let mut back = (0..=j).rev();
        while driven(&kept, j) > given.count() {
            // All given back, the count is the given one's: this ends.
            let Some(i) = back.find(|&i| kept[i]) else { break };
            kept[i] = false;
        }
    }
    segments
        .iter()
        .zip(results)
        .zip(kept)
        .map(|((segment, result), kept)| {
            if kept || result.unchanged {
                return result;
            }
            let counts = Counts { iterations: result.iterations, free: result.free, pulled_back: result.pulled_back };
            segment.as_given(result.before, counts, result.input_least)
        })
        .collect()
}
