//! The four-term objective of one path segment, its gradient and its
//! Gauss–Newton normal equations.
//!
//! A segment's vertices are `P₀ … Pₙ`; `P₀` and `Pₙ` are fixed (the start, the
//! goal or a cusp), and two fixed *ghost* points extend it, `P₋₁ = P₀ − h₀·t₀`
//! and `Pₙ₊₁ = Pₙ + hₙ·tₙ` with `t` the direction of travel at the ends, so the
//! smoothness and curvature terms at the ends pull the first and last chords
//! onto the fixed headings. The objective is equation (4) with every sum
//! multiplied by the vertex spacing `h`, so that it approximates integrals
//! along the path and its weights do not depend on the spacing:
//!
//! ```text
//! J = w_ρ·h·Σ ρ_V(Pᵢ) + w_o·h·Σ Σₖ (d_max − d_O(Pᵢ + aₖ·ĥᵢ))₊² + w_κ·h·Σ (κᵢ − κ_t)₊² + w_s·h·Σ |Pᵢ₊₁ − 2Pᵢ + Pᵢ₋₁|² / h⁴
//! ```
//!
//! with `κᵢ = Δφᵢ / ½(|ΔXᵢ| + |ΔXᵢ₊₁|)` the turn at a vertex over its mean
//! adjoining chord (the paper divides by one chord; the mean is symmetric). The
//! last three terms are sums of squared residuals; the first, linear in `ρ_V`, is
//! not: its exact gradient is used, and for Levenberg–Marquardt the
//! Gauss–Newton curvature of `w_ρ·h·(ρ_V + ε)` written as a square.
//!
//! The obstacle term is the paper's, taken at points along the body's axis
//! (`aₖ` along the heading `ĥᵢ` from the rear axle) rather than at the rear
//! axle alone: a bus is 7 m long, and a path centred at its rear axle can
//! still put its front into a kerb.

use crate::banded::Band;
use kinopath_vehicle_model::Point2;
use kinopath_voronoi_field::VoronoiField;
use std::ops::Range;

/// The floor under `ρ_V` in the Voronoi term's Gauss–Newton curvature.
const RHO_EPSILON: f64 = 1e-3;

/// A point as plain coordinates.
pub type P = [f64; 2];

/// The weights and bounds of the objective of one segment.
#[derive(Clone, Copy, Debug)]
pub struct Terms {
    /// `w_ρ·h`.
    pub voronoi: f64,
    /// `√(w_o·h)`.
    pub obstacle: f64,
    /// `√(w_κ·h)`.
    pub curvature: f64,
    /// `√(w_s·h) / h²`.
    pub smoothness: f64,
    /// `d_max`, m.
    pub obstacle_distance_m: f64,
    /// `κ_t`, the curvature above which the curvature term acts, 1/m.
    pub kappa_target: f64,
}

impl Terms {
    /// The terms for weights `w_*` at vertex spacing `h`.
    pub fn new(w: [f64; 4], h: f64, obstacle_distance_m: f64, kappa_target: f64) -> Self {
        let [wv, wo, wk, ws] = w;
        Self {
            voronoi: wv * h,
            obstacle: (wo * h).sqrt(),
            curvature: (wk * h).sqrt(),
            smoothness: (ws * h).sqrt() / (h * h),
            obstacle_distance_m,
            kappa_target,
        }
    }
}

/// The vehicle's body as the obstacle term sees it: points along its axis,
/// `offsets_m` along its heading from the rear axle, and the direction of travel.
#[derive(Clone, Copy, Debug)]
pub struct Body<'a> {
    /// Points ahead of the rear axle along the heading, m (negative behind).
    pub offsets_m: &'a [f64],
    /// The segment is driven in reverse (the heading is against the travel).
    pub reverse: bool,
}

/// The objective of one segment over its field. `pts` always holds the ghost,
/// the vertices and the ghost: index `p` is vertex `p − 1`, and the unknowns
/// are the inner vertices `p = 2 ..= len − 3`, two each, `x` then `y`. An
/// inner vertex may be *pinned* (held at its input pose by the safety check):
/// its unknowns then never move, and two more residuals hold its neighbours
/// on its heading's line, as the ghosts do at the ends.
#[derive(Clone, Copy, Debug)]
pub struct Objective<'a> {
    /// The field queried for `ρ_V` and `d_O`.
    pub field: &'a VoronoiField,
    /// Weights and bounds.
    pub terms: Terms,
    /// Per point of `pts`: whether it is held fixed (ghosts and ends always).
    pub pinned: &'a [bool],
    /// Per point of `pts`: the unit direction of travel, used where pinned.
    pub tangents: &'a [P],
    /// Where the obstacle term looks.
    pub body: Body<'a>,
}

