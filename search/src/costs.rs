//! Traversal costs on free cells, with nav2's costmap values: 0 (free) to 252; 253 and up
//! (inscribed, lethal, unknown) are obstacles of the grid, not costs.
//!
//! Each free cell has a factor `1 + w c / 252`, `w` the cost weight. A straight move costs
//! the mean of its two cells' factors; a diagonal sqrt 2 times the mean of the factors of the
//! 2 x 2 block it crosses (its free cells, when a diagonal may cut a blocked corner): the
//! model of JPSW (Carlson et al., AAAI 2023) and of Warthog's weighted A*, so that their
//! pruning rules apply and their code is an oracle and an anchor on the same maps. A move
//! costs the same both ways (the same cells), so the backward search, the bidirectional
//! bounds and a path's cost do not depend on the direction it is walked in; a factor of at
//! least 1 keeps every move at least its length, so the octile heuristic stays admissible and
//! consistent, and the smallest move cost the stopping rules count on stays 1.
//!
//! ```
//! use search::costs::{CostLayer, MoveCosts};
//! use search::{Cell, Graph, Grid, Heuristic, MoveRules, Search, astar};
//!
//! let grid = Grid::new(3, 1).unwrap();
//! let mut layer = CostLayer::new(3, 1);
//! layer.set(Cell::new(1, 0), 252).unwrap();
//! let costs = MoveCosts::new(&grid, &layer, 1.0);
//! let graph = Graph::new(&grid, MoveRules::default());
//! let mut search = Search::new();
//! let view = graph.view().with_costs(costs.view());
//! let path = astar(&mut search, view, Cell::new(0, 0), Cell::new(2, 0), Heuristic::Octile).path;
//! // Each move has one end of cost 252 (factor 2) and one of 0 (factor 1): 1.5 each.
//! assert!((path.unwrap().cost - 3.0).abs() < 1e-12);
//!
//! // A diagonal weighs the four cells of its block: (2 + 1 + 1 + 1) / 4 of sqrt 2.
//! let grid = Grid::new(2, 2).unwrap();
//! let mut layer = CostLayer::new(2, 2);
//! layer.set(Cell::new(1, 0), 252).unwrap();
//! let costs = MoveCosts::new(&grid, &layer, 1.0);
//! let graph = Graph::new(&grid, MoveRules::default());
//! let view = graph.view().with_costs(costs.view());
//! let path = astar(&mut search, view, Cell::new(0, 0), Cell::new(1, 1), Heuristic::Octile).path;
//! assert!((path.unwrap().cost - 1.25 * std::f64::consts::SQRT_2).abs() < 1e-12);
//! ```

use crate::grid::{Cell, Grid, NodeId};
use crate::rect::Rect;

/// The largest traversal cost (nav2's `INSCRIBED_INFLATED_OBSTACLE - 1`).
pub const MAX_COST: u8 = 252;

/// A cost outside 0..=252.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cell ({x}, {y}) has cost {cost}: traversal costs go from 0 to {MAX_COST}")]
pub struct CostOutOfRange {
    pub x: u32,
    pub y: u32,
    pub cost: u8,
}

/// The traversal cost of every cell of a map, row by row from the top left.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CostLayer {
    width: u32,
    height: u32,
    cells: Vec<u8>,
}

