//! The occupancy grid: one bit per cell, rows padded to whole 64-bit words so a
//! row is a contiguous slice and spans are filled a word at a time.

use crate::{Cell, GridError, GridSpec};
use kinopath_vehicle_model::{Point2, Real};

/// The indices of the set bits of `words` (64 per word, least significant bit
/// first), in increasing order.
pub fn set_bits(words: &[u64]) -> impl Iterator<Item = usize> + '_ {
    words.iter().enumerate().flat_map(|(wi, &w)| {
        let mut rest = w;
        std::iter::from_fn(move || {
            (rest != 0).then(|| {
                let bit = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                wi * 64 + bit
            })
        })
    })
}

/// Occupied (`true`) or free cells over a [`GridSpec`], one bit each.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    spec: GridSpec,
    words_per_row: usize,
    bits: Vec<u64>,
}

/// One row of an [`OccupancyGrid`], borrowed.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    words: &'a [u64],
    width: usize,
}

impl<'a> Row<'a> {
    /// A row of `width` columns over `words` (at least `width / 64` rounded up).
    pub(crate) fn new(words: &'a [u64], width: usize) -> Self {
        Self { words, width }
    }

    /// Whether column `ix` of this row is occupied (`false` past the end).
    #[must_use]
    pub fn is_occupied(&self, ix: usize) -> bool {
        ix < self.width && self.words[ix / 64] >> (ix % 64) & 1 == 1
    }

    /// The row's bits, 64 columns a word, least significant bit first; bits past
    /// the width are zero.
    #[must_use]
    pub fn words(&self) -> &[u64] {
        self.words
    }

    /// Whether any of columns `ix0..=ix1` is occupied (clipped to the row).
    #[must_use]
    pub fn any_occupied(&self, ix0: usize, ix1: usize) -> bool {
        let ix1 = ix1.min(self.width.saturating_sub(1));
        if ix0 > ix1 || self.width == 0 {
            return false;
        }
        let (w0, w1) = (ix0 / 64, ix1 / 64);
        let low = u64::MAX << (ix0 % 64);
        let high = if ix1 % 64 == 63 { u64::MAX } else { (1u64 << (ix1 % 64 + 1)) - 1 };
        if w0 == w1 {
            return self.words[w0] & low & high != 0;
        }
        self.words[w0] & low != 0 || self.words[w0 + 1..w1].iter().any(|&w| w != 0) || self.words[w1] & high != 0
    }

    /// Occupied cells in the row.
    #[must_use]
    pub fn occupied_count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The columns of occupied cells, in order.
    pub fn occupied_columns(&self) -> impl Iterator<Item = usize> + '_ {
        set_bits(self.words)
    }

    /// Maximal runs `[start, end]` (inclusive) of occupied columns, in order.
    #[must_use]
    pub fn occupied_runs(&self) -> Vec<(usize, usize)> {
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for ix in self.occupied_columns() {
            match runs.last_mut() {
                Some((_, end)) if *end + 1 == ix => *end = ix,
                _ => runs.push((ix, ix)),
            }
        }
        runs
    }
}

impl OccupancyGrid {
    /// A grid with every cell free.
    #[must_use]
    pub fn new_free(spec: GridSpec) -> Self {
        let words_per_row = spec.width().div_ceil(64);
        Self { spec, words_per_row, bits: vec![0; words_per_row * spec.height()] }
    }

    /// A grid from one flag per cell in row-major order (`iy * width + ix`).
    pub fn from_cells(spec: GridSpec, occupied: &[bool]) -> Result<Self, GridError> {
        if occupied.len() != spec.cell_count() {
            return Err(GridError::CellCountMismatch { expected: spec.cell_count(), got: occupied.len() });
        }
        let mut grid = Self::new_free(spec);
        for (i, _) in occupied.iter().enumerate().filter(|(_, o)| **o) {
            grid.set(Cell { ix: i % spec.width(), iy: i / spec.width() }, true);
        }
        Ok(grid)
    }

    /// The same cells with the lower-left corner of cell (0, 0) at
    /// `origin_in_world`: the grid seen from another frame, moved by a
    /// translation.
    pub fn with_origin(mut self, origin_in_world: Point2) -> Result<Self, GridError> {
        let spec = &self.spec;
        self.spec = GridSpec::new(origin_in_world, spec.resolution_m(), spec.width(), spec.height())?;
        Ok(self)
    }

