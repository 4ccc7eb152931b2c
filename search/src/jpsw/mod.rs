//! Weighted jump point search (JPSW: Carlson, Moghadam, Harabor, Stuckey and Ebrahimi,
//! "Optimal Pathfinding on Weighted Grid Maps", AAAI 2023): jump point search on cells of
//! many costs, optimal on the move costs of [`crate::costs`] (a straight move the mean of its
//! two cells, a diagonal sqrt 2 times the mean of its 2 x 2 block).
//!
//! Where a cell's 3 x 3 neighbourhood is free and of one cost (*uniform*, [`CostCells`]), every
//! move around it costs its length times one factor, so jump point search's pruning holds:
//! jumps cross uniform cells without stopping, straight ones as word scans. At the first cell
//! that is not uniform a jump ends, and that cell leads on to the neighbours a search of its
//! neighbourhood from the cell it was entered from reaches cheapest through it
//! ([`neighbourhood`]); a straight jump whose end leads nowhere is dropped. Two more prunings
//! of JPSW keep the search from going where another is cheaper: each generated node offers its
//! neighbours a *prospective* g, and a node goes on in a direction only while its offer to the
//! neighbour there is the best (a dropped straight direction is also not scanned from its
//! diagonal rays); a diagonal is not taken into a neighbour offered the same g by a straight
//! move. A node reached again at the same g leads on only where both arrivals do.
//!
//! Node ids are the padded grid's, as in the other engines; a path between two nodes is their
//! diagonal-first line, the way the jump went. The argument that the search is optimal is in
//! ARCHITECTURE.md ("Weighted jump point search").

mod cells;
mod neighbourhood;

pub use cells::CostCells;

use crate::astar::{Outcome, Pruning, SearchSpec, Status};
use crate::grid::{Cell, NodeId, padded_cell, padded_node};
use crate::heuristic::{Chebyshev, Estimate, Euclidean, Heuristic, Manhattan, Octile, Zero};
use crate::jps::push_line;
use crate::node_table::NodeTable;
use crate::open_list::{Keyed, OpenEntry};
use neighbourhood::{Neighbourhoods, all_moves};
use std::collections::BinaryHeap;

/// The straight directions ([`crate::moves::DELTAS`] indices), then the diagonals with their
/// two straight parts.
const STRAIGHT: [usize; 4] = [0, 3, 1, 2];
const DIAGONAL: [(usize, [usize; 2]); 4] = [(7, [0, 3]), (4, [0, 1]), (6, [2, 3]), (5, [2, 1])];

/// Whether two costs are the same, within the rounding of sums along long paths.
#[inline(always)]
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-10 * a.abs().max(1.0)
}

/// Whether `a` is below `b` by more than rounding.
#[inline(always)]
fn below(a: f64, b: f64) -> bool {
    a < b && !same(a, b)
}

/// What a generated node knows beyond its g: the best g offered to it, whether a straight
/// move offered that, and (for nodes generated in this query) where it leads on.
#[derive(Debug, Clone, Copy, Default, bytemuck::Zeroable)]
struct Offer {
    prospective: f64,
    /// The query's generation when `prospective` was set.
    stamp: u32,
    straight: bool,
    successors: u8,
}

#[derive(Debug, Clone, Copy)]
struct Query {
    root: NodeId,
    target: NodeId,
    target_cell: Cell,
    heuristic: Heuristic,
    record_closed: bool,
}

/// One weighted jump point search direction, reusable across queries and maps.
#[derive(Debug, Default)]
pub struct Jpsw {
    table: NodeTable,
    offers: Vec<Offer>,
    open: BinaryHeap<OpenEntry>,
    neighbourhoods: Neighbourhoods,
    stride: u32,
    query: Option<Query>,
    status: Option<Status>,
    expansions: u64,
    closed_log: Vec<NodeId>,
    pruned_log: Vec<NodeId>,
    /// Nodes with `f` at or above this are closed unexpanded.
    bound: f64,
    pruned: u64,
}

