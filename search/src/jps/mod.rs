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

use crate::astar::{Outcome, SearchSpec, Status};
use crate::bitgrid::{JumpMap, Stop};
use crate::grid::{Cell, NodeId, padded_node};
use crate::heuristic::{Chebyshev, Estimate, Euclidean, Heuristic, Manhattan, Octile, Zero};
use crate::jump_frontier::{Frontier, Popped, axis_distances};
use crate::sparse_table::SparseTable;

mod scan;
mod sweep;
use scan::Scan;
pub use sweep::{Stretch, sweep};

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
    target_cell: Cell,
    heuristic: Heuristic,
}

/// One jump point search direction, reusable across queries: its [`Frontier`] (which it
/// dereferences to: the costs, paths, logs and bound of the jump points reached) and the
/// scans that lead on from them.
#[derive(Debug, Default)]
pub struct Jps {
    /// Jump points are few and scattered: hashed.
    frontier: Frontier<SparseTable>,
    query: Option<Query>,
}

impl std::ops::Deref for Jps {
    type Target = Frontier<SparseTable>;

    fn deref(&self) -> &Self::Target {
        &self.frontier
    }
}

impl std::ops::DerefMut for Jps {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.frontier
    }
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
        let stride = width + 2;
        let query = Query {
            target_cell: spec.target,
            heuristic: spec.heuristic,
        };
        self.query = Some(query);
        let ends = (
            padded_node(stride, spec.root),
            padded_node(stride, spec.target),
        );
        let (dx, dy) = axis_distances(spec.root, spec.target);
        let h = query.heuristic.estimate(dx, dy);
        let nodes = stride as usize * (height as usize + 2);
        self.frontier
            .begin((stride, nodes), ends, h, spec.record_closed);
    }

    /// Expands up to `budget` jump points and says where the search stands.
    pub fn expand(&mut self, map: &impl Jumps, budget: u64) -> Status {
        let query = self.query.expect("expand called before begin");
        if !self.frontier.is_searching() {
            return self.status();
        }
        let status = match query.heuristic {
            Heuristic::Octile => self.expand_with::<Octile>(map, budget),
            Heuristic::Euclidean => self.expand_with::<Euclidean>(map, budget),
            Heuristic::Chebyshev => self.expand_with::<Chebyshev>(map, budget),
            Heuristic::Manhattan => self.expand_with::<Manhattan>(map, budget),
            Heuristic::Zero => self.expand_with::<Zero>(map, budget),
        };
        self.frontier.set_status(status);
        status
    }

    fn expand_with<H: Estimate>(&mut self, map: &impl Jumps, budget: u64) -> Status {
        let query = self.query.expect("query begun");
        for _ in 0..budget {
            let (node, g, parent, f) = match self.frontier.pop() {
                Popped::Expand { node, g, parent, f } => (node, g, parent, f),
                Popped::Reached => return Status::Reached,
                Popped::Exhausted => return Status::Exhausted,
            };
            let mut scan = Scan::<_, H> {
                map,
                search: self,
                query,
                parent: node,
                f,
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
        let node = padded_node(self.frontier.stride(), cell);
        let (dx, dy) = axis_distances(cell, query.target_cell);
        let f = g + H::estimate(dx, dy);
        self.frontier.improve(node, g, parent, f, COST_EPS);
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
    search.outcome(status, goal)
}
