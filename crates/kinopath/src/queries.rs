//! Start and goal pairs for benchmarking a map, by Nav2's planner-benchmark
//! protocol (random free poses, the goal at least a few metres off, uniform
//! headings), kept only where they are certainly solvable: a disc that holds
//! the whole footprint, whatever its heading, fits all along some route
//! between the two. The car can then follow that route, turning on the spot
//! by short strokes where it must, so a planner that misses such a pair has
//! failed, not the map.
//!
//! The disc is centred on the footprint's middle, with the footprint's
//! circumscribed radius. The distance map measures between cell centres, so
//! a cell's map distance must exceed the radius by a cell diagonal (the
//! disc's centre and the obstacle's square are each within half a diagonal
//! of their cells' centres) and half a cell more (the step to the next cell
//! of the route): the disc then clears every occupied square by at least
//! half a cell. The route is a 4-connected chain of such cells, each also
//! at least the radius and half a cell from the map's edge.

use crate::generate::SplitMix64;
use crate::scenario::Map;
use kinopath_grid::Cell;
use kinopath_vehicle_model::{Footprint, Pose2, Real, VehicleParams};
use kinopath_voronoi_field::{DistanceMap, FieldError};
use std::collections::VecDeque;

/// Nav2's benchmark draws goals more than this far from the start, m.
pub const MIN_DISTANCE_M: Real = 3.0;

/// The disc routes of one vehicle on one map: which cells the footprint's
/// middle can reach with the whole disc clear, and which of them connect.
#[derive(Clone, Debug)]
pub struct DiscRoutes {
    width: usize,
    /// Component of each cell (`NONE` where the disc does not fit).
    component: Vec<u32>,
    /// Every cell where the disc fits, row-major.
    clear: Vec<u32>,
    centre_offset_m: Real,
    spec: kinopath_grid::GridSpec,
}

const NONE: u32 = u32::MAX;

impl DiscRoutes {
    /// The routes of `vehicle` on `map`.
    pub fn new(map: &Map, vehicle: &VehicleParams) -> Result<Self, FieldError> {
        let spec = *map.grid.spec();
        let footprint = Footprint::of(vehicle);
        let radius = footprint.circumscribed_radius_m();
        let res = spec.resolution_m();
        let need = radius + res * (std::f64::consts::SQRT_2 + 0.5);
        let distances = DistanceMap::build(&map.grid)?;
        let d = distances.obstacle_distances();
        let (w, h) = (spec.width(), spec.height());
        let fits = |ix: usize, iy: usize| {
            let centre = spec.cell_centre(Cell { ix, iy });
            Real::from(d[iy * w + ix]) >= need && spec.edge_distance_m(centre) >= radius + 0.5 * res
        };
        let mut component = vec![NONE; w * h];
        let mut clear = Vec::new();
        let mut queue = VecDeque::new();
        let mut next = 0;
        for start in 0..w * h {
            if component[start] != NONE || !fits(start % w, start / w) {
                continue;
            }
            component[start] = next;
            queue.push_back(start);
            while let Some(i) = queue.pop_front() {
                clear.push(i as u32);
                let (x, y) = (i % w, i / w);
                let neighbours = [
                    (x > 0).then(|| i - 1),
                    (x + 1 < w).then_some(i + 1),
                    (y > 0).then(|| i - w),
                    (y + 1 < h).then_some(i + w),
                ];
                for j in neighbours.into_iter().flatten() {
                    if component[j] == NONE && fits(j % w, j / w) {
                        component[j] = next;
                        queue.push_back(j);
                    }
                }
            }
            next += 1;
        }
        clear.sort_unstable();
        Ok(Self { width: w, component, clear, centre_offset_m: footprint.centre_offset_m(), spec })
    }

    /// Cells where the disc fits.
    #[must_use]
    pub fn clear_cells(&self) -> usize {
        self.clear.len()
    }

    /// Whether a disc route joins the footprints' middles at `a` and `b`.
    #[must_use]
    pub fn joins(&self, a: &Pose2, b: &Pose2) -> bool {
        let component = |p: &Pose2| {
            let middle = p.transform_point(kinopath_vehicle_model::Point2::new(self.centre_offset_m, 0.0));
            self.spec.cell_of(middle).map_or(NONE, |c| self.component[c.iy * self.width + c.ix])
        };
        let ca = component(a);
        ca != NONE && ca == component(b)
    }

