//! What the jump point searches share: the jump points reached (few and scattered, so
//! hashed), the open list, the logs a bidirectional worker streams, the bound a pair prunes
//! with, and the path from the root as cells. A jump point search is this frontier and the way
//! it leads on from a node: [`crate::jps`] on uniform moves, [`crate::jpsw`] on costs. Each
//! dereferences to its frontier, so the two read the same to their callers.

use crate::astar::{Outcome, Pruning, Status};
use crate::grid::{Cell, NodeId, padded_cell, padded_node};
use crate::node_table::NodeTable;
use crate::open_list::{Keyed, OpenEntry};
use crate::sparse_table::SparseTable;
use std::collections::BinaryHeap;

/// The state a frontier keeps of each node reached: hashed ([`SparseTable`]) where a search
/// reaches few nodes, scattered (jump point search), one entry a node ([`NodeTable`]) where
/// it reaches many (weighted jump point search in a costmap's inflation bands, where the hash
/// made it 25-45 % slower).
pub trait Table: Default + std::fmt::Debug {
    /// Forgets the previous query, on a map of `node_count` padded nodes.
    fn begin(&mut self, node_count: usize);
    /// Records `node` as open with `g`, reached from `parent`.
    fn open(&mut self, node: NodeId, g: f64, parent: NodeId);
    /// [`Self::open`] unless `node`'s g is already at most `g + eps`; whether it was.
    fn improve(&mut self, node: NodeId, g: f64, parent: NodeId, eps: f64) -> bool;
    fn g(&self, node: NodeId) -> Option<f64>;
    fn parent(&self, node: NodeId) -> Option<NodeId>;
    /// The `g` of `node` if it is open.
    fn open_g(&self, node: NodeId) -> Option<f64>;
    fn is_closed(&self, node: NodeId) -> bool;
    /// Closes `node` if it is open with a `g` that `current` accepts; gives its g and parent.
    fn close_if(&mut self, node: NodeId, current: impl Fn(f64) -> bool) -> Option<(f64, NodeId)>;
    /// Nodes from the root to `node` along parent links, if the query has reached `node`.
    fn path_to(&self, node: NodeId) -> Option<Vec<NodeId>>;
}

impl Table for SparseTable {
    fn begin(&mut self, _node_count: usize) {
        SparseTable::begin(self);
    }

    #[inline]
    fn open(&mut self, node: NodeId, g: f64, parent: NodeId) {
        SparseTable::open(self, node, g, parent);
    }

    #[inline]
    fn improve(&mut self, node: NodeId, g: f64, parent: NodeId, eps: f64) -> bool {
        SparseTable::improve(self, node, g, parent, eps).is_some()
    }

    #[inline]
    fn g(&self, node: NodeId) -> Option<f64> {
        SparseTable::g(self, node)
    }

    fn parent(&self, node: NodeId) -> Option<NodeId> {
        SparseTable::parent(self, node)
    }

    fn open_g(&self, node: NodeId) -> Option<f64> {
        SparseTable::open_g(self, node)
    }

    fn is_closed(&self, node: NodeId) -> bool {
        SparseTable::is_closed(self, node)
    }

    #[inline]
    fn close_if(&mut self, node: NodeId, current: impl Fn(f64) -> bool) -> Option<(f64, NodeId)> {
        SparseTable::close_if(self, node, current)
    }

    fn path_to(&self, node: NodeId) -> Option<Vec<NodeId>> {
        SparseTable::path_to(self, node)
    }
}

impl Table for NodeTable {
    fn begin(&mut self, node_count: usize) {
        NodeTable::begin(self, node_count);
    }

    #[inline]
    fn open(&mut self, node: NodeId, g: f64, parent: NodeId) {
        NodeTable::open(self, node, g, parent);
    }

    #[inline]
    fn improve(&mut self, node: NodeId, g: f64, parent: NodeId, eps: f64) -> bool {
        let better = NodeTable::g(self, node).is_none_or(|old| g < old - eps);
        if better {
            NodeTable::open(self, node, g, parent);
        }
        better
    }

    #[inline]
    fn g(&self, node: NodeId) -> Option<f64> {
        NodeTable::g(self, node)
    }

    fn parent(&self, node: NodeId) -> Option<NodeId> {
        NodeTable::parent(self, node)
    }

    fn open_g(&self, node: NodeId) -> Option<f64> {
        self.is_open(node).then(|| self.nodes[node as usize].g)
    }

    fn is_closed(&self, node: NodeId) -> bool {
        NodeTable::is_closed(self, node)
    }

    #[inline]
    fn close_if(&mut self, node: NodeId, current: impl Fn(f64) -> bool) -> Option<(f64, NodeId)> {
        let open = self.open_stamp();
        let closed = self.closed_stamp();
        let state = &mut self.nodes[node as usize];
        if state.stamp != open || !current(state.g) {
            return None;
        }
        state.stamp = closed;
        Some((state.g, state.parent))
    }

    fn path_to(&self, node: NodeId) -> Option<Vec<NodeId>> {
        NodeTable::path_to(self, node)
    }
}

