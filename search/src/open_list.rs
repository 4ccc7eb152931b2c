//! The open list: a monotone bucket queue of small binary heaps.
//!
//! With a consistent heuristic, `f` never decreases along the search, and a node's children
//! have `f` at most the largest move cost plus the heuristic's largest increase above their
//! parent's (`2 * sqrt(2)` on uniform moves; Manhattan's increase is at most 2). So every
//! live entry lies within a window of that many cells above the smallest: 4 cells by default,
//! more for moves weighted by costs ([`OpenList::clear_for_window`]). Entries go to the bucket of `floor(f * BUCKETS_PER_CELL)`
//! in a ring of buckets covering that window, and each bucket is a binary heap: popping
//! touches one small heap instead of one large one. An entry below the current bucket (only
//! an inconsistent heuristic produces one) joins the current bucket, whose heap still puts it
//! first, so the order stays exact.

use crate::grid::NodeId;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Buckets per unit of `f`.
const BUCKETS_PER_CELL: f64 = 16.0;
/// Smallest ring: covers `f` values up to 4 cells above the current bucket.
const RING: u64 = 64;

/// What the open list stores: ordered by the trait, bucketed by [`Keyed::f`].
pub trait Keyed: Ord {
    fn f(&self) -> f64;
}

#[derive(Debug)]
pub struct OpenList<T> {
    buckets: Vec<BinaryHeap<T>>,
    /// Buckets in the ring.
    ring: u64,
    /// Absolute bucket number of the current (lowest non-empty) bucket.
    base: u64,
    len: usize,
}

impl<T> Default for OpenList<T> {
    fn default() -> Self {
        Self {
            buckets: (0..RING).map(|_| BinaryHeap::new()).collect(),
            ring: RING,
            base: 0,
            len: 0,
        }
    }
}

impl<T: Keyed> OpenList<T> {
    pub fn clear(&mut self) {
        self.buckets.iter_mut().for_each(BinaryHeap::clear);
        self.len = 0;
    }

    /// Empties the list for a search whose children's `f` lie at most `cells` above their
    /// parent's. The ring stays a power of two (a bucket's slot is a mask, not a division).
    pub fn clear_for_window(&mut self, cells: f64) {
        let ring = ((cells * BUCKETS_PER_CELL).ceil() as u64 + 1)
            .next_power_of_two()
            .max(RING);
        if ring != self.ring {
            self.buckets = (0..ring).map(|_| BinaryHeap::new()).collect();
            self.ring = ring;
        }
        self.clear();
    }

    #[inline]
    pub fn push(&mut self, entry: T) {
        let bucket = (entry.f() * BUCKETS_PER_CELL) as u64;
        if self.len == 0 {
            self.base = bucket;
        }
        let bucket = bucket.max(self.base);
        debug_assert!(
            bucket < self.base + self.ring,
            "f beyond the open-list window"
        );
        let bucket = bucket.min(self.base + self.ring - 1);
        self.buckets[(bucket & (self.ring - 1)) as usize].push(entry);
        self.len += 1;
    }

    #[inline]
    pub fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        loop {
            if let Some(entry) = self.buckets[(self.base & (self.ring - 1)) as usize].pop() {
                self.len -= 1;
                return Some(entry);
            }
            self.base += 1;
        }
    }

    pub fn peek(&mut self) -> Option<&T> {
        if self.len == 0 {
            return None;
        }
        while self.buckets[(self.base & (self.ring - 1)) as usize].is_empty() {
            self.base += 1;
        }
        self.buckets[(self.base & (self.ring - 1)) as usize].peek()
    }

    /// All entries, in no particular order.
    pub fn iter(&self) -> impl Iterator<Item = &T> {
        self.buckets.iter().flat_map(|b| b.iter())
    }
}

/// An open-list entry, 16 bytes. The heap's top is the smallest `f`, ties going to the
/// larger `g` (the deeper node, which is closer to the target).
///
/// `f` is rounded to a multiple of 2^-20 so that equal sums of 1 and sqrt(2) computed in
/// different orders tie exactly (distinct costs differ by far more), and the order is one
/// integer comparison: non-negative floats order like their bit patterns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct OpenEntry {
    /// Bits of the rounded `f`.
    pub f_bits: u64,
    /// Bitwise complement of the bits of `g` as `f32`: larger `g`, smaller value.
    pub tie: u32,
    pub node: NodeId,
}

const F_GRAIN: f64 = (1u64 << 20) as f64;

/// How far [`Search::fmin`] may lie from the exact smallest `f`: `f` is rounded to the
/// nearest multiple of 2^-20. Bounds compared with path costs must allow for it; distinct
/// path costs on maps up to the size limit differ by far more (about 1e-5 or more).
pub const F_TOLERANCE: f64 = 1.0 / F_GRAIN;

impl OpenEntry {
    pub fn new(f: f64, g: f64, node: NodeId) -> Self {
        Self {
            // Round half up by truncation: `f` is non-negative and far below 2^43.
            f_bits: (((f * F_GRAIN + 0.5) as u64) as f64 / F_GRAIN).to_bits(),
            tie: !(g as f32).to_bits(),
            node,
        }
    }

    /// Whether the entry was pushed with this `g` (to single precision).
    pub fn has_g(&self, g: f64) -> bool {
        !self.tie == (g as f32).to_bits()
    }
}

impl Keyed for OpenEntry {
    fn f(&self) -> f64 {
        f64::from_bits(self.f_bits)
    }
}

impl Ord for OpenEntry {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the smaller key is the greater entry.
        (other.f_bits, other.tie).cmp(&(self.f_bits, self.tie))
    }
}

impl PartialOrd for OpenEntry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
    struct Min(std::cmp::Reverse<u64>);

    impl Keyed for Min {
        fn f(&self) -> f64 {
            self.0.0 as f64 / 1000.0
        }
    }

    proptest! {
        /// Interleaved pushes and pops come out as from one heap, as long as pushes stay
        /// within the window above the last pop (the A* invariant); pushes below it are allowed.
        #[test]
        fn pops_in_heap_order(ops in prop::collection::vec((any::<bool>(), 0u64..3_900), 1..400)) {
            let mut list = OpenList::default();
            let mut reference = BinaryHeap::new();
            let mut floor = 0u64;
            for (is_pop, delta) in ops {
                if is_pop {
                    let got = list.pop();
                    prop_assert_eq!(got, reference.pop());
                    if let Some(Min(std::cmp::Reverse(v))) = got {
                        floor = v;
                    }
                } else {
                    // Keys from 1 cell below the last pop to 2.9 cells above it.
                    let key = (floor + delta).saturating_sub(1_000);
                    list.push(Min(std::cmp::Reverse(key)));
                    reference.push(Min(std::cmp::Reverse(key)));
                }
                prop_assert_eq!(list.len, reference.len());
            }
            while let Some(e) = reference.pop() {
                prop_assert_eq!(list.pop(), Some(e));
            }
            prop_assert_eq!(list.len, 0);
        }
    }
}
