//! The forward search worker: A* from the start towards the goal, one half of a pair of the
//! process group. The loop itself is [`shared::worker`], shared with the other side; this
//! crate fixes the side.

use shared::ipc::Side;
pub use shared::worker::{WorkerArgs, WorkerError};

/// Runs the worker until the coordinator shuts it down or goes away.
pub fn run(args: &WorkerArgs) -> Result<(), WorkerError> {
    shared::worker::run(Side::Forward, args)
}
