//! One query answered for a robot, as `plan` and `demo` answer it: the grid path, then, when
//! asked, the smooth path and the simulated runs along it, and the path's figures on the
//! traversal costs it was planned on.

use crate::{PlanError, PlanOutcome, PlanRequest, Planner};
use costmap::PathCosts;
use search::Grid;
use search::costs::CostLayer;
use smoothing::Robot;
use smoothing::pipeline::Outcome;

/// What to make of the grid path besides.
#[derive(Debug, Clone, Copy)]
pub struct Finish<'a> {
    /// The real obstacles (the planner's grid may be grown by the robot's radius).
    pub obstacles: &'a Grid,
    /// Metres a cell.
    pub resolution: f64,
    /// Smooth the path for this robot, and simulate it following the result when the flag
    /// is set.
    pub smooth: Option<(&'a Robot, bool)>,
    /// The traversal costs the planner's moves are weighted by: the smooth path keeps to
    /// them, and the path's figures are measured on them.
    pub costs: Option<OnCosts<'a>>,
}

/// A cost layer, and what the path's clearance is measured with.
#[derive(Debug, Clone, Copy)]
pub struct OnCosts<'a> {
    pub layer: &'a CostLayer,
    /// Each cell's distance to the nearest obstacle ([`costmap::obstacle_distances`] of
    /// [`Finish::obstacles`], computed once for the inflation and the figures).
    pub distances: &'a [f64],
}

/// The answer to one query for a robot.
#[derive(Debug, Clone)]
pub struct RobotPlan {
    pub outcome: PlanOutcome,
    /// With [`Finish::smooth`] and a path.
    pub smoothed: Option<Outcome>,
    /// With [`Finish::costs`] and a path: length, cost integral, clearance.
    pub on_costs: Option<PathCosts>,
}

/// Answers `request` with `planner`, and makes of the path what `finish` asks.
pub fn plan_for_robot(
    planner: &mut dyn Planner,
    request: PlanRequest,
    finish: Finish<'_>,
) -> Result<RobotPlan, PlanError> {
    let outcome = planner.plan(request)?;
    let Some(path) = &outcome.path else {
        return Ok(RobotPlan {
            outcome,
            smoothed: None,
            on_costs: None,
        });
    };
    let smoothed = match finish.smooth {
        Some((robot, track)) => {
            let layer = finish.costs.map(|costs| costs.layer);
            Some(planner.smooth(finish.obstacles, &path.cells, robot, track, layer)?)
        }
        None => None,
    };
    let on_costs = finish.costs.map(|costs| {
        costmap::path_costs(&path.cells, costs.layer, costs.distances, finish.resolution)
    });
    Ok(RobotPlan {
        outcome,
        smoothed,
        on_costs,
    })
}
