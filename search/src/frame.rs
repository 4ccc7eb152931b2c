//! Where a map lies in the world: the map frame of ROS (map_server's `resolution` and
//! `origin`), and the conversions between its metres and the grid's cells.

use crate::{Cell, Grid};

/// Where a map lies in the world: metres per cell, and the pose of the lower-left corner.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MapFrame {
    pub resolution: f64,
    /// `[x, y, yaw]`: metres, metres, radians.
    pub origin: [f64; 3],
    /// Rows of the map (row 0 is the top, so it is the farthest from the origin).
    pub height: u32,
    pub width: u32,
}

impl MapFrame {
    /// A frame with its origin at the map's lower-left corner and no rotation.
    pub fn at_origin(grid: &Grid, resolution: f64) -> Self {
        Self {
            resolution,
            origin: [0.0, 0.0, 0.0],
            height: grid.height(),
            width: grid.width(),
        }
    }

    /// The world position of a point given in cell units (x right, y down from the top).
    pub fn to_world(&self, x: f64, y: f64) -> [f64; 2] {
        let local = [
            x * self.resolution,
            (f64::from(self.height) - y) * self.resolution,
        ];
        let (sin, cos) = self.origin[2].sin_cos();
        [
            self.origin[0] + cos * local[0] - sin * local[1],
            self.origin[1] + sin * local[0] + cos * local[1],
        ]
    }

    /// The centre of a cell, in the world.
    pub fn cell_centre(&self, cell: Cell) -> [f64; 2] {
        self.to_world(f64::from(cell.x) + 0.5, f64::from(cell.y) + 0.5)
    }

    /// A world point in cell units (x right, y down from the top): [`Self::to_world`]
    /// undone.
    pub fn to_cells(&self, world: [f64; 2]) -> [f64; 2] {
        let [lx, ly] = self.local(world);
        [
            lx / self.resolution,
            f64::from(self.height) - ly / self.resolution,
        ]
    }

    /// A world point in metres from the lower-left corner, along the map's own axes.
    fn local(&self, world: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (world[0] - self.origin[0], world[1] - self.origin[1]);
        let (sin, cos) = self.origin[2].sin_cos();
        [cos * dx + sin * dy, -sin * dx + cos * dy]
    }

    /// The cell a world point lies in, if it is on the map.
    pub fn cell_at(&self, world: [f64; 2]) -> Option<Cell> {
        let [lx, ly] = self.local(world);
        let column = (lx / self.resolution).floor();
        let row = f64::from(self.height) - (ly / self.resolution).floor() - 1.0;
        let inside = (0.0..f64::from(self.width)).contains(&column)
            && (0.0..f64::from(self.height)).contains(&row);
        inside.then(|| Cell::new(column as u32, row as u32))
    }
}
