//! Micro-benchmarks of the A* engine on generated maps (no data files needed).
//! Run with `cargo bench -p shared`; compare variants within one run, these machines are noisy.

use criterion::{Criterion, criterion_group, criterion_main};
use shared::default_map::{DEFAULT_GOAL, DEFAULT_START, default_map};
use shared::generate::random_grid;
use shared::{Cell, Graph, Heuristic, MoveRules, Search, astar};
use std::hint::black_box;

fn bench_astar(c: &mut Criterion) {
    let mut group = c.benchmark_group("astar");
    let warehouse = default_map();
    let mut random = random_grid(512, 512, 0.2, 7).unwrap();
    random.set_passable(Cell::new(0, 0), true);
    let cases = [
        ("warehouse-64x48", warehouse, DEFAULT_START, DEFAULT_GOAL),
        ("random512-20", random, Cell::new(0, 0), Cell::new(511, 511)),
    ];
    for (name, grid, start, goal) in cases {
        let graph = Graph::new(&grid, MoveRules::default());
        let mut search = Search::new();
        for heuristic in [Heuristic::Octile, Heuristic::Zero] {
            group.bench_function(format!("{name}/{heuristic}"), |b| {
                b.iter(|| astar(&mut search, graph.view(), black_box(start), goal, heuristic))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_astar);
criterion_main!(benches);
