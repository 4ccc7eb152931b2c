//! Move rules and the search graph they induce on a [`Grid`].
//!
//! The graph stores one byte per node: bit `d` is set when the move in direction `d` is
//! allowed from that node. Computing the rules once per map turns each neighbour test of the
//! search into a bit test, with no bounds checks and no corner-cutting logic on the hot path.
//! The byte table is also what the process group shares, so it is kept as a plain slice.

mod check;

pub use check::{InvalidPath, check_path, is_move_allowed, path_length};

use crate::costs::CostView;
use crate::grid::{Cell, Grid, NodeId};
use crate::rect::Rect;
use std::f64::consts::SQRT_2;

/// 4- or 8-connected moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Connectivity {
    Four,
    #[default]
    Eight,
}

/// How the robot may move between cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct MoveRules {
    pub connectivity: Connectivity,
    /// Allow a diagonal move past one blocked orthogonal neighbour. Never allowed past two:
    /// a robot cannot squeeze between two diagonally touching obstacles. Moving AI answers
    /// assume `false` (a diagonal needs both orthogonal neighbours free).
    pub corner_cutting: bool,
}

/// Number of move directions.
pub const DIRECTIONS: usize = 8;

/// Direction vectors: 0..4 orthogonal (N, E, S, W), 4..8 diagonal (NE, SE, SW, NW).
pub const DELTAS: [(i32, i32); DIRECTIONS] = [
    (0, -1),
    (1, 0),
    (0, 1),
    (-1, 0),
    (1, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
];

/// Cost of the move in each direction.
pub const COSTS: [f64; DIRECTIONS] = [1.0, 1.0, 1.0, 1.0, SQRT_2, SQRT_2, SQRT_2, SQRT_2];

/// The two orthogonal directions a diagonal passes between.
const DIAGONAL_SIDES: [(usize, usize); 4] = [(0, 1), (2, 1), (2, 3), (0, 3)];

/// Smallest edge cost (the `eps` of the bidirectional stopping rules).
pub const MIN_EDGE_COST: f64 = 1.0;

/// Owned search graph: move masks over the padded grid.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Graph {
    width: u32,
    height: u32,
    rules: MoveRules,
    masks: Vec<u8>,
}

impl Graph {
    pub fn new(grid: &Grid, rules: MoveRules) -> Self {
        let mut graph = Self {
            width: grid.width(),
            height: grid.height(),
            rules,
            masks: vec![0u8; grid.node_count()],
        };
        graph.update(grid, Rect::whole(grid.width(), grid.height()));
        graph
    }

    /// Takes the moves of `grid` (of the graph's size) from the cells of `rect` and those
    /// around them: a move needs its cells, and a diagonal its sides, so a change of the cells
    /// in `rect` reaches the moves of the cells one step around.
    pub fn update(&mut self, grid: &Grid, rect: Rect) {
        let offsets = offsets(grid.stride());
        let rules = self.rules;
        for cell in rect.grown(1, self.width, self.height).cells() {
            let node = grid.node(cell);
            self.masks[node as usize] = mask_of(grid, node, rules, &offsets);
        }
    }

    pub fn rules(&self) -> MoveRules {
        self.rules
    }

    /// A borrowed view, the form the search engine works on.
    pub fn view(&self) -> GraphView<'_> {
        GraphView::new(self.width, self.height, &self.masks)
    }
}

/// The moves out of `node`: to the neighbours of its terrain, a diagonal only past sides of
/// it as `rules` say (0 for a node that cannot be entered).
fn mask_of(grid: &Grid, node: NodeId, rules: MoveRules, offsets: &[i64; 8]) -> u8 {
    if !grid.is_passable_node(node) {
        return 0;
    }
    // A move, and each side a diagonal passes, needs the terrain moved on.
    let terrain = grid.terrain_node(node);
    let free = |d: usize| grid.terrain_node((node as i64 + offsets[d]) as NodeId) == terrain;
    let mut mask = 0u8;
    for (d, &free_d) in [free(0), free(1), free(2), free(3)].iter().enumerate() {
        mask |= (free_d as u8) << d;
    }
    if rules.connectivity == Connectivity::Eight {
        for (i, &(a, b)) in DIAGONAL_SIDES.iter().enumerate() {
            let d = 4 + i;
            let sides = free(a) as u8 + free(b) as u8;
            let needed = if rules.corner_cutting { 1 } else { 2 };
            if free(d) && sides >= needed {
                mask |= 1 << d;
            }
        }
    }
    mask
}

/// Borrowed search graph: what a search needs and nothing more, so that it can equally sit on
/// memory shared between processes.
#[derive(Debug, Clone, Copy)]
pub struct GraphView<'a> {
    width: u32,
    height: u32,
    stride: u32,
    masks: &'a [u8],
    offsets: [i64; DIRECTIONS],
    /// Traversal costs, when moves are weighted by them ([`crate::costs`]).
    costs: Option<CostView<'a>>,
}

