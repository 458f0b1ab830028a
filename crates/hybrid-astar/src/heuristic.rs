//! Shortest 8-connected grid distances by Dijkstra, with or without corner
//! cutting: the plain holonomic distance on a grid, which the Moving AI
//! benchmark's optimal lengths check. The search's own 2-D heuristic is
//! [`crate::obstacle_heuristic`].

use kinopath_vehicle_model::Real;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Whether a diagonal step may pass between two blocked cells' corners.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornerRule {
    /// A diagonal step needs only its target free.
    CutCorners,
    /// A diagonal step needs both cells beside it free too (Moving AI's rule).
    NoCornerCutting,
}

/// Total order for distances in the heap; NaN never enters (all costs are
/// sums of positive finite steps).
#[derive(Clone, Copy, PartialEq)]
struct Entry(Real, u32);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed, for a min-heap; ties by index keep the order deterministic.
        other.0.total_cmp(&self.0).then_with(|| other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The eight moves and their lengths in cells.
const STEPS: [(i64, i64, Real); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

/// Shortest 8-connected distances (in cells) from `source` to every cell of a
/// `width × height` grid whose `blocked` cells cannot be entered; unreachable
/// cells and blocked ones are infinite. A blocked source gives all infinite.
#[must_use]
pub fn grid_distances(blocked: &[bool], width: usize, height: usize, source: usize, corners: CornerRule) -> Vec<Real> {
    let mut dist = vec![Real::INFINITY; width * height];
    if source >= dist.len() || blocked[source] {
        return dist;
    }
    let mut heap = BinaryHeap::new();
    dist[source] = 0.0;
    heap.push(Entry(0.0, source as u32));
    let (w, h) = (width as i64, height as i64);
    while let Some(Entry(d, i)) = heap.pop() {
        let i = i as usize;
        if d > dist[i] {
            continue;
        }
        let (x, y) = ((i % width) as i64, (i / width) as i64);
        for &(dx, dy, cost) in &STEPS {
            let (nx, ny) = (x + dx, y + dy);
            if nx < 0 || ny < 0 || nx >= w || ny >= h {
                continue;
            }
            let j = (ny * w + nx) as usize;
            if blocked[j] {
                continue;
            }
            if corners == CornerRule::NoCornerCutting && dx != 0 && dy != 0 {
                let side_a = (y * w + nx) as usize;
                let side_b = (ny * w + x) as usize;
                if blocked[side_a] || blocked[side_b] {
                    continue;
                }
            }
            let nd = d + cost;
            if nd < dist[j] {
                dist[j] = nd;
                heap.push(Entry(nd, j as u32));
            }
        }
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octile_distances_in_open_space() {
        let d = grid_distances(&[false; 25], 5, 5, 0, CornerRule::CutCorners);
        assert_eq!(d[4], 4.0);
        assert!((d[24] - 4.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
        assert!((d[2 * 5 + 4] - (2.0 + 2.0 * std::f64::consts::SQRT_2)).abs() < 1e-12);
    }

    #[test]
    fn corner_rule_matters_between_diagonal_blocks() {
        // . #
        // # .
        let blocked = [false, true, true, false];
        let cut = grid_distances(&blocked, 2, 2, 0, CornerRule::CutCorners);
        let no_cut = grid_distances(&blocked, 2, 2, 0, CornerRule::NoCornerCutting);
        assert!((cut[3] - std::f64::consts::SQRT_2).abs() < 1e-12);
        assert!(no_cut[3].is_infinite());
        assert!(grid_distances(&blocked, 2, 2, 1, CornerRule::CutCorners).iter().all(|d| d.is_infinite()));
    }
}
