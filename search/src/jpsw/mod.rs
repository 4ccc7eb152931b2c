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

use crate::astar::{Outcome, SearchSpec, Status};
use crate::grid::{Cell, NodeId, padded_node};
use crate::heuristic::{Chebyshev, Estimate, Euclidean, Heuristic, Manhattan, Octile, Zero};
use crate::jump_frontier::{Frontier, Popped, axis_distances};
use crate::node_table::NodeTable;
use neighbourhood::{Neighbourhoods, all_moves};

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
    /// The query's [`Jpsw::generation`] when `prospective` was set.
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
}

/// The node being expanded: what its jumps reach is its successor.
#[derive(Debug, Clone, Copy)]
struct Expanding {
    node: NodeId,
    g: f64,
}

/// One weighted jump point search direction, reusable across queries and maps: its
/// [`Frontier`] (which it dereferences to, as [`crate::Jps`] does) and the offers and
/// neighbourhoods that lead on from its nodes.
#[derive(Debug, Default)]
pub struct Jpsw {
    /// In inflation bands it reaches every cell: one entry a node.
    frontier: Frontier<NodeTable>,
    /// Per padded node, the offers of this query (those of older ones have another stamp).
    offers: Vec<Offer>,
    /// This query's stamp of the offers.
    generation: u32,
    neighbourhoods: Neighbourhoods,
    query: Option<Query>,
}

impl std::ops::Deref for Jpsw {
    type Target = Frontier<NodeTable>;

    fn deref(&self) -> &Self::Target {
        &self.frontier
    }
}

