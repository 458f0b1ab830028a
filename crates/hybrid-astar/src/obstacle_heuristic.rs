//! The obstacle heuristic: the least cost for the body's middle to reach the
//! goal's, around obstacles, charged as the search charges a metre (1 plus
//! the Voronoi penalty times the field), computed only as far as the search
//! asks.
//!
//! The reference point is the body's middle, not the rear axle: the disc of
//! the inscribed radius (half the width) about it lies inside the body, so
//! the middle can never come nearer an obstacle than that, whatever the
//! heading. Cells nearer are shut, and with them every gap narrower than the
//! vehicle: a gap a point or the rear axle could slip through does not lure
//! the search. (About the rear axle only the smallest of half the width and
//! the overhangs is certain, 0.15 m for a small robot, which lets the
//! heuristic through gaps the body cannot pass.)
//!
//! The cells are coarser than the map's, by as many map cells as keep a wall
//! whole: the shut band about any wall is at least the vehicle's width
//! across, so cells whose diagonal neighbours' farthest points are less than
//! that apart, `2√2 c < w − √2 r` for cells of side `c` on a map of
//! resolution `r`, cannot step across it. A coarse cell is open when any of
//! its map cells is (so no route the middle can take is ever shut), and its
//! cost per metre is the least over those. Moves go to the 16 neighbours
//! (the 8 and the knight's moves, whose two cells passed over must be open),
//! which overstate a straight distance by at most 2.7 %.
//!
//! Distances grow from the goal by A* towards the search's start (Silver's
//! "reverse resumable A*"): when the search asks for a cell not yet settled,
//! the A* is resumed until it is. A query's cost so grows with the region the
//! search visits, not the map, and a heuristic kept for a goal serves the
//! next query to it, from any start.

use crate::radix_heap::RadixHeap;
use kinopath_grid::OccupancyGrid;
use kinopath_vehicle_model::{Point2, Real};
use kinopath_voronoi_field::FieldConfig;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// What an obstacle heuristic is built from, besides the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleHeuristicParams {
    /// How near the reference point may come to an occupied cell centre, m:
    /// the vehicle's inscribed radius about it.
    pub clearance_m: Real,
    /// Map cells per side of a heuristic cell (≥ 1).
    pub factor: usize,
    /// ρ: extra cost per metre per unit of the Voronoi field.
    pub voronoi_penalty: Real,
}

impl ObstacleHeuristicParams {
    /// The largest factor that keeps every wall whole for a vehicle of
    /// `width_m` on a map of `resolution_m` (module docs), at least 1.
    #[must_use]
    pub fn wall_keeping_factor(width_m: Real, resolution_m: Real) -> usize {
        let cell_m = (width_m - std::f64::consts::SQRT_2 * resolution_m) / (2.0 * std::f64::consts::SQRT_2);
        // Just under the bound: a cell exactly at it could touch both sides.
        ((cell_m / resolution_m) * (1.0 - 1e-9)).floor().max(1.0) as usize
    }
}

/// The 16 moves: (dx, dy, length in cells) and, for a knight's move, the two
/// cells it passes over (as offsets).
const MOVES: [(i32, i32, f32); 16] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f32::consts::SQRT_2),
    (1, -1, std::f32::consts::SQRT_2),
    (-1, 1, std::f32::consts::SQRT_2),
    (-1, -1, std::f32::consts::SQRT_2),
    (2, 1, 2.236_068),
    (2, -1, 2.236_068),
    (-2, 1, 2.236_068),
    (-2, -1, 2.236_068),
    (1, 2, 2.236_068),
    (1, -2, 2.236_068),
    (-1, 2, 2.236_068),
    (-1, -2, 2.236_068),
];

/// The heuristic's cells over a map: which are open to the reference point
/// and what a metre costs in each. The same for every goal on that map.
#[derive(Clone, Debug)]
pub struct CostGrid {
    origin: Point2,
    cell_m: Real,
    width: usize,
    height: usize,
    /// Cost per metre of each cell, infinite where shut.
    cost_per_m: Vec<f32>,
    params: ObstacleHeuristicParams,
    /// The moves as index offsets, for cells two or more from the edge
    /// (where every move stays on the grid): the same moves in the same
    /// order, without the per-move bounds arithmetic.
    offsets: [isize; 16],
    /// The offsets of the two cells each knight's move passes over.
    passed: [(isize, isize); 16],
}

