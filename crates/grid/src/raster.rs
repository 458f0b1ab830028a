//! Rasterising obstacles onto an [`OccupancyGrid`].
//!
//! Polygons are drawn in two passes: the outline, then the interior by scanline
//! (even–odd rule, so either winding, concave shapes and collinear vertices work).
//! The interior pass marks every cell whose centre lies inside. The outline pass
//! is chosen by [`Outline`]:
//!
//! - [`Outline::Conservative`] (the default) marks every cell an edge touches,
//!   closed cells included, so a path that avoids occupied cells never touches an
//!   obstacle: a cell the polygon touches either meets its boundary or lies wholly
//!   inside, where its centre is inside too.
//! - [`Outline::Bresenham`] traces each edge between its end cells with
//!   Bresenham's algorithm exactly as the paper does. It is 8-connected but may
//!   skip cells a steep edge clips by a corner, so it is not conservative.
//!
//! Circles are ours (the paper draws only outlines of polygons): every cell the
//! closed disc touches is marked, whatever the outline mode.

use crate::{GridError, GridSpec, OccupancyGrid, bresenham_line};
use kinopath_vehicle_model::{Point2, Real};

/// How obstacle outlines are traced onto the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Outline {
    /// Every cell an edge touches: safe for planning (the default).
    #[default]
    Conservative,
    /// Bresenham's line between the cells of each edge's ends, as in the paper.
    Bresenham,
}

fn check_point(p: Point2) -> Result<(), GridError> {
    for v in [p.x, p.y] {
        if !v.is_finite() {
            return Err(GridError::NonFiniteCoordinate(v));
        }
    }
    Ok(())
}

/// Clamps a cell coordinate into a range that i64 arithmetic handles, one cell
/// beyond the grid on either side, so far-away geometry costs nothing.
fn clamp_cells(v: Real, n: usize) -> Real {
    v.clamp(-2.0, n as Real + 2.0)
}

impl OccupancyGrid {
    /// Marks a closed polygon (at least three vertices, implicitly closed) and
    /// its interior as occupied.
    pub fn fill_polygon(&mut self, vertices_in_world: &[Point2], outline: Outline) -> Result<(), GridError> {
        if vertices_in_world.len() < 3 {
            return Err(GridError::TooFewVertices(vertices_in_world.len()));
        }
        for &p in vertices_in_world {
            check_point(p)?;
        }
        let n = vertices_in_world.len();
        for i in 0..n {
            self.draw_segment_unchecked(vertices_in_world[i], vertices_in_world[(i + 1) % n], outline);
        }
        self.fill_interior(vertices_in_world);
        Ok(())
    }

    /// Marks an axis-aligned rectangle, from its lower-left corner `min` to
    /// its upper-right corner `max`, and its interior as occupied: the same
    /// cells as [`OccupancyGrid::fill_polygon`] of its four corners. A
    /// rectangle of zero width or height marks the segment (or point) it is.
    pub fn fill_rect(&mut self, min: Point2, max: Point2, outline: Outline) -> Result<(), GridError> {
        check_point(min)?;
        check_point(max)?;
        if min.x > max.x || min.y > max.y {
            return Err(GridError::InvalidBounds { min_x: min.x, min_y: min.y, max_x: max.x, max_y: max.y });
        }
        self.fill_polygon(&[min, Point2::new(max.x, min.y), max, Point2::new(min.x, max.y)], outline)
    }

    /// Marks the cells of a line segment as occupied.
    pub fn draw_segment(&mut self, a_in_world: Point2, b_in_world: Point2, outline: Outline) -> Result<(), GridError> {
        check_point(a_in_world)?;
        check_point(b_in_world)?;
        self.draw_segment_unchecked(a_in_world, b_in_world, outline);
        Ok(())
    }

