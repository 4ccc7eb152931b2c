//! The cells one expansion's scans cover, as straight stretches with their cost from the
//! expanded jump point: what a bidirectional pair needs to find a meeting between jump
//! points. A cell is covered
//! when a scan of the expansion passes it, on the diagonal-first line from the jump point,
//! so its cost from there is the octile distance. The scans are the search's own
//! ([`super::scan`]): the same headings, straight scans that end at the first jump point or
//! before a wall, and diagonal rays that scan along both components at every step. The
//! target plays no part: a cell past it is covered as well, at a cost that is still a real
//! path's.

use super::Jumps;
use super::scan::headings;
use crate::grid::Cell;
use std::f64::consts::SQRT_2;

/// A straight stretch of cells one expansion covered: `from` and the `length` cells after it
/// along `(dx, dy)` (one of them 0), `from` at `cost` from the expanded jump point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    pub from: Cell,
    pub dx: i32,
    pub dy: i32,
    pub length: u32,
    pub cost: f64,
}

impl Stretch {
    /// The cell `step` cells along the stretch (0 is `from`).
    pub fn cell(&self, step: u32) -> Cell {
        Cell::new(
            self.from.x.wrapping_add_signed(self.dx * step as i32),
            self.from.y.wrapping_add_signed(self.dy * step as i32),
        )
    }
}

/// Calls `visit` with the stretches the expansion of the jump point at `here` covers, reached
/// from `came` (`None` for the root): one from `here` along each straight heading, and along
/// each diagonal ray, from every cell of the ray, one along each of its components. Every
/// covered cell lies in one at least (`here` too: a jump point always has a straight heading),
/// on the diagonal-first line from `here`, so its cost is the octile distance.
pub fn sweep<J: Jumps>(map: &J, here: Cell, came: Option<Cell>, mut visit: impl FnMut(Stretch)) {
    headings(map, here, came, |heading| match (heading.dx, heading.dy) {
        (1, 0) => straight::<_, 1, 0>(map, here, 0.0, &mut visit),
        (-1, 0) => straight::<_, -1, 0>(map, here, 0.0, &mut visit),
        (0, 1) => straight::<_, 0, 1>(map, here, 0.0, &mut visit),
        (0, -1) => straight::<_, 0, -1>(map, here, 0.0, &mut visit),
        (1, 1) => diagonal::<_, 1, 1>(map, here, &mut visit),
        (1, -1) => diagonal::<_, 1, -1>(map, here, &mut visit),
        (-1, 1) => diagonal::<_, -1, 1>(map, here, &mut visit),
        _ => diagonal::<_, -1, -1>(map, here, &mut visit),
    });
}

/// The straight scan along `(DX, DY)` from `from` (cost `cost` there): up to the jump point it
/// ends at or the last free cell.
#[inline(always)]
fn straight<J: Jumps, const DX: i32, const DY: i32>(
    map: &J,
    from: Cell,
    cost: f64,
    visit: &mut impl FnMut(Stretch),
) {
    let stop = map.straight::<DX, DY>(from.x, from.y);
    let along = if DY == 0 { from.x } else { from.y };
    visit(Stretch {
        from,
        dx: DX,
        dy: DY,
        length: stop.at.abs_diff(along),
        cost,
    });
}

/// The diagonal ray from `from` along `(DX, DY)` while the diagonal move is allowed, with the
/// two straight scans from each of its cells.
fn diagonal<J: Jumps, const DX: i32, const DY: i32>(
    map: &J,
    from: Cell,
    visit: &mut impl FnMut(Stretch),
) {
    let mut at = from;
    let mut cost = 0.0;
    loop {
        let (x, y) = (at.x.wrapping_add_signed(DX), at.y.wrapping_add_signed(DY));
        // No corner cutting: both cells beside the move must be free.
        if !(map.is_free(x, y) && map.is_free(x, at.y) && map.is_free(at.x, y)) {
            return;
        }
        at = Cell::new(x, y);
        cost += SQRT_2;
        straight::<_, DX, 0>(map, at, cost, visit);
        straight::<_, 0, DY>(map, at, cost, visit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitgrid::JumpMap;
    use crate::jump_table::JumpTable;
    use proptest::prelude::*;

    fn covered<J: Jumps>(map: &J, here: Cell, came: Option<Cell>) -> Vec<(Cell, u64)> {
        let mut cells = Vec::new();
        sweep(map, here, came, |stretch| {
            for step in 0..=stretch.length {
                let cost = stretch.cost + f64::from(step);
                cells.push((stretch.cell(step), (cost * 1e6).round() as u64));
            }
        });
        cells.sort_by_key(|&(c, cost)| (c.y, c.x, cost));
        cells.dedup();
        cells
    }

    /// The octile distance, the cost of a diagonal-first line.
    fn octile(a: Cell, b: Cell) -> f64 {
        let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
        f64::from(dx.min(dy)) * SQRT_2 + f64::from(dx.abs_diff(dy))
    }

    #[test]
    fn the_root_covers_an_open_room() {
        let map = JumpMap::from_fn(7, 5, |_, _| true);
        let cells = covered(&map, Cell::new(3, 2), None);
        for y in 0..5 {
            for x in 0..7 {
                let cell = Cell::new(x, y);
                assert!(cells.iter().any(|&(c, _)| c == cell), "{cell:?} missing");
            }
        }
    }

    proptest! {
        /// Both sources cover the same cells; every cell is free, at the octile distance.
        #[test]
        fn scans_and_tables_cover_the_same_cells(
            width in 1u32..40,
            height in 1u32..30,
            bits in prop::collection::vec(prop::bool::weighted(0.7), 1..400),
            at in 0usize..10_000,
            from in prop::option::of((0usize..4, 1u32..6)),
        ) {
            let map = JumpMap::from_fn(width, height, |x, y| {
                bits[(y * width + x) as usize % bits.len()]
            });
            let table = JumpTable::new(&map);
            let free: Vec<Cell> = (0..height)
                .flat_map(|y| (0..width).map(move |x| Cell::new(x, y)))
                .filter(|c| map.is_free(c.x, c.y))
                .collect();
            prop_assume!(!free.is_empty());
            let here = free[at % free.len()];
            // A straight arrival from a free cell some steps behind, if the map has one.
            let came = from.and_then(|(d, steps)| {
                let (dx, dy) = [(1, 0), (-1, 0), (0, 1), (0, -1)][d];
                let x = here.x.checked_add_signed(-dx * steps as i32)?;
                let y = here.y.checked_add_signed(-dy * steps as i32)?;
                (x < width && y < height).then(|| Cell::new(x, y))
            });
            let cells = covered(&map, here, came);
            prop_assert_eq!(&cells, &covered(&table, here, came));
            prop_assert!(cells.iter().any(|&(c, _)| c == here));
            for &(cell, cost) in &cells {
                prop_assert!(map.is_free(cell.x, cell.y));
                prop_assert_eq!(cost, (octile(here, cell) * 1e6).round() as u64);
            }
        }
    }
}
