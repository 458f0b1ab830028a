//! Shape-preserving curvature: the output's curvature made monotone between
//! the turning points that the path's shape needs, so that it turns the
//! steering wheel back only where the path does, not where the spline rings.
//!
//! A spline through optimised vertices carries small wobbles of curvature
//! between the vertices and next to fixed headings (a few hundredths of a
//! 1/m over a metre), and the vertices themselves a few more; each is a
//! reversal of the steering to the vehicle that drives it, though removing it
//! moves the heading by milliradians and the path by millimetres. So:
//!
//! 1. **Which turning points to keep.** Of all headings within `±tube` of the
//!    spline's (the tube closing to nothing over the last metres before each
//!    end), the taut string, the shortest curve in the plane of arc length
//!    and heading, has a slope (a curvature) with the fewest local extremes
//!    (Davies and Kovac, "Local extremes, runs, strings and multiresolution",
//!    Ann. Statist. 29, 2001). Its extremes split the path into pieces, each
//!    at the spline's own extreme curvature within the string's extreme run.
//! 2. **The curvature.** On each piece the curvature is replaced by the
//!    closest monotone one (rising or falling as the string does there), in
//!    least squares weighted by length: pool adjacent violators. A pooled run
//!    keeps its integral, so the heading at both ends of it is the spline's:
//!    the heading strays only inside runs, and the path only by millimetres,
//!    not by the tube's width times the path's length.
//! 3. **Closing.** Positions follow from the heading, arc by arc, from the
//!    first pose, and end a little off the last one; a heading bump
//!    `w(s)·(c₁ + c₂·(2s/S − 1))` and a stretch of the arc lengths by
//!    `1 + λ·w(s)`, with `w` zero at the ends and wherever the curvature is
//!    at its bound and rising at most 1/2 per metre, are solved for by
//!    Gauss–Newton until the last pose is met to a nanometre.
//!
//! The result keeps the first and last poses exactly, and each sample's
//! curvature is that of the exact arc to the next, so the safety check sees
//! the motion itself; the caller checks it as it checked the spline, and
//! where a stretch fails, keeps that stretch's curvature as the spline had it
//! (its positions still follow the headings before it).

use crate::curve::Sample;
use kinopath_vehicle_model::{Pose2, Real, normalize_angle};
use std::f64::consts::PI;

/// Curvature within this of its bound leaves the closing correction less
/// room in proportion, 1/m.
const ROOM_SCALE: Real = 0.005;

/// The closing correction's weight changes by at most one over this, m.
const ROOM_RAMP_M: Real = 2.0;

/// Arc length from the first sample to each, along the circular arcs between
/// consecutive samples; `None` when two samples coincide.
pub(crate) fn arc_lengths(samples: &[Sample]) -> Option<Vec<Real>> {
    let mut s = Vec::with_capacity(samples.len());
    s.push(0.0);
    for w in samples.windows(2) {
        let d = crate::curve::Arc::new(&w[0].pose, &w[1].pose).length_m();
        if !(d.is_finite() && d > 1e-9) {
            return None;
        }
        s.push(s[s.len() - 1] + d);
    }
    Some(s)
}

/// What the shaping must respect, per interval between consecutive samples.
pub(crate) struct Bounds<'a> {
    /// Keep this interval's curvature (the check failed about it).
    pub frozen: &'a [bool],
    /// The largest |curvature| allowed, 1/m.
    pub curvature: &'a [Real],
}

