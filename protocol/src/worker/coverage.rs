//! The cells the backward side's scans covered, kept the way the scans went: as straight
//! stretches, listed by row and by column, with one bit a cell to tell at once whether any
//! stretch passes a cell ([`Bits`], by rows for the horizontal stretches and by columns for
//! the vertical ones, so that a stretch sets and tests its bits a word at a time). A jump point's expansion covers whole rooms, and
//! keeping each cell's cost instead made the backward side 15 times slower per expansion
//! than the forward one (`bench --jump-pairs meet` on 8room_000).

use search::grid::{Cell, NodeId};
use search::jps::Stretch;

/// One bit a map cell, row-major, cleared for the next query by the words it set.
#[derive(Debug, Default)]
pub struct Bits {
    width: usize,
    words: Vec<u64>,
    touched: Vec<usize>,
}

impl Bits {
    /// Forgets the previous query, on a map `width` cells wide with `cells` cells.
    pub fn begin(&mut self, width: u32, cells: usize) {
        let words = cells.div_ceil(64);
        if self.words.len() != words || self.width != width as usize {
            self.words = vec![0; words];
            self.width = width as usize;
        } else {
            for &word in &self.touched {
                self.words[word] = 0;
            }
        }
        self.touched.clear();
    }

    fn index(&self, cell: Cell) -> usize {
        cell.y as usize * self.width + cell.x as usize
    }

    #[inline]
    fn or_word(&mut self, word: usize, bits: u64) {
        let old = self.words[word];
        if old == 0 {
            self.touched.push(word);
        }
        self.words[word] = old | bits;
    }

    pub fn set(&mut self, cell: Cell) {
        let i = self.index(cell);
        self.or_word(i / 64, 1 << (i % 64));
    }

    pub fn get(&self, cell: Cell) -> bool {
        let i = self.index(cell);
        self.words[i / 64] >> (i % 64) & 1 == 1
    }

    /// Sets the cells `first..=last` of `row`.
    pub fn set_run(&mut self, row: u32, first: u32, last: u32) {
        let base = row as usize * self.width;
        let (a, b) = (base + first as usize, base + last as usize);
        for word in a / 64..=b / 64 {
            self.or_word(word, run_mask(word, a, b));
        }
    }

    /// Calls `hit` with every set column of `first..=last` in `row`.
    pub fn each_in_run(&self, row: u32, first: u32, last: u32, mut hit: impl FnMut(u32)) {
        let base = row as usize * self.width;
        let (a, b) = (base + first as usize, base + last as usize);
        for word in a / 64..=b / 64 {
            let mut bits = self.words[word] & run_mask(word, a, b);
            while bits != 0 {
                let i = word * 64 + bits.trailing_zeros() as usize;
                hit((i - base) as u32);
                bits &= bits - 1;
            }
        }
    }
}

/// The bits of `word` that lie in the run of bit indices `a..=b`.
fn run_mask(word: usize, a: usize, b: usize) -> u64 {
    let low = if word == a / 64 { !0 << (a % 64) } else { !0 };
    let high = if word == b / 64 {
        !0 >> (63 - b % 64)
    } else {
        !0
    };
    low & high
}

/// A stretch as kept: the cells `first..=last` along its row or column (its scan started at
/// `first`, at cost `g`), from the expanded jump point `anchor`.
#[derive(Debug, Clone, Copy)]
struct Kept {
    first: u32,
    last: u32,
    g: f64,
    anchor: NodeId,
}

impl Kept {
    /// The cost at `at` along the stretch, if it passes there.
    fn cost_at(&self, at: u32) -> Option<f64> {
        let (low, high) = (self.first.min(self.last), self.first.max(self.last));
        (low..=high)
            .contains(&at)
            .then(|| self.g + f64::from(at.abs_diff(self.first)))
    }
}

/// Bits of the cells of a map, by rows and by columns: a run along either is set or read a
/// word at a time.
#[derive(Debug, Default)]
pub struct CrossBits {
    rows: Bits,
    columns: Bits,
}

impl CrossBits {
    /// Forgets the previous query, on a `width` x `height` map.
    pub fn begin(&mut self, width: u32, height: u32) {
        let cells = width as usize * height as usize;
        self.rows.begin(width, cells);
        self.columns.begin(height, cells);
    }

    /// Sets `cell` in both.
    pub fn set(&mut self, cell: Cell) {
        self.rows.set(cell);
        self.columns.set(transposed(cell));
    }

    /// Sets the cells `first..=last` of `row` (in the rows' bits only: see [`Self::get`]).
    fn set_row_run(&mut self, row: u32, first: u32, last: u32) {
        self.rows.set_run(row, first, last);
    }

    /// Sets the cells `first..=last` of `column` (in the columns' bits only).
    fn set_column_run(&mut self, column: u32, first: u32, last: u32) {
        self.columns.set_run(column, first, last);
    }

    /// Whether `cell` is set in either.
    pub fn get(&self, cell: Cell) -> bool {
        self.rows.get(cell) || self.columns.get(transposed(cell))
    }

    /// Calls `hit` with every column of `first..=last` in `row` set by [`Self::set`].
    pub fn each_in_row(&self, row: u32, first: u32, last: u32, hit: impl FnMut(u32)) {
        self.rows.each_in_run(row, first, last, hit);
    }