impl CostLayer {
    /// Every cell free of cost.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            cells: vec![0; width as usize * height as usize],
        }
    }

    /// A layer of `cells` row by row from the top left, each checked.
    ///
    /// # Panics
    /// If `cells` does not hold `width * height` costs.
    pub fn from_cells(width: u32, height: u32, cells: Vec<u8>) -> Result<Self, CostOutOfRange> {
        assert_eq!(
            cells.len(),
            width as usize * height as usize,
            "one cost a cell"
        );
        if let Some(i) = cells.iter().position(|&c| c > MAX_COST) {
            return Err(CostOutOfRange {
                x: i as u32 % width,
                y: i as u32 / width,
                cost: cells[i],
            });
        }
        Ok(Self {
            width,
            height,
            cells,
        })
    }

    /// The costs row by row from the top left.
    pub fn cells(&self) -> &[u8] {
        &self.cells
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn cost(&self, cell: Cell) -> u8 {
        self.cells[self.index(cell)]
    }

    pub fn set(&mut self, cell: Cell, cost: u8) -> Result<(), CostOutOfRange> {
        if cost > MAX_COST {
            return Err(CostOutOfRange {
                x: cell.x,
                y: cell.y,
                cost,
            });
        }
        let index = self.index(cell);
        self.cells[index] = cost;
        Ok(())
    }

    /// The costs of `rect` as a layer of their own (`rect`'s first cell its `(0, 0)`).
    ///
    /// # Panics
    /// If `rect` leaves the layer.
    pub fn window(&self, rect: Rect) -> CostLayer {
        let mut window = CostLayer::new(rect.width, rect.height);
        window.copy_rect(self, rect, Cell::new(0, 0));
        window
    }

    /// Copies the costs of `from`'s rectangle `rect` here, its first cell to `to`.
    ///
    /// # Panics
    /// If either rectangle leaves its layer.
    pub fn copy_rect(&mut self, from: &CostLayer, rect: Rect, to: Cell) {
        assert!(
            rect.x_end() <= from.width && rect.y_end() <= from.height,
            "{rect} leaves the layer"
        );
        assert!(
            to.x + rect.width <= self.width && to.y + rect.height <= self.height,
            "{rect} does not fit at {to}"
        );
        for row in 0..rect.height {
            let source = from.index(Cell::new(rect.x, rect.y + row));
            let target = self.index(Cell::new(to.x, to.y + row));
            let width = rect.width as usize;
            self.cells[target..target + width].copy_from_slice(&from.cells[source..source + width]);
        }
    }

    /// Raises every cell to `other`'s cost where that is higher: nav2's layers combined by
    /// their maximum.
    ///
    /// # Panics
    /// If the layers' sizes differ.
    pub fn raise_to(&mut self, other: &CostLayer) {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "layers of different sizes"
        );
        for (mine, &theirs) in self.cells.iter_mut().zip(&other.cells) {
            *mine = (*mine).max(theirs);
        }
    }

    fn index(&self, cell: Cell) -> usize {
        assert!(
            cell.x < self.width && cell.y < self.height,
            "{cell:?} is off the layer"
        );
        cell.y as usize * self.width as usize + cell.x as usize
    }
}

/// The costs a search reads: each node's cost over the padded grid, and the factor of each
/// cost, at one weight or from a table.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveCosts {
    per_node: Vec<u8>,
    factors: Factors,
}

/// A table factor below 1 or not finite: it would make the octile heuristic overestimate.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("cost class {class} has factor {factor}: factors are finite and at least 1")]
pub struct BadFactor {
    pub class: u8,
    pub factor: f64,
}

/// `1 + w c / 252` for every cost `c`.
pub type Factors = [f64; MAX_COST as usize + 1];

/// The factor of each cost at weight `weight`.
///
/// # Panics
/// If the weight is negative or not finite: a factor below 1 would make the octile
/// heuristic overestimate.
pub fn factors(weight: f64) -> Factors {
    assert!(weight.is_finite() && weight >= 0.0, "cost weight {weight}");
    std::array::from_fn(|c| 1.0 + weight * c as f64 / f64::from(MAX_COST))
}

impl MoveCosts {
    /// The costs of `layer` (of `grid`'s size) at `weight`.
    ///
    /// # Panics
    /// If the layer's size is not the grid's.
    pub fn new(grid: &Grid, layer: &CostLayer, weight: f64) -> Self {
        Self {
            per_node: per_node(grid, layer),
            factors: factors(weight),
        }
    }

    /// The costs of `layer` (of `grid`'s size) read as classes, each class `c` weighing
    /// `factors[c]`: terrains priced by a table, as Warthog's weighted maps are.
    ///
    /// # Panics
    /// If the layer's size is not the grid's.
    pub fn with_factors(
        grid: &Grid,
        layer: &CostLayer,
        factors: Factors,
    ) -> Result<Self, BadFactor> {
        check_factors(&factors)?;
        Ok(Self {
            per_node: per_node(grid, layer),
            factors,
        })
    }

    /// Takes the costs of `layer`'s cells in `rect` (the layer of `grid`'s size, changed
    /// there since these costs were made).
    pub fn update(&mut self, grid: &Grid, layer: &CostLayer, rect: Rect) {
        for cell in rect.cells() {
            self.per_node[grid.node(cell) as usize] = layer.cost(cell);
        }
    }

