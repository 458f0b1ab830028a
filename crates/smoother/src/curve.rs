//! From optimised vertices back to poses: a C² cubic spline through the
//! vertices, clamped to the direction of travel wherever a vertex is pinned
//! to the input (the ends, cusps and any stretch pulled back by the safety
//! check), with the input's own poses between two neighbouring pinned
//! vertices; then resampled at a uniform spacing.
//!
//! The spline is parameterised by chord length, so its parameter is close to
//! arc length; pinned vertices split it into runs, each a clamped spline
//! (first derivatives solved from the usual tridiagonal system) whose first
//! and last pieces are quintic Hermite pieces, C² with the rest, that end on
//! the cubic's own curvature or on the curvature cap if that is less: the
//! objective does not see a clamped cubic's end curvature, which overshoots
//! where the input turns at full lock into a fixed pose. Heading is
//! the tangent's direction (turned by π in reverse), and curvature the
//! tangent's turn per metre, signed as the vehicle model's: positive when the
//! steering is to the left, in either direction of travel.

use crate::objective::P;
use kinopath_vehicle_model::{Point2, Pose2, Real, normalize_angle};

/// A pose along the curve with its curvature and the vertex interval it lies in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The rear-axle pose.
    pub pose: Pose2,
    /// Signed curvature of the vehicle's motion, 1/m.
    pub kappa: Real,
    /// Index `j` of the vertex interval `[j, j + 1]` the sample lies in.
    pub interval: usize,
}

/// One segment of the path, as the curve builder needs it.
pub struct SegmentCurve<'a> {
    /// The input poses of the segment, first to last.
    pub raw: &'a [Pose2],
    /// Signed curvature of the input between each raw pose and the next.
    pub raw_kappa: &'a [Real],
    /// Index into `raw` of each vertex.
    pub vertex_raw: &'a [usize],
    /// Whether the segment is driven in reverse.
    pub reverse: bool,
    /// The most curvature a spline run may have where it meets a pinned
    /// vertex or an end, 1/m.
    pub kappa_cap: Real,
}

