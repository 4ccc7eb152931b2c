//! One bit a cell, and the straight scans of jump point search as word operations.
//!
//! Rows are padded to whole 64-bit words with a blocked word before the first cell, blocked
//! bits after the last, and a blocked row above and below the map, so that a scan reads any
//! 64-cell window around a map cell without a bounds test. A straight scan stops at the first
//! forced neighbour or before the first blocked cell; vertical scans run as horizontal scans
//! of the transposed copy ([`JumpMap`]), so that they scan words too.

use crate::grid::{Cell, Grid, Terrain};
use crate::rect::Rect;

/// Blocked bits before a row's first cell: one whole word, so that a westward window ending
/// at any cell starts inside the row.
const LEAD: usize = 64;

/// A bit per cell, 1 for free, with blocked padding.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BitGrid {
    width: u32,
    height: u32,
    words_per_row: usize,
    words: Vec<u64>,
}

/// Where a straight scan stopped, as the coordinate along the scanned axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stop {
    /// The last cell the scan reached: a jump point, or the last free cell before a wall.
    pub at: u32,
    /// True when `at` is a jump point (it has a forced neighbour).
    pub jump_point: bool,
}

impl BitGrid {
    /// A `width` x `height` grid whose free cells are those for which `free(x, y)` holds.
    pub fn from_fn(width: u32, height: u32, free: impl Fn(u32, u32) -> bool) -> Self {
        let words_per_row = (LEAD + width as usize).div_ceil(64) + 1;
        let mut words = vec![0u64; words_per_row * (height as usize + 2)];
        for y in 0..height {
            let row = (y as usize + 1) * words_per_row;
            for x in 0..width {
                if free(x, y) {
                    let bit = LEAD + x as usize;
                    words[row + bit / 64] |= 1 << (bit % 64);
                }
            }
        }
        Self {
            width,
            height,
            words_per_row,
            words,
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Makes `(x, y)`, a cell of the map, free or blocked.
    pub fn set(&mut self, x: u32, y: u32, free: bool) {
        assert!(
            x < self.width && y < self.height,
            "({x}, {y}) is off the map"
        );
        let bit = LEAD + x as usize;
        let word = &mut self.words[(y as usize + 1) * self.words_per_row + bit / 64];
        let mask = 1u64 << (bit % 64);
        *word = if free { *word | mask } else { *word & !mask };
    }

    /// The same cells with `x` and `y` exchanged.
    pub fn transposed(&self) -> Self {
        Self::from_fn(self.height, self.width, |x, y| self.is_free(y, x))
    }

    /// Whether `(x, y)` is free; coordinates one step outside the map are blocked.
    #[inline(always)]
    pub fn is_free(&self, x: u32, y: u32) -> bool {
        let row = (y as usize).wrapping_add(1);
        let bit = LEAD.wrapping_add(x as usize);
        if row >= self.height as usize + 2 || bit >= self.words_per_row * 64 {
            return false;
        }
        self.words[row * self.words_per_row + bit / 64] >> (bit % 64) & 1 == 1
    }

    /// Cells `x` and `x + 1` of row `y` in the two lowest bits; `x` and `y` may be one step
    /// outside the map (as wrapped `u32`), which reads the blocked padding.
    #[inline(always)]
    fn two_cells(&self, x: u32, y: u32) -> u64 {
        let row = (y.wrapping_add(1)) as usize;
        let bit = (LEAD as u32).wrapping_add(x) as usize;
        self.window_up(row, bit) & 0b11
    }

    /// 64 cells of padded row `row` from bit `bit` on, the first in the lowest bit.
    #[inline(always)]
    fn window_up(&self, row: usize, bit: usize) -> u64 {
        let i = row * self.words_per_row + bit / 64;
        let pair = &self.words[i..i + 2];
        let wide = u128::from(pair[1]) << 64 | u128::from(pair[0]);
        (wide >> (bit % 64)) as u64
    }

    /// 64 cells of padded row `row` up to bit `bit`, which lands in the highest bit.
    #[inline(always)]
    fn window_down(&self, row: usize, bit: usize) -> u64 {
        self.window_up(row, bit - 63)
    }

    /// Scans from the free cell `(x, y)` towards larger `x`.
    #[inline(always)]
    pub fn scan_up(&self, x: u32, y: u32) -> Stop {
        let row = y as usize + 1;
        let mut bit = LEAD + x as usize;
        loop {
            let above = self.window_up(row - 1, bit);
            let here = self.window_up(row, bit);
            let below = self.window_up(row + 1, bit);
            // A free cell beside the scan right after a blocked one can only be reached
            // through the scanned cell next to it: that cell is a jump point.
            let forced = (!above << 1) & above | (!below << 1) & below;
            let dead = !here;
            let stops = forced | dead;
            if stops != 0 {
                let i = stops.trailing_zeros() as usize;
                let blocked = dead >> i & 1 == 1;
                let at = bit + i - usize::from(blocked) - LEAD;
                return Stop {
                    at: at as u32,
                    jump_point: !blocked,
                };
            }
            bit += 63;
        }
    }

    /// Scans from the free cell `(x, y)` towards smaller `x`.
    #[inline(always)]
    pub fn scan_down(&self, x: u32, y: u32) -> Stop {
        let row = y as usize + 1;
        let mut bit = LEAD + x as usize;
        loop {
            let above = self.window_down(row - 1, bit);
            let here = self.window_down(row, bit);
            let below = self.window_down(row + 1, bit);
            let forced = (!above >> 1) & above | (!below >> 1) & below;
            let dead = !here;
            let stops = forced | dead;
            if stops != 0 {
                let i = stops.leading_zeros() as usize;
                let blocked = dead << i >> 63 == 1;
                let at = bit - i + usize::from(blocked) - LEAD;
                return Stop {
                    at: at as u32,
                    jump_point: !blocked,
                };
            }
            bit -= 63;
        }
    }
}

/// A map for jump point search: the rows, and the columns as rows of a transposed copy.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JumpMap {
    rows: BitGrid,
    columns: BitGrid,
}

impl JumpMap {
    /// The map of the cells of one terrain: moves connect cells of the same terrain only, so
    /// a query runs on the map of its start's terrain.
    pub fn of_terrain(grid: &Grid, terrain: Terrain) -> Self {
        Self::from_fn(grid.width(), grid.height(), |x, y| {
            grid.terrain(Cell::new(x, y)) == terrain
        })
    }