impl Jpsw {
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts a new query on `cells`; the same cells must be passed to every later call.
    ///
    /// # Panics
    /// If `root` or `target` lies outside the map.
    pub fn begin(&mut self, cells: &CostCells, spec: SearchSpec) {
        assert!(spec.root.x < cells.width() && spec.root.y < cells.height());
        assert!(spec.target.x < cells.width() && spec.target.y < cells.height());
        self.stride = cells.stride();
        let nodes = self.stride as usize * (cells.height() as usize + 2);
        self.table.begin(nodes);
        if self.offers.len() != nodes || self.table.generation == 1 {
            self.offers = bytemuck::zeroed_vec(nodes);
        }
        self.neighbourhoods.use_cells(cells);
        self.open.clear();
        self.closed_log.clear();
        self.pruned_log.clear();
        self.bound = f64::INFINITY;
        self.pruned = 0;
        self.expansions = 0;
        let root = padded_node(self.stride, spec.root);
        let query = Query {
            root,
            target: padded_node(self.stride, spec.target),
            target_cell: spec.target,
            heuristic: spec.heuristic,
            record_closed: spec.record_closed,
        };
        self.query = Some(query);
        self.status = Some(Status::Searching);
        self.table.open(root, 0.0, root);
        let successors = all_moves(&cells.labels_around(root));
        self.offers[root as usize].successors = successors;
        self.prospect(root, 0.0, true);
        self.offer_neighbours(cells, root, 0.0, successors);
        let (dx, dy) = axis_distances(spec.root, spec.target);
        let h = query.heuristic.estimate(dx, dy);
        self.open.push(OpenEntry::new(h, 0.0, root));
    }

    /// Expands up to `budget` nodes and says where the search stands.
    pub fn expand(&mut self, cells: &CostCells, budget: u64) -> Status {
        let query = self.query.expect("expand called before begin");
        if self.status != Some(Status::Searching) {
            return self.status();
        }
        let status = match query.heuristic {
            Heuristic::Octile => self.expand_with::<Octile>(cells, budget),
            Heuristic::Euclidean => self.expand_with::<Euclidean>(cells, budget),
            Heuristic::Chebyshev => self.expand_with::<Chebyshev>(cells, budget),
            Heuristic::Manhattan => self.expand_with::<Manhattan>(cells, budget),
            Heuristic::Zero => self.expand_with::<Zero>(cells, budget),
        };
        self.status = Some(status);
        status
    }

    pub fn status(&self) -> Status {
        self.status.unwrap_or(Status::Searching)
    }

    /// Nodes expanded in this query.
    pub fn expansions(&self) -> u64 {
        self.expansions
    }

    /// Cost from the root to the node `node`, if this query has generated it.
    pub fn g(&self, node: NodeId) -> Option<f64> {
        self.table.g(node)
    }

    /// The node `node` was reached from (the root is its own parent).
    pub fn parent(&self, node: NodeId) -> Option<NodeId> {
        self.table.parent(node)
    }

    /// Whether `node` has been expanded (or pruned) in this query.
    pub fn is_closed(&self, node: NodeId) -> bool {
        self.table.is_closed(node)
    }

    /// Moves the nodes expanded since the last call (and the target, once reached) into
    /// `into`. Nothing unless the spec set `record_closed`.
    pub fn take_closed(&mut self, into: &mut Vec<NodeId>) {
        into.append(&mut self.closed_log);
    }

    /// Moves the nodes pruned since the last call into `into`.
    pub fn take_pruned(&mut self, into: &mut Vec<NodeId>) {
        into.append(&mut self.pruned_log);
    }

    /// Nodes closed unexpanded by the bound, in this query.
    pub fn pruned(&self) -> u64 {
        self.pruned
    }

    /// Prunes with the cost of the best connection known (as [`crate::Jps::set_pruning`]).
    pub fn set_pruning(&mut self, pruning: Option<Pruning>) {
        self.bound = pruning.map_or(f64::INFINITY, |p| p.best);
    }

    /// Smallest `f` on the open list (within [`crate::astar::F_TOLERANCE`]), or `None`.
    pub fn fmin(&mut self) -> Option<f64> {
        while let Some(&top) = self.open.peek() {
            let node = top.node;
            if self.table.is_open(node) && top.has_g(self.table.nodes[node as usize].g) {
                return Some(top.f());
            }
            self.open.pop();
        }
        None
    }

    /// Every cell from the root to `node`, if the query has reached it.
    pub fn path_to(&self, node: NodeId) -> Option<Vec<NodeId>> {
        let cells = self.cells_to(node)?;
        Some(
            cells
                .into_iter()
                .map(|c| padded_node(self.stride, c))
                .collect(),
        )
    }

    /// [`Jpsw::path_to`] as cells.
    pub fn cells_to(&self, node: NodeId) -> Option<Vec<Cell>> {
        let corners: Vec<Cell> = (self.table.path_to(node)?.iter())
            .map(|&n| padded_cell(self.stride, n))
            .collect();
        let mut cells = vec![corners[0]];
        for leg in corners.windows(2) {
            push_line(leg[0], leg[1], &mut cells);
        }
        Some(cells)
    }

