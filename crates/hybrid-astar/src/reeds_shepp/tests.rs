//! Tests of the whole module: lengths against OMPL, the words found, the
//! sampling of paths, and properties of the solutions on random poses.

use super::{Gear, MAX_PIECES_PER_SEGMENT, Path, Segment, Steer, all_paths, cheapest_m, distance_m, shortest_path};
use kinopath_vehicle_model::{Pose2, Real, arc_pose};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

use crate::test_support::{nearby, pose, radius, reference_rows};

fn assert_reaches(path: &Path, start: &Pose2, goal: &Pose2, radius_m: Real) {
    let end = path.end_pose(start, radius_m);
    assert!(end.distance_to(goal) <= 1e-9, "{} from {start:?} ends at {end:?}, not {goal:?}", path.word());
    assert!(end.heading_error_to(goal) <= 1e-9, "{} from {start:?} ends at {end:?}, not {goal:?}", path.word());
}

#[test]
fn lengths_match_ompl_and_paths_reach_the_goal() {
    let rows = reference_rows();
    assert!(rows.len() >= 2000, "only {} rows", rows.len());
    let mut max_error_m: Real = 0.0;
    let mut max_miss_m: Real = 0.0;
    let mut words = std::collections::BTreeSet::new();
    for row in &rows {
        let d = distance_m(&row.start, &row.goal, row.radius_m).expect("valid input");
        let error = (d - row.rs_length_m).abs();
        assert!(error <= 1e-6, "{:?} -> {:?} r {}: {d} vs OMPL {}", row.start, row.goal, row.radius_m, row.rs_length_m);
        max_error_m = max_error_m.max(error);

        let path = shortest_path(&row.start, &row.goal, row.radius_m).expect("valid input");
        assert_eq!(path.length_m(), d);
        assert_reaches(&path, &row.start, &row.goal, row.radius_m);
        let samples = path.sample(&row.start, row.radius_m, 0.25);
        let (last, _) = samples.last().copied().expect("at least the start");
        assert_eq!(last, path.end_pose(&row.start, row.radius_m));
        max_miss_m = max_miss_m.max(last.distance_to(&row.goal));
        words.insert(path.word());
    }
    eprintln!(
        "{} rows, max |length - OMPL| = {max_error_m:e} m, max end miss = {max_miss_m:e} m, {} distinct words",
        rows.len(),
        words.len()
    );
}

#[test]
fn every_family_is_the_shortest_somewhere() {
    // Each family must win on some row, or its formula is never exercised as the answer.
    let mut families = std::collections::BTreeSet::new();
    for row in reference_rows() {
        let path = shortest_path(&row.start, &row.goal, row.radius_m).expect("valid input");
        let shape: String = path.segments.iter().map(|s| if s.steer == Steer::Straight { 'S' } else { 'C' }).collect();
        families.insert(shape);
    }
    for family in ["CSC", "CCC", "CCCC", "CCSC", "CSCC", "CCSCC"] {
        assert!(families.contains(family), "{family} never shortest; seen {families:?}");
    }
}

#[test]
fn identical_poses_give_the_empty_path() {
    let p = Pose2::new(3.0, -4.0, 2.0);
    let path = shortest_path(&p, &p, 2.0).expect("valid input");
    assert!(path.segments.is_empty());
    assert_eq!(path.length_m(), 0.0);
    assert_eq!(path.word(), "");
    assert_eq!(path.cusp_count(), 0);
    assert_eq!(path.shortest_segment_m(), 0.0);
    assert_eq!(distance_m(&p, &p, 2.0), Some(0.0));
    assert_eq!(path.sample(&p, 2.0, 0.1), vec![(p, Gear::Forward)]);
    assert!(all_paths(&p, &p, 2.0).contains(&path));
}

