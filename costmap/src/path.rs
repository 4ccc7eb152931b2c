//! What a path's cells say about its costs and its distance from obstacles.

use search::Cell;
use search::costs::CostLayer;

/// A path's figures on a cost layer, in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathCosts {
    /// Its geometric length.
    pub length_m: f64,
    /// The integral of the cost along it: each move's length times the mean of its ends'
    /// costs (cost units x metres).
    pub cost_integral: f64,
    /// The smallest and the mean distance from its cell centres to the nearest obstacle
    /// cell centre (infinite on a map without obstacles).
    pub min_clearance_m: f64,
    pub mean_clearance_m: f64,
}

/// The figures of the path through `cells`, on `layer`, with `distances` to obstacles in
/// cells row by row ([`crate::obstacle_distances`]) and `resolution` metres a cell.
pub fn path_costs(
    cells: &[Cell],
    layer: &CostLayer,
    distances: &[f64],
    resolution: f64,
) -> PathCosts {
    let width = layer.width() as usize;
    let clearance = |c: &Cell| distances[c.y as usize * width + c.x as usize] * resolution;
    let length_m = search::moves::path_length(cells) * resolution;
    let cost_integral: f64 = cells
        .windows(2)
        .map(|pair| {
            let (a, b) = (pair[0], pair[1]);
            let length = search::moves::path_length(pair) * resolution;
            length * 0.5 * (f64::from(layer.cost(a)) + f64::from(layer.cost(b)))
        })
        .fold(0.0, |a, b| a + b); // from +0: a path of one cell has no moves

    let min_clearance_m = cells.iter().map(clearance).fold(f64::INFINITY, f64::min);
    let mean_clearance_m =
        cells.iter().map(clearance).fold(0.0, |a, b| a + b) / cells.len().max(1) as f64;
    PathCosts {
        length_m,
        cost_integral,
        min_clearance_m,
        mean_clearance_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_of_a_path_along_a_gradient() {
        let mut layer = CostLayer::new(3, 2);
        layer.set(Cell::new(1, 0), 100).unwrap();
        layer.set(Cell::new(2, 1), 50).unwrap();
        let distances = [1.0, 2.0, 3.0, 1.0, 2.0, 4.0];
        let cells = [Cell::new(0, 0), Cell::new(1, 0), Cell::new(2, 1)];
        let figures = path_costs(&cells, &layer, &distances, 0.5);
        let diagonal = std::f64::consts::SQRT_2 * 0.5;
        assert!((figures.length_m - (0.5 + diagonal)).abs() < 1e-12);
        assert!((figures.cost_integral - (0.5 * 50.0 + diagonal * 75.0)).abs() < 1e-9);
        assert_eq!(figures.min_clearance_m, 0.5);
        assert!((figures.mean_clearance_m - (0.5 + 1.0 + 2.0) / 3.0).abs() < 1e-12);
    }
}
