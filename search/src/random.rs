//! Random obstacle grids, as in the paper's simulations (and for tests and benchmarks).

use crate::error::GridError;
use crate::grid::{Cell, Grid};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A `width` x `height` grid where each cell is blocked with probability `density`
/// (clamped to 0..=1), drawn from a portable seeded generator: the same seed gives the same
/// map on every machine. The corners (0, 0) and (width - 1, height - 1) are kept free, so that
/// the paper's corner-to-corner query can always be posed (it may still have no path).
pub fn random_grid(width: u32, height: u32, density: f64, seed: u64) -> Result<Grid, GridError> {
    let mut grid = Grid::new(width, height)?;
    let density = density.clamp(0.0, 1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for y in 0..height {
        for x in 0..width {
            if rng.random_bool(density) {
                grid.set_passable(Cell::new(x, y), false);
            }
        }
    }
    grid.set_passable(Cell::new(0, 0), true);
    grid.set_passable(Cell::new(width - 1, height - 1), true);
    Ok(grid)
}

/// `count` queries between free cells of `grid` drawn from a portable seeded generator (a
/// pair may have no path between its cells). Empty when the grid has no free cell.
pub fn random_queries(grid: &Grid, count: usize, seed: u64) -> Vec<(Cell, Cell)> {
    let free: Vec<Cell> = grid.passable_cells().collect();
    if free.is_empty() {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pick = || free[rng.random_range(0..free.len())];
    (0..count).map(|_| (pick(), pick())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_map_and_density_is_respected() {
        let a = random_grid(100, 100, 0.3, 7).unwrap();
        assert_eq!(a, random_grid(100, 100, 0.3, 7).unwrap());
        assert_ne!(a, random_grid(100, 100, 0.3, 8).unwrap());
        let blocked = 100 * 100 - a.free_cells();
        assert!((2700..3300).contains(&blocked), "{blocked} blocked cells");
        assert!(a.is_passable(Cell::new(0, 0)) && a.is_passable(Cell::new(99, 99)));
        let queries = random_queries(&a, 50, 3);
        assert_eq!(queries, random_queries(&a, 50, 3));
        assert_eq!(queries.len(), 50);
        assert!(
            queries
                .iter()
                .all(|&(s, g)| a.is_passable(s) && a.is_passable(g))
        );
    }

    #[test]
    fn extreme_densities() {
        assert_eq!(random_grid(10, 10, 0.0, 1).unwrap().free_cells(), 100);
        assert_eq!(random_grid(10, 10, 1.0, 1).unwrap().free_cells(), 2);
    }
}
