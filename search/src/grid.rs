//! Occupancy grid in Moving AI orientation: `(0, 0)` is the top-left cell, `x` the column,
//! `y` the row.
//!
//! Cells are stored row by row with a one-cell blocked border around the map, so that every
//! in-map cell has eight neighbours in the array and the search never tests bounds.

use crate::error::{GridError, QueryError};
use crate::rect::Rect;

/// Largest accepted side length. Node ids are `u32` over the padded grid, so the padded area
/// must fit; the per-node search state (16 bytes) also bounds what is sensible.
pub const MAX_SIDE: u32 = 32_768;
/// Largest accepted cell count (about 2 GiB of search state).
pub const MAX_CELLS: u64 = 1 << 27;

/// Marks "no node" in node fields (and in messages).
pub const NO_NODE: NodeId = NodeId::MAX;

/// A cell in map coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    pub x: u32,
    pub y: u32,
}

impl Cell {
    pub const fn new(x: u32, y: u32) -> Self {
        Self { x, y }
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// Index of a cell in the padded array: the identity the search works with.
pub type NodeId = u32;

/// What a cell is made of. Moves connect cells of the same passable terrain only. This is the
/// Moving AI rule: water (`W`) and trees (`T`) can be crossed from the same terrain but not
/// entered from ground, so for a robot on ground they are obstacles, while a scenario that
/// starts in water stays in water.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, bytemuck::NoUninit)]
#[repr(u8)]
pub enum Terrain {
    #[default]
    Blocked = 0,
    Ground = 1,
    Water = 2,
    Trees = 3,
}

impl Terrain {
    pub fn is_passable(self) -> bool {
        self != Terrain::Blocked
    }

    /// The byte a terrain is sent as between processes.
    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Option<Terrain> {
        [
            Terrain::Blocked,
            Terrain::Ground,
            Terrain::Water,
            Terrain::Trees,
        ]
        .get(usize::from(code))
        .copied()
    }
}

/// Occupancy grid with a blocked border.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    width: u32,
    height: u32,
    /// `(width + 2) * (height + 2)` entries, border blocked.
    terrain: Vec<Terrain>,
}

impl Grid {
    /// An all-free grid. Fails for a zero or oversized side before allocating.
    pub fn new(width: u32, height: u32) -> Result<Self, GridError> {
        check_size(width, height)?;
        let stride = width as usize + 2;
        let mut terrain = vec![Terrain::Blocked; stride * (height as usize + 2)];
        for y in 0..height as usize {
            let row = (y + 1) * stride;
            terrain[row + 1..row + 1 + width as usize].fill(Terrain::Ground);
        }
        Ok(Self {
            width,
            height,
            terrain,
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Row length of the padded array.
    pub fn stride(&self) -> u32 {
        self.width + 2
    }

    /// Number of entries of the padded array: the size of any per-node table.
    pub fn node_count(&self) -> usize {
        self.terrain.len()
    }

    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// Node id of an in-map cell.
    pub fn node(&self, cell: Cell) -> NodeId {
        debug_assert!(self.contains(cell));
        padded_node(self.stride(), cell)
    }

    /// Map cell of a node id (inverse of [`Grid::node`]).
    pub fn cell(&self, node: NodeId) -> Cell {
        padded_cell(self.stride(), node)
    }

    /// Whether `node` names a cell of this map.
    pub fn is_map_node(&self, node: NodeId) -> bool {
        padded_is_map_node(self.stride(), self.height, node)
    }

    /// Passability of an in-map cell; cells outside the map are blocked.
    pub fn is_passable(&self, cell: Cell) -> bool {
        self.contains(cell) && self.terrain[self.node(cell) as usize].is_passable()
    }

    /// Passability by node id, border included (always blocked).
    pub fn is_passable_node(&self, node: NodeId) -> bool {
        self.terrain[node as usize].is_passable()
    }

    /// Terrain by node id, border included (always blocked).
    pub fn terrain_node(&self, node: NodeId) -> Terrain {
        self.terrain[node as usize]
    }

    pub fn terrain(&self, cell: Cell) -> Terrain {
        if self.contains(cell) {
            self.terrain[self.node(cell) as usize]
        } else {
            Terrain::Blocked
        }
    }

    /// The cells of `rect` as a map of their own (`rect`'s first cell its `(0, 0)`).
    ///
    /// # Panics
    /// If `rect` leaves the map.
    pub fn window(&self, rect: Rect) -> Grid {
        let mut window = Grid::new(rect.width, rect.height).expect("a rectangle of the map");
        window.copy_rect(self, rect, Cell::new(0, 0));
        window
    }

    /// Copies the cells of `from`'s rectangle `rect` here, its first cell to `to`.
    ///
    /// # Panics
    /// If either rectangle leaves its map.
    pub fn copy_rect(&mut self, from: &Grid, rect: Rect, to: Cell) {
        assert!(
            rect.x_end() <= from.width && rect.y_end() <= from.height,
            "{rect} leaves the map"
        );
        assert!(
            to.x + rect.width <= self.width && to.y + rect.height <= self.height,
            "{rect} does not fit at {to}"
        );
        for row in 0..rect.height {
            let source = from.node(Cell::new(rect.x, rect.y + row)) as usize;
            let target = self.node(Cell::new(to.x, to.y + row)) as usize;
            let width = rect.width as usize;
            self.terrain[target..target + width]
                .copy_from_slice(&from.terrain[source..source + width]);
        }
    }

    /// Makes a cell ground (passable) or blocked.
    pub fn set_passable(&mut self, cell: Cell, passable: bool) {
        let terrain = if passable {
            Terrain::Ground
        } else {
            Terrain::Blocked
        };
        self.set_terrain(cell, terrain);
    }

    pub fn set_terrain(&mut self, cell: Cell, terrain: Terrain) {
        assert!(self.contains(cell), "cell {cell} outside the map");
        let node = self.node(cell) as usize;
        self.terrain[node] = terrain;
    }

    /// The terrain of every cell as codes, row by row (for sharing with another process).
    pub fn terrain_codes(&self) -> Vec<u8> {
        (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| Cell::new(x, y)))
            .map(|cell| self.terrain(cell).code())
            .collect()
    }

    /// The terrain code of every node of the padded array, border included.
    pub fn padded_terrain_codes(&self) -> &[u8] {
        bytemuck::cast_slice(&self.terrain)
    }

    /// The grid whose terrain codes, row by row, are `codes`; `None` when the size or a code
    /// is wrong.
    pub fn from_terrain_codes(width: u32, height: u32, codes: &[u8]) -> Option<Grid> {
        let mut grid = Grid::new(width, height).ok()?;
        if codes.len() != width as usize * height as usize {
            return None;
        }
        for (i, &code) in codes.iter().enumerate() {
            let cell = Cell::new(i as u32 % width, i as u32 / width);
            grid.set_terrain(cell, Terrain::from_code(code)?);
        }
        Some(grid)
    }

    /// Checks that `start` and `goal` are passable cells of the map.
    pub fn check_query(&self, start: Cell, goal: Cell) -> Result<(), QueryError> {
        for (which, cell) in [("start", start), ("goal", goal)] {
            if !self.contains(cell) {
                return Err(QueryError::Outside {
                    which,
                    cell,
                    width: self.width,
                    height: self.height,
                });
            }
            if !self.is_passable(cell) {
                return Err(QueryError::Blocked { which, cell });
            }
        }
        Ok(())
    }

    /// Number of passable cells.
    pub fn free_cells(&self) -> usize {
        self.terrain.iter().filter(|t| t.is_passable()).count()
    }

    /// The passable cells, row by row from the top left.
    pub fn passable_cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.height)
            .flat_map(move |y| (0..self.width).map(move |x| Cell::new(x, y)))
            .filter(|&cell| self.is_passable(cell))
    }

