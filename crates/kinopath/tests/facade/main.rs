//! The facade's integration tests, one binary: loaders and fixtures,
//! planning checked by an independent exact geometry test, planning on real
//! SLAM maps checked against their pixels, driving, and the errors `?`
//! converts.

mod driving;
mod errors;
mod field_hashes;
mod fuzz_regressions;
mod in_memory;
mod loaders;
mod movingai;
mod planning;
mod realmaps;

use kinopath::scenario::Obstacle;
use kinopath::vehicle_model::{Footprint, Pose2};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn fixture(rel: &str) -> String {
    fixtures().join(rel).to_string_lossy().into_owned()
}

/// A scratch file with the given contents, in a folder unique to the test.
fn scratch(test: &str, name: &str, contents: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("kinopath-tests-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path.to_string_lossy().into_owned()
}

/// Exact clearance of the footprint at `pose` to the obstacles as given (not
/// the grid), m; 0 when they overlap (parry, in `kinopath::geometry`).
fn clearance(obstacles: &[Obstacle], fp: &Footprint, pose: &Pose2) -> f64 {
    kinopath::geometry::footprint_clearance_m(obstacles, fp, pose)
}
