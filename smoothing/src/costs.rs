//! What a path costs on a traversal cost layer, in cells: the grid path, a straight segment
//! and a smooth path's samples measured alike (length times the mean cost of the two ends of
//! each short step), so that a shortcut can be held against the cells it replaces.

use crate::clearance::Point;
use crate::keypoints::centre;
use search::Cell;
use search::costs::CostLayer;

/// How far apart a segment's cost is sampled, cells.
const STEP: f64 = 0.25;

/// The cost layer key points and corners keep to: a shortcut (or a corner's curve) is taken
/// only where the cost integral along it is at most `1 + tolerance` times that of the cells
/// (or the corner) it replaces (an infinite tolerance takes every one, and only measures).
#[derive(Debug, Clone, Copy)]
pub struct CostAware<'a> {
    pub layer: &'a CostLayer,
    pub tolerance: f64,
}

/// The tolerance the tracker uses (measured with `twinstar cost-bench
/// --shortcut-tolerance`: ARCHITECTURE.md, "Weighted moves").
pub const DEFAULT_TOLERANCE: f64 = 0.1;

/// A smooth path's cost before and after smoothing, cost units x cells.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SmoothCosts {
    /// Along the grid path.
    pub grid_path: f64,
    /// Along the key-point polyline.
    pub key_points: f64,
    /// Along the smooth path.
    pub smooth: f64,
}

