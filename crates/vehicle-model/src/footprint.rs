//! The vehicle's footprint: the oriented rectangle of its body, exactly (corners
//! and a parry shape), and a conservative cover of equal discs for fast checks.

use crate::{Isometry2, PlacedPose, Point2, Pose2, Real, Vector2, VehicleParams};
use parry2d_f64::shape::Cuboid;

/// The body rectangle in the vehicle frame: x forward from the rear-axle centre,
/// y to the left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// From the rear axle forward to the front bumper, m.
    front_m: Real,
    /// From the rear axle back to the rear bumper, m.
    rear_m: Real,
    /// Half the body width, m.
    half_width_m: Real,
}

/// Discs whose union contains the footprint rectangle: if every disc is clear of
/// obstacles, so is the body. The converse does not hold (the discs bulge past
/// the rectangle), so a disc hit calls for the exact test.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscCover {
    /// Disc centres in the vehicle frame, on the longitudinal axis.
    pub centres_in_vehicle: Vec<Point2>,
    /// The common radius, m.
    pub radius_m: Real,
}

impl DiscCover {
    /// The disc centres for the vehicle at `pose`.
    pub fn centres_at(&self, pose: &Pose2) -> impl Iterator<Item = Point2> + '_ {
        let to_world = pose.point_transform();
        self.centres_in_vehicle.iter().map(move |c| to_world(*c))
    }
}

impl Footprint {
    /// The footprint of a vehicle.
    #[must_use]
    pub fn of(vehicle: &VehicleParams) -> Self {
        Self {
            front_m: vehicle.wheelbase_m() + vehicle.front_overhang_m(),
            rear_m: vehicle.rear_overhang_m(),
            half_width_m: 0.5 * vehicle.width_m(),
        }
    }

    /// Length bumper to bumper, m.
    #[must_use]
    pub fn length_m(&self) -> Real {
        self.front_m + self.rear_m
    }

    /// Width, m.
    #[must_use]
    pub fn width_m(&self) -> Real {
        2.0 * self.half_width_m
    }

    /// Distance from the rear axle to the front bumper, m.
    #[must_use]
    pub fn front_m(&self) -> Real {
        self.front_m
    }

    /// Distance from the rear axle to the rear bumper, m.
    #[must_use]
    pub fn rear_m(&self) -> Real {
        self.rear_m
    }

    /// The corners in the vehicle frame, anticlockwise from the rear right.
    #[must_use]
    pub fn corners_in_vehicle(&self) -> [Point2; 4] {
        let (f, r, w) = (self.front_m, self.rear_m, self.half_width_m);
        [Point2::new(-r, -w), Point2::new(f, -w), Point2::new(f, w), Point2::new(-r, w)]
    }

    /// The corners of the body at `pose`, anticlockwise from the rear right.
    #[must_use]
    pub fn corners_at(&self, pose: &Pose2) -> [Point2; 4] {
        self.corners_in_vehicle().map(pose.point_transform())
    }

    /// [`Self::corners_at`] a placed pose (its sine and cosine already taken).
    #[must_use]
    pub fn corners_at_placed(&self, pose: &PlacedPose) -> [Point2; 4] {
        self.corners_in_vehicle().map(|c| pose.to_world(c))
    }

    /// The body as a parry shape, centred on its own origin; place it with
    /// [`Footprint::world_from_body`].
    #[must_use]
    pub fn cuboid(&self) -> Cuboid {
        Cuboid::new(Vector2::new(0.5 * self.length_m(), self.half_width_m))
    }

    /// Where the [`Footprint::cuboid`] sits when the rear axle is at `pose`.
    #[must_use]
    pub fn world_from_body(&self, pose: &Pose2) -> Isometry2 {
        self.world_from_placed_body(&PlacedPose::new(*pose))
    }

