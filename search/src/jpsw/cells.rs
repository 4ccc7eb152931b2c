//! The cells a weighted jump point search reads: each cell's label (0 where the search may not
//! go, else 1 + its cost class), and whether its 3 x 3 neighbourhood holds one label (a
//! *uniform* cell, which jumps cross), as bits 64 cells a word along rows and along columns.
//!
//! Around a uniform cell every move costs its length times the one factor, as on a uniform
//! grid, so the search may jump there; everywhere else it looks at the neighbourhood. The
//! bits make a straight jump a few word operations, whatever its length; they are kept per
//! row and per column so that a change of a few cells rebuilds only the words around them.

use crate::costs::{Factors, MAX_COST};
use crate::grid::{Cell, NodeId, padded_node};
use crate::moves::DELTAS;
use crate::rect::Rect;
use std::f64::consts::SQRT_2;

/// Changes a set of cells remembers, for searches that cached what they found on its cells
/// before them.
const CHANGES_KEPT: usize = 64;

/// Labels, uniformity and factors of one map for one terrain. Two are equal when they hold the
/// same cells, whatever their history.
#[derive(Debug, Clone)]
pub struct CostCells {
    width: u32,
    height: u32,
    stride: u32,
    /// Per padded node: 0 blocked (or of another terrain), else 1 + the cost class.
    labels: Vec<u8>,
    /// The factor of each label (label 0's is never read).
    factors: Vec<f64>,
    /// A bit per padded node, row by row: 1 where the node is uniform.
    rows: Vec<u64>,
    row_words: usize,
    /// The same bits column by column.
    columns: Vec<u64>,
    column_words: usize,
    offsets: [i64; 8],
    /// The factors' fingerprint: neighbourhoods cached for one table are not another's.
    table: u64,
    /// Which cells these are: each new map has its own, so that what a search caches per cell
    /// is never read on other cells.
    id: u64,
    /// How many times the cells changed since they were made ([`Self::update`]).
    revision: u64,
    /// The rectangles of the last changes, the latest last: change `revision - k` is
    /// `changes[len - k]`.
    changes: std::collections::VecDeque<Rect>,
}

impl PartialEq for CostCells {
    fn eq(&self, other: &Self) -> bool {
        (self.width, self.height) == (other.width, other.height)
            && self.labels == other.labels
            && self.factors == other.factors
            && self.rows == other.rows
            && self.columns == other.columns
    }
}

