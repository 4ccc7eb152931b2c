//! Answering one query at a time.

use shared::{Cell, Graph, Grid, Heuristic, MoveRules, Path, QueryError, Search, astar};
use std::time::{Duration, Instant};

/// One planning query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRequest {
    pub start: Cell,
    pub goal: Cell,
    pub heuristic: Heuristic,
}

/// The answer to a query.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// `None` when the goal cannot be reached from the start.
    pub path: Option<Path>,
    /// Nodes expanded, over all searches of the query.
    pub expansions: u64,
    /// Time spent answering, validation included.
    pub elapsed: Duration,
    /// The heuristic is admissible under the move rules, so the cost is the optimum.
    pub optimal: bool,
}

/// Why a query could not be answered.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Query(#[from] QueryError),
}

/// Something that answers planning queries on one map.
pub trait Planner {
    fn grid(&self) -> &Grid;
    fn rules(&self) -> MoveRules;
    fn mode(&self) -> &'static str;
    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError>;
}

/// Single-process A*: the baseline and the reference for every other mode.
pub struct InProcessPlanner {
    grid: Grid,
    graph: Graph,
    search: Search,
}

impl InProcessPlanner {
    pub fn new(grid: Grid, rules: MoveRules) -> Self {
        let graph = Graph::new(&grid, rules);
        Self {
            grid,
            graph,
            search: Search::new(),
        }
    }
}

impl Planner for InProcessPlanner {
    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn rules(&self) -> MoveRules {
        self.graph.rules()
    }

    fn mode(&self) -> &'static str {
        "inproc"
    }

    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError> {
        let started = Instant::now();
        self.grid.check_query(request.start, request.goal)?;
        let outcome = astar(
            &mut self.search,
            self.graph.view(),
            request.start,
            request.goal,
            request.heuristic,
        );
        Ok(PlanOutcome {
            path: outcome.path,
            expansions: outcome.expansions,
            elapsed: started.elapsed(),
            optimal: request.heuristic.is_admissible(self.graph.rules()),
        })
    }
}
