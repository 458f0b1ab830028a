//! The working frame: where the pipeline computes, against the frame the
//! input was given in.
//!
//! Far from the origin an f64 keeps little below the metre: 1e-6 m at
//! 5·10⁹ m (TPCAP's cases 13–15), 1e-9 m in UTM. The search's arcs and the
//! smoother's differences need more, so a map lying farther than [`FAR_M`]
//! from the origin is worked on in a frame moved by whole metres to its
//! middle, and every output is moved back. Everywhere else the two frames are
//! one and nothing is moved.
//!
//! The move is exact where it matters: a coordinate within a factor of two of
//! the offset (every coordinate on a far map) is moved by an exact
//! subtraction, and moved back to the very number it was.

use kinopath_vehicle_model::{Point2, Pose2, Real};

/// Coordinates farther than this from the origin, m, move the working frame
/// (an f64 holds 1.5·10⁻¹¹ m there).
pub const FAR_M: Real = 1e5;

/// Where the working frame sits in the input's: input = working + `offset_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalFrame {
    offset_m: [Real; 2],
}

impl Default for LocalFrame {
    fn default() -> Self {
        Self::INPUT
    }
}

impl LocalFrame {
    /// The input's own frame: nothing is moved.
    pub const INPUT: Self = Self { offset_m: [0.0, 0.0] };

    /// The working frame for a map over the rectangle `min`–`max` (input
    /// frame, finite): the input's own unless a corner lies farther than
    /// [`FAR_M`] from the origin, else one moved by whole metres to the
    /// rectangle's middle.
    #[must_use]
    pub fn for_extent(min: [Real; 2], max: [Real; 2]) -> Self {
        if min.iter().chain(&max).all(|v| v.abs() <= FAR_M) {
            return Self::INPUT;
        }
        Self { offset_m: [0, 1].map(|k| (0.5 * min[k] + 0.5 * max[k]).round()) }
    }

    /// Where the working frame's origin lies in the input's frame, m.
    #[must_use]
    pub fn offset_m(&self) -> [Real; 2] {
        self.offset_m
    }

    /// Whether the working frame is the input's.
    #[must_use]
    pub fn is_input(&self) -> bool {
        self.offset_m == [0.0, 0.0]
    }

    /// A point of the input frame in the working frame.
    #[must_use]
    pub fn xy_to_working(&self, p: [Real; 2]) -> [Real; 2] {
        [p[0] - self.offset_m[0], p[1] - self.offset_m[1]]
    }

    /// A point of the working frame in the input frame.
    #[must_use]
    pub fn xy_to_input(&self, p: [Real; 2]) -> [Real; 2] {
        [p[0] + self.offset_m[0], p[1] + self.offset_m[1]]
    }

    /// A point of the working frame in the input frame.
    #[must_use]
    pub fn point_to_input(&self, p: Point2) -> Point2 {
        let [x, y] = self.xy_to_input([p.x, p.y]);
        Point2::new(x, y)
    }

    /// A point of the input frame in the working frame.
    #[must_use]
    pub fn point_to_working(&self, p: Point2) -> Point2 {
        let [x, y] = self.xy_to_working([p.x, p.y]);
        Point2::new(x, y)
    }

    /// A pose of the input frame in the working frame (the heading is the same).
    #[must_use]
    pub fn to_working(&self, pose: Pose2) -> Pose2 {
        let [x, y] = self.xy_to_working([pose.x(), pose.y()]);
        Pose2::new(x, y, pose.theta())
    }

    /// A pose of the working frame in the input frame.
    #[must_use]
    pub fn to_input(&self, pose: Pose2) -> Pose2 {
        let [x, y] = self.xy_to_input([pose.x(), pose.y()]);
        Pose2::new(x, y, pose.theta())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn maps_near_the_origin_are_not_moved() {
        assert!(LocalFrame::for_extent([-15.1, -25.0], [15.08, 25.22]).is_input());
        assert!(LocalFrame::for_extent([-FAR_M, 0.0], [FAR_M, 1.0]).is_input());
        let far = LocalFrame::for_extent([5e9 + 10.3, -2.0], [5e9 + 90.7, 60.0]);
        assert_eq!(far.offset_m(), [5e9 + 51.0, 29.0]);
    }

    proptest! {
        /// A far map's coordinates go to the working frame and back to the
        /// very numbers they were, and land within the map's size of 0.
        #[test]
        fn far_coordinates_round_trip_exactly(
            base in prop::sample::select(vec![2e5, 6.4e6, 5e9, -5e9, 3e12]),
            lo in -500.0..500.0f64,
            size in 1.0..500.0f64,
            t in 0.0..1.0f64,
            theta in -3.0..3.0f64,
        ) {
            let (min, max) = ([base + lo, base - lo], [base + lo + size, base - lo + size]);
            let frame = LocalFrame::for_extent(min, max);
            prop_assert!(!frame.is_input());
            let input = Pose2::new(min[0] + t * size, min[1] + t * size, theta);
            let working = frame.to_working(input);
            prop_assert!(working.x().abs() <= size && working.y().abs() <= size);
            prop_assert_eq!(frame.to_input(working), input);
        }
    }
}
