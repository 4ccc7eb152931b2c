//! Weighted jump point search against an independent weighted Dijkstra (the oracle crate's,
//! with its move cost written out from the definition): random maps with plateaus,
//! gradients and noise of costs, weights 0 to 100, obstacles or none, every answer's cost and
//! its path's own cost.

mod common;

use common::{cells_of, check_answers, costs, pattern};
use proptest::prelude::*;
use search::random::random_grid;
use search::{Cell, Jpsw};

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn answers_match_a_weighted_dijkstra(
        width in 1u32..40,
        height in 1u32..40,
        density in prop_oneof![Just(0.0), 0.0f64..0.35],
        pattern in pattern(),
        seed in any::<u64>(),
        weight in prop_oneof![Just(0.0), 0.0f64..4.0, 4.0f64..100.0],
        picks in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>()), 6),
    ) {
        let grid = random_grid(width, height, density, seed).unwrap();
        let free: Vec<Cell> = grid.passable_cells()
            .collect();
        prop_assume!(!free.is_empty());
        let costs = costs(width, height, pattern, seed);
        let queries: Vec<(Cell, Cell)> =
            picks.iter().map(|(a, b)| (*a.get(&free), *b.get(&free))).collect();
        let cells = cells_of(&grid, &costs, weight);
        check_answers(&grid, &costs, weight, &cells, &mut Jpsw::new(), &queries);
    }
}