    /// Marks every cell the closed disc touches as occupied.
    pub fn fill_circle(&mut self, centre_in_world: Point2, radius_m: Real) -> Result<(), GridError> {
        check_point(centre_in_world)?;
        if !(radius_m.is_finite() && radius_m >= 0.0) {
            return Err(GridError::InvalidRadius(radius_m));
        }
        let spec = *self.spec();
        let (cu, cv) = spec.world_to_cell_units(centre_in_world);
        let r = radius_m / spec.resolution_m();
        let row_lo = clamp_cells((cv - r).ceil() - 1.0, spec.height()) as i64;
        let row_hi = clamp_cells((cv + r).floor(), spec.height()) as i64;
        for iy in row_lo.max(0)..=row_hi.min(spec.height() as i64 - 1) {
            let (lo, hi) = (iy as Real, iy as Real + 1.0);
            let dy = if cv < lo {
                lo - cv
            } else if cv > hi {
                cv - hi
            } else {
                0.0
            };
            if dy > r {
                continue;
            }
            let half = (r * r - dy * dy).sqrt();
            let c0 = clamp_cells((cu - half).ceil() - 1.0, spec.width()) as i64;
            let c1 = clamp_cells((cu + half).floor(), spec.width()) as i64;
            self.fill_span_signed(iy, c0, c1);
        }
        Ok(())
    }

    fn draw_segment_unchecked(&mut self, a: Point2, b: Point2, outline: Outline) {
        let spec = *self.spec();
        let (au, av) = spec.world_to_cell_units(a);
        let (bu, bv) = spec.world_to_cell_units(b);
        match outline {
            Outline::Bresenham => {
                let Some(((au, av), (bu, bv))) =
                    clip_to_box((au, av), (bu, bv), spec.width() as Real, spec.height() as Real)
                else {
                    return;
                };
                let cell = |u: Real, v: Real| (u.floor() as i64, v.floor() as i64);
                for (ix, iy) in bresenham_line(cell(au, av), cell(bu, bv)) {
                    self.occupy_signed(ix, iy);
                }
            }
            Outline::Conservative => self.supercover((au, av), (bu, bv)),
        }
    }

    /// Every closed cell the segment touches, row strip by row strip: within the
    /// strip `v ∈ [iy, iy+1]` the segment covers `u ∈ [u_lo, u_hi]`, and the
    /// closed cells meeting that interval are `ceil(u_lo)−1 ..= floor(u_hi)`.
    fn supercover(&mut self, a: (Real, Real), b: (Real, Real)) {
        let spec = *self.spec();
        let (h, w) = (spec.height(), spec.width());
        let (vmin, vmax) = (a.1.min(b.1), a.1.max(b.1));
        let row_lo = (clamp_cells(vmin, h).ceil() as i64 - 1).max(0);
        let row_hi = (clamp_cells(vmax, h).floor() as i64).min(h as i64 - 1);
        let dv = b.1 - a.1;
        for iy in row_lo..=row_hi {
            let (lo, hi) = (iy as Real, iy as Real + 1.0);
            let (u_lo, u_hi) = if dv == 0.0 {
                (a.0.min(b.0), a.0.max(b.0))
            } else {
                // Parameters where the segment crosses the strip's bounds.
                let t0 = ((lo - a.1) / dv).clamp(0.0, 1.0);
                let t1 = ((hi - a.1) / dv).clamp(0.0, 1.0);
                let u0 = a.0 + (b.0 - a.0) * t0;
                let u1 = a.0 + (b.0 - a.0) * t1;
                (u0.min(u1), u0.max(u1))
            };
            let c0 = clamp_cells(u_lo, w).ceil() as i64 - 1;
            let c1 = clamp_cells(u_hi, w).floor() as i64;
            self.fill_span_signed(iy, c0, c1);
        }
    }