    fn expand_with<H: Estimate>(&mut self, cells: &CostCells, budget: u64) -> Status {
        let query = self.query.expect("query begun");
        let mut done = 0u64;
        while done < budget {
            let Some(top) = self.open.pop() else {
                return Status::Exhausted;
            };
            let node = top.node;
            let state = self.table.nodes[node as usize];
            // Outdated: expanded since, or improved and pushed again.
            if state.stamp != self.table.open_stamp() || !top.has_g(state.g) {
                continue;
            }
            self.table.nodes[node as usize].stamp = self.table.closed_stamp();
            if node == query.target {
                if query.record_closed {
                    self.closed_log.push(node);
                }
                return Status::Reached;
            }
            if top.f() >= self.bound {
                self.pruned += 1;
                self.pruned_log.push(node);
                continue;
            }
            if query.record_closed {
                self.closed_log.push(node);
            }
            done += 1;
            self.expansions += 1;
            self.lead_on::<H>(cells, &query, node, state.g);
        }
        Status::Searching
    }

    /// Jumps from the expanded node `node` of cost `g` wherever it leads on and its offer is
    /// still the best.
    fn lead_on<H: Estimate>(&mut self, cells: &CostCells, query: &Query, node: NodeId, g: f64) {
        let mut successors = self.offers[node as usize].successors;
        for d in STRAIGHT {
            if successors & 1 << d == 0 {
                continue;
            }
            let first = cells.step(node, d);
            if self.is_best_offer(first, g + cells.move_cost(node, d)) {
                self.jump_straight::<H>(cells, query, node, g, node, d, 0.0);
            } else {
                successors &= !(1 << d);
            }
        }
        for (d, parts) in DIAGONAL {
            if successors & 1 << d == 0 {
                continue;
            }
            let first = cells.step(node, d);
            let offer = self.offers[first as usize];
            if self.is_best_offer(first, g + cells.move_cost(node, d)) && !offer.straight {
                self.jump_diagonal::<H>(cells, query, node, g, d, parts, successors);
            }
        }
    }

    fn is_best_offer(&self, node: NodeId, g: f64) -> bool {
        let offer = self.offers[node as usize];
        offer.stamp != self.table.generation || same(offer.prospective, g)
    }

    /// The straight jump from `from` (the expanded node `parent` of cost `g`, or a cell of one
    /// of its diagonal rays `spent` further) in direction `d`: to the first cell that is not
    /// uniform, or the target on the way.
    #[allow(clippy::too_many_arguments)]
    fn jump_straight<H: Estimate>(
        &mut self,
        cells: &CostCells,
        query: &Query,
        parent: NodeId,
        g: f64,
        from: NodeId,
        d: usize,
        spent: f64,
    ) {
        let run = cells.run(from, d);
        let moves = self.target_on_ray(from, d, run).unwrap_or(run);
        let first = cells.step(from, d);
        let cost = if cells.is_uniform(first) {
            f64::from(moves) * cells.factor(first)
        } else {
            cells.move_cost(from, d)
        };
        let end = cells.steps(from, d, moves);
        if end == query.target || self.leads_on(cells, end, d) {
            self.reach::<H>(cells, query, end, d, g + spent + cost, parent);
        }
    }

    /// Whether `node`, entered by a move in direction `d`, leads on anywhere.
    fn leads_on(&mut self, cells: &CostCells, node: NodeId, d: usize) -> bool {
        self.neighbourhoods.at(cells, node, d) != 0
    }

    /// How many moves from `from` in direction `d` the target lies, if within `run`.
    fn target_on_ray(&self, from: NodeId, d: usize, run: u32) -> Option<u32> {
        let query = self.query.expect("query begun");
        let (at, target) = (
            padded_cell(self.stride, from),
            padded_cell(self.stride, query.target),
        );
        let ahead = match d {
            0 => (at.x == target.x && target.y < at.y).then(|| at.y - target.y),
            1 => (at.y == target.y && target.x > at.x).then(|| target.x - at.x),
            2 => (at.x == target.x && target.y > at.y).then(|| target.y - at.y),
            _ => (at.y == target.y && target.x < at.x).then(|| at.x - target.x),
        };
        ahead.filter(|&moves| moves <= run)
    }

