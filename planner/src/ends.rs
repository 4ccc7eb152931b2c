//! Why a query's start or goal cannot be planned from, said as the user would: outside the
//! map, in an obstacle, in unknown space, or too near an obstacle for the robot, and in the
//! units the user gave it. The planners only know that the cell is closed on the map they
//! plan on (grown by the robot's radius); this looks at what closed it.

use search::{Cell, Grid, QueryError};

/// What is known of the map a query was refused on.
#[derive(Debug, Clone, Copy)]
pub struct Ends<'a> {
    /// The obstacles as the map has them (not grown).
    pub obstacles: &'a Grid,
    /// Which cells are of unknown occupancy, when the map says.
    pub unknown: Option<&'a [bool]>,
    /// The radius the planning map was grown by, metres (`None`: not grown here, as a saved
    /// costmap, whose inscribed cells are closed already).
    pub robot_radius: Option<f64>,
    /// The start and the goal as the user gave them in metres, if so.
    pub metres: [Option<[f64; 2]>; 2],
}

/// A start or goal the planner cannot use, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{which} {at} {why}")]
pub struct EndError {
    pub which: &'static str,
    /// The end as the user gave it: `(2, 3)`, or `(0.125, 2.275) m (cell (2, 3))`.
    pub at: String,
    pub why: Why,
}

/// What keeps the robot from an end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Why {
    #[error("is outside the {width}x{height} map")]
    Outside { width: u32, height: u32 },
    #[error("is in an obstacle")]
    Obstacle,
    #[error(
        "is in unknown space (the map does not say it is free: `--unknown free` plans through it)"
    )]
    Unknown,
    #[error(
        "is within the robot's radius ({radius} m) of an obstacle: the robot does not fit there"
    )]
    NearObstacle { radius: f64 },
    #[error("is within the robot's inscribed radius of an obstacle (the costmap marks it so)")]
    Inscribed,
}

impl Ends<'_> {
    /// `error` (from a planner) said again with what closed the cell. Errors of other kinds
    /// come back as they are.
    pub fn explain(&self, error: QueryError) -> Result<EndError, QueryError> {
        let (which, cell, outside) = match error {
            QueryError::Outside { which, cell, .. } => (which, cell, true),
            QueryError::Blocked { which, cell } => (which, cell, false),
            other => return Err(other),
        };
        let why = if outside {
            Why::Outside {
                width: self.obstacles.width(),
                height: self.obstacles.height(),
            }
        } else if self.obstacles.is_passable(cell) {
            // Open on the map, closed on the planning map: the robot's footprint closed it.
            match self.robot_radius {
                Some(radius) => Why::NearObstacle { radius },
                None => Why::Inscribed,
            }
        } else if self.is_unknown(cell) {
            Why::Unknown
        } else {
            Why::Obstacle
        };
        Ok(EndError {
            which,
            at: self.place(which, cell),
            why,
        })
    }

    fn is_unknown(&self, cell: Cell) -> bool {
        let index = cell.y as usize * self.obstacles.width() as usize + cell.x as usize;
        self.unknown
            .is_some_and(|unknown| unknown.get(index).copied().unwrap_or(false))
    }

    /// The end as the user gave it.
    fn place(&self, which: &str, cell: Cell) -> String {
        let given = if which == "start" {
            self.metres[0]
        } else {
            self.metres[1]
        };
        match given {
            Some([x, y]) => format!("({x}, {y}) m (cell {cell})"),
            None => format!("{cell}"),
        }
    }

    /// Checks `start` and `goal` against `planning` (the map the planner plans on), each
    /// refusal said with what closed the cell.
    pub fn check(&self, planning: &Grid, start: Cell, goal: Cell) -> Result<(), EndError> {
        planning.check_query(start, goal).map_err(|e| {
            self.explain(e)
                .expect("check_query says only where and why")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_end_says_what_closes_it_in_the_users_units() {
        // A 6x3 map: an obstacle at (0, 0), unknown space at (5, 2); grown by one cell.
        let mut obstacles = Grid::new(6, 3).unwrap();
        obstacles.set_passable(Cell::new(0, 0), false);
        obstacles.set_passable(Cell::new(5, 2), false);
        let mut unknown = vec![false; 18];
        unknown[2 * 6 + 5] = true;
        let mut grown = obstacles.clone();
        grown.set_passable(Cell::new(1, 0), false);
        let ends = Ends {
            obstacles: &obstacles,
            unknown: Some(&unknown),
            robot_radius: Some(0.5),
            metres: [None, Some([2.75, 0.25])],
        };
        let said = |start, goal| ends.check(&grown, start, goal).unwrap_err().to_string();
        let free = Cell::new(3, 1);
        assert_eq!(
            said(Cell::new(0, 0), free),
            "start (0, 0) is in an obstacle"
        );
        assert_eq!(
            said(Cell::new(1, 0), free),
            "start (1, 0) is within the robot's radius (0.5 m) of an obstacle: the robot does \
             not fit there"
        );
        assert!(
            said(free, Cell::new(5, 2))
                .starts_with("goal (2.75, 0.25) m (cell (5, 2)) is in unknown space")
        );
        assert_eq!(
            said(Cell::new(6, 0), free),
            "start (6, 0) is outside the 6x3 map"
        );
        assert!(ends.check(&grown, free, Cell::new(4, 0)).is_ok());
    }
}
