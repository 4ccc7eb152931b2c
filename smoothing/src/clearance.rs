//! Exact distances between the robot's disc and the blocked cells.
//!
//! Cell `(x, y)` is the unit square `[x, x+1] × [y, y+1]`; the robot collides when its disc
//! overlaps a blocked square or leaves the map (the outside counts as blocked).

use nalgebra::Vector2;
use search::grid::Terrain;
use search::{Cell, Grid};

pub type Point = Vector2<f64>;

/// The obstacles of a map for a robot on one terrain, for distance queries: every cell of
/// another terrain (water and trees for a robot on ground) is an obstacle too.
#[derive(Debug, Clone, Copy)]
pub struct Obstacles<'a> {
    grid: &'a Grid,
    terrain: Terrain,
}

impl<'a> Obstacles<'a> {
    /// Obstacles for a robot on ground.
    pub fn new(grid: &'a Grid) -> Self {
        Self::on(grid, Terrain::Ground)
    }

    /// Obstacles for a robot on `terrain`.
    pub fn on(grid: &'a Grid, terrain: Terrain) -> Self {
        Self { grid, terrain }
    }

    fn blocked(&self, x: i64, y: i64) -> bool {
        x < 0
            || y < 0
            || x >= i64::from(self.grid.width())
            || y >= i64::from(self.grid.height())
            || self.grid.terrain(Cell::new(x as u32, y as u32)) != self.terrain
    }

    /// Blocked cells whose squares lie within `reach` of `p`'s bounding box.
    fn blocked_near(&self, p: Point, reach: f64) -> impl Iterator<Item = (i64, i64)> + '_ {
        let (x0, x1) = ((p.x - reach).floor() as i64, (p.x + reach).floor() as i64);
        let (y0, y1) = ((p.y - reach).floor() as i64, (p.y + reach).floor() as i64);
        (y0..=y1)
            .flat_map(move |y| (x0..=x1).map(move |x| (x, y)))
            .filter(|&(x, y)| self.blocked(x, y))
    }

    /// Distance from `p` to the nearest blocked square, or `reach` when none is closer.
    pub fn clearance(&self, p: Point, reach: f64) -> f64 {
        self.blocked_near(p, reach)
            .map(|(x, y)| point_to_square_squared(p, x, y))
            .fold(reach * reach, f64::min)
            .sqrt()
    }

    /// Whether a disc of `radius` at `p` touches no blocked square.
    pub fn disc_is_free(&self, p: Point, radius: f64) -> bool {
        self.clearance(p, radius) >= radius
    }

    /// Whether a disc of `radius` can slide from `a` to `b` without touching a blocked square.
    pub fn segment_is_free(&self, a: Point, b: Point, radius: f64) -> bool {
        // Every cell within `radius` of the segment is within `radius + step` of a sample
        // taken every `step`; each candidate is then measured against the whole segment.
        let step = 0.5;
        let samples = ((b - a).norm() / step).ceil().max(1.0) as usize;
        (0..=samples).all(|i| {
            let p = a + (b - a) * (i as f64 / samples as f64);
            self.blocked_near(p, radius + step)
                .all(|(x, y)| segment_to_square(a, b, x, y) >= radius)
        })
    }
}

/// The map `robot`'s centre plans on: [`inflate`] by its radius.
pub fn inflate_for(grid: &Grid, robot: &crate::Robot) -> Grid {
    inflate(grid, robot.radius_cells())
}

