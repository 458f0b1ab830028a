//! Whether one placement of the footprint is free: the disc covers against
//! the distance map first, then the exact polygon test on the grid.

use crate::CollisionChecker;
use kinopath_vehicle_model::{DiscCover, PlacedPose, Point2, Pose2, Real};

impl CollisionChecker<'_> {
    /// Whether the footprint at `pose` meets no occupied cell and stays on the grid.
    #[must_use]
    pub fn pose_is_free(&self, pose: &Pose2) -> bool {
        self.grown_is_free(pose, 0.0)
    }

    /// The distance from the body at `pose` to the nearest occupied cell (its
    /// whole square) or the grid's edge, m, exactly when it is below `cap_m`,
    /// else some value of at least `cap_m`; 0 when the body meets an
    /// occupied cell or leaves the grid. What the short strokes out of a
    /// pocket on an occupancy image are measured by (`kinopath_hybrid_astar::pocket::escape`).
    #[must_use]
    pub fn grid_clearance_m(&self, pose: &PlacedPose, cap_m: Real) -> Real {
        if !pose.pose.is_finite() {
            return 0.0;
        }
        // The distance map's bound first: far from everything, that is all.
        let bound = self.clearance_bound_m(pose);
        if bound >= cap_m {
            return bound;
        }
        let corners = self.footprint.corners_at_placed(pose);
        let spec = self.grid.spec();
        let edge = corners.iter().fold(Real::INFINITY, |m, &c| m.min(spec.edge_distance_m(c)));
        if edge <= 0.0 {
            return 0.0;
        }
        let reach = cap_m.min(edge);
        // Occupied cells within `reach` of the body's bounding box.
        let (lo, hi) = corners.iter().fold(
            (Point2::new(Real::INFINITY, Real::INFINITY), Point2::new(Real::NEG_INFINITY, Real::NEG_INFINITY)),
            |(lo, hi), c| (Point2::new(lo.x.min(c.x), lo.y.min(c.y)), Point2::new(hi.x.max(c.x), hi.y.max(c.y))),
        );
        let res = spec.resolution_m();
        let (u0, v0) = spec.world_to_cell_units(Point2::new(lo.x - reach, lo.y - reach));
        let (u1, v1) = spec.world_to_cell_units(Point2::new(hi.x + reach, hi.y + reach));
        let clamp = |u: Real, n: usize| (u.floor().max(0.0) as usize).min(n.saturating_sub(1));
        let (x0, x1) = (clamp(u0, spec.width()), clamp(u1, spec.width()));
        let (y0, y1) = (clamp(v0, spec.height()), clamp(v1, spec.height()));
        // In the body's frame the body is the box [−rear, front] × [−w/2, w/2].
        let (s, c) = pose.sin_cos();
        let (front, rear, half) = (self.footprint.front_m(), self.footprint.rear_m(), 0.5 * self.footprint.width_m());
        let from_box = |p: (Real, Real)| {
            let (dx, dy) = (p.0 - pose.pose.x(), p.1 - pose.pose.y());
            let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
            ((-rear - x).max(x - front).max(0.0)).hypot((y.abs() - half).max(0.0))
        };
        let origin = spec.origin();
        let mut least = reach;
        for iy in y0..=y1 {
            let Some(row) = self.grid.row(iy) else { continue };
            let (w0, w1) = (x0 / 64, x1 / 64);
            let columns = kinopath_grid::set_bits(&row.words()[w0..=w1]).map(|b| b + 64 * w0);
            for ix in columns.skip_while(|&ix| ix < x0).take_while(|&ix| ix <= x1) {
                let (ax, ay) = (origin.x + ix as Real * res, origin.y + iy as Real * res);
                let square = [(ax, ay), (ax + res, ay), (ax + res, ay + res), (ax, ay + res)];
                // Two convex shapes apart are nearest at a vertex of one; a
                // square (smaller than the body) meeting it has a corner in it.
                let mut d = square.iter().map(|&p| from_box(p)).fold(least, Real::min);
                if d > 0.0 {
                    for corner in &corners {
                        let gx = (ax - corner.x).max(corner.x - ax - res).max(0.0);
                        let gy = (ay - corner.y).max(corner.y - ay - res).max(0.0);
                        d = d.min(gx.hypot(gy));
                    }
                }
                least = least.min(d);
                if least <= 0.0 {
                    return 0.0;
                }
            }
        }
        least
    }

    /// The footprint grown by `margin_m` on every side, at `pose`.
    pub(crate) fn grown_corners(&self, pose: &PlacedPose, margin_m: Real) -> [Point2; 4] {
        self.grown_slice(pose, -self.footprint.rear_m(), self.footprint.front_m(), margin_m)
    }

    /// Whether the footprint at `pose` lies wholly on the grid (finite poses only).
    #[must_use]
    pub fn footprint_on_grid(&self, pose: &Pose2) -> bool {
        pose.is_finite() && self.on_grid(&self.footprint.corners_at(pose))
    }

    /// Whether all four corners lie on the grid.
    pub(crate) fn on_grid(&self, corners: &[Point2; 4]) -> bool {
        let spec = self.grid.spec();
        let origin = spec.origin();
        corners.iter().all(|c| {
            c.x >= origin.x && c.y >= origin.y && c.x <= origin.x + spec.width_m() && c.y <= origin.y + spec.height_m()
        })
    }

    /// A lower bound on the distance from the body at `pose` to the nearest
    /// occupied cell or the grid's edge (off the grid counts as occupied),
    /// from the disc cover and the distance map: the map is between cell
    /// centres, so a point's true clearance is at least the map value less one
    /// cell diagonal. The map knows only occupied cells, so the edge is
    /// measured apart: without it, a motion along an empty strip of map would
    /// skip over the stretch where the body leaves the grid. Negative means
    /// "look closer".
    pub(crate) fn clearance_bound_m(&self, pose: &PlacedPose) -> Real {
        self.cover_bound_m(&self.cover, pose)
    }

    /// Whether the body at `pose` is clear of every occupied cell and the
    /// grid's edge by more than √2 × `margin_m`, by the two-row disc cover:
    /// then the rectangle grown by `margin_m` (whose corners reach √2 ×
    /// `margin_m` from the body) meets nothing, and the exact test would say
    /// so. Tried before the exact test, where the coarse cover was not enough.
    pub(crate) fn rows_clear_of(&self, pose: &PlacedPose, margin_m: Real) -> bool {
        self.cover_bound_m(&self.rows, pose) > std::f64::consts::SQRT_2 * margin_m
    }

    /// [`Self::clearance_bound_m`] from the discs of `cover`.
    pub(crate) fn cover_bound_m(&self, cover: &DiscCover, pose: &PlacedPose) -> Real {
        self.field.cover_bound_m(cover.centres_in_vehicle.iter().map(|&c| pose.to_world(c)), cover.radius_m)
    }

    /// Whether the body at `pose` certainly overlaps an obstacle or leaves
    /// the grid: the nearest occupied cell centre to one of the inscribed
    /// discs' centres is inside that disc, or a centre is off the grid. The map value is between cell centres, so the true distance
    /// from the disc centre is at most the map value plus half a diagonal.
    pub(crate) fn certainly_hits(&self, pose: &PlacedPose) -> bool {
        self.inscribed_hit(|c| pose.to_world(c), self.certain_reach_m)
    }

    /// Whether one of the inscribed discs' centres, placed in the world by
    /// `to_world`, lies off the grid or in a cell nearer an occupied cell
    /// centre than `reach_m` by the distance map.
    pub(crate) fn inscribed_hit(&self, to_world: impl Fn(Point2) -> Point2, reach_m: Real) -> bool {
        let spec = self.grid.spec();
        // A centre off the grid is a certain hit: off the grid counts as
        // occupied, and the centre is inside the body. It also ends a coarse
        // pass along a motion that leaves the grid, however long.
        self.inscribed
            .iter()
            .any(|&c| spec.cell_of(to_world(c)).is_none_or(|cell| self.field.obstacle_distance_at(cell) < reach_m))
    }

    pub(crate) fn grown_is_free(&self, pose: &Pose2, margin_m: Real) -> bool {
        if !pose.is_finite() {
            return false;
        }
        let pose = &PlacedPose::new(*pose);
        let corners = self.grown_corners(pose, margin_m);
        if !self.on_grid(&corners) {
            return false;
        }
        self.clearance_bound_m(pose) > margin_m
            || self.rows_clear_of(pose, margin_m)
            || !self.coarse.convex_polygon_hits(&corners)
    }
}
