//! Planning on traversal costs: every answer against an independent weighted Dijkstra on
//! random maps with random cost layers, with the move cost written out from its definition
//! (each cell's factor `1 + w c / 252`; a straight move the mean of its two cells', a
//! diagonal sqrt 2 times the mean of the free cells of the 2 x 2 block it crosses).

use oracle::{move_cost, weighted_dijkstra};
use planner::{InProcessPlanner, PlanRequest, Planner};
use proptest::prelude::*;
use search::costs::CostLayer;
use search::random::random_grid;
use search::{Cell, Engine, Heuristic, MoveRules};

fn random_layer(width: u32, height: u32, seed: u64, blobs: u32) -> CostLayer {
    // Costs that fall off around a few random centres, as an inflation layer's do.
    let mut state = seed | 1;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let centres: Vec<(f64, f64)> = (0..blobs)
        .map(|_| {
            (
                (random() % u64::from(width)) as f64,
                (random() % u64::from(height)) as f64,
            )
        })
        .collect();
    let mut layer = CostLayer::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let near = centres
                .iter()
                .map(|&(cx, cy)| (cx - f64::from(x)).hypot(cy - f64::from(y)))
                .fold(f64::INFINITY, f64::min);
            let cost = (252.0 * (-0.3 * near).exp()) as u8;
            layer.set(Cell::new(x, y), cost).unwrap();
        }
    }
    layer
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn weighted_answers_match_an_independent_dijkstra(
        width in 10u32..50,
        height in 10u32..40,
        density in 0.0f64..0.3,
        seed in any::<u64>(),
        weight in prop_oneof![Just(0.0), 0.1f64..8.0],
        engine in prop_oneof![Just(Engine::Jps), Just(Engine::Astar), Just(Engine::JpsPlus), Just(Engine::Jpsw)],
        corner_cutting in any::<bool>(),
        picks in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 10),
    ) {
        let mut grid = random_grid(width, height, density, seed).unwrap();
        grid.set_passable(Cell::new(0, 0), true);
        let layer = random_layer(width, height, seed, 4);
        let free: Vec<Cell> = grid.passable_cells()
            .collect();
        let rules = MoveRules { corner_cutting, ..MoveRules::default() };
        let factor = |c: Cell| 1.0 + weight * f64::from(layer.cost(c)) / 252.0;
        let mut planner = InProcessPlanner::new(grid.clone(), rules).with_costs(&layer, weight);
        for (a, b) in &picks {
            let (start, goal) = (*a.get(&free), *b.get(&free));
            let reference = weighted_dijkstra(&grid, rules, start, move_cost(&grid, factor));
            let best = reference[(goal.y * width + goal.x) as usize];
            let outcome = planner
                .plan(PlanRequest { start, goal, heuristic: Heuristic::Octile, engine, explored: false, time_limit: None })
                .unwrap();
            match &outcome.path {
                None => prop_assert!(best.is_infinite(), "no path, Dijkstra {best}"),
                Some(path) => {
                    prop_assert!((path.cost - best).abs() < 1e-9, "{} against {best}", path.cost);
                    // The path's own cost, move by move from the definition.
                    let cost = move_cost(&grid, factor);
                    let walked: f64 = path.cells.windows(2).map(|w| {
                        let length = if w[0].x != w[1].x && w[0].y != w[1].y { std::f64::consts::SQRT_2 } else { 1.0 };
                        cost(w[0], w[1], length)
                    }).sum();
                    prop_assert!((walked - best).abs() < 1e-9);
                    search::moves::check_path(&grid, rules, &path.cells).unwrap();
                }
            }
            // On weighted moves jump point search is the weighted one, where it applies.
            prop_assert_eq!(outcome.engine, engine.resolve(rules, Heuristic::Octile, weight > 0.0));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, ..ProptestConfig::default() })]

    /// The process group on weighted moves (the workers get the costs in the shared map and
    /// run A* with them): every answer, from the coordinator or a pair, one pair or two,
    /// tiny batches or large, at the independent Dijkstra's cost.
    #[test]
    fn the_group_on_weighted_moves_matches_an_independent_dijkstra(
        size in 15u32..45,
        density in 0.0f64..0.3,
        seed in any::<u64>(),
        weight in 0.5f64..6.0,
        pairs in 1usize..=2,
        batch in prop_oneof![Just(3u32), Just(1024)],
        inline in prop_oneof![Just(0u64), Just(64)],
        picks in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 12),
    ) {
        let grid = random_grid(size, size, density, seed).unwrap();
        let layer = random_layer(size, size, seed, 3);
        let free: Vec<Cell> = grid.passable_cells()
            .collect();
        prop_assume!(free.len() > 2);
        let rules = MoveRules::default();
        let options = coordinator::group::GroupOptions {
            pairs,
            meet: shared::MeetRule::Optimal,
            batch,
            prune: true,
            inline,
            jump_pairs: None,
            executable: env!("CARGO_BIN_EXE_twinstar").into(),
        };
        let mut group = coordinator::start_planner(
            grid.clone(), rules, coordinator::Mode::Group(options), Engine::Jps, Some((&layer, weight)),
        ).unwrap();
        let factor = |c: Cell| 1.0 + weight * f64::from(layer.cost(c)) / 252.0;
        let requests: Vec<PlanRequest> = picks.iter().map(|(a, b)| PlanRequest {
            start: *a.get(&free), goal: *b.get(&free), heuristic: Heuristic::Octile,
            engine: Engine::Jps, explored: false, time_limit: None,
        }).collect();
        let mut answers = vec![None; requests.len()];
        group.plan_all(&requests, &mut |i, outcome| answers[i] = Some(outcome.unwrap())).unwrap();
        let mut engines = Vec::new();
        for (request, answer) in requests.iter().zip(answers) {
            let answer = answer.expect("every request answered");
            let reference = weighted_dijkstra(&grid, rules, request.start, move_cost(&grid, factor));
            let best = reference[(request.goal.y * size + request.goal.x) as usize];
            match &answer.path {
                None => prop_assert!(best.is_infinite()),
                Some(path) => {
                    prop_assert!((path.cost - best).abs() < 1e-9, "{:?}: {} against {best}", answer.answered_by, path.cost);
                    search::moves::check_path(&grid, rules, &path.cells).unwrap();
                }
            }
            // The router sends a query to the coordinator or a pair of weighted jump point
            // search, or to a pair of A*.
            prop_assert!(matches!(answer.engine, Engine::Jpsw | Engine::Astar), "{}", answer.engine);
            engines.push(answer.engine);
        }
        // The first query of a distance class is measured on the coordinator (or answered
        // within its inline budget): weighted jump point search answers some.
        prop_assert!(engines.contains(&Engine::Jpsw), "{engines:?}");
    }
}

/// With weight, a path leaves a costly band that a path without weight crosses.
#[test]
fn a_weighted_path_goes_around_a_costly_band() {
    let grid = search::Grid::new(30, 11).unwrap();
    let mut layer = CostLayer::new(30, 11);
    // A costly vertical band, open only at its bottom row.
    for y in 0..10 {
        for x in 14..16 {
            layer.set(Cell::new(x, y), 252).unwrap();
        }
    }
    let request = PlanRequest {
        start: Cell::new(2, 2),
        goal: Cell::new(27, 2),
        heuristic: Heuristic::Octile,
        engine: Engine::Astar,
        explored: false,
        time_limit: None,
    };
    let plain = InProcessPlanner::new(grid.clone(), MoveRules::default())
        .plan(request)
        .unwrap();
    let mut weighted = InProcessPlanner::new(grid, MoveRules::default()).with_costs(&layer, 10.0);
    let around = weighted.plan(request).unwrap();
    let touches = |cells: &[Cell]| cells.iter().any(|c| layer.cost(*c) > 0);
    assert!(touches(&plain.path.unwrap().cells));
    assert!(!touches(&around.path.unwrap().cells));
}
