//! Jump point search (Harabor and Grastien, AAAI 2011 and ICAPS 2014), block-based, with the
//! intermediate diagonal jump points pruned: one search direction, driven step by step like
//! [`crate::Search`].
//!
//! JPS is A* restricted to the canonical paths of a uniform-cost 8-connected grid without
//! corner cutting (diagonal moves first, straight ones after, turns only where an obstacle
//! forces them). Only jump points enter the open list: the root, cells with a forced
//! neighbour, and the target. A node's successors are found by scanning from it: straight
//! scans in the directions its arrival allows, and diagonal rays that run both straight scans
//! at every step and add what they find as the node's own successors (the diagonal cells
//! themselves never enter the open list). Straight scans read 64 cells a word
//! ([`crate::bitgrid`]). Expanded jump points have optimal `g`, as in A*.
//!
//! Node ids are the padded ids of [`crate::Grid`], so paths, messages and checks are shared
//! with the A* engine. A path between two jump points is their diagonal-first line, which is
//! the way the scan went.

use crate::astar::{Outcome, Pruning, SearchSpec, Status};
use crate::bitgrid::{JumpMap, Stop};
use crate::g_buckets::GBuckets;
use crate::grid::{Cell, NodeId, padded_cell, padded_node};
use crate::heuristic::{Chebyshev, Estimate, Euclidean, Heuristic, Manhattan, Octile, Zero};
use crate::open_list::{Keyed, OpenEntry};
use crate::sparse_table::SparseTable;
use std::collections::BinaryHeap;

mod scan;
use scan::{Scan, axis_distances};

/// Improvements below this are floating-point noise (as in the A* engine).
const COST_EPS: f64 = 1e-9;

/// Where jump point search gets its jumps from: the word scans of a [`JumpMap`], or the jump
/// distances of a [`crate::JumpTable`] computed once for the map. Both give the same jumps.
pub trait Jumps {
    /// Whether a diagonal leg is always one step (the scans look at every cell of a ray);
    /// otherwise the ray also looks where it crosses the target's row or column.
    const EVERY_CELL: bool;

    fn width(&self) -> u32;

    fn height(&self) -> u32;

    /// Whether `(x, y)` is free; coordinates one step outside the map are blocked.
    fn is_free(&self, x: u32, y: u32) -> bool;

    /// The straight scan from the free cell `(x, y)` along `(DX, DY)` (one of them 0): its
    /// `at` is along the scanned axis.
    fn straight<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> Stop;

    /// How far the diagonal ray from the free cell `(x, y)` along `(DX, DY)` goes before a
    /// cell that needs a look.
    fn diagonal<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> Leg;
}

/// A stretch of a diagonal ray.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Leg {
    /// Diagonal moves allowed from the leg's first cell, none of whose cells (but maybe the
    /// last) has a straight scan that ends at a jump point.
    pub steps: u32,
    /// Whether the straight scans from the leg's last cell may end at jump points; when not,
    /// the ray ends there.
    pub look: bool,
}

impl Jumps for JumpMap {
    const EVERY_CELL: bool = true;

    fn width(&self) -> u32 {
        JumpMap::width(self)
    }

    fn height(&self) -> u32 {
        JumpMap::height(self)
    }

    #[inline(always)]
    fn is_free(&self, x: u32, y: u32) -> bool {
        JumpMap::is_free(self, x, y)
    }

    #[inline(always)]
    fn straight<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> Stop {
        match (DX, DY) {
            (1, 0) => self.east(x, y),
            (-1, 0) => self.west(x, y),
            (0, 1) => self.south(x, y),
            _ => self.north(x, y),
        }
    }

    /// One step, if the move is allowed: the scans look at every cell.
    #[inline(always)]
    fn diagonal<const DX: i32, const DY: i32>(&self, x: u32, y: u32) -> Leg {
        let open = self.diagonal_open::<DX, DY>(x, y);
        Leg {
            steps: u32::from(open),
            look: open,
        }
    }
}