impl CostGrid {
    /// The cells of `grid` for `params`: `obstacle_distance_m` is each map
    /// cell's distance to the nearest occupied cell centre and `field` its
    /// Voronoi field value, row-major (empty: no Voronoi cost).
    #[must_use]
    pub fn new(
        grid: &OccupancyGrid,
        obstacle_distance_m: &[f32],
        field: &[f32],
        params: &ObstacleHeuristicParams,
    ) -> Self {
        let spec = grid.spec();
        let factor = params.factor.max(1);
        let (width, height) = (spec.width().div_ceil(factor), spec.height().div_ceil(factor));
        // A point of a map cell is within half a diagonal of its centre.
        let too_close = (params.clearance_m - 0.5 * spec.resolution_m() * std::f64::consts::SQRT_2) as f32;
        let rho = params.voronoi_penalty as f32;
        let mut cost_per_m = vec![f32::INFINITY; width * height];
        // Each row of cells takes the least over its own map rows, in the
        // same order on any number of threads.
        cost_per_m.par_chunks_mut(width.max(1)).enumerate().for_each(|(cy, coarse_row)| {
            for iy in cy * factor..((cy + 1) * factor).min(spec.height()) {
                let Some(row) = grid.row(iy) else { continue };
                let at = iy * spec.width();
                let distances = obstacle_distance_m.get(at..at + spec.width());
                let values = field.get(at..at + spec.width());
                for (cx, slot) in coarse_row.iter_mut().enumerate() {
                    for ix in cx * factor..((cx + 1) * factor).min(spec.width()) {
                        let open = !row.is_occupied(ix) && distances.is_none_or(|d| d[ix] >= too_close);
                        if open {
                            *slot = slot.min(1.0 + rho * values.map_or(0.0, |v| v[ix]));
                        }
                    }
                }
            }
        });
        let row = width as isize;
        let offsets = MOVES.map(|(dx, dy, _)| dy as isize * row + dx as isize);
        let passed = MOVES.map(|(dx, dy, _)| {
            let a = (dy / 2) as isize * row + (dx / 2) as isize;
            let b = (dy - dy / 2) as isize * row + (dx - dx / 2) as isize;
            (a, b)
        });
        Self {
            origin: spec.origin(),
            cell_m: spec.resolution_m() * factor as Real,
            width,
            height,
            cost_per_m,
            params: *params,
            offsets,
            passed,
        }
    }

    /// What the cells were made for.
    #[must_use]
    pub fn params(&self) -> &ObstacleHeuristicParams {
        &self.params
    }

    /// The side of a cell, m.
    #[must_use]
    pub fn cell_m(&self) -> Real {
        self.cell_m
    }

    fn cell_xy(&self, p: Point2) -> Option<(i32, i32)> {
        let (u, v) = ((p.x - self.origin.x) / self.cell_m, (p.y - self.origin.y) / self.cell_m);
        (u >= 0.0 && v >= 0.0 && (u as usize) < self.width && (v as usize) < self.height)
            .then_some((u as i32, v as i32))
    }

    fn index_of(&self, p: Point2) -> Option<usize> {
        self.cell_xy(p).map(|(x, y)| y as usize * self.width + x as usize)
    }
}

/// The straight distance, in cells, from cell `(x, y)` to `toward`.
fn estimate_at(x: i32, y: i32, toward: (i32, i32)) -> f32 {
    (x as f32 - toward.0 as f32).hypot(y as f32 - toward.1 as f32)
}

