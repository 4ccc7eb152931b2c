//! What answers planning queries: one search in this process, or a process group.

use crate::{Cancel, PlanError, PlanOutcome, PlanRequest};
use search::costs::CostLayer;
use search::{Cell, Grid, MoveRules, Rect};
use smoothing::Robot;
use smoothing::costs::{CostAware, DEFAULT_TOLERANCE};
use smoothing::pipeline::Outcome;

/// Something that answers planning queries on one map.
pub trait Planner {
    fn grid(&self) -> &Grid;
    fn rules(&self) -> MoveRules;
    fn mode(&self) -> &'static str;
    /// Whether its moves are weighted by traversal costs (which decides the engine that
    /// runs: [`Engine::resolve`]).
    fn is_weighted(&self) -> bool;
    fn plan(&mut self, request: PlanRequest) -> Result<PlanOutcome, PlanError>;

    /// From now on, a query gives up with [`crate::PlanError::Cancelled`] soon after
    /// `cancel` is raised (looked at as often as its deadline); whoever raises it lowers it
    /// for the next query.
    fn cancel_with(&mut self, cancel: Cancel);

    /// Forward/backward pairs the planner runs (0 for one process).
    fn pairs(&self) -> usize {
        0
    }

    /// Pairs of workers replaced after a crash (their queries were run again).
    fn restarts(&self) -> u64 {
        0
    }

    /// Looks after the planner between queries (the group replaces workers that died).
    fn tend(&mut self) -> Result<(), PlanError> {
        Ok(())
    }

    /// Smooths a path planned by this planner against the real obstacles `obstacles` (the
    /// planner's own grid is grown by the robot's radius), keeping to the traversal `costs`
    /// it was planned on when given, and simulates the robot when `track` is set. In process
    /// by default; the group hands it to its tracker process.
    fn smooth(
        &mut self,
        obstacles: &Grid,
        path: &[Cell],
        robot: &Robot,
        track: bool,
        costs: Option<&CostLayer>,
    ) -> Result<Outcome, PlanError> {
        let costs = costs.map(|layer| CostAware {
            layer,
            tolerance: DEFAULT_TOLERANCE,
        });
        Ok(smoothing::pipeline::run(
            obstacles, path, robot, track, costs,
        ))
    }

    /// Plans from now on on the map it plans on changed in `changed`: takes the cells of
    /// `changed` from `grid` (of the same size) and, when its moves are weighted, their costs
    /// from `costs`, and rebuilds what it derives from them (move tables, jump tables) only
    /// where the change reaches. Called between queries (none is in flight).
    fn update_map(
        &mut self,
        grid: &Grid,
        costs: Option<&CostLayer>,
        changed: Rect,
    ) -> Result<(), PlanError>;

    /// Answers many queries, calling `done` with each request's index as its answer is
    /// ready (not necessarily in order: a planner may work on several at once). Errors of
    /// one query go to `done`; an error that stops the planner itself is returned. One
    /// after another by default.
    fn plan_all(
        &mut self,
        requests: &[PlanRequest],
        done: &mut dyn FnMut(usize, Result<PlanOutcome, PlanError>),
    ) -> Result<(), PlanError> {
        for (index, request) in requests.iter().enumerate() {
            match self.plan(*request) {
                Err(e) if e.ends_planner() => return Err(e),
                outcome => done(index, outcome),
            }
        }
        Ok(())
    }
}
