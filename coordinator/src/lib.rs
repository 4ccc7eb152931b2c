//! The coordinator: the process group of forward and backward workers ([`group`]), behind
//! the same [`planner::Planner`] trait as the search in this process; serving planners
//! ([`serve`]) fed by a list or by the service ([`feed`], [`service`]); and running
//! benchmark scenario files ([`bench`]).

pub mod bench;
pub mod feed;
pub mod group;
pub mod serve;
pub mod service;

pub use serve::{Mode, Serve, start_planner};
