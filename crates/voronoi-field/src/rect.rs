//! A rectangle of grid cells, for the update's bounds about changed cells.

/// A rectangle of cells, `x0..=x1` by `y0..=y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl Rect {
    /// The one cell `(x, y)`.
    pub fn cell(x: usize, y: usize) -> Self {
        Rect { x0: x, y0: y, x1: x, y1: y }
    }

    /// The smallest rectangle holding `cells` (at least one).
    pub fn of(cells: impl Iterator<Item = (usize, usize)>) -> Self {
        cells.fold(Rect { x0: usize::MAX, y0: usize::MAX, x1: 0, y1: 0 }, |r, (x, y)| r.union(Rect::cell(x, y)))
    }

    /// The smallest rectangle holding both.
    pub fn union(self, o: Self) -> Self {
        Rect { x0: self.x0.min(o.x0), y0: self.y0.min(o.y0), x1: self.x1.max(o.x1), y1: self.y1.max(o.y1) }
    }

    /// Grown by `by` cells on every side, within a `w × h` grid.
    pub fn grown(self, by: usize, w: usize, h: usize) -> Self {
        Rect {
            x0: self.x0.saturating_sub(by),
            y0: self.y0.saturating_sub(by),
            x1: (self.x1 + by).min(w - 1),
            y1: (self.y1 + by).min(h - 1),
        }
    }

    /// The number of cells.
    pub fn area(self) -> usize {
        (self.x1 - self.x0 + 1) * (self.y1 - self.y0 + 1)
    }

    /// Whether cell `(x, y)` is inside.
    pub fn holds(self, x: usize, y: usize) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }

    /// The row-major index of cell `(x, y)` within the rectangle.
    pub fn index(self, x: usize, y: usize) -> usize {
        (y - self.y0) * (self.x1 - self.x0 + 1) + (x - self.x0)
    }

    /// Distance between the nearest cells of two rectangles, in cells.
    pub fn gap(self, o: Self) -> f64 {
        let gap =
            |lo: usize, hi: usize, o_lo: usize, o_hi: usize| (o_lo.saturating_sub(hi) + lo.saturating_sub(o_hi)) as f64;
        let (dx, dy) = (gap(self.x0, self.x1, o.x0, o.x1), gap(self.y0, self.y1, o.y0, o.y1));
        (dx * dx + dy * dy).sqrt()
    }
}
