//! Micro-benchmarks of the two engines, A* and jump point search, on generated maps (no data
//! files needed). Run with `cargo bench -p search`; compare variants within one run, these
//! machines are noisy.

use criterion::{Criterion, criterion_group, criterion_main};
use search::grid::Terrain;
use search::random::random_grid;
use search::{
    Cell, Graph, Grid, Heuristic, Jps, JumpMap, JumpTable, MoveRules, Search, astar, jps,
};
use std::hint::black_box;

/// A 512 x 512 map of 64-cell rooms joined by doors: long straight runs, few jump points.
fn rooms() -> Grid {
    let mut grid = Grid::new(512, 512).unwrap();
    for i in 0..512 {
        for wall in (63..512).step_by(64) {
            let door = i % 64 == 32;
            if !door {
                grid.set_passable(Cell::new(wall, i), false);
                grid.set_passable(Cell::new(i, wall), false);
            }
        }
    }
    grid
}

fn bench_engines(c: &mut Criterion) {
    let mut group = c.benchmark_group("engines");
    let small = random_grid(64, 48, 0.25, 3).unwrap();
    let mut random = random_grid(512, 512, 0.2, 7).unwrap();
    random.set_passable(Cell::new(0, 0), true);
    let cases = [
        ("random64x48-25", small, Cell::new(0, 0), Cell::new(63, 47)),
        ("random512-20", random, Cell::new(0, 0), Cell::new(511, 511)),
        ("rooms512", rooms(), Cell::new(1, 1), Cell::new(510, 500)),
    ];
    for (name, grid, start, goal) in cases {
        let graph = Graph::new(&grid, MoveRules::default());
        let mut search = Search::new();
        for heuristic in [Heuristic::Octile, Heuristic::Zero] {
            group.bench_function(format!("{name}/astar/{heuristic}"), |b| {
                b.iter(|| astar(&mut search, graph.view(), black_box(start), goal, heuristic))
            });
        }
        let map = JumpMap::of_terrain(&grid, Terrain::Ground);
        let mut search = Jps::new();
        group.bench_function(format!("{name}/jps/octile"), |b| {
            b.iter(|| jps(&mut search, &map, black_box(start), goal, Heuristic::Octile))
        });
        let table = JumpTable::new(&map);
        group.bench_function(format!("{name}/jps+/octile"), |b| {
            b.iter(|| {
                jps(
                    &mut search,
                    &table,
                    black_box(start),
                    goal,
                    Heuristic::Octile,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_engines);
criterion_main!(benches);