    /// Calls `hit` with every row of `first..=last` in `column` set by [`Self::set`].
    pub fn each_in_column(&self, column: u32, first: u32, last: u32, hit: impl FnMut(u32)) {
        self.columns.each_in_run(column, first, last, hit);
    }
}

/// A cell of the map as a cell of its transpose.
fn transposed(cell: Cell) -> Cell {
    Cell::new(cell.y, cell.x)
}

/// The backward side's covered cells.
#[derive(Debug, Default)]
pub struct Coverage {
    bits: CrossBits,
    /// Horizontal stretches by row, vertical ones by column (a stretch of one cell is a row's).
    rows: Vec<Vec<Kept>>,
    columns: Vec<Vec<Kept>>,
    touched_rows: Vec<u32>,
    touched_columns: Vec<u32>,
}

impl Coverage {
    /// Forgets the previous query, on a `width` x `height` map.
    pub fn begin(&mut self, width: u32, height: u32) {
        self.bits.begin(width, height);
        if self.rows.len() != height as usize || self.columns.len() != width as usize {
            self.rows = vec![Vec::new(); height as usize];
            self.columns = vec![Vec::new(); width as usize];
        } else {
            for &row in &self.touched_rows {
                self.rows[row as usize].clear();
            }
            for &column in &self.touched_columns {
                self.columns[column as usize].clear();
            }
        }
        self.touched_rows.clear();
        self.touched_columns.clear();
    }

    /// Keeps `stretch` of the expansion of `anchor`, whose cost is `g`.
    pub fn add(&mut self, stretch: Stretch, g: f64, anchor: NodeId) {
        let (from, end) = (stretch.from, stretch.cell(stretch.length));
        let horizontal = stretch.dy == 0;
        // Along the stretch's axis, and the row or column it lies in.
        let (first, last, line) = match horizontal {
            true => (from.x, end.x, from.y),
            false => (from.y, end.y, from.x),
        };
        let kept = Kept {
            first,
            last,
            g: g + stretch.cost,
            anchor,
        };
        let (low, high) = (first.min(last), first.max(last));
        if horizontal {
            push(&mut self.rows, &mut self.touched_rows, line, kept);
            self.bits.set_row_run(line, low, high);
        } else {
            push(&mut self.columns, &mut self.touched_columns, line, kept);
            self.bits.set_column_run(line, low, high);
        }
    }

    /// Whether a stretch passes `cell`: the bit test alone.
    pub fn covers(&self, cell: Cell) -> bool {
        self.bits.get(cell)
    }

    /// The cheapest cost at which a stretch passes `cell`, and its jump point.
    pub fn get(&self, cell: Cell) -> Option<(f64, NodeId)> {
        if !self.covers(cell) {
            return None;
        }
        let along_row = self.rows[cell.y as usize].iter().map(|k| (k, cell.x));
        let along_column = self.columns[cell.x as usize].iter().map(|k| (k, cell.y));
        (along_row.chain(along_column))
            .filter_map(|(kept, at)| kept.cost_at(at).map(|g| (g, kept.anchor)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}

fn push(lists: &mut [Vec<Kept>], touched: &mut Vec<u32>, at: u32, kept: Kept) {
    let list = &mut lists[at as usize];
    if list.is_empty() {
        touched.push(at);
    }
    list.push(kept);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_set_and_find_their_bits_across_words() {
        let mut bits = Bits::default();
        bits.begin(100, 100 * 3);
        bits.set_run(1, 60, 70);
        bits.set(Cell::new(99, 2));
        let mut hits = Vec::new();
        bits.each_in_run(1, 0, 99, |x| hits.push(x));
        assert_eq!(hits, (60..=70).collect::<Vec<_>>());
        assert!(bits.get(Cell::new(99, 2)) && !bits.get(Cell::new(98, 2)));
        bits.begin(100, 100 * 3);
        assert!(!bits.get(Cell::new(65, 1)) && !bits.get(Cell::new(99, 2)));
    }

    #[test]
    fn cross_bits_find_runs_along_rows_and_columns() {
        let mut bits = CrossBits::default();
        bits.begin(70, 90);
        bits.set(Cell::new(3, 80));
        bits.set_column_run(5, 60, 89);
        assert!(bits.get(Cell::new(5, 70)) && bits.get(Cell::new(3, 80)));
        assert!(!bits.get(Cell::new(5, 59)) && !bits.get(Cell::new(4, 80)));
        let mut rows = Vec::new();
        bits.each_in_column(3, 0, 89, |y| rows.push(y));
        assert_eq!(rows, [80]);
    }

    #[test]
    fn the_cheapest_stretch_through_a_cell_is_found() {
        let mut coverage = Coverage::default();
        coverage.begin(10, 10);
        let stretch = |from, dx, dy, length, cost| Stretch {
            from,
            dx,
            dy,
            length,
            cost,
        };
        coverage.add(stretch(Cell::new(8, 4), -1, 0, 6, 1.0), 10.0, 7);
        coverage.add(stretch(Cell::new(5, 0), 0, 1, 9, 0.0), 12.0, 9);
        // (5, 4): 3 cells along the row from 11.0, or 4 down the column from 12.0.
        assert_eq!(coverage.get(Cell::new(5, 4)), Some((14.0, 7)));
        assert_eq!(coverage.get(Cell::new(5, 1)), Some((13.0, 9)));
        assert_eq!(coverage.get(Cell::new(1, 4)), None);
        coverage.begin(10, 10);
        assert_eq!(coverage.get(Cell::new(5, 4)), None);
    }
}
