//! Per-node search state for the few nodes a query touches: an open-addressing hash table.
//!
//! Jump point search reaches a few hundred or thousand jump points scattered over the map. In
//! a table with an entry for every node (the A* engine's `NodeTable`, 16 MB on a 1024 x 1024
//! map) each of them is a cache miss: two thirds of the time of JPS's successor update went
//! to that one load. Here the entries of a query sit together in a table sized to what it
//! touches. A generation stamp marks the entries of the current query, so starting one costs
//! nothing.

use crate::grid::NodeId;

#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    node: NodeId,
    /// `generation << 1 | closed`; an entry of another generation is an empty slot.
    stamp: u32,
    g: f64,
    parent: NodeId,
}

#[derive(Debug)]
pub struct SparseTable {
    slots: Vec<Slot>,
    generation: u32,
    /// Entries of the current generation.
    len: usize,
}

/// Slots of a new table (a power of two).
const INITIAL_SLOTS: usize = 1 << 10;

impl Default for SparseTable {
    fn default() -> Self {
        Self {
            slots: vec![Slot::default(); INITIAL_SLOTS],
            generation: 1,
            len: 0,
        }
    }
}

impl SparseTable {
    /// Forgets the previous query.
    pub fn begin(&mut self) {
        self.generation += 1;
        self.len = 0;
        if self.generation >= 1 << 31 {
            self.slots.fill(Slot::default());
            self.generation = 1;
        }
    }

    #[inline(always)]
    fn home(&self, node: NodeId) -> usize {
        // Fibonacci hashing: neighbouring ids land far apart.
        (node.wrapping_mul(0x9E37_79B1) as usize) & (self.slots.len() - 1)
    }

    #[inline(always)]
    fn live(&self, slot: &Slot) -> bool {
        slot.stamp >> 1 == self.generation
    }

    /// The slot of `node`, or of the empty slot where it would go.
    #[inline(always)]
    fn find(&self, node: NodeId) -> usize {
        let mask = self.slots.len() - 1;
        let mut i = self.home(node);
        loop {
            let slot = &self.slots[i];
            if !self.live(slot) || slot.node == node {
                return i;
            }
            i = (i + 1) & mask;
        }
    }

    /// Records `node` as open with `g`, reached from `parent`.
    #[inline]
    pub fn open(&mut self, node: NodeId, g: f64, parent: NodeId) {
        let i = self.find(node);
        if self.live(&self.slots[i]) {
            self.slots[i] = self.entry(node, g, parent);
        } else {
            self.insert(i, node, g, parent);
        }
    }

    #[inline(always)]
    fn entry(&self, node: NodeId, g: f64, parent: NodeId) -> Slot {
        Slot {
            node,
            stamp: self.generation << 1,
            g,
            parent,
        }
    }

    /// Adds `node` in the empty slot `i` that [`Self::find`] gave for it.
    #[inline]
    fn insert(&mut self, mut i: usize, node: NodeId, g: f64, parent: NodeId) {
        if 2 * (self.len + 1) > self.slots.len() {
            self.grow();
            i = self.find(node);
        }
        self.len += 1;
        self.slots[i] = self.entry(node, g, parent);
    }

    /// Records `g` through `parent` for `node` unless its `g` is already at most `g + eps`,
    /// with one probe. `None` when it is not better; else the entry it replaced, if any, as
    /// its `g` and whether it was open.
    #[inline]
    pub fn improve(
        &mut self,
        node: NodeId,
        g: f64,
        parent: NodeId,
        eps: f64,
    ) -> Option<Option<(f64, bool)>> {
        let i = self.find(node);
        let slot = self.slots[i];
        let old = if self.live(&slot) {
            if g >= slot.g - eps {
                return None;
            }
            self.slots[i] = self.entry(node, g, parent);
            Some((slot.g, slot.stamp & 1 == 0))
        } else {
            self.insert(i, node, g, parent);
            None
        };
        Some(old)
    }

    /// Doubles the table, keeping the current query's entries.
    fn grow(&mut self) {
        let doubled = vec![Slot::default(); 2 * self.slots.len()];
        let old = std::mem::replace(&mut self.slots, doubled);
        for slot in old.into_iter().filter(|s| s.stamp >> 1 == self.generation) {
            let i = self.find(slot.node);
            self.slots[i] = slot;
        }
    }

    #[inline(always)]
    fn get(&self, node: NodeId) -> Option<&Slot> {
        let slot = &self.slots[self.find(node)];
        self.live(slot).then_some(slot)
    }

    /// Cost from the root to `node`, if this query has reached it.
    #[inline]
    pub fn g(&self, node: NodeId) -> Option<f64> {
        self.get(node).map(|s| s.g)
    }

    pub fn parent(&self, node: NodeId) -> Option<NodeId> {
        self.get(node).map(|s| s.parent)
    }

    /// The `g` of `node` if it is open.
    pub fn open_g(&self, node: NodeId) -> Option<f64> {
        self.get(node).filter(|s| s.stamp & 1 == 0).map(|s| s.g)
    }

    pub fn is_closed(&self, node: NodeId) -> bool {
        self.get(node).is_some_and(|s| s.stamp & 1 == 1)
    }

    /// Closes `node` if it is open with a `g` that `current` accepts; gives its g and parent.
    #[inline]
    pub fn close_if(
        &mut self,
        node: NodeId,
        current: impl Fn(f64) -> bool,
    ) -> Option<(f64, NodeId)> {
        let i = self.find(node);
        let generation = self.generation;
        let slot = &mut self.slots[i];
        if slot.stamp != generation << 1 || !current(slot.g) {
            return None;
        }
        slot.stamp |= 1;
        Some((slot.g, slot.parent))
    }

    /// Nodes from the root to `node` along parent links, if the query has reached `node`.
    pub fn path_to(&self, node: NodeId) -> Option<Vec<NodeId>> {
        let mut at = self.get(node)?;
        let mut path = vec![node];
        while at.parent != at.node {
            path.push(at.parent);
            at = self.get(at.parent).expect("parents are reached");
        }
        path.reverse();
        Some(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_entries_across_growth_and_forgets_old_queries() {
        let mut table = SparseTable::default();
        table.begin();
        for node in 0..5000u32 {
            table.open(node * 7, f64::from(node), node.saturating_sub(1) * 7);
        }
        assert!(table.slots.len() >= 10_000);
        for node in 0..5000u32 {
            assert_eq!(table.g(node * 7), Some(f64::from(node)));
            assert_eq!(table.open_g(node * 7), Some(f64::from(node)));
        }
        assert_eq!(table.g(3), None);
        assert_eq!(table.close_if(14, |g| g == 2.0), Some((2.0, 7)));
        assert!(table.is_closed(14) && table.open_g(14).is_none());
        assert_eq!(table.close_if(14, |_| true), None);
        assert_eq!(table.path_to(21), Some(vec![0, 7, 14, 21]));
        table.open(14, 1.5, 0);
        assert_eq!(table.path_to(21), Some(vec![0, 14, 21]));
        assert_eq!(table.improve(14, 1.5, 7, 1e-9), None);
        assert_eq!(table.improve(14, 1.0, 7, 1e-9), Some(Some((1.5, true))));
        assert_eq!(table.improve(1_000_003, 9.0, 0, 1e-9), Some(None));
        assert_eq!(table.g(1_000_003), Some(9.0));
        table.begin();
        assert_eq!(table.g(14), None);
        assert!(table.open_g(0).is_none() && !table.is_closed(0));
    }
}
