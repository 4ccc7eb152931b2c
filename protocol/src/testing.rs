//! What the unit tests of both sides share.

use search::{Engine, Heuristic, NodeId};
use shared::{Job, MeetRule};

/// An A* job from `start` to `goal` under the optimal rule, in batches of 16, without
/// pruning.
pub(crate) fn job(start: NodeId, goal: NodeId) -> Job {
    Job {
        start,
        goal,
        heuristic: Heuristic::Octile,
        meet_rule: MeetRule::Optimal,
        engine: Engine::Astar,
        batch: 16,
        prune: false,
        explored: false,
        meet_at_cells: false,
        time_limit: None,
        map_version: 0,
    }
}