/// The shaped version of `samples` (consecutive samples on circular arcs, as
/// [`crate::curve::resample`] gives them, at arc lengths `s`), its pieces
/// found with the tube `±half[k]` about the heading (`half` 0 at both ends);
/// `None` when the samples are too few, the closing correction does not
/// converge, or a position would move more than `max_shift_m`.
pub(crate) fn shaped(
    samples: &[Sample],
    s: &[Real],
    half: &[Real],
    bounds: &Bounds<'_>,
    reverse: bool,
    max_shift_m: Real,
) -> Option<Vec<Sample>> {
    let n = samples.len();
    if n < 4 {
        return None;
    }
    let steps: Vec<Real> = s.windows(2).map(|w| w[1] - w[0]).collect();
    let total = s[n - 1];
    let mut theta = Vec::with_capacity(n);
    theta.push(samples[0].pose.theta());
    for w in samples.windows(2) {
        theta.push(theta[theta.len() - 1] + normalize_angle(w[1].pose.theta() - w[0].pose.theta()));
    }
    // The turn per metre of each interval: of the heading, which turns as the
    // direction of travel does in either direction.
    let turn: Vec<Real> = theta.windows(2).zip(&steps).map(|(w, d)| (w[1] - w[0]) / d).collect();
    let lo: Vec<Real> = theta.iter().zip(half).map(|(t, e)| t - e).collect();
    let hi: Vec<Real> = theta.iter().zip(half).map(|(t, e)| t + e).collect();
    let string = taut_string(s, &lo, &hi);
    let slopes: Vec<Real> = string.windows(2).zip(&steps).map(|(w, d)| (w[1] - w[0]) / d).collect();
    let mut shaped = turn.clone();
    for (range, rising) in pieces(&slopes, &turn) {
        // Within a piece, each run between frozen intervals on its own.
        let mut a = range.start;
        while a < range.end {
            if bounds.frozen[a] {
                a += 1;
                continue;
            }
            let b = (a..range.end).find(|&k| bounds.frozen[k]).unwrap_or(range.end);
            monotone(&mut shaped[a..b], &steps[a..b], rising);
            a = b;
        }
    }
    let mut heading = Vec::with_capacity(n);
    heading.push(theta[0]);
    for (k, t) in shaped.iter().enumerate() {
        heading.push(heading[k] + t * steps[k]);
    }
    // The closing correction acts away from the ends, from frozen intervals
    // and from curvatures at their bound, in proportion to the room left.
    let room = |k: usize| {
        if bounds.frozen[k] { 0.0 } else { ((bounds.curvature[k] - shaped[k].abs()) / ROOM_SCALE).clamp(0.0, 1.0) }
    };
    let mut weight: Vec<Real> =
        (0..n).map(|k| bump(s[k] / total) * room(k.min(n - 2)).min(room(k.saturating_sub(1)))).collect();
    // Changing slowly, so that the correction's own curvature stays far
    // below the wobbles.
    for k in 1..n {
        weight[k] = weight[k].min(weight[k - 1] + steps[k - 1] / ROOM_RAMP_M);
    }
    for k in (0..n - 1).rev() {
        weight[k] = weight[k].min(weight[k + 1] + steps[k] / ROOM_RAMP_M);
    }
    let closing = Closing {
        heading: &heading,
        across: s.iter().map(|at| 2.0 * at / total - 1.0).collect(),
        weight: &weight,
        stretch: weight.windows(2).map(|w| w[0].min(w[1])).collect(),
        steps: &steps,
        back: if reverse { PI } else { 0.0 },
    };
    let goal = samples[n - 1].pose;
    // Relative to the start, so that rounding does not grow with the map's
    // coordinates (a nanometre is below the rounding of a UTM easting).
    let (x0, y0) = (samples[0].pose.x(), samples[0].pose.y());
    let Closed { headings, lengths, positions } = closing.solve([goal.x() - x0, goal.y() - y0], total)?;
    let mut out = Vec::with_capacity(n);
    for (k, (p, sample)) in positions.iter().map(|p| [x0 + p[0], y0 + p[1]]).zip(samples).enumerate() {
        let (dx, dy) = (p[0] - sample.pose.x(), p[1] - sample.pose.y());
        if dx * dx + dy * dy > max_shift_m * max_shift_m {
            return None;
        }
        let j = k.min(n - 2);
        let turn = (headings[j + 1] - headings[j]) / lengths[j];
        out.push(Sample {
            pose: Pose2::new(p[0], p[1], normalize_angle(headings[k])),
            kappa: if reverse { -turn } else { turn },
            interval: sample.interval,
        });
    }
    out[0].pose = samples[0].pose;
    out[n - 1].pose = goal;
    Some(out)
}

