//! Dubins curves: the shortest forward-only paths of a car with a bounded turning
//! radius, among the six words LSL, RSR, LSR, RSL, RLR and LRL.
//!
//! The words are solved as in OMPL's `DubinsStateSpace` (after Shkel & Lumelsky), in
//! normalised coordinates: distances in radii, headings measured from the line joining
//! start and goal. Each length is taken from the vector between circle centres rather
//! than from expanded cosine sums, which keeps paths exact when the poses nearly
//! coincide. The tests compare every length against OMPL.
//!
//! Unlike OMPL, poses closer than a millionth of a radius are not taken as one: a goal
//! a hair to the side of, behind, or turned from the start needs about a full loop, and
//! that is what this module returns, so every path ends exactly at its goal.

use crate::reeds_shepp::{piece_count, valid_radius};
use kinopath_vehicle_model::{Pose2, Real, arc_pose};
use std::f64::consts::TAU;

/// An arc within this many radians of a full turn is rounding residue of an arc that
/// should vanish, so it is taken as zero.
const FULL_TURN_SNAP_RAD: Real = 1e-11;

/// How far a squared tangent length may fall below zero and still count as a tangent
/// of length zero; rounding leaves this much residue when two circles just touch.
const TANGENT_SQ_TOLERANCE: Real = 1e-11;

/// The six Dubins words, by the turn of each of the three segments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Word {
    /// Left, straight, left.
    Lsl,
    /// Right, straight, right.
    Rsr,
    /// Left, straight, right.
    Lsr,
    /// Right, straight, left.
    Rsl,
    /// Right, left, right.
    Rlr,
    /// Left, right, left.
    Lrl,
}

impl Word {
    /// All words, in the order the search tries them.
    const ALL: [Word; 6] = [Word::Lsl, Word::Rsr, Word::Rsl, Word::Lsr, Word::Rlr, Word::Lrl];

    /// The curvature sign of each segment: +1 left, 0 straight, −1 right.
    fn turns(self) -> [Real; 3] {
        match self {
            Word::Lsl => [1.0, 0.0, 1.0],
            Word::Rsr => [-1.0, 0.0, -1.0],
            Word::Lsr => [1.0, 0.0, -1.0],
            Word::Rsl => [-1.0, 0.0, 1.0],
            Word::Rlr => [-1.0, 1.0, -1.0],
            Word::Lrl => [1.0, -1.0, 1.0],
        }
    }
}

/// A Dubins path: a word and the length of each of its three segments, metres. Segments
/// may have zero length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path {
    /// The turn of each segment.
    pub word: Word,
    /// Distance driven on each segment, metres, never negative.
    pub lengths_m: [Real; 3],
}

impl Path {
    /// The total distance driven, metres.
    #[must_use]
    pub fn length_m(&self) -> Real {
        self.lengths_m.iter().sum()
    }

    /// The pose reached by driving the path from `start` with turning radius `radius_m`.
    /// A radius that is not finite and positive drives nowhere: the result is `start`.
    #[must_use]
    pub fn end_pose(&self, start: &Pose2, radius_m: Real) -> Pose2 {
        if !valid_radius(radius_m) {
            return *start;
        }
        self.segments(radius_m).fold(*start, |pose, (kappa, length_m)| arc_pose(pose, kappa, length_m))
    }

    /// Poses along the path from `start`.
    ///
    /// Each segment is cut into ⌈length / `step_m`⌉ equal pieces (at most 2¹⁸, so a step
    /// too small for that is widened; a zero-length segment adds nothing), and every pose
    /// is integrated from the exact start of its segment so rounding does not accumulate.
    /// The first pose is `start` and the last is [`Path::end_pose`]. A `step_m` that is not
    /// finite and positive gives just the start and the end pose; a radius that is not
    /// finite and positive gives the start alone.
    #[must_use]
    pub fn sample(&self, start: &Pose2, radius_m: Real, step_m: Real) -> Vec<Pose2> {
        if !valid_radius(radius_m) {
            return vec![*start];
        }
        if !(step_m.is_finite() && step_m > 0.0) {
            return vec![*start, self.end_pose(start, radius_m)];
        }
        let mut poses = vec![*start];
        let mut segment_start = *start;
        for (kappa, length_m) in self.segments(radius_m) {
            let pieces = piece_count(length_m, step_m);
            for k in 1..pieces {
                poses.push(arc_pose(segment_start, kappa, length_m * (k as Real / pieces as Real)));
            }
            let segment_end = arc_pose(segment_start, kappa, length_m);
            if pieces > 0 {
                poses.push(segment_end);
            }
            segment_start = segment_end;
        }
        poses
    }