#[test]
fn straight_ahead_and_behind_are_single_segments() {
    let start = Pose2::new(1.0, 1.0, 0.5);
    let ahead = arc_pose(start, 0.0, 7.0);
    let behind = arc_pose(start, 0.0, -7.0);
    let path = shortest_path(&start, &ahead, 3.0).expect("valid input");
    assert_eq!(path.word(), "S+");
    assert!((path.length_m() - 7.0).abs() < 1e-12);
    let path = shortest_path(&start, &behind, 3.0).expect("valid input");
    assert_eq!(path.word(), "S-");
    assert_eq!(path.cusp_count(), 0);
}

#[test]
fn backward_left_follows_the_left_circle_in_reverse() {
    // A quarter turn reversing on the left circle: the heading decreases and the car
    // ends behind and to the left of where it started.
    let start = Pose2::new(0.0, 0.0, 0.0);
    let r = 2.0;
    let goal = arc_pose(start, 1.0 / r, -FRAC_PI_2 * r);
    assert!((goal.x() + r).abs() < 1e-12 && (goal.y() - r).abs() < 1e-12);
    assert!((goal.theta() + FRAC_PI_2).abs() < 1e-12);
    let path = shortest_path(&start, &goal, r).expect("valid input");
    assert_eq!(path.word(), "L-");
    assert!((path.length_m() - FRAC_PI_2 * r).abs() < 1e-12);
}

#[test]
fn words_cusps_and_shortest_segment() {
    let path = Path {
        segments: vec![
            Segment { steer: Steer::Left, gear: Gear::Forward, length_m: 1.0 },
            Segment { steer: Steer::Straight, gear: Gear::Forward, length_m: 0.5 },
            Segment { steer: Steer::Right, gear: Gear::Backward, length_m: 2.0 },
            Segment { steer: Steer::Left, gear: Gear::Forward, length_m: 0.25 },
        ],
    };
    assert_eq!(path.word(), "L+S+R-L+");
    assert_eq!(path.cusp_count(), 2);
    assert_eq!(path.shortest_segment_m(), 0.25);
    assert_eq!(path.length_m(), 3.75);
}

#[test]
fn sampling_labels_gears_and_splits_evenly() {
    use Gear::{Backward as B, Forward as F};
    let r = 1.0;
    let path = Path {
        segments: vec![
            Segment { steer: Steer::Left, gear: Gear::Forward, length_m: 1.0 },
            Segment { steer: Steer::Straight, gear: Gear::Backward, length_m: 0.5 },
        ],
    };
    let start = Pose2::new(0.0, 0.0, 0.0);
    let samples = path.sample(&start, r, 0.3);
    // ⌈1/0.3⌉ = 4 pieces, then ⌈0.5/0.3⌉ = 2 pieces, plus the start.
    assert_eq!(samples.len(), 1 + 4 + 2);
    let gears: Vec<Gear> = samples.iter().map(|&(_, g)| g).collect();
    assert_eq!(gears, [F, F, F, F, F, B, B]);
    let cusp = arc_pose(start, 1.0, 1.0);
    assert_eq!(samples[4].0, cusp);
    assert_eq!(samples[6].0, path.end_pose(&start, r));
    assert_eq!(samples[5].0, arc_pose(cusp, 0.0, -0.25));

    for bad_step in [0.0, -1.0, Real::NAN, Real::INFINITY] {
        let coarse = path.sample(&start, r, bad_step);
        assert_eq!(coarse, vec![(start, F), (path.end_pose(&start, r), B)]);
    }
}

#[test]
fn tiny_steps_are_bounded() {
    let path = Path { segments: vec![Segment { steer: Steer::Straight, gear: Gear::Forward, length_m: 1.0 }] };
    let start = Pose2::new(0.0, 0.0, 0.0);
    let samples = path.sample(&start, 1.0, 1e-300);
    assert_eq!(samples.len(), MAX_PIECES_PER_SEGMENT + 1);
    assert_eq!(samples.last().map(|s| s.0), Some(path.end_pose(&start, 1.0)));
}