impl SegmentCurve<'_> {
    /// Unit direction of travel at raw pose `k`.
    pub fn travel(&self, k: usize) -> P {
        let t = self.raw[k].theta();
        if self.reverse { [-t.cos(), -t.sin()] } else { [t.cos(), t.sin()] }
    }

    /// A pose from a position and a direction of travel.
    fn pose(&self, at: P, travel: P) -> Pose2 {
        let phi = travel[1].atan2(travel[0]);
        Pose2::new(at[0], at[1], if self.reverse { normalize_angle(phi + std::f64::consts::PI) } else { phi })
    }

    /// Dense samples of the curve through `vertices` (the segment's vertices,
    /// no ghosts) where `pinned[i]` says vertex `i` is at its input pose, at
    /// most `step_m` apart. `None` when a run has a zero-length chord.
    pub fn dense(&self, vertices: &[P], pinned: &[bool], step_m: Real) -> Option<Vec<Sample>> {
        let n = vertices.len() - 1;
        let mut out = Vec::new();
        let mut a = 0;
        let mut end_kappa = 0.0;
        while a < n {
            let b = (a + 1..=n).find(|&i| pinned[i]).unwrap_or(n);
            if b == a + 1 && pinned[a] {
                for k in self.vertex_raw[a]..self.vertex_raw[b] {
                    out.push(Sample { pose: self.raw[k], kappa: self.raw_kappa[k], interval: a });
                }
                end_kappa = self.raw_kappa[self.vertex_raw[b] - 1];
            } else {
                let from = out.len();
                end_kappa = self.spline_run(&vertices[a..=b], a, step_m, &mut out)?;
                // A run leaves a pinned vertex (the first always is) at its
                // input pose, up to the rounding of the heading taken back from
                // the tangent: there it is the input pose exactly.
                if pinned[a]
                    && let Some(start) = out.get_mut(from)
                {
                    start.pose = self.raw[self.vertex_raw[a]];
                }
            }
            a = b;
        }
        let last = self.vertex_raw[n];
        out.push(Sample { pose: self.raw[last], kappa: end_kappa, interval: n.max(1) - 1 });
        Some(out)
    }

    /// Samples of the clamped spline through `pts` (vertices `first ..`), the
    /// last point excluded; returns the curvature at that last point.
    fn spline_run(&self, pts: &[P], first: usize, step_m: Real, out: &mut Vec<Sample>) -> Option<Real> {
        let k = pts.len() - 1;
        let h: Vec<Real> = pts.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).collect();
        if h.iter().any(|&l| l.is_nan() || l <= 1e-9) {
            return None;
        }
        let t0 = self.travel(self.vertex_raw[first]);
        let t1 = self.travel(self.vertex_raw[first + k]);
        let m = clamped_derivatives(pts, &h, t0, t1);
        // A clamped cubic leaves the curvature at its ends to the rest of the
        // run, which the objective does not see: where the input turns at
        // full lock into a fixed pose it comes out tighter than the vehicle
        // can turn. So the run's end pieces are quintics that keep the
        // cubic's end curvature up to `kappa_cap` and no more (the cubic
        // itself where it is within it): the second derivative's part
        // across the unit tangent is the curvature.
        let capped = |t: P, a: P| {
            let across = t[0] * a[1] - t[1] * a[0];
            let along = t[0] * a[0] + t[1] * a[1];
            let across = across.clamp(-self.kappa_cap, self.kappa_cap);
            [along * t[0] - across * t[1], along * t[1] + across * t[0]]
        };
        let cubic = |i: usize, s: Real| hermite(pts[i], pts[i + 1], m[i], m[i + 1], h[i], s);
        let a_start = capped(t0, cubic(0, 0.0).2);
        let a_end = capped(t1, cubic(k - 1, 1.0).2);
        // The cubic's own second derivative at the inner knot of each end
        // piece (the same from either side: the spline is C²).
        let after_first = if k > 1 { cubic(1, 0.0).2 } else { a_end };
        let before_last = if k > 1 { cubic(k - 1, 0.0).2 } else { a_start };
        let signed = |d1: P, d2: P| {
            let speed = d1[0].hypot(d1[1]);
            let curvature = (d1[0] * d2[1] - d1[1] * d2[0]) / (speed * speed * speed);
            (speed > 0.0 && curvature.is_finite()).then_some(if self.reverse { -curvature } else { curvature })
        };
        let piece = |i: usize, s: Real| {
            if i == 0 || i + 1 == k {
                let a0 = if i == 0 { a_start } else { before_last };
                let a1 = if i + 1 == k { a_end } else { after_first };
                quintic(pts[i], pts[i + 1], m[i], m[i + 1], a0, a1, h[i], s)
            } else {
                cubic(i, s)
            }
        };
        let sampled = in_halves(k, |range| {
            let mut out = Vec::new();
            for i in range {
                let pieces = (h[i] / step_m).ceil().max(2.0) as usize;
                for j in 0..pieces {
                    let s = j as Real / pieces as Real;
                    let (at, d1, d2) = piece(i, s);
                    out.push(Sample { pose: self.pose(at, d1), kappa: signed(d1, d2)?, interval: first + i });
                }
            }
            Some(out)
        })?;
        out.extend(sampled);
        let (_, d1, d2) = piece(k - 1, 1.0);
        signed(d1, d2)
    }
}

/// First derivatives (per unit chord length) at the knots of the C² cubic
/// spline through `pts` with chord lengths `h`, clamped to `t0` and `t1` at
/// the ends: `hᵢ mᵢ₋₁ + 2(hᵢ₋₁ + hᵢ) mᵢ + hᵢ₋₁ mᵢ₊₁ = 3(hᵢ Δᵢ₋₁ + hᵢ₋₁ Δᵢ)` with
/// `Δᵢ` the chord slopes, by the Thomas algorithm.
fn clamped_derivatives(pts: &[P], h: &[Real], t0: P, t1: P) -> Vec<P> {
    let k = pts.len() - 1;
    let mut m = vec![[0.0; 2]; k + 1];
    m[0] = t0;
    m[k] = t1;
    if k < 2 {
        return m;
    }
    let slope = |i: usize| [(pts[i + 1][0] - pts[i][0]) / h[i], (pts[i + 1][1] - pts[i][1]) / h[i]];
    // Unknowns m₁ … m_{k−1}; a tridiagonal system (sub, diag, sup, rhs).
    let count = k - 1;
    let mut diag = vec![0.0; count];
    let mut sup = vec![0.0; count];
    let mut sub = vec![0.0; count];
    let mut rhs = vec![[0.0; 2]; count];
    for r in 0..count {
        let i = r + 1;
        let (hp, hn) = (h[i - 1], h[i]);
        let (dp, dn) = (slope(i - 1), slope(i));
        sub[r] = hn;
        diag[r] = 2.0 * (hp + hn);
        sup[r] = hp;
        rhs[r] = [3.0 * (hn * dp[0] + hp * dn[0]), 3.0 * (hn * dp[1] + hp * dn[1])];
    }
    for c in 0..2 {
        rhs[0][c] -= sub[0] * t0[c];
        rhs[count - 1][c] -= sup[count - 1] * t1[c];
    }
    for r in 1..count {
        let w = sub[r] / diag[r - 1];
        diag[r] -= w * sup[r - 1];
        for c in 0..2 {
            rhs[r][c] -= w * rhs[r - 1][c];
        }
    }
    for r in (0..count).rev() {
        for c in 0..2 {
            let next = if r + 1 < count { sup[r] * m[r + 2][c] } else { 0.0 };
            m[r + 1][c] = (rhs[r][c] - next) / diag[r];
        }
    }
    m
}

