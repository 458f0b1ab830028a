//! Smoothing one segment: the objective minimised, its curve checked, and
//! vertices pinned or the fit stiffened where it fails the check.

use crate::config::{Method, SmootherConfig};
use crate::curve::{Sample, SegmentCurve};
use crate::objective::{Body, Objective, P, Terms};
use crate::problem::Problem;
use crate::safety::{
    CURVATURE_ROUNDING, Check, Failure, Limits, clearance_limits, failing_intervals, input_clearances,
};
use crate::segment::{Counts, Layout, Segment, SegmentResult};
use crate::{curve, shape, solve};
use kinopath_vehicle_model::Real;
use std::sync::OnceLock;
use std::time::Instant;

/// Rounds of pinning failing stretches back to the input and re-optimising.
pub(crate) const MAX_PIN_ROUNDS: usize = 8;
/// Times the curvature weight may be raised, by [`STIFFENING`] each, for a
/// segment that turns too tightly but collides nowhere.
pub(crate) const MAX_STIFFENINGS: usize = 3;
/// The factor on the curvature weight per stiffening.
pub(crate) const STIFFENING: Real = 10.0;

/// Vertices either side of a failing interval that are pinned with it.
pub(crate) const PIN_REACH: usize = 1;

/// A segment to smooth, where its vertices are, and where its input's
/// clearances go once measured ([`input_clearances`]).
#[derive(Clone, Copy)]
pub(crate) struct SegmentJob<'a> {
    pub(crate) segment: &'a Segment,
    pub(crate) layout: &'a Layout,
    pub(crate) measured: &'a OnceLock<Vec<Real>>,
}