/// Least costs from a goal point to the points of a grid, grown on demand.
#[derive(Clone, Debug)]
pub struct ObstacleHeuristic {
    cells: Arc<CostGrid>,
    /// Least cost from the goal's cell in cells' lengths, infinite until known.
    g: Vec<f32>,
    /// Whether a cell's `g` is final.
    settled: Vec<bool>,
    /// Cells by their A* priority: the estimate heads for `toward` and is
    /// consistent (no move costs less than its straight length), so every
    /// priority queued is at least the last one taken out.
    open: RadixHeap,
    /// The cell the A* heads for.
    toward: (i32, i32),
    source: Option<usize>,
    /// Cells settled so far.
    settled_count: usize,
}

impl ObstacleHeuristic {
    /// The heuristic of `goal` over `cells`; the A* first heads for `toward`.
    #[must_use]
    pub fn new(cells: Arc<CostGrid>, goal: Point2, toward: Point2) -> Self {
        let n = cells.width * cells.height;
        let mut heuristic = Self {
            g: vec![f32::INFINITY; n],
            settled: vec![false; n],
            open: RadixHeap::new(),
            toward: cells.cell_xy(toward).unwrap_or((0, 0)),
            source: None,
            settled_count: 0,
            cells,
        };
        if let Some(source) = heuristic.cells.index_of(goal)
            && heuristic.cells.cost_per_m[source].is_finite()
        {
            heuristic.g[source] = 0.0;
            heuristic.source = Some(source);
            let f = heuristic.estimate(source);
            heuristic.open.push(f, source as u32);
        }
        heuristic
    }

    /// The cells it grows over.
    #[must_use]
    pub fn cells(&self) -> &Arc<CostGrid> {
        &self.cells
    }

    /// The goal's cell, when it is open.
    fn source(&self) -> Option<usize> {
        self.source
    }

    /// The straight distance, in cells, from `cell` to the cell the A* heads
    /// for: no move costs less per cell's length than 1.
    fn estimate(&self, cell: usize) -> f32 {
        estimate_at((cell % self.cells.width) as i32, (cell / self.cells.width) as i32, self.toward)
    }

    /// Heads the A* for `toward` from now on (a new query from another start).
    pub fn head_for(&mut self, toward: Point2) {
        let Some(xy) = self.cells.cell_xy(toward) else { return };
        if xy == self.toward {
            return;
        }
        self.toward = xy;
        for (_, cell) in self.open.drain() {
            let i = cell as usize;
            if !self.settled[i] {
                self.open.push(self.g[i] + self.estimate(i), cell);
            }
        }
    }

    /// Settles cells until `target` is (or nothing is left open).
    fn settle(&mut self, target: usize) {
        if self.settled[target] {
            return;
        }
        let cells = Arc::clone(&self.cells);
        let (w, h) = (cells.width as i32, cells.height as i32);
        let costs = &cells.cost_per_m;
        let (offsets, passed) = (&cells.offsets, &cells.passed);
        while !self.settled[target] {
            let Some((_, cell)) = self.open.pop() else { return };
            let i = cell as usize;
            // A cell's first entry out is its cheapest (its estimate is
            // fixed); the others are stale.
            if self.settled[i] {
                continue;
            }
            let g = self.g[i];
            self.settled[i] = true;
            self.settled_count += 1;
            let (x, y) = ((i % cells.width) as i32, (i / cells.width) as i32);
            let here = costs[i];
            let inside = x >= 2 && y >= 2 && x < w - 2 && y < h - 2;
            for (m, &(dx, dy, length)) in MOVES.iter().enumerate() {
                let (nx, ny) = (x + dx, y + dy);
                let j = if inside {
                    i.wrapping_add_signed(offsets[m])
                } else {
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    (ny * w + nx) as usize
                };
                let there = costs[j];
                if !there.is_finite() {
                    continue;
                }
                // Most moves reach a cell already as cheap: that test first,
                // then the cheaper ones' (a settled cell keeps its cost).
                let ng = g + length * 0.5 * (here + there);
                if ng >= self.g[j] || self.settled[j] {
                    continue;
                }
                // A knight's move passes over two cells, which must be open.
                if dx.abs() + dy.abs() == 3 {
                    let (a, b) = passed[m];
                    if !(costs[i.wrapping_add_signed(a)].is_finite() && costs[i.wrapping_add_signed(b)].is_finite()) {
                        continue;
                    }
                }
                self.g[j] = ng;
                // `estimate(j)`, from the coordinates at hand.
                self.open.push(ng + estimate_at(nx, ny, self.toward), j as u32);
            }
        }
    }

