//! A pair of jump point searches that meets between jump points (`Job::meet_at_cells`).
//!
//! The forward side keeps the lines of the jump points it closed (each from its parent, the
//! diagonal-first way the scan went) and streams those jump points as it always does. The
//! backward side keeps every cell its expansions' scans cover ([`search::jps::sweep`]) and,
//! rebuilt from the forward side's batches, every cell on or next to a forward line, at the
//! cost through it. A connection is a cell in both, found by the backward side whichever
//! came first; it names the cell, and each side builds its half to it from what it kept.
//! Why this lets the optimal rule's g test stop the query: ARCHITECTURE.md, "Meeting between
//! jump points".

use super::searcher::{Searcher, SharedMap};
use search::grid::{Cell, NodeId};
use search::jump_frontier::push_line;
use search::meeting::{Connection, Reach};
use shared::ClosedNode;

/// What one side of a meeting pair keeps of one query.
#[derive(Debug, Default)]
pub struct Cells {
    /// Forward: the cells of this side's lines, each from the closed jump point whose line
    /// passes there. Backward: the cells this side's scans covered, each from the expanded
    /// jump point whose scan it was.
    own: Reach,
    /// Backward: the cells on or next to a forward line, at the cost through the line.
    beside_lines: Reach,
}

impl Cells {
    /// Forgets the previous query.
    pub fn begin(&mut self, node_count: usize) {
        self.own.begin(node_count);
        self.beside_lines.begin(node_count);
    }

    /// Forward: keeps the line of the closed jump point `node` (the root's is the root).
    pub fn keep_line(&mut self, map: SharedMap<'_>, closed: ClosedNode) {
        line(map, closed, |node, g| {
            self.own.offer(node, g, closed.node);
        });
    }

    /// Backward: keeps the cells the expansion of `node` (cost `g`) covered; the cheapest
    /// connection with the forward lines among them.
    pub fn cover(
        &mut self,
        map: SharedMap<'_>,
        search: &Searcher,
        node: NodeId,
        g: f64,
    ) -> Connection {
        let graph = map.graph;
        let parent = search
            .parent(node)
            .expect("an expanded jump point has a parent");
        let came = (parent != node).then(|| graph.cell(parent));
        let mut best = Connection::NONE;
        search.sweep(graph.cell(node), came, |cell, cost| {
            let reached = graph.node(cell);
            let at = g + cost;
            if self.own.offer(reached, at, node)
                && let Some(line) = self.beside_lines.get(reached)
            {
                best.improve(Connection {
                    cost: at + line.g,
                    node: reached,
                });
            }
        });
        best
    }

    /// Backward: takes in the line of a jump point the forward side closed; the cheapest
    /// connection with the cells this side covered.
    pub fn take_line(&mut self, map: SharedMap<'_>, closed: ClosedNode) -> Connection {
        let graph = map.graph;
        let mut best = Connection::NONE;
        let mut beside = |node: NodeId, g: f64, own: &Reach| {
            if self.beside_lines.offer(node, g, closed.node)
                && let Some(covered) = own.get(node)
            {
                best.improve(Connection {
                    cost: g + covered.g,
                    node,
                });
            }
        };
        line(map, closed, |node, g| {
            beside(node, g, &self.own);
            for (next, cost) in graph.neighbours(node) {
                beside(next, g + cost, &self.own);
            }
        });
        best
    }

    /// This side's half path, from its root to the meeting cell `meet`, if it has one.
    pub fn half_to(
        &self,
        map: SharedMap<'_>,
        search: &Searcher,
        backward: bool,
        meet: NodeId,
    ) -> Option<Vec<NodeId>> {
        let graph = map.graph;
        if backward {
            let covered = self.own.get(meet)?;
            let mut path = search.path_to(covered.anchor)?;
            let mut cells = Vec::new();
            push_line(graph.cell(covered.anchor), graph.cell(meet), &mut cells);
            path.extend(cells.into_iter().map(|cell| graph.node(cell)));
            return Some(path);
        }
        // The line cell on or next to `meet` that reaches it cheapest.
        let on_line = |node: NodeId| self.own.get(node).map(|line| (line, node));
        let (line, from, step) = std::iter::once(on_line(meet).map(|(l, n)| (l, n, 0.0)))
            .chain(
                graph
                    .neighbours(meet)
                    .map(|(next, cost)| on_line(next).map(|(l, n)| (l, n, cost))),
            )
            .flatten()
            .min_by(|a, b| (a.0.g + a.2).total_cmp(&(b.0.g + b.2)))?;
        let mut path = search.path_to(line.anchor)?;
        let at = path.iter().rposition(|&node| node == from)?;
        path.truncate(at + 1);
        if step > 0.0 {
            path.push(meet);
        }
        Some(path)
    }
}

/// Calls `visit` with every cell of the line into the closed jump point of `closed` (from
/// its parent, which the line starts at) and its cost from the forward root.
fn line(map: SharedMap<'_>, closed: ClosedNode, mut visit: impl FnMut(NodeId, f64)) {
    let graph = map.graph;
    let (to, from) = (graph.cell(closed.node), graph.cell(closed.parent));
    let mut cells = vec![from];
    push_line(from, to, &mut cells);
    for cell in cells {
        visit(graph.node(cell), closed.g - octile(cell, to));
    }
}

/// The octile distance: the cost of the diagonal-first line between two cells.
fn octile(a: Cell, b: Cell) -> f64 {
    let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
    f64::from(dx.min(dy)) * std::f64::consts::SQRT_2 + f64::from(dx.abs_diff(dy))
}
