//! What one side of a bidirectional search knows about the other: a mirror of the other
//! side's closed g values, and the best connections found through it.

use crate::grid::{NO_NODE, NodeId};
use crate::sparse_table::SparseTable;

/// The other side's g values, as far as its batches have arrived. A hash table of the nodes
/// received (the nodes a query exchanges are few beside the map's: with jump point search a
/// few hundred jump points, whose entries in a table over every node were each a cache miss,
/// a fifth of a worker's time on a 1024 x 1024 map).
#[derive(Debug, Default)]
pub struct Mirror {
    table: SparseTable,
    node_count: usize,
}

impl Mirror {
    /// Forgets the previous query (at no cost: the table's entries carry their query).
    pub fn begin(&mut self, node_count: usize) {
        self.table.begin();
        self.node_count = node_count;
    }

    /// Records the other side's `g` of `node`, keeping the smaller of two reports.
    pub fn insert(&mut self, node: NodeId, g: f64) {
        self.table.improve(node, g, NO_NODE, 0.0);
    }

    /// The other side's `g` of `node`, if it has closed it.
    pub fn get(&self, node: NodeId) -> Option<f64> {
        self.table.g(node)
    }

    pub fn node_count(&self) -> usize {
        self.node_count
    }
}

/// A start-goal connection through one node: `cost = gF(node) + gB(node)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Connection {
    pub cost: f64,
    pub node: NodeId,
}

impl Connection {
    pub const NONE: Connection = Connection {
        cost: f64::INFINITY,
        node: NO_NODE,
    };

    /// Keeps the cheaper of the two; true when `candidate` was cheaper.
    pub fn improve(&mut self, candidate: Connection) -> bool {
        let better = candidate.cost < self.cost;
        if better {
            *self = candidate;
        }
        better
    }

    pub fn exists(&self) -> bool {
        self.node != NO_NODE
    }
}

impl Default for Connection {
    fn default() -> Self {
        Self::NONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_keeps_the_smaller_g_and_forgets_old_queries() {
        let mut mirror = Mirror::default();
        mirror.begin(10);
        assert_eq!(mirror.get(3), None);
        mirror.insert(3, 5.0);
        mirror.insert(3, 7.0);
        assert_eq!(mirror.get(3), Some(5.0));
        mirror.insert(3, 4.0);
        assert_eq!(mirror.get(3), Some(4.0));
        mirror.begin(10);
        assert_eq!(mirror.get(3), None);
        assert_eq!(mirror.get(99), None);
    }

    #[test]
    fn connection_keeps_the_cheaper() {
        let mut best = Connection::NONE;
        assert!(!best.exists());
        assert!(best.improve(Connection { cost: 3.0, node: 1 }));
        assert!(!best.improve(Connection { cost: 4.0, node: 2 }));
        assert_eq!(best.node, 1);
    }
}
