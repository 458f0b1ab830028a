//! Obstacle identity: each occupied cell belongs to the obstacle that is its
//! 8-connected component of occupied cells. Components are found over runs of
//! occupied cells (a union–find over runs, not cells), then written out row by
//! row in parallel.

use crate::edt::{NONE, Sites};
use crate::rect::Rect;
use kinopath_grid::OccupancyGrid;
use rayon::prelude::*;
use std::collections::HashMap;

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

/// The root of `i` in a union–find forest, halving the path on the way.
pub(crate) fn find(parent: &mut [u32], mut i: u32) -> u32 {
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

/// The most cells a local relabelling floods about a group of removed
/// cells, per cell of the group (plus a fixed allowance), before it gives up
/// and the caller labels the whole grid.
const LOOK_PER_CELL: usize = 64;
const LOOK_BASE: usize = 4096;

/// The 8-neighbours of `(x, y)` on a `w × h` grid.
fn around(x: usize, y: usize, w: usize, h: usize) -> impl Iterator<Item = (usize, usize)> {
    (y.saturating_sub(1)..=(y + 1).min(h - 1))
        .flat_map(move |ny| (x.saturating_sub(1)..=(x + 1).min(w - 1)).map(move |nx| (nx, ny)))
        .filter(move |&n| n != (x, y))
}

/// Cells not yet put in a group: a flat map of their bounds where that is
/// small beside them (an edit in one place), else a sorted list (cells
/// spread far apart).
enum Waiting {
    Map(Rect, Vec<bool>),
    Sorted(Vec<((usize, usize), bool)>),
}

impl Waiting {
    fn of(cells: &[(usize, usize)]) -> Self {
        let bounds = Rect::of(cells.iter().copied());
        if bounds.area() <= LOOK_PER_CELL * cells.len() + LOOK_BASE {
            let mut map = vec![false; bounds.area()];
            for &(x, y) in cells {
                map[bounds.index(x, y)] = true;
            }
            Waiting::Map(bounds, map)
        } else {
            let mut sorted: Vec<((usize, usize), bool)> = cells.iter().map(|&(x, y)| ((y, x), true)).collect();
            sorted.sort_unstable();
            sorted.dedup();
            Waiting::Sorted(sorted)
        }
    }

    /// Whether `(x, y)` was waiting; it is not any more.
    fn take(&mut self, x: usize, y: usize) -> bool {
        let slot = match self {
            Waiting::Map(bounds, map) => {
                if !bounds.holds(x, y) {
                    return false;
                }
                &mut map[bounds.index(x, y)]
            }
            Waiting::Sorted(sorted) => match sorted.binary_search_by_key(&(y, x), |c| c.0) {
                Ok(i) => &mut sorted[i].1,
                Err(_) => return false,
            },
        };
        std::mem::replace(slot, false)
    }
}

/// The 8-connected groups of `cells` on a `w × h` grid.
fn groups(cells: impl Iterator<Item = (usize, usize)>, w: usize, h: usize) -> Vec<Vec<(usize, usize)>> {
    let cells: Vec<(usize, usize)> = cells.collect();
    if cells.is_empty() {
        return Vec::new();
    }
    let mut waiting = Waiting::of(&cells);
    let mut groups = Vec::new();
    for &first in &cells {
        if !waiting.take(first.0, first.1) {
            continue;
        }
        let (mut stack, mut group) = (vec![first], Vec::new());
        while let Some((x, y)) = stack.pop() {
            group.push((x, y));
            stack.extend(around(x, y, w, h).filter(|&(nx, ny)| waiting.take(nx, ny)));
        }
        groups.push(group);
    }
    groups
}

/// Brings `cell_labels` (one label per obstacle, read on occupied cells
/// only) from grid `old` to grid `new` of one size, which differ in
/// `changed` (and nowhere else), by looking only about the changed cells:
/// cells added to one obstacle take its label, cells added apart from any
/// take a fresh one (`next_label` on), and an obstacle that lost cells
/// keeps its label where what is left of it still hangs together about
/// them; obstacles that added cells join take one label. Returns the
/// change in the number of obstacles and the labels of obstacles that were
/// joined, or `None` when the edit may have split an obstacle, or joined
/// ones too large to relabel cheaply (then the labels are left part-way
/// and the caller labels the grid afresh).
pub(crate) fn relabel_around(
    old: Sites<'_>,
    new: Sites<'_>,
    changed: &[(usize, usize)],
    cell_labels: &mut [u32],
    next_label: &mut u32,
) -> Option<(isize, Vec<u32>)> {
    let gone = removals_leave_obstacles_whole(old, new, changed)?;
    let (delta, joined) = label_additions(old, new, changed, cell_labels, next_label)?;
    Some((delta - gone, joined))
}

/// The number of obstacles `changed` took away whole, or `None` when it may
/// have split one. Each 8-connected group of removed cells lay in one
/// obstacle. What is left of that obstacle next to the group (its ring) must
/// hang together about it; then any path that crossed the group goes round
/// it, and the obstacle is still whole. A group with no ring was a whole
/// obstacle.
fn removals_leave_obstacles_whole(old: Sites<'_>, new: Sites<'_>, changed: &[(usize, usize)]) -> Option<isize> {
    let (w, h) = (new.width, new.height);
    // Occupied before and after: what neither the removal nor the addition touched.
    let kept = |x: usize, y: usize| old.has(x, y) && new.has(x, y);
    let mut delta = 0isize;
    for group in groups(changed.iter().copied().filter(|&(x, y)| old.has(x, y)), w, h) {
        let bounds = Rect::of(group.iter().copied()).grown(2, w, h);
        if bounds.area() > LOOK_PER_CELL * group.len() + LOOK_BASE {
            return None;
        }
        let mut in_ring = vec![false; bounds.area()];
        let mut ring = Vec::new();
        for &(x, y) in &group {
            for (nx, ny) in around(x, y, w, h) {
                let i = bounds.index(nx, ny);
                if kept(nx, ny) && !in_ring[i] {
                    in_ring[i] = true;
                    ring.push((nx, ny));
                }
            }
        }
        let Some(&start) = ring.first() else {
            delta += 1;
            continue;
        };
        // A flood from one cell of the ring, within the bounds, must reach the rest.
        let mut reached = vec![false; bounds.area()];
        reached[bounds.index(start.0, start.1)] = true;
        let (mut stack, mut found) = (vec![start], 1);
        while let Some((x, y)) = stack.pop() {
            for (nx, ny) in around(x, y, w, h).filter(|&(nx, ny)| bounds.holds(nx, ny)) {
                let i = bounds.index(nx, ny);
                if !reached[i] && kept(nx, ny) {
                    reached[i] = true;
                    found += usize::from(in_ring[i]);
                    stack.push((nx, ny));
                }
            }
        }
        if found < ring.len() {
            return None;
        }
    }
    Some(delta)
}

/// The root of label `l` among `parent`'s joins.
fn root(parent: &HashMap<u32, u32>, mut l: u32) -> u32 {
    while let Some(&p) = parent.get(&l).filter(|&&p| p != l) {
        l = p;
    }
    l
}

/// Labels the cells `changed` added: each 8-connected group touching no
/// kept cell is a new obstacle; one touching one obstacle joins it; one
/// touching several joins them into one, under one of their labels. Returns
/// the change in the number of obstacles and the labels of the obstacles
/// joined, or `None` when fresh labels ran out or a join is too large to
/// relabel cheaply.
fn label_additions(
    old: Sites<'_>,
    new: Sites<'_>,
    changed: &[(usize, usize)],
    cell_labels: &mut [u32],
    next_label: &mut u32,
) -> Option<(isize, Vec<u32>)> {
    let (w, h) = (new.width, new.height);
    let kept = |x: usize, y: usize| old.has(x, y) && new.has(x, y);
    let mut delta = 0isize;
    let added = groups(changed.iter().copied().filter(|&(x, y)| new.has(x, y)), w, h);
    let mut parent: HashMap<u32, u32> = HashMap::new();
    let mut some_cell: HashMap<u32, (usize, usize)> = HashMap::new();
    let mut touched_by: Vec<Option<u32>> = Vec::with_capacity(added.len());
    for group in &added {
        let mut first: Option<u32> = None;
        for &(x, y) in group {
            for (nx, ny) in around(x, y, w, h).filter(|&(nx, ny)| kept(nx, ny)) {
                let label = cell_labels[ny * w + nx];
                some_cell.entry(label).or_insert((nx, ny));
                let (a, b) = (root(&parent, first.unwrap_or(label)), root(&parent, label));
                if a != b {
                    // Two obstacles become one.
                    parent.insert(a.max(b), a.min(b));
                    delta -= 1;
                }
                first.get_or_insert(label);
            }
        }
        touched_by.push(first);
    }
    for (group, touched) in added.into_iter().zip(touched_by) {
        let label = match touched {
            Some(label) => root(&parent, label),
            // Fresh labels run out only after some 4·10⁹ new obstacles.
            None if *next_label < NONE - 1 => {
                delta += 1;
                *next_label += 1;
                *next_label - 1
            }
            None => return None,
        };
        for (x, y) in group {
            cell_labels[y * w + x] = label;
        }
    }
    // The kept cells of each obstacle joined to another take the label of
    // the one they joined, by a flood from a cell of theirs; an obstacle too
    // large to flood cheaply sends the caller to label the grid afresh.
    let mut joined: Vec<u32> = Vec::new();
    let mut budget = w * h / 8;
    let merged: Vec<u32> = parent.keys().copied().filter(|&l| root(&parent, l) != l).collect();
    for l in merged {
        let to = root(&parent, l);
        joined.push(to);
        let start = some_cell[&l];
        cell_labels[start.1 * w + start.0] = to;
        let mut stack = vec![start];
        while let Some((x, y)) = stack.pop() {
            budget = budget.checked_sub(1)?;
            for (nx, ny) in around(x, y, w, h) {
                if kept(nx, ny) && cell_labels[ny * w + nx] == l {
                    cell_labels[ny * w + nx] = to;
                    stack.push((nx, ny));
                }
            }
        }
    }
    joined.sort_unstable();
    joined.dedup();
    Some((delta, joined))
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