/// The jump points of one query of a jump point search, kept in a [`Table`] `T`.
#[derive(Debug, Default)]
pub struct Frontier<T: Table> {
    /// The state of the jump points reached.
    table: T,
    /// Jump points are few, and a jump can raise `f` by far more than the A* engine's ring
    /// of buckets covers: one binary heap.
    open: BinaryHeap<OpenEntry>,
    stride: u32,
    target: NodeId,
    record_closed: bool,
    status: Option<Status>,
    expansions: u64,
    closed_log: Vec<NodeId>,
    pruned_log: Vec<NodeId>,
    /// Jump points with `f` at or above this are closed unexpanded.
    bound: f64,
    pruned: u64,
}

/// The next jump point of a search, or how it ended.
pub(crate) enum Popped {
    /// `node` of cost `g`, reached from `parent`, at `f`: to be expanded.
    Expand {
        node: NodeId,
        g: f64,
        parent: NodeId,
        f: f64,
    },
    Reached,
    Exhausted,
}

impl<T: Table> Frontier<T> {
    /// Starts a query from `root` to `target` (padded node ids of a map of `nodes` nodes in
    /// rows of `stride`), the root estimated `h` from the target; `record_closed` logs what is
    /// closed.
    pub(crate) fn begin(
        &mut self,
        (stride, nodes): (u32, usize),
        (root, target): (NodeId, NodeId),
        h: f64,
        record_closed: bool,
    ) {
        self.stride = stride;
        self.target = target;
        self.record_closed = record_closed;
        self.table.begin(nodes);
        self.open.clear();
        self.closed_log.clear();
        self.pruned_log.clear();
        self.bound = f64::INFINITY;
        self.pruned = 0;
        self.expansions = 0;
        self.push(root, 0.0, root, h);
        self.status = Some(Status::Searching);
    }

    /// Whether the query goes on (neither reached nor exhausted).
    pub(crate) fn is_searching(&self) -> bool {
        self.status == Some(Status::Searching)
    }

    pub(crate) fn set_status(&mut self, status: Status) {
        self.status = Some(status);
    }

    /// Closes the next jump point on the open list: the target ends the search, one at or
    /// above the bound is closed unexpanded, any other is counted as expanded and given.
    pub(crate) fn pop(&mut self) -> Popped {
        loop {
            let Some(top) = self.open.pop() else {
                return Popped::Exhausted;
            };
            let node = top.node;
            // Outdated: the node was expanded since, or improved and pushed again.
            let Some((g, parent)) = self.table.close_if(node, |g| top.has_g(g)) else {
                continue;
            };
            if node == self.target {
                if self.record_closed {
                    self.closed_log.push(node);
                }
                return Popped::Reached;
            }
            if top.f() >= self.bound {
                self.pruned += 1;
                self.pruned_log.push(node);
                continue;
            }
            if self.record_closed {
                self.closed_log.push(node);
            }
            self.expansions += 1;
            let f = top.f();
            return Popped::Expand { node, g, parent, f };
        }
    }

    /// Records `node` as open at `g` through `parent`, at `f`.
    #[inline]
    pub(crate) fn push(&mut self, node: NodeId, g: f64, parent: NodeId, f: f64) {
        self.table.open(node, g, parent);
        self.open.push(OpenEntry::new(f, g, node));
    }

    /// [`Self::push`] unless `node`'s g is already at most `g + eps`; whether it was.
    #[inline]
    pub(crate) fn improve(
        &mut self,
        node: NodeId,
        g: f64,
        parent: NodeId,
        f: f64,
        eps: f64,
    ) -> bool {
        let improved = self.table.improve(node, g, parent, eps);
        if improved {
            self.open.push(OpenEntry::new(f, g, node));
        }
        improved
    }

    pub(crate) fn table(&self) -> &T {
        &self.table
    }

    pub(crate) fn stride(&self) -> u32 {
        self.stride
    }

    pub(crate) fn cell(&self, node: NodeId) -> Cell {
        padded_cell(self.stride, node)
    }

    /// The query's outcome once `status` ended it, the path to `goal` when reached.
    pub(crate) fn outcome(&self, status: Status, goal: Cell) -> Option<Outcome> {
        let goal = padded_node(self.stride, goal);
        let path_to_goal = || {
            let cells = self.cells_to(goal).expect("a reached goal has a path");
            (cells, self.g(goal).expect("a reached goal has a cost"))
        };
        Outcome::finished(status, path_to_goal, self.expansions)
    }

    pub fn status(&self) -> Status {
        self.status.unwrap_or(Status::Searching)
    }

    /// Jump points expanded in this query.
    pub fn expansions(&self) -> u64 {
        self.expansions
    }

    /// Cost from the root to the jump point `node`, if this query has reached it.
    pub fn g(&self, node: NodeId) -> Option<f64> {
        self.table.g(node)
    }

    /// The jump point `node` was reached from (the root is its own parent).
    pub fn parent(&self, node: NodeId) -> Option<NodeId> {
        self.table.parent(node)
    }

    /// Whether the jump point `node` has been expanded (or pruned) in this query.
    pub fn is_closed(&self, node: NodeId) -> bool {
        self.table.is_closed(node)
    }