impl std::ops::DerefMut for Jpsw {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.frontier
    }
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
        let stride = cells.stride();
        self.generation = self.generation.wrapping_add(1);
        if self.offers.len() != cells.node_count() || self.generation == 0 {
            self.offers = bytemuck::zeroed_vec(cells.node_count());
            self.generation = 1;
        }
        self.neighbourhoods.use_cells(cells);
        let (root, target) = (
            padded_node(stride, spec.root),
            padded_node(stride, spec.target),
        );
        let query = Query {
            root,
            target,
            target_cell: spec.target,
            heuristic: spec.heuristic,
        };
        self.query = Some(query);
        let (dx, dy) = axis_distances(spec.root, spec.target);
        let h = query.heuristic.estimate(dx, dy);
        let map = (stride, cells.node_count());
        (self.frontier).begin(map, (root, target), h, spec.record_closed);
        let successors = all_moves(&cells.labels_around(root));
        self.offers[root as usize].successors = successors;
        self.prospect(root, 0.0, true);
        self.offer_neighbours(cells, root, 0.0, successors);
    }

    /// Expands up to `budget` nodes and says where the search stands.
    pub fn expand(&mut self, cells: &CostCells, budget: u64) -> Status {
        let query = self.query.expect("expand called before begin");
        if !self.frontier.is_searching() {
            return self.status();
        }
        let status = match query.heuristic {
            Heuristic::Octile => self.expand_with::<Octile>(cells, budget),
            Heuristic::Euclidean => self.expand_with::<Euclidean>(cells, budget),
            Heuristic::Chebyshev => self.expand_with::<Chebyshev>(cells, budget),
            Heuristic::Manhattan => self.expand_with::<Manhattan>(cells, budget),
            Heuristic::Zero => self.expand_with::<Zero>(cells, budget),
        };
        self.frontier.set_status(status);
        status
    }

    fn expand_with<H: Estimate>(&mut self, cells: &CostCells, budget: u64) -> Status {
        let query = self.query.expect("query begun");
        for _ in 0..budget {
            match self.frontier.pop() {
                Popped::Expand { node, g, .. } => {
                    self.lead_on::<H>(cells, &query, Expanding { node, g });
                }
                Popped::Reached => return Status::Reached,
                Popped::Exhausted => return Status::Exhausted,
            }
        }
        Status::Searching
    }

    /// Jumps from the expanded node wherever it leads on and its offer is still the best.
    fn lead_on<H: Estimate>(&mut self, cells: &CostCells, query: &Query, from: Expanding) {
        let Expanding { node, g } = from;
        let mut successors = self.offers[node as usize].successors;
        for d in STRAIGHT {
            if successors & 1 << d == 0 {
                continue;
            }
            let (best, _) = self.offered(cells.step(node, d), g + cells.move_cost(node, d));
            if best {
                self.jump_straight::<H>(cells, query, from, node, d, 0.0);
            } else {
                successors &= !(1 << d);
            }
        }
        for (d, parts) in DIAGONAL {
            if successors & 1 << d == 0 {
                continue;
            }
            let (best, straight) = self.offered(cells.step(node, d), g + cells.move_cost(node, d));
            if best && !straight {
                self.jump_diagonal::<H>(cells, query, from, d, parts, successors);
            }
        }
    }

    /// Whether `g` is still the best offer to `node`, and whether a straight move made it.
    fn offered(&self, node: NodeId, g: f64) -> (bool, bool) {
        let offer = self.offers[node as usize];
        match offer.stamp == self.generation {
            true => (same(offer.prospective, g), offer.straight),
            false => (true, false),
        }
    }

    /// The straight jump in direction `d` from `at` (the expanded node, or a cell of one of
    /// its diagonal rays `spent` further): to the first cell that is not uniform, or the
    /// target on the way.
    fn jump_straight<H: Estimate>(
        &mut self,
        cells: &CostCells,
        query: &Query,
        from: Expanding,
        at: NodeId,
        d: usize,
        spent: f64,
    ) {
        let run = cells.run(at, d);
        let moves = target_on_ray(cells, query, at, d, run).unwrap_or(run);
        let first = cells.step(at, d);
        let cost = if cells.is_uniform(first) {
            f64::from(moves) * cells.factor(first)
        } else {
            cells.move_cost(at, d)
        };
        let end = cells.steps(at, d, moves);
        if end == query.target || self.neighbourhoods.at(cells, end, d) != 0 {
            self.reach::<H>(cells, query, end, d, from.g + spent + cost, from.node);
        }
    }

    /// The diagonal ray from the expanded node in direction `d`: across uniform cells,
    /// scanning from each along the straight `parts` that `successors` keeps, to the first
    /// cell that is not uniform or the target, which it generates.
    fn jump_diagonal<H: Estimate>(
        &mut self,
        cells: &CostCells,
        query: &Query,
        from: Expanding,
        d: usize,
        parts: [usize; 2],
        successors: u8,
    ) {
        let mut spent = cells.move_cost(from.node, d);
        let mut at = cells.step(from.node, d);
        while at != query.target && cells.is_uniform(at) {
            for part in parts {
                if successors & 1 << part != 0 {
                    self.jump_straight::<H>(cells, query, from, at, part, spent);
                }
            }
            spent += cells.move_cost(at, d);
            at = cells.step(at, d);
        }
        self.reach::<H>(cells, query, at, d, from.g + spent, from.node);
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
        if let Some(old) = self.frontier.table().g(node) {
            if !below(g, old) {
                if same(g, old) && node != query.root {
                    let these = self.neighbourhoods.at(cells, node, d);
                    let offer = &mut self.offers[node as usize];
                    offer.successors &= these;
                    offer.straight |= straight && same(offer.prospective, g);
                }
                return;
            }
            if self.frontier.is_closed(node) {
                return; // final already: a cheaper way is rounding
            }
        }
        let successors = self.neighbourhoods.at(cells, node, d);
        self.offers[node as usize].successors = successors;
        self.prospect(node, g, straight);
        self.offer_neighbours(cells, node, g, successors);
        let (dx, dy) = axis_distances(self.frontier.cell(node), query.target_cell);
        self.frontier.push(node, g, parent, g + H::estimate(dx, dy));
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
        let generation = self.generation;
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

/// How many moves from `at` in direction `d` the query's target lies, if within `run`.
fn target_on_ray(cells: &CostCells, query: &Query, at: NodeId, d: usize, run: u32) -> Option<u32> {
    let stride = cells.stride();
    let (x, y) = (at % stride, at / stride);
    let (tx, ty) = (query.target % stride, query.target / stride);
    let ahead = match d {
        0 => (x == tx && ty < y).then(|| y - ty),
        1 => (y == ty && tx > x).then(|| tx - x),
        2 => (x == tx && ty > y).then(|| ty - y),
        _ => (y == ty && tx < x).then(|| x - tx),
    };
    ahead.filter(|&moves| moves <= run)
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
    search.outcome(status, goal)
}
