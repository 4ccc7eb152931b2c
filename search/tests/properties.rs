//! Properties of the search on random grids, checked against an independent Dijkstra that
//! works on cells and the move rule itself (not on the engine or its move table).

use proptest::prelude::*;
use search::astar::G_RESOLUTION;
use search::grid::Terrain;
use search::moves::{COSTS, DELTAS, check_path, is_move_allowed};
use search::random::random_grid;
use search::{
    Cell, Connectivity, Engine, Graph, Grid, Heuristic, Jps, JumpMap, JumpTable, MoveRules, Search,
    SearchSpec, Status, astar, jps,
};
use std::collections::HashMap;

/// Exact distances from `source` to every reachable cell, by the independent Dijkstra.
fn reference_distances(grid: &Grid, rules: MoveRules, source: Cell) -> HashMap<Cell, f64> {
    let dist = oracle::dijkstra(grid, rules, source);
    (0..grid.height())
        .flat_map(|y| (0..grid.width()).map(move |x| Cell::new(x, y)))
        .map(|cell| (cell, dist[oracle::index(grid, cell)]))
        .filter(|(_, d)| d.is_finite())
        .collect()
}

fn rules_strategy() -> impl Strategy<Value = MoveRules> {
    prop_oneof![
        Just(MoveRules::default()),
        Just(MoveRules {
            connectivity: Connectivity::Eight,
            corner_cutting: true
        }),
        Just(MoveRules {
            connectivity: Connectivity::Four,
            corner_cutting: false
        }),
    ]
}

/// A random grid with a passable start and goal.
fn case() -> impl Strategy<Value = (Grid, Cell, Cell, MoveRules)> {
    (
        2u32..24,
        2u32..24,
        0.0f64..0.45,
        any::<u64>(),
        rules_strategy(),
    )
        .prop_flat_map(|(w, h, density, seed, rules)| {
            let grid = random_grid(w, h, density, seed).unwrap();
            (Just(grid), 0..w, 0..h, 0..w, 0..h, Just(rules)).prop_map(
                |(mut grid, sx, sy, gx, gy, rules)| {
                    let (start, goal) = (Cell::new(sx, sy), Cell::new(gx, gy));
                    grid.set_passable(start, true);
                    grid.set_passable(goal, true);
                    (grid, start, goal, rules)
                },
            )
        })
}

fn admissible(rules: MoveRules) -> Vec<Heuristic> {
    Heuristic::ALL
        .into_iter()
        .filter(|h| h.is_admissible(rules))
        .collect()
}