/// The map as the robot's centre sees it: a cell is blocked when a disc of `radius` at its
/// centre would touch an obstacle (a cell not of ground) or leave the map. A grid path on
/// this map keeps the robot clear at every cell centre.
///
/// Exactly [`Obstacles::disc_is_free`] at every cell centre, in O(cells x radius) instead of
/// O(cells x radius^2): the distance from a centre to a square is separable
/// (`max(0, |dx| - 1/2)^2 + max(0, |dy| - 1/2)^2`) and grows with `|dx|`, so the nearest
/// square of each row is the one nearest along the row, found for every cell in two sweeps;
/// each cell then looks up the rows within its radius.
pub fn inflate(grid: &Grid, radius: f64) -> Grid {
    let (width, height) = (grid.width() as usize, grid.height() as usize);
    // Rows and columns further than this cannot touch the disc.
    let reach = radius.max(0.0).ceil().min(f64::from(u16::MAX - 1)) as usize;
    let cap = (reach + 1) as u16;
    let blocked =
        |x: usize, y: usize| grid.terrain(Cell::new(x as u32, y as u32)) != Terrain::Ground;
    // Per cell, how far along its row the nearest obstacle is (the map's sides count),
    // capped where it no longer matters.
    let mut along = vec![cap; width * height];
    for y in 0..height {
        let row = &mut along[y * width..(y + 1) * width];
        let mut distance = 0usize; // to the left side, just outside column 0
        for (x, slot) in row.iter_mut().enumerate() {
            distance = if blocked(x, y) { 0 } else { distance + 1 };
            *slot = distance.min(usize::from(cap)) as u16;
        }
        distance = 0; // to the right side
        for (x, slot) in row.iter_mut().enumerate().rev() {
            distance = if blocked(x, y) { 0 } else { distance + 1 };
            *slot = (*slot).min(distance.min(usize::from(cap)) as u16);
        }
    }
    let gap = |cells: usize| (cells as f64 - 0.5).max(0.0);
    let mut inflated = grid.clone();
    for y in 0..height {
        for x in 0..width {
            let cell = Cell::new(x as u32, y as u32);
            if !grid.is_passable(cell) {
                continue;
            }
            let mut nearest = radius * radius;
            for dy in 0..=reach {
                let vertical = gap(dy).powi(2);
                if vertical >= nearest {
                    break;
                }
                for row in [y.checked_sub(dy), Some(y + dy)] {
                    // Rows outside the map are obstacles all along.
                    let across = match row {
                        Some(row) if row < height => gap(usize::from(along[row * width + x])),
                        _ => 0.0,
                    };
                    nearest = nearest.min(across * across + vertical);
                }
            }
            if nearest.sqrt() < radius {
                inflated.set_passable(cell, false);
            }
        }
    }
    inflated
}

/// Distance from a point to the unit square of cell `(x, y)` (0 inside).
pub fn point_to_square(p: Point, x: i64, y: i64) -> f64 {
    point_to_square_squared(p, x, y).sqrt()
}

fn point_to_square_squared(p: Point, x: i64, y: i64) -> f64 {
    let (x, y) = (x as f64, y as f64);
    let dx = (x - p.x).max(0.0).max(p.x - (x + 1.0));
    let dy = (y - p.y).max(0.0).max(p.y - (y + 1.0));
    dx * dx + dy * dy
}

/// Distance from the segment `a`-`b` to the unit square of cell `(x, y)` (0 if they meet).
pub fn segment_to_square(a: Point, b: Point, x: i64, y: i64) -> f64 {
    if segment_meets_square(a, b, x as f64, y as f64) {
        return 0.0;
    }
    let (fx, fy) = (x as f64, y as f64);
    let corners = [
        Point::new(fx, fy),
        Point::new(fx + 1.0, fy),
        Point::new(fx, fy + 1.0),
        Point::new(fx + 1.0, fy + 1.0),
    ];
    corners
        .iter()
        .map(|&c| point_to_segment(c, a, b))
        .chain([point_to_square(a, x, y), point_to_square(b, x, y)])
        .fold(f64::INFINITY, f64::min)
}

pub fn point_to_segment(p: Point, a: Point, b: Point) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