/// The closing correction: headings `heading[k] + weight[k]·(c₁ + c₂·across[k])`
/// and arc lengths `steps[k]·(1 + λ·stretch[k])`, the unknowns `x = (λ, c₁, c₂)`.
struct Closing<'a> {
    heading: &'a [Real],
    /// From −1 at the start to 1 at the end, so the two bumps turn the end
    /// two different ways.
    across: Vec<Real>,
    weight: &'a [Real],
    stretch: Vec<Real>,
    steps: &'a [Real],
    /// π in reverse: the direction of travel is the heading turned round.
    back: Real,
}

/// The closed curve: headings, arc lengths and positions.
struct Closed {
    headings: Vec<Real>,
    lengths: Vec<Real>,
    positions: Vec<[Real; 2]>,
}

/// A walk along the arcs: the positions, and the end's derivative by each
/// unknown.
struct Walk {
    positions: Vec<[Real; 2]>,
    jacobian: [[Real; 3]; 2],
}

/// A smooth bump on [0, 1], zero with its slope at both ends, 1 in the middle.
fn bump(u: Real) -> Real {
    let q = 4.0 * u * (1.0 - u);
    q * q
}

impl Closing<'_> {
    /// The heading bump's basis function `c` (0: 1, 1: across) at sample `k`.
    fn basis(&self, k: usize, c: usize) -> Real {
        if c == 0 { 1.0 } else { self.across[k] }
    }

    /// The headings and arc lengths for the unknowns `x`.
    fn at(&self, x: &[Real; 3]) -> (Vec<Real>, Vec<Real>) {
        let h = (0..self.heading.len())
            .map(|k| self.heading[k] + self.weight[k] * (x[1] + x[2] * self.across[k]))
            .collect();
        let lengths = self.steps.iter().zip(&self.stretch).map(|(d, w)| d * (1.0 + x[0] * w)).collect();
        (h, lengths)
    }

    /// Positions relative to the start along arcs of `lengths`, each arc
    /// turning from one heading to the next, and the end's derivatives by the unknowns (to
    /// first order in each arc's turn, which is all Gauss–Newton needs).
    fn walk(&self, heading: &[Real], lengths: &[Real]) -> Walk {
        let mut p = [0.0, 0.0];
        let mut positions = Vec::with_capacity(heading.len());
        positions.push(p);
        let mut jacobian = [[0.0; 3]; 2];
        for (k, len) in lengths.iter().enumerate() {
            // The chord of an arc of length `len` turning by twice `half`.
            let half = 0.5 * (heading[k + 1] - heading[k]);
            // sin(x)/x by its series where the turn is small (always, at the
            // output's spacing), to rounding.
            let h2 = half * half;
            let chord = if h2 < 1e-4 { len * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)) } else { len * half.sin() / half };
            let (sin, cos) = (heading[k] + half + self.back).sin_cos();
            p = [p[0] + chord * cos, p[1] + chord * sin];
            positions.push(p);
            // λ lengthens the chord; c turns it by the mean of its ends' bumps.
            let along = chord / len * self.steps[k] * self.stretch[k];
            let turn_by =
                |c: usize| 0.5 * (self.weight[k] * self.basis(k, c) + self.weight[k + 1] * self.basis(k + 1, c));
            for (r, (u, v)) in [(cos, -sin), (sin, cos)].into_iter().enumerate() {
                jacobian[r][0] += along * u;
                jacobian[r][1] += chord * v * turn_by(0);
                jacobian[r][2] += chord * v * turn_by(1);
            }
        }
        Walk { positions, jacobian }
    }

    /// The headings, arc lengths and positions (relative to the start) whose
    /// end is within a nanometre of `goal` (relative to the start too), the
    /// unknowns found by Gauss–Newton with least-norm steps from zero, each
    /// scaled to move the end about a metre per unit on a path of length
    /// `total`; `None` if that fails or an arc would run backwards.
    fn solve(&self, goal: [Real; 2], total: Real) -> Option<Closed> {
        let scale = [1.0 / total, 2.0 / total, 2.0 / total];
        let mut x = [0.0; 3];
        for _ in 0..8 {
            let (h, lengths) = self.at(&x);
            let walk = self.walk(&h, &lengths);
            let end = walk.positions[walk.positions.len() - 1];
            let e = [end[0] - goal[0], end[1] - goal[1]];
            if e[0].hypot(e[1]) < 1e-9 {
                // Every arc still runs forwards.
                return lengths.iter().all(|&l| l > 0.0).then_some(Closed {
                    headings: h,
                    lengths,
                    positions: walk.positions,
                });
            }
            let jac: [[Real; 3]; 2] = walk.jacobian.map(|row| [0, 1, 2].map(|v| row[v] * scale[v]));
            // The least-norm step Jᵀ (J Jᵀ)⁻¹ (−e).
            let jjt = |r: usize, c: usize| (0..3).map(|v| jac[r][v] * jac[c][v]).sum::<Real>();
            let (a, b, d) = (jjt(0, 0), jjt(0, 1), jjt(1, 1));
            let det = a * d - b * b;
            if det.is_nan() || det <= 1e-12 * a * d {
                return None;
            }
            let y = [(-e[0] * d + e[1] * b) / det, (e[0] * b - e[1] * a) / det];
            for v in 0..3 {
                x[v] += scale[v] * (jac[0][v] * y[0] + jac[1][v] * y[1]);
            }
        }
        None
    }
}

