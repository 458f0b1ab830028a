//! Reeds–Shepp paths in metres: the steers, gears and segments they are
//! made of, the pose they reach, and sampling them into poses.

use super::MAX_PIECES_PER_SEGMENT;
use kinopath_vehicle_model::{Pose2, Real, arc_pose};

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
    pub(super) fn mirrored(self) -> Self {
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
