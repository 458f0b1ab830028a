//! The obstacle-aware 2-D heuristic: shortest 8-connected grid distances from
//! the goal over a coarser copy of the occupancy grid, by Dijkstra.
//!
//! A fine cell is blocked when the reference point (the rear-axle centre)
//! cannot be anywhere in it: when it is occupied, or when it lies closer to an
//! obstacle than the radius of a disc about that point that fits inside the
//! body (so the vehicle's width counts and gaps too narrow to pass are shut).
//! A coarse cell is blocked only when every fine cell in it is, so no free
//! route is ever cut off. Grid paths are octile (straight steps of one
//! cell, diagonal steps of √2 cells), which can overstate a straight distance by
//! up to `OCTILE_STRETCH` (at 22.5°); distances are divided by that and reduced
//! by a coarse cell's diagonal (how far the vehicle and the goal may sit from
//! their cells' centres). That makes the heuristic a lower bound in open space;
//! where the shortest route threads gaps narrower than a coarse cell it can
//! overstate a little, which costs optimality there, never completeness.

use kinopath_grid::OccupancyGrid;
use kinopath_vehicle_model::{Footprint, Point2, Real};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The radius of the largest disc about the rear-axle centre that lies inside
/// the body, m: the clearance the reference point needs from every obstacle.
#[must_use]
pub fn rear_axle_clearance_m(footprint: &Footprint) -> Real {
    (0.5 * footprint.width_m()).min(footprint.rear_m()).min(footprint.front_m())
}

/// The largest ratio of octile to Euclidean distance: √(4 − 2√2).
pub const OCTILE_STRETCH: Real = 1.082_392_200_292_393_9;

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

/// Lower bounds on the distance from any point to the goal around obstacles.
#[derive(Clone, Debug)]
pub struct HolonomicHeuristic {
    origin: Point2,
    cell_m: Real,
    width: usize,
    height: usize,
    /// Octile distance from the goal's coarse cell, m, infinite where unreachable.
    distance_m: Vec<Real>,
}

impl HolonomicHeuristic {
    /// Distances to `goal` over the grid coarsened by `factor` fine cells per
    /// coarse cell side (at least 1). `clearance_m` is the radius of a disc
    /// about the reference point that lies inside the body (0 ignores the
    /// vehicle's size); `obstacle_distance_m` gives each fine cell's distance
    /// to the nearest occupied cell centre, row-major.
    #[must_use]
    pub fn new(
        grid: &OccupancyGrid,
        obstacle_distance_m: &[f32],
        goal: Point2,
        factor: usize,
        clearance_m: Real,
    ) -> Self {
        let spec = grid.spec();
        let factor = factor.max(1);
        let (width, height) = (spec.width().div_ceil(factor), spec.height().div_ceil(factor));
        // A point of a cell is within half a diagonal of the centre, so a cell
        // whose centre is nearer than this to an occupied centre has no room.
        let too_close = clearance_m - 0.5 * spec.resolution_m() * std::f64::consts::SQRT_2;
        let mut blocked = vec![true; width * height];
        for iy in 0..spec.height() {
            let Some(row) = grid.row(iy) else { continue };
            let distances = obstacle_distance_m.get(iy * spec.width()..(iy + 1) * spec.width());
            let cy = iy / factor;
            // A coarse cell with any open fine cell is open.
            for cx in 0..width {
                let (x0, x1) = (cx * factor, ((cx + 1) * factor).min(spec.width()) - 1);
                if blocked[cy * width + cx]
                    && (x0..=x1)
                        .any(|ix| !row.is_occupied(ix) && distances.is_none_or(|d| Real::from(d[ix]) >= too_close))
                {
                    blocked[cy * width + cx] = false;
                }
            }
        }
        let cell_m = spec.resolution_m() * factor as Real;
        let origin = spec.origin();
        let source = {
            let (u, v) = ((goal.x - origin.x) / cell_m, (goal.y - origin.y) / cell_m);
            if u >= 0.0 && v >= 0.0 && (u as usize) < width && (v as usize) < height {
                (v as usize) * width + u as usize
            } else {
                usize::MAX
            }
        };
        let cells = grid_distances(&blocked, width, height, source, CornerRule::CutCorners);
        Self { origin, cell_m, width, height, distance_m: cells.into_iter().map(|d| d * cell_m).collect() }
    }