/// The pieces of intervals on which the curvature is to be monotone, and
/// whether it rises there: split at the turning points of the taut string's
/// `slopes`, each after the interval of the extreme `turn` within the
/// string's extreme run.
fn pieces(slopes: &[Real], turn: &[Real]) -> Vec<(std::ops::Range<usize>, bool)> {
    let m = slopes.len();
    let mut cuts = Vec::new();
    let mut first: Option<bool> = None;
    // The direction of the last change of slope, and where its run began.
    let (mut trend, mut run) = (0i8, 0);
    for k in 1..m {
        let d = slopes[k] - slopes[k - 1];
        if d.abs() <= 1e-12 * (1.0 + slopes[k].abs()) {
            continue;
        }
        let dir = if d > 0.0 { 1 } else { -1 };
        if trend != 0 && dir != trend {
            // The run `run .. k` is an extreme: a maximum after a rise.
            let key = |i: usize| if trend > 0 { turn[i] } else { -turn[i] };
            let at = (run..k).max_by(|&a, &b| key(a).total_cmp(&key(b))).unwrap_or(run);
            cuts.push(at + 1);
        }
        first.get_or_insert(dir > 0);
        (trend, run) = (dir, k);
    }
    let rising = first.unwrap_or(turn[m - 1] >= turn[0]);
    let bounds: Vec<usize> = std::iter::once(0).chain(cuts).chain(std::iter::once(m)).collect();
    bounds.windows(2).enumerate().map(|(i, w)| (w[0]..w[1], rising == (i % 2 == 0))).collect()
}