/// Smooths one segment and checks it; the input back on failure.
pub(crate) fn smooth_segment(
    job: SegmentJob<'_>,
    problem: &Problem<'_>,
    check: &Check<'_>,
    config: &SmootherConfig,
    (d_max, deadline): (Real, Option<Instant>),
    body_offsets: &[Real],
) -> SegmentResult {
    let SegmentJob { segment, layout, measured } = job;
    let raw = &segment.raw;
    let length = layout.length;
    let least = |clearance: &[Real]| clearance.iter().fold(Real::INFINITY, |a, &c| a.min(c));
    let unchanged = |before, iterations, free, pulled_back, input_least| {
        let counts = Counts { iterations, free, pulled_back };
        segment.as_given(before, counts, input_least)
    };
    let Some(vertex_raw) = &layout.vertex_raw else {
        return unchanged(0.0, 0, 0, 0, check.clearance.least_below(raw, check.floor_m));
    };
    let intervals = vertex_raw.len() - 1;
    let input: Vec<P> = vertex_raw.iter().map(|&k| [raw[k].x(), raw[k].y()]).collect();
    let h = length / intervals as Real;
    // The curvature the objective aims under, and the curve's cap at pinned vertices.
    let kappa_cap = config.curvature_margin * problem.vehicle.kappa_max();
    let (raw_kappa, reverse) = (&segment.raw_kappa, segment.reverse);
    let curve = SegmentCurve { raw, raw_kappa, vertex_raw, reverse, kappa_cap };
    let mut pts = with_ghosts(&curve, &input, h);
    let w = [config.voronoi_weight, config.obstacle_weight, config.curvature_weight, config.smoothness_weight];
    let terms = Terms::new(w, h, d_max, kappa_cap);
    // Per point of `pts` (ghost, vertices, ghost): pinned, and the direction of travel there.
    let mut pinned = vec![false; intervals + 3];
    for p in [0, 1, intervals + 1, intervals + 2] {
        pinned[p] = true;
    }
    let tangents: Vec<P> =
        (0..intervals + 3).map(|p| curve.travel(vertex_raw[p.saturating_sub(1).min(intervals)])).collect();
    let body = Body { offsets_m: body_offsets, reverse: segment.reverse };
    let before = Objective { field: problem.field, terms, pinned: &pinned, tangents: &tangents, body }.value(&pts);
    let stopping =
        solve::Stopping { max_iterations: config.iteration_cap(), tolerance: config.stopping_tolerance(), deadline };
    let free = intervals - 1;
    let minimise = |solving: Terms, pinned: &[bool], pts: &mut Vec<P>| {
        let objective = Objective { field: problem.field, terms: solving, pinned, tangents: &tangents, body };
        match config.method {
            Method::GradientDescent => solve::gradient_descent(&objective, pts, stopping),
            // Not positive definite cannot happen (JᵀJ plus the pinned
            // identity rows, with fixed ends); should faer fail to set up,
            // the vertices stay where they are and the checks decide.
            Method::LevenbergMarquardt => {
                solve::levenberg_marquardt(&objective, pts, stopping).map_or(0, |done| done.iterations)
            }
        }
    };
    let mut iterations = minimise(terms, &pinned, &mut pts);
    // Measured by a free thread meanwhile, or now.
    let input_clearance = measured.get_or_init(|| input_clearances(segment, layout, check));
    let input_least = least(input_clearance);
    let limit = Limits {
        curvature: curvature_limits(segment, vertex_raw, problem.vehicle.kappa_max()),
        clearance: clearance_limits(input_clearance),
    };
    // The terms the solver minimises: the configured ones, with the curvature
    // weight raised when the result turns too tightly (judged always by `terms`).
    let (mut solving, mut stiffenings) = (terms, 0);
    // Where the unstiffened path was too tight, kept while stiffening is tried.
    let mut tight: Vec<Failure> = Vec::new();
    for round in 0..=MAX_PIN_ROUNDS + MAX_STIFFENINGS {
        if round > 0 {
            iterations += minimise(solving, &pinned, &mut pts);
        }
        let vertices = &pts[1..=intervals + 1];
        let samples = curve
            .dense(vertices, &pinned[1..=intervals + 1], 0.5 * config.output_spacing_m)
            .map(|dense| curve::resample(&dense, config.output_spacing_m));
        // Out of time, the curve is checked but not shaped.
        let tube = if stopping.out_of_time() { 0.0 } else { config.heading_tube_rad };
        let bad = match checked_curve(samples, round == 0, segment, check, &limit, tube) {
            Ok(samples) => {
                let after =
                    Objective { field: problem.field, terms, pinned: &pinned, tangents: &tangents, body }.value(&pts);
                let pulled_back = pinned[2..=intervals].iter().filter(|&&p| p).count();
                let more_reversals =
                    config.steering_dead_band_rad.is_some() && segment.asks_more_reversals(&samples, problem.vehicle);
                if after > before || more_reversals {
                    return unchanged(before, iterations, free, pulled_back, input_least);
                }
                let unchanged = false;
                return SegmentResult { samples, iterations, free, before, after, pulled_back, unchanged, input_least };
            }
            Err(bad) => bad,
        };
        // Out of time: no more rounds (each would only repeat the check).
        if stopping.out_of_time() {
            break;
        }
        let collides = bad.iter().any(|f| f.collides);
        // Only too tight, nowhere colliding: stiffen the curvature term and
        // try again, before giving any vertex up.
        if stiffenings < MAX_STIFFENINGS && !collides {
            if stiffenings == 0 {
                tight = bad;
            }
            stiffenings += 1;
            solving.curvature *= STIFFENING.sqrt();
            continue;
        }
        // A stiffer path swings wider; where that made it collide, undo the
        // stiffening and give up only the vertices that were too tight.
        if stiffenings > 0 && collides && !tight.is_empty() {
            solving = terms;
            stiffenings = MAX_STIFFENINGS;
            if pin_about(&std::mem::take(&mut tight), &mut pinned, &mut pts, &input) {
                continue;
            }
        }
        if !pin_about(&bad, &mut pinned, &mut pts, &input) {
            break;
        }
    }
    unchanged(before, iterations, free, free, input_least)
}