    /// The paper's serial number of a cell (its eq. 2, 1-based, row by row).
    pub fn serial(&self, cell: Cell) -> u64 {
        cell.y as u64 * self.width as u64 + cell.x as u64 + 1
    }

    /// The cell of a paper serial number, if it lies on the map.
    pub fn from_serial(&self, serial: u64) -> Option<Cell> {
        let total = self.width as u64 * self.height as u64;
        if serial == 0 || serial > total {
            return None;
        }
        let i = serial - 1;
        Some(Cell::new(
            (i % self.width as u64) as u32,
            (i / self.width as u64) as u32,
        ))
    }
}

/// Node id of a cell in a padded array with rows of `stride` entries.
pub(crate) fn padded_node(stride: u32, cell: Cell) -> NodeId {
    (cell.y + 1) * stride + cell.x + 1
}

/// Cell of a node id in a padded array with rows of `stride` entries.
/// Whether a padded node id names a cell of a `width` x `height` map (not the border, not
/// beyond the table): the check for node ids that arrive from another process.
pub(crate) fn padded_is_map_node(stride: u32, height: u32, node: NodeId) -> bool {
    let (x, y) = (node % stride, node / stride);
    (1..=stride - 2).contains(&x) && (1..=height).contains(&y)
}

pub(crate) fn padded_cell(stride: u32, node: NodeId) -> Cell {
    Cell::new(node % stride - 1, node / stride - 1)
}

/// Refuses sizes that are empty or too large, before anything is allocated.
pub fn check_size(width: u32, height: u32) -> Result<(), GridError> {
    let cells = width as u64 * height as u64;
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE || cells > MAX_CELLS {
        return Err(GridError { width, height });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terrain_codes_round_trip() {
        let mut grid = Grid::new(4, 3).unwrap();
        grid.set_terrain(Cell::new(1, 2), Terrain::Water);
        grid.set_passable(Cell::new(3, 0), false);
        let codes = grid.terrain_codes();
        assert_eq!(Grid::from_terrain_codes(4, 3, &codes), Some(grid));
        assert_eq!(Grid::from_terrain_codes(4, 3, &codes[1..]), None);
        assert_eq!(Grid::from_terrain_codes(4, 3, &[9; 12]), None);
    }

    #[test]
    fn node_and_cell_round_trip() {
        let grid = Grid::new(7, 5).unwrap();
        for y in 0..5 {
            for x in 0..7 {
                let c = Cell::new(x, y);
                assert_eq!(grid.cell(grid.node(c)), c);
            }
        }
    }

    #[test]
    fn border_is_blocked_and_inside_free() {
        let grid = Grid::new(3, 2).unwrap();
        let stride = grid.stride() as usize;
        let free: Vec<usize> = (0..grid.node_count())
            .filter(|&n| grid.is_passable_node(n as NodeId))
            .collect();
        assert_eq!(
            free,
            vec![
                stride + 1,
                stride + 2,
                stride + 3,
                2 * stride + 1,
                2 * stride + 2,
                2 * stride + 3
            ]
        );
        assert!(!grid.is_passable(Cell::new(3, 0)));
        assert!(!grid.is_passable(Cell::new(0, 2)));
    }

    #[test]
    fn serial_numbers_follow_the_paper() {
        // Paper eq. 2 with Nc columns: x = ((i - 1) mod Nc) + 1, y = int((i - 1) / Nc) + 1,
        // 1-based. Our cells are 0-based.
        let grid = Grid::new(4, 3).unwrap();
        assert_eq!(grid.serial(Cell::new(0, 0)), 1);
        assert_eq!(grid.serial(Cell::new(3, 0)), 4);
        assert_eq!(grid.serial(Cell::new(0, 1)), 5);
        assert_eq!(grid.serial(Cell::new(3, 2)), 12);
        for i in 1..=12 {
            let c = grid.from_serial(i).unwrap();
            assert_eq!(c.x as u64, (i - 1) % 4);
            assert_eq!(c.y as u64, (i - 1) / 4);
            assert_eq!(grid.serial(c), i);
        }
        assert_eq!(grid.from_serial(0), None);
        assert_eq!(grid.from_serial(13), None);
    }

    #[test]
    fn absurd_sizes_are_refused() {
        assert!(Grid::new(0, 5).is_err());
        assert!(Grid::new(1_000_000_000, 1).is_err());
        assert!(Grid::new(30_000, 30_000).is_err());
        assert!(Grid::new(1024, 1024).is_ok());
    }
}