/// Position, first and second derivative (per unit chord length) of the
/// cubic Hermite piece from `p0` to `p1` with derivatives `m0`, `m1`, over a
/// chord of `h`, at `s ∈ [0, 1]`.
fn hermite(p0: P, p1: P, m0: P, m1: P, h: Real, s: Real) -> (P, P, P) {
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
    let (d00, d10, d01, d11) = (6.0 * s2 - 6.0 * s, 3.0 * s2 - 4.0 * s + 1.0, -6.0 * s2 + 6.0 * s, 3.0 * s2 - 2.0 * s);
    let (e00, e10, e01, e11) = (12.0 * s - 6.0, 6.0 * s - 4.0, -12.0 * s + 6.0, 6.0 * s - 2.0);
    let mut out = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for c in 0..2 {
        out.0[c] = h00 * p0[c] + h10 * h * m0[c] + h01 * p1[c] + h11 * h * m1[c];
        out.1[c] = (d00 * p0[c] + d01 * p1[c]) / h + d10 * m0[c] + d11 * m1[c];
        out.2[c] = ((e00 * p0[c] + e01 * p1[c]) / h + e10 * m0[c] + e11 * m1[c]) / h;
    }
    out
}

/// Position, first and second derivative (per unit chord length) of the
/// quintic Hermite piece from `p0` to `p1` with first derivatives `m0`, `m1`
/// and second derivatives `a0`, `a1` (per unit chord length), over a chord
/// of `h`, at `s ∈ [0, 1]`.
#[allow(clippy::too_many_arguments)]
fn quintic(p0: P, p1: P, m0: P, m1: P, a0: P, a1: P, h: Real, s: Real) -> (P, P, P) {
    let (s2, s3, s4, s5) = (s * s, s * s * s, s * s * s * s, s * s * s * s * s);
    // Basis of p0, h·m0, h²·a0, h²·a1, h·m1, p1, and its first and second
    // derivatives in s.
    let b = [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
        0.5 * s3 - s4 + 0.5 * s5,
        -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
        10.0 * s3 - 15.0 * s4 + 6.0 * s5,
    ];
    let d = [
        -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
        1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
        s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4,
        1.5 * s2 - 4.0 * s3 + 2.5 * s4,
        -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
        30.0 * s2 - 60.0 * s3 + 30.0 * s4,
    ];
    let e = [
        -60.0 * s + 180.0 * s2 - 120.0 * s3,
        -36.0 * s + 96.0 * s2 - 60.0 * s3,
        1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3,
        3.0 * s - 12.0 * s2 + 10.0 * s3,
        -24.0 * s + 84.0 * s2 - 60.0 * s3,
        60.0 * s - 180.0 * s2 + 120.0 * s3,
    ];
    let mut out = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for c in 0..2 {
        let v = [p0[c], h * m0[c], h * h * a0[c], h * h * a1[c], h * m1[c], p1[c]];
        let dot = |w: &[Real; 6]| w.iter().zip(&v).map(|(a, b)| a * b).sum::<Real>();
        out.0[c] = dot(&b);
        out.1[c] = dot(&d) / h;
        out.2[c] = dot(&e) / (h * h);
    }
    out
}

/// The circular arc from `a` to `b` that turns by their heading change:
/// its length, and the pose at fraction `f` of it. Consecutive poses of a
/// path of arcs lie on such an arc exactly, so samples between them stay on
/// the path; interpolating along the chord instead would cut the corners and
/// alias the spacing into the curvature (the turn per metre then wobbles a
/// few per cent wherever the input's pose spacing beats against the output's).
pub(crate) struct Arc {
    /// The start point.
    a: Point2,
    /// The chord's direction less half the turn: the direction of travel at `a`.
    start_travel: Real,
    /// The start heading.
    theta: Real,
    /// The turn from `a` to `b`, rad.
    pub(crate) turn: Real,
    /// Chord length, m.
    pub(crate) chord: Real,
}