/// The curve to give, shaped where that passes the check ([`Shaper`]), else
/// as sampled where that passes; or the intervals where the sampled curve
/// fails (all of them when it could not be sampled). With `shape_first`, the
/// shaped curve is checked before the sampled one, so that where it passes
/// one check serves, unless the sampled curve already turns too tightly
/// (over `parking`, `random-100` and the 20 TPCAP cases this skips only
/// attempts that fail).
pub(crate) fn checked_curve(
    samples: Option<Vec<Sample>>,
    shape_first: bool,
    segment: &Segment,
    check: &Check<'_>,
    limit: &Limits,
    tube: Real,
) -> Result<Vec<Sample>, Vec<Failure>> {
    let Some(samples) = samples else {
        return Err((0..limit.curvature.len()).map(|j| Failure { interval: j, collides: true }).collect());
    };
    let shaper = Shaper::new(&samples, segment, check, limit, tube);
    // Where the spline turns too tightly the shaped curve mostly does too:
    // then the spline's own failures are what the next round needs.
    let tight = || samples.iter().any(|a| limit.too_tight(a));
    let first = shaper.as_ref().filter(|_| shape_first && !tight()).map(|s| s.attempt(tube, &s.unfrozen()));
    let first = match first {
        Some(Attempt::Passed(shaped)) => return Ok(shaped),
        other => other,
    };
    let bad = failing_intervals(&samples, segment, check, limit);
    if !bad.is_empty() {
        return Err(bad);
    }
    let shaped = shaper.and_then(|s| s.shape(tube, first));
    Ok(shaped.unwrap_or(samples))
}

/// How one attempt at shaping a curve came out.
pub(crate) enum Attempt {
    /// Shaped, and it passes the check.
    Passed(Vec<Sample>),
    /// Shaped, and it fails the check about these intervals.
    Failed(Vec<Failure>),
    /// Not shaped (the closing correction failed or moved the path too far).
    Unshaped,
}

/// Shaping of one curve's curvature ([`shape`]), checked as the curve is.
pub(crate) struct Shaper<'a> {
    pub(crate) samples: &'a [Sample],
    /// Arc length of each sample.
    pub(crate) s: Vec<Real>,
    /// The curvature each interval between samples may reach.
    pub(crate) curvature: Vec<Real>,
    pub(crate) segment: &'a Segment,
    pub(crate) check: &'a Check<'a>,
    pub(crate) limit: &'a Limits,
}

impl<'a> Shaper<'a> {
    /// `None` when there is nothing to shape: a tube of 0, too few samples,
    /// or two coinciding.
    pub(crate) fn new(
        samples: &'a [Sample],
        segment: &'a Segment,
        check: &'a Check<'a>,
        limit: &'a Limits,
        tube: Real,
    ) -> Option<Self> {
        if tube.is_nan() || tube <= 0.0 || samples.len() < 4 {
            return None;
        }
        let s = shape::arc_lengths(samples)?;
        let curvature = samples[..samples.len() - 1].iter().map(|a| limit.curvature[a.interval]).collect();
        Some(Self { samples, s, curvature, segment, check, limit })
    }

    /// Nothing frozen.
    pub(crate) fn unfrozen(&self) -> Vec<bool> {
        vec![false; self.samples.len() - 1]
    }

    /// Shapes with pieces found in `tube` (closed at the ends, widening over
    /// [`SHAPE_RAMP_M`]), keeping the `frozen` intervals' curvature, and checks.
    pub(crate) fn attempt(&self, tube: Real, frozen: &[bool]) -> Attempt {
        let total = self.s[self.s.len() - 1];
        let half: Vec<Real> =
            self.s.iter().map(|&at| tube * (at.min(total - at) / SHAPE_RAMP_M).clamp(0.0, 1.0)).collect();
        let bounds = shape::Bounds { frozen, curvature: &self.curvature };
        match shape::shaped(self.samples, &self.s, &half, &bounds, self.segment.reverse, SHAPE_MAX_SHIFT_M) {
            None => Attempt::Unshaped,
            Some(shaped) => {
                let bad = failing_intervals(&shaped, self.segment, self.check, self.limit);
                if bad.is_empty() { Attempt::Passed(shaped) } else { Attempt::Failed(bad) }
            }
        }
    }

