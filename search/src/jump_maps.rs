//! The jump point maps of a grid and their jump tables, by terrain, each built the first time
//! a query asks for it: moves connect cells of one terrain, so a query runs on the map of its
//! start's terrain.

use crate::bitgrid::JumpMap;
use crate::engine::Engine;
use crate::grid::Terrain;
use crate::jump_table::JumpTable;

/// Terrain codes ([`crate::grid::Terrain::code`]) index the maps.
const TERRAINS: usize = 4;

#[derive(Debug, Default)]
pub struct JumpMaps {
    maps: [Option<JumpMap>; TERRAINS],
    tables: [Option<JumpTable>; TERRAINS],
}

impl JumpMaps {
    /// The map of the cells of terrain `code` on a `width` x `height` map whose cells' codes
    /// `terrain(x, y)` gives, built on first use.
    ///
    /// # Panics
    /// If `code` is not a terrain code.
    pub fn get(
        &mut self,
        code: u8,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8,
    ) -> &JumpMap {
        self.maps[usize::from(code)]
            .get_or_insert_with(|| JumpMap::from_fn(width, height, |x, y| terrain(x, y) == code))
    }

    /// The jump table of that map, built on first use.
    pub fn table(
        &mut self,
        code: u8,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8,
    ) -> &JumpTable {
        if self.tables[usize::from(code)].is_none() {
            let table = JumpTable::new(self.get(code, width, height, terrain));
            self.tables[usize::from(code)] = Some(table);
        }
        self.built_table(code).expect("just built")
    }

    /// Builds what `engine` needs (the maps for `jps`, the tables for `jps+`, nothing for
    /// `astar`) for every passable terrain of the map, so that no query pays for it.
    pub fn prepare(
        &mut self,
        engine: Engine,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8 + Copy,
    ) {
        let mut present = [false; TERRAINS];
        for y in 0..height {
            for x in 0..width {
                present[usize::from(terrain(x, y)) % TERRAINS] = true;
            }
        }
        let passable = (0..TERRAINS as u8)
            .filter(|&code| present[usize::from(code)])
            .filter(|&code| Terrain::from_code(code).is_some_and(Terrain::is_passable));
        for code in passable {
            match engine {
                Engine::Jps => {
                    self.get(code, width, height, terrain);
                }
                Engine::JpsPlus => {
                    self.table(code, width, height, terrain);
                }
                Engine::Astar => {}
            }
        }
    }

    /// The map of terrain `code`, if it has been built.
    pub fn built(&self, code: u8) -> Option<&JumpMap> {
        self.maps.get(usize::from(code))?.as_ref()
    }

    /// The jump table of terrain `code`, if it has been built.
    pub fn built_table(&self, code: u8) -> Option<&JumpTable> {
        self.tables.get(usize::from(code))?.as_ref()
    }
}