    /// The lower bound at `point`, m: infinite where the goal is unreachable
    /// (or off the grid).
    #[must_use]
    pub fn distance_m(&self, point: Point2) -> Real {
        let (u, v) = ((point.x - self.origin.x) / self.cell_m, (point.y - self.origin.y) / self.cell_m);
        if !(u >= 0.0 && v >= 0.0 && (u as usize) < self.width && (v as usize) < self.height) {
            return Real::INFINITY;
        }
        let d = self.distance_m[(v as usize) * self.width + u as usize];
        (d / OCTILE_STRETCH - self.cell_m * std::f64::consts::SQRT_2).max(0.0)
    }

    /// The coarse cell size, m.
    #[must_use]
    pub fn cell_m(&self) -> Real {
        self.cell_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_grid::{GridSpec, Outline};

    #[test]
    fn octile_distances_in_open_space() {
        let d = grid_distances(&[false; 25], 5, 5, 0, CornerRule::CutCorners);
        assert_eq!(d[4], 4.0);
        assert!((d[24] - 4.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
        assert!((d[2 * 5 + 4] - (2.0 + 2.0 * std::f64::consts::SQRT_2)).abs() < 1e-12);
        assert!((OCTILE_STRETCH - (4.0 - 2.0 * std::f64::consts::SQRT_2).sqrt()).abs() < 1e-15);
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

    #[test]
    fn wall_forces_a_detour_and_the_bound_stays_below_it() {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 400, 400).unwrap());
        grid.fill_polygon(
            &[Point2::new(19.0, 0.0), Point2::new(21.0, 0.0), Point2::new(21.0, 30.0), Point2::new(19.0, 30.0)],
            Outline::Conservative,
        )
        .unwrap();
        let goal = Point2::new(35.0, 5.0);
        let h = HolonomicHeuristic::new(&grid, &[], goal, 5, 0.0);
        let start = Point2::new(5.0, 5.0);
        // The true shortest route rounds the wall's top corners.
        let detour = (Point2::new(19.0, 30.0) - start).norm() + 2.0 + (goal - Point2::new(21.0, 30.0)).norm();
        let bound = h.distance_m(start);
        assert!(bound <= detour, "{bound} > {detour}");
        assert!(bound > 0.85 * detour, "{bound} is a weak bound of {detour}");
        assert!(bound > (goal - start).norm());
        assert_eq!(h.distance_m(goal), 0.0);
        assert!(h.distance_m(Point2::new(-1.0, 0.0)).is_infinite());
    }

    #[test]
    fn a_gap_narrower_than_the_vehicle_is_shut() {
        // Two walls with a 1 m gap between them at y = 10..11.
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 400, 300).unwrap());
        grid.fill_polygon(
            &[Point2::new(19.0, 0.0), Point2::new(21.0, 0.0), Point2::new(21.0, 10.0), Point2::new(19.0, 10.0)],
            Outline::Conservative,
        )
        .unwrap();
        grid.fill_polygon(
            &[Point2::new(19.0, 11.0), Point2::new(21.0, 11.0), Point2::new(21.0, 25.0), Point2::new(19.0, 25.0)],
            Outline::Conservative,
        )
        .unwrap();
        let field = kinopath_voronoi_field::VoronoiField::build(&grid, &kinopath_voronoi_field::FieldConfig::default())
            .unwrap();
        let (start, goal) = (Point2::new(5.0, 10.5), Point2::new(35.0, 10.5));
        let thin = HolonomicHeuristic::new(&grid, field.obstacle_distances(), goal, 5, 0.0);
        let wide = HolonomicHeuristic::new(&grid, field.obstacle_distances(), goal, 5, 0.9);
        // A point passes the gap; a 1.8 m wide vehicle must go round the top.
        assert!(thin.distance_m(start) < 32.0, "{}", thin.distance_m(start));
        assert!(wide.distance_m(start) > 35.0, "{}", wide.distance_m(start));
    }
}