#[test]
fn a_dearer_reverse_makes_a_goal_behind_cost_more() {
    let start = Pose2::new(1.0, 1.0, 0.5);
    let behind = arc_pose(start, 0.0, -7.0);
    assert!((cheapest_m(&start, &behind, 3.0, 1.0, 1.0).unwrap() - 7.0).abs() < 1e-12);
    // Straight back at twice the rate, or some word with less reversing.
    let dear = cheapest_m(&start, &behind, 3.0, 1.0, 2.0).unwrap();
    assert!(dear > 7.0 + 1e-6 && dear <= 14.0 + 1e-12, "{dear}");
    // A goal ahead is driven forwards at the forward rate.
    let ahead = arc_pose(start, 0.0, 7.0);
    assert!((cheapest_m(&start, &ahead, 3.0, 1.0, 2.0).unwrap() - 7.0).abs() < 1e-12);
    assert_eq!(cheapest_m(&start, &start, 3.0, 1.0, 2.0), Some(0.0));
    assert_eq!(cheapest_m(&start, &ahead, Real::NAN, 1.0, 2.0), None);
}

#[test]
fn invalid_input_gives_none() {
    let a = Pose2::new(0.0, 0.0, 0.0);
    let b = Pose2::new(3.0, 1.0, 1.0);
    for r in [0.0, -1.0, Real::NAN, Real::INFINITY, Real::NEG_INFINITY] {
        assert_eq!(shortest_path(&a, &b, r), None);
        assert_eq!(distance_m(&a, &b, r), None);
        assert!(all_paths(&a, &b, r).is_empty());
    }
    for bad in [Pose2::new(Real::NAN, 0.0, 0.0), Pose2::new(0.0, Real::INFINITY, 0.0), Pose2::new(0.0, 0.0, Real::NAN)]
    {
        assert_eq!(shortest_path(&a, &bad, 1.0), None);
        assert_eq!(shortest_path(&bad, &a, 1.0), None);
        assert_eq!(distance_m(&bad, &a, 1.0), None);
        assert!(all_paths(&bad, &a, 1.0).is_empty());
    }
    // A radius so small that the normalised goal overflows.
    assert_eq!(shortest_path(&a, &Pose2::new(1e300, 0.0, 0.0), 1e-300), None);
    // Path methods never make NaN from a bad radius.
    let path = shortest_path(&a, &b, 1.0).expect("valid input");
    assert_eq!(path.end_pose(&a, Real::NAN), a);
    assert_eq!(path.sample(&a, -1.0, 0.1).len(), 1);
}

#[test]
fn huge_coordinates_never_give_nan() {
    let a = Pose2::new(0.0, 0.0, 0.3);
    let b = Pose2::new(1e200, -1e200, -2.0);
    if let Some(path) = shortest_path(&a, &b, 1.0) {
        assert!(path.length_m().is_finite());
        let end = path.end_pose(&a, 1.0);
        assert!(end.is_finite());
    }
    for path in all_paths(&a, &b, 1.0) {
        assert!(path.segments.iter().all(|s| s.length_m.is_finite()));
    }
}