    /// [`Self::world_from_body`] for a placed pose (its sine and cosine already taken).
    #[must_use]
    pub fn world_from_placed_body(&self, placed: &PlacedPose) -> Isometry2 {
        // One sine and cosine serve the centre and the rotation.
        let ((s, c), pose) = (placed.sin_cos(), &placed.pose);
        let ahead = self.centre_offset_m();
        let centre = Vector2::new(pose.x() + c * ahead, pose.y() + s * ahead);
        Isometry2::from_parts(centre.into(), nalgebra::UnitComplex::from_cos_sin_unchecked(c, s))
    }

    /// How far ahead of the rear axle the body's middle is, m (negative when
    /// it is behind).
    #[must_use]
    pub fn centre_offset_m(&self) -> Real {
        0.5 * (self.front_m - self.rear_m)
    }

    /// The body's middle when the rear axle is at `pose`.
    #[must_use]
    pub fn centre_at(&self, pose: &Pose2) -> Point2 {
        pose.transform_point(Point2::new(self.centre_offset_m(), 0.0))
    }

    /// The radius of the smallest disc about the body's middle containing
    /// the body (half its diagonal), m.
    #[must_use]
    pub fn circumscribed_radius_m(&self) -> Real {
        (0.5 * self.length_m()).hypot(self.half_width_m)
    }

    /// The radius of the largest disc about the body's middle inside the
    /// body (half its shorter side), m.
    #[must_use]
    pub fn inscribed_radius_m(&self) -> Real {
        self.half_width_m.min(0.5 * self.length_m())
    }

    /// The radius of the smallest disc about the rear axle containing the body, m.
    #[must_use]
    pub fn bounding_radius_m(&self) -> Real {
        self.front_m.max(self.rear_m).hypot(self.half_width_m)
    }

    /// The farthest any point of the body can be from where it was when the
    /// rear axle goes from `a` to `b`, m, by whatever motion: the axle's
    /// displacement plus the turn (at most π) times the bounding radius.
    #[must_use]
    pub fn displacement_bound_m(&self, a: &Pose2, b: &Pose2) -> Real {
        a.distance_to(b) + crate::normalize_angle(b.theta() - a.theta()).abs() * self.bounding_radius_m()
    }

    /// `n` equal discs (at least one) spaced along the axis, each covering an
    /// equal slice of the body.
    #[must_use]
    pub fn disc_cover(&self, n: usize) -> DiscCover {
        let n = n.max(1);
        let slice = self.length_m() / n as Real;
        let centres_in_vehicle = (0..n).map(|i| Point2::new(-self.rear_m + (i as Real + 0.5) * slice, 0.0)).collect();
        DiscCover { centres_in_vehicle, radius_m: (0.5 * slice).hypot(self.half_width_m) }
    }

    /// `n` equal discs (at least one) in each of two rows, a quarter of the
    /// width either side of the axis: smaller discs than one row can have
    /// (their radius is under half the width once the slices are short), so
    /// a tighter bound near obstacles, for twice the discs.
    #[must_use]
    pub fn two_row_disc_cover(&self, n: usize) -> DiscCover {
        let n = n.max(1);
        let slice = self.length_m() / n as Real;
        let quarter = 0.5 * self.half_width_m;
        let centres_in_vehicle = (0..2 * n)
            .map(|i| {
                let x = -self.rear_m + ((i / 2) as Real + 0.5) * slice;
                Point2::new(x, if i % 2 == 0 { -quarter } else { quarter })
            })
            .collect();
        DiscCover { centres_in_vehicle, radius_m: (0.5 * slice).hypot(quarter) }
    }

