//! Micro-benchmarks of the A* engine on generated maps (no data files needed).
//! Run with `cargo bench -p search`; compare variants within one run, these machines are noisy.

use criterion::{Criterion, criterion_group, criterion_main};
use search::random::random_grid;
use search::{Cell, Graph, Heuristic, MoveRules, Search, astar};
use std::hint::black_box;

fn bench_astar(c: &mut Criterion) {
    let mut group = c.benchmark_group("astar");
    let small = random_grid(64, 48, 0.25, 3).unwrap();
    let mut random = random_grid(512, 512, 0.2, 7).unwrap();
    random.set_passable(Cell::new(0, 0), true);
    let cases = [
        ("random64x48-25", small, Cell::new(0, 0), Cell::new(63, 47)),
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