    /// Marks every cell whose centre lies inside the polygon (even–odd rule).
    fn fill_interior(&mut self, vertices: &[Point2]) {
        let spec = *self.spec();
        let pts: Vec<(Real, Real)> = vertices.iter().map(|&p| spec.world_to_cell_units(p)).collect();
        let (vmin, vmax) =
            pts.iter().fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
        let row_lo = (clamp_cells(vmin - 0.5, spec.height()).ceil() as i64).max(0);
        let row_hi = (clamp_cells(vmax - 0.5, spec.height()).floor() as i64).min(spec.height() as i64 - 1);
        let mut crossings: Vec<Real> = Vec::new();
        for iy in row_lo..=row_hi {
            let vc = iy as Real + 0.5;
            crossings.clear();
            for (i, &p) in pts.iter().enumerate() {
                let q = pts[(i + 1) % pts.len()];
                // Half-open rule: an edge counts when it straddles the scanline
                // with one end strictly above, which handles vertices on it.
                if (p.1 <= vc) != (q.1 <= vc) {
                    crossings.push(p.0 + (vc - p.1) * (q.0 - p.0) / (q.1 - p.1));
                }
            }
            crossings.sort_by(Real::total_cmp);
            for pair in crossings.chunks_exact(2) {
                let c0 = clamp_cells(pair[0] - 0.5, spec.width()).ceil() as i64;
                let c1 = clamp_cells(pair[1] - 0.5, spec.width()).floor() as i64;
                self.fill_span_signed(iy, c0, c1);
            }
        }
    }
}

