//! Maps changed in place: after random sequences of changed rectangles (cells blocked or
//! cleared, costs laid anew), the move table, the move costs, the jump point maps, the jump
//! tables and the cells of weighted jump point search updated over each rectangle equal those
//! built from scratch on the changed map, and a weighted search that kept its per-cell caches
//! across the changes answers as the oracle's Dijkstra does.

mod common;

use common::{Rng, cells_of, check_answers, costs, pattern};
use proptest::prelude::*;
use search::costs::{CostLayer, MoveCosts};
use search::random::random_grid;
use search::{
    Cell, Engine, Graph, Grid, Jpsw, JumpMap, JumpMaps, JumpSource, JumpTable, MoveRules, Rect,
};

/// Every map, table and set of cells of `maps` for ground is what a build on `grid` with
/// `costs` at `weight` gives.
fn check_built(maps: &JumpMaps, grid: &Grid, costs: &[u8], weight: f64) {
    let fresh = JumpMap::of_terrain(grid, search::grid::Terrain::Ground);
    let code = search::grid::Terrain::Ground.code();
    match maps.built(Engine::Jps, code) {
        Some(JumpSource::Scans(map)) => assert_eq!(map, &fresh, "the jump map"),
        other => panic!("no jump map: {other:?}"),
    }
    match maps.built(Engine::JpsPlus, code) {
        Some(JumpSource::Table(table)) => assert_eq!(table, &JumpTable::new(&fresh), "the table"),
        other => panic!("no jump table: {other:?}"),
    }
    let cells = maps.built_cost_cells(code).expect("built");
    assert_eq!(cells, &cells_of(grid, costs, weight), "the weighted cells");
}

/// The terrain codes of `grid` as the jump point maps read them.
fn terrain(grid: &Grid) -> impl Fn(u32, u32) -> u8 + Copy + '_ {
    move |x, y| grid.terrain(Cell::new(x, y)).code()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, ..ProptestConfig::default() })]

    #[test]
    fn a_map_changed_in_place_is_the_changed_map(
        width in 1u32..40,
        height in 1u32..40,
        density in prop_oneof![Just(0.0), 0.0f64..0.35],
        pattern in pattern(),
        seed in any::<u64>(),
        weight in prop_oneof![Just(0.0), 0.0f64..4.0, 4.0f64..100.0],
        changes in prop::collection::vec((any::<u32>(), any::<u32>(), 1u32..10, 1u32..10, 0.0f64..0.6), 1..8),
    ) {
        let mut grid = random_grid(width, height, density, seed).unwrap();
        let mut costs = costs(width, height, pattern, seed);
        let layer = |costs: &[u8]| CostLayer::from_cells(width, height, costs.to_vec()).unwrap();
        let rules = MoveRules::default();
        let mut graph = Graph::new(&grid, rules);
        let mut moves = MoveCosts::new(&grid, &layer(&costs), weight);
        let mut maps = JumpMaps::default();
        for engine in [Engine::Jps, Engine::JpsPlus, Engine::Jpsw] {
            maps.prepare(engine, width, height, terrain(&grid), Some(moves.view()));
        }
        let mut search = Jpsw::new();
        let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15 | 1);
        for (x, y, w, h, blocked) in changes {
            let (x, y) = (x % width, y % height);
            let rect = Rect::new(x, y, w.min(width - x), h.min(height - y));
            for cell in rect.cells() {
                grid.set_passable(cell, f64::from(rng.below(1000)) >= blocked * 1000.0);
                costs[(cell.y * width + cell.x) as usize] = [0u8, 0, 40, 140, 252][rng.below(5) as usize];
            }
            let changed = layer(&costs);
            graph.update(&grid, rect);
            prop_assert_eq!(&graph, &Graph::new(&grid, rules));
            moves.update(&grid, &changed, rect);
            prop_assert_eq!(&moves, &MoveCosts::new(&grid, &changed, weight));
            maps.update(rect, width, height, terrain(&grid), Some(moves.view()));
            check_built(&maps, &grid, &costs, weight);
            let free: Vec<Cell> = grid.passable_cells().collect();
            if free.is_empty() {
                continue;
            }
            let pick = |rng: &mut Rng| free[rng.below(free.len() as u32) as usize];
            let queries: Vec<(Cell, Cell)> = (0..4).map(|_| (pick(&mut rng), pick(&mut rng))).collect();
            let cells = maps.built_cost_cells(search::grid::Terrain::Ground.code()).expect("built");
            check_answers(&grid, &costs, weight, cells, &mut search, &queries);
        }
    }
}
