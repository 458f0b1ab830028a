//! Poses of the rear-axle centre, with the heading kept in (−π, π].

use crate::{Isometry2, Point2, Real, Vector2};
use std::f64::consts::PI;

/// Wraps an angle into (−π, π].
///
/// Non-finite input is returned unchanged, so callers that validate finiteness at
/// their boundary see the bad value instead of a silently wrapped one.
#[must_use]
pub fn normalize_angle(theta_rad: Real) -> Real {
    // Already in range (the usual case): as it is, which is what the
    // remainder below would give.
    if theta_rad > -PI && theta_rad <= PI || !theta_rad.is_finite() {
        return theta_rad;
    }
    let mut t = theta_rad % (2.0 * PI);
    if t <= -PI {
        t += 2.0 * PI;
    } else if t > PI {
        t -= 2.0 * PI;
    }
    t
}

/// The pose of the vehicle's rear-axle centre: position in metres and heading in
/// radians, normalised to (−π, π].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(from = "PoseRepr", into = "PoseRepr"))]
pub struct Pose2 {
    x: Real,
    y: Real,
    theta: Real,
}

/// The serialised form of a pose: `(x: …, y: …, theta: …)`, normalised on the way in.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, rename = "Pose2")]
struct PoseRepr {
    x: Real,
    y: Real,
    theta: Real,
}

#[cfg(feature = "serde")]
impl From<PoseRepr> for Pose2 {
    fn from(r: PoseRepr) -> Self {
        Pose2::new(r.x, r.y, r.theta)
    }
}

#[cfg(feature = "serde")]
impl From<Pose2> for PoseRepr {
    fn from(p: Pose2) -> Self {
        PoseRepr { x: p.x, y: p.y, theta: p.theta }
    }
}

impl Pose2 {
    /// A pose at (`x`, `y`) metres with heading `theta` radians (wrapped to (−π, π]).
    #[must_use]
    pub fn new(x: Real, y: Real, theta: Real) -> Self {
        Self { x, y, theta: normalize_angle(theta) }
    }

    /// x of the rear-axle centre, metres.
    #[must_use]
    pub fn x(&self) -> Real {
        self.x
    }

    /// y of the rear-axle centre, metres.
    #[must_use]
    pub fn y(&self) -> Real {
        self.y
    }

    /// Heading in (−π, π], radians, anticlockwise from the x axis.
    #[must_use]
    pub fn theta(&self) -> Real {
        self.theta
    }

    /// The rear-axle centre as a point.
    #[must_use]
    pub fn position(&self) -> Point2 {
        Point2::new(self.x, self.y)
    }

    /// The unit vector the vehicle's nose points along.
    #[must_use]
    pub fn heading_vector(&self) -> Vector2 {
        Vector2::new(self.theta.cos(), self.theta.sin())
    }

    /// Whether every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// The transform taking vehicle-frame coordinates (x forward from the rear
    /// axle, y to the left) into the frame this pose is expressed in.
    #[must_use]
    pub fn world_from_vehicle(&self) -> Isometry2 {
        Isometry2::new(Vector2::new(self.x, self.y), self.theta)
    }

    /// A point given in the vehicle frame, in the pose's frame.
    #[must_use]
    pub fn transform_point(&self, point_in_vehicle: Point2) -> Point2 {
        self.point_transform()(point_in_vehicle)
    }

    /// [`Self::transform_point`] as a function, the heading's sine and cosine
    /// taken once for all the points it is given.
    pub fn point_transform(&self) -> impl Fn(Point2) -> Point2 + Copy + use<> {
        let (s, c) = self.theta.sin_cos();
        let (x, y) = (self.x, self.y);
        move |p: Point2| Point2::new(x + c * p.x - s * p.y, y + s * p.x + c * p.y)
    }

    /// Euclidean distance between the two rear-axle centres, metres.
    #[must_use]
    pub fn distance_to(&self, other: &Pose2) -> Real {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// The smallest absolute heading difference to `other`, in [0, π].
    #[must_use]
    pub fn heading_error_to(&self, other: &Pose2) -> Real {
        normalize_angle(self.theta - other.theta).abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn angle() -> impl Strategy<Value = f64> {
        -1.0e3..1.0e3_f64
    }

    proptest! {
        #[test]
        fn normalised_heading_is_in_half_open_interval(t in angle()) {
            let n = normalize_angle(t);
            prop_assert!(n > -PI && n <= PI, "{t} -> {n}");
            // Same direction as the input.
            prop_assert!((n.cos() - t.cos()).abs() < 1e-9 && (n.sin() - t.sin()).abs() < 1e-9);
        }
    }

    #[test]
    fn minus_pi_maps_to_pi() {
        assert_eq!(normalize_angle(-PI), PI);
        assert_eq!(normalize_angle(PI), PI);
        assert_eq!(normalize_angle(3.0 * PI), PI);
        assert_eq!(Pose2::new(0.0, 0.0, -PI).theta(), PI);
    }

    #[test]
    fn transform_point_agrees_with_isometry() {
        let p = Pose2::new(1.0, -2.0, 0.7);
        let q = Point2::new(3.0, 0.5);
        let a = p.transform_point(q);
        let b = p.world_from_vehicle() * q;
        assert!((a - b).norm() < 1e-12);
    }

    #[test]
    fn non_finite_is_kept_for_the_caller_to_reject() {
        assert!(normalize_angle(f64::NAN).is_nan());
        assert!(!Pose2::new(0.0, f64::INFINITY, 0.0).is_finite());
    }
}
