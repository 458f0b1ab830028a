//! Rasterising the paper's scenes onto their grids.

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath::generate;
use std::hint::black_box;
use std::path::Path;

fn rasterise(c: &mut Criterion) {
    for (name, scenario) in
        [("random-100", generate::random_100(generate::DEFAULT_SEED)), ("parking", generate::parking())]
    {
        c.bench_function(&format!("rasterise/{name}"), |b| {
            b.iter(|| black_box(scenario.resolve(Path::new("")).expect("built-in scenes are valid")));
        });
    }
}

criterion_group!(benches, rasterise);
criterion_main!(benches);
