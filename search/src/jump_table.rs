//! Jump distances computed once per map (the "+" of Harabor and Grastien's JPS+, ICAPS 2014):
//! for every free cell and each of the eight directions, how far the scan of jump point search
//! goes from it and whether it ends at a jump point. A straight jump is then one load instead
//! of a scan, and a diagonal ray skips every cell whose two straight scans find nothing.
//!
//! The labels are those of the scans of [`crate::bitgrid`] on the same cells: the searches
//! expand the same jump points with the same costs. Building them costs a few passes over the
//! map (tens of milliseconds for a million cells) and 16 bytes a cell, so they pay off for a
//! planner that answers many queries on one map.

use crate::bitgrid::{JumpMap, Stop};
use crate::jps::{Jumps, Leg};
use crate::rect::Rect;

/// The high bit of a label: the scan ends at a jump point (a diagonal ray: at a cell whose
/// straight scans along its components find one). The other 15 bits count the steps, which
/// fit: a map side is at most [`crate::grid::MAX_SIDE`] cells.
const LOOK: u16 = 1 << 15;

/// The jump distances of one jump point map, with its cells. Both are laid out over the map
/// with a blocked border, so that a cell's neighbours are fixed offsets away.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JumpTable {
    width: u32,
    height: u32,
    /// Cells a padded row.
    stride: usize,
    /// 1 for a free cell.
    free: Vec<u8>,
    /// Eight labels a cell (the order of [`direction`]): the labels a diagonal ray reads at
    /// a cell share a cache line.
    labels: Vec<[u16; 8]>,
}

/// Where the labels of direction `(dx, dy)` sit in a cell's eight.
const fn direction(dx: i32, dy: i32) -> usize {
    match (dx, dy) {
        (1, 0) => 0,
        (-1, 0) => 1,
        (0, 1) => 2,
        (0, -1) => 3,
        (1, 1) => 4,
        (1, -1) => 5,
        (-1, 1) => 6,
        _ => 7,
    }
}

impl JumpTable {
    /// The labels of `map`'s cells.
    pub fn new(map: &JumpMap) -> Self {
        let (width, height) = (map.width(), map.height());
        let stride = width as usize + 2;
        let cells = stride * (height as usize + 2);
        let mut free = vec![0u8; cells];
        for y in 0..height {
            let row = (y as usize + 1) * stride + 1;
            for x in 0..width {
                free[row + x as usize] = u8::from(map.is_free(x, y));
            }
        }
        let mut table = Self {
            width,
            height,
            stride,
            free,
            labels: vec![[0; 8]; cells],
        };
        table.fill::<1, 0>(Self::straight_label::<1, 0>);
        table.fill::<-1, 0>(Self::straight_label::<-1, 0>);
        table.fill::<0, 1>(Self::straight_label::<0, 1>);
        table.fill::<0, -1>(Self::straight_label::<0, -1>);
        table.fill::<1, 1>(Self::diagonal_label::<1, 1>);
        table.fill::<1, -1>(Self::diagonal_label::<1, -1>);
        table.fill::<-1, 1>(Self::diagonal_label::<-1, 1>);
        table.fill::<-1, -1>(Self::diagonal_label::<-1, -1>);
        table
    }

    /// The padded index of the map cell `(x, y)`; one step outside the map lands on the
    /// border (a coordinate of -1 wraps to `u32::MAX`, and + 1 to 0).
    #[inline(always)]
    fn index(&self, x: u32, y: u32) -> usize {
        y.wrapping_add(1) as usize * self.stride + x.wrapping_add(1) as usize
    }

    /// The offset of the neighbour one step along `(dx, dy)`.
    #[inline(always)]
    fn offset(&self, dx: i32, dy: i32) -> isize {
        dy as isize * self.stride as isize + dx as isize
    }

    #[inline(always)]
    fn label<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> u16 {
        self.labels[self.index(x, y)][direction(DX, DY)]
    }

    /// Takes the cells of `map` (the map the table was made from, changed since in `rect`)
    /// and rebuilds the labels the change reaches: those of the cells beside it, and from each
    /// of these back along the direction (a scan that reaches it starts there) while labels
    /// change; for a diagonal also from each cell whose straight scans now end at a jump
    /// point where they did not, or the other way round.
    pub fn update(&mut self, map: &JumpMap, rect: Rect) {
        for cell in rect.cells() {
            let i = self.index(cell.x, cell.y);
            self.free[i] = u8::from(map.is_free(cell.x, cell.y));
        }
        let around = rect.grown(1, self.width, self.height);
        let local: Vec<usize> = around.cells().map(|c| self.index(c.x, c.y)).collect();
        let [mut east, mut west, mut south, mut north] = Default::default();
        self.follow::<1, 0>(&local, &[], Self::straight_label::<1, 0>, Some(&mut east));
        self.follow::<-1, 0>(&local, &[], Self::straight_label::<-1, 0>, Some(&mut west));
        self.follow::<0, 1>(&local, &[], Self::straight_label::<0, 1>, Some(&mut south));
        self.follow::<0, -1>(&local, &[], Self::straight_label::<0, -1>, Some(&mut north));
        self.follow_diagonal::<1, 1>(&local, [&east, &south]);
        self.follow_diagonal::<1, -1>(&local, [&east, &north]);
        self.follow_diagonal::<-1, 1>(&local, [&west, &south]);
        self.follow_diagonal::<-1, -1>(&local, [&west, &north]);
    }

