//! A tracking simulation of a 100 m winding path at 0.01 s steps.

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath_tracker::{TrackerConfig, track};
use kinopath_vehicle_model::{Pose2, VehicleParams, arc_pose};
use kinopath_velocity_profile::{PathPoint, ProfileConfig, profile};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let bus = VehicleParams::gaz_a65r32();
    let mut pose = Pose2::new(0.0, 0.0, 0.0);
    let path: Vec<PathPoint> = (0..1000)
        .map(|i| {
            pose = arc_pose(pose, 0.08 * (f64::from(i) / 150.0).sin(), 0.1);
            PathPoint { pose, reverse: false }
        })
        .collect();
    let traj = profile(&path, &bus, &ProfileConfig::default()).expect("a valid path");
    let config = TrackerConfig::for_vehicle(&bus);
    c.bench_function("track/100m", |b| {
        b.iter(|| black_box(track(black_box(&traj), &bus, &config).expect("valid config")));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