/// A step along each axis: -1, 0 or 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Heading {
    dx: i32,
    dy: i32,
}

#[derive(Debug, Clone, Copy)]
struct Query {
    target: NodeId,
    target_cell: Cell,
    heuristic: Heuristic,
    track_gmin: bool,
    record_closed: bool,
}

/// One jump point search direction, reusable across queries.
#[derive(Debug, Default)]
pub struct Jps {
    /// The state of the jump points reached: few, scattered, so hashed.
    table: SparseTable,
    /// Jump points are few, and a jump can raise `f` by far more than the A* engine's ring
    /// of buckets covers: one binary heap.
    open: BinaryHeap<OpenEntry>,
    open_by_g: GBuckets,
    stride: u32,
    query: Option<Query>,
    status: Option<Status>,
    expansions: u64,
    closed_log: Vec<NodeId>,
    pruned_log: Vec<NodeId>,
    /// Jump points with `f` at or above this are closed unexpanded.
    bound: f64,
    pruned: u64,
}

impl Jps {
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts a new query on `map`, whose free cells must be those of the root's terrain.
    /// The same map must be passed to every later call.
    ///
    /// # Panics
    /// If `root` or `target` lies outside the map.
    pub fn begin(&mut self, map: &impl Jumps, spec: SearchSpec) {
        let (width, height) = (map.width(), map.height());
        assert!(spec.root.x < width && spec.root.y < height);
        assert!(spec.target.x < width && spec.target.y < height);
        self.stride = width + 2;
        self.table.begin();
        self.open.clear();
        self.open_by_g.clear();
        self.closed_log.clear();
        self.pruned_log.clear();
        self.bound = f64::INFINITY;
        self.pruned = 0;
        self.expansions = 0;
        let root = padded_node(self.stride, spec.root);
        let query = Query {
            target: padded_node(self.stride, spec.target),
            target_cell: spec.target,
            heuristic: spec.heuristic,
            track_gmin: spec.track_gmin,
            record_closed: spec.record_closed,
        };
        self.query = Some(query);
        self.table.open(root, 0.0, root);
        let h = self.h(spec.root);
        self.open.push(OpenEntry::new(h, 0.0, root));
        if query.track_gmin {
            self.open_by_g.add(0.0);
        }
        self.status = Some(Status::Searching);
    }

