//! Smoothing the Hybrid A* path of the paper's scenes by both methods (the
//! field and the search run once, outside the timing).

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath::hybrid_astar::plan;
use kinopath::smoother::{Method, smooth};
use kinopath::{generate, pipeline};
use std::hint::black_box;
use std::path::Path;

fn smoother(c: &mut Criterion) {
    for (name, scenario) in
        [("random-100", generate::random_100(generate::DEFAULT_SEED)), ("parking", generate::parking())]
    {
        let world = scenario.resolve(Path::new("")).expect("built-in scenes are valid");
        let field = world.voronoi_field().expect("valid field settings");
        let path = plan(&pipeline::problem(&world, &field), &world.scenario.planner.search)
            .expect("the built-in scenes are solvable");
        let problem = pipeline::smoothing_problem(&world, &field, &path.poses);
        for (label, method) in
            [("levenberg-marquardt", Method::LevenbergMarquardt), ("gradient-descent", Method::GradientDescent)]
        {
            let mut config = world.scenario.planner.smoother.clone();
            config.method = method;
            let once = smooth(&problem, &config).expect("valid settings");
            // The iteration counts go with the times in the report.
            eprintln!(
                "smoother/{name}/{label}: {} iterations over {} segments, objective {:.4} -> {:.4}",
                once.stats.iterations, once.stats.segments, once.stats.objective_before, once.stats.objective_after
            );
            c.bench_function(&format!("smoother/{name}/{label}"), |b| {
                b.iter(|| black_box(smooth(&problem, &config).expect("valid settings")));
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = smoother
}
criterion_main!(benches);