impl CostAware<'_> {
    /// The cost of the point `p` (cell units): its cell's, or the largest off the layer.
    fn at(&self, p: Point) -> f64 {
        let (x, y) = (p.x.floor(), p.y.floor());
        let inside = x >= 0.0
            && y >= 0.0
            && x < f64::from(self.layer.width())
            && y < f64::from(self.layer.height());
        match inside {
            true => f64::from(self.layer.cost(Cell::new(x as u32, y as u32))),
            false => f64::from(search::costs::MAX_COST),
        }
    }

    /// The cost integral along the points, in order: each step's length times the cost at
    /// its middle (exact for a step's share of each cell when the steps are short).
    pub fn along(&self, points: impl IntoIterator<Item = Point>) -> f64 {
        let mut points = points.into_iter();
        let Some(mut last) = points.next() else {
            return 0.0;
        };
        let mut total = 0.0;
        for p in points {
            total += (p - last).norm() * self.at((p + last) * 0.5);
            last = p;
        }
        total
    }

    /// Along the straight segment from `a` to `b`.
    pub fn segment(&self, a: Point, b: Point) -> f64 {
        let steps = ((b - a).norm() / STEP).ceil().max(1.0) as usize;
        self.along((0..=steps).map(|i| a + (b - a) * (i as f64 / steps as f64)))
    }

    /// Along the grid path's cells: each move's length times the mean of its ends' costs
    /// (the straight line between two centres runs half in each of its cells, a diagonal
    /// through its block's corner point), as a sampled segment measures it. The search
    /// weighs a diagonal by its whole 2 x 2 block ([`search::costs`]): this is the cost
    /// integral of the line, not the search's cost.
    pub fn cells(&self, cells: &[Cell]) -> f64 {
        cells
            .windows(2)
            .map(|m| {
                let (a, b) = (centre(m[0]), centre(m[1]));
                (b - a).norm() * 0.5 * (self.at(a) + self.at(b))
            })
            .sum()
    }

    /// Along a polyline, each segment sampled.
    pub fn polyline(&self, points: &[Point]) -> f64 {
        points.windows(2).map(|p| self.segment(p[0], p[1])).sum()
    }

    /// Whether a corner's curve through the points `curve` costs no more than the polyline
    /// `replaced` it rounds, within the tolerance.
    pub fn allows_curve(&self, curve: &[Point], replaced: &[Point]) -> bool {
        self.tolerance == f64::INFINITY
            || self.along(curve.iter().copied())
                <= (1.0 + self.tolerance) * self.polyline(replaced) + 1e-9
    }

    /// The cost integral of `cells` from the first to each, for [`Self::allows`].
    pub fn prefix(&self, cells: &[Cell]) -> Vec<f64> {
        let mut total = 0.0;
        std::iter::once(0.0)
            .chain(cells.windows(2).map(|m| {
                total += self.cells(m);
                total
            }))
            .collect()
    }

    /// Whether the straight shortcut from `cells[from]` to `cells[to]` costs no more than the
    /// cells between them, within the tolerance; `prefix` is [`Self::prefix`] of `cells`.
    pub fn allows(&self, cells: &[Cell], prefix: &[f64], from: usize, to: usize) -> bool {
        if self.tolerance == f64::INFINITY {
            return true; // any shortcut, even over cells of no cost
        }
        let shortcut = self.segment(centre(cells[from]), centre(cells[to]));
        shortcut <= (1.0 + self.tolerance) * (prefix[to] - prefix[from]) + 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shortcut_through_a_costly_corner_is_refused() {
        // An L around a costly square: cells (1..4, 1..4) cost 200, the rest 0.
        let mut layer = CostLayer::new(6, 6);
        for y in 1..4 {
            for x in 1..4 {
                layer.set(Cell::new(x, y), 200).unwrap();
            }
        }
        let aware = CostAware {
            layer: &layer,
            tolerance: 0.1,
        };
        let around: Vec<Cell> = (0..5)
            .map(|y| Cell::new(0, y))
            .chain((1..5).map(|x| Cell::new(x, 4)))
            .collect();
        assert_eq!(aware.cells(&around), 0.0);
        let prefix = aware.prefix(&around);
        assert!(!aware.allows(&around, &prefix, 0, around.len() - 1));
        assert!(aware.allows(&around, &prefix, 0, 4));
        // Along a row of costs, the shortcut is the row itself.
        let row: Vec<Cell> = (0..5).map(|x| Cell::new(x, 2)).collect();
        let prefix = aware.prefix(&row);
        assert!(aware.allows(&row, &prefix, 0, 4));
        assert!((prefix[4] - 600.0).abs() < 1e-9, "{prefix:?}");
        // Half a cell at cost 0, then half at 200: as the move between the two cells costs.
        let (a, b) = (Point::new(0.5, 2.5), Point::new(1.5, 2.5));
        assert!((aware.segment(a, b) - 100.0).abs() < 1e-9);
        assert_eq!(aware.cells(&[Cell::new(0, 2), Cell::new(1, 2)]), 100.0);
    }

    #[test]
    fn smoothing_keeps_the_path_off_a_costly_corner() {
        // A 20 x 20 floor with a costly block (cost 200) in its upper middle, a cell from the
        // grid path, which goes round it (down the left side, along the bottom, up the right
        // side) where costs are 0; a straight line from end to end would cross the block.
        let grid = search::Grid::new(20, 20).unwrap();
        let mut layer = CostLayer::new(20, 20);
        for y in 0..16 {
            for x in 3..17 {
                layer.set(Cell::new(x, y), 200).unwrap();
            }
        }
        let path: Vec<Cell> = (1..18)
            .map(|y| Cell::new(1, y))
            .chain((2..19).map(|x| Cell::new(x, 17)))
            .chain((1..17).rev().map(|y| Cell::new(18, y)))
            .collect();
        let robot = crate::Robot {
            radius: 0.05,
            resolution: 0.05,
            ..Default::default()
        };
        let run = |tolerance| {
            let aware = CostAware {
                layer: &layer,
                tolerance,
            };
            crate::pipeline::run(&grid, &path, &robot, false, Some(aware))
                .costs
                .unwrap()
        };
        let (checked, unchecked) = (run(DEFAULT_TOLERANCE), run(f64::INFINITY));
        assert_eq!(checked.grid_path, 0.0);
        // A straight line crosses the block; the corners' curves, shrunk to keep to the
        // costs, do not reach it, one cell from them.
        assert_eq!(checked.smooth, 0.0, "{checked:?}");
        assert!(unchecked.smooth > 1000.0, "{unchecked:?}");
    }
}
