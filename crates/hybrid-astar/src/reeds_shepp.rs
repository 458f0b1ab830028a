//! Exact Reeds–Shepp curves: the shortest paths of a car that drives both forwards and
//! backwards with a bounded turning radius.
//!
//! The search covers the complete word set of Reeds & Shepp (1990) as corrected by
//! Souères & Laumond (1996): the CSC, CCC, CCCC, CCSC and CCSCC families with their
//! timeflip, reflection and backwards variants, 48 words in all. The formulas are the
//! paper's 8.1–8.11, the same ones OMPL's `ReedsSheppStateSpace` uses, and the tests
//! compare every length against OMPL.
//!
//! All formulas work in normalised coordinates: the goal is expressed in the start's
//! frame and divided by the radius, so each word is solved for a unit circle and the
//! lengths are scaled back to metres at the end.
//!
//! Conventions: `Left` and `Right` name the side of the turning circle, and the gear
//! says which way the car moves along it. Driving `Left` in `Backward` gear follows the
//! left circle in reverse, so the heading decreases; this is
//! `arc_pose(pose, 1.0 / radius_m, -length_m)`.

use kinopath_vehicle_model::{Pose2, Real, arc_pose, normalize_angle};
use std::f64::consts::{FRAC_PI_2, PI};

/// How far a formula's length may sit on the wrong side of zero and still count, as in
/// OMPL, so that a segment that should be exactly zero is not lost to rounding.
const ZERO: Real = 10.0 * Real::EPSILON;

/// Segments shorter than this many radii are rounding residue: they are dropped, so they
/// neither add spurious cusps nor count as the shortest segment.
const DROP_BELOW: Real = 1e-12;

/// [`Path::sample`] cuts one segment into at most this many pieces, which bounds the memory
/// a very small step can ask for.
pub(crate) const MAX_PIECES_PER_SEGMENT: usize = 1 << 18;

/// Which turning circle a segment follows, or none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Steer {
    /// Along the circle whose centre is to the vehicle's left.
    Left,
    /// Along a straight line.
    Straight,
    /// Along the circle whose centre is to the vehicle's right.
    Right,
}

impl Steer {
    /// The letter this steer has in a word such as `L+S+R-`.
    fn letter(self) -> char {
        match self {
            Steer::Left => 'L',
            Steer::Straight => 'S',
            Steer::Right => 'R',
        }
    }

    /// The steer of the mirror image across the start's heading.
    fn mirrored(self) -> Self {
        match self {
            Steer::Left => Steer::Right,
            Steer::Straight => Steer::Straight,
            Steer::Right => Steer::Left,
        }
    }

    /// The signed curvature (1/m) of this steer at the given radius.
    fn curvature(self, radius_m: Real) -> Real {
        match self {
            Steer::Left => 1.0 / radius_m,
            Steer::Straight => 0.0,
            Steer::Right => -1.0 / radius_m,
        }
    }
}

/// The direction of travel along a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gear {
    /// Driving with the nose first.
    Forward,
    /// Reversing.
    Backward,
}

impl Gear {
    /// The sign of the arc distance driven in this gear.
    fn sign(self) -> Real {
        match self {
            Gear::Forward => 1.0,
            Gear::Backward => -1.0,
        }
    }

    /// The symbol this gear has in a word such as `L+S+R-`.
    fn symbol(self) -> char {
        match self {
            Gear::Forward => '+',
            Gear::Backward => '-',
        }
    }
}

/// One piece of constant steer and gear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The circle (or line) followed.
    pub steer: Steer,
    /// The direction of travel.
    pub gear: Gear,
    /// Distance travelled by the rear-axle centre, metres, never negative.
    pub length_m: Real,
}

impl Segment {
    /// The pose after driving `distance_m` (0 ≤ `distance_m` ≤ `length_m`) into this segment.
    fn pose_at(&self, start: Pose2, radius_m: Real, distance_m: Real) -> Pose2 {
        arc_pose(start, self.steer.curvature(radius_m), self.gear.sign() * distance_m)
    }

