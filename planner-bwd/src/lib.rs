//! The backward search worker: A* from the goal back towards the start, one half of a pair
//! of the process group. The loop is the [`worker`] crate's, shared with the forward side;
//! this crate says which end of a query is its root. Moves are symmetric on the grid, so the
//! backward search runs the same engine on the same move table from the other end.

pub use worker::{WorkerArgs, WorkerError};

/// The backward side: rooted at the goal.
pub struct Backward;

impl protocol::worker::Direction for Backward {
    const SIDE: shared::Side = shared::Side::Backward;

    fn root_and_target(
        start: search::NodeId,
        goal: search::NodeId,
    ) -> (search::NodeId, search::NodeId) {
        (goal, start)
    }
}

/// Runs the worker until the coordinator shuts it down or goes away.
pub fn run(args: &WorkerArgs) -> Result<(), WorkerError> {
    worker::run::<Backward>(args)
}
