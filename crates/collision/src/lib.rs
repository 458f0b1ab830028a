//! Collision checks of the vehicle's footprint against the occupancy grid.
//!
//! A pose is free when no occupied cell (and no point off the grid) meets the
//! footprint rectangle: exact with respect to the grid
//! ([`OccupancyGrid::convex_polygon_hits`], scanned first on a coarse layer of
//! 8 × 8 cells, [`CoarseOccupancy`], with the same verdict: a footprint at
//! 5 cm cells spans about a hundred rows, of which a nearby obstacle reaches a
//! few). Most poses are far from obstacles,
//! so a disc cover is tried first against the distance map: when every disc is
//! clear by more than a cell diagonal (the distance map measures between cell
//! centres), the body is clear too and the exact test is skipped.
//!
//! A motion is checked with the body grown by a margin `m` (half the sweep
//! step: 5 cm, or a quarter of a cell on coarser grids): the whole swept body,
//! grown by `m`, must meet no occupied cell. Far from obstacles the check
//! strides along the arc by the distance map's clearance bound. Near them it
//! cuts the arc into pieces short enough that every body point's own arc over
//! a piece stays within a sagitta `e` of its chord (1 cm, from the body corner
//! farthest from the turning centre), and tests two convex polygons per piece,
//! one for the body ahead of the rear axle and one for the body behind it:
//! the hull of the slice's two end rectangles, each grown by `m + e`. Every
//! chord lies in the hull of the end rectangles, so the grown hulls hold the
//! swept body grown by `m`, exactly with respect to the grid; a straight piece
//! is swept exactly. On the inside of a turn the hull cuts across the sweep's
//! inward-curving edge, by about 2 cm for a car at full lock (a hull of the
//! whole body would by 10 cm). A full-lock step of the search is three pieces
//! where it was twenty grown rectangles.

use kinopath_grid::{CoarseOccupancy, OccupancyGrid};
use kinopath_vehicle_model::{DiscCover, Footprint, PlacedPose, Point2, Pose2, Real, VehicleParams};
use kinopath_voronoi_field::VoronoiField;
use std::cell::OnceCell;
use std::num::NonZeroUsize;

mod coarse_pass;

use coarse_pass::ArcSteps;
pub use coarse_pass::FanOut;

/// A motion from `start` along an arc of curvature `kappa` (1/m) for
/// `distance_m` (negative in reverse), as [`CollisionChecker::arc_is_free`]
/// takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcMotion {
    /// The rear-axle pose it starts from.
    pub start: Pose2,
    /// Signed curvature, 1/m.
    pub kappa: Real,
    /// Distance driven, m; negative in reverse.
    pub distance_m: Real,
}

/// A pose motions start from, with what each check of a motion from it
/// finds at its start, found at the first check that needs it and kept for
/// the others ([`CollisionChecker::arc_is_free_from`]): a search checks its
/// every successor from the same pose.
#[derive(Clone, Debug)]
pub struct MotionStart {
    placed: PlacedPose,
    /// Whether the body there certainly meets an obstacle.
    certainly_hits: OnceCell<bool>,
    /// Whether the body there, grown by the sweep's margin, is on the grid.
    on_grid: OnceCell<bool>,
    /// The clearance bound there.
    clearance_m: OnceCell<Real>,
    /// Room about the body's middle there: its clearance less the body's
    /// circumscribed radius and the sweep's margin.
    room_m: OnceCell<Real>,
}

impl MotionStart {
    /// Motions from `pose`.
    #[must_use]
    pub fn new(pose: Pose2) -> Self {
        Self::placed(PlacedPose::new(pose))
    }

    /// Motions from a placed pose.
    #[must_use]
    pub fn placed(placed: PlacedPose) -> Self {
        Self {
            placed,
            certainly_hits: OnceCell::new(),
            on_grid: OnceCell::new(),
            clearance_m: OnceCell::new(),
            room_m: OnceCell::new(),
        }
    }
}

/// Checks footprints and motions of one vehicle on one grid.
#[derive(Clone, Debug)]
pub struct CollisionChecker<'a> {
    grid: &'a OccupancyGrid,
    /// The grid's coarse layer, for the exact polygon tests.
    coarse: CoarseOccupancy<'a>,
    field: &'a VoronoiField,
    footprint: Footprint,
    cover: DiscCover,
    /// Smaller discs in two rows, for a tighter bound near obstacles.
    rows: DiscCover,
    /// Twice the margin motions are checked with, m.
    sweep_step_m: Real,
    /// Centres (vehicle frame) of discs of radius half the width that lie
    /// inside the body: an obstacle cell centre in one of them is a certain hit.
    inscribed: Vec<Point2>,
    /// How near a disc centre's cell must be to an occupied cell centre by
    /// the distance map for a certain hit, m: half the width less half a
    /// cell diagonal (the map value is between cell centres).
    certain_reach_m: Real,
}