/// Liang–Barsky clipping of a segment to `[0, w] × [0, h]`.
fn clip_to_box(a: (Real, Real), b: (Real, Real), w: Real, h: Real) -> Option<((Real, Real), (Real, Real))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    // Keep points strictly inside the last cell, so floor() stays in range.
    let (w, h) = (w - 1e-9, h - 1e-9);
    for (p, q) in [(-dx, a.0), (dx, w - a.0), (-dy, a.1), (dy, h - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cell, GridSpec};
    use proptest::prelude::*;
    use std::f64::consts::PI;

    const RES: f64 = 0.5;
    const N: usize = 48;

    fn grid() -> OccupancyGrid {
        OccupancyGrid::new_free(GridSpec::new(Point2::new(-2.0, -1.0), RES, N, N).unwrap())
    }

    /// Crossing-number point-in-polygon, independent of the rasteriser's scanline.
    fn inside(poly: &[Point2], p: Point2) -> bool {
        let mut c = false;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
                c = !c;
            }
        }
        c
    }

    fn segment_distance(p: Point2, a: Point2, b: Point2) -> f64 {
        let ab = b - a;
        let t = if ab.norm_squared() == 0.0 { 0.0 } else { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) };
        (p - (a + ab * t)).norm()
    }

    fn distance_to_polygon(poly: &[Point2], p: Point2) -> f64 {
        if inside(poly, p) {
            return 0.0;
        }
        (0..poly.len()).map(|i| segment_distance(p, poly[i], poly[(i + 1) % poly.len()])).fold(f64::INFINITY, f64::min)
    }

    /// Distance from a point to the closed square of a cell.
    fn distance_point_to_cell(spec: &GridSpec, c: Cell, p: Point2) -> f64 {
        let centre = spec.cell_centre(c);
        let h = spec.resolution_m() / 2.0;
        let dx = ((p.x - centre.x).abs() - h).max(0.0);
        let dy = ((p.y - centre.y).abs() - h).max(0.0);
        dx.hypot(dy)
    }

    /// Star-shaped polygons with random radii: concave, either winding, with
    /// collinear and repeated-angle vertices now and then; some reach past the grid.
    fn polygon() -> impl Strategy<Value = Vec<Point2>> {
        (3..12_usize, -2.0..26.0_f64, -1.0..25.0_f64, any::<bool>(), 0.0..1.0_f64)
            .prop_flat_map(|(n, cx, cy, clockwise, phase)| {
                proptest::collection::vec(0.2..12.0_f64, n).prop_map(move |radii| {
                    let n = radii.len();
                    let mut pts: Vec<Point2> = radii
                        .iter()
                        .enumerate()
                        .map(|(i, r)| {
                            let a = 2.0 * PI * (i as f64 + phase) / n as f64;
                            Point2::new(cx + r * a.cos(), cy + r * a.sin())
                        })
                        .collect();
                    if clockwise {
                        pts.reverse();
                    }
                    pts
                })
            })
            .prop_filter("polygon must have some area", |p| p.len() >= 3)
    }

    fn collinear_square() -> Vec<Point2> {
        // A square with an extra vertex in the middle of each side.
        [(1.0, 1.0), (3.0, 1.0), (5.0, 1.0), (5.0, 3.0), (5.0, 5.0), (3.0, 5.0), (1.0, 5.0), (1.0, 3.0)]
            .iter()
            .map(|&(x, y)| Point2::new(x, y))
            .collect()
    }

    proptest! {
        #[test]
        fn polygon_fill_is_conservative_and_tight(poly in polygon(), bresenham in any::<bool>()) {
            let outline = if bresenham { Outline::Bresenham } else { Outline::Conservative };
            let mut g = grid();
            g.fill_polygon(&poly, outline).unwrap();
            let spec = *g.spec();
            let diag = RES * std::f64::consts::SQRT_2;
            for iy in 0..N {
                for ix in 0..N {
                    let c = Cell { ix, iy };
                    let centre = spec.cell_centre(c);
                    let occ = g.is_occupied(c);
                    if inside(&poly, centre) {
                        prop_assert!(occ, "cell {c:?} has its centre inside but is free");
                    }
                    if occ {
                        prop_assert!(distance_to_polygon(&poly, centre) <= diag + 1e-9, "cell {c:?} is occupied far from the polygon");
                    }
                }
            }
        }

        #[test]
        fn conservative_outline_marks_every_touched_cell(poly in polygon(), t in 0.0..1.0_f64, edge in 0..12_usize) {
            // Any point of the boundary lies in (or on the boundary of) an occupied cell.
            let mut g = grid();
            g.fill_polygon(&poly, Outline::Conservative).unwrap();
            let spec = *g.spec();
            let i = edge % poly.len();
            let p = poly[i] + (poly[(i + 1) % poly.len()] - poly[i]) * t;
            let (u, v) = spec.world_to_cell_units(p);
            let touching = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))).filter_map(|(dx, dy)| spec.cell_signed(u.floor() as i64 + dx, v.floor() as i64 + dy)).filter(|&c| distance_point_to_cell(&spec, c, p) == 0.0);
            for c in touching {
                prop_assert!(g.is_occupied(c), "cell {c:?} touches boundary point {p:?} but is free");
            }
        }

        #[test]
        fn circle_marks_exactly_the_touched_cells(cx in -3.0..26.0_f64, cy in -3.0..26.0_f64, r in 0.0..8.0_f64) {
            let mut g = grid();
            let centre = Point2::new(cx, cy);
            g.fill_circle(centre, r).unwrap();
            let spec = *g.spec();
            for iy in 0..N {
                for ix in 0..N {
                    let c = Cell { ix, iy };
                    let d = distance_point_to_cell(&spec, c, centre);
                    if d <= r - 1e-9 {
                        prop_assert!(g.is_occupied(c), "cell {c:?} at {d} m is inside radius {r}");
                    }
                    if d > r + 1e-9 {
                        prop_assert!(!g.is_occupied(c), "cell {c:?} at {d} m is outside radius {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn collinear_vertices_and_winding_do_not_matter() {
        let square = collinear_square();
        let mut a = grid();
        a.fill_polygon(&square, Outline::Conservative).unwrap();
        let mut reversed = square.clone();
        reversed.reverse();
        let mut b = grid();
        b.fill_polygon(&reversed, Outline::Conservative).unwrap();
        assert_eq!(a, b);
        // 4 m x 4 m square aligned with the 0.5 m cells, touching closed cells on
        // each side: (8 + 2) x (8 + 2) cells.
        assert_eq!(a.occupied_count(), 100);
    }

    #[test]
    fn bad_geometry_is_an_error() {
        let mut g = grid();
        assert_eq!(
            g.fill_polygon(&[Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)], Outline::Conservative),
            Err(GridError::TooFewVertices(2))
        );
        let nan = [Point2::new(0.0, 0.0), Point2::new(f64::NAN, 1.0), Point2::new(1.0, 0.0)];
        assert!(matches!(g.fill_polygon(&nan, Outline::Conservative), Err(GridError::NonFiniteCoordinate(_))));
        assert!(matches!(g.fill_circle(Point2::new(0.0, 0.0), -1.0), Err(GridError::InvalidRadius(_))));
        assert!(g.draw_segment(Point2::new(0.0, 0.0), Point2::new(f64::INFINITY, 0.0), Outline::Bresenham).is_err());
        assert_eq!(g.occupied_count(), 0);
    }

    #[test]
    fn far_away_and_huge_geometry_is_clipped_cheaply() {
        let mut g = grid();
        g.draw_segment(Point2::new(-1e12, 3.0), Point2::new(1e12, 3.0), Outline::Bresenham).unwrap();
        g.draw_segment(Point2::new(-1e12, 5.0), Point2::new(1e12, 5.0), Outline::Conservative).unwrap();
        g.fill_circle(Point2::new(1e15, 1e15), 1.0).unwrap();
        let big = [Point2::new(-1e9, -1e9), Point2::new(1e9, -1e9), Point2::new(0.0, 1e9)];
        let mut full = grid();
        full.fill_polygon(&big, Outline::Conservative).unwrap();
        assert_eq!(full.occupied_count(), N * N);
        // The two horizontal lines cover whole rows.
        assert!(g.occupied_count() >= 2 * N && g.occupied_count() <= 4 * N, "{}", g.occupied_count());
    }

    /// Whole eighths of a metre: exact in binary, so cell edges are hit exactly.
    fn eighths() -> impl Strategy<Value = f64> {
        (-40..220_i32).prop_map(|k| f64::from(k) / 8.0)
    }

    proptest! {
        #[test]
        fn rect_is_its_polygon_and_touches_exactly_its_cells(
            (x0, x1) in (eighths(), eighths()).prop_map(|(a, b)| (a.min(b), a.max(b))),
            (y0, y1) in (eighths(), eighths()).prop_map(|(a, b)| (a.min(b), a.max(b))),
            bresenham in any::<bool>(),
        ) {
            let outline = if bresenham { Outline::Bresenham } else { Outline::Conservative };
            let (min, max) = (Point2::new(x0, y0), Point2::new(x1, y1));
            let mut rect = grid();
            rect.fill_rect(min, max, outline).unwrap();
            let mut polygon = grid();
            polygon.fill_polygon(&[min, Point2::new(x1, y0), max, Point2::new(x0, y1)], outline).unwrap();
            prop_assert_eq!(&rect, &polygon);
            if !bresenham {
                // Conservative: exactly the cells whose closed square meets the closed rectangle.
                let spec = *rect.spec();
                for iy in 0..N {
                    for ix in 0..N {
                        let c = Cell { ix, iy };
                        let o = spec.cell_centre(c);
                        let h = RES / 2.0;
                        let meets = o.x - h <= x1 && o.x + h >= x0 && o.y - h <= y1 && o.y + h >= y0;
                        prop_assert_eq!(rect.is_occupied(c), meets, "cell {:?}", c);
                    }
                }
            }
        }
    }

    #[test]
    fn rect_fills_its_cells_and_refuses_bad_corners() {
        // 0.5 m cells from (-2, -1): the rectangle [0, 2] x [0, 1] m covers
        // columns 4..8 and rows 2..4 inside, and touches one more on each side.
        let mut g = grid();
        g.fill_rect(Point2::new(0.0, 0.0), Point2::new(2.0, 1.0), Outline::Conservative).unwrap();
        assert_eq!(g.occupied_count(), 6 * 4);
        assert!(g.is_occupied(Cell { ix: 3, iy: 1 }) && g.is_occupied(Cell { ix: 8, iy: 4 }));
        assert!(!g.is_occupied(Cell { ix: 9, iy: 4 }) && !g.is_occupied(Cell { ix: 8, iy: 5 }));
        let before = g.clone();
        assert!(matches!(
            g.fill_rect(Point2::new(1.0, 0.0), Point2::new(0.0, 1.0), Outline::Conservative),
            Err(GridError::InvalidBounds { .. })
        ));
        assert!(matches!(
            g.fill_rect(Point2::new(0.0, f64::NAN), Point2::new(1.0, 1.0), Outline::Bresenham),
            Err(GridError::NonFiniteCoordinate(_))
        ));
        assert_eq!(g, before);
    }

    #[test]
    fn segment_on_a_cell_boundary_marks_both_sides() {
        let mut g = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 1.0, 10, 10).unwrap());
        g.draw_segment(Point2::new(2.5, 4.0), Point2::new(6.5, 4.0), Outline::Conservative).unwrap();
        for ix in 2..=6 {
            assert!(g.get_signed(ix, 3).unwrap() && g.get_signed(ix, 4).unwrap());
        }
        assert_eq!(g.occupied_count(), 10);
    }
}

