//! The grid's geometry: origin, resolution and size, and the world ↔ cell maps.

use crate::GridError;
use kinopath_vehicle_model::{Point2, Real};

/// A cell by its column `ix` (along x) and row `iy` (along y).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    /// Column, from the origin along x.
    pub ix: usize,
    /// Row, from the origin along y.
    pub iy: usize,
}

/// Where a grid lies in the world and how fine it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    origin_x_m: Real,
    origin_y_m: Real,
    resolution_m: Real,
    width: usize,
    height: usize,
}

impl GridSpec {
    /// A grid of `width` × `height` cells of side `resolution_m`, whose cell
    /// `(0, 0)` has its lower-left corner at `origin_in_world`. Zero-sized grids
    /// are allowed: they contain no cell.
    pub fn new(origin_in_world: Point2, resolution_m: Real, width: usize, height: usize) -> Result<Self, GridError> {
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(GridError::InvalidResolution(resolution_m));
        }
        if !(origin_in_world.x.is_finite() && origin_in_world.y.is_finite()) {
            return Err(GridError::InvalidOrigin { x: origin_in_world.x, y: origin_in_world.y });
        }
        // Cell indices go through i64 arithmetic in the rasterisers.
        if width.checked_mul(height).is_none_or(|n| n > i64::MAX as usize / 2)
            || width > u32::MAX as usize
            || height > u32::MAX as usize
        {
            return Err(GridError::TooLarge { width, height });
        }
        Ok(Self { origin_x_m: origin_in_world.x, origin_y_m: origin_in_world.y, resolution_m, width, height })
    }

    /// The smallest grid at `resolution_m` whose origin is `min` and which covers
    /// every point up to `max`.
    pub fn covering(min: Point2, max: Point2, resolution_m: Real) -> Result<Self, GridError> {
        let bounds_ok = min.x.is_finite()
            && min.y.is_finite()
            && max.x.is_finite()
            && max.y.is_finite()
            && min.x < max.x
            && min.y < max.y;
        if !bounds_ok {
            return Err(GridError::InvalidBounds { min_x: min.x, min_y: min.y, max_x: max.x, max_y: max.y });
        }
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(GridError::InvalidResolution(resolution_m));
        }
        let cells = |extent: Real| -> Result<usize, GridError> {
            let n = (extent / resolution_m).ceil();
            if n.is_finite() && n <= Real::from(u32::MAX) {
                Ok((n as usize).max(1))
            } else {
                Err(GridError::TooLarge { width: usize::MAX, height: usize::MAX })
            }
        };
        Self::new(min, resolution_m, cells(max.x - min.x)?, cells(max.y - min.y)?)
    }

    /// World position of the grid's lower-left corner, m.
    #[must_use]
    pub fn origin(&self) -> Point2 {
        Point2::new(self.origin_x_m, self.origin_y_m)
    }

    /// Side of a cell, m.
    #[must_use]
    pub fn resolution_m(&self) -> Real {
        self.resolution_m
    }

    /// Cells along x.
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Cells along y.
    #[must_use]
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells.
    #[must_use]
    pub fn cell_count(&self) -> usize {
        self.width * self.height
    }

    /// Width of the covered area, m.
    #[must_use]
    pub fn width_m(&self) -> Real {
        self.width as Real * self.resolution_m
    }

    /// Height of the covered area, m.
    #[must_use]
    pub fn height_m(&self) -> Real {
        self.height as Real * self.resolution_m
    }

    /// How far `p` is inside the covered area's edge, m: the least distance
    /// to its four sides, negative outside.
    #[must_use]
    #[inline]
    pub fn edge_distance_m(&self, p: Point2) -> Real {
        let (low, w, h) = (self.origin(), self.width_m(), self.height_m());
        let (x, y) = (p.x - low.x, p.y - low.y);
        x.min(w - x).min(y).min(h - y)
    }

    /// The world point in continuous cell units: cell `(i, j)` spans `[i, i+1) × [j, j+1)`.
    #[must_use]
    #[inline]
    pub fn world_to_cell_units(&self, point_in_world: Point2) -> (Real, Real) {
        (
            (point_in_world.x - self.origin_x_m) / self.resolution_m,
            (point_in_world.y - self.origin_y_m) / self.resolution_m,
        )
    }

    /// The cell containing a world point, or `None` outside the grid (or for NaN).
    #[must_use]
    #[inline]
    pub fn cell_of(&self, point_in_world: Point2) -> Option<Cell> {
        let (u, v) = self.world_to_cell_units(point_in_world);
        // `⌊u⌋ ≥ 0 ⇔ u ≥ 0` and `⌊u⌋ < w ⇔ u < w` for a whole `w`; in range,
        // truncation is the floor (and cheaper than a call to `floor`).
        if u >= 0.0 && v >= 0.0 && u < self.width as Real && v < self.height as Real {
            Some(Cell { ix: u as usize, iy: v as usize })
        } else {
            None
        }
    }

    /// The cell at signed indices, or `None` outside the grid: for index
    /// arithmetic that may step off the grid (a neighbour of an edge cell).
    #[must_use]
    pub fn cell_signed(&self, ix: i64, iy: i64) -> Option<Cell> {
        (ix >= 0 && iy >= 0 && (ix as usize) < self.width && (iy as usize) < self.height)
            .then_some(Cell { ix: ix as usize, iy: iy as usize })
    }

    /// Whether the cell lies in the grid.
    #[must_use]
    #[inline]
    pub fn contains(&self, cell: Cell) -> bool {
        cell.ix < self.width && cell.iy < self.height
    }

    /// The world position of a cell's centre (for any indices, in or out of the grid).
    #[must_use]
    pub fn cell_centre(&self, cell: Cell) -> Point2 {
        Point2::new(
            self.origin_x_m + (cell.ix as Real + 0.5) * self.resolution_m,
            self.origin_y_m + (cell.iy as Real + 0.5) * self.resolution_m,
        )
    }

    /// Row-major index of a cell (`iy * width + ix`), or `None` outside the grid.
    #[must_use]
    #[inline]
    pub fn index_of(&self, cell: Cell) -> Option<usize> {
        self.contains(cell).then(|| cell.iy * self.width + cell.ix)
    }

    /// The cell at a row-major index, or `None` past the end.
    #[must_use]
    pub fn cell_at_index(&self, index: usize) -> Option<Cell> {
        (index < self.cell_count()).then(|| Cell { ix: index % self.width, iy: index / self.width })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn invalid_specs_name_the_value() {
        let o = Point2::new(0.0, 0.0);
        assert_eq!(GridSpec::new(o, -0.1, 10, 10), Err(GridError::InvalidResolution(-0.1)));
        assert!(matches!(GridSpec::new(o, f64::NAN, 10, 10), Err(GridError::InvalidResolution(r)) if r.is_nan()));
        assert!(matches!(
            GridSpec::new(Point2::new(f64::INFINITY, 0.0), 1.0, 1, 1),
            Err(GridError::InvalidOrigin { .. })
        ));
        assert!(matches!(GridSpec::new(o, 1.0, usize::MAX, 2), Err(GridError::TooLarge { .. })));
        assert!(GridSpec::covering(Point2::new(1.0, 0.0), Point2::new(0.0, 1.0), 0.1).is_err());
    }

    #[test]
    fn out_of_range_is_none() {
        let g = GridSpec::new(Point2::new(-1.0, 2.0), 0.5, 4, 3).unwrap();
        assert_eq!(g.cell_of(Point2::new(-1.0, 2.0)), Some(Cell { ix: 0, iy: 0 }));
        assert_eq!(g.cell_of(Point2::new(0.99, 3.49)), Some(Cell { ix: 3, iy: 2 }));
        assert_eq!(g.cell_of(Point2::new(1.0, 3.0)), None);
        assert_eq!(g.cell_of(Point2::new(0.0, 3.5)), None);
        assert_eq!(g.cell_of(Point2::new(-1.01, 2.1)), None);
        assert_eq!(g.cell_of(Point2::new(f64::NAN, 2.1)), None);
        assert_eq!(g.cell_signed(-1, 0), None);
        assert_eq!(g.cell_signed(3, 2), Some(Cell { ix: 3, iy: 2 }));
        assert_eq!(g.cell_signed(4, 2), None);
        assert_eq!(g.index_of(Cell { ix: 4, iy: 0 }), None);
        assert_eq!(g.cell_at_index(12), None);
        let empty = GridSpec::new(Point2::new(0.0, 0.0), 1.0, 0, 5).unwrap();
        assert_eq!(empty.cell_of(Point2::new(0.0, 0.0)), None);
    }

    #[test]
    fn covering_reaches_the_far_corner() {
        let g = GridSpec::covering(Point2::new(0.0, 0.0), Point2::new(200.0, 200.0), 0.2).unwrap();
        assert_eq!((g.width(), g.height()), (1000, 1000));
        let g = GridSpec::covering(Point2::new(0.0, 0.0), Point2::new(10.05, 3.0), 0.1).unwrap();
        assert_eq!(g.width(), 101);
    }

    proptest! {
        #[test]
        fn centre_maps_back_to_its_cell(ix in 0..500_usize, iy in 0..500_usize, res in 0.01..2.0_f64, ox in -1e3..1e3_f64, oy in -1e3..1e3_f64) {
            let g = GridSpec::new(Point2::new(ox, oy), res, 500, 500).unwrap();
            let c = Cell { ix, iy };
            prop_assert_eq!(g.cell_of(g.cell_centre(c)), Some(c));
            prop_assert_eq!(g.cell_at_index(g.index_of(c).unwrap()), Some(c));
        }
    }
}