proptest! {
    #[test]
    fn distance_is_symmetric(a in pose(), b in pose(), r in radius()) {
        let ab = distance_m(&a, &b, r).expect("valid input");
        let ba = distance_m(&b, &a, r).expect("valid input");
        prop_assert!((ab - ba).abs() <= 1e-7, "{ab} vs {ba}");
    }

    #[test]
    fn distance_is_at_least_euclidean(a in pose(), b in pose(), r in radius()) {
        let d = distance_m(&a, &b, r).expect("valid input");
        prop_assert!(d >= a.distance_to(&b) - 1e-9);
    }

    #[test]
    fn triangle_inequality(a in pose(), b in pose(), c in pose(), r in radius()) {
        let ab = distance_m(&a, &b, r).expect("valid input");
        let ac = distance_m(&a, &c, r).expect("valid input");
        let cb = distance_m(&c, &b, r).expect("valid input");
        prop_assert!(ab <= ac + cb + 1e-7, "{ab} > {ac} + {cb}");
    }

    #[test]
    fn samples_reach_the_goal_in_small_steps(a in pose(), b in pose(), r in radius(), step in 0.01..2.0_f64) {
        if let Some(path) = shortest_path(&a, &b, r) {
            prop_assert_eq!(path.sample(&a, r, step).len(), path.sample_count(r, step));
        }
        let path = shortest_path(&a, &b, r).expect("valid input");
        let samples = path.sample(&a, r, step);
        prop_assert_eq!(samples[0].0, a);
        let (last, _) = *samples.last().expect("at least the start");
        prop_assert!(last.distance_to(&b) <= 1e-9 && last.heading_error_to(&b) <= 1e-9, "{last:?} vs {b:?}");
        for pair in samples.windows(2) {
            prop_assert!(pair[0].0.distance_to(&pair[1].0) <= step + 1e-9);
        }
    }

    #[test]
    fn all_paths_reach_the_goal_and_contain_the_shortest(a in pose(), b in pose(), r in radius()) {
        let shortest = shortest_path(&a, &b, r).expect("valid input");
        let all = all_paths(&a, &b, r);
        prop_assert!(all.contains(&shortest));
        prop_assert!(all.len() <= 44);
        for pair in all.windows(2) {
            prop_assert!(pair[0].length_m() <= pair[1].length_m());
        }
        for path in &all {
            prop_assert!((1..=5).contains(&path.segments.len()), "{}", path.word());
            prop_assert!(path.segments.iter().all(|s| s.length_m > 0.0));
            let end = path.end_pose(&a, r);
            prop_assert!(end.distance_to(&b) <= 1e-9 && end.heading_error_to(&b) <= 1e-9,
                "{} ends at {end:?}, not {b:?}", path.word());
        }
    }

    #[test]
    fn the_cheapest_word_is_the_least_cost_of_all_paths(
        a in pose(), b in pose(), r in radius(), forward in 1.0..3.0_f64, backward in 1.0..3.0_f64,
    ) {
        let cost = |p: &Path| -> Real {
            p.segments.iter().map(|s| s.length_m * if s.gear == Gear::Forward { forward } else { backward }).sum()
        };
        let least = all_paths(&a, &b, r).iter().map(cost).fold(Real::INFINITY, Real::min);
        let cheapest = cheapest_m(&a, &b, r, forward, backward).expect("valid input");
        // all_paths drops rounding residue that cheapest_m counts.
        prop_assert!((cheapest - least).abs() <= 1e-9 * (1.0 + least), "{cheapest} vs {least}");
        let shortest = distance_m(&a, &b, r).expect("valid input");
        let unit = cheapest_m(&a, &b, r, 1.0, 1.0).expect("valid input");
        prop_assert!((unit - shortest).abs() <= 1e-9 * (1.0 + shortest), "{unit} vs {shortest}");
        prop_assert!(cheapest >= shortest * forward.min(backward) - 1e-9 * (1.0 + shortest));
    }

    #[test]
    fn nearby_goals_are_reached_exactly((a, b) in pose().prop_flat_map(|a| (Just(a), nearby(a))), r in radius()) {
        for path in all_paths(&a, &b, r) {
            let end = path.end_pose(&a, r);
            prop_assert!(end.distance_to(&b) <= 1e-9 && end.heading_error_to(&b) <= 1e-9,
                "{} ends at {end:?}, not {b:?}", path.word());
        }
        let ab = distance_m(&a, &b, r).expect("valid input");
        let ba = distance_m(&b, &a, r).expect("valid input");
        prop_assert!((ab - ba).abs() <= 1e-7, "{ab} vs {ba}");
    }
}