    /// The diagonal ray from the expanded node `parent` of cost `g` in direction `d`: across
    /// uniform cells, scanning from each along the straight `parts` that `successors` keeps,
    /// to the first cell that is not uniform or the target, which it generates.
    #[allow(clippy::too_many_arguments)]
    fn jump_diagonal<H: Estimate>(
        &mut self,
        cells: &CostCells,
        query: &Query,
        parent: NodeId,
        g: f64,
        d: usize,
        parts: [usize; 2],
        successors: u8,
    ) {
        let mut spent = cells.move_cost(parent, d);
        let mut at = cells.step(parent, d);
        while at != query.target && cells.is_uniform(at) {
            for part in parts {
                if successors & 1 << part != 0 {
                    self.jump_straight::<H>(cells, query, parent, g, at, part, spent);
                }
            }
            spent += cells.move_cost(at, d);
            at = cells.step(at, d);
        }
        self.reach::<H>(cells, query, at, d, g + spent, parent);
    }

    /// Generates `node`, entered by a move in direction `d`, at cost `g` through `parent`.
    fn reach<H: Estimate>(
        &mut self,
        cells: &CostCells,
        query: &Query,
        node: NodeId,
        d: usize,
        g: f64,
        parent: NodeId,
    ) {
        let straight = d < 4;
        let state = self.table.nodes[node as usize];
        let generated = state.stamp >> 1 == self.table.generation;
        if generated && !below(g, state.g) {
            if same(g, state.g) && node != query.root {
                let these = self.neighbourhoods.at(cells, node, d);
                let offer = &mut self.offers[node as usize];
                offer.successors &= these;
                offer.straight |= straight && same(offer.prospective, g);
            }
            return;
        }
        if state.stamp == self.table.closed_stamp() {
            return; // final already: a cheaper way is rounding
        }
        let successors = self.neighbourhoods.at(cells, node, d);
        self.offers[node as usize].successors = successors;
        self.prospect(node, g, straight);
        self.offer_neighbours(cells, node, g, successors);
        self.table.open(node, g, parent);
        let (dx, dy) = axis_distances(padded_cell(self.stride, node), query.target_cell);
        self.open
            .push(OpenEntry::new(g + H::estimate(dx, dy), g, node));
    }

    /// Offers each neighbour `node` leads on to the cost of the move there.
    fn offer_neighbours(&mut self, cells: &CostCells, node: NodeId, g: f64, successors: u8) {
        for d in 0..8 {
            if successors & 1 << d != 0 {
                let cost = cells.move_cost(node, d);
                self.prospect(cells.step(node, d), g + cost, d < 4);
            }
        }
    }

    /// Offers `node` the cost `g`, by a straight move or not.
    fn prospect(&mut self, node: NodeId, g: f64, straight: bool) {
        let generation = self.table.generation;
        let offer = &mut self.offers[node as usize];
        if offer.stamp != generation || below(g, offer.prospective) {
            offer.prospective = g;
            offer.stamp = generation;
            offer.straight = straight;
        } else if same(g, offer.prospective) {
            offer.straight |= straight;
        }
    }
}

/// Absolute differences of two cells' coordinates, padded or not.
fn axis_distances(a: Cell, b: Cell) -> (f64, f64) {
    (f64::from(a.x.abs_diff(b.x)), f64::from(a.y.abs_diff(b.y)))
}

/// Weighted jump point search from `start` to `goal` on `cells`, reusing `search`, giving up
/// (`None`) after `limit` expansions.
pub fn jpsw_within(
    search: &mut Jpsw,
    cells: &CostCells,
    start: Cell,
    goal: Cell,
    heuristic: Heuristic,
    limit: u64,
) -> Option<Outcome> {
    search.begin(cells, SearchSpec::one_way(start, goal, heuristic));
    jpsw_resume(search, cells, goal, limit)
}

/// Goes on with the query to `goal` that [`jpsw_within`] gave up on, for at most `limit` more
/// expansions, on the cells it ran on.
pub fn jpsw_resume(
    search: &mut Jpsw,
    cells: &CostCells,
    goal: Cell,
    limit: u64,
) -> Option<Outcome> {
    let status = search.expand(cells, limit);
    let goal = padded_node(cells.stride(), goal);
    let path_to_goal = || {
        let path = search.cells_to(goal).expect("a reached goal has a path");
        (path, search.g(goal).expect("a reached goal has a cost"))
    };
    Outcome::finished(status, path_to_goal, search.expansions())
}