/// Segments of at least this many points (ghosts included) evaluate their
/// normal equations in two halves at once ([`Objective::normal_equations`]):
/// a hundred-odd vertices take about as long as handing half of them to
/// another thread.
pub const SPLIT_POINTS: usize = 128;

/// Where the second half of a split evaluation goes before it is added in.
#[derive(Clone, Debug)]
pub struct Half {
    gradient: Vec<f64>,
    hessian: Band,
}

impl Half {
    /// Room for `m` unknowns.
    pub fn new(m: usize) -> Self {
        Self { gradient: vec![0.0; m], hessian: Band::new(m) }
    }
}

/// Where the evaluation puts its derivatives.
struct Sink<'s> {
    gradient: Option<&'s mut [f64]>,
    hessian: Option<&'s mut Band>,
    /// The residuals whose Gauss–Newton terms go into `hessian`.
    part: Part,
}

/// A share of the residuals. The smoothness residuals and the pinned
/// vertices' tangent lines are linear in the points, so their Gauss–Newton
/// terms are the same at every point: a minimiser adds them once
/// ([`Objective::linear_hessian`]) and then only the others.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    /// Every residual.
    All,
    /// The linear residuals alone (and `J` is not wanted).
    Linear,
    /// The residuals that are not linear.
    Nonlinear,
}

/// The unknown index of coordinate `c` of inner point `p`.
fn unknown(p: usize, c: usize, len: usize) -> Option<usize> {
    (2..=len.saturating_sub(3)).contains(&p).then(|| 2 * (p - 2) + c)
}

/// The number of unknowns of a segment whose `pts` (ghosts included) has `len` points.
pub fn unknowns(len: usize) -> usize {
    2 * len.saturating_sub(4)
}

impl Sink<'_> {
    /// Whether any derivative is wanted (else only `J` is).
    fn wants_derivatives(&self) -> bool {
        self.gradient.is_some() || self.hessian.is_some()
    }

    /// Adds a squared residual `r²` whose derivatives are `jac` (unknown
    /// index, ∂r/∂z; fixed points already left out), of the `part` given.
    fn residual(&mut self, r: f64, jac: &[(usize, f64)], part: Part) {
        if let Some(g) = self.gradient.as_deref_mut() {
            for &(i, d) in jac {
                g[i] += 2.0 * r * d;
            }
        }
        if self.part != Part::All && self.part != part {
            return;
        }
        if let Some(h) = self.hessian.as_deref_mut() {
            for &(i, di) in jac {
                for &(j, dj) in jac {
                    if i >= j {
                        h.add(i, j, 2.0 * di * dj);
                    }
                }
            }
        }
    }
}