impl<'a> CollisionChecker<'a> {
    /// A checker whose motions are checked with the body grown by half of
    /// [`Self::SWEEP_STEP_M`] or a quarter of a cell, whichever is more.
    #[must_use]
    pub fn new(vehicle: &VehicleParams, grid: &'a OccupancyGrid, field: &'a VoronoiField) -> Self {
        let footprint = Footprint::of(vehicle);
        let sweep_step_m = Self::SWEEP_STEP_M.max(0.5 * grid.spec().resolution_m());
        let half_width = 0.5 * footprint.width_m();
        let (first, last) = (-footprint.rear_m() + half_width, footprint.front_m() - half_width);
        let n = ((last - first) / half_width).ceil().max(0.0) as usize + 1;
        let inscribed = (0..n)
            .map(|i| {
                Point2::new(if n == 1 { first } else { first + (last - first) * i as Real / (n - 1) as Real }, 0.0)
            })
            .collect();
        // Slices of a quarter of the width: discs of about 0.56 of the half width.
        let rows = footprint.two_row_disc_cover((2.0 * footprint.length_m() / half_width).ceil() as usize);
        let coarse = CoarseOccupancy::new(grid, Self::COARSE_FACTOR);
        let certain_reach_m = half_width - 0.5 * grid.spec().resolution_m() * std::f64::consts::SQRT_2;
        Self {
            grid,
            coarse,
            field,
            cover: footprint.default_disc_cover(),
            rows,
            footprint,
            sweep_step_m,
            inscribed,
            certain_reach_m,
        }
    }

    /// Grid cells per side of the coarse cells the exact polygon tests scan
    /// first ([`CoarseOccupancy`]): 0.4 m at TPCAP's 5 cm cells. Measured on
    /// TPCAP cases 7, 9, 19 and 20 searched from the goal (2026-12-17, least of
    /// 11 runs, three alternated rounds): 418–441 ms with the grid's own test,
    /// 295–350 ms at 4, 302–320 ms at 8, 312–333 ms at 16; on `random-100`
    /// seeds 1, 2, 3, 5 and `parking` 624–649 ms, 545–552 ms at 4 and
    /// 531–564 ms at 8.
    pub const COARSE_FACTOR: NonZeroUsize = NonZeroUsize::new(8).expect("8 is not 0");

    /// The smallest sweep step, m: motions are checked with the body grown by
    /// half of it (5 cm), a margin well inside the tightest TPCAP clearances
    /// (0.15 m) that keeps fine grids from needing thousands of samples.
    pub const SWEEP_STEP_M: Real = 0.1;

    /// The vehicle's footprint.
    #[must_use]
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The grid checked against.
    #[must_use]
    pub fn grid(&self) -> &OccupancyGrid {
        self.grid
    }

    /// Whether the footprint at `pose` meets no occupied cell and stays on the grid.
    #[must_use]
    pub fn pose_is_free(&self, pose: &Pose2) -> bool {
        self.grown_is_free(pose, 0.0)
    }

    /// The distance from the body at `pose` to the nearest occupied cell (its
    /// whole square) or the grid's edge, m, exactly when it is below `cap_m`,
    /// else some value of at least `cap_m`; 0 when the body meets an
    /// occupied cell or leaves the grid. What the short strokes out of a
    /// pocket on an occupancy image are measured by ([`crate::pocket::escape`]).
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
    fn grown_corners(&self, pose: &PlacedPose, margin_m: Real) -> [Point2; 4] {
        self.grown_slice(pose, -self.footprint.rear_m(), self.footprint.front_m(), margin_m)
    }

    /// Whether the footprint at `pose` lies wholly on the grid (finite poses only).
    #[must_use]
    pub fn footprint_on_grid(&self, pose: &Pose2) -> bool {
        pose.is_finite() && self.on_grid(&self.footprint.corners_at(pose))
    }