/// One edge of a convex polygon in cell units, for row scans: its v range,
/// u at its lower and upper end, and du/dv; a horizontal edge keeps the least
/// and greatest u of its ends instead, with a NaN slope.
#[derive(Clone, Copy, Debug, Default)]
struct Edge {
    v0: Real,
    v1: Real,
    u0: Real,
    u1: Real,
    slope: Real,
}

/// A floor by truncation, for coordinates already known to be in
/// `[0, 2⁶³)`: the baseline target has no rounding instruction, and calls
/// into libm were a tenth of the polygon test's time.
#[inline]
pub(crate) fn floor_nonnegative(x: Real) -> i64 {
    x as i64
}

/// A ceiling by truncation, for coordinates above −1 (exact there).
#[inline]
pub(crate) fn ceil_above_minus_one(x: Real) -> i64 {
    let t = x as i64;
    t + i64::from((t as Real) < x)
}

/// A closed convex polygon in cell units, ready for row scans: its edges and
/// the rows of cells it can meet. Footprints and their swept hulls have at
/// most eight vertices and stay on the stack.
#[derive(Clone, Debug)]
pub(crate) struct CellPolygon {
    stack: [Edge; 8],
    heap: Vec<Edge>,
    n: usize,
    /// The least and greatest v of the vertices, cell units.
    pub(crate) v_range: (Real, Real),
    /// The rows of cells the polygon can meet, clipped to the grid.
    pub(crate) rows: (i64, i64),
}

