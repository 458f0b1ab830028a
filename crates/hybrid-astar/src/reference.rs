//! The OMPL reference table (`fixtures/reeds-shepp/ompl_reference.csv`) for the
//! Reeds–Shepp and Dubins tests.

use kinopath_vehicle_model::{Pose2, Real};

const REFERENCE_CSV: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/reeds-shepp/ompl_reference.csv");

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
