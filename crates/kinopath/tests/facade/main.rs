//! The facade's integration tests, one binary: loaders and fixtures,
//! planning checked by an independent exact geometry test, and driving.

mod driving;
mod loaders;
mod movingai;
mod planning;

use kinopath::scenario::Obstacle;
use kinopath::vehicle_model::parry::query;
use kinopath::vehicle_model::parry::shape::{Ball, Polyline};
use kinopath::vehicle_model::{Footprint, Isometry2, Point2, Pose2, Vector2};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn fixture(rel: &str) -> String {
    fixtures().join(rel).to_string_lossy().into_owned()
}

/// A scratch file with the given contents, in a folder unique to the test.
fn scratch(test: &str, name: &str, contents: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("kinopath-tests-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path.to_string_lossy().into_owned()
}

fn point_in_polygon(poly: &[Point2], p: Point2) -> bool {
    let mut c = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            c = !c;
        }
    }
    c
}

/// Exact clearance of the footprint at `pose` to the obstacles as given (not
/// the grid), m; 0 when they overlap. Uses parry: the footprint is a cuboid,
/// polygons are their closed boundary plus a containment test either way,
/// segments are polylines and circles balls.
fn clearance(obstacles: &[Obstacle], fp: &Footprint, pose: &Pose2) -> f64 {
    let body = fp.cuboid();
    let at = fp.world_from_body(pose);
    let corners = fp.corners_at(pose);
    obstacles
        .iter()
        .map(|o| match o {
            Obstacle::Polygon { .. } | Obstacle::Rectangle { .. } => {
                let poly = o.polygon().expect("polygons have outlines");
                let mut pts = poly.clone();
                pts.push(poly[0]);
                let boundary = Polyline::new(pts, None);
                let d = query::distance(&at, &body, &Isometry2::identity(), &boundary).unwrap();
                let inside = point_in_polygon(&poly, corners[0]) || poly.iter().any(|p| point_in_polygon(&corners, *p));
                if inside { 0.0 } else { d }
            }
            Obstacle::Segment { a, b } => {
                let line = Polyline::new(vec![Point2::new(a[0], a[1]), Point2::new(b[0], b[1])], None);
                query::distance(&at, &body, &Isometry2::identity(), &line).unwrap()
            }
            Obstacle::Circle { centre, radius_m } => {
                let ball = Ball::new(*radius_m);
                let iso = Isometry2::new(Vector2::new(centre[0], centre[1]), 0.0);
                query::distance(&at, &body, &iso, &ball).unwrap()
            }
        })
        .fold(f64::INFINITY, f64::min)
}