/// The next [`CostCells::id`].
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl CostCells {
    /// The `width` x `height` map whose free cells are where `free(x, y)` holds, each of cost
    /// class `class(x, y)` (0 to 252) weighing `factors[class]`.
    pub fn new(
        width: u32,
        height: u32,
        free: impl Fn(u32, u32) -> bool,
        class: impl Fn(u32, u32) -> u8,
        factors: &Factors,
    ) -> Self {
        let stride = width + 2;
        let mut labels = vec![0u8; stride as usize * (height as usize + 2)];
        for y in 0..height {
            for x in 0..width {
                if free(x, y) {
                    let node = padded_node(stride, Cell::new(x, y));
                    labels[node as usize] = class(x, y).min(MAX_COST) + 1;
                }
            }
        }
        let mut by_label = vec![f64::INFINITY];
        by_label.extend_from_slice(factors);
        let table = factors
            .iter()
            .fold(0xcbf2_9ce4_8422_2325u64, |hash, factor| {
                (hash ^ factor.to_bits()).wrapping_mul(0x0100_0000_01b3)
            });
        let (padded_width, padded_height) = (stride as usize, height as usize + 2);
        let mut cells = Self {
            width,
            height,
            stride,
            labels,
            factors: by_label,
            row_words: padded_width.div_ceil(64),
            rows: vec![0; padded_width.div_ceil(64) * padded_height],
            column_words: padded_height.div_ceil(64),
            columns: vec![0; padded_height.div_ceil(64) * padded_width],
            offsets: DELTAS.map(|(dx, dy)| i64::from(dy) * i64::from(stride) + i64::from(dx)),
            table,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            revision: 0,
            changes: Default::default(),
        };
        cells.mark_uniform(1..=width, 1..=height);
        cells
    }

    /// Takes the cells of `rect` from `free` and `class` (as [`Self::new`] reads them: the map
    /// changed there) and marks again the cells whose neighbourhoods hold them.
    pub fn update(
        &mut self,
        rect: Rect,
        free: impl Fn(u32, u32) -> bool,
        class: impl Fn(u32, u32) -> u8,
    ) {
        for cell in rect.cells() {
            let node = padded_node(self.stride, cell);
            self.labels[node as usize] = match free(cell.x, cell.y) {
                true => class(cell.x, cell.y).min(MAX_COST) + 1,
                false => 0,
            };
        }
        let around = rect.grown(1, self.width, self.height);
        // Padded coordinates: the map's cell (x, y) is (x + 1, y + 1).
        self.mark_uniform(around.x + 1..=around.x_end(), around.y + 1..=around.y_end());
        self.revision += 1;
        if self.changes.len() == CHANGES_KEPT {
            self.changes.pop_front();
        }
        self.changes.push_back(rect);
    }

    /// The rectangles that changed since `revision` of these cells, or `None` when they are
    /// no longer all known.
    pub(crate) fn changes_since(&self, revision: u64) -> Option<impl Iterator<Item = &Rect>> {
        let missed = usize::try_from(self.revision.checked_sub(revision)?).ok()?;
        let kept = self.changes.len();
        (missed <= kept).then(|| self.changes.range(kept - missed..))
    }

    pub(crate) fn revision(&self) -> u64 {
        self.revision
    }

    /// Sets the uniform bits of the padded columns `xs` and rows `ys` from the labels.
    fn mark_uniform(
        &mut self,
        xs: std::ops::RangeInclusive<u32>,
        ys: std::ops::RangeInclusive<u32>,
    ) {
        for py in ys {
            for px in xs.clone() {
                let node = py * self.stride + px;
                let uniform = self.neighbourhood_is_uniform(node);
                let (row, column) = (self.row_bit(px, py), self.column_bit(px, py));
                set_bit(&mut self.rows, row, uniform);
                set_bit(&mut self.columns, column, uniform);
            }
        }
    }

    fn neighbourhood_is_uniform(&self, node: NodeId) -> bool {
        let label = self.labels[node as usize];
        label != 0
            && (self.offsets.iter())
                .all(|&offset| self.labels[(i64::from(node) + offset) as usize] == label)
    }

    fn row_bit(&self, px: u32, py: u32) -> usize {
        py as usize * self.row_words * 64 + px as usize
    }

    fn column_bit(&self, px: u32, py: u32) -> usize {
        px as usize * self.column_words * 64 + py as usize
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub(crate) fn stride(&self) -> u32 {
        self.stride
    }

    pub(crate) fn table(&self) -> u64 {
        self.table
    }

    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    pub(crate) fn node_count(&self) -> usize {
        self.labels.len()
    }

    /// The node one move in direction `d` from `node`.
    #[inline(always)]
    pub(crate) fn step(&self, node: NodeId, d: usize) -> NodeId {
        (i64::from(node) + self.offsets[d]) as NodeId
    }

    /// The node `steps` moves in direction `d` from `node`.
    #[inline(always)]
    pub(crate) fn steps(&self, node: NodeId, d: usize, steps: u32) -> NodeId {
        (i64::from(node) + self.offsets[d] * i64::from(steps)) as NodeId
    }

    /// The nine labels around `node`, row by row from the top left.
    #[inline(always)]
    pub(crate) fn labels_around(&self, node: NodeId) -> [u8; 9] {
        let stride = self.stride as usize;
        let top = node as usize - stride - 1;
        let row = |start: usize| -> [u8; 3] {
            self.labels[start..start + 3]
                .try_into()
                .expect("three cells")
        };
        let (a, b, c) = (row(top), row(top + stride), row(top + 2 * stride));
        [a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]]
    }

    #[inline(always)]
    pub(crate) fn factor(&self, node: NodeId) -> f64 {
        self.factors[usize::from(self.labels[node as usize])]
    }

    /// The factor of each label (label 0's is infinite).
    pub(crate) fn factors(&self) -> &[f64] {
        &self.factors
    }

    /// Whether `node`'s 3 x 3 neighbourhood is free and of one cost.
    #[inline(always)]
    pub(crate) fn is_uniform(&self, node: NodeId) -> bool {
        let (px, py) = (node % self.stride, node / self.stride);
        let bit = self.row_bit(px, py);
        self.rows[bit / 64] >> (bit % 64) & 1 == 1
    }

    /// The cost of the move from `node` in direction `d` (an allowed one): the mean of its
    /// cells' factors, times sqrt 2 for a diagonal, whose cells are the 2 x 2 block it
    /// crosses ([`crate::costs`]).
    #[inline(always)]
    pub(crate) fn move_cost(&self, node: NodeId, d: usize) -> f64 {
        let to = self.step(node, d);
        if d < 4 {
            return 0.5 * (self.factor(node) + self.factor(to));
        }
        let (dx, dy) = DELTAS[d];
        let side_x = self.step(node, if dx > 0 { 1 } else { 3 });
        let side_y = self.step(node, if dy > 0 { 2 } else { 0 });
        let sum = self.factor(node) + self.factor(to) + self.factor(side_x) + self.factor(side_y);
        SQRT_2 * 0.25 * sum
    }

    /// Moves in the straight direction `d` from `node` to the first cell that is not uniform
    /// (at least 1: the padding is never uniform).
    #[inline(always)]
    pub(crate) fn run(&self, node: NodeId, d: usize) -> u32 {
        let (px, py) = (node % self.stride, node / self.stride);
        let (words, bit) = match d {
            1 | 3 => (&self.rows, self.row_bit(px, py)),
            _ => (&self.columns, self.column_bit(px, py)),
        };
        let moves = match d {
            1 | 2 => first_clear_above(words, bit + 1) - bit,
            _ => bit - first_clear_below(words, bit - 1),
        };
        moves as u32
    }
}

fn set_bit(words: &mut [u64], bit: usize, on: bool) {
    let mask = 1u64 << (bit % 64);
    if on {
        words[bit / 64] |= mask;
    } else {
        words[bit / 64] &= !mask;
    }
}

/// The first clear bit at or after `from` (the padding guarantees one).
#[inline(always)]
fn first_clear_above(words: &[u64], from: usize) -> usize {
    let mut index = from / 64;
    let mut clear = !words[index] & (!0u64 << (from % 64));
    while clear == 0 {
        index += 1;
        clear = !words[index];
    }
    index * 64 + clear.trailing_zeros() as usize
}

/// The last clear bit at or before `from` (the padding guarantees one).
#[inline(always)]
fn first_clear_below(words: &[u64], from: usize) -> usize {
    let mut index = from / 64;
    let mut clear = !words[index] & (!0u64 >> (63 - from % 64));
    while clear == 0 {
        index -= 1;
        clear = !words[index];
    }
    index * 64 + 63 - clear.leading_zeros() as usize
}
