//! Queries of a built field: per-cell lookups, and values with their
//! gradients at any world point by bilinear interpolation between cell
//! centres.

use super::VoronoiField;
use crate::edt::NONE;
use kinopath_grid::Cell;
use kinopath_vehicle_model::{Point2, Real, Vector2};

/// A value and its gradient at a point, by bilinear interpolation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The interpolated value.
    pub value: Real,
    /// Its gradient in world coordinates (per metre).
    pub gradient: Vector2,
}

/// The four cell indices about a point and its fractions between them.
#[derive(Clone, Copy, Debug)]
struct Stencil {
    i00: usize,
    i10: usize,
    i01: usize,
    i11: usize,
    tx: Real,
    ty: Real,
}

impl VoronoiField {
    /// Whether a cell lies on the generalized Voronoi diagram.
    #[must_use]
    pub fn is_gvd(&self, cell: Cell) -> bool {
        self.spec.contains(cell) && self.gvd[cell.iy * self.gvd_words_per_row + cell.ix / 64] >> (cell.ix % 64) & 1 == 1
    }

    /// Number of GVD cells.
    #[must_use]
    pub fn gvd_count(&self) -> usize {
        self.gvd.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The occupied cell nearest to `cell` (its feature), `None` off the grid
    /// or when there is no obstacle.
    #[must_use]
    pub fn nearest_obstacle_cell(&self, cell: Cell) -> Option<Cell> {
        let i = self.spec.index_of(cell)?;
        let f = self.nearest_obstacle[i];
        (f != NONE).then(|| self.spec.cell_at_index(f as usize)).flatten()
    }

    /// The centre of the occupied cell nearest to the cell containing `point`,
    /// `None` off the grid or without obstacles.
    #[must_use]
    pub fn nearest_obstacle_point(&self, point_in_world: Point2) -> Option<Point2> {
        let cell = self.spec.cell_of(point_in_world)?;
        self.nearest_obstacle_cell(cell).map(|c| self.spec.cell_centre(c))
    }

    /// `d_O` at a cell, m (infinite on a grid without obstacles, 0 off the grid).
    #[must_use]
    #[inline]
    pub fn obstacle_distance_at(&self, cell: Cell) -> Real {
        self.spec.index_of(cell).map_or(0.0, |i| Real::from(self.obstacle_distance_m[i]))
    }

    /// A lower bound, from the distance map, on how near any point within
    /// `radius_m` of one of `centres` comes to an occupied cell or to the
    /// grid's edge, m: the least over the centres of their cell's `d_O` less a
    /// cell diagonal (a centre is within half a diagonal of its cell's
    /// centre, and an occupied cell's square within half a diagonal of its
    /// own), capped by the centre's distance to the edge, less the radius; −∞
    /// for a centre off the grid. It also bounds the interpolated `d_O` at
    /// those points, which is within half a diagonal of the distance to the
    /// nearest occupied cell centre.
    #[must_use]
    pub fn cover_bound_m(&self, centres: impl IntoIterator<Item = Point2>, radius_m: Real) -> Real {
        let slack = std::f64::consts::SQRT_2 * self.spec.resolution_m();
        let nearest = centres.into_iter().fold(Real::INFINITY, |m, c| {
            let edge = self.spec.edge_distance_m(c);
            let map = self.spec.cell_of(c).map_or(Real::NEG_INFINITY, |cell| self.obstacle_distance_at(cell) - slack);
            m.min(map.min(edge))
        });
        nearest - radius_m
    }

    /// `ρ_V` at a cell (1 off the grid).
    #[must_use]
    pub fn field_at(&self, cell: Cell) -> Real {
        self.spec.index_of(cell).map_or(1.0, |i| Real::from(self.field[i]))
    }

    /// The four cell centres about a world point and the point's place
    /// between them, for bilinear interpolation; `None` off the grid. Within
    /// the half cell along the border the nearest centres are used.
    #[inline]
    fn stencil(&self, point_in_world: Point2) -> Option<Stencil> {
        let (u, v) = self.spec.world_to_cell_units(point_in_world);
        let (w, h) = (self.spec.width(), self.spec.height());
        // On the grid (NaN is not): as `GridSpec::cell_of`.
        if !(u >= 0.0 && v >= 0.0 && u < w as Real && v < h as Real) {
            return None;
        }
        let (u, v) = (u - 0.5, v - 0.5);
        // The floor of a number in [−0.5, n): −1 below 0, else truncation.
        let floor = |x: Real| if x < 0.0 { -1.0 } else { (x as usize) as Real };
        let (fu, fv) = (floor(u), floor(v));
        let clamp = |i: Real, n: usize| (i.max(0.0) as usize).min(n - 1);
        let (x0, y0) = (clamp(fu, w), clamp(fv, h));
        let (x1, y1) = (clamp(fu + 1.0, w), clamp(fv + 1.0, h));
        Some(Stencil { i00: y0 * w + x0, i10: y0 * w + x1, i01: y1 * w + x0, i11: y1 * w + x1, tx: u - fu, ty: v - fv })
    }

    /// Bilinear interpolation of per-cell values over a stencil. An infinite
    /// corner value makes the sample infinite with a zero gradient.
    #[inline]
    fn interpolate_at(&self, values: &[f32], s: &Stencil) -> Sample {
        let (v00, v10, v01, v11) = (
            Real::from(values[s.i00]),
            Real::from(values[s.i10]),
            Real::from(values[s.i01]),
            Real::from(values[s.i11]),
        );
        // The values are never negative or NaN: the sum is finite when all are.
        if !(v00 + v10 + v01 + v11).is_finite() {
            return Sample { value: Real::INFINITY, gradient: Vector2::zeros() };
        }
        let (tx, ty) = (s.tx, s.ty);
        let value = (1.0 - ty) * ((1.0 - tx) * v00 + tx * v10) + ty * ((1.0 - tx) * v01 + tx * v11);
        // Along a clamped axis the two samples coincide and the slope is 0.
        let du = (1.0 - ty) * (v10 - v00) + ty * (v11 - v01);
        let dv = (1.0 - tx) * (v01 - v00) + tx * (v11 - v10);
        Sample { value, gradient: Vector2::new(du * self.inverse_resolution, dv * self.inverse_resolution) }
    }

    /// Bilinear interpolation of per-cell values between cell centres; points
    /// off the grid get `outside` with a zero gradient.
    #[inline]
    fn interpolate(&self, values: &[f32], point_in_world: Point2, outside: Real) -> Sample {
        self.stencil(point_in_world)
            .map_or(Sample { value: outside, gradient: Vector2::zeros() }, |s| self.interpolate_at(values, &s))
    }

    /// `d_O` and its gradient at any world point, m and m/m, interpolated
    /// between cell centres ([`Self::obstacle_distance_at`] reads one cell).
    /// Off the grid counts as occupied: 0 with a zero gradient.
    #[must_use]
    #[inline]
    pub fn obstacle_distance_at_point(&self, point_in_world: Point2) -> Sample {
        self.interpolate(&self.obstacle_distance_m, point_in_world, 0.0)
    }

    /// `ρ_V` and its gradient at any world point, 1/m, interpolated between
    /// cell centres ([`Self::field_at`] reads one cell). Off the grid counts
    /// as occupied: 1 with a zero gradient.
    #[must_use]
    #[inline]
    pub fn field_at_point(&self, point_in_world: Point2) -> Sample {
        self.interpolate(&self.field, point_in_world, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{grid_from, scene, two_walls};
    use crate::{FieldConfig, VoronoiField};
    use kinopath_grid::Cell;
    use kinopath_vehicle_model::{Point2, Vector2};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn interpolation_matches_cell_values_at_centres((w, h, cells) in scene(), ix in 0..64_usize, iy in 0..64_usize) {
            let grid = grid_from(w, h, 0.5, &cells);
            let f = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
            let cell = Cell { ix: ix % w, iy: iy % h };
            let p = f.spec().cell_centre(cell);
            let d = f.obstacle_distance_at_point(p).value;
            let expected = f.obstacle_distance_at(cell);
            prop_assert!((d == expected) || (d - expected).abs() < 1e-9, "{d} vs {expected}");
            prop_assert!((f.field_at_point(p).value - f.field_at(cell)).abs() < 1e-9);
        }
    }

    #[test]
    fn gradients_point_away_from_obstacles() {
        let f = two_walls(2);
        let low = Point2::new(25.0, 2.0);
        let d = f.obstacle_distance_at_point(low);
        assert!((d.value - 1.5).abs() < 0.06, "{}", d.value);
        assert!(d.gradient.y > 0.9 && d.gradient.x.abs() < 0.1, "{:?}", d.gradient);
        let rho = f.field_at_point(low);
        assert!(rho.gradient.y < 0.0);
        // Off the grid is occupied.
        let off = f.field_at_point(Point2::new(-1.0, 5.0));
        assert_eq!((off.value, off.gradient), (1.0, Vector2::zeros()));
        assert_eq!(f.obstacle_distance_at_point(Point2::new(40.0, 5.0)).value, 0.0);
        assert_eq!(f.obstacle_distance_at_point(Point2::new(f64::NAN, 5.0)).value, 0.0);
    }
}