/// The closest monotone sequence to `values` (rising or falling) in least
/// squares weighted by `weights`, in place, by pooling adjacent violators.
/// Each pooled block keeps its weighted sum.
fn monotone(values: &mut [Real], weights: &[Real], rising: bool) {
    let sign = if rising { 1.0 } else { -1.0 };
    // Blocks of (weighted sum, weight, count), their means rising.
    let mut blocks: Vec<(Real, Real, usize)> = Vec::with_capacity(values.len());
    for (v, w) in values.iter().zip(weights) {
        let mut block = (sign * v * w, *w, 1);
        while let Some(&(sum, weight, count)) = blocks.last() {
            if sum / weight <= block.0 / block.1 {
                break;
            }
            block = (block.0 + sum, block.1 + weight, block.2 + count);
            blocks.pop();
        }
        blocks.push(block);
    }
    let mut k = 0;
    for (sum, weight, count) in blocks {
        values[k..k + count].fill(sign * sum / weight);
        k += count;
    }
}

/// The taut string from `(s₀, lo₀)` to `(sₙ, loₙ)` (`lo` and `hi` meet at both
/// ends) that passes within `[loₖ, hiₖ]` at every `sₖ`: the shortest such
/// polyline, its value at every `sₖ`, in linear time (the funnel: from the
/// last corner, the shortest paths to the newest ceiling and floor points,
/// convex under the ceiling and concave over the floor; where one would cross
/// the other, the string bends at the other's first point, which becomes the
/// corner).
fn taut_string(s: &[Real], lo: &[Real], hi: &[Real]) -> Vec<Real> {
    let n = s.len();
    let slope = |a: (Real, Real), b: (Real, Real)| (b.1 - a.1) / (b.0 - a.0);
    // The corners of the string so far, the last one its apex.
    let mut corners: Vec<(Real, Real)> = vec![(s[0], lo[0])];
    let mut upper: std::collections::VecDeque<(Real, Real)> = std::collections::VecDeque::new();
    let mut lower: std::collections::VecDeque<(Real, Real)> = std::collections::VecDeque::new();
    for k in 1..n {
        for (point, ceiling) in [((s[k], hi[k]), true), ((s[k], lo[k]), false)] {
            let (chain, other) = if ceiling { (&mut upper, &mut lower) } else { (&mut lower, &mut upper) };
            // Under a ceiling the path turns left (slopes rise), over a floor
            // right: drop the points the new one makes no longer touched.
            while let Some(&last) = chain.back() {
                let before = if chain.len() >= 2 { chain[chain.len() - 2] } else { corners[corners.len() - 1] };
                let (to_new, to_last) = (slope(before, point), slope(before, last));
                if (ceiling && to_new <= to_last) || (!ceiling && to_new >= to_last) {
                    chain.pop_back();
                } else {
                    break;
                }
            }
            chain.push_back(point);
            if chain.len() == 1 {
                // The new point seen straight from the apex: where it is past
                // the other side's first point, the string bends there.
                while let Some(&first) = other.front() {
                    let apex = corners[corners.len() - 1];
                    let (to_new, to_first) = (slope(apex, point), slope(apex, first));
                    if (ceiling && to_new < to_first) || (!ceiling && to_new > to_first) {
                        corners.push(first);
                        other.pop_front();
                    } else {
                        break;
                    }
                }
            }
        }
    }
    let rest = if upper.len() >= lower.len() { upper } else { lower };
    corners.extend(rest);
    // The string's value at every s, along its corners.
    let mut y = Vec::with_capacity(n);
    let mut c = 0;
    for &at in s {
        while c + 2 < corners.len() && corners[c + 1].0 <= at {
            c += 1;
        }
        let (a, b) = (corners[c], corners[(c + 1).min(corners.len() - 1)]);
        y.push(if b.0 > a.0 { a.1 + (b.1 - a.1) * (at - a.0) / (b.0 - a.0) } else { a.1 });
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::arc_pose;
    use proptest::prelude::*;

    /// The same string as [`taut_string`], by the plain quadratic scan: from
    /// each corner the string runs straight while some slope still passes
    /// every bound seen; where none does, it bends at the bound that last
    /// narrowed the slopes on the other side.
    fn taut_string_by_scanning(s: &[Real], lo: &[Real], hi: &[Real]) -> Vec<Real> {
        let n = s.len();
        let mut y = vec![lo[0]; n];
        let (mut a, mut ya) = (0, lo[0]);
        while a + 1 < n {
            let (mut least, mut at_least) = (Real::NEG_INFINITY, a + 1);
            let (mut most, mut at_most) = (Real::INFINITY, a + 1);
            let mut k = a + 1;
            let (b, yb) = loop {
                let ds = s[k] - s[a];
                let (low, high) = ((lo[k] - ya) / ds, (hi[k] - ya) / ds);
                if low > most {
                    break (at_most, hi[at_most]);
                }
                if high < least {
                    break (at_least, lo[at_least]);
                }
                if low > least {
                    (least, at_least) = (low, k);
                }
                if high < most {
                    (most, at_most) = (high, k);
                }
                if k + 1 == n {
                    break (k, lo[k]);
                }
                k += 1;
            };
            let slope = (yb - ya) / (s[b] - s[a]);
            for j in a + 1..=b {
                y[j] = ya + slope * (s[j] - s[a]);
            }
            (a, ya) = (b, yb);
        }
        y
    }

    /// Samples 0.1 m apart along the curvature `kappa(s)` (the vehicle's
    /// signed curvature) from a start pose, driven forwards or in reverse.
    fn along(kappa: impl Fn(Real) -> Real, length: Real, reverse: bool) -> Vec<Sample> {
        along_from(Pose2::new(3.0, -2.0, 0.7), kappa, length, reverse)
    }

    fn along_from(start: Pose2, kappa: impl Fn(Real) -> Real, length: Real, reverse: bool) -> Vec<Sample> {
        let steps = (length / 0.1).round() as usize;
        let mut pose = start;
        let mut out = Vec::with_capacity(steps + 1);
        for k in 0..=steps {
            let s = 0.1 * k as Real;
            let sample = Sample { pose, kappa: kappa(s + 0.05), interval: (s / 1.0) as usize };
            pose = arc_pose(pose, sample.kappa, if reverse { -0.1 } else { 0.1 });
            out.push(sample);
        }
        out
    }

    /// Turning points of the sequence beyond `dead_band`.
    fn turning_points(values: impl IntoIterator<Item = Real>, dead_band: Real) -> usize {
        let (mut extreme, mut trend, mut count) = (None::<Real>, 0.0, 0);
        for v in values {
            let e = *extreme.get_or_insert(v);
            let m = v - e;
            if trend == 0.0 {
                if m.abs() > dead_band {
                    (trend, extreme) = (m.signum(), Some(v));
                }
            } else if m * trend > 0.0 {
                extreme = Some(v);
            } else if m.abs() > dead_band {
                (trend, extreme, count) = (-trend, Some(v), count + 1);
            }
        }
        count
    }

    fn shape(samples: &[Sample], tube: Real, reverse: bool) -> Vec<Sample> {
        let s = arc_lengths(samples).unwrap();
        let total = s[s.len() - 1];
        let half: Vec<Real> = s.iter().map(|&at| tube * (at.min(total - at) / 2.0).clamp(0.0, 1.0)).collect();
        let frozen = vec![false; samples.len() - 1];
        let curvature = vec![0.2; samples.len() - 1];
        shaped(samples, &s, &half, &Bounds { frozen: &frozen, curvature: &curvature }, reverse, 0.05).unwrap()
    }

    /// The shaped output is a path of arcs: each sample's curvature takes it
    /// to the next; the ends are the input's exactly.
    fn assert_arcs(input: &[Sample], out: &[Sample], reverse: bool) {
        assert_eq!(out.len(), input.len());
        assert_eq!(out[0].pose, input[0].pose);
        assert_eq!(out[out.len() - 1].pose, input[input.len() - 1].pose);
        for w in out.windows(2) {
            let step = w[0].pose.distance_to(&w[1].pose);
            let next = arc_pose(w[0].pose, w[0].kappa, if reverse { -step } else { step });
            assert!(next.distance_to(&w[1].pose) < 1e-6, "{next:?} vs {:?}", w[1].pose);
            assert!(normalize_angle(next.theta() - w[1].pose.theta()).abs() < 1e-6);
        }
    }

    #[test]
    fn wobbles_are_shaped_out_and_the_ends_kept() {
        for reverse in [false, true] {
            // A clothoid-like rise with the ringing a spline gives it.
            let kappa = |s: Real| 0.01 * s + 0.02 * (2.0 * PI * s / 0.9).sin() * (-(s - 8.0).powi(2) / 8.0).exp();
            let input = along(kappa, 15.0, reverse);
            let out = shape(&input, 0.02, reverse);
            assert_arcs(&input, &out, reverse);
            let steer = |k: Real| (3.0 * k).atan();
            assert!(turning_points(input.iter().map(|a| steer(a.kappa)), 0.01) >= 4);
            assert_eq!(turning_points(out.iter().map(|a| steer(a.kappa)), 0.01), 0, "{reverse}");
            let worst = out.iter().zip(&input).map(|(a, b)| a.pose.distance_to(&b.pose)).fold(0.0, Real::max);
            assert!(worst < 0.01, "moved {worst} m");
        }
    }

    #[test]
    fn far_from_the_origin_it_shapes_as_well() {
        // UTM-sized coordinates: closing to a nanometre must not depend on
        // the map's origin.
        let kappa = |s: Real| 0.01 * s + 0.02 * (2.0 * PI * s / 0.9).sin() * (-(s - 8.0).powi(2) / 8.0).exp();
        let near = along(kappa, 15.0, false);
        let far = along_from(Pose2::new(512_345.6, 5_412_345.6, 0.7), kappa, 15.0, false);
        let (a, b) = (shape(&near, 0.02, false), shape(&far, 0.02, false));
        assert_arcs(&far, &b, false);
        for (p, q) in a.iter().zip(&b) {
            assert!((p.kappa - q.kappa).abs() < 1e-6, "{} vs {}", p.kappa, q.kappa);
        }
    }

    #[test]
    fn a_real_s_bend_keeps_its_turning_points() {
        // Left, then right, then straight: heading swings far beyond the tube.
        let kappa = |s: Real| 0.1 * (2.0 * PI * s / 20.0).sin() * Real::from(s < 20.0);
        let input = along(kappa, 25.0, false);
        let out = shape(&input, 0.02, false);
        assert_arcs(&input, &out, false);
        let turns = |v: &[Sample]| turning_points(v.iter().map(|a| a.kappa), 0.003);
        assert_eq!(turns(&out), turns(&input));
        assert_eq!(turns(&out), 2);
    }

    #[test]
    fn frozen_intervals_keep_their_curvature() {
        let kappa = |s: Real| 0.05 + 0.02 * (2.0 * PI * s / 0.9).sin();
        let input = along(kappa, 12.0, false);
        let s = arc_lengths(&input).unwrap();
        let half: Vec<Real> = s.iter().map(|&at| 0.02 * (at.min(12.0 - at) / 2.0).clamp(0.0, 1.0)).collect();
        let frozen: Vec<bool> = (0..input.len() - 1).map(|k| (40..60).contains(&k)).collect();
        let curvature = vec![0.2; input.len() - 1];
        let out = shaped(&input, &s, &half, &Bounds { frozen: &frozen, curvature: &curvature }, false, 0.05).unwrap();
        assert_arcs(&input, &out, false);
        for k in 40..60 {
            assert!((out[k].kappa - input[k].kappa).abs() < 1e-9, "{k}: {} vs {}", out[k].kappa, input[k].kappa);
        }
    }

    proptest! {
        #[test]
        fn pooling_is_monotone_and_keeps_the_sum(
            values in prop::collection::vec(-1.0..1.0_f64, 1..60),
            rising: bool,
            seed: u64,
        ) {
            let weights: Vec<Real> = (0..values.len()).map(|i| 0.5 + ((seed >> (i % 60)) & 1) as Real).collect();
            let mut out = values.clone();
            monotone(&mut out, &weights, rising);
            for w in out.windows(2) {
                let ordered = if rising { w[0] <= w[1] + 1e-12 } else { w[0] + 1e-12 >= w[1] };
                prop_assert!(ordered, "{:?}", w);
            }
            let sum = |v: &[Real]| v.iter().zip(&weights).map(|(a, w)| a * w).sum::<Real>();
            prop_assert!((sum(&out) - sum(&values)).abs() < 1e-9);
            // Already monotone: unchanged, to rounding.
            let again = out.clone();
            monotone(&mut out, &weights, rising);
            prop_assert!(out.iter().zip(&again).all(|(a, b)| (a - b).abs() < 1e-12), "{:?} vs {:?}", out, again);
        }

        #[test]
        fn the_funnel_and_the_scan_pull_the_same_string(
            values in prop::collection::vec(-1.0..1.0_f64, 2..80),
            width in 0.0..0.5_f64,
            seed: u64,
        ) {
            let n = values.len();
            let bit = |k: usize| (seed >> (k % 64)) & 1 == 1;
            // Uneven spacing, as a resampled curve's last step is; sometimes
            // even spacing with coarse values, so that ties and collinear
            // corners come up, and the tube closed at some points.
            let coarse = bit(63);
            let s: Vec<Real> = (0..n).map(|k| 0.1 * k as Real + if coarse || !bit(k) { 0.0 } else { 0.03 }).collect();
            let values: Vec<Real> = values.iter().map(|v| if coarse { (4.0 * v).round() / 4.0 } else { *v }).collect();
            let width = if coarse { (4.0 * width).round() / 4.0 } else { width };
            let half: Vec<Real> =
                (0..n).map(|k| if k == 0 || k + 1 == n || (coarse && bit(k + 7)) { 0.0 } else { width }).collect();
            let lo: Vec<Real> = values.iter().zip(&half).map(|(v, h)| v - h).collect();
            let hi: Vec<Real> = values.iter().zip(&half).map(|(v, h)| v + h).collect();
            let (a, b) = (taut_string(&s, &lo, &hi), taut_string_by_scanning(&s, &lo, &hi));
            for k in 0..n {
                prop_assert!((a[k] - b[k]).abs() < 1e-9, "{k}: {} vs {}", a[k], b[k]);
            }
        }

        #[test]
        fn the_string_stays_in_its_tube_and_is_no_longer_than_the_middle(
            values in prop::collection::vec(-1.0..1.0_f64, 2..60),
            width in 0.0..0.5_f64,
        ) {
            let n = values.len();
            let s: Vec<Real> = (0..n).map(|k| 0.1 * k as Real).collect();
            let half: Vec<Real> = (0..n).map(|k| if k == 0 || k + 1 == n { 0.0 } else { width }).collect();
            let lo: Vec<Real> = values.iter().zip(&half).map(|(v, h)| v - h).collect();
            let hi: Vec<Real> = values.iter().zip(&half).map(|(v, h)| v + h).collect();
            let y = taut_string(&s, &lo, &hi);
            for k in 0..n {
                prop_assert!(y[k] >= lo[k] - 1e-9 && y[k] <= hi[k] + 1e-9, "{k}: {} not in [{}, {}]", y[k], lo[k], hi[k]);
            }
            prop_assert_eq!(y[0], values[0]);
            prop_assert!((y[n - 1] - values[n - 1]).abs() < 1e-12);
            let length = |v: &[Real]| v.windows(2).map(|w| (w[1] - w[0]).hypot(0.1)).sum::<Real>();
            prop_assert!(length(&y) <= length(&values) + 1e-9);
        }
    }
}