impl CellPolygon {
    /// The polygon of `vertices_in_world` on the grid of `spec`, or the
    /// verdict outright: no hit for no vertices, a hit for a vertex that is not
    /// finite or lies off the grid.
    pub(crate) fn on_grid(spec: &GridSpec, vertices_in_world: &[Point2]) -> Result<Self, bool> {
        if vertices_in_world.is_empty() {
            return Err(false);
        }
        let mut stack = [(0.0, 0.0); 8];
        let heap: Vec<(Real, Real)>;
        let pts: &[(Real, Real)] = if vertices_in_world.len() <= stack.len() {
            for (slot, &p) in stack.iter_mut().zip(vertices_in_world) {
                *slot = spec.world_to_cell_units(p);
            }
            &stack[..vertices_in_world.len()]
        } else {
            heap = vertices_in_world.iter().map(|&p| spec.world_to_cell_units(p)).collect();
            &heap
        };
        let (mut vmin, mut vmax, mut umin, mut umax) =
            (Real::INFINITY, Real::NEG_INFINITY, Real::INFINITY, Real::NEG_INFINITY);
        for &(u, v) in pts {
            if !(u.is_finite() && v.is_finite()) {
                return Err(true);
            }
            vmin = vmin.min(v);
            vmax = vmax.max(v);
            umin = umin.min(u);
            umax = umax.max(u);
        }
        let (w, h) = (spec.width() as Real, spec.height() as Real);
        if umin < 0.0 || vmin < 0.0 || umax > w || vmax > h {
            return Err(true);
        }
        let n = pts.len();
        let edge = |i: usize| {
            let (p, q) = (pts[i], pts[(i + 1) % n]);
            let (a, b) = if p.1 <= q.1 { (p, q) } else { (q, p) };
            let dv = b.1 - a.1;
            if dv == 0.0 {
                Edge { v0: a.1, v1: b.1, u0: a.0.min(b.0), u1: a.0.max(b.0), slope: Real::NAN }
            } else {
                Edge { v0: a.1, v1: b.1, u0: a.0, u1: b.0, slope: (b.0 - a.0) / dv }
            }
        };
        let mut polygon = Self {
            stack: [Edge::default(); 8],
            heap: Vec::new(),
            n,
            v_range: (vmin, vmax),
            // Every coordinate is now in [0, w] × [0, h].
            rows: ((ceil_above_minus_one(vmin) - 1).max(0), floor_nonnegative(vmax).min(spec.height() as i64 - 1)),
        };
        if n <= polygon.stack.len() {
            for (i, slot) in polygon.stack.iter_mut().enumerate().take(n) {
                *slot = edge(i);
            }
        } else {
            polygon.heap = (0..n).map(edge).collect();
        }
        Ok(polygon)
    }