    /// Expands up to `budget` jump points and says where the search stands.
    pub fn expand(&mut self, map: &impl Jumps, budget: u64) -> Status {
        let query = self.query.expect("expand called before begin");
        if self.status != Some(Status::Searching) {
            return self.status();
        }
        let status = match query.heuristic {
            Heuristic::Octile => self.expand_with::<Octile>(map, budget),
            Heuristic::Euclidean => self.expand_with::<Euclidean>(map, budget),
            Heuristic::Chebyshev => self.expand_with::<Chebyshev>(map, budget),
            Heuristic::Manhattan => self.expand_with::<Manhattan>(map, budget),
            Heuristic::Zero => self.expand_with::<Zero>(map, budget),
        };
        self.status = Some(status);
        status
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

    /// A lower bound on the smallest `g` on the open list.
    ///
    /// # Panics
    /// If the query was started without `track_gmin`.
    pub fn gmin(&mut self) -> Option<f64> {
        assert!(
            self.query.is_some_and(|q| q.track_gmin),
            "gmin needs track_gmin"
        );
        self.open_by_g.min()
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

    /// [`Jps::path_to`] as cells, in one allocation.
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

    fn cell(&self, node: NodeId) -> Cell {
        padded_cell(self.stride, node)
    }

    fn h(&self, cell: Cell) -> f64 {
        let query = self.query.expect("query begun");
        let (dx, dy) = axis_distances(cell, query.target_cell);
        query.heuristic.estimate(dx, dy)
    }

    fn expand_with<H: Estimate>(&mut self, map: &impl Jumps, budget: u64) -> Status {
        let query = self.query.expect("query begun");
        let mut done = 0u64;
        while done < budget {
            let Some(top) = self.open.pop() else {
                return Status::Exhausted;
            };
            let node = top.node;
            // Outdated: the node was expanded since, or improved and pushed again.
            let Some((g, parent)) = self.table.close_if(node, |g| top.has_g(g)) else {
                continue;
            };
            if query.track_gmin {
                self.open_by_g.remove(g);
            }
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
            let mut scan = Scan::<_, H> {
                map,
                search: self,
                query,
                parent: node,
                f: top.f(),
                target_settled: false,
                _heuristic: std::marker::PhantomData,
            };
            scan.successors(parent, g);
        }
        Status::Searching
    }

    /// Offers `node` at cost `g` through `parent`.
    #[inline]
    fn relax<H: Estimate>(&mut self, query: &Query, cell: Cell, g: f64, parent: NodeId) {
        let node = padded_node(self.stride, cell);
        let Some(replaced) = self.table.improve(node, g, parent, COST_EPS) else {
            return;
        };
        if query.track_gmin {
            if let Some((old, true)) = replaced {
                self.open_by_g.remove(old);
            }
            self.open_by_g.add(g);
        }
        let (dx, dy) = axis_distances(cell, query.target_cell);
        self.open
            .push(OpenEntry::new(g + H::estimate(dx, dy), g, node));
    }
}

/// Appends the cells after `from` up to `to` along their diagonal-first line: the diagonal
/// moves, then the straight ones.
pub(crate) fn push_line(from: Cell, to: Cell, cells: &mut Vec<Cell>) {
    let step = |a: u32, b: u32| if b >= a { 1i64 } else { -1 };
    let (sx, sy) = (step(from.x, to.x), step(from.y, to.y));
    let (dx, dy) = (from.x.abs_diff(to.x), from.y.abs_diff(to.y));
    let diagonal = dx.min(dy);
    let at = |x: i64, y: i64| Cell::new(x as u32, y as u32);
    let (x0, y0) = (i64::from(from.x), i64::from(from.y));
    cells.extend((1..=i64::from(diagonal)).map(|i| at(x0 + i * sx, y0 + i * sy)));
    let (x1, y1) = (x0 + i64::from(diagonal) * sx, y0 + i64::from(diagonal) * sy);
    if dx > dy {
        cells.extend((1..=i64::from(dx - diagonal)).map(|i| at(x1 + i * sx, y1)));
    } else {
        cells.extend((1..=i64::from(dy - diagonal)).map(|i| at(x1, y1 + i * sy)));
    }
}

/// Jump point search from `start` to `goal` on `map`, reusing `search`.
pub fn jps(
    search: &mut Jps,
    map: &impl Jumps,
    start: Cell,
    goal: Cell,
    heuristic: Heuristic,
) -> Outcome {
    jps_within(search, map, start, goal, heuristic, u64::MAX)
        .expect("a search without a limit finishes")
}

/// [`jps`] that gives up (`None`) once it has expanded `limit` jump points without
/// finishing.
pub fn jps_within(
    search: &mut Jps,
    map: &impl Jumps,
    start: Cell,
    goal: Cell,
    heuristic: Heuristic,
    limit: u64,
) -> Option<Outcome> {
    search.begin(map, SearchSpec::one_way(start, goal, heuristic));
    jps_resume(search, map, goal, limit)
}

/// Goes on with the query to `goal` that [`jps_within`] gave up on, for at most `limit` more
/// jump points; `map` is the one it ran on.
pub fn jps_resume(search: &mut Jps, map: &impl Jumps, goal: Cell, limit: u64) -> Option<Outcome> {
    let status = search.expand(map, limit);
    let goal = padded_node(map.width() + 2, goal);
    let path_to_goal = || {
        let cells = search.cells_to(goal).expect("a reached goal has a path");
        (cells, search.g(goal).expect("a reached goal has a cost"))
    };
    Outcome::finished(status, path_to_goal, search.expansions())
}
