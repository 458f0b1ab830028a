//! Bresenham's line algorithm as the paper describes it: one coordinate steps by
//! one cell each iteration, the other steps when the integer error term, shifted
//! by −0.5 and scaled by 2·Δ so it stays an integer, turns positive.

/// The cells of the Bresenham line between two cells, both included.
///
/// A line is always traced from its lexicographically smaller end, so the set
/// of cells is the same whichever end the caller names first (plain Bresenham
/// breaks ties by direction of travel and would differ).
#[must_use]
pub fn bresenham_line(a: (i64, i64), b: (i64, i64)) -> BresenhamLine {
    let (from, to) = if a <= b { (a, b) } else { (b, a) };
    BresenhamLine::new(from, to)
}

/// Iterator over the cells of a Bresenham line, from its first end to its last.
#[derive(Clone, Debug)]
pub struct BresenhamLine {
    x: i64,
    y: i64,
    step_major: (i64, i64),
    step_minor: (i64, i64),
    d_major: i64,
    d_minor: i64,
    error: i64,
    remaining: i64,
}

impl BresenhamLine {
    fn new(from: (i64, i64), to: (i64, i64)) -> Self {
        let dx = (to.0 - from.0).abs();
        let dy = (to.1 - from.1).abs();
        let sx = (to.0 - from.0).signum();
        let sy = (to.1 - from.1).signum();
        let (step_major, step_minor, d_major, d_minor) =
            if dx >= dy { ((sx, 0), (0, sy), dx, dy) } else { ((0, sy), (sx, 0), dy, dx) };
        // The true error e = d_minor/d_major − 0.5 after the first step, times 2·d_major.
        Self {
            x: from.0,
            y: from.1,
            step_major,
            step_minor,
            d_major,
            d_minor,
            error: 2 * d_minor - d_major,
            remaining: d_major + 1,
        }
    }
}

impl Iterator for BresenhamLine {
    type Item = (i64, i64);

    fn next(&mut self) -> Option<(i64, i64)> {
        if self.remaining == 0 {
            return None;
        }
        let here = (self.x, self.y);
        self.remaining -= 1;
        if self.error > 0 {
            self.x += self.step_minor.0;
            self.y += self.step_minor.1;
            self.error -= 2 * self.d_major;
        }
        self.error += 2 * self.d_minor;
        self.x += self.step_major.0;
        self.y += self.step_major.1;
        Some(here)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.remaining as usize;
        (n, Some(n))
    }
}

impl ExactSizeIterator for BresenhamLine {}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    fn end() -> impl Strategy<Value = (i64, i64)> {
        (-60..60_i64, -60..60_i64)
    }

    proptest! {
        #[test]
        fn line_is_eight_connected_with_both_ends(a in end(), b in end()) {
            let cells: Vec<_> = bresenham_line(a, b).collect();
            prop_assert!(cells.contains(&a) && cells.contains(&b));
            for w in cells.windows(2) {
                let (dx, dy) = ((w[1].0 - w[0].0).abs(), (w[1].1 - w[0].1).abs());
                prop_assert!(dx <= 1 && dy <= 1 && dx + dy > 0, "{:?} -> {:?} is not an 8-neighbour step", w[0], w[1]);
            }
        }

        #[test]
        fn line_has_chebyshev_length_plus_one(a in end(), b in end()) {
            let n = bresenham_line(a, b).count() as i64;
            prop_assert_eq!(n, (b.0 - a.0).abs().max((b.1 - a.1).abs()) + 1);
            let distinct: BTreeSet<_> = bresenham_line(a, b).collect();
            prop_assert_eq!(distinct.len() as i64, n);
        }

        #[test]
        fn same_set_from_either_end(a in end(), b in end()) {
            let ab: BTreeSet<_> = bresenham_line(a, b).collect();
            let ba: BTreeSet<_> = bresenham_line(b, a).collect();
            prop_assert_eq!(ab, ba);
        }

        #[test]
        fn each_cell_is_the_nearest_to_the_ideal_line(a in end(), b in end()) {
            // Along the major axis, the chosen minor coordinate is within half a
            // cell of the true line (ties may go either way).
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            for (x, y) in bresenham_line(a, b) {
                if dx.abs() >= dy.abs() && dx != 0 {
                    let ideal = a.1 as f64 + dy as f64 * (x - a.0) as f64 / dx as f64;
                    prop_assert!((y as f64 - ideal).abs() <= 0.5 + 1e-12);
                } else if dy != 0 {
                    let ideal = a.0 as f64 + dx as f64 * (y - a.1) as f64 / dy as f64;
                    prop_assert!((x as f64 - ideal).abs() <= 0.5 + 1e-12);
                }
            }
        }
    }

    #[test]
    fn known_line() {
        let cells: Vec<_> = bresenham_line((0, 0), (5, 2)).collect();
        assert_eq!(cells, vec![(0, 0), (1, 0), (2, 1), (3, 1), (4, 2), (5, 2)]);
        assert_eq!(bresenham_line((3, 3), (3, 3)).collect::<Vec<_>>(), vec![(3, 3)]);
    }
}
