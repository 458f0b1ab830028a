//! The speed profile of a 300 m winding path at 0.1 m spacing (3000 points),
//! about the length of a `random-100` plan.

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath_vehicle_model::{Pose2, VehicleParams, arc_pose};
use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let bus = VehicleParams::gaz_a65r32();
    let mut pose = Pose2::new(0.0, 0.0, 0.0);
    let path: Vec<PathPoint> = (0..3000)
        .map(|i| {
            let kappa = 0.1 * (f64::from(i) / 200.0).sin();
            pose = arc_pose(pose, kappa, 0.1);
            PathPoint { pose, reverse: false }
        })
        .collect();
    c.bench_function("velocity_profile/3000_points", |b| {
        b.iter(|| black_box(profile(black_box(&path), &bus, &ProfileConfig::default()).expect("a valid path")));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
