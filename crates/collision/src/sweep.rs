//! Whether a motion along an arc is free: the body swept piece by piece,
//! each piece held in two grown convex hulls.

use crate::coarse_pass::ArcSteps;
use crate::{ArcMotion, CollisionChecker, MotionStart};
use kinopath_vehicle_model::{PlacedPose, Point2, Pose2, Real};

impl CollisionChecker<'_> {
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
    pub(crate) fn farthest_from_turn_centre_m(&self, kappa: Real) -> Real {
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
    pub(crate) fn piece_is_free(
        &self,
        a: &PlacedPose,
        b: &PlacedPose,
        kappa: Real,
        signed_m: Real,
        stretch: Real,
    ) -> bool {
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
    pub(crate) fn grown_slice(&self, pose: &PlacedPose, x0: Real, x1: Real, margin_m: Real) -> [Point2; 4] {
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
    pub(crate) fn room_needed_m(&self, kappa: Real, length_m: Real) -> Real {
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
    pub(crate) fn arc_certainly_hits_from(&self, start: &MotionStart, kappa: Real, distance_m: Real) -> bool {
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
    pub(crate) fn room_about_centre_m(&self, pose: &PlacedPose) -> Real {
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
    /// ([`Footprint::displacement_bound_m`](kinopath_vehicle_model::Footprint::displacement_bound_m) between the motions' starts, and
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
    pub(crate) fn arc_sweep_is_free_from(&self, from: &MotionStart, kappa: Real, distance_m: Real) -> bool {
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
pub(crate) fn convex_hull(mut points: [Point2; 8]) -> ([Point2; 8], usize) {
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