    /// Moves the jump points expanded since the last call (and the target, once reached)
    /// into `into`. Nothing unless the spec set `record_closed`.
    pub fn take_closed(&mut self, into: &mut Vec<NodeId>) {
        into.append(&mut self.closed_log);
    }

    /// Moves the jump points pruned since the last call into `into`.
    pub fn take_pruned(&mut self, into: &mut Vec<NodeId>) {
        into.append(&mut self.pruned_log);
    }

    /// Jump points closed unexpanded by the bound, in this query.
    pub fn pruned(&self) -> u64 {
        self.pruned
    }

    /// Prunes with the cost of the best connection known: a jump point whose `f` reaches it
    /// cannot lie on a cheaper path. Only `best` is used: NBA*'s second test needs the other
    /// side's frontier to cut every path, and a jump point frontier does not.
    pub fn set_pruning(&mut self, pruning: Option<Pruning>) {
        self.bound = pruning.map_or(f64::INFINITY, |p| p.best);
    }

    /// Smallest `f` on the open list (within [`crate::astar::F_TOLERANCE`]), or `None`.
    pub fn fmin(&mut self) -> Option<f64> {
        while let Some(&top) = self.open.peek() {
            if self.table.open_g(top.node).is_some_and(|g| top.has_g(g)) {
                return Some(top.f());
            }
            self.open.pop();
        }
        None
    }

    /// The smallest g of the open jump points whose `f` is below `bound`, or of their
    /// parents (`of_parents`), or `None` when there is none: a bound on the g of what the
    /// search has not covered yet, for a pair that meets between jump points (a jump point at
    /// or above the best connection cannot lead to a cheaper one). One pass over the open
    /// list, which holds few jump points.
    pub fn gmin_below(&self, bound: f64, of_parents: bool) -> Option<f64> {
        (self.open.iter())
            .filter(|entry| entry.f() < bound)
            // Entries outdated by a later push of the node are skipped.
            .filter_map(|entry| {
                let g = self.table.open_g(entry.node).filter(|&g| entry.has_g(g))?;
                match of_parents {
                    true => self.table.parent(entry.node).and_then(|p| self.table.g(p)),
                    false => Some(g),
                }
            })
            .min_by(f64::total_cmp)
    }

    /// Every cell from the root to the jump point `node`, if the query has reached it.
    pub fn path_to(&self, node: NodeId) -> Option<Vec<NodeId>> {
        let cells = self.cells_to(node)?;
        Some(
            cells
                .into_iter()
                .map(|c| padded_node(self.stride, c))
                .collect(),
        )
    }

    /// [`Frontier::path_to`] as cells, in one allocation: the jump points joined by their
    /// diagonal-first lines, the way the jumps went.
    pub fn cells_to(&self, node: NodeId) -> Option<Vec<Cell>> {
        let jump_points = self.table.path_to(node)?;
        let corners: Vec<Cell> = jump_points.iter().map(|&n| self.cell(n)).collect();
        let moves: usize = corners
            .windows(2)
            .map(|leg| leg[0].x.abs_diff(leg[1].x).max(leg[0].y.abs_diff(leg[1].y)) as usize)
            .sum();
        let mut cells = Vec::with_capacity(moves + 1);
        cells.push(corners[0]);
        for leg in corners.windows(2) {
            push_line(leg[0], leg[1], &mut cells);
        }
        Some(cells)
    }
}

/// Appends the cells after `from` up to `to` along their diagonal-first line: the diagonal
/// moves, then the straight ones.
pub fn push_line(from: Cell, to: Cell, cells: &mut Vec<Cell>) {
    cells.extend(line_cells(from, to));
}

/// The cells after `from` up to `to` along their diagonal-first line.
pub fn line_cells(from: Cell, to: Cell) -> impl Iterator<Item = Cell> {
    let step = |a: u32, b: u32| if b >= a { 1i64 } else { -1 };
    let (sx, sy) = (step(from.x, to.x), step(from.y, to.y));
    let (dx, dy) = (from.x.abs_diff(to.x), from.y.abs_diff(to.y));
    let diagonal = i64::from(dx.min(dy));
    let straight = i64::from(dx.max(dy)) - diagonal;
    let at = |x: i64, y: i64| Cell::new(x as u32, y as u32);
    let (x0, y0) = (i64::from(from.x), i64::from(from.y));
    let (x1, y1) = (x0 + diagonal * sx, y0 + diagonal * sy);
    // Straight along x when the line is wider than tall, else along y.
    let (ex, ey) = if dx > dy { (sx, 0) } else { (0, sy) };
    (1..=diagonal)
        .map(move |i| at(x0 + i * sx, y0 + i * sy))
        .chain((1..=straight).map(move |i| at(x1 + i * ex, y1 + i * ey)))
}

/// The absolute differences of two cells' coordinates (padded or not), for the heuristic.
pub(crate) fn axis_distances(a: Cell, b: Cell) -> (f64, f64) {
    (f64::from(a.x.abs_diff(b.x)), f64::from(a.y.abs_diff(b.y)))
}