impl Arc {
    pub(crate) fn new(a: &Pose2, b: &Pose2) -> Self {
        let turn = normalize_angle(b.theta() - a.theta());
        let (dx, dy) = (b.x() - a.x(), b.y() - a.y());
        Self { a: a.position(), start_travel: dy.atan2(dx) - 0.5 * turn, theta: a.theta(), turn, chord: dx.hypot(dy) }
    }

    /// sin(f·x)/sin(x), → f as x → 0.
    fn ratio(f: Real, x: Real) -> Real {
        if x.abs() < 1e-6 { f * (1.0 - (f * f - 1.0) * x * x / 6.0) } else { (f * x).sin() / x.sin() }
    }

    /// Arc length, m.
    pub(crate) fn length_m(&self) -> Real {
        let half = 0.5 * self.turn;
        if half.abs() < 1e-6 { self.chord * (1.0 + half * half / 6.0) } else { self.chord * half / half.sin() }
    }

    /// The pose at fraction `f` of the arc.
    fn at(&self, f: Real) -> Pose2 {
        let half = 0.5 * self.turn;
        let reach = self.chord * Self::ratio(f, half);
        let direction = self.start_travel + f * half;
        Pose2::new(self.a.x + reach * direction.cos(), self.a.y + reach * direction.sin(), self.theta + f * self.turn)
    }
}

/// Resamples dense samples at a uniform spacing of at most `spacing_m` by
/// arc length, along the circular arc between each two samples ([`Arc`]):
/// curvature linearly. The first and last samples are kept exactly.
pub fn resample(dense: &[Sample], spacing_m: Real) -> Vec<Sample> {
    let Some(last) = dense.last() else { return Vec::new() };
    let arcs: Vec<(Arc, Real)> = in_halves(dense.len() - 1, |range| {
        let arcs = range.map(|i| Arc::new(&dense[i].pose, &dense[i + 1].pose)).map(|a| {
            let length = a.length_m();
            (a, length)
        });
        Some(arcs.collect())
    })
    .unwrap_or_default();
    let mut s = Vec::with_capacity(dense.len());
    s.push(0.0);
    for (_, length) in &arcs {
        s.push(s.last().copied().unwrap_or(0.0) + length);
    }
    let total = s[s.len() - 1];
    if total.is_nan() || total <= 0.0 {
        return vec![*last];
    }
    let count = (total / spacing_m - 1e-9).ceil().max(1.0) as usize;
    let mut out = in_halves(count, |range| {
        let at = |q: usize| total * q as Real / count as Real;
        // The arc each output pose lies on: the last starting at or before
        // it (arc lengths never fall), the last arc at the most.
        let mut j = s[1..].partition_point(|&x| x <= at(range.start)).min(s.len() - 2);
        let mut out = Vec::with_capacity(range.len() + 1);
        for q in range {
            let at = at(q);
            while j + 2 < s.len() && s[j + 1] <= at {
                j += 1;
            }
            let (a, b) = (&dense[j], &dense[j + 1]);
            let span = s[j + 1] - s[j];
            let f = if span > 0.0 { ((at - s[j]) / span).clamp(0.0, 1.0) } else { 0.0 };
            out.push(Sample { pose: arcs[j].0.at(f), kappa: a.kappa + f * (b.kappa - a.kappa), interval: a.interval });
        }
        Some(out)
    })
    .unwrap_or_default();
    out[0] = dense[0];
    out.push(*last);
    out
}

/// Items of a curve's work from which it is done in two halves side by
/// side on the pool's threads.
const SPLIT_ITEMS: usize = 256;