    fn edges(&self) -> &[Edge] {
        if self.heap.is_empty() { &self.stack[..self.n] } else { &self.heap }
    }

    /// The interval of u the polygon covers between `v = lo` and `v = hi`:
    /// `(xa, xb)`, empty (`xa > xb`) when it does not reach that strip.
    #[inline]
    pub(crate) fn span(&self, lo: Real, hi: Real) -> (Real, Real) {
        let (mut xa, mut xb) = (Real::INFINITY, Real::NEG_INFINITY);
        for &Edge { v0, v1, u0, u1, slope } in self.edges() {
            if v1 < lo || v0 > hi {
                continue;
            }
            let (ua, ub) = if slope.is_nan() {
                (u0, u1)
            } else {
                (u0 + slope * (lo.max(v0) - v0), u0 + slope * (hi.min(v1) - v0))
            };
            xa = xa.min(ua.min(ub));
            xb = xb.max(ua.max(ub));
        }
        (xa, xb)
    }
}

impl OccupancyGrid {
    /// Whether any occupied cell, or any cell outside the grid, meets the
    /// closed convex polygon (vertices in order, either winding). Exact with
    /// respect to the grid: within each row strip the polygon covers one
    /// interval of x, and a cell of that row meets the polygon exactly when its
    /// closed x-range meets that interval. Reaching past the grid's edge counts
    /// as a hit, since the world beyond is unknown.
    #[must_use]
    pub fn convex_polygon_hits(&self, vertices_in_world: &[Point2]) -> bool {
        match CellPolygon::on_grid(self.spec(), vertices_in_world) {
            Ok(polygon) => (polygon.rows.0..=polygon.rows.1).any(|iy| self.polygon_meets_row(&polygon, iy)),
            Err(verdict) => verdict,
        }
    }

