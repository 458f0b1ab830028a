//! The Voronoi field of the paper's scenes: the distance transform alone and
//! the whole field (labels, distance, GVD, `d_V`, `ρ_V`), fresh and rebuilt in
//! place, on 1 and 2 threads.

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath::generate;
use kinopath::voronoi_field::{DistanceMap, VoronoiField};
use std::hint::black_box;
use std::path::Path;

fn field(c: &mut Criterion) {
    for (name, scenario) in
        [("random-100", generate::random_100(generate::DEFAULT_SEED)), ("parking", generate::parking())]
    {
        let world = scenario.resolve(Path::new("")).expect("built-in scenes are valid");
        let config = world.field_config();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool");
            c.bench_function(&format!("distance_transform/{name}/{threads}t"), |b| {
                b.iter(|| pool.install(|| black_box(DistanceMap::build(&world.map.grid).expect("grid fits"))));
            });
            c.bench_function(&format!("voronoi_field/{name}/{threads}t"), |b| {
                b.iter(|| {
                    pool.install(|| black_box(VoronoiField::build(&world.map.grid, &config).expect("valid config")))
                });
            });
            // The same work into the buffers of an existing field: no fresh pages.
            let mut field = VoronoiField::build(&world.map.grid, &config).expect("valid config");
            c.bench_function(&format!("voronoi_field_rebuild/{name}/{threads}t"), |b| {
                b.iter(|| pool.install(|| field.rebuild(black_box(&world.map.grid), &config).expect("valid config")));
            });
        }
    }
}

criterion_group!(benches, field);
criterion_main!(benches);