    /// Whether all four corners lie on the grid.
    fn on_grid(&self, corners: &[Point2; 4]) -> bool {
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
    fn clearance_bound_m(&self, pose: &PlacedPose) -> Real {
        self.cover_bound_m(&self.cover, pose)
    }

    /// Whether the body at `pose` is clear of every occupied cell and the
    /// grid's edge by more than √2 × `margin_m`, by the two-row disc cover:
    /// then the rectangle grown by `margin_m` (whose corners reach √2 ×
    /// `margin_m` from the body) meets nothing, and the exact test would say
    /// so. Tried before the exact test, where the coarse cover was not enough.
    fn rows_clear_of(&self, pose: &PlacedPose, margin_m: Real) -> bool {
        self.cover_bound_m(&self.rows, pose) > std::f64::consts::SQRT_2 * margin_m
    }

    /// [`Self::clearance_bound_m`] from the discs of `cover`.
    fn cover_bound_m(&self, cover: &DiscCover, pose: &PlacedPose) -> Real {
        self.field.cover_bound_m(cover.centres_in_vehicle.iter().map(|&c| pose.to_world(c)), cover.radius_m)
    }

    /// Whether the body at `pose` certainly overlaps an obstacle or leaves
    /// the grid: the nearest occupied cell centre to one of the inscribed
    /// discs' centres is inside that disc, or a centre is off the grid. The map value is between cell centres, so the true distance
    /// from the disc centre is at most the map value plus half a diagonal.
    fn certainly_hits(&self, pose: &PlacedPose) -> bool {
        self.inscribed_hit(|c| pose.to_world(c), self.certain_reach_m)
    }

    /// Whether one of the inscribed discs' centres, placed in the world by
    /// `to_world`, lies off the grid or in a cell nearer an occupied cell
    /// centre than `reach_m` by the distance map.
    fn inscribed_hit(&self, to_world: impl Fn(Point2) -> Point2, reach_m: Real) -> bool {
        let spec = self.grid.spec();
        // A centre off the grid is a certain hit: off the grid counts as
        // occupied, and the centre is inside the body. It also ends a coarse
        // pass along a motion that leaves the grid, however long.
        self.inscribed
            .iter()
            .any(|&c| spec.cell_of(to_world(c)).is_none_or(|cell| self.field.obstacle_distance_at(cell) < reach_m))
    }

    fn grown_is_free(&self, pose: &Pose2, margin_m: Real) -> bool {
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

    /// The largest distance a body point's arc over a piece of `piece_m` of
    /// curvature `kappa` strays from its chord, m: `ρ (1 − cos(|κ| s / 2))`
    /// for the body corner farthest (`ρ`) from the turning centre; 0 straight.
    #[must_use]
    pub fn sagitta_m(&self, kappa: Real, piece_m: Real) -> Real {
        if kappa == 0.0 {
            return 0.0;
        }
        let turn = (kappa.abs() * piece_m).min(std::f64::consts::TAU);
        self.farthest_from_turn_centre_m(kappa) * (1.0 - (0.5 * turn).cos())
    }

    /// Distance from the turning centre of curvature `kappa` (≠ 0) to the
    /// farthest body corner, m.
    fn farthest_from_turn_centre_m(&self, kappa: Real) -> Real {
        let (f, r, w) = (self.footprint.front_m(), self.footprint.rear_m(), 0.5 * self.footprint.width_m());
        // The centre is at (0, 1/κ) in the vehicle's frame; the farther side
        // is the one away from it.
        f.max(r).hypot(w + 1.0 / kappa.abs())
    }

    /// The longest piece of an arc of curvature `kappa` that
    /// [`Self::arc_is_free`] tests as one polygon, m: at most
    /// [`Self::MAX_PIECE_M`], with a sagitta of at most [`Self::SAGITTA_M`]
    /// (longer, at [`Self::MIN_PIECE_M`], only for curvatures far beyond any
    /// vehicle's, where the sagitta then grows the polygon instead).
    #[must_use]
    pub fn piece_length_m(&self, kappa: Real) -> Real {
        if kappa == 0.0 {
            return Self::MAX_PIECE_M;
        }
        let rho = self.farthest_from_turn_centre_m(kappa);
        // ρ (1 − cos(t/2)) = 2ρ sin²(t/4) = e, in a form that keeps its
        // precision for the slightest curvatures (huge ρ).
        let turn = 4.0 * (Self::SAGITTA_M / (2.0 * rho)).sqrt().min(1.0).asin();
        (turn / kappa.abs()).clamp(Self::MIN_PIECE_M, Self::MAX_PIECE_M)
    }

    /// Longest piece of a motion tested as one polygon, m.
    pub const MAX_PIECE_M: Real = 1.0;
    /// Shortest piece, m: a floor on the work of a motion however sharp its turn.
    pub const MIN_PIECE_M: Real = 0.02;
    /// Largest sagitta of a piece, m, by which its polygon is grown beyond the margin.
    pub const SAGITTA_M: Real = 0.01;

    /// The margin the swept body is grown by, m: half the sweep step.
    #[must_use]
    pub fn sweep_margin_m(&self) -> Real {
        0.5 * self.sweep_step_m
    }

    /// Whether the body, grown by the margin, meets nothing over one piece of
    /// an arc of curvature `kappa` from `a` to `b`, `signed_m` long (negative
    /// in reverse); `stretch` is the most a body point moves per metre of arc.
    fn piece_is_free(&self, a: &PlacedPose, b: &PlacedPose, kappa: Real, signed_m: Real, stretch: Real) -> bool {
        let margin = self.sweep_margin_m();
        let piece_m = signed_m.abs();
        // Every body point stays within `stretch × piece / 2` of where it is
        // halfway, so room there clears the piece.
        let halfway = a.along_arc(kappa, 0.5 * signed_m);
        if self.cover_bound_m(&self.rows, &halfway) - 0.5 * stretch * piece_m > std::f64::consts::SQRT_2 * margin {
            return true;
        }
        let grow = margin + self.sagitta_m(kappa, piece_m);
        // The body in two, ahead of the rear axle and behind it: on the inside
        // of a turn the sweep's edge curves in, and one hull of the whole body
        // would cut across the curve, up to 10 cm past the sweep for a car at
        // full lock; the hull of either half stays within about 2 cm.
        let (front, rear) = (self.footprint.front_m(), self.footprint.rear_m());
        [(0.0_f64.max(-rear), front), (-rear, 0.0_f64.min(front))].into_iter().filter(|(x0, x1)| x1 > x0).all(
            |(x0, x1)| {
                let mut points = [Point2::origin(); 8];
                points[..4].copy_from_slice(&self.grown_slice(a, x0, x1, grow));
                points[4..].copy_from_slice(&self.grown_slice(b, x0, x1, grow));
                let (hull, n) = convex_hull(points);
                !self.coarse.convex_polygon_hits(&hull[..n])
            },
        )
    }

    /// The corners of the slice of the body from `x0` to `x1` along its axis
    /// (vehicle frame, from the rear axle), grown by `margin_m` on every side.
    fn grown_slice(&self, pose: &PlacedPose, x0: Real, x1: Real, margin_m: Real) -> [Point2; 4] {
        let w = 0.5 * self.footprint.width_m() + margin_m;
        let (x0, x1) = (x0 - margin_m, x1 + margin_m);
        [Point2::new(x0, -w), Point2::new(x1, -w), Point2::new(x1, w), Point2::new(x0, w)].map(|c| pose.to_world(c))
    }

    /// How far the body at a motion's start must stay from every occupied
    /// cell and the grid's edge, beyond the most any body point moves over
    /// the motion, for [`Self::arc_is_free`] to pass it whatever its pieces,
    /// the motion being `length_m` long at curvature `kappa`: each polygon is
    /// the hull of two grown slices, each within √2 × (margin + sagitta) of a
    /// body that is within that motion of the start's, and the start's body
    /// so dilated is convex.
    fn room_needed_m(&self, kappa: Real, length_m: Real) -> Real {
        let sagitta = self.sagitta_m(kappa, self.piece_length_m(kappa).min(length_m));
        std::f64::consts::SQRT_2 * (self.sweep_margin_m() + sagitta)
    }

    /// Whether the motion from `start` along an arc of curvature `kappa` for
    /// `distance_m` certainly meets an obstacle, from the distance map at
    /// poses half the vehicle's width apart (cheap; `false` proves nothing).
    #[must_use]
    pub fn arc_certainly_hits(&self, start: &Pose2, kappa: Real, distance_m: Real) -> bool {
        self.arc_certainly_hits_from(&MotionStart::new(*start), kappa, distance_m)
    }

    /// [`Self::arc_certainly_hits`] from a kept start, its poses stepped
    /// ([`coarse_pass`]).
    fn arc_certainly_hits_from(&self, start: &MotionStart, kappa: Real, distance_m: Real) -> bool {
        let distance_m = swept_distance_m(kappa, distance_m);
        let length = distance_m.abs();
        // A curvature that is not finite has no pose along it, the start's
        // included: nothing is certain.
        if !(length.is_finite() && kappa.is_finite()) {
            return false;
        }
        // At the start itself the arc's pose is the start's (to the sign of a
        // zero), kept.
        if *start.certainly_hits.get_or_init(|| self.certainly_hits(&start.placed)) {
            return true;
        }
        let coarse = (length / (0.5 * self.footprint.width_m())).ceil() as usize;
        if coarse == 0 {
            return false;
        }
        let mut steps = ArcSteps::new(&start.placed, kappa, distance_m / coarse as Real);
        (1..=coarse).any(|_| self.next_certainly_hits(&mut steps))
    }

    /// Whether the whole motion from `start` along an arc of curvature `kappa`
    /// for `distance_m` (negative in reverse) is collision-free.
    ///
    /// Passed when the whole swept body, grown by [`Self::sweep_margin_m`],
    /// meets no occupied cell and stays on the grid. Where the body is far
    /// from obstacles the check advances by the clearance itself (no body point
    /// can move farther than that before anything is touched); near them it
    /// tests each piece of the arc ([`Self::piece_length_m`]) exactly, as two
    /// convex polygons that hold the piece's grown sweep.
    #[must_use]
    pub fn arc_is_free(&self, start: &Pose2, kappa: Real, distance_m: Real) -> bool {
        self.arc_is_free_from(&MotionStart::new(*start), kappa, distance_m)
    }

    /// [`Self::arc_is_free`] from a kept start, which keeps what the check
    /// finds there for the next motion from it: the same verdicts.
    #[must_use]
    pub fn arc_is_free_from(&self, start: &MotionStart, kappa: Real, distance_m: Real) -> bool {
        // In the open one look-up decides: every body point stays within the
        // circumscribed radius of the body's middle, which moves at most
        // `|d| (1 + |κ| offset)` over the motion.
        let reach = distance_m.abs() * (1.0 + kappa.abs() * self.footprint.centre_offset_m().abs());
        if reach < *start.room_m.get_or_init(|| self.room_about_centre_m(&start.placed)) {
            return true;
        }
        // A coarse pass first: a certain hit anywhere ends the check cheaply.
        !self.arc_certainly_hits_from(start, kappa, distance_m) && self.arc_sweep_is_free_from(start, kappa, distance_m)
    }

    /// How far the body's middle at `pose` may move with the body, grown by
    /// the sweep's margin, still clear of every occupied cell and the grid's
    /// edge, m (negative: none): the middle's clearance by the distance map
    /// (less a cell diagonal: the point and the square are each within half
    /// of one of their cells' centres) and to the edge, less the
    /// circumscribed radius and the margin.
    fn room_about_centre_m(&self, pose: &PlacedPose) -> Real {
        let centre = pose.to_world(Point2::new(self.footprint.centre_offset_m(), 0.0));
        let spec = self.grid.spec();
        let map = spec.cell_of(centre).map_or(Real::NEG_INFINITY, |cell| {
            self.field.obstacle_distance_at(cell) - std::f64::consts::SQRT_2 * spec.resolution_m()
        });
        map.min(spec.edge_distance_m(centre)) - self.footprint.circumscribed_radius_m() - self.sweep_margin_m()
    }

    /// Whether each motion of a chain is collision-free, exactly as
    /// [`Self::arc_is_free`] judges it alone, but cheaply along a chain far
    /// from obstacles: one clearance bound is carried from motion to motion,
    /// less the most any body point can have moved since it was taken
    /// ([`Footprint::displacement_bound_m`] between the motions' starts, and
    /// the arc's length stretched by its turn), and a motion is checked on its
    /// own only where that runs out. The motions need not join up.
    ///
    /// A motion is passed on the carried bound only when the bound, less the
    /// most any body point moves over the motion, still exceeds √2 × (margin +
    /// sagitta), so that every polygon [`Self::arc_is_free`] would test is
    /// clear: the verdicts are the same.
    #[must_use]
    pub fn motions_are_free(&self, motions: impl IntoIterator<Item = ArcMotion>) -> Vec<bool> {
        let radius = self.footprint.bounding_radius_m();
        // The clearance bound at the last anchor less the displacement since.
        let mut room = Real::NEG_INFINITY;
        let mut previous: Option<Pose2> = None;
        motions
            .into_iter()
            .map(|m| {
                let ArcMotion { start, kappa, distance_m } = m;
                let reach = distance_m.abs() * (1.0 + kappa.abs() * radius);
                if !(start.is_finite() && reach.is_finite()) {
                    previous = None;
                    room = Real::NEG_INFINITY;
                    return self.arc_is_free(&start, kappa, distance_m);
                }
                if let Some(p) = previous {
                    room -= self.footprint.displacement_bound_m(&p, &start);
                }
                previous = Some(start);
                let room_needed = self.room_needed_m(kappa, distance_m.abs());
                if room - reach > room_needed {
                    return true;
                }
                room = self.clearance_bound_m(&PlacedPose::new(start));
                room - reach > room_needed || self.arc_is_free(&start, kappa, distance_m)
            })
            .collect()
    }

    /// [`Self::arc_is_free`] without its coarse pass, for callers that have
    /// already run [`Self::arc_certainly_hits`] over the motion.
    #[must_use]
    pub fn arc_sweep_is_free(&self, start: &Pose2, kappa: Real, distance_m: Real) -> bool {
        self.arc_sweep_is_free_from(&MotionStart::new(*start), kappa, distance_m)
    }

    /// [`Self::arc_sweep_is_free`] from a kept start.
    fn arc_sweep_is_free_from(&self, from: &MotionStart, kappa: Real, distance_m: Real) -> bool {
        let distance_m = swept_distance_m(kappa, distance_m);
        let length = distance_m.abs();
        // A curvature that is not finite has no pose along it, the start's
        // included: no such motion is free.
        if !(length.is_finite() && kappa.is_finite()) {
            return false;
        }
        let sign = distance_m.signum();
        let margin = self.sweep_margin_m();
        // Arc length per metre that any body point may move.
        let stretch = 1.0 + kappa.abs() * self.footprint.bounding_radius_m();
        let piece = self.piece_length_m(kappa);
        let mut s = 0.0;
        let start = &from.placed;
        // The end of the piece last tested, which is where the next begins.
        let mut reached: Option<PlacedPose> = None;
        loop {
            // At the start itself the arc's pose is the start's (to the sign
            // of a zero), and what is found there is kept.
            let at_start = s == 0.0;
            let pose =
                if at_start { *start } else { reached.take().unwrap_or_else(|| start.along_arc(kappa, sign * s)) };
            let on_grid = || pose.pose.is_finite() && self.on_grid(&self.grown_corners(&pose, margin));
            if !(if at_start { *from.on_grid.get_or_init(on_grid) } else { on_grid() }) {
                return false;
            }
            if s >= length {
                return true;
            }
            let step = piece.min(length - s);
            // Free here with room to spare: no body point comes nearer than the
            // margin before moving `clear − margin`. Taken when it goes at
            // least a piece, so the check cannot creep up on an obstacle.
            let clearance = || self.clearance_bound_m(&pose);
            let clearance = if at_start { *from.clearance_m.get_or_init(clearance) } else { clearance() };
            let stride = (clearance - margin) / stretch;
            if stride >= step {
                s = (s + stride).min(length);
                continue;
            }
            let end = start.along_arc(kappa, sign * (s + step));
            if !end.pose.is_finite() || !self.piece_is_free(&pose, &end, kappa, sign * step, stretch) {
                return false;
            }
            reached = Some(end);
            s += step;
        }
    }
}

/// The part of a motion of `distance_m` at curvature `kappa` that sweeps
/// all it sweeps: at most one full circle, past which the body only passes
/// where it has been (so a motion of 10³⁰⁰ m round a circle is checked in
/// the time of one turn). Signed as `distance_m`.
fn swept_distance_m(kappa: Real, distance_m: Real) -> Real {
    let turn = std::f64::consts::TAU / kappa.abs();
    if kappa != 0.0 && distance_m.abs() > turn { turn.copysign(distance_m) } else { distance_m }
}

/// The convex hull of eight points, counter-clockwise (Andrew's monotone
/// chain), and its number of vertices; points on an edge are dropped.
fn convex_hull(mut points: [Point2; 8]) -> ([Point2; 8], usize) {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: Point2, a: Point2, b: Point2| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    // Lower chain left to right, then upper chain right to left, in one
    // buffer of room for both (each at most all eight points).
    let mut chain = [Point2::origin(); 17];
    let mut n = 0;
    for pass in 0..2 {
        let floor = n;
        for i in 0..8 {
            let p = if pass == 0 { points[i] } else { points[7 - i] };
            while n >= floor + 2 && cross(chain[n - 2], chain[n - 1], p) <= 0.0 {
                n -= 1;
            }
            chain[n] = p;
            n += 1;
        }
        // Each chain's last point is the next one's first.
        n -= 1;
    }
    let mut hull = [Point2::origin(); 8];
    let n = n.min(8);
    hull[..n].copy_from_slice(&chain[..n]);
    (hull, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_grid::{GridSpec, Outline};
    use kinopath_vehicle_model::arc_pose;
    use kinopath_voronoi_field::FieldConfig;

    fn world() -> (OccupancyGrid, VehicleParams) {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 300, 200).unwrap());
        // A wall across the middle with a post in front of it.
        grid.fill_polygon(
            &[Point2::new(15.0, 0.0), Point2::new(15.2, 0.0), Point2::new(15.2, 12.0), Point2::new(15.0, 12.0)],
            Outline::Conservative,
        )
        .unwrap();
        grid.fill_circle(Point2::new(8.0, 10.0), 0.05).unwrap();
        (grid, VehicleParams::tpcap())
    }

    #[test]
    fn poses_near_and_far() {
        let (grid, car) = world();
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let check = CollisionChecker::new(&car, &grid, &field);
        assert!(check.pose_is_free(&Pose2::new(5.0, 5.0, 0.0)));
        // Nose 3.76 m ahead of the rear axle: touching the wall at x = 15.
        assert!(!check.pose_is_free(&Pose2::new(11.3, 5.0, 0.0)));
        assert!(check.pose_is_free(&Pose2::new(11.1, 5.0, 0.0)));
        // A post the size of half a cell is still seen by the exact test.
        assert!(!check.pose_is_free(&Pose2::new(6.0, 10.0, 0.0)));
        // Off the map.
        assert!(!check.pose_is_free(&Pose2::new(0.5, 5.0, 0.0)));
        assert!(!check.pose_is_free(&Pose2::new(f64::NAN, 5.0, 0.0)));
    }

    #[test]
    fn a_motion_through_a_thin_post_is_caught() {
        let (grid, car) = world();
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let check = CollisionChecker::new(&car, &grid, &field);
        // Both ends are free, the middle passes over the post.
        let start = Pose2::new(2.0, 10.0, 0.0);
        let end = Pose2::new(9.0, 10.0, 0.0);
        assert!(check.pose_is_free(&start) && !check.pose_is_free(&Pose2::new(5.0, 10.0, 0.0)));
        assert!(check.pose_is_free(&Pose2::new(8.2, 10.0 + 2.0, 0.0)));
        assert!(!check.arc_is_free(&start, 0.0, end.x() - start.x()));
        assert!(check.arc_is_free(&Pose2::new(2.0, 5.0, 0.0), 0.0, 7.0));
        assert!(check.arc_is_free(&Pose2::new(9.0, 5.0, 0.0), 0.0, -7.0));
    }

    #[test]
    fn a_motion_that_leaves_an_empty_map_and_comes_back_is_caught() {
        // No obstacles at all, so the distance map alone would let the check
        // stride along the arc: a full turn of radius 5 m about (10, 4.5)
        // starts and ends on the map but dips 0.5 m below its edge. Found by
        // the `plan` fuzz target (obstacles drawn wholly off the map).
        let grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 200, 200).unwrap());
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let car = VehicleParams::tpcap();
        let check = CollisionChecker::new(&car, &grid, &field);
        let start = Pose2::new(10.0, 9.5, std::f64::consts::PI);
        let turn = std::f64::consts::TAU * 5.0;
        assert!(check.pose_is_free(&start) && check.pose_is_free(&arc_pose(start, 0.2, turn)));
        assert!(!check.footprint_on_grid(&arc_pose(start, 0.2, 0.5 * turn)));
        assert!(!check.arc_is_free(&start, 0.2, turn));
        assert!(!check.arc_is_free(&start, 0.2, -turn));
        // The same turn about the map's middle stays on it.
        let middle = Pose2::new(10.0, 15.0, std::f64::consts::PI);
        assert!(check.arc_is_free(&middle, 0.2, turn));
        // However long a motion, it is checked in the time of one turn, or
        // of its way off the grid: round and round the circle it sweeps
        // nothing new; straight on it leaves.
        for distance in [1e6, 1e300, -1e300] {
            assert!(check.arc_is_free(&middle, 0.2, distance), "{distance}");
            assert!(!check.arc_certainly_hits(&middle, 0.2, distance), "{distance}");
            assert!(!check.arc_is_free(&middle, 0.0, distance), "{distance}");
            assert!(check.arc_certainly_hits(&middle, 0.0, distance), "{distance}");
        }
        assert!(!check.arc_is_free(&start, 0.2, 1e300));
    }

    #[test]
    fn the_hull_holds_every_point_and_drops_none_of_the_corners() {
        let a = Pose2::new(3.0, 2.0, 0.3);
        let (car, grid) = (VehicleParams::tpcap(), world().0);
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let check = CollisionChecker::new(&car, &grid, &field);
        for (kappa, ds) in [(0.0, 0.5), (0.3, 0.35), (-0.3, 0.1), (0.1, 1e-9)] {
            let b = arc_pose(a, kappa, ds);
            let mut points = [Point2::origin(); 8];
            points[..4].copy_from_slice(&check.grown_corners(&PlacedPose::new(a), 0.05));
            points[4..].copy_from_slice(&check.grown_corners(&PlacedPose::new(b), 0.05));
            let (hull, n) = convex_hull(points);
            assert!((4..=8).contains(&n), "{n} vertices");
            // Counter-clockwise, and every point inside or on it.
            for i in 0..n {
                let (p, q) = (hull[i], hull[(i + 1) % n]);
                for x in points {
                    let cross = (q.x - p.x) * (x.y - p.y) - (q.y - p.y) * (x.x - p.x);
                    assert!(cross >= -1e-9, "{x:?} outside edge {p:?} → {q:?}");
                }
            }
        }
    }

    /// A 30 m × 20 m yard of 0.1 m cells with round posts `(x, y, radius)`, and its field.
    fn among_posts(posts: &[(Real, Real, Real)]) -> (OccupancyGrid, VoronoiField) {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 300, 200).unwrap());
        for &(x, y, r) in posts {
            grid.fill_circle(Point2::new(x, y), r).unwrap();
        }
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        (grid, field)
    }

    proptest::proptest! {
        /// Motions from one start checked with what their checks found there
        /// kept from one to the next, in any order: each verdict is the one
        /// it gets checked alone.
        #[test]
        fn a_kept_start_gives_each_motion_its_own_verdict(
            posts in proptest::collection::vec((1.0..29.0_f64, 1.0..19.0_f64, 0.05..0.6_f64), 1..12),
            start in (3.0..27.0_f64, 3.0..17.0_f64, -3.2..3.2_f64),
            motions in proptest::collection::vec((-1.0..1.0_f64, -3.0..3.0_f64), 1..10),
        ) {
            let (grid, field) = among_posts(&posts);
            let car = VehicleParams::tpcap();
            let check = CollisionChecker::new(&car, &grid, &field);
            let start = Pose2::new(start.0, start.1, start.2);
            let kept = MotionStart::new(start);
            for (steer, distance) in motions {
                let kappa = steer / car.min_turning_radius_m();
                proptest::prop_assert_eq!(
                    check.arc_is_free_from(&kept, kappa, distance),
                    check.arc_is_free(&start, kappa, distance),
                    "steer {} over {}", steer, distance
                );
            }
            // A curvature that is not finite makes no motion, kept start or not.
            for kappa in [Real::INFINITY, Real::NEG_INFINITY, Real::NAN] {
                for distance in [0.0, 0.5, -0.5] {
                    proptest::prop_assert!(!check.arc_is_free_from(&kept, kappa, distance));
                    proptest::prop_assert!(!check.arc_is_free(&start, kappa, distance));
                    proptest::prop_assert!(!check.arc_certainly_hits(&start, kappa, distance));
                }
            }
        }

        /// Arcs of any curvature the car can steer, forwards and back, among
        /// posts of random sizes. A motion the check passes has its whole
        /// sweep clear by the margin: every 2 mm of body motion the rectangle
        /// grown by margin / √2 (inside the body grown by the margin) is free.
        /// And a motion clear by far more than its polygons reach past the
        /// sweep (the rectangle grown by 0.15 m free all along) is passed.
        #[test]
        fn the_sweep_passes_the_motions_clear_by_the_margin_and_no_others(
            posts in proptest::collection::vec((1.0..29.0_f64, 1.0..19.0_f64, 0.05..0.6_f64), 1..12),
            start in (3.0..27.0_f64, 3.0..17.0_f64, -3.2..3.2_f64),
            steer in -1.0..1.0_f64,
            distance in -3.0..3.0_f64,
        ) {
            let (grid, field) = among_posts(&posts);
            let car = VehicleParams::tpcap();
            let check = CollisionChecker::new(&car, &grid, &field);
            let start = Pose2::new(start.0, start.1, start.2);
            let kappa = steer / car.min_turning_radius_m();
            let stretch = 1.0 + kappa.abs() * check.footprint().bounding_radius_m();
            let samples = (distance.abs() * stretch / 0.002).ceil() as usize + 1;
            let along = |i: usize| arc_pose(start, kappa, distance * i as Real / samples as Real);
            let margin = check.sweep_margin_m();
            if check.arc_is_free(&start, kappa, distance) {
                for i in 0..=samples {
                    proptest::prop_assert!(check.grown_is_free(&along(i), margin / std::f64::consts::SQRT_2), "sample {i} of {samples}");
                }
            }
            if (0..=samples).all(|i| check.grown_is_free(&along(i), 0.15)) {
                proptest::prop_assert!(check.arc_is_free(&start, kappa, distance));
            }
        }

        /// A motion the coarse pass calls a certain hit is one the sweep
        /// fails, at any curvature up to full lock and far past it, straight
        /// to the last bit, and any length: the pass only ever spares the
        /// sweep, never changes a verdict.
        #[test]
        fn a_certain_hit_is_a_motion_the_sweep_fails(
            posts in proptest::collection::vec((1.0..29.0_f64, 1.0..19.0_f64, 0.05..0.6_f64), 1..12),
            start in (3.0..27.0_f64, 3.0..17.0_f64, -3.2..3.2_f64),
            steer in -3.0..3.0_f64,
            straight in 0..4_u8,
            distance in -30.0..30.0_f64,
        ) {
            let (grid, field) = among_posts(&posts);
            let car = VehicleParams::tpcap();
            let check = CollisionChecker::new(&car, &grid, &field);
            let start = Pose2::new(start.0, start.1, start.2);
            let kappa = match straight {
                0 => 0.0,
                1 => steer * 1e-7,
                _ => steer / car.min_turning_radius_m(),
            };
            if check.arc_certainly_hits(&start, kappa, distance) {
                proptest::prop_assert!(!check.arc_sweep_is_free(&start, kappa, distance));
            }
        }

        /// The grid clearance is the exact distance from the body to the
        /// nearest occupied square (parry, over every occupied cell) or the
        /// grid's edge, below the cap; at or above it, no less than the cap.
        #[test]
        fn the_grid_clearance_is_the_distance_to_the_nearest_square(
            posts in proptest::collection::vec((1.0..29.0_f64, 1.0..19.0_f64, 0.05..0.6_f64), 1..12),
            pose in (0.0..30.0_f64, 0.0..20.0_f64, -3.2..3.2_f64),
            cap in 0.05..2.0_f64,
        ) {
            use kinopath_vehicle_model::parry::{query, shape::Cuboid};
            use kinopath_vehicle_model::{Isometry2, Vector2};
            let (grid, field) = among_posts(&posts);
            let car = VehicleParams::tpcap();
            let check = CollisionChecker::new(&car, &grid, &field);
            let pose = Pose2::new(pose.0, pose.1, pose.2);
            let body = check.footprint().world_from_body(&pose);
            let cuboid = check.footprint().cuboid();
            let res = grid.spec().resolution_m();
            let square = Cuboid::new(Vector2::new(0.5 * res, 0.5 * res));
            let edge = check.footprint().corners_at(&pose).iter().fold(Real::INFINITY, |m, &c| m.min(grid.spec().edge_distance_m(c)));
            let mut truth = edge.max(0.0);
            for cell in grid.occupied_cells() {
                let centre = grid.spec().cell_centre(cell);
                let at = Isometry2::translation(centre.x, centre.y);
                truth = truth.min(query::distance(&body, &cuboid, &at, &square).unwrap());
            }
            let got = check.grid_clearance_m(&PlacedPose::new(pose), cap);
            if truth < cap {
                proptest::prop_assert!((got - truth).abs() < 1e-9, "{} against {}", got, truth);
            } else {
                proptest::prop_assert!(got >= cap - 1e-9, "{} below the cap {} (truth {})", got, cap, truth);
            }
        }

        /// Chains of short arcs wandering over the map (now and then jumping
        /// to a fresh pose, or off the map): the carried bound gives every
        /// motion the verdict it gets alone.
        #[test]
        fn a_chain_gets_the_verdicts_of_its_motions_alone(
            start in (0.0..30.0_f64, 0.0..20.0_f64, -3.2..3.2_f64),
            steps in proptest::collection::vec(
                (-0.25..0.25_f64, -0.3..0.3_f64, 0.0..1.0_f64, (-2.0..32.0_f64, -2.0..22.0_f64, -3.2..3.2_f64)),
                1..120,
            ),
        ) {
            let (grid, car) = world();
            let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
            let check = CollisionChecker::new(&car, &grid, &field);
            let mut pose = Pose2::new(start.0, start.1, start.2);
            let mut motions = Vec::new();
            for (kappa, distance, jump, (x, y, theta)) in steps {
                if jump < 0.05 {
                    pose = Pose2::new(x, y, theta);
                }
                motions.push(ArcMotion { start: pose, kappa, distance_m: distance });
                // The next motion starts a little off this one's end.
                let end = arc_pose(pose, kappa, distance);
                pose = Pose2::new(end.x() + 0.01 * jump, end.y(), end.theta() + 0.02 * jump);
            }
            let alone: Vec<bool> = motions.iter().map(|m| check.arc_is_free(&m.start, m.kappa, m.distance_m)).collect();
            proptest::prop_assert_eq!(check.motions_are_free(motions.iter().copied()), alone);
        }
    }
}