    /// A cover whose discs are about as long as the body is wide, so they bulge
    /// past the sides by at most about 40 % of the half width.
    #[must_use]
    pub fn default_disc_cover(&self) -> DiscCover {
        self.disc_cover((self.length_m() / self.width_m()).ceil() as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d_f64::query::PointQuery;
    use proptest::prelude::*;

    fn pose() -> impl Strategy<Value = Pose2> {
        (-50.0..50.0_f64, -50.0..50.0_f64, -4.0..4.0_f64).prop_map(|(x, y, t)| Pose2::new(x, y, t))
    }

    proptest! {
        #[test]
        fn a_placed_pose_places_the_body_bit_for_bit(p in pose()) {
            let fp = Footprint::of(&VehicleParams::tpcap());
            let placed = PlacedPose::new(p);
            let bits = |c: [Point2; 4]| c.map(|q| [q.x.to_bits(), q.y.to_bits()]);
            prop_assert_eq!(bits(fp.corners_at_placed(&placed)), bits(fp.corners_at(&p)));
            let (a, b) = (fp.world_from_placed_body(&placed), fp.world_from_body(&p));
            let parts = |i: Isometry2| [i.translation.x, i.translation.y, i.rotation.re, i.rotation.im].map(Real::to_bits);
            prop_assert_eq!(parts(a), parts(b));
            // The old way: the heading's own sine and cosine.
            let (s, c) = p.theta().sin_cos();
            prop_assert_eq!([a.rotation.re.to_bits(), a.rotation.im.to_bits()], [c.to_bits(), s.to_bits()]);
        }

        #[test]
        fn corners_and_parry_shape_agree(p in pose(), u in 0.0..1.0_f64, v in 0.0..1.0_f64) {
            let fp = Footprint::of(&VehicleParams::gaz_a65r32());
            let iso = fp.world_from_body(&p);
            let shape = fp.cuboid();
            for c in fp.corners_at(&p) {
                // Each corner lies on the parry shape's boundary.
                let d = shape.distance_to_point(&iso, &c, true);
                prop_assert!(d < 1e-9, "corner {c:?} is {d} m off the shape");
            }
            // An interior point by bilinear combination of the corners is inside.
            let [a, b, c, _] = fp.corners_at(&p);
            let inner = a + (b - a) * u + (c - b) * v;
            prop_assert!(shape.contains_point(&iso, &inner) || shape.distance_to_point(&iso, &inner, true) < 1e-9);
        }

        #[test]
        fn disc_cover_contains_the_rectangle(p in pose(), n in 1..8_usize, u in 0.0..=1.0_f64, v in 0.0..=1.0_f64) {
            let fp = Footprint::of(&VehicleParams::tpcap());
            let cover = fp.disc_cover(n);
            let [a, b, c, _] = fp.corners_at(&p);
            let q = a + (b - a) * u + (c - b) * v;
            let inside = cover.centres_at(&p).any(|centre| (q - centre).norm() <= cover.radius_m + 1e-9);
            prop_assert!(inside, "point {q:?} of the body is outside every disc");
            let rows = fp.two_row_disc_cover(n);
            let inside = rows.centres_at(&p).any(|centre| (q - centre).norm() <= rows.radius_m + 1e-9);
            prop_assert!(inside, "point {q:?} of the body is outside every disc of two rows");
        }

        #[test]
        fn no_body_point_moves_farther_than_the_displacement_bound(a in pose(), b in pose(), u in 0.0..=1.0_f64, v in 0.0..=1.0_f64) {
            let fp = Footprint::of(&VehicleParams::gaz_a65r32());
            let [r0, r1, r2, _] = fp.corners_in_vehicle();
            let q = r0 + (r1 - r0) * u + (r2 - r1) * v;
            let moved = (a.transform_point(q) - b.transform_point(q)).norm();
            prop_assert!(moved <= fp.displacement_bound_m(&a, &b) + 1e-9);
        }
    }

    #[test]
    fn default_cover_is_tight_for_the_bus() {
        let fp = Footprint::of(&VehicleParams::gaz_a65r32());
        let cover = fp.default_disc_cover();
        assert_eq!(cover.centres_in_vehicle.len(), 4);
        assert!(cover.radius_m < 1.45 * 0.5 * fp.width_m());
        assert!((fp.length_m() - 7.14).abs() < 1e-12);
    }
}
