//! Exact geometry against the obstacles as given, not the grid: the distance
//! from the vehicle's footprint rectangle to every obstacle, by parry. The
//! benchmarks judge paths with it, independently of the planner's own
//! (grid-based) collision check.

use crate::scenario::Obstacle;
use kinopath_vehicle_model::parry::query;
use kinopath_vehicle_model::parry::shape::{Ball, Polyline};
use kinopath_vehicle_model::{Footprint, Isometry2, Point2, Pose2, Real, Vector2};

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
/// circles as balls. Infinite without obstacles. To measure many poses
/// against the same obstacles, build [`ExactObstacles`] once.
#[must_use]
pub fn footprint_clearance_m(obstacles: &[Obstacle], footprint: &Footprint, pose: &Pose2) -> Real {
    ExactObstacles::new(obstacles).clearance_m(footprint, pose)
}

/// One obstacle's shape, ready for distance queries.
#[derive(Clone)]
enum Shape {
    /// A polygon: its closed boundary and its vertices (for containment).
    Polygon { boundary: Polyline, vertices: Vec<Point2> },
    /// A segment, as a two-point polyline.
    Segment(Polyline),
    /// A circle, as a ball at its centre.
    Circle(Ball, Isometry2),
}

/// The obstacles as given, each prepared once for exact distance queries
/// against the footprint (see [`footprint_clearance_m`]).
#[derive(Clone)]
pub struct ExactObstacles {
    /// Each shape with its bounding box, `(min, max)`, to skip far shapes.
    shapes: Vec<(Shape, Point2, Point2)>,
}

impl ExactObstacles {
    /// Prepares `obstacles`.
    #[must_use]
    pub fn new(obstacles: &[Obstacle]) -> Self {
        let bounds = |pts: &[Point2]| {
            let lo = pts
                .iter()
                .fold(Point2::new(Real::INFINITY, Real::INFINITY), |m, p| Point2::new(m.x.min(p.x), m.y.min(p.y)));
            let hi = pts.iter().fold(Point2::new(Real::NEG_INFINITY, Real::NEG_INFINITY), |m, p| {
                Point2::new(m.x.max(p.x), m.y.max(p.y))
            });
            (lo, hi)
        };
        let shapes = obstacles
            .iter()
            .filter_map(|o| match o {
                Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => {
                    let vertices = o.polygon()?;
                    let mut ring = vertices.clone();
                    ring.push(vertices[0]);
                    let (lo, hi) = bounds(&vertices);
                    Some((Shape::Polygon { boundary: Polyline::new(ring, None), vertices }, lo, hi))
                }
                Obstacle::Segment { a, b } => {
                    let pts = vec![Point2::new(a[0], a[1]), Point2::new(b[0], b[1])];
                    let (lo, hi) = bounds(&pts);
                    Some((Shape::Segment(Polyline::new(pts, None)), lo, hi))
                }
                Obstacle::Circle { centre, radius_m } => {
                    let (c, r) = (Point2::new(centre[0], centre[1]), *radius_m);
                    let iso = Isometry2::new(Vector2::new(c.x, c.y), 0.0);
                    Some((
                        Shape::Circle(Ball::new(r), iso),
                        Point2::new(c.x - r, c.y - r),
                        Point2::new(c.x + r, c.y + r),
                    ))
                }
            })
            .collect();
        Self { shapes }
    }

    /// The least distance from the footprint at `pose` to the obstacles, m,
    /// as [`footprint_clearance_m`]. A shape whose bounding box is farther
    /// from the body's bounding circle than the least distance so far is not
    /// measured.
    #[must_use]
    pub fn clearance_m(&self, footprint: &Footprint, pose: &Pose2) -> Real {
        let body = footprint.cuboid();
        let at = footprint.world_from_body(pose);
        let corners = footprint.corners_at(pose);
        let centre = at.translation.vector;
        let radius = body.half_extents.norm();
        let mut best = Real::INFINITY;
        for (shape, lo, hi) in &self.shapes {
            let (dx, dy) =
                ((lo.x - centre.x).max(centre.x - hi.x).max(0.0), (lo.y - centre.y).max(centre.y - hi.y).max(0.0));
            if dx.hypot(dy) - radius >= best {
                continue;
            }
            let d = match shape {
                Shape::Polygon { boundary, vertices } => {
                    let overlap = point_in_polygon(vertices, corners[0])
                        || vertices.iter().any(|p| point_in_polygon(&corners, *p));
                    if overlap {
                        0.0
                    } else {
                        query::distance(&at, &body, &Isometry2::identity(), boundary).unwrap_or(Real::INFINITY)
                    }
                }
                Shape::Segment(line) => {
                    query::distance(&at, &body, &Isometry2::identity(), line).unwrap_or(Real::INFINITY)
                }
                Shape::Circle(ball, iso) => query::distance(&at, &body, iso, ball).unwrap_or(Real::INFINITY),
            };
            best = best.min(d);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_vehicle_model::VehicleParams;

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