    /// A shaped curve that passes: the intervals about each failure frozen,
    /// a few rounds, then narrower tubes; `first` is the outcome of a first
    /// attempt already made (the full tube, nothing frozen). `None` if none
    /// passes.
    pub(crate) fn shape(&self, tube: Real, first: Option<Attempt>) -> Option<Vec<Sample>> {
        let mut first = first;
        for tube in [tube, 0.5 * tube, 0.25 * tube] {
            let mut frozen = self.unfrozen();
            for _ in 0..SHAPE_ROUNDS {
                match first.take().unwrap_or_else(|| self.attempt(tube, &frozen)) {
                    Attempt::Passed(shaped) => return Some(shaped),
                    Attempt::Unshaped => break,
                    Attempt::Failed(bad) => {
                        let mut more = false;
                        for (frozen, a) in frozen.iter_mut().zip(self.samples) {
                            let near = bad.iter().any(|f| f.interval + 1 >= a.interval && f.interval <= a.interval + 1);
                            more |= near && !*frozen;
                            *frozen |= near;
                        }
                        // Nothing more to keep: the next round would repeat this one.
                        if !more {
                            break;
                        }
                    }
                }
            }
        }
        None
    }
}

/// The tube about the heading closes to nothing over this from each end, m.
pub(crate) const SHAPE_RAMP_M: Real = 2.0;

/// Rounds of freezing failed stretches before a narrower tube is tried.
pub(crate) const SHAPE_ROUNDS: usize = 3;

/// Shaping may move no output pose farther than this from the spline's, m.
pub(crate) const SHAPE_MAX_SHIFT_M: Real = 0.05;

/// The vertices with a ghost point before the first and after the last, on
/// the lines of the end headings, one chord out: they hold the ends' headings
/// in the smoothness and curvature terms.
pub(crate) fn with_ghosts(curve: &SegmentCurve<'_>, input: &[P], h: Real) -> Vec<P> {
    let intervals = input.len() - 1;
    let ghost = |at: P, next: P, k: usize, sign: Real| {
        let [c, s] = curve.travel(k);
        let reach = (next[0] - at[0]).hypot(next[1] - at[1]);
        let reach = if reach > 0.0 { reach } else { h };
        [at[0] + sign * reach * c, at[1] + sign * reach * s]
    };
    let mut pts = Vec::with_capacity(intervals + 3);
    pts.push(ghost(input[0], input[1], 0, -1.0));
    pts.extend_from_slice(input);
    pts.push(ghost(input[intervals], input[intervals - 1], curve.raw.len() - 1, 1.0));
    pts
}

/// Pins the vertices about each failing interval back to their input
/// positions (`pts` and `pinned` hold the ghosts too); whether any moved.
pub(crate) fn pin_about(bad: &[Failure], pinned: &mut [bool], pts: &mut [P], input: &[P]) -> bool {
    let intervals = input.len() - 1;
    let mut changed = false;
    for j in bad.iter().map(|f| f.interval) {
        for i in j.saturating_sub(PIN_REACH)..=(j + 1 + PIN_REACH).min(intervals) {
            if !pinned[i + 1] {
                pinned[i + 1] = true;
                pts[i + 1] = input[i];
                changed = true;
            }
        }
    }
    changed
}

/// The curvature each vertex interval may reach: `kappa_max`, or the input's
/// own about that interval if higher.
pub(crate) fn curvature_limits(segment: &Segment, vertex_raw: &[usize], kappa_max: Real) -> Vec<Real> {
    let intervals = vertex_raw.len() - 1;
    (0..intervals)
        .map(|j| {
            let lo = vertex_raw[j.saturating_sub(1)];
            let hi = vertex_raw[(j + 2).min(intervals)];
            segment.raw_kappa[lo..=hi].iter().fold(kappa_max, |a, k| a.max(k.abs())) * (1.0 + CURVATURE_ROUNDING)
        })
        .collect()
}