    /// The map whose free cells are those for which `free(x, y)` holds.
    pub fn from_fn(width: u32, height: u32, free: impl Fn(u32, u32) -> bool) -> Self {
        Self::new(BitGrid::from_fn(width, height, free))
    }

    pub fn new(rows: BitGrid) -> Self {
        let columns = rows.transposed();
        Self { rows, columns }
    }

    /// Takes the cells of `rect` from `free(x, y)` (the map changed there since it was made).
    pub fn update(&mut self, rect: Rect, free: impl Fn(u32, u32) -> bool) {
        for cell in rect.cells() {
            let free = free(cell.x, cell.y);
            self.rows.set(cell.x, cell.y, free);
            self.columns.set(cell.y, cell.x, free);
        }
    }

    pub fn width(&self) -> u32 {
        self.rows.width
    }

    pub fn height(&self) -> u32 {
        self.rows.height
    }

    /// Whether `(x, y)` is free; coordinates one step outside the map are blocked.
    #[inline(always)]
    pub fn is_free(&self, x: u32, y: u32) -> bool {
        self.rows.is_free(x, y)
    }

    /// Whether the diagonal move `(DX, DY)` from the free cell `(x, y)` is allowed: both cells
    /// beside it and the cell it enters are free (two reads, not three lookups).
    #[inline(always)]
    pub fn diagonal_open<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> bool {
        let left = if DX > 0 { x } else { x.wrapping_sub(1) };
        let here = self.rows.two_cells(left, y);
        let next = self.rows.two_cells(left, y.wrapping_add_signed(DY));
        let both_next = next & (next >> 1);
        let beside = if DX > 0 { here >> 1 } else { here };
        beside & both_next & 1 == 1
    }

    /// Scans east (`x` grows) from a free cell: the stop's `at` is an `x`.
    #[inline]
    pub fn east(&self, x: u32, y: u32) -> Stop {
        self.rows.scan_up(x, y)
    }

