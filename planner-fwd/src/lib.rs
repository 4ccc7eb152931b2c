//! The forward search worker: A* from the start towards the goal, one half of a pair of the
//! process group. The loop is the [`worker`] crate's, shared with the backward side; this
//! crate says which end of a query is its root.

pub use worker::{WorkerArgs, WorkerError};

/// The forward side: rooted at the start.
pub struct Forward;

impl protocol::worker::Direction for Forward {
    const SIDE: shared::Side = shared::Side::Forward;

    fn root_and_target(
        start: search::NodeId,
        goal: search::NodeId,
    ) -> (search::NodeId, search::NodeId) {
        (start, goal)
    }
}

/// Runs the worker until the coordinator shuts it down or goes away.
pub fn run(args: &WorkerArgs) -> Result<(), WorkerError> {
    worker::run::<Forward>(args)
}
