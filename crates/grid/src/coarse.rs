//! A coarse occupancy layer over an [`OccupancyGrid`], for polygon tests that
//! look at few rows of cells where most of a polygon is clear.
//!
//! A coarse cell covers `factor × factor` cells of the grid and is occupied
//! when any of them is. [`CoarseOccupancy::convex_polygon_hits`] scans the
//! polygon's coarse rows first and only the grid rows of the coarse rows it
//! meets occupied: a footprint at 5 cm cells spans about a hundred rows, of
//! which an obstacle beside it reaches a few. The verdict is exactly
//! [`OccupancyGrid::convex_polygon_hits`]'s: every grid cell lies within its
//! coarse cell, so a grid row the polygon meets occupied lies in a coarse row
//! it meets occupied, and those grid rows are tested as the grid's own test
//! tests them.

use crate::raster::{CellPolygon, ceil_above_minus_one, floor_nonnegative};
use crate::{Cell, OccupancyGrid, Row};
use kinopath_vehicle_model::{Point2, Real};
use std::num::NonZeroUsize;

/// Coarse cells each standing for `factor × factor` cells of a borrowed grid,
/// occupied when any of those is; the grid cannot change while it is borrowed.
#[derive(Clone, Debug)]
pub struct CoarseOccupancy<'a> {
    grid: &'a OccupancyGrid,
    factor: usize,
    width: usize,
    height: usize,
    words_per_row: usize,
    bits: Vec<u64>,
}

/// How far, in grid cells, the coarse scan widens each strip and interval: a
/// spare margin, far below a cell. Exactness does not rest on it (the strip
/// bounds enter the interval's arithmetic monotonically, so a grid row's
/// interval lies within its coarse row's as computed); it only ever makes the
/// scan look at more grid rows, never fewer.
const WIDEN: Real = 1e-6;

impl<'a> CoarseOccupancy<'a> {
    /// The coarse layer of `grid` with coarse cells of `factor` cells a side
    /// (the last row and column of coarse cells may stand for fewer). A
    /// factor beyond the grid's longer side is taken as that side: one coarse
    /// cell covers the grid either way, and the verdicts are the same.
    #[must_use]
    pub fn new(grid: &'a OccupancyGrid, factor: NonZeroUsize) -> Self {
        let spec = grid.spec();
        let f = factor.get().min(spec.width().max(spec.height()).max(1));
        let (width, height) = (spec.width().div_ceil(f), spec.height().div_ceil(f));
        let words_per_row = width.div_ceil(64);
        let mut bits = vec![0u64; words_per_row * height];
        let mut merged = vec![0u64; grid.words_per_row()];
        for (cy, out) in bits.chunks_mut(words_per_row.max(1)).enumerate().take(height) {
            merged.fill(0);
            for iy in cy * f..((cy + 1) * f).min(spec.height()) {
                if let Some(row) = grid.row(iy) {
                    for (m, &w) in merged.iter_mut().zip(row.words()) {
                        *m |= w;
                    }
                }
            }
            if merged.iter().all(|&w| w == 0) {
                continue;
            }
            let row = Row::new(&merged, spec.width());
            for cx in 0..width {
                if row.any_occupied(cx * f, cx * f + f - 1) {
                    out[cx / 64] |= 1 << (cx % 64);
                }
            }
        }
        Self { grid, factor: f, width, height, words_per_row, bits }
    }