    /// How many poses [`Path::sample`] gives, counted without sampling.
    #[must_use]
    pub fn sample_count(&self, radius_m: Real, step_m: Real) -> usize {
        if !valid_radius(radius_m) {
            1
        } else if !(step_m.is_finite() && step_m > 0.0) {
            2
        } else {
            1 + self.segments(radius_m).map(|(_, length_m)| piece_count(length_m, step_m)).sum::<usize>()
        }
    }

    /// Each segment's curvature (1/m) and length (m).
    fn segments(&self, radius_m: Real) -> impl Iterator<Item = (Real, Real)> {
        self.word.turns().into_iter().zip(self.lengths_m).map(move |(turn, length_m)| (turn / radius_m, length_m))
    }
}

/// The shortest Dubins path from `start` to `goal` for turning radius `radius_m`.
///
/// `None` when a pose is not finite, or the radius is not finite and positive. Identical
/// poses give a path of zero length.
#[must_use]
pub fn shortest_path(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<Path> {
    all_candidates(start, goal, radius_m)?
        .into_iter()
        .reduce(|best, p| if p.length_m() < best.length_m() { p } else { best })
}

/// Every word's path from `start` to `goal` that exists, shortest first. Empty for
/// invalid input, as for [`shortest_path`].
#[must_use]
pub fn all_paths(start: &Pose2, goal: &Pose2, radius_m: Real) -> Vec<Path> {
    let mut paths = all_candidates(start, goal, radius_m).unwrap_or_default();
    paths.sort_by(|a, b| a.length_m().total_cmp(&b.length_m()));
    paths
}

/// The length of the shortest Dubins path, metres.
#[must_use]
pub fn distance_m(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<Real> {
    shortest_path(start, goal, radius_m).map(|p| p.length_m())
}

/// The paths of every word that reaches the goal, in search order; `None` for invalid
/// input. Identical poses give the zero-length path alone.
fn all_candidates(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<Vec<Path>> {
    if !(start.is_finite() && goal.is_finite() && valid_radius(radius_m)) {
        return None;
    }
    let dx = goal.x() - start.x();
    let dy = goal.y() - start.y();
    if dx == 0.0 && dy == 0.0 && goal.heading_error_to(start) == 0.0 {
        return Some(vec![Path { word: Word::Lsl, lengths_m: [0.0; 3] }]);
    }
    let d = dx.hypot(dy) / radius_m;
    if !d.is_finite() {
        // A tiny radius can overflow the division; such a goal cannot be solved in f64.
        return None;
    }
    // Headings measured from the line joining start and goal.
    let bearing = dy.atan2(dx);
    let alpha = mod2pi(start.theta() - bearing);
    let beta = mod2pi(goal.theta() - bearing);
    let paths = Word::ALL
        .into_iter()
        .filter_map(|word| {
            let lengths = solve(word, d, alpha, beta)?;
            let lengths_m = lengths.map(|l| l * radius_m);
            lengths_m.iter().all(|l| l.is_finite()).then_some(Path { word, lengths_m })
        })
        .collect();
    Some(paths)
}

/// An angle wrapped into [0, 2π), with rounding residue of a full turn taken as zero.
fn mod2pi(angle: Real) -> Real {
    let wrapped = angle.rem_euclid(TAU);
    if TAU - wrapped < FULL_TURN_SNAP_RAD { 0.0 } else { wrapped }
}

/// The segment lengths (radii) of `word` for goal distance `d` (radii) and headings
/// `alpha`, `beta` relative to the start–goal line, if the word reaches the goal.
///
/// Each word is solved from the vector between the centres of its first and last
/// circles, and every length and angle is taken from that one vector. Squared lengths
/// expanded into sums of cosines cancel badly when the poses nearly coincide; the
/// vector keeps the segments consistent with each other, so the path reaches the goal
/// to rounding even there.
fn solve(word: Word, d: Real, alpha: Real, beta: Real) -> Option<[Real; 3]> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    match word {
        Word::Lsl => {
            let (cx, cy) = (d + sa - sb, cb - ca);
            let theta = cy.atan2(cx);
            Some([mod2pi(theta - alpha), cx.hypot(cy), mod2pi(beta - theta)])
        }
        Word::Rsr => {
            let (cx, cy) = (d - sa + sb, ca - cb);
            let theta = cy.atan2(cx);
            Some([mod2pi(alpha - theta), cx.hypot(cy), mod2pi(theta - beta)])
        }
        Word::Rsl => {
            let (cx, cy) = (d - sa - sb, ca + cb);
            let p = cross_tangent_length(cx.hypot(cy))?;
            let theta = cy.atan2(cx) - 2.0_f64.atan2(p);
            Some([mod2pi(alpha - theta), p, mod2pi(beta - theta)])
        }
        Word::Lsr => {
            let (cx, cy) = (d + sa + sb, -ca - cb);
            let p = cross_tangent_length(cx.hypot(cy))?;
            let theta = cy.atan2(cx) - (-2.0_f64).atan2(p);
            Some([mod2pi(theta - alpha), p, mod2pi(theta - beta)])
        }
        Word::Rlr => {
            let (cx, cy) = (d - sa + sb, ca - cb);
            let p = middle_arc(cx.hypot(cy))?;
            let theta = cy.atan2(cx);
            let t = mod2pi(alpha - theta + 0.5 * p);
            Some([t, p, mod2pi(alpha - beta - t + p)])
        }
        Word::Lrl => {
            let (cx, cy) = (d + sa - sb, cb - ca);
            let p = middle_arc(cx.hypot(cy))?;
            let theta = cy.atan2(cx);
            let t = mod2pi(theta - alpha + 0.5 * p);
            Some([t, p, mod2pi(beta - alpha - t + p)])
        }
    }
}

/// The straight segment of an LSR or RSL word whose circle centres are `centres` radii
/// apart; `None` when the circles overlap so that no crossing tangent exists.
fn cross_tangent_length(centres: Real) -> Option<Real> {
    // Factored so that circles that just touch give exactly zero.
    let length_sq = (centres - 2.0) * (centres + 2.0);
    (length_sq >= -TANGENT_SQ_TOLERANCE).then(|| length_sq.max(0.0).sqrt())
}

/// The middle arc of an RLR or LRL word whose outer circle centres are `centres` radii
/// apart: the long way round the middle circle, as a CCC word needs. `None` when the
/// three circles cannot touch.
fn middle_arc(centres: Real) -> Option<Real> {
    // The short way round is acos(1 − c²/8) = 2 asin(c/4); the arcsine stays accurate
    // when the outer circles nearly coincide, where the arccosine loses half the digits.
    (centres > 0.0 && centres < 4.0).then(|| TAU - 2.0 * (0.25 * centres).asin())
}

#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    use crate::test_support::{Reference, nearby, pose, radius, reference_rows};

    fn reaches(path: &Path, start: &Pose2, goal: &Pose2, radius_m: Real) -> bool {
        let end = path.end_pose(start, radius_m);
        end.distance_to(goal) <= 1e-9 && end.heading_error_to(goal) <= 1e-9
    }

    /// Whether OMPL's own tolerance (`DUBINS_EPS`, a millionth of a radius and of a radian)
    /// took the poses as one and answered with a near-zero length that no forward path has.
    fn ompl_took_as_coincident(row: &Reference) -> bool {
        let eps_m = 1e-6 * row.radius_m;
        row.start.distance_to(&row.goal) < eps_m
            && row.start.heading_error_to(&row.goal) < 2e-6
            && row.dubins_length_m < eps_m
    }

    #[test]
    fn lengths_match_ompl_and_paths_reach_the_goal() {
        let rows = reference_rows();
        assert!(rows.len() >= 2000, "only {} rows", rows.len());
        let mut max_error_m: Real = 0.0;
        let mut coincident = 0;
        for row in &rows {
            let path = shortest_path(&row.start, &row.goal, row.radius_m).expect("valid input");
            assert!(
                reaches(&path, &row.start, &row.goal, row.radius_m),
                "{path:?} from {:?} misses {:?}",
                row.start,
                row.goal
            );
            let samples = path.sample(&row.start, row.radius_m, 0.25);
            assert_eq!(samples.last().copied(), Some(path.end_pose(&row.start, row.radius_m)));
            let d = distance_m(&row.start, &row.goal, row.radius_m).expect("valid input");
            assert_eq!(d, path.length_m());
            let error = (d - row.dubins_length_m).abs();
            if error > 1e-6 && ompl_took_as_coincident(row) {
                // Any forward path between distinct poses this close needs about a full loop.
                assert!(d > TAU * row.radius_m - 1e-6, "{path:?} is too short to loop");
                coincident += 1;
                continue;
            }
            assert!(
                error <= 1e-6,
                "{:?} -> {:?} r {}: {d} vs OMPL {}",
                row.start,
                row.goal,
                row.radius_m,
                row.dubins_length_m
            );
            max_error_m = max_error_m.max(error);
        }
        eprintln!(
            "{} rows, max |length - OMPL| = {max_error_m:e} m, {coincident} near-coincident rows where OMPL's shortcut differs",
            rows.len()
        );
    }

    #[test]
    fn identical_poses_give_a_zero_path() {
        let p = Pose2::new(1.0, 2.0, -0.7);
        let path = shortest_path(&p, &p, 3.0).expect("valid input");
        assert_eq!(path.length_m(), 0.0);
        assert_eq!(path.sample(&p, 3.0, 0.1), vec![p]);
        assert_eq!(all_paths(&p, &p, 3.0), vec![path]);
    }

    #[test]
    fn straight_ahead_is_a_line_and_behind_is_a_loop() {
        let start = Pose2::new(-1.0, 2.0, 2.0);
        let ahead = arc_pose(start, 0.0, 6.0);
        let path = shortest_path(&start, &ahead, 2.0).expect("valid input");
        assert!((path.length_m() - 6.0).abs() < 1e-12, "{path:?}");
        // A hair behind: the car must turn a full circle's worth and more.
        let behind = arc_pose(start, 0.0, -1e-9);
        let path = shortest_path(&start, &behind, 2.0).expect("valid input");
        assert!(path.length_m() > 2.0 * TAU - 1e-6, "{path:?}");
        assert!(reaches(&path, &start, &behind, 2.0));
    }

    #[test]
    fn half_turn_is_one_arc() {
        let r = 3.0;
        let start = Pose2::new(0.0, 0.0, 0.0);
        let goal = Pose2::new(0.0, 2.0 * r, PI);
        let path = shortest_path(&start, &goal, r).expect("valid input");
        assert!((path.length_m() - PI * r).abs() < 1e-9, "{path:?}");
        assert!(reaches(&path, &start, &goal, r));
    }

    #[test]
    fn ccc_with_nearly_coincident_outer_circles_reaches_the_goal() {
        // Found by proptest: the middle arc is almost a full turn, where an arccosine
        // would lose half its digits.
        let start = Pose2::new(0.0, 0.0, 0.0);
        let goal = Pose2::new(0.0, 7.472_913_041_409_152e-7, 0.0);
        let r = 7.600_819_442_192_776;
        for path in all_paths(&start, &goal, r) {
            assert!(reaches(&path, &start, &goal, r), "{path:?}");
        }
    }

    #[test]
    fn sampling_splits_evenly() {
        let path = Path { word: Word::Lsr, lengths_m: [1.0, 0.0, 0.5] };
        let start = Pose2::new(0.0, 0.0, 0.0);
        let samples = path.sample(&start, 1.0, 0.3);
        assert_eq!(samples.len(), 1 + 4 + 2);
        assert_eq!(samples[4], arc_pose(start, 1.0, 1.0));
        assert_eq!(samples.last().copied(), Some(path.end_pose(&start, 1.0)));
        for bad_step in [0.0, -2.0, Real::NAN, Real::INFINITY] {
            assert_eq!(path.sample(&start, 1.0, bad_step), vec![start, path.end_pose(&start, 1.0)]);
        }
        let tiny = path.sample(&start, 1.0, 1e-300);
        assert_eq!(tiny.len(), 1 + 2 * crate::reeds_shepp::MAX_PIECES_PER_SEGMENT);
        for step in [0.3, 0.0, Real::NAN, 1e-300] {
            assert_eq!(path.sample(&start, 1.0, step).len(), path.sample_count(1.0, step), "step {step}");
        }
        assert_eq!(path.sample_count(Real::NAN, 0.1), 1);
    }

    #[test]
    fn invalid_input_gives_none() {
        let a = Pose2::new(0.0, 0.0, 0.0);
        let b = Pose2::new(3.0, 1.0, 1.0);
        for r in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            assert_eq!(shortest_path(&a, &b, r), None);
            assert_eq!(distance_m(&a, &b, r), None);
            assert!(all_paths(&a, &b, r).is_empty());
        }
        for bad in
            [Pose2::new(Real::NAN, 0.0, 0.0), Pose2::new(0.0, Real::NEG_INFINITY, 0.0), Pose2::new(0.0, 0.0, Real::NAN)]
        {
            assert_eq!(shortest_path(&a, &bad, 1.0), None);
            assert_eq!(distance_m(&bad, &a, 1.0), None);
            assert!(all_paths(&bad, &a, 1.0).is_empty());
        }
        assert_eq!(shortest_path(&a, &Pose2::new(1e300, 0.0, 0.0), 1e-300), None);
        let path = shortest_path(&a, &b, 1.0).expect("valid input");
        assert_eq!(path.end_pose(&a, 0.0), a);
        assert_eq!(path.sample(&a, Real::NAN, 0.1), vec![a]);
    }

    proptest! {
        #[test]
        fn length_is_at_least_euclidean_and_reeds_shepp(a in pose(), b in pose(), r in radius()) {
            let d = distance_m(&a, &b, r).expect("valid input");
            prop_assert!(d >= a.distance_to(&b) - 1e-9);
            let rs = crate::reeds_shepp::distance_m(&a, &b, r).expect("valid input");
            prop_assert!(d >= rs - 1e-9, "Dubins {d} < Reeds-Shepp {rs}");
        }

        #[test]
        fn samples_reach_the_goal_in_small_steps(a in pose(), b in pose(), r in radius(), step in 0.01..2.0_f64) {
            let path = shortest_path(&a, &b, r).expect("valid input");
            let samples = path.sample(&a, r, step);
            prop_assert_eq!(samples.len(), path.sample_count(r, step));
            prop_assert_eq!(samples[0], a);
            let last = *samples.last().expect("at least the start");
            prop_assert!(last.distance_to(&b) <= 1e-9 && last.heading_error_to(&b) <= 1e-9, "{last:?} vs {b:?}");
            for pair in samples.windows(2) {
                prop_assert!(pair[0].distance_to(&pair[1]) <= step + 1e-9);
            }
        }

        #[test]
        fn all_paths_reach_the_goal_and_contain_the_shortest(a in pose(), b in pose(), r in radius()) {
            let shortest = shortest_path(&a, &b, r).expect("valid input");
            let all = all_paths(&a, &b, r);
            prop_assert!(all.contains(&shortest));
            for path in &all {
                prop_assert!(path.lengths_m.iter().all(|&l| l >= 0.0));
                prop_assert!(reaches(path, &a, &b, r), "{path:?} misses {b:?}");
            }
        }

        #[test]
        fn nearby_goals_are_reached_exactly((a, b) in pose().prop_flat_map(|a| (Just(a), nearby(a))), r in radius()) {
            for path in all_paths(&a, &b, r) {
                prop_assert!(reaches(&path, &a, &b, r), "{path:?} misses {b:?}");
            }
        }
    }
}
