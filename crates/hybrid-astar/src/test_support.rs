//! What the Reeds–Shepp and Dubins tests share: the OMPL reference table
//! (`tests/data/ompl_reference.csv`, which ships with the crate) and
//! proptest strategies.

use kinopath_vehicle_model::{Pose2, Real};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Poses in a 40 m square, any heading.
pub(crate) fn pose() -> impl Strategy<Value = Pose2> {
    (-20.0..20.0_f64, -20.0..20.0_f64, -PI..PI).prop_map(|(x, y, t)| Pose2::new(x, y, t))
}

/// Turning radii, m.
pub(crate) fn radius() -> impl Strategy<Value = Real> {
    0.5..10.0_f64
}

/// A goal close to `start`: from a centimetre down to 1e-13 m, near rounding level,
/// where the formulas cancel the most.
pub(crate) fn nearby(start: Pose2) -> impl Strategy<Value = Pose2> {
    (-13..-2_i32, -1.0..1.0_f64, -1.0..1.0_f64, -1.0..1.0_f64).prop_map(move |(exp, dx, dy, dt)| {
        let scale = 10.0_f64.powi(exp);
        Pose2::new(start.x() + scale * dx, start.y() + scale * dy, start.theta() + scale * dt)
    })
}

const REFERENCE_CSV: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ompl_reference.csv");

/// One row of the table.
pub(crate) struct Reference {
    pub start: Pose2,
    pub goal: Pose2,
    pub radius_m: Real,
    pub rs_length_m: Real,
    pub dubins_length_m: Real,
}

/// Every row.
pub(crate) fn reference_rows() -> Vec<Reference> {
    let text = std::fs::read_to_string(REFERENCE_CSV).expect("the OMPL reference table is readable");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x0,y0,theta0,x1,y1,theta1,radius,rs_length,dubins_length"));
    lines
        .map(|line| {
            let v: Vec<Real> = line.split(',').map(|f| f.parse().expect("a number")).collect();
            assert_eq!(v.len(), 9, "{line}");
            Reference {
                start: Pose2::new(v[0], v[1], v[2]),
                goal: Pose2::new(v[3], v[4], v[5]),
                radius_m: v[6],
                rs_length_m: v[7],
                dubins_length_m: v[8],
            }
        })
        .collect()
}
