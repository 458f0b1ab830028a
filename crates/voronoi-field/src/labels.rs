//! Obstacle identity: each occupied cell belongs to the obstacle that is its
//! 8-connected component of occupied cells. Components are found over runs of
//! occupied cells (a union–find over runs, not cells), then written out row by
//! row in parallel.

use crate::edt::NONE;
use kinopath_grid::OccupancyGrid;
use rayon::prelude::*;

/// Obstacle labels (0-based, in order of first appearance scanning rows
/// upward), stored per run of occupied cells rather than per cell.
#[derive(Clone, Debug)]
pub(crate) struct Labels {
    /// Runs `[start, end]` of occupied columns in each row.
    runs: Vec<Vec<(u32, u32)>>,
    /// Id of each row's first run.
    first_id: Vec<usize>,
    /// Label of each run, by id.
    run_label: Vec<u32>,
    /// Number of obstacles.
    pub count: usize,
}

impl Labels {
    /// Writes each occupied cell's obstacle label into `per_cell` (row-major,
    /// `width` wide); free cells are left as they are (the field reads the
    /// labels only of occupied cells, the features).
    pub fn fill_cells(&self, width: usize, per_cell: &mut [u32]) {
        if width == 0 {
            return;
        }
        per_cell.par_chunks_mut(width).enumerate().for_each(|(y, row)| {
            for (i, &(a, b)) in self.runs[y].iter().enumerate() {
                row[a as usize..=b as usize].fill(self.run_label[self.first_id[y] + i]);
            }
        });
    }

    /// Whether `self` and `other`, the labels of two grids of one size, split
    /// the cells occupied in both into the same obstacles: no obstacle of
    /// one meets two of the other there (nothing joined or split). Runs of
    /// the two are walked side by side, row by row.
    pub fn same_partition(&self, other: &Self) -> bool {
        let (mut to_other, mut to_self) = (vec![NONE; self.count], vec![NONE; other.count]);
        for y in 0..self.runs.len().min(other.runs.len()) {
            let (a, b) = (&self.runs[y], &other.runs[y]);
            let (mut i, mut j) = (0, 0);
            while i < a.len() && j < b.len() {
                if a[i].0.max(b[j].0) <= a[i].1.min(b[j].1) {
                    let (la, lb) = (self.run_label[self.first_id[y] + i], other.run_label[other.first_id[y] + j]);
                    for (map, from, to) in [(&mut to_other, la, lb), (&mut to_self, lb, la)] {
                        match map[from as usize] {
                            NONE => map[from as usize] = to,
                            seen if seen != to => return false,
                            _ => {}
                        }
                    }
                }
                if a[i].1 < b[j].1 {
                    i += 1;
                } else {
                    j += 1;
                }
            }
        }
        true
    }

    /// The label of an occupied cell, [`NONE`] for a free one.
    #[cfg(test)]
    pub fn at(&self, x: usize, y: usize) -> u32 {
        let runs = &self.runs[y];
        let i = runs.partition_point(|&(_, end)| (end as usize) < x);
        match runs.get(i) {
            Some(&(start, _)) if start as usize <= x => self.run_label[self.first_id[y] + i],
            _ => NONE,
        }
    }
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        parent[i as usize] = parent[parent[i as usize] as usize];
        i = parent[i as usize];
    }
    i
}