    /// The pose at the end of this segment.
    fn end_pose(&self, start: Pose2, radius_m: Real) -> Pose2 {
        self.pose_at(start, radius_m, self.length_m)
    }
}

/// A Reeds–Shepp path: one to five segments, none of zero length. Only the path between
/// two identical poses has no segments at all.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The segments in driving order.
    pub segments: Vec<Segment>,
}

impl Path {
    /// The total distance driven, metres, counting reverse segments as positive.
    #[must_use]
    pub fn length_m(&self) -> Real {
        self.segments.iter().map(|s| s.length_m).sum()
    }

    /// The word of the path, such as `L+S+R-`: per segment its steer letter and `+` for
    /// forward or `-` for backward. The empty path has the empty word.
    #[must_use]
    pub fn word(&self) -> String {
        self.segments.iter().flat_map(|s| [s.steer.letter(), s.gear.symbol()]).collect()
    }

    /// The pose reached by driving the path from `start` with turning radius `radius_m`.
    /// Each segment is integrated exactly along its arc. A radius that is not finite and
    /// positive drives nowhere: the result is `start`.
    #[must_use]
    pub fn end_pose(&self, start: &Pose2, radius_m: Real) -> Pose2 {
        if !valid_radius(radius_m) {
            return *start;
        }
        self.segments.iter().fold(*start, |pose, segment| segment.end_pose(pose, radius_m))
    }

    /// Poses along the path from `start`, each with the gear of the segment being driven.
    ///
    /// Each segment is cut into ⌈length / `step_m`⌉ equal pieces (at most 2¹⁸, so a step
    /// too small for that is widened), and every pose is integrated from the exact start
    /// of its segment so rounding does not accumulate. The first pose is `start` with the
    /// first segment's gear; a segment's end pose appears once, with that segment's gear,
    /// so at a cusp the cusp pose carries the gear that arrives there; the last pose is
    /// [`Path::end_pose`]. A `step_m` that is not finite and positive gives just the start
    /// and the end pose; a radius that is not finite and positive, or an empty path, gives
    /// the start alone.
    #[must_use]
    pub fn sample(&self, start: &Pose2, radius_m: Real, step_m: Real) -> Vec<(Pose2, Gear)> {
        let Some(first) = self.segments.first() else {
            return vec![(*start, Gear::Forward)];
        };
        if !valid_radius(radius_m) {
            return vec![(*start, first.gear)];
        }
        if !(step_m.is_finite() && step_m > 0.0) {
            let last_gear = self.segments.last().map_or(first.gear, |s| s.gear);
            return vec![(*start, first.gear), (self.end_pose(start, radius_m), last_gear)];
        }
        let mut poses = vec![(*start, first.gear)];
        let mut segment_start = *start;
        for segment in &self.segments {
            let pieces = piece_count(segment.length_m, step_m);
            for k in 1..pieces {
                let distance_m = segment.length_m * (k as Real / pieces as Real);
                poses.push((segment.pose_at(segment_start, radius_m, distance_m), segment.gear));
            }
            let segment_end = segment.end_pose(segment_start, radius_m);
            if pieces > 0 {
                poses.push((segment_end, segment.gear));
            }
            segment_start = segment_end;
        }
        poses
    }

    /// How many poses [`Path::sample`] gives, counted without sampling.
    #[must_use]
    pub fn sample_count(&self, radius_m: Real, step_m: Real) -> usize {
        match self.segments.first() {
            None => 1,
            Some(_) if !valid_radius(radius_m) => 1,
            Some(_) if !(step_m.is_finite() && step_m > 0.0) => 2,
            Some(_) => 1 + self.segments.iter().map(|s| piece_count(s.length_m, step_m)).sum::<usize>(),
        }
    }

    /// The number of gear changes between consecutive segments.
    #[must_use]
    pub fn cusp_count(&self) -> usize {
        self.segments.windows(2).filter(|pair| pair[0].gear != pair[1].gear).count()
    }

    /// The length of the shortest segment, metres; 0 for the empty path.
    #[must_use]
    pub fn shortest_segment_m(&self) -> Real {
        self.segments.iter().map(|s| s.length_m).reduce(Real::min).unwrap_or(0.0)
    }
}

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

