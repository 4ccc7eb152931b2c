//! The map a planner for a robot plans on: the obstacles grown by the robot's radius, and the
//! traversal costs nav2's inflation gives them. `plan`, `serve` and the service after every
//! map patch build it here, so that they agree.

use costmap::{Inflation, InflationError, inflation_layer};
use search::Grid;
use search::costs::CostLayer;
use smoothing::Robot;

/// Where a planner's traversal costs come from.
#[derive(Debug, Clone)]
pub struct CostSources {
    /// nav2's inflation layer, computed from the obstacles.
    pub inflation: Inflation,
    /// The costs the map file gives its free cells (a `mode: scale` map): where higher than
    /// the inflation's, they count (nav2's layers combined by their maximum).
    pub map_costs: Option<CostLayer>,
}

/// What a planner plans on.
#[derive(Debug, Clone)]
pub struct RobotMap {
    /// `obstacles` grown by the robot's radius (as they are without a robot).
    pub grid: Grid,
    /// nav2's inflation of the obstacles, when asked for.
    pub costs: Option<CostLayer>,
}

/// The map for `robot` (none: the obstacles as they are) on `obstacles` of `resolution`
/// metres a cell, with the costs of `costs` when given.
pub fn robot_map(
    obstacles: &Grid,
    robot: Option<&Robot>,
    costs: Option<&CostSources>,
    resolution: f64,
) -> Result<RobotMap, InflationError> {
    let costs = costs
        .map(|sources| {
            let mut layer = inflation_layer(obstacles, resolution, &sources.inflation)?;
            if let Some(map_costs) = &sources.map_costs {
                layer.raise_to(map_costs);
            }
            Ok(layer)
        })
        .transpose()?;
    let grid = match robot {
        // The robot's centre must keep its radius from every obstacle.
        Some(robot) => smoothing::clearance::inflate_for(obstacles, robot),
        None => obstacles.clone(),
    };
    Ok(RobotMap { grid, costs })
}