    /// Scans west: the stop's `at` is an `x`.
    #[inline]
    pub fn west(&self, x: u32, y: u32) -> Stop {
        self.rows.scan_down(x, y)
    }

    /// Scans south (`y` grows): the stop's `at` is a `y`.
    #[inline]
    pub fn south(&self, x: u32, y: u32) -> Stop {
        self.columns.scan_up(y, x)
    }

    /// Scans north: the stop's `at` is a `y`.
    #[inline]
    pub fn north(&self, x: u32, y: u32) -> Stop {
        self.columns.scan_down(y, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The scan east, cell by cell, as the rule says it.
    fn east_by_cells(grid: &BitGrid, x: u32, y: u32) -> Stop {
        let free = |x: u32, y: u32| grid.is_free(x, y);
        let mut at = x;
        loop {
            let next = at + 1;
            if !free(next, y) {
                return Stop {
                    at,
                    jump_point: false,
                };
            }
            let forced = |side: u32| free(next, side) && !free(at, side);
            if forced(y.wrapping_sub(1)) || forced(y + 1) {
                return Stop {
                    at: next,
                    jump_point: true,
                };
            }
            at = next;
        }
    }

    fn random_grid(width: u32, height: u32, bits: &[bool]) -> BitGrid {
        BitGrid::from_fn(width, height, |x, y| {
            bits[(y * width + x) as usize % bits.len()]
        })
    }

    proptest! {
        /// Word scans in all four directions stop where a cell-by-cell scan stops.
        #[test]
        fn scans_match_the_cell_rule(
            width in 1u32..200,
            height in 1u32..12,
            bits in prop::collection::vec(prop::bool::weighted(0.8), 1..500),
        ) {
            let grid = random_grid(width, height, &bits);
            let map = JumpMap::new(grid.clone());
            let mirrored = BitGrid::from_fn(width, height, |x, y| grid.is_free(width - 1 - x, y));
            let flipped =
                JumpMap::new(BitGrid::from_fn(width, height, |x, y| grid.is_free(x, height - 1 - y)));
            for y in 0..height {
                for x in 0..width {
                    if !grid.is_free(x, y) {
                        continue;
                    }
                    prop_assert_eq!(map.east(x, y), east_by_cells(&grid, x, y));
                    let west = map.west(x, y);
                    let expected = east_by_cells(&mirrored, width - 1 - x, y);
                    prop_assert_eq!(west, Stop { at: width - 1 - expected.at, ..expected });
                    prop_assert_eq!(map.south(x, y), east_by_cells(&map.columns, y, x));
                    for (dx, dy, open) in [
                        (1, 1, map.diagonal_open::<1, 1>(x, y)),
                        (1, -1, map.diagonal_open::<1, -1>(x, y)),
                        (-1, 1, map.diagonal_open::<-1, 1>(x, y)),
                        (-1, -1, map.diagonal_open::<-1, -1>(x, y)),
                    ] {
                        let free = |dx: i32, dy: i32| {
                            grid.is_free(x.wrapping_add_signed(dx), y.wrapping_add_signed(dy))
                        };
                        prop_assert_eq!(open, free(dx, 0) && free(0, dy) && free(dx, dy));
                    }
                    let expected = flipped.south(x, height - 1 - y);
                    prop_assert_eq!(map.north(x, y), Stop { at: height - 1 - expected.at, ..expected });
                }
            }
        }
    }

    #[test]
    fn outside_cells_are_blocked() {
        let grid = BitGrid::from_fn(3, 2, |_, _| true);
        assert!(grid.is_free(0, 0) && grid.is_free(2, 1));
        assert!(!grid.is_free(3, 0) && !grid.is_free(0, 2));
        assert!(!grid.is_free(u32::MAX, 0) && !grid.is_free(0, u32::MAX));
        assert_eq!(
            grid.scan_up(0, 0),
            Stop {
                at: 2,
                jump_point: false
            }
        );
        assert_eq!(
            grid.scan_down(2, 1),
            Stop {
                at: 0,
                jump_point: false
            }
        );
    }
}