    /// Up to `count` pairs (start, goal), seeded: the footprints' middles at
    /// the centres of random cells where the disc fits, joined by a disc
    /// route, the rear axles at least `min_distance_m` apart, headings
    /// uniform. Fewer when the map has little room for the vehicle (none
    /// when it has none): at most `1000 × count` draws are made.
    #[must_use]
    pub fn pairs(&self, count: usize, seed: u64, min_distance_m: Real) -> Vec<(Pose2, Pose2)> {
        let mut rng = SplitMix64::new(seed);
        let mut pairs = Vec::with_capacity(count);
        if self.clear.is_empty() {
            return pairs;
        }
        let pose = |rng: &mut SplitMix64| {
            let cell = self.clear[(rng.next_u64() % self.clear.len() as u64) as usize] as usize;
            let middle = self.spec.cell_centre(Cell { ix: cell % self.width, iy: cell / self.width });
            let theta = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            let (s, c) = theta.sin_cos();
            (cell, Pose2::new(middle.x - self.centre_offset_m * c, middle.y - self.centre_offset_m * s, theta))
        };
        for _ in 0..1000 * count {
            if pairs.len() == count {
                break;
            }
            let ((a, start), (b, goal)) = (pose(&mut rng), pose(&mut rng));
            if self.component[a] == self.component[b] && start.distance_to(&goal) >= min_distance_m {
                pairs.push((start, goal));
            }
        }
        pairs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::LocalFrame;
    use kinopath_grid::{GridSpec, OccupancyGrid, Outline};
    use kinopath_vehicle_model::Point2;

    /// Two 10 m rooms joined by a door of `door_m`, walls one cell thick.
    fn rooms(door_m: Real) -> Map {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.05, 400, 200).unwrap());
        let wall = |grid: &mut OccupancyGrid, a: (Real, Real), b: (Real, Real)| {
            grid.draw_segment(Point2::new(a.0, a.1), Point2::new(b.0, b.1), Outline::Bresenham).unwrap();
        };
        wall(&mut grid, (10.0, 0.0), (10.0, 5.0 - 0.5 * door_m));
        wall(&mut grid, (10.0, 5.0 + 0.5 * door_m), (10.0, 10.0));
        Map { name: "rooms".into(), frame: LocalFrame::INPUT, obstacles: Vec::new(), grid }
    }

    #[test]
    fn a_door_the_disc_fits_joins_the_rooms_and_a_narrower_one_does_not() {
        let robot = VehicleParams::delivery_robot();
        // The robot's disc is 0.94 m across, and must clear the door posts by a
        // cell diagonal and a half more either side.
        let (a, b) = (Pose2::new(4.0, 5.0, 0.0), Pose2::new(16.0, 5.0, 2.0));
        assert!(DiscRoutes::new(&rooms(1.4), &robot).unwrap().joins(&a, &b));
        let narrow = DiscRoutes::new(&rooms(0.8), &robot).unwrap();
        assert!(!narrow.joins(&a, &b));
        // Every pair drawn is joined and far enough apart.
        let pairs = narrow.pairs(20, 7, MIN_DISTANCE_M);
        assert_eq!(pairs.len(), 20);
        for (s, g) in &pairs {
            assert!(narrow.joins(s, g) && s.distance_to(g) >= MIN_DISTANCE_M);
            // All in one room: the door is shut to the disc.
            let middle_x = |p: &Pose2| p.transform_point(Point2::new(0.25, 0.0)).x;
            assert_eq!(middle_x(s) < 10.0, middle_x(g) < 10.0);
        }
        assert_eq!(pairs, narrow.pairs(20, 7, MIN_DISTANCE_M));
    }

    #[test]
    fn a_vehicle_too_big_for_the_map_gets_no_pairs() {
        let bus = VehicleParams::gaz_a65r32();
        let routes = DiscRoutes::new(&rooms(1.2), &bus).unwrap();
        // A 7.4 m disc fits in a 10 m room only within 1.25 m of its middle
        // (2.5 m less the cells' slack): at most 50 × 50 cells a room.
        assert!(routes.clear_cells() > 0 && routes.clear_cells() <= 2 * 50 * 50, "{}", routes.clear_cells());
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 50, 50).unwrap());
        grid.fill_circle(Point2::new(2.5, 2.5), 0.3).unwrap();
        let small = Map { name: "small".into(), frame: LocalFrame::INPUT, obstacles: Vec::new(), grid };
        assert!(DiscRoutes::new(&small, &bus).unwrap().pairs(5, 1, MIN_DISTANCE_M).is_empty());
    }
}