impl<'a> GraphView<'a> {
    /// A view over a mask table laid out as [`Graph`] builds it.
    ///
    /// # Panics
    /// If `masks` does not have `(width + 2) * (height + 2)` entries.
    pub fn new(width: u32, height: u32, masks: &'a [u8]) -> Self {
        let stride = width + 2;
        assert_eq!(
            masks.len(),
            stride as usize * (height as usize + 2),
            "mask table does not match the map size"
        );
        Self {
            width,
            height,
            stride,
            masks,
            offsets: offsets(stride),
            costs: None,
        }
    }

    /// The same moves, each weighted by the costs of its ends.
    ///
    /// # Panics
    /// If the costs do not cover every node.
    pub fn with_costs(self, costs: CostView<'a>) -> Self {
        assert_eq!(
            costs.node_count(),
            self.masks.len(),
            "costs do not match the map"
        );
        Self {
            costs: Some(costs),
            ..self
        }
    }

    /// Whether moves are weighted by costs (jump point search is then the weighted one).
    pub fn is_weighted(&self) -> bool {
        self.costs.is_some()
    }

    /// The costs that weigh the moves, if any.
    pub fn costs(&self) -> Option<CostView<'a>> {
        self.costs
    }

    /// The largest cost of one move.
    pub fn max_step_cost(&self) -> f64 {
        let factor = self.costs.as_ref().map_or(1.0, CostView::max_factor);
        SQRT_2 * factor
    }

    /// The cost of the move in direction `d` from `from` to `to` ([`crate::costs`]: a
    /// diagonal weighs the free cells of the 2 x 2 block it crosses).
    #[inline(always)]
    pub fn step_cost(&self, d: usize, from: NodeId, to: NodeId) -> f64 {
        match &self.costs {
            None => COSTS[d],
            Some(costs) if d < 4 => costs.straight(from, to),
            Some(costs) => {
                let mask = self.mask(from);
                let side = |s: usize| {
                    (mask >> s & 1 == 1).then(|| (i64::from(from) + self.offsets[s]) as NodeId)
                };
                let (a, b) = DIAGONAL_SIDES[d - 4];
                costs.diagonal(from, to, [side(a), side(b)])
            }
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn stride(&self) -> u32 {
        self.stride
    }

    pub fn node_count(&self) -> usize {
        self.masks.len()
    }

    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    pub fn node(&self, cell: Cell) -> NodeId {
        crate::grid::padded_node(self.stride, cell)
    }

    /// Whether `node` names a cell of the map (not the border, not beyond the table): the
    /// check for node ids that arrive from another process.
    pub fn is_map_node(&self, node: NodeId) -> bool {
        crate::grid::padded_is_map_node(self.stride, self.height, node)
    }

    pub fn cell(&self, node: NodeId) -> Cell {
        crate::grid::padded_cell(self.stride, node)
    }

    /// Allowed-move bits of a node.
    #[inline(always)]
    pub fn mask(&self, node: NodeId) -> u8 {
        self.masks[node as usize]
    }

    /// Node id offset of a move in direction `d`.
    #[inline(always)]
    pub fn offset(&self, d: usize) -> i64 {
        self.offsets[d]
    }

    /// The raw mask table.
    pub fn masks(&self) -> &'a [u8] {
        self.masks
    }

    /// The cost of the path through `nodes`, each move checked against the move table: the
    /// check for a path from another process (one table load a move, where [`check_path`]
    /// reads the terrain around each move). The table has no moves out of an obstacle, so
    /// every node after a passable first one is passable; the first one (a query's start,
    /// checked with the query) is the caller's to check.
    pub fn path_cost(&self, nodes: &[NodeId]) -> Result<f64, InvalidPath> {
        if nodes.is_empty() {
            return Err(InvalidPath::Empty);
        }
        let mut cost = 0.0;
        for (index, w) in nodes.windows(2).enumerate() {
            let step = w[1] as i64 - w[0] as i64;
            let mask = self.mask(w[0]);
            let d = (0..DIRECTIONS).find(|&d| self.offsets[d] == step && mask & (1 << d) != 0);
            let Some(d) = d else {
                return Err(InvalidPath::Move {
                    index,
                    from: self.cell(w[0]),
                    to: self.cell(w[1]),
                });
            };
            cost += self.step_cost(d, w[0], w[1]);
        }
        Ok(cost)
    }

    /// Neighbours of `node` with the cost of the move there.
    pub fn neighbours(&self, node: NodeId) -> impl Iterator<Item = (NodeId, f64)> + '_ {
        let mask = self.mask(node);
        (0..DIRECTIONS)
            .filter(move |d| mask & (1 << d) != 0)
            .map(move |d| {
                let next = (node as i64 + self.offsets[d]) as NodeId;
                (next, self.step_cost(d, node, next))
            })
    }
}

