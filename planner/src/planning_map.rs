//! The map a planner plans on, made one way for every command and for the service after each
//! map patch: the obstacles, grown by the robot's radius when it plans for a robot, and the
//! traversal costs nav2's inflation gives them, raised to the map file's own, with the weight
//! the planner's moves are given.
//!
//! ```
//! use planner::planning_map::{CostSources, Costs, MapSpec};
//! use costmap::Inflation;
//! use search::{Cell, Grid};
//! use smoothing::Robot;
//!
//! let mut obstacles = Grid::new(20, 10).unwrap();
//! obstacles.set_passable(Cell::new(10, 5), false);
//! let robot = Robot { radius: 0.1, resolution: 0.05, ..Robot::default() };
//! let costs = Costs {
//!     sources: CostSources { inflation: Inflation::nav2_defaults(robot.radius), map_costs: None },
//!     weight: 2.0,
//! };
//! let spec = MapSpec::for_robot(robot, Some(costs), 0.05);
//! let map = spec.build(&obstacles).unwrap();
//! // Two cells of radius: the cell beside the pillar is out of the robot centre's reach.
//! assert!(!map.grid.is_passable(Cell::new(11, 5)));
//! assert_eq!(map.weight, Some(2.0));
//! ```

use costmap::{Inflation, InflationError, inflation_of_distances, obstacle_distances};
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

/// Traversal costs, and the weight the planner's moves give them.
#[derive(Debug, Clone)]
pub struct Costs {
    pub sources: CostSources,
    pub weight: f64,
}

/// How the planning map is made from the obstacles.
#[derive(Debug, Clone)]
pub struct MapSpec {
    /// The robot planned for: its centre keeps its radius from every obstacle. `None`: a
    /// point, on the obstacles as they are.
    pub robot: Option<Robot>,
    pub costs: Option<Costs>,
    /// Metres a cell (the inflation's distances are metric).
    pub resolution: f64,
}

/// What a planner plans on.
#[derive(Debug, Clone)]
pub struct PlanningMap {
    /// The obstacles grown by the robot's radius (as they are without a robot).
    pub grid: Grid,
    /// The traversal costs, when the moves are weighted.
    pub costs: Option<CostLayer>,
    pub weight: Option<f64>,
}

impl MapSpec {
    /// The obstacles as they are, for a point.
    pub fn point(resolution: f64) -> Self {
        Self {
            robot: None,
            costs: None,
            resolution,
        }
    }

    /// For `robot`, with `costs` when given.
    pub fn for_robot(robot: Robot, costs: Option<Costs>, resolution: f64) -> Self {
        Self {
            robot: Some(robot),
            costs,
            resolution,
        }
    }

    /// The planning map on `obstacles`.
    pub fn build(&self, obstacles: &Grid) -> Result<PlanningMap, InflationError> {
        match self.costs {
            Some(_) => self.build_on_distances(obstacles, &obstacle_distances(obstacles)),
            None => self.build_on_distances(obstacles, &[]),
        }
    }

    /// [`Self::build`] on the distances to the obstacles already computed
    /// ([`obstacle_distances`]; only read when the map has costs), for callers that need
    /// them too.
    pub fn build_on_distances(
        &self,
        obstacles: &Grid,
        distances: &[f64],
    ) -> Result<PlanningMap, InflationError> {
        let (width, height) = (obstacles.width(), obstacles.height());
        let costs = (self.costs.as_ref())
            .map(|costs| {
                let sources = &costs.sources;
                let inflation = &sources.inflation;
                let mut layer =
                    inflation_of_distances(distances, width, height, self.resolution, inflation)?;
                if let Some(map_costs) = &sources.map_costs {
                    layer.raise_to(map_costs);
                }
                Ok(layer)
            })
            .transpose()?;
        let grid = match &self.robot {
            Some(robot) => smoothing::clearance::inflate_for(obstacles, robot),
            None => obstacles.clone(),
        };
        let weight = self.costs.as_ref().map(|costs| costs.weight);
        Ok(PlanningMap {
            grid,
            costs,
            weight,
        })
    }

    /// The weight the planner's moves give the costs (0 without costs).
    pub fn weight(&self) -> f64 {
        self.costs.as_ref().map_or(0.0, |costs| costs.weight)
    }
}

impl PlanningMap {
    /// A costmap planned on as it was saved: `grid` is where the robot's centre may go, and
    /// `costs` are the costmap's own.
    pub fn saved_costmap(grid: Grid, costs: CostLayer, weight: f64) -> Self {
        Self {
            grid,
            costs: Some(costs),
            weight: Some(weight),
        }
    }
}
