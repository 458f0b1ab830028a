//! The public solvers: the shortest path, every candidate path, and the
//! length and least cost of the best, without building paths where
//! only a number is asked for.

use super::families::{LocalGoal, for_each_word, normalised_goal};
use super::path::{Gear, Path, Segment, Steer};
use super::word::Word;
use kinopath_vehicle_model::{Pose2, Real};

/// The shortest Reeds–Shepp path from `start` to `goal` for turning radius `radius_m`.
///
/// `None` when a pose is not finite, or the radius is not finite and positive. Identical
/// poses give the empty path.
#[must_use]
pub fn shortest_path(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<Path> {
    let goal_local = normalised_goal(start, goal, radius_m)?;
    if goal_local.is_origin() {
        return Some(Path { segments: Vec::new() });
    }
    shortest_word(goal_local).map(|word| word.to_path(radius_m))
}

/// Every candidate path of every word family that reaches `goal`, shortest first: up to
/// 44 candidates, covering all 48 words (a candidate's free segment sign picks between
/// words). Empty for invalid input, as for [`shortest_path`].
#[must_use]
pub fn all_paths(start: &Pose2, goal: &Pose2, radius_m: Real) -> Vec<Path> {
    let mut paths = Vec::new();
    for_each_candidate(start, goal, radius_m, |candidate| paths.push(candidate.to_path()));
    paths.sort_by(|a, b| a.length_m().total_cmp(&b.length_m()));
    paths
}

/// A candidate path of [`all_paths`] held without allocating: what a caller
/// that weighs many candidates and keeps one needs ([`for_each_candidate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    segments: [Segment; 5],
    count: usize,
}

impl Candidate {
    /// The segments in driving order, as [`Path::segments`].
    #[must_use]
    pub fn segments(&self) -> &[Segment] {
        &self.segments[..self.count]
    }

    /// The total distance driven, metres, as [`Path::length_m`].
    #[must_use]
    pub fn length_m(&self) -> Real {
        self.segments().iter().map(|s| s.length_m).sum()
    }

    /// The candidate as a path.
    #[must_use]
    pub fn to_path(&self) -> Path {
        Path { segments: self.segments().to_vec() }
    }
}

/// Calls `visit` with each of [`all_paths`]' candidates, in the order the
/// word families are solved (not sorted), without allocating.
pub fn for_each_candidate(start: &Pose2, goal: &Pose2, radius_m: Real, mut visit: impl FnMut(&Candidate)) {
    let Some(goal_local) = normalised_goal(start, goal, radius_m) else { return };
    let empty = Segment { steer: Steer::Straight, gear: Gear::Forward, length_m: 0.0 };
    if goal_local.is_origin() {
        visit(&Candidate { segments: [empty; 5], count: 0 });
    }
    for_each_word(goal_local, |word| {
        let mut candidate = Candidate { segments: [empty; 5], count: 0 };
        for segment in word.segments(radius_m) {
            candidate.segments[candidate.count] = segment;
            candidate.count += 1;
        }
        visit(&candidate);
    });
}

/// The length of the shortest Reeds–Shepp path, metres; the same number as
/// `shortest_path(..).length_m()`, without building the path.
#[must_use]
pub fn distance_m(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<Real> {
    let goal_local = normalised_goal(start, goal, radius_m)?;
    if goal_local.is_origin() {
        return Some(0.0);
    }
    shortest_word(goal_local).map(|word| word.length_m(radius_m))
}

/// The least cost of the Reeds–Shepp candidate paths from `start` to `goal`
/// (every word [`all_paths`] gives), when a metre driven forwards costs
/// `forward_per_m` and a metre backwards `backward_per_m`, without building
/// the paths. With both rates 1 it is the shortest length, as
/// [`distance_m`] gives it (to rounding: the residue [`all_paths`] drops is
/// counted here). The cheapest path under unequal rates need not be one of
/// these words (a forward-only detour can be cheaper than any of them), so
/// this is not a proven lower bound on it. `None` for invalid input, as for
/// [`distance_m`].
#[must_use]
pub fn cheapest_m(
    start: &Pose2,
    goal: &Pose2,
    radius_m: Real,
    forward_per_m: Real,
    backward_per_m: Real,
) -> Option<Real> {
    let goal_local = normalised_goal(start, goal, radius_m)?;
    if goal_local.is_origin() {
        return Some(0.0);
    }
    let mut best: Option<Real> = None;
    for_each_word(goal_local, |word| {
        let cost =
            word.parts().map(|(_, l)| l.abs() * if l > 0.0 { forward_per_m } else { backward_per_m }).sum::<Real>();
        if best.is_none_or(|b| cost < b) {
            best = Some(cost);
        }
    });
    best.map(|radii| radii * radius_m)
}

/// The shortest candidate word; on a tie the first one found.
fn shortest_word(goal: LocalGoal) -> Option<Word> {
    let mut best: Option<Word> = None;
    for_each_word(goal, |word| {
        if best.is_none_or(|b| word.total() < b.total()) {
            best = Some(word);
        }
    });
    best
}
