//! The map under a picture's strokes as one image: terrain, unknown space, the margin the
//! robot's centre keeps, the costs or the cells the searches closed. One pixel a cell, or,
//! when the view has more cells than the drawing has pixels, one pixel a block of cells,
//! coloured by what matters most in it (an obstacle above all), so that thin walls stay.

use crate::colours::*;
use crate::view::View;
use crate::{PictureError, Scene};
use search::Cell;
use search::grid::Terrain;

/// How much a cell's colour matters when a block of cells becomes one pixel.
fn rank(colour: [u8; 3]) -> u8 {
    match colour {
        BLOCKED => 6,
        OTHER_TERRAIN => 5,
        BOTH | FORWARD | BACKWARD => 4,
        MARGIN_CELL => 3,
        UNKNOWN => 2,
        FREE => 0,
        _ => 1, // a cost
    }
}

/// The view's raster as PNG bytes, with its size in pixels.
pub fn map_raster(scene: &Scene<'_>, view: &View) -> Result<(Vec<u8>, u32, u32), PictureError> {
    let grid = scene.obstacles;
    let width = grid.width() as usize;
    let explored = explored_bits(scene);
    let colour = |cell: Cell| -> [u8; 3] {
        let i = cell.y as usize * width + cell.x as usize;
        match grid.terrain(cell) {
            Terrain::Ground if scene.grown.is_some_and(|g| !g.is_passable(cell)) => MARGIN_CELL,
            Terrain::Ground => match explored.as_ref().map_or(0, |e| e[i]) {
                1 => FORWARD,
                2 => BACKWARD,
                3 => BOTH,
                _ => scene.costs.map_or(FREE, |c| cost_colour(c.cost(cell))),
            },
            Terrain::Blocked if scene.unknown.is_some_and(|u| u[i]) => UNKNOWN,
            Terrain::Blocked => BLOCKED,
            _ => OTHER_TERRAIN,
        }
    };
    // Cells a pixel, so that the raster has no more pixels than the drawing.
    let block = (1.0 / view.scale).ceil().max(1.0) as u32;
    let (w, h) = (view.width.div_ceil(block), view.height.div_ceil(block));
    let mut image = image::RgbImage::new(w, h);
    for py in 0..h {
        for px in 0..w {
            let mut best = FREE;
            for dy in 0..block {
                for dx in 0..block {
                    let (x, y) = (px * block + dx, py * block + dy);
                    if x < view.width && y < view.height {
                        let c = colour(Cell::new(view.x0 + x, view.y0 + y));
                        if rank(c) > rank(best) || (dx, dy) == (0, 0) {
                            best = c;
                        }
                    }
                }
            }
            image.put_pixel(px, py, image::Rgb(best));
        }
    }
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(PictureError::Encode)?;
    Ok((bytes, w, h))
}

/// Which side closed each cell (bit 1 forward, bit 2 backward), when the picture shows it:
/// not under costs, whose gradient it would hide.
fn explored_bits(scene: &Scene<'_>) -> Option<Vec<u8>> {
    let explored = scene.explored.filter(|_| scene.costs.is_none())?;
    let grid = scene.obstacles;
    let (w, h) = (grid.width(), grid.height());
    let mut seen = vec![0u8; w as usize * h as usize];
    for (bit, cells) in [(1u8, &explored.forward), (2u8, &explored.backward)] {
        for c in cells.iter().filter(|c| c.x < w && c.y < h) {
            seen[c.y as usize * w as usize + c.x as usize] |= bit;
        }
    }
    Some(seen)
}
