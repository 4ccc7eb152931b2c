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
use search::costs::CostLayer;
use search::{Cell, Grid, Rect};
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
#[derive(Debug, Clone, PartialEq)]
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

    /// How many cells a change of the obstacles reaches into the planning map: the robot's
    /// radius (the obstacles it grows) and the inflation's (the costs), and a cell more.
    pub fn reach(&self) -> u32 {
        let robot = self.robot.map_or(0.0, |robot| robot.radius_cells());
        let inflation = (self.costs.as_ref()).map_or(0.0, |costs| {
            costs.sources.inflation.inflation_radius / self.resolution
        });
        // Both are checked finite and the map's sides bound what they reach.
        robot
            .max(inflation)
            .ceil()
            .min(f64::from(search::grid::MAX_SIDE)) as u32
            + 1
    }

    /// Takes into `map` (this spec's map on the obstacles before) the change of `obstacles`
    /// in `rect`: rebuilds the cells within [`Self::reach`] of it from the obstacles within
    /// that of them (no obstacle further away grows into them or prices them), with
    /// [`Self::build`] on that window. Returns the rectangle of `map` that was rebuilt.
    pub fn patch(
        &self,
        obstacles: &Grid,
        map: &mut PlanningMap,
        rect: Rect,
    ) -> Result<Rect, InflationError> {
        let (width, height) = (obstacles.width(), obstacles.height());
        let reach = self.reach();
        let changed = rect.grown(reach, width, height);
        let window = changed.grown(reach + 1, width, height);
        if window == Rect::whole(width, height) {
            *map = self.build(obstacles)?;
            return Ok(changed);
        }
        let costs = self.costs.as_ref().map(|costs| Costs {
            sources: CostSources {
                inflation: costs.sources.inflation,
                map_costs: (costs.sources.map_costs.as_ref()).map(|layer| layer.window(window)),
            },
            weight: costs.weight,
        });
        let spec = Self { costs, ..*self };
        let part = spec.build(&obstacles.window(window))?;
        let (inner, at) = (changed.within(window), Cell::new(changed.x, changed.y));
        map.grid.copy_rect(&part.grid, inner, at);
        if let (Some(layer), Some(part)) = (&mut map.costs, &part.costs) {
            layer.copy_rect(part, inner, at);
        }
        Ok(changed)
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use search::random::random_grid;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 60, ..ProptestConfig::default() })]

        /// After each change of obstacles in a rectangle, the patched map is the map built on
        /// the changed obstacles: for a point and for robots, with and without costs (the
        /// inflation's, raised to a map's own), on maps smaller and larger than the reach.
        #[test]
        fn a_patched_map_is_the_map_built_anew(
            width in 1u32..90,
            height in 1u32..90,
            density in 0.0f64..0.2,
            seed in any::<u64>(),
            radius in prop_oneof![Just(None), (0.05f64..0.4).prop_map(Some)],
            costs in prop_oneof![Just(None), (0.0f64..0.8, 0.5f64..20.0, any::<bool>()).prop_map(Some)],
            changes in prop::collection::vec((any::<u32>(), any::<u32>(), 1u32..12, 1u32..12, 0.0f64..1.0, any::<u64>()), 1..5),
        ) {
            let resolution = 0.05;
            let mut obstacles = random_grid(width, height, density, seed).unwrap();
            let robot = radius.map(|radius| Robot { radius, resolution, ..Robot::default() });
            let costs = costs.map(|(extra, cost_scaling_factor, own)| {
                let inscribed_radius = radius.unwrap_or(0.1);
                let map_costs = own.then(|| {
                    let cells = (0..width * height).map(|i| (i.wrapping_mul(2_654_435_761) >> 7) as u8 % 200).collect();
                    CostLayer::from_cells(width, height, cells).unwrap()
                });
                Costs {
                    sources: CostSources {
                        inflation: Inflation {
                            inscribed_radius,
                            inflation_radius: inscribed_radius + extra,
                            cost_scaling_factor,
                        },
                        map_costs,
                    },
                    weight: 2.0,
                }
            });
            let spec = MapSpec { robot, costs, resolution };
            let mut map = spec.build(&obstacles).unwrap();
            for (x, y, w, h, density, seed) in changes {
                let (x, y) = (x % width, y % height);
                let rect = Rect::new(x, y, w.min(width - x), h.min(height - y));
                let noise = random_grid(rect.width, rect.height, density, seed).unwrap();
                obstacles.copy_rect(&noise, Rect::whole(rect.width, rect.height), Cell::new(x, y));
                let rebuilt = spec.patch(&obstacles, &mut map, rect).unwrap();
                prop_assert_eq!(rebuilt, rect.grown(spec.reach(), width, height));
                prop_assert_eq!(&map, &spec.build(&obstacles).unwrap());
            }
        }
    }
}
