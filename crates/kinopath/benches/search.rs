//! The obstacle heuristic's cells and the Hybrid A* search on the paper's
//! scenes (the field is built once, outside the timing).

// criterion_group! generates undocumented functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinopath::hybrid_astar::obstacle_heuristic::{CostGrid, ObstacleHeuristicParams};
use kinopath::hybrid_astar::plan;
use kinopath::vehicle_model::Footprint;
use kinopath::{generate, pipeline};
use std::hint::black_box;
use std::path::Path;

fn search(c: &mut Criterion) {
    for (name, scenario) in
        [("random-100", generate::random_100(generate::DEFAULT_SEED)), ("parking", generate::parking())]
    {
        let world = scenario.resolve(Path::new("")).expect("built-in scenes are valid");
        let field = world.voronoi_field().expect("valid field settings");
        let config = &world.scenario.planner.search;
        let footprint = Footprint::of(&world.vehicle);
        let params = ObstacleHeuristicParams {
            clearance_m: footprint.inscribed_radius_m(),
            factor: ObstacleHeuristicParams::wall_keeping_factor(
                footprint.width_m(),
                world.map.grid.spec().resolution_m(),
            ),
            voronoi_penalty: config.voronoi_penalty,
        };
        c.bench_function(&format!("heuristic/{name}"), |b| {
            b.iter(|| {
                black_box(CostGrid::new(&world.map.grid, field.obstacle_distances(), field.field_values(), &params))
            });
        });
        let problem = pipeline::problem(&world, &field);
        c.bench_function(&format!("search/{name}"), |b| {
            b.iter(|| black_box(plan(&problem, config).expect("the built-in scenes are solvable")));
        });
    }
}

criterion_group!(benches, search);
criterion_main!(benches);