    /// The least cost from `point` to the goal, m-equivalent, less a cell's
    /// diagonal (the point and the goal may each sit anywhere in their
    /// cells); infinite where the goal cannot be reached, or `point` is off
    /// the grid or in a shut cell.
    pub fn cost_m(&mut self, point: Point2) -> Real {
        let Some(i) = self.cells.index_of(point) else { return Real::INFINITY };
        if !self.cells.cost_per_m[i].is_finite() {
            return Real::INFINITY;
        }
        self.settle(i);
        let g = self.g[i];
        if !g.is_finite() {
            return Real::INFINITY;
        }
        let cell_m = self.cells.cell_m;
        (Real::from(g) * cell_m - std::f64::consts::SQRT_2 * cell_m).max(0.0)
    }

    /// Cells settled so far (work done, for statistics).
    #[must_use]
    pub fn settled(&self) -> usize {
        self.settled_count
    }

    /// Whether the goal lies in an open cell on the grid.
    #[must_use]
    pub fn goal_is_open(&self) -> bool {
        self.source().is_some()
    }

    /// Whether this heuristic grows from `goal`'s cell over `cells`.
    fn serves(&self, cells: &Arc<CostGrid>, goal: Point2) -> bool {
        Arc::ptr_eq(&self.cells, cells)
            && self.cells.index_of(goal).is_some_and(|i| {
                self.source == Some(i) || self.source.is_none() && !self.cells.cost_per_m[i].is_finite()
            })
    }
}

/// What a cache's cells were made from besides their parameters: the grid,
/// by its fingerprint, and the configuration of its field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellsSource {
    /// [`kinopath_grid::OccupancyGrid::fingerprint`] of the grid.
    pub grid_fingerprint: u64,
    /// The configuration the grid's field was built with.
    pub field: FieldConfig,
}

/// Obstacle heuristics kept between queries: the cells once, and the last
/// few goals' heuristics, so that a query to a goal planned to before grows
/// the costs it has rather than starting again. Queries of another grid, a
/// changed one, another field configuration or other parameters make new
/// cells (and drop the goals), so a cache is never stale; it serves best
/// the queries of one map and vehicle (a `Planner` keeps one per map).
#[derive(Debug, Default)]
pub struct HeuristicCache {
    cells: Mutex<Option<(CellsSource, Arc<CostGrid>)>>,
    goals: Mutex<Vec<ObstacleHeuristic>>,
}

impl HeuristicCache {
    /// Heuristics kept at most.
    pub const GOALS: usize = 4;

    /// An empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The cells for `params`, made by `build` when the cache has none for them.
    ///
    /// `build` runs without the cache's lock held: it is a parallel loop,
    /// and a thread waiting in it may take up another query on this cache,
    /// which would then wait for the lock on the thread that holds it. Two
    /// queries that both find no cells may both build them; the first kept
    /// serves both.
    pub fn cells(
        &self,
        params: &ObstacleHeuristicParams,
        source: &CellsSource,
        build: impl FnOnce() -> CostGrid,
    ) -> Arc<CostGrid> {
        let lock = || self.cells.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let fits = |(kept, cells): &(CellsSource, Arc<CostGrid>)| kept == source && cells.params() == params;
        if let Some((_, cells)) = lock().as_ref().filter(|kept| fits(kept)) {
            return Arc::clone(cells);
        }
        let built = Arc::new(build());
        let mut kept = lock();
        match kept.as_ref() {
            Some(entry @ (_, cells)) if fits(entry) => Arc::clone(cells),
            _ => {
                *kept = Some((*source, Arc::clone(&built)));
                self.goals.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clear();
                built
            }
        }
    }