    /// Visits every cell of the map after the cell one step along `(DX, DY)` from it, so that
    /// a label can be built from its neighbour's, and sets the label `label` gives.
    fn fill<const DX: i32, const DY: i32>(&mut self, label: impl Fn(&Self, usize) -> u16) {
        let (width, height) = (self.width, self.height);
        for row in 0..height {
            let y = if DY > 0 { height - 1 - row } else { row };
            for column in 0..width {
                let x = if DX > 0 { width - 1 - column } else { column };
                let i = self.index(x, y);
                self.labels[i][direction(DX, DY)] = label(self, i);
            }
        }
    }

    #[inline(always)]
    fn free_at(&self, i: usize, offset: isize) -> bool {
        self.free[i.wrapping_add_signed(offset)] != 0
    }

    /// The straight label of the cell at `i`, by the rule of [`crate::bitgrid`]'s scans a
    /// cell at a time: the scan stops before a blocked cell, or at a cell beside which a free
    /// cell follows a blocked one (0 for a blocked cell).
    #[inline(always)]
    fn straight_label<const DX: i32, const DY: i32>(&self, i: usize) -> u16 {
        let ahead = self.offset(DX, DY);
        let sides = if DY == 0 {
            [self.offset(0, -1), self.offset(0, 1)]
        } else {
            [self.offset(-1, 0), self.offset(1, 0)]
        };
        if self.free[i] == 0 || !self.free_at(i, ahead) {
            return 0;
        }
        let forced = sides
            .iter()
            .any(|&side| self.free_at(i, ahead + side) && !self.free_at(i, side));
        if forced {
            LOOK | 1
        } else {
            self.labels[i.wrapping_add_signed(ahead)][direction(DX, DY)] + 1
        }
    }

    /// The diagonal label of the cell at `i`: the ray goes while the diagonal move is allowed
    /// and ends at the first cell whose straight scans along `DX` or `DY` end at a jump point.
    #[inline(always)]
    fn diagonal_label<const DX: i32, const DY: i32>(&self, i: usize) -> u16 {
        let (along_x, along_y, ahead) =
            (self.offset(DX, 0), self.offset(0, DY), self.offset(DX, DY));
        let open = self.free[i] != 0
            && self.free_at(i, along_x)
            && self.free_at(i, along_y)
            && self.free_at(i, ahead);
        if !open {
            return 0;
        }
        let next = &self.labels[i.wrapping_add_signed(ahead)];
        if (next[direction(DX, 0)] | next[direction(0, DY)]) & LOOK != 0 {
            LOOK | 1
        } else {
            next[direction(DX, DY)] + 1
        }
    }

    /// Rebuilds the `(DX, DY)` labels that depend on the cells at `local` (in index order)
    /// and at `more`: each seed's, and from it back against the direction while labels
    /// change. A label depends on its cell's neighbourhood and on the next cell's label only,
    /// so a walk that meets a label that comes out as it was leaves the rest right, in any
    /// order of seeds; taking `local` the far end first saves walks. `turned`, when given,
    /// gets the cells whose label now ends at a jump point where it did not, or the other way
    /// round.
    fn follow<const DX: i32, const DY: i32>(
        &mut self,
        local: &[usize],
        more: &[usize],
        label: impl Fn(&Self, usize) -> u16,
        mut turned: Option<&mut Vec<usize>>,
    ) {
        let ahead = self.offset(DX, DY);
        // The neighbour a label is built from has the larger index when `ahead` is positive.
        let ordered: &mut dyn Iterator<Item = &usize> = match ahead > 0 {
            true => &mut local.iter().rev(),
            false => &mut local.iter(),
        };
        let last = self.free.len();
        for &seed in ordered.chain(more) {
            let mut i = seed;
            while i < last {
                let value = label(self, i);
                let slot = &mut self.labels[i][direction(DX, DY)];
                let old = std::mem::replace(slot, value);
                if (old ^ value) & LOOK != 0
                    && let Some(turned) = turned.as_deref_mut()
                {
                    turned.push(i);
                }
                if old == value {
                    break;
                }
                i = i.wrapping_add_signed(-ahead);
            }
        }
    }

    /// [`Self::follow`] for a diagonal, from the cells at `local` and from the cells whose
    /// ray reaches a cell in `turned` (whose straight scans along the ray's components now
    /// end differently) next.
    fn follow_diagonal<const DX: i32, const DY: i32>(
        &mut self,
        local: &[usize],
        turned: [&[usize]; 2],
    ) {
        let ahead = self.offset(DX, DY);
        let behind: Vec<usize> = (turned.iter().flat_map(|cells| cells.iter()))
            .map(|&i| i.wrapping_add_signed(-ahead))
            .collect();
        self.follow::<DX, DY>(local, &behind, Self::diagonal_label::<DX, DY>, None);
    }
}

