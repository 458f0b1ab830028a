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
/// circles as balls. Infinite without obstacles.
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