impl Objective<'_> {
    /// `J` at `pts`.
    pub fn value(&self, pts: &[P]) -> f64 {
        self.evaluate(pts, Sink { gradient: None, hessian: None, part: Part::All })
    }

    /// `J` at `pts`, with its gradient written to `gradient`.
    pub fn value_and_gradient(&self, pts: &[P], gradient: &mut [f64]) -> f64 {
        gradient.fill(0.0);
        self.evaluate(pts, Sink { gradient: Some(gradient), hessian: None, part: Part::All })
    }

    /// The share of the Gauss–Newton matrix that does not depend on the
    /// points (those of the residuals linear in them, [`Part::Linear`]), with
    /// a pinned vertex's rows the identity, for [`Self::normal_equations`]:
    /// the same for every `pts` of this length while the pinned vertices stay.
    pub fn linear_hessian(&self, pts: &[P], hessian: &mut Band) {
        hessian.clear();
        self.evaluate(pts, Sink { gradient: None, hessian: Some(&mut *hessian), part: Part::Linear });
        for p in 2..pts.len().saturating_sub(2) {
            if self.pinned[p] {
                hessian.add_diagonal(2 * (p - 2), 1.0);
                hessian.add_diagonal(2 * (p - 2) + 1, 1.0);
            }
        }
    }

    /// `J`, its gradient and the Gauss–Newton matrix `2·JᵣᵀJᵣ` of its
    /// squared residuals, `linear` ([`Self::linear_hessian`]) plus the rest;
    /// a pinned vertex's rows are the identity, with a zero gradient, so its
    /// step is zero.
    /// A segment of at least [`SPLIT_POINTS`] points is evaluated in two
    /// halves side by side on the pool's threads, the second into `half`,
    /// which is then added in.
    pub fn normal_equations(
        &self,
        pts: &[P],
        linear: &Band,
        gradient: &mut [f64],
        hessian: &mut Band,
        half: &mut Half,
    ) -> f64 {
        gradient.fill(0.0);
        hessian.copy_from(linear);
        let part = Part::Nonlinear;
        let len = pts.len();
        if len < SPLIT_POINTS {
            return self.evaluate_over(pts, 0..len, Sink { gradient: Some(gradient), hessian: Some(hessian), part });
        }
        half.gradient.fill(0.0);
        half.hessian.clear();
        let (first, second) = rayon::join(
            || {
                self.evaluate_over(
                    pts,
                    0..len / 2,
                    Sink { gradient: Some(&mut *gradient), hessian: Some(&mut *hessian), part },
                )
            },
            || {
                let sink = Sink { gradient: Some(&mut half.gradient), hessian: Some(&mut half.hessian), part };
                self.evaluate_over(pts, len / 2..len, sink)
            },
        );
        for (g, h) in gradient.iter_mut().zip(&half.gradient) {
            *g += h;
        }
        hessian.add_from(&half.hessian);
        first + second
    }

    /// The unknown index of coordinate `c` of point `p`, if it may move.
    fn free(&self, p: usize, c: usize, len: usize) -> Option<usize> {
        if self.pinned[p] { None } else { unknown(p, c, len) }
    }

    /// The obstacle term of vertex `p`: `w_o·h·(d_max − d_O(c))₊²` at each
    /// body point `c = Pₚ + a·ĥ`, with the heading `ĥ = ±u`, `u` the
    /// unit chord `Pₚ₊₁ − Pₚ₋₁` (so the centres move with the neighbours too).
    fn body_term(&self, pts: &[P], p: usize, jac: &mut Vec<(usize, f64)>, sink: &mut Sink<'_>) -> f64 {
        let t = &self.terms;
        let len = pts.len();
        let v = [pts[p + 1][0] - pts[p - 1][0], pts[p + 1][1] - pts[p - 1][1]];
        let lv = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if lv <= 0.0 {
            return 0.0;
        }
        let u = [v[0] / lv, v[1] / lv];
        let heading = if self.body.reverse { -1.0 } else { 1.0 };
        let at = |a: f64| Point2::new(pts[p][0] + heading * a * u[0], pts[p][1] + heading * a * u[1]);
        let mut total = 0.0;
        // Where the map shows a point at least `d_max` away, its term is 0
        // and it is not interpolated. A cell's value is the distance from its
        // centre, within half a diagonal of any point of the cell; the
        // interpolated value is within another half diagonal of the true
        // distance, which changes by at most a metre per metre. So the
        // points in threes: the middle one's cell vouches for all three
        // (when they are on the grid, off which the map drops to 0), and
        // each point's own cell for itself.
        let spec = self.field.spec();
        let slack = std::f64::consts::SQRT_2 * spec.resolution_m();
        let far = |point: Point2, reach: f64| {
            spec.cell_of(point)
                .is_some_and(|c| self.field.obstacle_distance_at(c) >= t.obstacle_distance_m + reach + slack)
        };
        for group in self.body.offsets_m.chunks(3) {
            let m = group.len() / 2;
            let reach = group.iter().map(|a| (a - group[m]).abs()).fold(0.0, f64::max);
            let on_grid = spec.cell_of(at(group[0])).is_some() && spec.cell_of(at(group[group.len() - 1])).is_some();
            if on_grid && far(at(group[m]), reach) {
                continue;
            }
            for &a in group {
                let point = at(a);
                if !far(point, 0.0) {
                    let d = self.field.obstacle_distance_at_point(point);
                    total += self.body_residual(d, heading * a, u, lv, p, len, jac, sink);
                }
            }
        }
        total
    }

    /// One point's obstacle residual, `along` ahead of `Pₚ` on the unit chord
    /// `u` of length `lv`, with distance sample `d` there.
    #[allow(clippy::too_many_arguments)]
    fn body_residual(
        &self,
        d: kinopath_voronoi_field::Sample,
        along: f64,
        u: [f64; 2],
        lv: f64,
        p: usize,
        len: usize,
        jac: &mut Vec<(usize, f64)>,
        sink: &mut Sink<'_>,
    ) -> f64 {
        let t = &self.terms;
        let gap = t.obstacle_distance_m - d.value.min(t.obstacle_distance_m);
        if gap <= 0.0 {
            return 0.0;
        }
        let r = t.obstacle * gap;
        if !sink.wants_derivatives() {
            return r * r;
        }
        let g = [d.gradient.x, d.gradient.y];
        // ∂c/∂Pₚ₊₁ = along·(I − uuᵀ)/|v| = −∂c/∂Pₚ₋₁.
        let g_u = g[0] * u[0] + g[1] * u[1];
        let across = [along * (g[0] - g_u * u[0]) / lv, along * (g[1] - g_u * u[1]) / lv];
        jac.clear();
        for k in 0..2 {
            for (q, w) in [(p, g[k]), (p + 1, across[k]), (p - 1, -across[k])] {
                if let Some(i) = self.free(q, k, len) {
                    jac.push((i, -t.obstacle * w));
                }
            }
        }
        sink.residual(r, jac, Part::Nonlinear);
        r * r
    }

    fn evaluate(&self, pts: &[P], sink: Sink<'_>) -> f64 {
        self.evaluate_over(pts, 0..pts.len(), sink)
    }

    /// The residuals of the points `points` of `pts` (each residual belongs
    /// to the point it is centred on): [`Self::evaluate`] over a stretch.
    fn evaluate_over(&self, pts: &[P], points: Range<usize>, mut sink: Sink<'_>) -> f64 {
        let len = pts.len();
        let t = &self.terms;
        let within = |r: Range<usize>| r.start.max(points.start)..r.end.min(points.end);
        let mut total = 0.0;
        let mut jac: Vec<(usize, f64)> = Vec::with_capacity(6);
        // A pinned inner vertex holds its neighbours on its heading's line.
        for p in within(2..len.saturating_sub(2)) {
            if !self.pinned[p] {
                continue;
            }
            let d = self.tangents[p];
            for q in [p - 1, p + 1] {
                let v = [pts[q][0] - pts[p][0], pts[q][1] - pts[p][1]];
                let r = t.smoothness * (d[0] * v[1] - d[1] * v[0]);
                total += r * r;
                if !sink.wants_derivatives() {
                    continue;
                }
                jac.clear();
                jac.extend(self.free(q, 0, len).map(|i| (i, -t.smoothness * d[1])));
                jac.extend(self.free(q, 1, len).map(|i| (i, t.smoothness * d[0])));
                sink.residual(r, &jac, Part::Linear);
            }
        }
        // Smoothness and curvature at every vertex, ends included (the ghosts
        // give them neighbours).
        for p in within(1..len - 1) {
            let (a, b, c) = (pts[p - 1], pts[p], pts[p + 1]);
            let weights = [(p - 1, 1.0), (p, -2.0), (p + 1, 1.0)];
            for k in 0..2 {
                let r = t.smoothness * (a[k] - 2.0 * b[k] + c[k]);
                total += r * r;
                if !sink.wants_derivatives() {
                    continue;
                }
                jac.clear();
                jac.extend(weights.iter().filter_map(|&(q, w)| self.free(q, k, len).map(|i| (i, t.smoothness * w))));
                sink.residual(r, &jac, Part::Linear);
            }
            // At an end the ghost's chord is the fixed tangent, not a chord: a
            // circle leaves its tangent at half the angle it turns over the
            // next chord, so the turn there stands for twice the curvature.
            let scale = if p == 1 || p == len - 2 { 2.0 } else { 1.0 };
            if t.curvature > 0.0
                && sink.part != Part::Linear
                && let Some((kappa, d_prev, d_here, d_next)) = turn_curvature(a, b, c, t.kappa_target / scale)
                && scale * kappa > t.kappa_target
            {
                let r = t.curvature * (scale * kappa - t.kappa_target);
                total += r * r;
                if !sink.wants_derivatives() {
                    continue;
                }
                jac.clear();
                for (q, d) in [(p - 1, d_prev), (p, d_here), (p + 1, d_next)] {
                    for k in 0..2 {
                        if let Some(i) = self.free(q, k, len) {
                            jac.push((i, t.curvature * scale * d[k]));
                        }
                    }
                }
                sink.residual(r, &jac, Part::Nonlinear);
            }
        }
        // The field terms at the free vertices: the Voronoi term at the rear
        // axle, the obstacle term at each point along the body.
        if sink.part == Part::Linear {
            return total;
        }
        for p in within(2..len.saturating_sub(2)) {
            if self.pinned[p] {
                continue;
            }
            let i = 2 * (p - 2);
            if t.voronoi > 0.0 {
                let rho = self.field.field_at_point(Point2::new(pts[p][0], pts[p][1]));
                total += t.voronoi * rho.value;
                let (gx, gy) = (rho.gradient.x, rho.gradient.y);
                if let Some(g) = sink.gradient.as_deref_mut() {
                    g[i] += t.voronoi * gx;
                    g[i + 1] += t.voronoi * gy;
                }
                // Gauss–Newton for w·(ρ + ε) = r² with r = √(w·(ρ + ε)):
                // 2·JJᵀ = w·∇ρ∇ρᵀ / (2(ρ + ε)). ε keeps it finite on the GVD,
                // where ρ has a kink; it does not change the gradient.
                if let Some(h) = sink.hessian.as_deref_mut() {
                    let c = t.voronoi / (2.0 * (rho.value.max(0.0) + RHO_EPSILON));
                    h.add(i, i, c * gx * gx);
                    h.add(i + 1, i, c * gx * gy);
                    h.add(i + 1, i + 1, c * gy * gy);
                }
            }
            if t.obstacle > 0.0 {
                total += self.body_term(pts, p, &mut jac, &mut sink);
            }
        }
        total
    }
}

