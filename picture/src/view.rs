//! Which part of the map a picture shows, and at what scale: by default the cells whose
//! occupancy is known and the query, with a margin (a map_saver map is mostly unknown space
//! around the part the robot saw), drawn so that its longer side has the size asked for.

use crate::Scene;
use search::Cell;

/// How a picture is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Pixels of the map drawing's longer side.
    pub size: u32,
    /// Show the whole map, unknown space included.
    pub whole_map: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            size: DEFAULT_SIZE,
            whole_map: false,
        }
    }
}

/// The default [`Options::size`].
pub const DEFAULT_SIZE: u32 = 760;

/// A rectangle of cells, drawn at `scale` pixels a cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub x0: u32,
    pub y0: u32,
    pub width: u32,
    pub height: u32,
    pub scale: f64,
}

impl View {
    /// The view of `scene` under `options`.
    pub fn of(scene: &Scene<'_>, options: Options) -> Self {
        let grid = scene.obstacles;
        let (w, h) = (grid.width(), grid.height());
        let whole = (0, 0, w - 1, h - 1);
        let mut bounds = match (scene.unknown, options.whole_map) {
            (Some(unknown), false) => known_bounds(unknown, w).unwrap_or(whole),
            _ => whole,
        };
        let query = [scene.start, scene.goal]
            .into_iter()
            .chain(scene.path.iter().copied());
        for cell in query {
            bounds = include(bounds, cell);
        }
        if bounds != whole {
            // A margin of a twentieth of the view, at least 5 cells.
            let margin = ((bounds.2 - bounds.0).max(bounds.3 - bounds.1) / 20).max(5);
            bounds = (
                bounds.0.saturating_sub(margin),
                bounds.1.saturating_sub(margin),
                (bounds.2 + margin).min(w - 1),
                (bounds.3 + margin).min(h - 1),
            );
        }
        let (width, height) = (bounds.2 - bounds.0 + 1, bounds.3 - bounds.1 + 1);
        Self {
            x0: bounds.0,
            y0: bounds.1,
            width,
            height,
            scale: f64::from(options.size) / f64::from(width.max(height)),
        }
    }

    /// The drawing's size in pixels.
    pub fn pixels(&self) -> (f64, f64) {
        (
            f64::from(self.width) * self.scale,
            f64::from(self.height) * self.scale,
        )
    }

    /// Pixels from the drawing's top left of the point `(x, y)` in cell units of the map.
    pub fn at(&self, x: f64, y: f64) -> (f64, f64) {
        (
            (x - f64::from(self.x0)) * self.scale,
            (y - f64::from(self.y0)) * self.scale,
        )
    }
}

/// The smallest rectangle `(x0, y0, x1, y1)` (inclusive) holding every known cell.
fn known_bounds(unknown: &[bool], width: u32) -> Option<(u32, u32, u32, u32)> {
    let mut bounds: Option<(u32, u32, u32, u32)> = None;
    for (i, _) in unknown.iter().enumerate().filter(|(_, u)| !**u) {
        let cell = Cell::new(i as u32 % width, i as u32 / width);
        bounds = Some(match bounds {
            None => (cell.x, cell.y, cell.x, cell.y),
            Some(b) => include(b, cell),
        });
    }
    bounds
}

fn include(b: (u32, u32, u32, u32), c: Cell) -> (u32, u32, u32, u32) {
    (b.0.min(c.x), b.1.min(c.y), b.2.max(c.x), b.3.max(c.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_cells_bound_the_view() {
        // A 10 x 4 map with two known cells.
        let mut unknown = vec![true; 40];
        unknown[12] = false; // (2, 1)
        unknown[36] = false; // (6, 3)
        assert_eq!(known_bounds(&unknown, 10), Some((2, 1, 6, 3)));
        assert_eq!(known_bounds(&[true; 4], 2), None);
    }
}
