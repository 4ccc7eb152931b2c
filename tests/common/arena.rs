//! A real-looking robot map, written pixel by pixel: the TurtleBot3 world's thresholds and
//! resolution, mostly unknown space around a small walled arena, an origin that is not zero
//! and a yaw, as map_saver writes a robot's map.

use super::ros::Place;
use super::write;
use std::path::{Path, PathBuf};

pub const WIDTH: u32 = 384;
pub const HEIGHT: u32 = 384;
pub const RESOLUTION: f64 = 0.05;
pub const ORIGIN: [f64; 3] = [-10.0, -10.0, 0.3];
/// The square pillar's centre, metres in the map frame, and its side in cells.
pub const PILLAR: [f64; 2] = [-0.3, 0.6];
pub const PILLAR_CELLS: u32 = 6;

/// Where the arena lies: frame `map`, [`RESOLUTION`], [`ORIGIN`].
pub fn place() -> Place {
    Place {
        frame: "map".into(),
        resolution: RESOLUTION,
        origin: ORIGIN,
        height: HEIGHT,
    }
}

/// The map-frame position of a cell-unit point (x right, y down from the top).
pub fn to_world(x: f64, y: f64) -> [f64; 2] {
    place().world(x, y)
}

/// The cell (x right, y down from the top) a map-frame point lies in.
pub fn cell_of(world: [f64; 2]) -> (u32, u32) {
    let [x, y] = world;
    let cell = place().cell_of(ros_msgs::Point { x, y, z: 0.0 });
    (cell.x, cell.y)
}

/// What the map shows at a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seen {
    Unknown,
    Free,
    Occupied,
}

/// The arena: a walled octagon of 4 x 3 m around the world's origin, with four round posts
/// and a square pillar at [`PILLAR`]; unknown outside.
pub fn seen(x: u32, y: u32) -> Seen {
    let (cx, cy) = cell_of([0.0, 0.0]);
    let (px, py) = cell_of(PILLAR);
    let half = PILLAR_CELLS / 2;
    let (dx, dy) = (x as i64 - cx as i64, y as i64 - cy as i64);
    let octagon = |r: i64, s: i64| dx.abs() < r && dy.abs() < s && dx.abs() + dy.abs() < r + s - 12;
    let inside = octagon(40, 30);
    let wall = inside && !octagon(38, 28);
    let post = [(-22, -15), (22, -15), (-22, 15), (22, 15)]
        .iter()
        .any(|&(ox, oy)| (dx - ox).pow(2) + (dy - oy).pow(2) <= 9);
    let pillar = (px - half..px + half).contains(&x) && (py - half..py + half).contains(&y);
    match (inside, wall || pillar || post) {
        (false, _) => Seen::Unknown,
        (true, true) => Seen::Occupied,
        (true, false) => Seen::Free,
    }
}

/// Writes the arena as map_saver does (`arena.yaml` and its image, trinary) into `dir`.
pub fn write_map(dir: &Path) -> PathBuf {
    let image = image::GrayImage::from_fn(WIDTH, HEIGHT, |x, y| {
        image::Luma([match seen(x, y) {
            Seen::Unknown => 205,
            Seen::Occupied => 0,
            Seen::Free => 254,
        }])
    });
    image.save(dir.join("arena.pgm.png")).unwrap();
    write(
        dir,
        "arena.yaml",
        &format!(
            "image: arena.pgm.png\nmode: trinary\nresolution: {RESOLUTION}\norigin: [{}, {}, {}]\n\
             negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            ORIGIN[0], ORIGIN[1], ORIGIN[2]
        ),
    )
}