/// The discrete curvature at `b` between chords `a → b` and `b → c`, with its
/// derivatives with respect to `a`, `b` and `c`; `None` for a zero chord, or
/// when it is certainly under `floor` (with `floor` 0: no turn at all): a turn under a right
/// angle is less than the tangent of it, so most vertices, far under the
/// limit, are told apart without an arctangent.
pub fn turn_curvature(a: P, b: P, c: P, floor: f64) -> Option<(f64, P, P, P)> {
    let u = [b[0] - a[0], b[1] - a[1]];
    let v = [c[0] - b[0], c[1] - b[1]];
    let (lu2, lv2) = (u[0] * u[0] + u[1] * u[1], v[0] * v[0] + v[1] * v[1]);
    if lu2 <= 0.0 || lv2 <= 0.0 {
        return None;
    }
    let (lu, lv) = (lu2.sqrt(), lv2.sqrt());
    let (cross, dot) = (u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1]);
    let mean = 0.5 * (lu + lv);
    // |turn| = atan(|cross| / dot) < |cross| / dot; a thousandth to spare
    // for rounding.
    if dot > 0.0 && cross.abs() <= 0.999 * floor * mean * dot {
        return None;
    }
    let turn = cross.atan2(dot);
    let kappa = turn.abs() / mean;
    let sign = if turn < 0.0 { -1.0 } else { 1.0 };
    // ∂(angle of u)/∂u = (−u_y, u_x)/|u|², and the turn is angle(v) − angle(u).
    let dturn_du = [u[1] / lu2, -u[0] / lu2];
    let dturn_dv = [-v[1] / lv2, v[0] / lv2];
    let dk_du =
        [(sign * dturn_du[0] - kappa * 0.5 * u[0] / lu) / mean, (sign * dturn_du[1] - kappa * 0.5 * u[1] / lu) / mean];
    let dk_dv =
        [(sign * dturn_dv[0] - kappa * 0.5 * v[0] / lv) / mean, (sign * dturn_dv[1] - kappa * 0.5 * v[1] / lv) / mean];
    // u = b − a and v = c − b.
    Some((kappa, [-dk_du[0], -dk_du[1]], [dk_du[0] - dk_dv[0], dk_du[1] - dk_dv[1]], dk_dv))
}

#[cfg(test)]
mod tests;
