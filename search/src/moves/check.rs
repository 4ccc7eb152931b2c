//! The move rule written apart from the move table ([`Graph`]): a move and a whole path
//! checked against the terrain itself, and a path's length.

#[cfg(doc)]
use super::Graph;
use super::{Connectivity, MoveRules};
use crate::grid::{Cell, Grid};
use std::f64::consts::SQRT_2;

/// The geometric length of a path through `cells` (cell units): the sum of the distances
/// between consecutive cell centres.
pub fn path_length(cells: &[Cell]) -> f64 {
    cells
        .windows(2)
        .map(|m| f64::from(m[0].x.abs_diff(m[1].x)).hypot(f64::from(m[0].y.abs_diff(m[1].y))))
        .fold(0.0, |a, b| a + b) // from +0: `sum` of no moves (one cell) is -0
}

/// Whether one move from `from` to `to` is allowed, decided from the terrain directly.
///
/// This is the rule [`Graph`] tabulates, written independently of the table so that paths can
/// be checked against the map itself.
pub fn is_move_allowed(grid: &Grid, rules: MoveRules, from: Cell, to: Cell) -> bool {
    let terrain = grid.terrain(from);
    let same =
        |x: i64, y: i64| x >= 0 && y >= 0 && grid.terrain(Cell::new(x as u32, y as u32)) == terrain;
    let (dx, dy) = (to.x as i64 - from.x as i64, to.y as i64 - from.y as i64);
    if !terrain.is_passable() || dx.abs() > 1 || dy.abs() > 1 || (dx, dy) == (0, 0) {
        return false;
    }
    if !same(to.x as i64, to.y as i64) {
        return false;
    }
    if dx == 0 || dy == 0 {
        return true;
    }
    if rules.connectivity == Connectivity::Four {
        return false;
    }
    let sides = same(to.x as i64, from.y as i64) as u8 + same(from.x as i64, to.y as i64) as u8;
    sides >= if rules.corner_cutting { 1 } else { 2 }
}

/// A path that breaks the move rules.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InvalidPath {
    #[error("the path is empty")]
    Empty,
    #[error("move {index} from {from} to {to} is not allowed")]
    Move { index: usize, from: Cell, to: Cell },
}

/// Checks every move of `cells` against the map and returns the path's cost.
pub fn check_path(grid: &Grid, rules: MoveRules, cells: &[Cell]) -> Result<f64, InvalidPath> {
    let first = cells.first().ok_or(InvalidPath::Empty)?;
    if !grid.is_passable(*first) {
        return Err(InvalidPath::Move {
            index: 0,
            from: *first,
            to: *first,
        });
    }
    let mut cost = 0.0;
    for (index, w) in cells.windows(2).enumerate() {
        if !is_move_allowed(grid, rules, w[0], w[1]) {
            return Err(InvalidPath::Move {
                index,
                from: w[0],
                to: w[1],
            });
        }
        cost += if w[0].x != w[1].x && w[0].y != w[1].y {
            SQRT_2
        } else {
            1.0
        };
    }
    Ok(cost)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::moves::Graph;

    #[test]
    fn check_path_finds_illegal_moves() {
        let mut grid = Grid::new(3, 3).unwrap();
        grid.set_passable(Cell::new(1, 0), false);
        let rules = MoveRules::default();
        let ok = [Cell::new(0, 0), Cell::new(0, 1), Cell::new(1, 2)];
        assert!((check_path(&grid, rules, &ok).unwrap() - (1.0 + SQRT_2)).abs() < 1e-12);
        let cut = [Cell::new(0, 0), Cell::new(1, 1)];
        assert_eq!(
            check_path(&grid, rules, &cut),
            Err(InvalidPath::Move {
                index: 0,
                from: cut[0],
                to: cut[1]
            })
        );
        let jump = [Cell::new(0, 0), Cell::new(0, 2)];
        assert!(check_path(&grid, rules, &jump).is_err());
        assert_eq!(check_path(&grid, rules, &[]), Err(InvalidPath::Empty));

        // The move table's check gives the same answers.
        let graph = Graph::new(&grid, rules);
        let view = graph.view();
        let nodes = |cells: &[Cell]| cells.iter().map(|&c| view.node(c)).collect::<Vec<_>>();
        assert!((view.path_cost(&nodes(&ok)).unwrap() - (1.0 + SQRT_2)).abs() < 1e-12);
        assert_eq!(view.path_cost(&nodes(&cut)), check_path(&grid, rules, &cut));
        assert!(view.path_cost(&nodes(&jump)).is_err());
        let wrap = [Cell::new(2, 0), Cell::new(0, 1)];
        assert!(view.path_cost(&nodes(&wrap)).is_err());
        assert_eq!(view.path_cost(&[]), Err(InvalidPath::Empty));
    }
}
