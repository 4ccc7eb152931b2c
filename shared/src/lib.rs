//! The library every twinstar process links: the occupancy grid and its move rules, map
//! formats, heuristics, the step-by-step A* engine, and the process group's messages and
//! worker loop (shared by the forward and the backward worker, which differ only in their
//! [`ipc::Side`]).

pub mod default_map;
pub mod error;
mod g_buckets;
pub mod generate;
pub mod grid;
pub mod heuristic;
pub mod ipc;
pub mod meeting;
pub mod moves;
pub mod movingai;
mod open_list;
pub mod robot;
pub mod rosmap;
pub mod search;
pub mod worker;

pub use error::{GridError, LoadError, ParseErrorKind, QueryError};
pub use grid::{Cell, Grid, NodeId};
pub use heuristic::Heuristic;
pub use moves::{Connectivity, Graph, GraphView, MoveRules};
pub use search::{Path, Pruning, Search, SearchSpec, Status, astar};
