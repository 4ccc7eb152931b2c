//! Key points: the fewest corners of a grid path such that the robot's disc can slide along
//! every straight segment between them without touching an obstacle.

use crate::clearance::{Obstacles, Point};
use crate::costs::CostAware;
use search::Cell;

/// The centre of a cell, in cell units.
pub fn centre(cell: Cell) -> Point {
    Point::new(f64::from(cell.x) + 0.5, f64::from(cell.y) + 0.5)
}

/// Reduces `path` (cell centres) greedily: from each key point, the farthest later point
/// reachable in a straight line with a disc of the first of `radii`; where that reaches no
/// further than the next cell, with the next of `radii` (smaller: less room for the corner,
/// but fewer corners), and so on. The grid path's own steps are the last fallback, so the
/// result is never worse than the path itself. With `costs`, a straight line is taken only
/// where it costs no more than the cells it replaces (within their tolerance), so that a path
/// the costs kept in the middle of an aisle stays there.
pub fn key_points(
    path: &[Cell],
    obstacles: &Obstacles<'_>,
    radii: &[f64],
    costs: Option<&CostAware<'_>>,
) -> Vec<Point> {
    let points: Vec<Point> = path.iter().map(|&c| centre(c)).collect();
    let Some(&first) = points.first() else {
        return Vec::new();
    };
    let prefix = costs.map(|c| c.prefix(path));
    let cheap_enough = |from: usize, to: usize| match (costs, &prefix) {
        (Some(costs), Some(prefix)) => costs.allows(path, prefix, from, to),
        _ => true,
    };
    let farthest = |at: usize, radius: f64| {
        let mut next = at + 1;
        while next + 1 < points.len()
            && obstacles.segment_is_free(points[at], points[next + 1], radius)
            && cheap_enough(at, next + 1)
        {
            next += 1;
        }
        next
    };
    let mut keys = vec![first];
    let mut at = 0;
    while at + 1 < points.len() {
        let next = radii
            .iter()
            .map(|&r| farthest(at, r))
            .find(|&next| next > at + 1)
            .unwrap_or(at + 1);
        keys.push(points[next]);
        at = next;
    }
    keys
}

#[cfg(test)]
mod tests {
    use super::*;
    use search::Grid;

    #[test]
    fn straight_runs_collapse_and_corners_around_obstacles_stay() {
        // An L-shaped corridor around a block: the path must keep a corner.
        let mut grid = Grid::new(12, 12).unwrap();
        for y in 0..9 {
            for x in 3..12 {
                grid.set_passable(Cell::new(x, y), false);
            }
        }
        let obstacles = Obstacles::new(&grid);
        let path: Vec<Cell> = (1..11)
            .map(|y| Cell::new(1, y))
            .chain((2..11).map(|x| Cell::new(x, 10)))
            .collect();
        let keys = key_points(&path, &obstacles, &[0.4], None);
        assert_eq!(keys.first(), Some(&centre(path[0])));
        assert_eq!(keys.last(), Some(&centre(*path.last().unwrap())));
        assert!(keys.len() >= 3 && keys.len() < path.len(), "{keys:?}");
        for pair in keys.windows(2) {
            assert!(obstacles.segment_is_free(pair[0], pair[1], 0.4));
        }
        // On an empty map any path collapses to its two ends.
        let open = Grid::new(12, 12).unwrap();
        let keys = key_points(&path, &Obstacles::new(&open), &[0.4], None);
        assert_eq!(keys.len(), 2);
    }
}