    /// The factor of each cost.
    pub fn factors(&self) -> &Factors {
        &self.factors
    }

    /// Each node's cost over the padded grid (what a worker gets in shared memory).
    pub fn per_node(&self) -> &[u8] {
        &self.per_node
    }

    pub fn view(&self) -> CostView<'_> {
        CostView::new(&self.per_node, &self.factors)
    }
}

/// Every factor finite and at least 1 (a factor table from a file or another process).
pub fn check_factors(factors: &Factors) -> Result<(), BadFactor> {
    match (factors.iter().enumerate()).find(|(_, f)| !(f.is_finite() && **f >= 1.0)) {
        Some((class, &factor)) => Err(BadFactor {
            class: class as u8,
            factor,
        }),
        None => Ok(()),
    }
}

/// Each node's cost over `grid`'s padded nodes.
///
/// # Panics
/// If the layer's size is not the grid's.
fn per_node(grid: &Grid, layer: &CostLayer) -> Vec<u8> {
    assert_eq!(
        (layer.width, layer.height),
        (grid.width(), grid.height()),
        "the cost layer does not match the map"
    );
    let mut per_node = vec![0u8; grid.node_count()];
    for y in 0..grid.height() {
        for x in 0..grid.width() {
            let cell = Cell::new(x, y);
            per_node[grid.node(cell) as usize] = layer.cost(cell);
        }
    }
    per_node
}

/// Borrowed costs, the form the search works on (it can sit on shared memory).
#[derive(Debug, Clone, Copy)]
pub struct CostView<'a> {
    per_node: &'a [u8],
    factors: &'a Factors,
}

impl<'a> CostView<'a> {
    /// A view over per-node costs and their factors. Costs above [`MAX_COST`] read as
    /// [`MAX_COST`] (the bytes may come from another process).
    pub fn new(per_node: &'a [u8], factors: &'a Factors) -> Self {
        Self { per_node, factors }
    }

    #[inline(always)]
    fn factor(&self, node: NodeId) -> f64 {
        self.factors[usize::from(self.class(node))]
    }

    /// The cost of a straight move between `from` and `to`.
    #[inline(always)]
    pub fn straight(&self, from: NodeId, to: NodeId) -> f64 {
        0.5 * (self.factor(from) + self.factor(to))
    }

    /// The cost of a diagonal move between `from` and `to`, past the block's other two
    /// cells `sides` (`None` for a blocked one, which a diagonal cutting a corner passes).
    #[inline(always)]
    pub fn diagonal(&self, from: NodeId, to: NodeId, sides: [Option<NodeId>; 2]) -> f64 {
        let (mut sum, mut cells) = (self.factor(from) + self.factor(to), 2.0);
        for side in sides.into_iter().flatten() {
            sum += self.factor(side);
            cells += 1.0;
        }
        std::f64::consts::SQRT_2 * sum / cells
    }

    pub fn node_count(&self) -> usize {
        self.per_node.len()
    }

    /// The cost class of `node` (a padded node id), read as at most [`MAX_COST`].
    #[inline(always)]
    pub fn class(&self, node: NodeId) -> u8 {
        self.per_node[node as usize].min(MAX_COST)
    }

    /// The factor of each class.
    pub fn factors(&self) -> &'a Factors {
        self.factors
    }

    /// The largest factor a move can have (a table's need not grow with the class).
    pub fn max_factor(&self) -> f64 {
        self.factors.iter().copied().fold(1.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table's factors may fall as the class rises: the largest move cost is the table's
    /// largest factor, not the last class's; a factor below 1 or NaN is refused.
    #[test]
    fn a_factor_table_is_checked_and_its_largest_factor_bounds_the_moves() {
        let grid = Grid::new(2, 1).unwrap();
        let layer = CostLayer::new(2, 1);
        let mut table = [1.0; MAX_COST as usize + 1];
        table[3] = 7.5;
        let costs = MoveCosts::with_factors(&grid, &layer, table).unwrap();
        assert_eq!(costs.view().max_factor(), 7.5);
        for bad in [0.5, f64::NAN, f64::INFINITY] {
            table[9] = bad;
            let error = MoveCosts::with_factors(&grid, &layer, table).unwrap_err();
            assert_eq!(error.class, 9);
        }
    }
}
