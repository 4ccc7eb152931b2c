//! The reference every engine is checked against: exact distances by a Dijkstra on cells and
//! the move rule itself ([`search::moves::is_move_allowed`]), not on any engine, its move
//! table or its open list. For tests only.
//!
//! ```
//! use search::{Cell, Grid, MoveRules};
//! let mut grid = Grid::new(3, 3).unwrap();
//! grid.set_passable(Cell::new(1, 1), false);
//! let dist = oracle::dijkstra(&grid, MoveRules::default(), Cell::new(0, 0));
//! assert_eq!(dist[oracle::index(&grid, Cell::new(2, 0))], 2.0);
//! // Round the pillar: no diagonal move passes a blocked cell.
//! assert_eq!(dist[oracle::index(&grid, Cell::new(2, 2))], 4.0);
//! ```

use search::moves::{COSTS, DELTAS, is_move_allowed};
use search::{Cell, Grid, MoveRules};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Exact distances from `source` to every cell, row-major ([`index`]); unreachable cells are
/// infinite.
pub fn dijkstra(grid: &Grid, rules: MoveRules, source: Cell) -> Vec<f64> {
    weighted_dijkstra(grid, rules, source, |_, _, length| length)
}

/// The same with the cost of each move from the cell `a` to the cell `b` of length `length`
/// given by `cost`.
pub fn weighted_dijkstra(
    grid: &Grid,
    rules: MoveRules,
    source: Cell,
    cost: impl Fn(Cell, Cell, f64) -> f64,
) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; grid.width() as usize * grid.height() as usize];
    dist[index(grid, source)] = 0.0;
    // Costs as integer keys in units of 2^-30 cells: exact enough, and totally ordered.
    let key = |d: f64| (d * (1u64 << 30) as f64) as u64;
    let mut heap = BinaryHeap::from([Reverse((0u64, source.x, source.y))]);
    while let Some(Reverse((k, x, y))) = heap.pop() {
        let cell = Cell::new(x, y);
        let d = dist[index(grid, cell)];
        if k > key(d) {
            continue;
        }
        for (&(dx, dy), &length) in DELTAS.iter().zip(&COSTS) {
            let (nx, ny) = (i64::from(x) + i64::from(dx), i64::from(y) + i64::from(dy));
            if nx < 0 || ny < 0 {
                continue;
            }
            let next = Cell::new(nx as u32, ny as u32);
            if !is_move_allowed(grid, rules, cell, next) {
                continue;
            }
            let step = cost(cell, next, length);
            if d + step < dist[index(grid, next)] - 1e-12 {
                dist[index(grid, next)] = d + step;
                heap.push(Reverse((key(d + step), next.x, next.y)));
            }
        }
    }
    dist
}

/// Where `cell` is in the distances [`dijkstra`] returns.
pub fn index(grid: &Grid, cell: Cell) -> usize {
    cell.y as usize * grid.width() as usize + cell.x as usize
}

/// The cost of the move from `p` to `q` of length `length` on `grid` (for
/// [`weighted_dijkstra`]), from the definition in `search::costs`, each cell's factor given by
/// `factor`: a straight move the mean of its two cells' factors, a diagonal the mean of the
/// free cells of the 2 x 2 block it crosses, times its length.
pub fn move_cost(grid: &Grid, factor: impl Fn(Cell) -> f64) -> impl Fn(Cell, Cell, f64) -> f64 {
    move |p, q, length| {
        if p.x == q.x || p.y == q.y {
            return length * 0.5 * (factor(p) + factor(q));
        }
        let block = [p, q, Cell::new(q.x, p.y), Cell::new(p.x, q.y)];
        let free: Vec<f64> = block
            .into_iter()
            .filter(|&c| grid.is_passable(c))
            .map(&factor)
            .collect();
        length * free.iter().sum::<f64>() / free.len() as f64
    }
}
