//! A map at another scale or a part of it: for maps drawn coarser than a robot's costmap
//! (the embedded warehouse's 0.25 m cells, a game map's rooms), and for benchmarks that
//! need a piece of a large one.

use search::{Cell, Grid, GridError};

/// `grid` with every cell made a `factor` x `factor` block.
pub fn upsample(grid: &Grid, factor: u32) -> Result<Grid, GridError> {
    let mut fine = Grid::new(grid.width() * factor, grid.height() * factor)?;
    for y in 0..fine.height() {
        for x in 0..fine.width() {
            let coarse = grid.terrain(Cell::new(x / factor, y / factor));
            fine.set_terrain(Cell::new(x, y), coarse);
        }
    }
    Ok(fine)
}

/// The top-left `width` x `height` cells of `grid` (at most all of it).
pub fn crop(grid: &Grid, width: u32, height: u32) -> Result<Grid, GridError> {
    let (width, height) = (width.min(grid.width()), height.min(grid.height()));
    let mut part = Grid::new(width, height)?;
    for y in 0..height {
        for x in 0..width {
            part.set_terrain(Cell::new(x, y), grid.terrain(Cell::new(x, y)));
        }
    }
    Ok(part)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upsampling_makes_blocks_and_cropping_keeps_the_top_left() {
        let mut grid = Grid::new(2, 1).unwrap();
        grid.set_passable(Cell::new(1, 0), false);
        let fine = upsample(&grid, 3).unwrap();
        assert_eq!((fine.width(), fine.height()), (6, 3));
        assert!(fine.is_passable(Cell::new(2, 2)) && !fine.is_passable(Cell::new(3, 0)));
        let part = crop(&fine, 4, 10).unwrap();
        assert_eq!((part.width(), part.height()), (4, 3));
        assert!(part.is_passable(Cell::new(2, 0)) && !part.is_passable(Cell::new(3, 2)));
    }
}
