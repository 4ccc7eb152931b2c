//! A costmap of nav2's values split into what twinstar plans on: the obstacles, the grid the
//! robot's centre may enter, and the traversal costs of that grid's cells.

use crate::values::{INSCRIBED, LETHAL, MAX_TRAVERSAL, UNKNOWN};
use search::costs::CostLayer;
use search::{Cell, Grid, GridError};

/// A costmap, split.
#[derive(Debug, Clone, PartialEq)]
pub struct CostGrid {
    /// Lethal cells (and unknown ones, unless they are taken as free): what the robot's body
    /// must not touch.
    pub obstacles: Grid,
    /// The cells the robot's centre may be in: neither lethal, inscribed nor blocked unknown.
    /// The costmap is already inflated for its robot, so this grid is not grown again.
    pub planning: Grid,
    pub costs: CostLayer,
}

/// Splits `values` (row by row from the top left, `width` x `height`); unknown cells are
/// free of cost when `unknown_free`, else obstacles.
///
/// # Panics
/// If `values` does not hold `width * height` cells.
pub fn split_costmap(
    width: u32,
    height: u32,
    values: &[u8],
    unknown_free: bool,
) -> Result<CostGrid, GridError> {
    assert_eq!(
        values.len(),
        width as usize * height as usize,
        "one value a cell"
    );
    let mut obstacles = Grid::new(width, height)?;
    let mut planning = obstacles.clone();
    let mut costs = CostLayer::new(width, height);
    for (i, &value) in values.iter().enumerate() {
        let cell = Cell::new(i as u32 % width, i as u32 / width);
        let (body, centre) = match value {
            UNKNOWN => (unknown_free, unknown_free),
            LETHAL => (false, false),
            INSCRIBED => (true, false),
            cost => {
                costs
                    .set(cell, cost.min(MAX_TRAVERSAL))
                    .expect("a traversal cost");
                (true, true)
            }
        };
        obstacles.set_passable(cell, body);
        planning.set_passable(cell, centre);
    }
    Ok(CostGrid {
        obstacles,
        planning,
        costs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_value_lands_where_nav2_means_it() {
        let values = [0, 17, 252, INSCRIBED, LETHAL, UNKNOWN];
        let split = split_costmap(6, 1, &values, false).unwrap();
        let body: Vec<bool> = (0..6)
            .map(|x| split.obstacles.is_passable(Cell::new(x, 0)))
            .collect();
        let centre: Vec<bool> = (0..6)
            .map(|x| split.planning.is_passable(Cell::new(x, 0)))
            .collect();
        assert_eq!(body, [true, true, true, true, false, false]);
        assert_eq!(centre, [true, true, true, false, false, false]);
        assert_eq!(split.costs.cost(Cell::new(1, 0)), 17);
        assert_eq!(split.costs.cost(Cell::new(2, 0)), 252);
        let open = split_costmap(6, 1, &values, true).unwrap();
        assert!(open.planning.is_passable(Cell::new(5, 0)));
    }
}