impl Jumps for JumpTable {
    const EVERY_CELL: bool = false;

    fn width(&self) -> u32 {
        self.width
    }

    fn height(&self) -> u32 {
        self.height
    }

    #[inline(always)]
    fn is_free(&self, x: u32, y: u32) -> bool {
        self.free
            .get(self.index(x, y))
            .is_some_and(|&cell| cell != 0)
    }

    #[inline(always)]
    fn straight<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> Stop {
        let label = self.label::<DX, DY>(x, y);
        let steps = u32::from(label & !LOOK);
        let along = if DY == 0 { x } else { y };
        Stop {
            at: if DX + DY > 0 {
                along + steps
            } else {
                along - steps
            },
            jump_point: label & LOOK != 0,
        }
    }

    #[inline(always)]
    fn diagonal<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> Leg {
        let label = self.label::<DX, DY>(x, y);
        Leg {
            steps: u32::from(label & !LOOK),
            look: label & LOOK != 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Every label is what the word scans and the diagonal moves of the bit grid give.
        #[test]
        fn labels_match_the_scans(
            width in 1u32..90,
            height in 1u32..40,
            bits in prop::collection::vec(prop::bool::weighted(0.75), 1..500),
        ) {
            let map = JumpMap::from_fn(width, height, |x, y| {
                bits[(y * width + x) as usize % bits.len()]
            });
            let table = JumpTable::new(&map);
            for y in 0..height {
                for x in 0..width {
                    if !map.is_free(x, y) {
                        continue;
                    }
                    prop_assert_eq!(Jumps::straight::<1, 0>(&table, x, y), map.east(x, y));
                    prop_assert_eq!(Jumps::straight::<-1, 0>(&table, x, y), map.west(x, y));
                    prop_assert_eq!(Jumps::straight::<0, 1>(&table, x, y), map.south(x, y));
                    prop_assert_eq!(Jumps::straight::<0, -1>(&table, x, y), map.north(x, y));
                    prop_assert_eq!(table.diagonal::<1, 1>(x, y), ray::<1, 1>(&map, x, y));
                    prop_assert_eq!(table.diagonal::<1, -1>(x, y), ray::<1, -1>(&map, x, y));
                    prop_assert_eq!(table.diagonal::<-1, 1>(x, y), ray::<-1, 1>(&map, x, y));
                    prop_assert_eq!(table.diagonal::<-1, -1>(x, y), ray::<-1, -1>(&map, x, y));
                }
            }
        }
    }

    proptest! {
        /// A table updated after changes of rectangles is the table made on the changed map.
        #[test]
        fn an_updated_table_is_a_new_one(
            width in 1u32..70,
            height in 1u32..50,
            density in 0.0f64..0.5,
            seed in any::<u64>(),
            patches in prop::collection::vec((any::<u32>(), any::<u32>(), 1u32..12, 1u32..12, 0.0f64..1.0), 1..6),
        ) {
            use rand::SeedableRng;
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            let mut free: Vec<bool> = (0..width * height).map(|_| !rng.random_bool(density)).collect();
            let map_of = |free: &[bool]| JumpMap::from_fn(width, height, |x, y| free[(y * width + x) as usize]);
            let mut map = map_of(&free);
            let mut table = JumpTable::new(&map);
            for (x, y, w, h, blocked) in patches {
                let (x, y) = (x % width, y % height);
                let rect = Rect::new(x, y, w.min(width - x), h.min(height - y));
                for cell in rect.cells() {
                    free[(cell.y * width + cell.x) as usize] = !rng.random_bool(blocked);
                }
                map.update(rect, |x, y| free[(y * width + x) as usize]);
                prop_assert_eq!(&map, &map_of(&free));
                table.update(&map, rect);
                prop_assert_eq!(&table, &JumpTable::new(&map));
            }
        }
    }

    /// A diagonal ray a step at a time, with the bit grid's scans.
    fn ray<const DX: i32, const DY: i32>(map: &JumpMap, x: u32, y: u32) -> Leg {
        let (mut x, mut y, mut steps) = (x, y, 0);
        loop {
            if !map.diagonal_open::<DX, DY>(x, y) {
                return Leg { steps, look: false };
            }
            (x, y) = (x.wrapping_add_signed(DX), y.wrapping_add_signed(DY));
            steps += 1;
            let horizontal = if DX > 0 {
                map.east(x, y)
            } else {
                map.west(x, y)
            };
            let vertical = if DY > 0 {
                map.south(x, y)
            } else {
                map.north(x, y)
            };
            if horizontal.jump_point || vertical.jump_point {
                return Leg { steps, look: true };
            }
        }
    }

    #[test]
    fn a_long_open_row_fits_its_label() {
        let map = JumpMap::from_fn(3000, 1, |_, _| true);
        let table = JumpTable::new(&map);
        assert_eq!(
            Jumps::straight::<1, 0>(&table, 0, 0),
            Stop {
                at: 2999,
                jump_point: false
            }
        );
    }
}