    /// The grid's geometry.
    #[must_use]
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Whether a cell is occupied; cells outside the grid count as occupied, so
    /// nothing is ever planned off the map.
    #[must_use]
    pub fn is_occupied(&self, cell: Cell) -> bool {
        if !self.spec.contains(cell) {
            return true;
        }
        self.bits[cell.iy * self.words_per_row + cell.ix / 64] >> (cell.ix % 64) & 1 == 1
    }

    /// The occupancy of a cell, or `None` outside the grid (where
    /// [`OccupancyGrid::is_occupied`] answers `true`).
    #[must_use]
    pub fn get(&self, cell: Cell) -> Option<bool> {
        self.spec.contains(cell).then(|| self.is_occupied(cell))
    }

    /// The occupancy of the cell at signed indices, or `None` outside the
    /// grid: [`OccupancyGrid::get`] for index arithmetic that may step off it.
    #[must_use]
    pub fn get_signed(&self, ix: i64, iy: i64) -> Option<bool> {
        self.spec.cell_signed(ix, iy).map(|c| self.is_occupied(c))
    }

    /// Marks a cell occupied or free; cells outside the grid are ignored.
    pub fn set(&mut self, cell: Cell, occupied: bool) {
        if !self.spec.contains(cell) {
            return;
        }
        let word = &mut self.bits[cell.iy * self.words_per_row + cell.ix / 64];
        let mask = 1u64 << (cell.ix % 64);
        if occupied {
            *word |= mask;
        } else {
            *word &= !mask;
        }
    }

    /// Marks the cell at signed indices occupied when it is in the grid.
    pub(crate) fn occupy_signed(&mut self, ix: i64, iy: i64) {
        if let Some(c) = self.spec.cell_signed(ix, iy) {
            self.set(c, true);
        }
    }

    /// Marks columns `ix0..=ix1` of row `iy` occupied, clipped to the grid:
    /// signed, since a span a rasteriser computes may begin or end off the
    /// grid (a row off the grid marks nothing).
    pub fn fill_span_signed(&mut self, iy: i64, ix0: i64, ix1: i64) {
        if iy < 0 || iy as usize >= self.spec.height() || self.spec.width() == 0 {
            return;
        }
        let lo = ix0.max(0);
        let hi = ix1.min(self.spec.width() as i64 - 1);
        if lo > hi {
            return;
        }
        let (lo, hi) = (lo as usize, hi as usize);
        let row = &mut self.bits[iy as usize * self.words_per_row..][..self.words_per_row];
        let (w0, w1) = (lo / 64, hi / 64);
        let low_mask = |b: usize| u64::MAX << b; // bits b..63
        let high_mask = |b: usize| if b == 63 { u64::MAX } else { (1u64 << (b + 1)) - 1 }; // bits 0..=b
        if w0 == w1 {
            row[w0] |= low_mask(lo % 64) & high_mask(hi % 64);
        } else {
            row[w0] |= low_mask(lo % 64);
            for w in &mut row[w0 + 1..w1] {
                *w = u64::MAX;
            }
            row[w1] |= high_mask(hi % 64);
        }
    }

