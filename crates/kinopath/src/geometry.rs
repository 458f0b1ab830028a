//! Exact geometry against the obstacles as given, not the grid: the distance
//! from the vehicle's footprint rectangle to every obstacle, by parry. The
//! benchmarks judge paths with it, independently of the planner's own
//! (grid-based) collision check.

use crate::scenario::Obstacle;
use kinopath_vehicle_model::parry::query;
use kinopath_vehicle_model::parry::shape::{Ball, Polyline};
use kinopath_vehicle_model::{Footprint, Isometry2, PlacedPose, Point2, Pose2, Real, Vector2};

/// Whether `p` lies inside the closed polygon `poly` (even–odd rule).
#[must_use]
pub fn point_in_polygon(poly: &[Point2], p: Point2) -> bool {
    let mut inside = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// The least distance from the footprint at `pose` to `obstacles`, m; 0 when
/// the footprint overlaps one. Polygons are measured to their closed boundary,
/// with a containment test either way (a body wholly inside an obstacle, or an
/// obstacle wholly inside the body, counts as overlap); segments as polylines,
/// circles as balls. Infinite without obstacles. This is the judge of tests
/// and benchmarks, by parry; the planner's own exact measure is
/// [`ExactObstacles`], written independently of it.
#[must_use]
pub fn footprint_clearance_m(obstacles: &[Obstacle], footprint: &Footprint, pose: &Pose2) -> Real {
    let body = footprint.cuboid();
    let at = footprint.world_from_body(pose);
    let corners = footprint.corners_at(pose);
    obstacles
        .iter()
        .map(|o| match o {
            Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => {
                let Some(poly) = o.polygon() else { return Real::INFINITY };
                let mut ring = poly.clone();
                ring.push(poly[0]);
                let boundary = Polyline::new(ring, None);
                let d = query::distance(&at, &body, &Isometry2::identity(), &boundary).unwrap_or(Real::INFINITY);
                let overlap =
                    point_in_polygon(&poly, corners[0]) || poly.iter().any(|p| point_in_polygon(&corners, *p));
                if overlap { 0.0 } else { d }
            }
            Obstacle::Segment { a, b } => {
                let line = Polyline::new(vec![Point2::new(a[0], a[1]), Point2::new(b[0], b[1])], None);
                query::distance(&at, &body, &Isometry2::identity(), &line).unwrap_or(Real::INFINITY)
            }
            Obstacle::Circle { centre, radius_m } => {
                let ball = Ball::new(*radius_m);
                let iso = Isometry2::new(Vector2::new(centre[0], centre[1]), 0.0);
                query::distance(&at, &body, &iso, &ball).unwrap_or(Real::INFINITY)
            }
        })
        .fold(Real::INFINITY, Real::min)
}

/// One obstacle, ready for [`ExactObstacles::clearance_m`].
#[derive(Clone, Debug)]
enum Shape {
    /// A closed polygon (either winding, convex or not): its vertices.
    Polygon(Vec<Point2>),
    /// A segment.
    Segment(Point2, Point2),
    /// A circle: centre and radius.
    Circle(Point2, Real),
}

/// The obstacles as given, prepared for many exact distance queries against
/// the footprint (the pocket search measures tens of thousands of poses).
/// The same measure as [`footprint_clearance_m`] in closed form, without
/// parry: in the body's frame the footprint is an axis-aligned box, and the
/// distance between it and a segment is 0 when they cross, else the least of
/// the segment's ends to the box and the box's corners to the segment.
#[derive(Clone, Debug)]
pub struct ExactObstacles {
    /// Each shape with its bounding box, `(min, max)`, to skip far shapes.
    shapes: Vec<(Shape, Point2, Point2)>,
}

/// The squared distance from `p` to the segment `ab`.
fn point_segment_sq(p: Point2, a: Point2, b: Point2) -> Real {
    let (ab, ap) = (b - a, p - a);
    let t = (ap.dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    if t.is_nan() { ap.norm_squared() } else { (ap - ab * t).norm_squared() }
}

/// The box `[-hx, hx] × [-hy, hy]` (the body, in its own frame centred on it).
#[derive(Clone, Copy)]
struct Body {
    hx: Real,
    hy: Real,
}

impl Body {
    fn corners(self) -> [Point2; 4] {
        let (x, y) = (self.hx, self.hy);
        [Point2::new(x, y), Point2::new(-x, y), Point2::new(-x, -y), Point2::new(x, -y)]
    }

    /// The squared distance from `p` to the box, 0 inside.
    fn to_point_sq(self, p: Point2) -> Real {
        let (dx, dy) = ((p.x.abs() - self.hx).max(0.0), (p.y.abs() - self.hy).max(0.0));
        dx * dx + dy * dy
    }

    /// The squared distance from the bounding box of the segment `ab` to the
    /// box: a lower bound on the segment's.
    fn box_gap_sq(self, a: Point2, b: Point2) -> Real {
        let gap = |lo: Real, hi: Real, half: Real| (lo - half).max(-half - hi).max(0.0);
        let (gx, gy) = (gap(a.x.min(b.x), a.x.max(b.x), self.hx), gap(a.y.min(b.y), a.y.max(b.y), self.hy));
        gx * gx + gy * gy
    }

    /// Whether the segment `ab` meets the box (Liang–Barsky clipping).
    fn meets(self, a: Point2, b: Point2) -> bool {
        let d = b - a;
        let (mut t0, mut t1) = (0.0, 1.0);
        for (p, q) in [(-d.x, a.x + self.hx), (d.x, self.hx - a.x), (-d.y, a.y + self.hy), (d.y, self.hy - a.y)] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = Real::max(t0, r);
                } else {
                    t1 = Real::min(t1, r);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }

    /// The squared distance from the segment `ab` to the box, 0 when they
    /// meet: the least of the segment's ends to the box and the box's
    /// corners to the segment (two disjoint convex polygons are nearest at a
    /// vertex of one).
    fn to_segment_sq(self, a: Point2, b: Point2) -> Real {
        if self.meets(a, b) {
            return 0.0;
        }
        let ends = self.to_point_sq(a).min(self.to_point_sq(b));
        self.corners().iter().fold(ends, |m, &c| m.min(point_segment_sq(c, a, b)))
    }
}

impl ExactObstacles {
    /// Prepares `obstacles`.
    #[must_use]
    pub fn new(obstacles: &[Obstacle]) -> Self {
        let bounds = |pts: &[Point2]| {
            let lo = pts.iter().fold(Point2::new(Real::INFINITY, Real::INFINITY), |m, p| m.inf(p));
            let hi = pts.iter().fold(Point2::new(Real::NEG_INFINITY, Real::NEG_INFINITY), |m, p| m.sup(p));
            (lo, hi)
        };
        let shapes = obstacles
            .iter()
            .filter_map(|o| match o {
                Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => {
                    let vertices = o.polygon()?;
                    let (lo, hi) = bounds(&vertices);
                    Some((Shape::Polygon(vertices), lo, hi))
                }
                Obstacle::Segment { a, b } => {
                    let (a, b) = (Point2::new(a[0], a[1]), Point2::new(b[0], b[1]));
                    let (lo, hi) = bounds(&[a, b]);
                    Some((Shape::Segment(a, b), lo, hi))
                }
                Obstacle::Circle { centre, radius_m } => {
                    let (c, r) = (Point2::new(centre[0], centre[1]), *radius_m);
                    Some((Shape::Circle(c, r), Point2::new(c.x - r, c.y - r), Point2::new(c.x + r, c.y + r)))
                }
            })
            .collect();
        Self { shapes }
    }

    /// The least distance from the footprint at `pose` to the obstacles, m;
    /// 0 on overlap, infinite without obstacles, as [`footprint_clearance_m`].
    /// The shape of the nearest bounding box is measured first; then a shape
    /// whose bounding box is farther from the body's bounding circle than
    /// the least distance so far, or a polygon edge whose bounding box (in
    /// the body's frame) is, is not measured.
    #[must_use]
    pub fn clearance_m(&self, footprint: &Footprint, pose: &Pose2) -> Real {
        self.clearance_at(footprint, &PlacedPose::new(*pose))
    }

    /// [`Self::clearance_m`] at a placed pose (its sine and cosine already taken).
    #[must_use]
    pub fn clearance_at(&self, footprint: &Footprint, pose: &PlacedPose) -> Real {
        let world_from_body = footprint.world_from_placed_body(pose);
        let half = footprint.cuboid().half_extents;
        let body = Body { hx: half.x, hy: half.y };
        let to_body = world_from_body.inverse();
        let centre = Point2::from(world_from_body.translation.vector);
        let radius = half.norm();
        // The squared distance from the body's centre to a shape's bounding
        // box; the body is within `radius` of its centre.
        let gap_sq = |lo: &Point2, hi: &Point2| {
            let (dx, dy) =
                ((lo.x - centre.x).max(centre.x - hi.x).max(0.0), (lo.y - centre.y).max(centre.y - hi.y).max(0.0));
            dx * dx + dy * dy
        };
        // The distance to one shape, where it is below `best`.
        let measure = |shape: &Shape, lo: &Point2, hi: &Point2, best: Real| match shape {
            Shape::Polygon(vertices) => {
                let n = vertices.len();
                let mut a = to_body * vertices[n - 1];
                let mut d2 = Real::INFINITY;
                for v in vertices {
                    let b = to_body * v;
                    // An edge whose bounding box is, in the body's frame, no
                    // nearer the body than the least distance so far cannot lower it.
                    if body.box_gap_sq(a, b) < d2.min(best * best) {
                        d2 = d2.min(body.to_segment_sq(a, b));
                    }
                    a = b;
                }
                // No edge meets the body: it is wholly inside the polygon or
                // wholly out (and out when its centre is off the polygon's box).
                let inside = d2 > 0.0
                    && (lo.x..=hi.x).contains(&centre.x)
                    && (lo.y..=hi.y).contains(&centre.y)
                    && point_in_polygon(vertices, centre);
                if inside { 0.0 } else { d2.sqrt() }
            }
            Shape::Segment(a, b) => body.to_segment_sq(to_body * a, to_body * b).sqrt(),
            Shape::Circle(c, r) => (body.to_point_sq(to_body * c).sqrt() - r).max(0.0),
        };
        // The shape of the nearest bounding box first, so that the least
        // distance so far rules out the others early.
        let Some((_, first)) = self
            .shapes
            .iter()
            .enumerate()
            .map(|(i, (_, lo, hi))| (gap_sq(lo, hi), i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
        else {
            return Real::INFINITY;
        };
        let (shape, lo, hi) = &self.shapes[first];
        let mut best = measure(shape, lo, hi, Real::INFINITY);
        for (i, (shape, lo, hi)) in self.shapes.iter().enumerate() {
            // `hypot(gap) − radius ≥ best`, compared squared.
            if i == first || gap_sq(lo, hi) >= (best + radius) * (best + radius) {
                continue;
            }
            best = best.min(measure(shape, lo, hi, best));
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::VehicleParams;
    use proptest::prelude::*;

    /// An obstacle near the origin: a polygon of 3–6 vertices about a centre
    /// (convex or not), a segment or a circle.
    fn obstacle() -> impl Strategy<Value = Obstacle> {
        let point = || (-8.0..8.0_f64, -8.0..8.0_f64);
        prop_oneof![
            (point(), prop::collection::vec((0.2..12.0_f64, 0.0..1.0_f64), 3..7)).prop_map(|((cx, cy), spokes)| {
                let n = spokes.len() as Real;
                let vertices = spokes
                    .iter()
                    .enumerate()
                    .map(|(i, &(r, jitter))| {
                        let a = (i as Real + 0.8 * jitter) / n * std::f64::consts::TAU;
                        [cx + r * a.cos(), cy + r * a.sin()]
                    })
                    .collect();
                Obstacle::Polygon { vertices }
            }),
            (point(), point()).prop_map(|((ax, ay), (bx, by))| Obstacle::Segment { a: [ax, ay], b: [bx, by] }),
            (point(), 0.1..2.0_f64).prop_map(|((x, y), r)| Obstacle::Circle { centre: [x, y], radius_m: r }),
        ]
    }

    proptest! {
        #[test]
        fn the_closed_form_measure_agrees_with_parry(
            obstacles in prop::collection::vec(obstacle(), 1..4),
            x in -6.0..6.0_f64, y in -6.0..6.0_f64, theta in -3.2..3.2_f64,
        ) {
            let fp = Footprint::of(&VehicleParams::tpcap());
            let pose = Pose2::new(x, y, theta);
            let judge = footprint_clearance_m(&obstacles, &fp, &pose);
            let ours = ExactObstacles::new(&obstacles).clearance_m(&fp, &pose);
            prop_assert!((judge - ours).abs() < 1e-9, "parry {judge}, closed form {ours}");
        }
    }

    #[test]
    fn clearance_to_a_box_beside_and_around_the_body() {
        let fp = Footprint::of(&VehicleParams::tpcap());
        let pose = Pose2::new(0.0, 0.0, 0.0);
        // A square 1 m to the left of the body's side.
        let half = 0.5 * fp.width_m();
        let square = |y0: Real, size: Real| Obstacle::Polygon {
            vertices: vec![[0.0, y0], [size, y0], [size, y0 + size], [0.0, y0 + size]],
        };
        let c = footprint_clearance_m(&[square(half + 1.0, 1.0)], &fp, &pose);
        assert!((c - 1.0).abs() < 1e-9, "{c}");
        // Overlapping, and a huge polygon swallowing the body: 0.
        assert_eq!(footprint_clearance_m(&[square(half - 0.1, 1.0)], &fp, &pose), 0.0);
        let around = Obstacle::Polygon { vertices: vec![[-50.0, -50.0], [50.0, -50.0], [50.0, 50.0], [-50.0, 50.0]] };
        assert_eq!(footprint_clearance_m(&[around], &fp, &pose), 0.0);
        assert!(footprint_clearance_m(&[], &fp, &pose).is_infinite());
        let ball = Obstacle::Circle { centre: [0.0, -(half + 2.0)], radius_m: 0.5 };
        assert!((footprint_clearance_m(&[ball], &fp, &pose) - 1.5).abs() < 1e-9);
    }
}