    /// The kept heuristic of `goal` over `cells`, if there is one (taken out:
    /// give it back with [`Self::put`]).
    pub fn take(&self, cells: &Arc<CostGrid>, goal: Point2) -> Option<ObstacleHeuristic> {
        let mut goals = self.goals.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let at = goals.iter().position(|h| h.serves(cells, goal))?;
        Some(goals.remove(at))
    }

    /// Keeps `heuristic`, the newest; the oldest beyond [`Self::GOALS`] go.
    pub fn put(&self, heuristic: ObstacleHeuristic) {
        let mut goals = self.goals.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        goals.push(heuristic);
        let excess = goals.len().saturating_sub(Self::GOALS);
        goals.drain(..excess);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heuristic::{CornerRule, grid_distances};
    use kinopath_grid::{GridSpec, Outline};
    use proptest::prelude::*;

    fn params(clearance_m: Real, factor: usize) -> ObstacleHeuristicParams {
        ObstacleHeuristicParams { clearance_m, factor, voronoi_penalty: 0.0 }
    }

    #[test]
    fn a_wall_one_cell_thin_stays_whole_and_a_gap_too_narrow_is_shut() {
        // A wall of one 5 cm cell at x = 10 with a 0.3 m scan gap, and a 0.8 m door.
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.05, 400, 200).unwrap());
        let wall = |grid: &mut OccupancyGrid, y0: Real, y1: Real| {
            grid.draw_segment(Point2::new(10.0, y0), Point2::new(10.0, y1), Outline::Bresenham).unwrap();
        };
        wall(&mut grid, 0.0, 4.0);
        wall(&mut grid, 4.3, 8.0);
        wall(&mut grid, 8.8, 10.0);
        let distances = kinopath_voronoi_field::DistanceMap::build(&grid).unwrap();
        let d = distances.obstacle_distances();
        let (goal, start) = (Point2::new(12.0, 4.15), Point2::new(8.0, 4.15));
        // A 0.5 m robot: the scan gap is shut, the door is not.
        let factor = ObstacleHeuristicParams::wall_keeping_factor(0.5, 0.05);
        assert_eq!(factor, 3);
        let heuristic = |p: &ObstacleHeuristicParams| {
            ObstacleHeuristic::new(Arc::new(CostGrid::new(&grid, d, &[], p)), goal, start)
        };
        let mut robot = heuristic(&params(0.25, factor));
        let through_door = (Point2::new(10.0, 8.4) - start).norm() + (goal - Point2::new(10.0, 8.4)).norm();
        let cost = robot.cost_m(start);
        assert!(cost > 0.9 * through_door && cost < 1.1 * through_door, "{cost} against {through_door}");
        // A point passes the scan gap.
        let mut point = heuristic(&params(0.0, 1));
        assert!(point.cost_m(start) < 4.2, "{}", point.cost_m(start));
        // A 1 m wide vehicle cannot take the door either: the wall's end at
        // y = 10 is the only way (off the grid: shut).
        let mut wide = heuristic(&params(0.5, 1));
        assert!(wide.cost_m(start).is_infinite());
        // Off the grid, and inside the shut band, is infinite.
        assert!(robot.cost_m(Point2::new(-1.0, 0.0)).is_infinite());
        assert!(robot.cost_m(Point2::new(10.05, 2.0)).is_infinite());
    }

    #[test]
    fn the_cells_are_the_least_of_their_map_cells_on_any_number_of_threads() {
        // 97 × 61 map cells in cells of 4 (the last row and column partial),
        // speckled, with a field and a clearance that shuts some.
        let spec = GridSpec::new(Point2::new(-2.0, 3.0), 0.1, 97, 61).unwrap();
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let cells: Vec<bool> = (0..97 * 61).map(|_| next() % 9 == 0).collect();
        let grid = OccupancyGrid::from_cells(spec, &cells).unwrap();
        let d: Vec<f32> = (0..97 * 61).map(|_| (next() % 50) as f32 * 0.01).collect();
        let field: Vec<f32> = (0..97 * 61).map(|_| (next() % 100) as f32 * 0.01).collect();
        let p = ObstacleHeuristicParams { clearance_m: 0.2, factor: 4, voronoi_penalty: 2.0 };
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| CostGrid::new(&grid, &d, &field, &p)).cost_per_m
        };
        let one = on(1);
        assert_eq!(one.len(), 25 * 16);
        let too_close = (0.2 - 0.05 * std::f64::consts::SQRT_2) as f32;
        for (c, &got) in one.iter().enumerate() {
            let (cx, cy) = (c % 25, c / 25);
            let least = (cy * 4..(cy * 4 + 4).min(61))
                .flat_map(|iy| (cx * 4..(cx * 4 + 4).min(97)).map(move |ix| iy * 97 + ix))
                .filter(|&i| !cells[i] && d[i] >= too_close)
                .map(|i| 1.0 + 2.0 * field[i])
                .fold(f32::INFINITY, f32::min);
            assert_eq!(got.to_bits(), least.to_bits(), "cell ({cx}, {cy})");
        }
        assert!(one.iter().any(|c| c.is_infinite()) && one.iter().any(|c| c.is_finite()));
        for threads in [2, 3] {
            assert_eq!(
                on(threads).iter().map(|c| c.to_bits()).collect::<Vec<_>>(),
                one.iter().map(|c| c.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn the_voronoi_field_is_charged_per_metre() {
        let grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 100, 20).unwrap());
        let field = vec![0.5f32; 100 * 20];
        let (goal, start) = (Point2::new(9.05, 1.05), Point2::new(1.05, 1.05));
        let cost = |p: &ObstacleHeuristicParams| {
            ObstacleHeuristic::new(Arc::new(CostGrid::new(&grid, &[], &field, p)), goal, start).cost_m(start)
        };
        let plain = cost(&params(0.0, 1));
        let charged = cost(&ObstacleHeuristicParams { voronoi_penalty: 2.0, ..params(0.0, 1) });
        let slack = 0.1 * std::f64::consts::SQRT_2;
        assert!((plain - (8.0 - slack)).abs() < 1e-4, "{plain}");
        assert!((charged - (16.0 - slack)).abs() < 1e-3, "{charged}");
    }

    proptest! {
        /// On random grids, costs grown on demand in any order of queries,
        /// heading anywhere, equal full Dijkstra's over the same open cells
        /// and moves; and they never exceed the 8-connected distance.
        #[test]
        fn resumed_costs_are_dijkstras(
            cells in prop::collection::vec(prop::bool::weighted(0.25), 30 * 20),
            goal in (0usize..30, 0usize..20),
            toward in (0usize..30, 0usize..20),
            queries in prop::collection::vec((0usize..30, 0usize..20), 1..40),
            turn in 0usize..40,
        ) {
            let spec = GridSpec::new(Point2::new(0.0, 0.0), 1.0, 30, 20).unwrap();
            let grid = OccupancyGrid::from_cells(spec, &cells).unwrap();
            let centre = |(x, y): (usize, usize)| Point2::new(x as Real + 0.5, y as Real + 0.5);
            let costs = Arc::new(CostGrid::new(&grid, &[], &[], &params(0.0, 1)));
            let mut lazy = ObstacleHeuristic::new(costs, centre(goal), centre(toward));
            let mut full = lazy.clone();
            full.settle_all();
            let octile = grid_distances(&cells, 30, 20, goal.1 * 30 + goal.0, CornerRule::CutCorners);
            for (k, &q) in queries.iter().enumerate() {
                if k == turn {
                    lazy.head_for(centre(queries[0]));
                }
                let (a, b) = (lazy.cost_m(centre(q)), full.cost_m(centre(q)));
                prop_assert!(a == b || (a - b).abs() < 1e-4, "{:?}: {} against {}", q, a, b);
                let eight = octile[q.1 * 30 + q.0];
                prop_assert!(a <= (eight - std::f64::consts::SQRT_2).max(0.0) + 1e-4 || !eight.is_finite(), "{} above {}", a, eight);
            }
        }
    }

    impl ObstacleHeuristic {
        fn settle_all(&mut self) {
            for i in 0..self.g.len() {
                self.settle(i);
            }
        }
    }
}
