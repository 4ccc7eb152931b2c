//! A query and its answer.

use search::range::Range;
use search::{Cell, Engine, Heuristic, Path};
use std::time::{Duration, Instant};

/// One planning query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRequest {
    pub start: Cell,
    pub goal: Cell,
    pub heuristic: Heuristic,
    /// The engine asked for; A* runs where it does not apply ([`Engine::resolve`]).
    pub engine: Engine,
    /// Also return the cells each side closed (for pictures; costs a copy of them).
    pub explored: bool,
    /// How long the planner may work on the query, from when it takes it up; past it the
    /// query fails with [`crate::PlanError::OutOfTime`]. `None`: as long as it takes.
    pub time_limit: Option<Duration>,
}

impl PlanRequest {
    /// When the query taken up at `taken` runs out of time (`None`: never).
    pub fn deadline(&self, taken: Instant) -> Option<Instant> {
        deadline_after(taken, self.time_limit)
    }
}

/// When a query taken up at `taken` with the time limit `limit` runs out of time (`None`:
/// never).
pub fn deadline_after(taken: Instant, limit: Option<Duration>) -> Option<Instant> {
    // A limit too far ahead for the clock is no limit in practice: a century.
    let far = Duration::from_secs(100 * 365 * 86_400);
    limit.map(|limit| taken + limit.min(far))
}

/// The answer to a query.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// `None` when the goal cannot be reached from the start.
    pub path: Option<Path>,
    /// The engine that ran.
    pub engine: Engine,
    /// Nodes (jump points, for jump point search) expanded, over all searches of the query.
    pub expansions: u64,
    /// Time spent answering, validation included.
    pub elapsed: Duration,
    /// The cost is provably the optimum: the heuristic is admissible under the move rules
    /// (and, in the group, the stopping rule is the optimal one).
    pub optimal: bool,
    /// Who searched.
    pub answered_by: AnsweredBy,
    /// How the two sides shared the work, when a pair of the group answered.
    pub group: Option<GroupStats>,
    /// When the request asked for it.
    pub explored: Option<Explored>,
}

/// Who answered a query.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AnsweredBy {
    /// The one-process planner.
    InProcess,
    /// The group's coordinator, with its own search: the query took no more than the
    /// inline budget of expansions.
    Coordinator,
    /// A forward/backward pair of the group.
    Pair,
}

/// The cells a query's searches closed, and where the two sides met.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Explored {
    pub forward: Vec<Cell>,
    /// Empty for the single-process A*.
    pub backward: Vec<Cell>,
    pub meet: Option<Cell>,
}

/// How a query was shared between the two workers of a pair.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct GroupStats {
    pub expansions_fwd: u64,
    pub expansions_bwd: u64,
    /// Batches of closed nodes, both directions.
    pub batches: u64,
    /// Closed nodes streamed, both directions.
    pub nodes_streamed: u64,
    /// Frontier reports received by the coordinator.
    pub reports: u64,
    /// Every message of the query: the start and stop commands (to two workers each),
    /// the batches, the reports sent and the two half paths.
    pub messages: u64,
    /// Worker time spent sending and receiving, and spent expanding (both workers).
    pub messaging_ns: u64,
    pub search_ns: u64,
    /// The pair's jump point searches met between jump points (else they raced, or ran A*).
    pub met_at_cells: bool,
}

/// How every query of a run is asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Settings {
    pub heuristic: Heuristic,
    /// The engine asked for (A* runs where jump point search does not apply).
    pub engine: Engine,
    /// [`PlanRequest::time_limit`].
    pub time_limit: Option<Duration>,
}

impl Settings {
    /// The request from `start` to `goal` these settings ask (no closed cells returned).
    pub fn request(self, start: Cell, goal: Cell) -> PlanRequest {
        PlanRequest {
            start,
            goal,
            heuristic: self.heuristic,
            engine: self.engine,
            explored: false,
            time_limit: self.time_limit,
        }
    }

    /// The engine that answers these settings' queries on `planner` ([`Engine::resolve`]: on
    /// its moves, weighted or not).
    pub fn engine_on(self, planner: &dyn crate::Planner) -> Engine {
        (self.engine).resolve(planner.rules(), self.heuristic, planner.is_weighted())
    }
}

/// The time limits a user may set on a query (`--max-planning-time`): from a millisecond
/// (a look at the clock comes every few) to a day.
pub const MAX_PLANNING_TIME: Range = Range::new("max planning time", 1e-3, 86_400.0, "s");