    /// Row `iy`, or `None` past the top.
    #[must_use]
    pub fn row(&self, iy: usize) -> Option<Row<'_>> {
        (iy < self.spec.height()).then(|| Row {
            words: &self.bits[iy * self.words_per_row..][..self.words_per_row],
            width: self.spec.width(),
        })
    }

    /// All rows' bits, row after row, [`OccupancyGrid::words_per_row`] words
    /// each; bits past the width are zero.
    #[must_use]
    pub fn words(&self) -> &[u64] {
        &self.bits
    }

    /// Words per row in [`OccupancyGrid::words`]: the width over 64, rounded up.
    #[must_use]
    pub fn words_per_row(&self) -> usize {
        self.words_per_row
    }

    /// Every row from `iy = 0` up.
    pub fn rows(&self) -> impl Iterator<Item = Row<'_>> + '_ {
        (0..self.spec.height()).filter_map(|iy| self.row(iy))
    }

    /// Number of occupied cells.
    #[must_use]
    pub fn occupied_count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// A 64-bit fingerprint of the grid, its spec and every cell: what a
    /// structure built from a grid keeps to tell later whether it is handed
    /// the same grid (unchanged) again. Grids that differ in a cell or in
    /// their spec differ here but by a chance of about 2⁻⁶⁴ (not against an
    /// adversary). One multiply per 64 cells: about 60 µs for 4 M cells.
    #[must_use]
    pub fn fingerprint(&self) -> u64 {
        const K: u64 = 0x9E37_79B9_7F4A_7C15;
        let s = &self.spec;
        let header = [
            s.width() as u64,
            s.height() as u64,
            s.resolution_m().to_bits(),
            s.origin().x.to_bits(),
            s.origin().y.to_bits(),
        ];
        let mix = |h: u64, w: u64| (h ^ w).wrapping_mul(K).rotate_left(29);
        let h = header.into_iter().chain(self.bits.iter().copied()).fold(K, mix);
        // A final avalanche, so that every input bit reaches every output bit.
        let h = (h ^ (h >> 33)).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h ^ (h >> 33)
    }

    /// Number of free cells.
    #[must_use]
    pub fn free_count(&self) -> usize {
        self.spec.cell_count() - self.occupied_count()
    }

    /// Every occupied cell, row by row.
    pub fn occupied_cells(&self) -> impl Iterator<Item = Cell> + '_ {
        self.rows()
            .enumerate()
            .flat_map(|(iy, row)| row.occupied_columns().map(move |ix| Cell { ix, iy }).collect::<Vec<_>>())
    }

    /// One flag per cell in row-major order, the inverse of [`OccupancyGrid::from_cells`].
    #[must_use]
    pub fn to_cells(&self) -> Vec<bool> {
        let w = self.spec.width();
        (0..self.spec.cell_count()).map(|i| self.is_occupied(Cell { ix: i % w, iy: i / w })).collect()
    }

    /// Pads every obstacle by `margin_m`: afterwards every cell touched by a point
    /// within `margin_m` of an occupied cell is occupied. A free cell becomes
    /// occupied when its centre lies within `margin_m + √2·resolution` of an
    /// occupied cell's centre, which covers the worst case of both points sitting
    /// in opposite corners of their cells. A margin of 0 changes nothing.
    pub fn dilate(&mut self, margin_m: Real) -> Result<(), GridError> {
        if !(margin_m.is_finite() && margin_m >= 0.0) {
            return Err(GridError::InvalidMargin(margin_m));
        }
        if margin_m == 0.0 {
            return Ok(());
        }
        let (w, h) = (self.spec.width(), self.spec.height());
        // Every cell is within a radius of w + h cells of any other: a margin
        // past that fills the grid (when anything is occupied), and is not
        // walked row by row.
        let radius_cells = margin_m / self.spec.resolution_m() + std::f64::consts::SQRT_2;
        if radius_cells >= (w + h) as Real {
            if self.occupied_count() > 0 {
                for iy in 0..h {
                    self.fill_span_signed(iy as i64, 0, w as i64 - 1);
                }
            }
            return Ok(());
        }
        let reach = radius_cells.floor() as i64;
        let half_widths: Vec<i64> = (-reach..=reach)
            .map(|dy| {
                let dy = dy as Real;
                (radius_cells * radius_cells - dy * dy).max(0.0).sqrt().floor() as i64
            })
            .collect();
        let source = self.clone();
        for (iy, row) in source.rows().enumerate() {
            for (start, end) in row.occupied_runs() {
                for (k, dx) in half_widths.iter().enumerate() {
                    let ty = iy as i64 + k as i64 - reach;
                    self.fill_span_signed(ty, start as i64 - dx, end as i64 + dx);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::Point2;
    use proptest::prelude::*;

    fn spec(w: usize, h: usize) -> GridSpec {
        GridSpec::new(Point2::new(0.0, 0.0), 1.0, w, h).unwrap()
    }

    #[test]
    fn with_origin_moves_the_grid_and_keeps_its_cells() {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.5, 70, 3).unwrap());
        grid.set(Cell { ix: 65, iy: 2 }, true);
        let moved = grid.clone().with_origin(Point2::new(-10.0, 4.0)).unwrap();
        assert_eq!(moved.to_cells(), grid.to_cells());
        assert_eq!(moved.spec().origin(), Point2::new(-10.0, 4.0));
        assert_eq!(moved.spec().cell_of(Point2::new(-10.0 + 65.2 * 0.5, 5.1)), Some(Cell { ix: 65, iy: 2 }));
        assert!(matches!(grid.with_origin(Point2::new(f64::NAN, 0.0)), Err(GridError::InvalidOrigin { .. })));
    }

    proptest! {
        #[test]
        fn fill_span_matches_cell_by_cell(w in 1..200_usize, a in -10..210_i64, b in -10..210_i64) {
            let mut fast = OccupancyGrid::new_free(spec(w, 1));
            fast.fill_span_signed(0, a, b);
            let mut slow = OccupancyGrid::new_free(spec(w, 1));
            for ix in a..=b {
                slow.occupy_signed(ix, 0);
            }
            prop_assert_eq!(&fast, &slow);
            let expected = (a.max(0)..=b.min(w as i64 - 1)).count();
            prop_assert_eq!(fast.occupied_count(), expected);
        }

        #[test]
        fn cells_round_trip(w in 0..90_usize, h in 0..20_usize, seed in any::<u64>()) {
            let s = spec(w, h);
            let flags: Vec<bool> = (0..s.cell_count()).map(|i| (seed.rotate_left(i as u32 % 64) ^ i as u64).is_multiple_of(3)).collect();
            let g = OccupancyGrid::from_cells(s, &flags).unwrap();
            prop_assert_eq!(g.to_cells(), flags.clone());
            prop_assert_eq!(g.occupied_count(), flags.iter().filter(|f| **f).count());
            prop_assert_eq!(g.occupied_cells().count(), g.occupied_count());
        }

        #[test]
        fn dilation_matches_brute_force(
            cells in proptest::collection::vec((0..30_i64, 0..30_i64), 0..6),
            margin in prop_oneof![0.0..3.0_f64, 30.0..70.0_f64],
        ) {
            let s = spec(30, 30);
            let mut g = OccupancyGrid::new_free(s);
            for &(x, y) in &cells {
                g.occupy_signed(x, y);
            }
            let original = g.clone();
            g.dilate(margin).unwrap();
            let r = margin + std::f64::consts::SQRT_2;
            for y in 0..30_i64 {
                for x in 0..30_i64 {
                    let near = cells.iter().any(|&(cx, cy)| (((cx - x).pow(2) + (cy - y).pow(2)) as f64).sqrt() <= r);
                    let expect = if margin == 0.0 { original.get_signed(x, y).unwrap() } else { near };
                    prop_assert_eq!(g.get_signed(x, y).unwrap(), expect, "cell ({}, {})", x, y);
                }
            }
        }
    }

    #[test]
    fn the_fingerprint_tells_every_cell_and_the_spec() {
        let mut g = OccupancyGrid::new_free(spec(70, 3));
        let mut seen = vec![g.fingerprint()];
        for (x, y) in [(0, 0), (69, 0), (63, 1), (64, 1), (5, 2)] {
            g.occupy_signed(x, y);
            seen.push(g.fingerprint());
        }
        let shifted = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.5, 0.0), 1.0, 70, 3).unwrap());
        let finer = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.5, 70, 3).unwrap());
        let other_shape = OccupancyGrid::new_free(spec(3, 70));
        seen.extend([shifted.fingerprint(), finer.fingerprint(), other_shape.fingerprint()]);
        let mut unique = seen.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), seen.len(), "{seen:x?}");
        assert_eq!(g.clone().fingerprint(), g.fingerprint());
    }

    #[test]
    fn outside_counts_as_occupied_and_edges_are_safe() {
        let mut g = OccupancyGrid::new_free(spec(3, 2));
        assert!(g.is_occupied(Cell { ix: 3, iy: 0 }));
        assert_eq!(g.get_signed(-1, 0), None);
        assert_eq!(g.get(Cell { ix: 3, iy: 0 }), None);
        assert_eq!(g.get(Cell { ix: 2, iy: 1 }), Some(false));
        g.set(Cell { ix: 99, iy: 99 }, true);
        assert_eq!(g.occupied_count(), 0);
        assert_eq!(g.free_count(), 6);
        assert!(g.row(2).is_none());
        assert!(matches!(g.dilate(-1.0), Err(GridError::InvalidMargin(_))));
        // Margins past the grid's extent fill it at once, however large.
        for margin in [40.0, 1e7, 1e300, f64::MAX] {
            let mut one = OccupancyGrid::new_free(spec(20, 10));
            one.occupy_signed(3, 4);
            one.dilate(margin).unwrap();
            assert_eq!(one.free_count(), 0, "margin {margin}");
            let mut none = OccupancyGrid::new_free(spec(20, 10));
            none.dilate(margin).unwrap();
            assert_eq!(none.occupied_count(), 0, "margin {margin}");
        }
        let mut empty = OccupancyGrid::new_free(spec(0, 0));
        empty.fill_span_signed(0, 0, 10);
        empty.dilate(1.0).unwrap();
        assert_eq!(empty.occupied_count(), 0);
        assert!(OccupancyGrid::from_cells(spec(2, 2), &[true]).is_err());
    }

    #[test]
    fn runs_are_maximal() {
        let mut g = OccupancyGrid::new_free(spec(130, 1));
        g.fill_span_signed(0, 3, 70);
        g.fill_span_signed(0, 72, 72);
        g.fill_span_signed(0, 127, 129);
        assert_eq!(g.row(0).unwrap().occupied_runs(), vec![(3, 70), (72, 72), (127, 129)]);
    }
}
