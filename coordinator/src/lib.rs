//! The coordinator: the process group of forward and backward workers ([`group`]), behind
//! the same [`planner::Planner`] trait as the search in this process, and serving planners
//! ([`serve`]) fed by a list of requests or by the service's clients ([`feed`]).

pub mod feed;
pub mod group;
mod one_process;
pub mod serve;
pub mod turns;

pub use serve::{Mode, Serve, start_planner, start_planner_on};