/// `work` over `0..n`, in order: in two halves side by side on the pool's
/// threads when `n` is at least [`SPLIT_ITEMS`]. `None` if either half is.
fn in_halves<T: Send>(n: usize, work: impl Fn(std::ops::Range<usize>) -> Option<Vec<T>> + Sync) -> Option<Vec<T>> {
    if n < SPLIT_ITEMS {
        return work(0..n);
    }
    let (first, second) = rayon::join(|| work(0..n / 2), || work(n / 2..n));
    let mut first = first?;
    first.extend(second?);
    Some(first)
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::arc_pose;

    /// Input poses `step` apart along an arc of curvature `kappa` from
    /// `start`, `count` steps, with their curvatures.
    fn arc_input(start: Pose2, kappa: Real, step: Real, count: u32) -> (Vec<Pose2>, Vec<Real>) {
        let raw: Vec<Pose2> = (0..=count).map(|i| arc_pose(start, kappa, step * Real::from(i))).collect();
        let raw_kappa = vec![kappa; raw.len()];
        (raw, raw_kappa)
    }

    /// The vertices at raw poses `vertex_raw`.
    fn vertices_at(raw: &[Pose2], vertex_raw: &[usize]) -> Vec<P> {
        vertex_raw.iter().map(|&k| [raw[k].x(), raw[k].y()]).collect()
    }

    /// `n` vertices, the first and last pinned.
    fn ends_pinned(n: usize) -> Vec<bool> {
        (0..n).map(|i| i == 0 || i + 1 == n).collect()
    }

    #[test]
    fn a_clamped_spline_through_arc_vertices_has_the_arc_curvature() {
        let kappa = 0.2;
        let (raw, raw_kappa) = arc_input(Pose2::new(1.0, 2.0, 0.3), kappa, 0.1, 40);
        let vertex_raw: Vec<usize> = (0..=8).map(|i| i * 5).collect();
        let curve =
            SegmentCurve { raw: &raw, raw_kappa: &raw_kappa, vertex_raw: &vertex_raw, reverse: false, kappa_cap: 1.0 };
        let vertices = vertices_at(&raw, &vertex_raw);
        let pinned = ends_pinned(vertices.len());
        let dense = curve.dense(&vertices, &pinned, 0.02).unwrap();
        for s in &dense {
            assert!((s.kappa - kappa).abs() < 2e-3, "kappa {}", s.kappa);
        }
        let out = resample(&dense, 0.1);
        assert_eq!(out.len(), 41);
        assert_eq!(out[40].pose, raw[40]);
        for (o, r) in out.iter().zip(&raw) {
            assert!(o.pose.distance_to(r) < 1e-4 && o.pose.heading_error_to(r).abs() < 1e-3);
        }
    }

    #[test]
    fn a_long_spline_is_sampled_in_order() {
        // Enough vertex intervals to be sampled in two halves ([`SPLIT_ITEMS`]).
        let kappa = 0.05;
        let (raw, raw_kappa) = arc_input(Pose2::new(-4.0, 7.0, -0.4), kappa, 0.1, 3000);
        let vertex_raw: Vec<usize> = (0..=600).map(|i| i * 5).collect();
        let curve =
            SegmentCurve { raw: &raw, raw_kappa: &raw_kappa, vertex_raw: &vertex_raw, reverse: false, kappa_cap: 1.0 };
        let vertices = vertices_at(&raw, &vertex_raw);
        let pinned = ends_pinned(vertices.len());
        let dense = curve.dense(&vertices, &pinned, 0.05).unwrap();
        assert_eq!(dense.len(), 600 * 10 + 1);
        for w in dense.windows(2) {
            assert!(w[0].interval <= w[1].interval && w[1].interval <= w[0].interval + 1);
            assert!((w[0].pose.distance_to(&w[1].pose) - 0.05).abs() < 1e-4);
        }
        assert!(dense.iter().all(|s| (s.kappa - kappa).abs() < 1e-3));
    }

    #[test]
    fn the_quintic_meets_its_end_data_and_keeps_a_cubic() {
        let (p0, p1, m0, m1, h) = ([1.0, 2.0], [2.1, 2.6], [0.8, 0.6], [0.6, -0.8], 1.3);
        let (a0, a1) = ([0.3, -0.2], [-0.5, 0.7]);
        let close = |a: P, b: P| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
        let start = quintic(p0, p1, m0, m1, a0, a1, h, 0.0);
        let end = quintic(p0, p1, m0, m1, a0, a1, h, 1.0);
        assert!(close(start.0, p0) && close(start.1, m0) && close(start.2, a0));
        assert!(close(end.0, p1) && close(end.1, m1) && close(end.2, a1));
        // Given a cubic's own second derivatives at its ends, it is that cubic.
        let (c0, c1) = (hermite(p0, p1, m0, m1, h, 0.0).2, hermite(p0, p1, m0, m1, h, 1.0).2);
        for s in [0.1, 0.37, 0.5, 0.9] {
            let (q, c) = (quintic(p0, p1, m0, m1, c0, c1, h, s), hermite(p0, p1, m0, m1, h, s));
            assert!(close(q.0, c.0) && close(q.1, c.1) && close(q.2, c.2), "at {s}");
        }
    }

    #[test]
    fn a_run_meets_a_fixed_end_no_tighter_than_the_cap() {
        // A full-lock arc into the goal, the vertex before it pulled off the
        // arc towards the inside: the clamped cubic would end tighter than
        // the arc; the run's last piece ends at the cap, and so does the
        // first piece leaving the start.
        let kappa = 0.187;
        let (raw, raw_kappa) = arc_input(Pose2::new(0.0, 0.0, 0.0), kappa, 0.1, 30);
        let vertex_raw = [0, 10, 20, 30];
        let cap = 0.9 * kappa;
        let curve =
            SegmentCurve { raw: &raw, raw_kappa: &raw_kappa, vertex_raw: &vertex_raw, reverse: false, kappa_cap: cap };
        let mut vertices = vertices_at(&raw, &vertex_raw);
        let inward = raw[20].transform_point(Point2::new(0.0, 0.15));
        vertices[2] = [inward.x, inward.y];
        let free = [true, false, false, true];
        let uncapped = SegmentCurve { kappa_cap: Real::INFINITY, ..curve };
        let tight = uncapped.dense(&vertices, &free, 0.02).unwrap();
        assert!(tight.last().unwrap().kappa > cap, "the cubic alone ends at {}", tight.last().unwrap().kappa);
        let dense = curve.dense(&vertices, &free, 0.02).unwrap();
        let (first, last) = (dense[0].kappa, dense[dense.len() - 1].kappa);
        assert!(first.abs() <= cap + 1e-9 && last.abs() <= cap + 1e-9, "{first} and {last} against {cap}");
        assert!((last - cap).abs() < 1e-9);
    }

    #[test]
    fn resampling_a_path_of_arcs_stays_on_its_arcs() {
        // Poses 0.0954 m apart on a circle, forwards and in reverse,
        // resampled 0.1 m apart: every sample on the circle, and the turn
        // per metre between samples the circle's own, not a beat of the two
        // spacings (interpolating along chords wobbles it by about 4 %).
        for (kappa, step) in [(0.187, 0.0954), (-0.084, -0.0954)] {
            let start = Pose2::new(3.0, -1.0, 0.7);
            // Long enough to be resampled in two halves ([`SPLIT_ITEMS`]).
            let dense: Vec<Sample> = (0..=600)
                .map(|i| Sample { pose: arc_pose(start, kappa, step * Real::from(i)), kappa, interval: 0 })
                .collect();
            let centre = start.transform_point(Point2::new(0.0, 1.0 / kappa));
            let out = resample(&dense, 0.1);
            for o in &out {
                assert!(((o.pose.position() - centre).norm() - 1.0 / kappa.abs()).abs() < 1e-9);
            }
            let spacing = out[0].pose.distance_to(&out[1].pose);
            assert!(out.len() > 2 * SPLIT_ITEMS && spacing <= 0.1);
            for w in out.windows(2) {
                assert!((w[0].pose.distance_to(&w[1].pose) - spacing).abs() < 1e-9);
                let turn = normalize_angle(w[1].pose.theta() - w[0].pose.theta());
                let sign = step.signum();
                let length = 0.5 * turn.abs() / (0.5 * turn).sin().abs() * w[0].pose.distance_to(&w[1].pose);
                assert!((sign * turn / length - kappa).abs() < 1e-9, "{} against {kappa}", sign * turn / length);
            }
        }
    }

    #[test]
    fn pinned_neighbours_give_back_the_input_in_reverse() {
        let kappa = -0.15;
        let (raw, raw_kappa) = arc_input(Pose2::new(0.0, 0.0, 1.0), kappa, -0.1, 20);
        let vertex_raw = [0, 10, 20];
        let curve =
            SegmentCurve { raw: &raw, raw_kappa: &raw_kappa, vertex_raw: &vertex_raw, reverse: true, kappa_cap: 1.0 };
        let vertices = vertices_at(&raw, &vertex_raw);
        let dense = curve.dense(&vertices, &[true, true, true], 0.02).unwrap();
        assert_eq!(dense.len(), raw.len());
        assert!(dense.iter().zip(&raw).all(|(d, r)| d.pose == *r));
        // The spline (middle vertex free) also bends the vehicle's way.
        let dense = curve.dense(&vertices, &[true, false, true], 0.02).unwrap();
        assert!(
            dense.iter().all(|s| (s.kappa - kappa).abs() < 5e-3),
            "{:?}",
            dense.iter().map(|s| s.kappa).collect::<Vec<_>>()
        );
    }
}