/// Liang-Barsky: does the segment cross the square `[x, x+1] × [y, y+1]`?
fn segment_meets_square(a: Point, b: Point, x: f64, y: f64) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - x),
        (d.x, x + 1.0 - a.x),
        (-d.y, a.y - y),
        (d.y, y + 1.0 - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_with_block(w: u32, h: u32, blocked: &[(u32, u32)]) -> Grid {
        let mut grid = Grid::new(w, h).unwrap();
        for &(x, y) in blocked {
            grid.set_passable(Cell::new(x, y), false);
        }
        grid
    }

    #[test]
    fn distances_to_a_square() {
        assert_eq!(point_to_square(Point::new(0.5, 0.5), 0, 0), 0.0);
        assert_eq!(point_to_square(Point::new(2.5, 0.5), 0, 0), 1.5);
        assert!((point_to_square(Point::new(2.0, 2.0), 0, 0) - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(
            segment_to_square(Point::new(-1.0, 0.5), Point::new(3.0, 0.5), 1, 0),
            0.0
        );
        let d = segment_to_square(Point::new(-1.0, 2.5), Point::new(3.0, 2.5), 1, 0);
        assert!((d - 1.5).abs() < 1e-12);
        // A diagonal passing a square's corner.
        let d = segment_to_square(Point::new(0.0, 3.0), Point::new(3.0, 0.0), 2, 2);
        assert!((d - (1.0 / 2f64.sqrt())).abs() < 1e-12, "{d}");
    }

    /// The sweeps give exactly what the disc test gives at every cell centre, on maps with
    /// obstacles, water and the map's edges, for radii that are whole and not.
    #[test]
    fn inflation_agrees_with_the_disc_test() {
        use search::grid::Terrain;
        for seed in 0..12 {
            let mut grid =
                search::random::random_grid(23, 17, 0.08 + 0.02 * seed as f64, seed).unwrap();
            grid.set_terrain(Cell::new(11, 8), Terrain::Water);
            let obstacles = Obstacles::new(&grid);
            for radius in [
                0.0,
                0.3,
                0.5,
                std::f64::consts::FRAC_1_SQRT_2,
                1.0,
                1.2,
                2.0,
                2.5,
                3.7,
                6.0,
            ] {
                let inflated = inflate(&grid, radius);
                for y in 0..grid.height() {
                    for x in 0..grid.width() {
                        let cell = Cell::new(x, y);
                        let expected = grid.is_passable(cell)
                            && obstacles.disc_is_free(crate::keypoints::centre(cell), radius);
                        assert_eq!(
                            inflated.is_passable(cell),
                            expected,
                            "seed {seed}, radius {radius}, {cell}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn inflation_blocks_cells_whose_disc_would_touch() {
        let grid = grid_with_block(9, 9, &[(4, 4)]);
        let inflated = inflate(&grid, 1.0);
        assert!(!inflated.is_passable(Cell::new(3, 4)));
        // Diagonal neighbour: its centre is sqrt(0.5) from the block's corner.
        assert!(!inflated.is_passable(Cell::new(3, 3)));
        assert!(inflated.is_passable(Cell::new(2, 4)));
        // The edge: the first column's centre is 0.5 from the outside.
        assert!(!inflated.is_passable(Cell::new(0, 0)));
        assert!(inflated.is_passable(Cell::new(1, 1)));
    }

    #[test]
    fn discs_and_segments_against_the_map() {
        let grid = grid_with_block(10, 10, &[(5, 5)]);
        let obstacles = Obstacles::new(&grid);
        assert!(obstacles.disc_is_free(Point::new(2.5, 2.5), 1.0));
        assert!(!obstacles.disc_is_free(Point::new(4.5, 5.5), 1.0));
        // The map's edge counts as an obstacle.
        assert!(!obstacles.disc_is_free(Point::new(0.5, 5.0), 1.0));
        assert!(obstacles.disc_is_free(Point::new(1.0, 5.0), 1.0));
        // A row two cells above the block is clear for radius 1, one row above is not.
        assert!(obstacles.segment_is_free(Point::new(1.5, 3.5), Point::new(8.5, 3.5), 1.0));
        assert!(!obstacles.segment_is_free(Point::new(1.5, 4.5), Point::new(8.5, 4.5), 1.0));
        assert!((obstacles.clearance(Point::new(5.5, 2.5), 5.0) - 2.5).abs() < 1e-12);
    }
}
