//! The search core: the occupancy grid and its move rules, heuristics, and the step-by-step
//! A* engine with what a bidirectional worker needs from it (closed-node logs, NBA* pruning,
//! the mirror of the other side's g values). Plain computation: no files, no processes.
//!
//! ```
//! use search::{Cell, Graph, Grid, Heuristic, MoveRules, Search, astar};
//!
//! let grid = Grid::new(10, 10).unwrap();
//! let graph = Graph::new(&grid, MoveRules::default());
//! let mut search = Search::new();
//! let (start, goal) = (Cell::new(0, 0), Cell::new(9, 9));
//! let outcome = astar(&mut search, graph.view(), start, goal, Heuristic::Octile);
//! assert!((outcome.path.unwrap().cost - 9.0 * std::f64::consts::SQRT_2).abs() < 1e-9);
//! ```

pub mod astar;
pub mod bitgrid;
pub mod costs;
pub mod engine;
pub mod error;
pub mod frame;
mod g_buckets;
pub mod grid;
pub mod heuristic;
pub mod jps;
pub mod jpsw;
pub mod jump_frontier;
pub mod jump_maps;
pub mod jump_table;
pub mod meeting;
pub mod moves;
mod node_table;
mod open_list;
pub mod random;
pub mod range;
pub mod rect;
mod sparse_table;

pub use astar::{
    Outcome, Path, Pruning, Search, SearchSpec, Status, astar, astar_resume, astar_within,
};
pub use bitgrid::JumpMap;
pub use engine::Engine;
pub use error::{GridError, QueryError};
pub use grid::{Cell, Grid, NO_NODE, NodeId};
pub use heuristic::Heuristic;
pub use jps::{Jps, Jumps, jps, jps_resume, jps_within};
pub use jpsw::{CostCells, Jpsw, jpsw_resume, jpsw_within};
pub use jump_maps::{JumpMaps, JumpSource};
pub use jump_table::JumpTable;
pub use moves::{Connectivity, Graph, GraphView, MoveRules};
pub use rect::Rect;