    /// Whether `polygon` meets an occupied cell of row `iy` (a row of the grid).
    #[inline]
    pub(crate) fn polygon_meets_row(&self, polygon: &CellPolygon, iy: i64) -> bool {
        let (xa, xb) = polygon.span(iy as Real, iy as Real + 1.0);
        if xa > xb {
            return false;
        }
        // Closed cells [ix, ix + 1] meeting [xa, xb].
        let c0 = (ceil_above_minus_one(xa) - 1).max(0) as usize;
        let c1 = floor_nonnegative(xb).min(self.spec().width() as i64 - 1) as usize;
        c0 <= c1 && self.row(iy as usize).is_some_and(|row| row.any_occupied(c0, c1))
    }
}

#[cfg(test)]
mod convex_tests {
    use crate::{Cell, GridSpec, OccupancyGrid};
    use kinopath_vehicle_model::Point2;
    use proptest::prelude::*;

    /// Separating-axis test between a closed cell square and a convex polygon.
    fn cell_meets_polygon(spec: &GridSpec, c: Cell, poly: &[Point2]) -> bool {
        let o = spec.origin();
        let r = spec.resolution_m();
        let (x0, y0) = (o.x + c.ix as f64 * r, o.y + c.iy as f64 * r);
        let square =
            [Point2::new(x0, y0), Point2::new(x0 + r, y0), Point2::new(x0 + r, y0 + r), Point2::new(x0, y0 + r)];
        let mut axes: Vec<(f64, f64)> = vec![(1.0, 0.0), (0.0, 1.0)];
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            axes.push((-(b.y - a.y), b.x - a.x));
        }
        axes.iter().all(|&(ax, ay)| {
            let proj = |pts: &[Point2]| {
                pts.iter()
                    .map(|p| p.x * ax + p.y * ay)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
            };
            let (a0, a1) = proj(&square);
            let (b0, b1) = proj(poly);
            a0 <= b1 + 1e-12 && b0 <= a1 + 1e-12
        })
    }

    proptest! {
        #[test]
        fn convex_hits_match_separating_axes(
            cx in 2.0..18.0_f64, cy in 2.0..18.0_f64, len in 0.1..6.0_f64, wid in 0.1..3.0_f64, th in -3.2..3.2_f64,
            occupied in proptest::collection::vec((0..40_usize, 0..40_usize), 1..6),
        ) {
            let spec = GridSpec::new(Point2::new(0.0, 0.0), 0.5, 40, 40).unwrap();
            let (s, c) = th.sin_cos();
            let poly: Vec<Point2> = [(-len, -wid), (len, -wid), (len, wid), (-len, wid)]
                .iter()
                .map(|&(u, v)| Point2::new(cx + 0.5 * (c * u - s * v), cy + 0.5 * (s * u + c * v)))
                .collect();
            let mut g = OccupancyGrid::new_free(spec);
            for &(x, y) in &occupied {
                g.set(Cell { ix: x, iy: y }, true);
            }
            let off_grid = poly.iter().any(|p| p.x < 0.0 || p.y < 0.0 || p.x > 20.0 || p.y > 20.0);
            let expected = off_grid || occupied.iter().any(|&(x, y)| cell_meets_polygon(&spec, Cell { ix: x, iy: y }, &poly));
            prop_assert_eq!(g.convex_polygon_hits(&poly), expected);
        }
    }

    #[test]
    fn leaving_the_grid_is_a_hit() {
        let g = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 1.0, 10, 10).unwrap());
        let inside = [Point2::new(1.0, 1.0), Point2::new(3.0, 1.0), Point2::new(3.0, 2.0)];
        assert!(!g.convex_polygon_hits(&inside));
        let edge = [Point2::new(8.0, 1.0), Point2::new(10.5, 1.0), Point2::new(9.0, 2.0)];
        assert!(g.convex_polygon_hits(&edge));
        assert!(g.convex_polygon_hits(&[Point2::new(f64::NAN, 1.0)]));
        assert!(!g.convex_polygon_hits(&[]));
    }
}