fn offsets(stride: u32) -> [i64; DIRECTIONS] {
    DELTAS.map(|(dx, dy)| dx as i64 + dy as i64 * stride as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3x3 map with the cells listed blocked; returns the allowed directions from the centre.
    fn centre_moves(blocked: &[(u32, u32)], rules: MoveRules) -> Vec<(i32, i32)> {
        let mut grid = Grid::new(3, 3).unwrap();
        for &(x, y) in blocked {
            grid.set_passable(Cell::new(x, y), false);
        }
        let graph = Graph::new(&grid, rules);
        let view = graph.view();
        let centre = view.node(Cell::new(1, 1));
        (0..DIRECTIONS)
            .filter(|d| view.mask(centre) & (1 << d) != 0)
            .map(|d| DELTAS[d])
            .collect()
    }

    #[test]
    fn open_centre_has_eight_moves() {
        assert_eq!(centre_moves(&[], MoveRules::default()).len(), 8);
    }

    #[test]
    fn diagonal_needs_both_sides_without_corner_cutting() {
        // Block the north neighbour: NE and NW lose a side.
        let moves = centre_moves(&[(1, 0)], MoveRules::default());
        assert!(!moves.contains(&(1, -1)));
        assert!(!moves.contains(&(-1, -1)));
        assert!(moves.contains(&(1, 1)));
        assert_eq!(moves.len(), 5);
    }

    #[test]
    fn corner_cutting_passes_one_blocked_side_but_not_two() {
        let rules = MoveRules {
            corner_cutting: true,
            ..MoveRules::default()
        };
        let moves = centre_moves(&[(1, 0)], rules);
        assert!(moves.contains(&(1, -1)));
        assert!(moves.contains(&(-1, -1)));
        // North and east blocked: NE would squeeze between two obstacles.
        let moves = centre_moves(&[(1, 0), (2, 1)], rules);
        assert!(!moves.contains(&(1, -1)));
        assert!(moves.contains(&(-1, -1)));
    }

    #[test]
    fn four_connected_has_no_diagonals() {
        let rules = MoveRules {
            connectivity: Connectivity::Four,
            corner_cutting: false,
        };
        let moves = centre_moves(&[], rules);
        assert_eq!(moves, vec![(0, -1), (1, 0), (0, 1), (-1, 0)]);
    }

    #[test]
    fn blocked_cell_and_border_have_no_moves() {
        let mut grid = Grid::new(2, 1).unwrap();
        grid.set_passable(Cell::new(1, 0), false);
        let graph = Graph::new(&grid, MoveRules::default());
        let view = graph.view();
        assert_eq!(view.mask(view.node(Cell::new(0, 0))), 0);
        assert_eq!(view.mask(view.node(Cell::new(1, 0))), 0);
        assert_eq!(view.mask(0), 0);
    }

    #[test]
    fn terrains_do_not_mix() {
        use crate::grid::Terrain;
        let mut grid = Grid::new(3, 3).unwrap();
        grid.set_terrain(Cell::new(1, 1), Terrain::Water);
        grid.set_terrain(Cell::new(2, 1), Terrain::Water);
        let graph = Graph::new(&grid, MoveRules::default());
        let view = graph.view();
        let water: Vec<Cell> = view
            .neighbours(view.node(Cell::new(1, 1)))
            .map(|(n, _)| view.cell(n))
            .collect();
        assert_eq!(water, vec![Cell::new(2, 1)]);
        assert!(!is_move_allowed(
            &grid,
            MoveRules::default(),
            Cell::new(0, 1),
            Cell::new(1, 1)
        ));
        // Ground may not pass a diagonal between water cells either.
        assert!(!is_move_allowed(
            &grid,
            MoveRules::default(),
            Cell::new(1, 0),
            Cell::new(2, 1)
        ));
    }

    #[test]
    fn neighbours_carry_move_costs() {
        let grid = Grid::new(3, 3).unwrap();
        let graph = Graph::new(&grid, MoveRules::default());
        let view = graph.view();
        let corner = view.node(Cell::new(0, 0));
        let mut got: Vec<(Cell, f64)> = view
            .neighbours(corner)
            .map(|(n, c)| (view.cell(n), c))
            .collect();
        got.sort_by_key(|(c, _)| (c.y, c.x));
        assert_eq!(
            got,
            vec![
                (Cell::new(1, 0), 1.0),
                (Cell::new(0, 1), 1.0),
                (Cell::new(1, 1), SQRT_2)
            ]
        );
    }
}
