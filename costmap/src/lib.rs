//! Cost grids on nav2's semantics (costmap_2d): 0 free, 1 to 252 a traversal cost, 253
//! inscribed, 254 lethal, 255 unknown. twinstar keeps the last three as obstacles of its grid
//! (the map grown by the robot's radius) and the costs of free cells in a
//! [`search::costs::CostLayer`].
//!
//! ```
//! use costmap::{Inflation, inflation_layer};
//! use search::{Cell, Grid};
//!
//! let mut grid = Grid::new(20, 1).unwrap();
//! grid.set_passable(Cell::new(0, 0), false);
//! let inflation = Inflation::nav2_defaults(0.1);
//! let layer = inflation_layer(&grid, 0.05, &inflation).unwrap();
//! // 0.25 m from the obstacle: 252 * exp(-10 * (0.25 - 0.1)), 56.
//! assert_eq!(layer.cost(Cell::new(5, 0)), 56);
//! // Past the inflation radius (0.55 m): free of cost.
//! assert_eq!(layer.cost(Cell::new(12, 0)), 0);
//! ```

mod cost_grid;
mod distance;
mod inflation;
mod path;

pub use cost_grid::{CostGrid, split_costmap};
pub use distance::obstacle_distances;
pub use inflation::{Inflation, InflationError, inflation_layer, inflation_of_distances};
pub use path::{PathCosts, path_costs};

/// nav2's cost values.
pub mod values {
    pub const FREE: u8 = 0;
    /// The largest traversal cost: [`search::costs::MAX_COST`].
    pub const MAX_TRAVERSAL: u8 = search::costs::MAX_COST;
    pub const INSCRIBED: u8 = 253;
    pub const LETHAL: u8 = 254;
    pub const UNKNOWN: u8 = 255;
}