/// Whether a radius can be driven: finite and positive.
pub(crate) fn valid_radius(radius_m: Real) -> bool {
    radius_m.is_finite() && radius_m > 0.0
}

/// The number of equal pieces a segment of `length_m` is cut into for spacing `step_m`.
pub(crate) fn piece_count(length_m: Real, step_m: Real) -> usize {
    if length_m == 0.0 {
        return 0;
    }
    let pieces = (length_m / step_m).ceil();
    if pieces >= MAX_PIECES_PER_SEGMENT as Real {
        MAX_PIECES_PER_SEGMENT
    } else if pieces >= 1.0 {
        pieces as usize
    } else {
        // Also catches a NaN length, which then becomes a single piece.
        1
    }
}

/// The goal in the start's frame, in radii, with the heading change in (−π, π].
#[derive(Clone, Copy, Debug)]
struct LocalGoal {
    x: Real,
    y: Real,
    phi: Real,
}

impl LocalGoal {
    /// Whether the goal is the start itself.
    fn is_origin(self) -> bool {
        self.x == 0.0 && self.y == 0.0 && self.phi == 0.0
    }
}

/// The goal as seen from the start, normalised by the radius; `None` for invalid input.
fn normalised_goal(start: &Pose2, goal: &Pose2, radius_m: Real) -> Option<LocalGoal> {
    if !(start.is_finite() && goal.is_finite() && valid_radius(radius_m)) {
        return None;
    }
    let dx = goal.x() - start.x();
    let dy = goal.y() - start.y();
    let (s, c) = start.theta().sin_cos();
    let x = (c * dx + s * dy) / radius_m;
    let y = (-s * dx + c * dy) / radius_m;
    let phi = normalize_angle(goal.theta() - start.theta());
    // A tiny radius can overflow the division; such a goal cannot be solved in f64.
    (x.is_finite() && y.is_finite()).then_some(LocalGoal { x, y, phi })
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

/// A candidate path in radii: up to five segments, each a steer and a signed length
/// (positive forward, negative backward).
#[derive(Clone, Copy, Debug)]
struct Word {
    steers: [Steer; 5],
    lengths: [Real; 5],
    count: usize,
}

impl Word {
    /// A word from its segments in driving order.
    fn new<const N: usize>(parts: [(Steer, Real); N]) -> Self {
        let mut word = Word { steers: [Steer::Straight; 5], lengths: [0.0; 5], count: N };
        for (i, (steer, length)) in parts.into_iter().enumerate() {
            word.steers[i] = steer;
            word.lengths[i] = length;
        }
        word
    }

    /// The segments in use, as (steer, signed length) pairs.
    fn parts(&self) -> impl Iterator<Item = (Steer, Real)> + '_ {
        self.steers.iter().copied().zip(self.lengths.iter().copied()).take(self.count)
    }

    /// The total length in radii, as the word search compares it.
    fn total(&self) -> Real {
        self.parts().map(|(_, length)| length.abs()).sum()
    }

    /// Whether every length is finite, so the word can be driven.
    fn is_finite(&self) -> bool {
        self.parts().all(|(_, length)| length.is_finite())
    }

    /// The same manoeuvre with every gear swapped: solves the goal (−x, y, −φ).
    fn timeflipped(mut self) -> Self {
        for length in &mut self.lengths {
            *length = -*length;
        }
        self
    }

    /// The mirror image with left and right swapped: solves the goal (x, −y, −φ).
    fn reflected(mut self) -> Self {
        for steer in &mut self.steers {
            *steer = steer.mirrored();
        }
        self
    }

    /// The segments in reverse order: solves the goal seen from the goal's own frame,
    /// (x cos φ + y sin φ, x sin φ − y cos φ, φ).
    fn reversed(mut self) -> Self {
        self.steers[..self.count].reverse();
        self.lengths[..self.count].reverse();
        self
    }

    /// The segments that survive cleaning: rounding residue dropped, and neighbours of
    /// the same steer and gear (left touching after a drop) merged.
    fn segments(&self, radius_m: Real) -> impl Iterator<Item = Segment> + '_ {
        let mut kept = self.parts().filter(|(_, length)| length.abs() >= DROP_BELOW).map(move |(steer, length)| {
            let gear = if length > 0.0 { Gear::Forward } else { Gear::Backward };
            Segment { steer, gear, length_m: length.abs() * radius_m }
        });
        let mut pending = kept.next();
        std::iter::from_fn(move || {
            let mut current = pending.take()?;
            for next in kept.by_ref() {
                if next.steer == current.steer && next.gear == current.gear {
                    current.length_m += next.length_m;
                } else {
                    pending = Some(next);
                    break;
                }
            }
            Some(current)
        })
    }

    /// The path in metres.
    fn to_path(self, radius_m: Real) -> Path {
        Path { segments: self.segments(radius_m).collect() }
    }

    /// The path's length in metres, summed in the same order as [`Path::length_m`].
    fn length_m(self, radius_m: Real) -> Real {
        self.segments(radius_m).map(|s| s.length_m).sum()
    }
}

