//! Reeds–Shepp lengths and candidate paths for 1 000 goals about the start,
//! within ten turning radii, headings uniform: what the search asks for at
//! every expansion (the analytic heuristic) and every shot.

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath_hybrid_astar::reeds_shepp;
use kinopath_vehicle_model::Pose2;
use std::hint::black_box;

fn goals() -> Vec<Pose2> {
    // A fixed linear congruential sequence: the same goals on every run.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..1000)
        .map(|_| Pose2::new(100.0 * next() - 50.0, 100.0 * next() - 50.0, std::f64::consts::TAU * next()))
        .collect()
}

fn bench(c: &mut Criterion) {
    let start = Pose2::new(0.0, 0.0, 0.0);
    let goals = goals();
    let r = 5.0;
    c.bench_function("reeds_shepp/distance_m x1000", |b| {
        b.iter(|| goals.iter().map(|g| reeds_shepp::distance_m(&start, black_box(g), r).unwrap_or(0.0)).sum::<f64>());
    });
    c.bench_function("reeds_shepp/cheapest_m x1000", |b| {
        b.iter(|| {
            goals.iter().map(|g| reeds_shepp::cheapest_m(&start, black_box(g), r, 1.0, 2.0).unwrap_or(0.0)).sum::<f64>()
        });
    });
    c.bench_function("reeds_shepp/for_each_candidate x1000", |b| {
        b.iter(|| {
            let mut n = 0usize;
            for g in &goals {
                reeds_shepp::for_each_candidate(&start, black_box(g), r, |c| n += c.segments().len());
            }
            n
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