fn estimate(h: Heuristic, from: Cell, to: Cell) -> f64 {
    h.estimate(
        (from.x as f64 - to.x as f64).abs(),
        (from.y as f64 - to.y as f64).abs(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn astar_finds_optimal_valid_paths((grid, start, goal, rules) in case()) {
        let truth = reference_distances(&grid, rules, start).get(&goal).copied();
        let graph = Graph::new(&grid, rules);
        let mut search = Search::new();
        for h in admissible(rules) {
            let outcome = astar(&mut search, graph.view(), start, goal, h);
            match (&outcome.path, truth) {
                (None, None) => prop_assert_eq!(search.status(), Status::Exhausted),
                (Some(path), Some(cost)) => {
                    prop_assert!((path.cost - cost).abs() < 1e-9, "{h}: {} vs {cost}", path.cost);
                    prop_assert_eq!(path.cells.first(), Some(&start));
                    prop_assert_eq!(path.cells.last(), Some(&goal));
                    let checked = check_path(&grid, rules, &path.cells).unwrap();
                    prop_assert!((checked - path.cost).abs() < 1e-9);
                }
                (found, truth) => prop_assert!(false, "{h}: found {found:?}, truth {truth:?}"),
            }
        }
    }

    #[test]
    fn admissible_heuristics_never_overestimate_and_are_consistent(
        (grid, _start, goal, rules) in case()
    ) {
        let to_goal = reference_distances(&grid, rules, goal);
        for h in admissible(rules) {
            for (&cell, &d) in &to_goal {
                prop_assert!(estimate(h, cell, goal) <= d + 1e-9, "{h} overestimates at {cell}");
                for (&(dx, dy), &cost) in DELTAS.iter().zip(&COSTS) {
                    let (nx, ny) = (cell.x as i64 + dx as i64, cell.y as i64 + dy as i64);
                    if nx < 0 || ny < 0 {
                        continue;
                    }
                    let next = Cell::new(nx as u32, ny as u32);
                    if is_move_allowed(&grid, rules, cell, next) {
                        prop_assert!(
                            estimate(h, cell, goal) <= cost + estimate(h, next, goal) + 1e-9,
                            "{h} inconsistent on {cell} -> {next}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn move_table_agrees_with_the_move_rule((grid, _s, _g, rules) in case()) {
        let graph = Graph::new(&grid, rules);
        let view = graph.view();
        for y in 0..grid.height() {
            for x in 0..grid.width() {
                let cell = Cell::new(x, y);
                let mut from_table: Vec<Cell> =
                    view.neighbours(view.node(cell)).map(|(n, _)| view.cell(n)).collect();
                let mut from_rule: Vec<Cell> = DELTAS
                    .iter()
                    .filter_map(|&(dx, dy)| {
                        let (nx, ny) = (x as i64 + dx as i64, y as i64 + dy as i64);
                        (nx >= 0 && ny >= 0).then(|| Cell::new(nx as u32, ny as u32))
                    })
                    .filter(|&n| is_move_allowed(&grid, rules, cell, n))
                    .collect();
                from_table.sort_by_key(|c| (c.y, c.x));
                from_rule.sort_by_key(|c| (c.y, c.x));
                prop_assert_eq!(from_table, from_rule, "at {}", cell);
            }
        }
    }

    /// fmin is the minimum f over the open list at every step of a search, and gmin a lower
    /// bound within its resolution on the minimum g.
    #[test]
    fn fmin_and_gmin_track_the_open_list(
        (grid, start, goal, rules) in case(), batch in 1u64..20
    ) {
        let graph = Graph::new(&grid, rules);
        let view = graph.view();
        let mut search = Search::new();
        let heuristic = Heuristic::Octile;
        search.begin(view, SearchSpec { root: start, target: goal, heuristic, track_gmin: true, record_closed: true });
        // Every closed node is logged once (the heuristic is consistent: nothing reopens).
        let mut logged = 0u64;
        loop {
            let open = search.open_nodes();
            let g_of = |n| search.g(n).unwrap();
            let gmin = open.iter().map(|&n| g_of(n)).min_by(f64::total_cmp);
            let fmin = open
                .iter()
                .map(|&n| g_of(n) + estimate(heuristic, view.cell(n), goal))
                .min_by(f64::total_cmp);
            match (search.gmin(), gmin) {
                (Some(bound), Some(exact)) => {
                    prop_assert!(bound <= exact && exact - bound < G_RESOLUTION, "{bound} vs {exact}")
                }
                (a, b) => prop_assert_eq!(a, b),
            }
            match (search.fmin(), fmin) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-6),
                (a, b) => prop_assert_eq!(a, b),
            }
            let status = search.expand(view, batch);
            let mut closed = Vec::new();
            search.take_closed(&mut closed);
            prop_assert!(closed.iter().all(|&n| search.is_closed(n)));
            logged += closed.len() as u64;
            prop_assert_eq!(logged, search.expansions() + u64::from(status == Status::Reached));
            if status != Status::Searching {
                break;
            }
        }
    }

    /// A search reused across many queries answers each as a fresh one does.
    #[test]
    fn reuse_across_queries_matches_fresh_searches(
        (grid, _s, _g, rules) in case(), seeds in prop::collection::vec(any::<u64>(), 1..12)
    ) {
        let graph = Graph::new(&grid, rules);
        let free: Vec<Cell> = grid.passable_cells()
            .collect();
        let mut reused = Search::new();
        for seed in seeds {
            let start = free[(seed % free.len() as u64) as usize];
            let goal = free[((seed >> 32) % free.len() as u64) as usize];
            let a = astar(&mut reused, graph.view(), start, goal, Heuristic::Octile);
            let b = astar(&mut Search::new(), graph.view(), start, goal, Heuristic::Octile);
            prop_assert_eq!(a, b);
        }
    }
}

#[test]
fn manhattan_overestimates_diagonal_moves() {
    let grid = Grid::new(2, 2).unwrap();
    let rules = MoveRules::default();
    let d = reference_distances(&grid, rules, Cell::new(1, 1))[&Cell::new(0, 0)];
    assert!(estimate(Heuristic::Manhattan, Cell::new(0, 0), Cell::new(1, 1)) > d);
    assert!(!Heuristic::Manhattan.is_admissible(rules));
}

#[test]
fn start_equal_to_goal_costs_nothing() {
    let grid = Grid::new(5, 5).unwrap();
    let graph = Graph::new(&grid, MoveRules::default());
    let c = Cell::new(2, 3);
    let outcome = astar(&mut Search::new(), graph.view(), c, c, Heuristic::Octile);
    let path = outcome.path.unwrap();
    assert_eq!(
        (path.cells, path.cost, outcome.expansions),
        (vec![c], 0.0, 0)
    );
}

/// A random grid with patches of water, some of the time, and a start and goal of the same
/// terrain.
fn jps_case() -> impl Strategy<Value = (Grid, Cell, Cell)> {
    (2u32..90, 2u32..60, 0.0f64..0.5, any::<u64>(), any::<bool>()).prop_flat_map(
        |(w, h, density, seed, water)| {
            let mut grid = random_grid(w, h, density, seed).unwrap();
            if water {
                for y in 0..h / 2 {
                    for x in 0..w / 3 {
                        if grid.is_passable(Cell::new(x, y)) {
                            grid.set_terrain(Cell::new(x, y), Terrain::Water);
                        }
                    }
                }
            }
            (Just(grid), 0..w, 0..h, 0..w, 0..h).prop_map(|(mut grid, sx, sy, gx, gy)| {
                let (start, goal) = (Cell::new(sx, sy), Cell::new(gx, gy));
                let terrain = match grid.terrain(start) {
                    Terrain::Blocked => Terrain::Ground,
                    other => other,
                };
                grid.set_terrain(start, terrain);
                grid.set_terrain(goal, terrain);
                (grid, start, goal)
            })
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Jump point search returns the optimal cost of every query, as a path that obeys the
    /// move rule, with each heuristic it applies to; one search object serves both
    /// directions of each query. With the jump table it expands the same jump points.
    #[test]
    fn jump_point_search_finds_optimal_valid_paths((grid, start, goal) in jps_case()) {
        let rules = MoveRules::default();
        let map = JumpMap::of_terrain(&grid, grid.terrain(start));
        let table = JumpTable::new(&map);
        let (mut search, mut labelled) = (Jps::new(), Jps::new());
        for (from, to) in [(start, goal), (goal, start)] {
            let truth = reference_distances(&grid, rules, from).get(&to).copied();
            for h in [Heuristic::Octile, Heuristic::Euclidean, Heuristic::Chebyshev] {
                prop_assert_eq!(Engine::Jps.resolve(rules, h, false), Engine::Jps);
                let outcome = jps(&mut search, &map, from, to, h);
                let with_table = jps(&mut labelled, &table, from, to, h);
                prop_assert_eq!(with_table.expansions, outcome.expansions);
                prop_assert_eq!(&with_table.path, &outcome.path);
                match (&outcome.path, truth) {
                    (None, None) => prop_assert_eq!(search.status(), Status::Exhausted),
                    (Some(path), Some(cost)) => {
                        prop_assert!((path.cost - cost).abs() < 1e-9, "{h}: {} vs {cost}", path.cost);
                        prop_assert_eq!(path.cells.first(), Some(&from));
                        prop_assert_eq!(path.cells.last(), Some(&to));
                        let checked = check_path(&grid, rules, &path.cells).unwrap();
                        prop_assert!((checked - path.cost).abs() < 1e-9);
                    }
                    (found, truth) => prop_assert!(false, "{h}: found {found:?}, truth {truth:?}"),
                }
            }
        }
    }
}