/// One of the paper's formulas: the base word's lengths for a normalised goal, if the
/// word reaches it with the signs the word requires.
type Formula = fn(Goal) -> Option<Word>;

/// A normalised goal as the formulas take it: position, heading, and the
/// heading's sine and cosine, taken once for all the formulas and their
/// symmetries (which only flip their signs); and the values several formulas
/// compute alike, taken once per goal ([`Goal::new`]).
#[derive(Clone, Copy, Debug)]
struct Goal {
    x: Real,
    y: Real,
    phi: Real,
    sin_phi: Real,
    cos_phi: Real,
    /// Polar coordinates of `(x − sin φ, y − 1 + cos φ)`, the CSC, CCC and
    /// CCSC words' left circle.
    left: (Real, Real),
    /// The length of `(x + sin φ, y − 1 − cos φ)`, the right circle's.
    right_rho: Real,
}

impl Goal {
    fn new(x: Real, y: Real, phi: Real, sin_phi: Real, cos_phi: Real) -> Self {
        let left = polar(x - sin_phi, y - 1.0 + cos_phi);
        let right_rho = norm(x + sin_phi, y - 1.0 - cos_phi);
        Self { x, y, phi, sin_phi, cos_phi, left, right_rho }
    }

    /// The goal and its timeflip, reflection and both, in that order.
    fn symmetries(self) -> [Self; 4] {
        let Self { x, y, phi, sin_phi, cos_phi, .. } = self;
        // sin(−φ) = −sin φ and cos(−φ) = cos φ, exactly.
        [
            self,
            Self::new(-x, y, -phi, -sin_phi, cos_phi),
            Self::new(x, -y, -phi, -sin_phi, cos_phi),
            Self::new(-x, -y, phi, sin_phi, cos_phi),
        ]
    }
}

/// The formulas with whether their backwards variants are distinct words. The CSC, CCCC
/// and CCSCC words read the same backwards, so only CCC and CCSC need them.
const FORMULAS: [(Formula, bool); 8] = [
    (lp_sp_lp, false),
    (lp_sp_rp, false),
    (lp_rm_l, true),
    (lp_rup_lum_rm, false),
    (lp_rum_lum_rp, false),
    (lp_rm_sm_lm, true),
    (lp_rm_sm_rm, true),
    (lp_rm_s_lm_rp, false),
];

/// Calls `visit` with every candidate word that reaches `goal` and has finite lengths.
fn for_each_word(goal: LocalGoal, mut visit: impl FnMut(Word)) {
    let LocalGoal { x, y, phi } = goal;
    let (sin_phi, cos_phi) = phi.sin_cos();
    let x_back = x * cos_phi + y * sin_phi;
    let y_back = x * sin_phi - y * cos_phi;
    let mut keep = |word: Word| {
        if word.is_finite() {
            visit(word);
        }
    };
    let ahead = Goal::new(x, y, phi, sin_phi, cos_phi).symmetries();
    let back = Goal::new(x_back, y_back, phi, sin_phi, cos_phi).symmetries();
    for (formula, has_backwards) in FORMULAS {
        for_each_symmetry(formula, &ahead, &mut keep);
        if has_backwards {
            for_each_symmetry(formula, &back, &mut |w| keep(w.reversed()));
        }
    }
}

