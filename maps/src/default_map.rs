//! The map built into the binary, so that `twinstar plan` works with no files: a 64 x 48
//! warehouse floor with offices, shelving aisles, pillars and a diagonal wall.

use crate::movingai::parse_map;
use search::{Cell, Grid};
use std::path::Path;

/// The `.map` text.
pub const DEFAULT_MAP_TEXT: &str = include_str!("../maps/default.map");
/// Name shown for the embedded map.
pub const DEFAULT_MAP_NAME: &str = "embedded:warehouse-64x48";
/// Default query: from the far office to the loading bay.
pub const DEFAULT_START: Cell = Cell::new(2, 2);
pub const DEFAULT_GOAL: Cell = Cell::new(60, 38);

pub fn default_map() -> Grid {
    parse_map(DEFAULT_MAP_TEXT, Path::new(DEFAULT_MAP_NAME)).expect("embedded map is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_map_parses_and_default_query_is_posable() {
        let grid = default_map();
        assert_eq!((grid.width(), grid.height()), (64, 48));
        grid.check_query(DEFAULT_START, DEFAULT_GOAL).unwrap();
    }
}
