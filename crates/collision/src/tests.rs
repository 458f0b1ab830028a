//! Tests of the pose and motion checks.

use super::*;
use crate::sweep::convex_hull;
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
