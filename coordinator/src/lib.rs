//! The coordinator: serves planning queries and runs benchmark scenario files.
//!
//! Today it serves queries with the single-process A* ([`InProcessPlanner`]); the process
//! group of forward and backward workers plugs in behind the same [`Planner`] trait.

pub mod bench;
mod planner;

pub use planner::{InProcessPlanner, PlanError, PlanOutcome, PlanRequest, Planner};