/// Runs one formula on a goal's [`Goal::symmetries`], mapping each solution
/// back to a word for the original goal.
fn for_each_symmetry(formula: Formula, goals: &[Goal; 4], visit: &mut impl FnMut(Word)) {
    let [goal, timeflip, reflection, both] = *goals;
    if let Some(word) = formula(goal) {
        visit(word);
    }
    if let Some(word) = formula(timeflip) {
        visit(word.timeflipped());
    }
    if let Some(word) = formula(reflection) {
        visit(word.reflected());
    }
    if let Some(word) = formula(both) {
        visit(word.timeflipped().reflected());
    }
}

/// Polar coordinates (radius, angle) of a vector.
fn polar(x: Real, y: Real) -> (Real, Real) {
    (norm(x, y), y.atan2(x))
}

/// `√(x² + y²)` without `hypot`'s guard against overflow, which the
/// formulas' arguments (goal coordinates in turning radii, normalised first)
/// never come near; libm's `hypot` was a twentieth of a search's time.
#[inline]
fn norm(x: Real, y: Real) -> Real {
    (x * x + y * y).sqrt()
}

/// The angle wrapped into (−π, π]; the formulas read arc lengths this way.
fn wrap(angle: Real) -> Real {
    normalize_angle(angle)
}

/// Formula 8.1: L+ S+ L+.
fn lp_sp_lp(goal: Goal) -> Option<Word> {
    let Goal { phi, left: (u, t), .. } = goal;
    if t < -ZERO {
        return None;
    }
    let v = wrap(phi - t);
    (v >= -ZERO).then(|| Word::new([(Steer::Left, t), (Steer::Straight, u), (Steer::Left, v)]))
}

/// Formula 8.2: L+ S+ R+.
fn lp_sp_rp(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho: rho, .. } = goal;
    let rho_sq = rho * rho;
    if rho_sq < 4.0 {
        return None;
    }
    let theta = (y - 1.0 - cos_phi).atan2(x + sin_phi);
    let u = (rho_sq - 4.0).sqrt();
    let t = wrap(theta + 2.0_f64.atan2(u));
    let v = wrap(t - phi);
    (t >= -ZERO && v >= -ZERO).then(|| Word::new([(Steer::Left, t), (Steer::Straight, u), (Steer::Right, v)]))
}

/// Formulas 8.3 and 8.4 (with the paper's typo corrected): L+ R− L, where the last arc
/// may go either way (C|C|C or C|CC).
fn lp_rm_l(goal: Goal) -> Option<Word> {
    let Goal { phi, left: (rho, theta), .. } = goal;
    if rho > 4.0 {
        return None;
    }
    let u = -2.0 * (0.25 * rho).asin();
    let t = wrap(theta + 0.5 * u + PI);
    let v = wrap(phi - t + u);
    (t >= -ZERO && u <= ZERO).then(|| Word::new([(Steer::Left, t), (Steer::Right, u), (Steer::Left, v)]))
}

/// The first and last arcs of the CCCC words, given the middle arcs `u` and `v`.
fn tau_omega(u: Real, v: Real, xi: Real, eta: Real, phi: Real) -> (Real, Real) {
    let delta = wrap(u - v);
    let a = u.sin() - delta.sin();
    let b = u.cos() - delta.cos() - 1.0;
    let t1 = (eta * a - xi * b).atan2(xi * a + eta * b);
    let t2 = 2.0 * (delta.cos() - v.cos() - u.cos()) + 3.0;
    let tau = if t2 < 0.0 { wrap(t1 + PI) } else { wrap(t1) };
    (tau, wrap(tau - u + v - phi))
}

