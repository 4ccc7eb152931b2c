//! What the tests of weighted jump point search share: costs laid out as plateaus, gradients
//! or noise, and answers checked against the oracle's weighted Dijkstra.

use oracle::{move_cost, weighted_dijkstra};
use proptest::prelude::*;
use search::costs::factors;
use search::{Cell, CostCells, Grid, Heuristic, Jpsw, MoveRules, jpsw_within};

/// How costs are laid out.
#[derive(Debug, Clone, Copy)]
pub enum Pattern {
    /// Rectangles of one cost over a cost-free floor.
    Plateaus,
    /// Costs falling off around a few centres, as an inflation layer's.
    Gradients,
    /// An independent cost per cell from a few classes.
    Noise,
}

pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    pub fn below(&mut self, n: u32) -> u32 {
        (self.next() % u64::from(n.max(1))) as u32
    }
}

pub fn costs(width: u32, height: u32, pattern: Pattern, seed: u64) -> Vec<u8> {
    let mut rng = Rng(seed | 1);
    let mut costs = vec![0u8; (width * height) as usize];
    match pattern {
        Pattern::Plateaus => {
            for _ in 0..1 + rng.below(6) {
                let (x0, y0) = (rng.below(width), rng.below(height));
                let (w, h) = (1 + rng.below(width / 2 + 1), 1 + rng.below(height / 2 + 1));
                let cost = [50u8, 120, 252][rng.below(3) as usize];
                for y in y0..(y0 + h).min(height) {
                    for x in x0..(x0 + w).min(width) {
                        costs[(y * width + x) as usize] = cost;
                    }
                }
            }
        }
        Pattern::Gradients => {
            let centres: Vec<(f64, f64)> = (0..1 + rng.below(4))
                .map(|_| (f64::from(rng.below(width)), f64::from(rng.below(height))))
                .collect();
            for y in 0..height {
                for x in 0..width {
                    let near = (centres.iter())
                        .map(|&(cx, cy)| (cx - f64::from(x)).hypot(cy - f64::from(y)))
                        .fold(f64::INFINITY, f64::min);
                    costs[(y * width + x) as usize] = (252.0 * (-0.4 * near).exp()) as u8;
                }
            }
        }
        Pattern::Noise => {
            let classes = [0u8, 0, 0, 30, 90, 252];
            for cost in &mut costs {
                *cost = classes[rng.below(classes.len() as u32) as usize];
            }
        }
    }
    costs
}

/// The cells of `grid` whose costs, row by row, are `costs` at `weight`.
pub fn cells_of(grid: &Grid, costs: &[u8], weight: f64) -> CostCells {
    let width = grid.width();
    CostCells::new(
        width,
        grid.height(),
        |x, y| grid.is_passable(Cell::new(x, y)),
        |x, y| costs[(y * width + x) as usize],
        &factors(weight),
    )
}

/// Checks the answers of `search` on `cells` (those of [`cells_of`] on the other arguments)
/// to `queries` against the oracle's.
pub fn check_answers(
    grid: &Grid,
    costs: &[u8],
    weight: f64,
    cells: &CostCells,
    search: &mut Jpsw,
    queries: &[(Cell, Cell)],
) {
    let width = grid.width();
    let table = factors(weight);
    let factor = |c: Cell| table[usize::from(costs[(c.y * width + c.x) as usize])];
    let cost = move_cost(grid, factor);
    let rules = MoveRules::default();
    for &(start, goal) in queries {
        let reference = weighted_dijkstra(grid, rules, start, &cost);
        let best = reference[(goal.y * width + goal.x) as usize];
        let outcome =
            jpsw_within(search, cells, start, goal, Heuristic::Octile, u64::MAX).expect("no limit");
        match outcome.path {
            None => assert!(
                best.is_infinite(),
                "{start} to {goal}: none, Dijkstra {best}"
            ),
            Some(path) => {
                let tolerance = 1e-9 * best.max(1.0);
                assert!(
                    (path.cost - best).abs() <= tolerance,
                    "{start} to {goal}: {} against Dijkstra's {best}",
                    path.cost
                );
                assert_eq!((path.cells[0], *path.cells.last().unwrap()), (start, goal));
                let walked: f64 = (path.cells.windows(2))
                    .map(|w| {
                        let (p, q) = (w[0], w[1]);
                        assert!(search::moves::is_move_allowed(grid, rules, p, q), "{p} {q}");
                        let length = if p.x == q.x || p.y == q.y {
                            1.0
                        } else {
                            2f64.sqrt()
                        };
                        cost(p, q, length)
                    })
                    .sum();
                assert!(
                    (walked - best).abs() <= tolerance,
                    "walked {walked}, {best}"
                );
            }
        }
    }
}

pub fn pattern() -> impl Strategy<Value = Pattern> {
    prop_oneof![
        Just(Pattern::Plateaus),
        Just(Pattern::Gradients),
        Just(Pattern::Noise)
    ]
}