    /// The grid this layer stands over.
    #[must_use]
    pub fn grid(&self) -> &'a OccupancyGrid {
        self.grid
    }

    /// Grid cells per coarse cell along each side (as asked for, or the grid's
    /// longer side if that is less).
    #[must_use]
    pub fn factor(&self) -> usize {
        self.factor
    }

    /// Coarse cells along x and y.
    #[must_use]
    pub fn dimensions(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Whether a coarse cell (`ix` and `iy` counted in coarse cells, as
    /// [`CoarseOccupancy::dimensions`] counts them) stands for at least one
    /// occupied cell (`false` past the layer's edge).
    #[must_use]
    pub fn is_occupied(&self, coarse_cell: Cell) -> bool {
        coarse_cell.iy < self.height && self.row(coarse_cell.iy).is_occupied(coarse_cell.ix)
    }

    fn row(&self, cy: usize) -> Row<'_> {
        Row::new(&self.bits[cy * self.words_per_row..][..self.words_per_row], self.width)
    }

    /// [`OccupancyGrid::convex_polygon_hits`] on the grid, with the same
    /// verdict, testing only the grid rows of the coarse rows where the
    /// polygon meets an occupied coarse cell.
    #[must_use]
    pub fn convex_polygon_hits(&self, vertices_in_world: &[Point2]) -> bool {
        let polygon = match CellPolygon::on_grid(self.grid.spec(), vertices_in_world) {
            Ok(p) => p,
            Err(verdict) => return verdict,
        };
        let f = self.factor as Real;
        let (vmin, vmax) = polygon.v_range;
        // As the grid's own rows, in coarse units, widened.
        let first = (ceil_above_minus_one((vmin - WIDEN) / f) - 1).max(0);
        let last = floor_nonnegative((vmax + WIDEN) / f).min(self.height as i64 - 1);
        (first..=last).any(|cy| {
            let lo = cy as Real * f;
            let (xa, xb) = polygon.span(lo - WIDEN, lo + f + WIDEN);
            if xa > xb {
                return false;
            }
            let c0 = (ceil_above_minus_one((xa - WIDEN) / f) - 1).max(0);
            let c1 = floor_nonnegative((xb + WIDEN) / f).min(self.width as i64 - 1);
            if c0 > c1 || !self.row(cy as usize).any_occupied(c0 as usize, c1 as usize) {
                return false;
            }
            let k = self.factor as i64;
            let rows = (cy * k).max(polygon.rows.0)..=(cy * k + k - 1).min(polygon.rows.1);
            rows.into_iter().any(|iy| self.grid.polygon_meets_row(&polygon, iy))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridSpec;
    use proptest::prelude::*;

    fn factor(f: usize) -> NonZeroUsize {
        NonZeroUsize::new(f).expect("a factor of at least 1")
    }

    #[test]
    fn a_coarse_cell_is_occupied_when_any_of_its_cells_is() {
        let mut g = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 1.0, 10, 7).unwrap());
        g.set(Cell { ix: 9, iy: 6 }, true);
        g.set(Cell { ix: 4, iy: 0 }, true);
        let c = CoarseOccupancy::new(&g, factor(4));
        assert_eq!(c.dimensions(), (3, 2));
        let occupied: Vec<(usize, usize)> = (0..2)
            .flat_map(|cy| (0..3).map(move |cx| (cx, cy)))
            .filter(|&(cx, cy)| c.is_occupied(Cell { ix: cx, iy: cy }))
            .collect();
        // (9, 6) is in the partial coarse cell (2, 1); (4, 0) in (1, 0).
        assert_eq!(occupied, vec![(1, 0), (2, 1)]);
        assert!(!c.is_occupied(Cell { ix: 3, iy: 0 }) && !c.is_occupied(Cell { ix: 0, iy: 2 }));
    }

    proptest! {
        /// The coarse-first test gives the grid test's verdict on random
        /// polygons over random grids, for factors that do and do not divide
        /// the grid's sides, touching cells edge to edge included (whole-cell
        /// coordinates).
        #[test]
        fn the_verdict_is_the_grids(
            w in 1..90_usize, h in 1..90_usize, f in 1..12_usize,
            occupied in proptest::collection::vec((0..90_usize, 0..90_usize), 0..12),
            cx in 0.0..45.0_f64, cy in 0.0..45.0_f64, len in 0.0..30.0_f64, wid in 0.0..8.0_f64, th in -3.2..3.2_f64,
            snap in any::<bool>(), extra in 0..5_usize,
        ) {
            let spec = GridSpec::new(Point2::new(-3.0, 1.5), 0.5, w, h).unwrap();
            let mut g = OccupancyGrid::new_free(spec);
            for &(x, y) in &occupied {
                if x < w && y < h {
                    g.set(Cell { ix: x, iy: y }, true);
                }
            }
            let (s, c) = th.sin_cos();
            let mut poly: Vec<Point2> = [(-len, -wid), (len, -wid), (len, wid), (-len, wid)]
                .iter()
                .map(|&(u, v)| Point2::new(-3.0 + 0.5 * (cx + 0.5 * (c * u - s * v)), 1.5 + 0.5 * (cy + 0.5 * (s * u + c * v))))
                .collect();
            // More vertices on the first edge (collinear) exercise the heap path.
            let (a, b) = (poly[0], poly[1]);
            for k in 0..extra * 3 {
                poly.insert(1, a + (b - a) * ((k + 1) as f64 / (extra * 3 + 1) as f64));
            }
            if snap {
                for p in &mut poly {
                    *p = Point2::new(-3.0 + ((p.x + 3.0) * 2.0).round() / 2.0, 1.5 + ((p.y - 1.5) * 2.0).round() / 2.0);
                }
            }
            let coarse = CoarseOccupancy::new(&g, factor(f));
            prop_assert_eq!(coarse.convex_polygon_hits(&poly), g.convex_polygon_hits(&poly));
        }
    }

    #[test]
    fn degenerate_polygons_and_grids_agree_with_the_grid() {
        let polygons = [
            vec![],
            vec![Point2::new(f64::NAN, 1.0)],
            vec![Point2::new(2.0, 2.0)],
            vec![Point2::new(8.0, 1.0), Point2::new(10.5, 1.0), Point2::new(9.0, 2.0)],
            vec![Point2::new(1.0, 1.0), Point2::new(3.0, 1.0), Point2::new(3.0, 2.0)],
            // Touching the occupied cell (2, 2) at its corner only.
            vec![Point2::new(0.5, 0.5), Point2::new(2.0, 0.5), Point2::new(2.0, 2.0)],
            vec![Point2::new(0.5, 0.5), Point2::new(1.9, 0.5), Point2::new(1.9, 1.9)],
        ];
        for (w, h) in [(10, 10), (1, 7), (7, 1), (0, 5), (5, 0)] {
            let mut g = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 1.0, w, h).unwrap());
            if w > 2 && h > 2 {
                g.set(Cell { ix: 2, iy: 2 }, true);
            }
            // Factors of 1, 3, more than the grid's side and the largest there is.
            for f in [1, 3, 11, usize::MAX] {
                let c = CoarseOccupancy::new(&g, factor(f));
                for poly in &polygons {
                    assert_eq!(
                        c.convex_polygon_hits(poly),
                        g.convex_polygon_hits(poly),
                        "{w}x{h}, factor {f}: {poly:?}"
                    );
                }
            }
        }
        // The corner-touching triangle is a hit, the one short of it is not.
        let mut g = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 1.0, 10, 10).unwrap());
        g.set(Cell { ix: 2, iy: 2 }, true);
        let c = CoarseOccupancy::new(&g, factor(4));
        assert!(c.convex_polygon_hits(&polygons[5]) && !c.convex_polygon_hits(&polygons[6]));
    }
}