/// Formula 8.7: L+ R+ L− R− (CC|CC), the two middle arcs equal.
fn lp_rup_lum_rm(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho, .. } = goal;
    let xi = x + sin_phi;
    let eta = y - 1.0 - cos_phi;
    let rho = 0.25 * (2.0 + right_rho);
    if rho > 1.0 {
        return None;
    }
    let u = rho.acos();
    let (t, v) = tau_omega(u, -u, xi, eta, phi);
    (t >= -ZERO && v <= ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, u), (Steer::Left, -u), (Steer::Right, v)]))
}

/// Formula 8.8: L+ R− L− R+ (C|CC|C), the two middle arcs equal.
fn lp_rum_lum_rp(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, .. } = goal;
    let xi = x + sin_phi;
    let eta = y - 1.0 - cos_phi;
    let rho = (20.0 - xi * xi - eta * eta) / 16.0;
    // The range also keeps the middle arcs within a quarter turn, as the word requires.
    if !(0.0..=1.0).contains(&rho) {
        return None;
    }
    let u = -rho.acos();
    let (t, v) = tau_omega(u, u, xi, eta, phi);
    (t >= -ZERO && v >= -ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, u), (Steer::Left, u), (Steer::Right, v)]))
}

/// Formula 8.9: L+ R−(π/2) S− L− (C|C₍π/2₎SC).
fn lp_rm_sm_lm(goal: Goal) -> Option<Word> {
    let Goal { phi, left: (rho, theta), .. } = goal;
    if rho < 2.0 {
        return None;
    }
    let r = (rho * rho - 4.0).sqrt();
    let u = 2.0 - r;
    let t = wrap(theta + r.atan2(-2.0));
    let v = wrap(phi - FRAC_PI_2 - t);
    (t >= -ZERO && u <= ZERO && v <= ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, -FRAC_PI_2), (Steer::Straight, u), (Steer::Left, v)]))
}

/// Formula 8.10: L+ R−(π/2) S− R− (C|C₍π/2₎SC).
fn lp_rm_sm_rm(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho: rho, .. } = goal;
    if rho < 2.0 {
        return None;
    }
    // The angle of (−η, ξ), ξ and η as in the CCSC words' right circle.
    let t = (x + sin_phi).atan2(-(y - 1.0 - cos_phi));
    let u = 2.0 - rho;
    let v = wrap(t + FRAC_PI_2 - phi);
    (t >= -ZERO && u <= ZERO && v <= ZERO)
        .then(|| Word::new([(Steer::Left, t), (Steer::Right, -FRAC_PI_2), (Steer::Straight, u), (Steer::Right, v)]))
}

/// Formula 8.11 (with the paper's typo corrected): L+ R−(π/2) S− L−(π/2) R+
/// (C|C₍π/2₎SC₍π/2₎|C).
fn lp_rm_s_lm_rp(goal: Goal) -> Option<Word> {
    let Goal { x, y, phi, sin_phi, cos_phi, right_rho: rho, .. } = goal;
    let xi = x + sin_phi;
    let eta = y - 1.0 - cos_phi;
    if rho < 2.0 {
        return None;
    }
    let u = 4.0 - (rho * rho - 4.0).sqrt();
    if u > ZERO {
        return None;
    }
    let t = wrap(((4.0 - u) * xi - 2.0 * eta).atan2(-2.0 * xi + (u - 4.0) * eta));
    let v = wrap(t - phi);
    (t >= -ZERO && v >= -ZERO).then(|| {
        Word::new([
            (Steer::Left, t),
            (Steer::Right, -FRAC_PI_2),
            (Steer::Straight, u),
            (Steer::Left, -FRAC_PI_2),
            (Steer::Right, v),
        ])
    })
}

#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
            assert!(
                error <= 1e-6,
                "{:?} -> {:?} r {}: {d} vs OMPL {}",
                row.start,
                row.goal,
                row.radius_m,
                row.rs_length_m
            );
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
            let shape: String =
                path.segments.iter().map(|s| if s.steer == Steer::Straight { 'S' } else { 'C' }).collect();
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
        for bad in
            [Pose2::new(Real::NAN, 0.0, 0.0), Pose2::new(0.0, Real::INFINITY, 0.0), Pose2::new(0.0, 0.0, Real::NAN)]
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
}