pub(crate) fn label(grid: &OccupancyGrid) -> Labels {
    let h = grid.spec().height();
    let runs: Vec<Vec<(u32, u32)>> = (0..h)
        .into_par_iter()
        .map(|iy| {
            grid.row(iy)
                .map(|r| r.occupied_runs().into_iter().map(|(a, b)| (a as u32, b as u32)).collect())
                .unwrap_or_default()
        })
        .collect();
    // Run ids, row by row.
    let mut first_id = Vec::with_capacity(h + 1);
    let mut total = 0usize;
    for r in &runs {
        first_id.push(total);
        total += r.len();
    }
    first_id.push(total);
    let mut parent: Vec<u32> = (0..total as u32).collect();
    for y in 1..h {
        let (below, here) = (&runs[y - 1], &runs[y]);
        let mut j = 0;
        for (i, &(a, b)) in here.iter().enumerate() {
            // Runs below that touch [a − 1, b + 1] (8-connectivity).
            while j < below.len() && below[j].1 + 1 < a {
                j += 1;
            }
            let mut k = j;
            while k < below.len() && below[k].0 <= b + 1 {
                let (ra, rb) =
                    (find(&mut parent, (first_id[y] + i) as u32), find(&mut parent, (first_id[y - 1] + k) as u32));
                if ra != rb {
                    // The smaller id is the root, so labels follow scan order.
                    let (lo, hi) = (ra.min(rb), ra.max(rb));
                    parent[hi as usize] = lo;
                }
                k += 1;
            }
        }
    }
    // Dense labels in order of each component's first run.
    let mut dense = vec![NONE; total];
    let mut count = 0u32;
    let mut run_label = vec![0u32; total];
    for (id, out) in run_label.iter_mut().enumerate() {
        let root = find(&mut parent, id as u32) as usize;
        if dense[root] == NONE {
            dense[root] = count;
            count += 1;
        }
        *out = dense[root];
    }
    Labels { runs, first_id, run_label, count: count as usize }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_grid::{Cell, GridSpec};
    use kinopath_vehicle_model::Point2;
    use proptest::prelude::*;

    fn grid(w: usize, h: usize, cells: &[bool]) -> OccupancyGrid {
        OccupancyGrid::from_cells(GridSpec::new(Point2::new(0.0, 0.0), 1.0, w, h).unwrap(), cells).unwrap()
    }

    /// Flood fill, the obvious way.
    fn brute(w: usize, h: usize, cells: &[bool]) -> Vec<Option<usize>> {
        let mut out = vec![None; w * h];
        let mut next = 0;
        for start in 0..w * h {
            if !cells[start] || out[start].is_some() {
                continue;
            }
            let mut stack = vec![start];
            out[start] = Some(next);
            while let Some(c) = stack.pop() {
                let (x, y) = ((c % w) as i64, (c / w) as i64);
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                            let n = ny as usize * w + nx as usize;
                            if cells[n] && out[n].is_none() {
                                out[n] = Some(next);
                                stack.push(n);
                            }
                        }
                    }
                }
            }
            next += 1;
        }
        out
    }

    proptest! {
        #[test]
        fn labels_are_the_8_connected_components(w in 1..40_usize, h in 1..30_usize, seed in any::<u64>(), density in 0.0..0.7_f64) {
            let mut s = seed;
            let cells: Vec<bool> = (0..w * h).map(|_| { s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1); ((s >> 33) as f64 / (1u64 << 31) as f64) < density }).collect();
            let labels = label(&grid(w, h, &cells));
            let got: Vec<u32> = (0..w * h).map(|i| labels.at(i % w, i / w)).collect();
            let want = brute(w, h, &cells);
            prop_assert_eq!(labels.count, want.iter().flatten().max().map_or(0, |m| m + 1));
            // Same partition: labels agree up to renaming, and free cells have none.
            let mut map = std::collections::HashMap::new();
            for i in 0..w * h {
                match want[i] {
                    None => prop_assert_eq!(got[i], NONE),
                    Some(b) => {
                        let g = *map.entry(b).or_insert(got[i]);
                        prop_assert_eq!(g, got[i]);
                    }
                }
            }
            prop_assert_eq!(map.len(), labels.count);
            // Per cell: the label on occupied cells, free cells untouched.
            let untouched = u32::MAX - 1;
            let mut per_cell = vec![untouched; w * h];
            labels.fill_cells(w, &mut per_cell);
            for i in 0..w * h {
                prop_assert_eq!(per_cell[i], if cells[i] { got[i] } else { untouched });
            }
        }
    }

    #[test]
    fn diagonal_touch_joins_and_gap_separates() {
        // x . x
        // . x .
        // . . . x
        let mut g = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 1.0, 4, 3).unwrap());
        for (x, y) in [(0, 2), (2, 2), (1, 1), (3, 0)] {
            g.set(Cell { ix: x, iy: y }, true);
        }
        let l = label(&g);
        assert_eq!(l.count, 1 + 1);
        assert_eq!(l.at(0, 2), l.at(1, 1));
        assert_ne!(l.at(3, 0), l.at(1, 1));
        assert_eq!(l.at(1, 0), NONE);
    }
}
