//! Rectangles of cells: what a change of the map touched, and what must be rebuilt around it.
//! A map patched in place rebuilds what it derives (move tables, jump tables, costs) over the
//! rectangle the change reaches, not over the whole map.
//!
//! ```
//! use search::rect::Rect;
//!
//! let patch = Rect::new(10, 10, 8, 8);
//! // The cells whose moves can change: one step around it, within the 20 x 20 map.
//! assert_eq!(patch.grown(1, 20, 20), Rect::new(9, 9, 10, 10));
//! assert_eq!(patch.grown(5, 20, 20), Rect::new(5, 5, 15, 15));
//! assert_eq!(patch.union(Rect::new(0, 0, 1, 1)), Rect::new(0, 0, 18, 18));
//! ```

use crate::grid::Cell;

/// The cells `x..x + width` of the rows `y..y + height`; never empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Rect {
    /// # Panics
    /// If the rectangle is empty.
    pub fn new(x: u32, y: u32, width: u32, height: u32) -> Self {
        assert!(
            width > 0 && height > 0,
            "an empty rectangle ({width}x{height})"
        );
        Self {
            x,
            y,
            width,
            height,
        }
    }

    /// Every cell of a `width` x `height` map.
    pub fn whole(width: u32, height: u32) -> Self {
        Self::new(0, 0, width, height)
    }

    /// One past the last column.
    pub fn x_end(&self) -> u32 {
        self.x + self.width
    }

    /// One past the last row.
    pub fn y_end(&self) -> u32 {
        self.y + self.height
    }

    /// The cells within `by` steps along each axis, on a `width` x `height` map.
    pub fn grown(&self, by: u32, width: u32, height: u32) -> Self {
        let (x, y) = (self.x.saturating_sub(by), self.y.saturating_sub(by));
        let x_end = self.x_end().saturating_add(by).min(width);
        let y_end = self.y_end().saturating_add(by).min(height);
        Self::new(x, y, x_end - x, y_end - y)
    }

    /// The smallest rectangle holding both.
    pub fn union(&self, other: Rect) -> Self {
        let (x, y) = (self.x.min(other.x), self.y.min(other.y));
        let x_end = self.x_end().max(other.x_end());
        let y_end = self.y_end().max(other.y_end());
        Self::new(x, y, x_end - x, y_end - y)
    }

    pub fn contains(&self, cell: Cell) -> bool {
        (self.x..self.x_end()).contains(&cell.x) && (self.y..self.y_end()).contains(&cell.y)
    }

    /// Its cells, row by row.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (self.y..self.y_end())
            .flat_map(move |y| (self.x..self.x_end()).map(move |x| Cell::new(x, y)))
    }

    /// Its cells as cells of the rectangle `outer` holds it in (`outer`'s first cell is
    /// `(0, 0)`).
    ///
    /// # Panics
    /// If `outer` does not hold it.
    pub fn within(&self, outer: Rect) -> Self {
        assert!(
            outer.x <= self.x
                && outer.y <= self.y
                && self.x_end() <= outer.x_end()
                && self.y_end() <= outer.y_end(),
            "{self:?} is not inside {outer:?}"
        );
        Self::new(self.x - outer.x, self.y - outer.y, self.width, self.height)
    }
}

impl std::fmt::Display for Rect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cells ({}, {}) to ({}, {})",
            self.x,
            self.y,
            self.x_end() - 1,
            self.y_end() - 1
        )
    }
}
