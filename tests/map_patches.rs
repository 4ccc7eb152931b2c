//! A process group whose map changes in place answers as a planner built from scratch on
//! each version: random sequences of changed rectangles (cells blocked or cleared, costs laid
//! anew), queries between them or several changes at once, uniform and weighted moves, every
//! engine, one pair or two. The workers rebuild only what each change reaches when they hold
//! a version the change began from.

use planner::{InProcessPlanner, PlanRequest, Planner};
use proptest::prelude::*;
use search::costs::CostLayer;
use search::random::random_grid;
use search::{Cell, Engine, Heuristic, MoveRules, Rect};

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn a_group_on_a_patched_map_answers_as_a_new_planner(
        size in 12u32..40,
        density in 0.0f64..0.25,
        seed in any::<u64>(),
        weight in prop_oneof![Just(None), (0.5f64..6.0).prop_map(Some)],
        engine in prop::sample::select(Engine::ALL.to_vec()),
        pairs in 1usize..=2,
        changes in prop::collection::vec((any::<u32>(), any::<u32>(), 1u32..8, 1u32..8, 0.0f64..0.7, any::<bool>()), 2..7),
        picks in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 10),
    ) {
        let mut grid = random_grid(size, size, density, seed).unwrap();
        let mut costs: Vec<u8> = (0..size * size).map(|i| (((u64::from(i) * 2_654_435_761) ^ seed) % 5 * 60) as u8).collect();
        let layer = |costs: &[u8]| CostLayer::from_cells(size, size, costs.to_vec()).unwrap();
        let rules = MoveRules::default();
        let options = coordinator::group::GroupOptions {
            pairs,
            meet: shared::MeetRule::Optimal,
            batch: 16,
            prune: true,
            // Every query on a pair: the workers plan on every version.
            inline: 0,
            jump_pairs: None,
            executable: env!("CARGO_BIN_EXE_twinstar").into(),
        };
        let start = |grid: &search::Grid, costs: &[u8]| {
            let layer = layer(costs);
            coordinator::start_planner(grid.clone(), rules, coordinator::Mode::Group(options.clone()), engine, weight.map(|w| (&layer, w)))
        };
        let mut group = start(&grid, &costs).unwrap();
        let mut random = seed | 1;
        let mut next = move || {
            random ^= random << 13;
            random ^= random >> 7;
            random ^= random << 17;
            random
        };
        for (x, y, w, h, blocked, ask) in changes {
            let (x, y) = (x % size, y % size);
            let rect = Rect::new(x, y, w.min(size - x), h.min(size - y));
            for cell in rect.cells() {
                grid.set_passable(cell, (next() % 1000) as f64 >= blocked * 1000.0);
                costs[(cell.y * size + cell.x) as usize] = (next() % 4 * 80) as u8;
            }
            group.update_map(&grid, Some(&layer(&costs)), rect).unwrap();
            // Some changes come one after another with no query between them.
            if !ask {
                continue;
            }
            let free: Vec<Cell> = grid.passable_cells().collect();
            if free.len() < 2 {
                continue;
            }
            let fresh_layer = layer(&costs);
            let mut fresh = InProcessPlanner::new(grid.clone(), rules).weighted_by(weight.map(|w| (&fresh_layer, w)));
            // Half the queries start where the map changed, where a stale map would show.
            let near: Vec<Cell> = rect.grown(1, size, size).cells().filter(|&c| grid.is_passable(c)).collect();
            let requests: Vec<PlanRequest> = picks.iter().enumerate().map(|(k, (a, b))| PlanRequest {
                start: if k % 2 == 0 && !near.is_empty() { *a.get(&near) } else { *a.get(&free) },
                goal: *b.get(&free), heuristic: Heuristic::Octile,
                engine, explored: false, time_limit: None,
            }).collect();
            let mut answers = vec![None; requests.len()];
            group.plan_all(&requests, &mut |i, outcome| answers[i] = Some(outcome.unwrap())).unwrap();
            for (request, answer) in requests.iter().zip(answers) {
                let answer = answer.expect("every request answered");
                let expected = fresh.plan(*request).unwrap();
                match (&answer.path, &expected.path) {
                    (None, None) => {}
                    (Some(ours), Some(theirs)) => {
                        prop_assert!((ours.cost - theirs.cost).abs() < 1e-9 * theirs.cost.max(1.0),
                            "{:?} {} to {}: {} against {}", answer.answered_by, request.start, request.goal, ours.cost, theirs.cost);
                        search::moves::check_path(&grid, rules, &ours.cells).unwrap();
                    }
                    (ours, theirs) => prop_assert!(false, "{} to {}: {ours:?} against {theirs:?}", request.start, request.goal),
                }
            }
        }
    }
}
