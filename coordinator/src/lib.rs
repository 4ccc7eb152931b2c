//! The coordinator: serves planning queries and runs benchmark scenario files.
//!
//! Queries are answered either by the single-process A* ([`InProcessPlanner`]) or by the
//! process group of forward and backward workers ([`group::GroupPlanner`]), behind the same
//! [`Planner`] trait.

pub mod bench;
pub mod feed;
pub mod group;
mod planner;
pub mod robot_map;
pub mod service;

pub use planner::{
    AnsweredBy, Explored, GroupStats, InProcessPlanner, Mode, PlanError, PlanOutcome, PlanRequest,
    Planner, start_planner,
};
