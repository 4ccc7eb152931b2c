//! The jump point maps of a grid and their jump tables, by terrain, each built the first time
//! a query asks for it: moves connect cells of one terrain, so a query runs on the map of its
//! start's terrain.

use crate::astar::{Outcome, SearchSpec, Status};
use crate::bitgrid::JumpMap;
use crate::engine::Engine;
use crate::grid::{Cell, Terrain};
use crate::heuristic::Heuristic;
use crate::jps::{Jps, jps_resume, jps_within};
use crate::jump_table::JumpTable;

/// Terrain codes ([`crate::grid::Terrain::code`]) index the maps.
const TERRAINS: usize = 4;

#[derive(Debug, Default)]
pub struct JumpMaps {
    maps: [Option<JumpMap>; TERRAINS],
    tables: [Option<JumpTable>; TERRAINS],
}

impl JumpMaps {
    /// Where `engine` (`jps` or `jps+`) reads the jumps of terrain `code` from, on a
    /// `width` x `height` map whose cells' codes `terrain(x, y)` gives: the map (and for
    /// `jps+` its table), built on first use.
    ///
    /// # Panics
    /// If `code` is not a terrain code, or `engine` is not jump point search.
    pub fn source(
        &mut self,
        engine: Engine,
        code: u8,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8,
    ) -> JumpSource<'_> {
        match engine {
            Engine::Jps => JumpSource::Scans(self.map(code, width, height, terrain)),
            Engine::JpsPlus => JumpSource::Table(self.table(code, width, height, terrain)),
            Engine::Astar => panic!("A* reads no jumps"),
        }
    }

    /// [`Self::source`] once it has been built.
    pub fn built(&self, engine: Engine, code: u8) -> Option<JumpSource<'_>> {
        let code = usize::from(code);
        match engine {
            Engine::Jps => self.maps.get(code)?.as_ref().map(JumpSource::Scans),
            Engine::JpsPlus => self.tables.get(code)?.as_ref().map(JumpSource::Table),
            Engine::Astar => None,
        }
    }

    fn map(
        &mut self,
        code: u8,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8,
    ) -> &JumpMap {
        self.maps[usize::from(code)]
            .get_or_insert_with(|| JumpMap::from_fn(width, height, |x, y| terrain(x, y) == code))
    }

    fn table(
        &mut self,
        code: u8,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8,
    ) -> &JumpTable {
        if self.tables[usize::from(code)].is_none() {
            let table = JumpTable::new(self.map(code, width, height, terrain));
            self.tables[usize::from(code)] = Some(table);
        }
        self.tables[usize::from(code)].as_ref().expect("just built")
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
        if engine.is_jump_point_search() {
            for code in passable {
                self.source(engine, code, width, height, terrain);
            }
        }
    }
}

/// Where one query's jumps come from: the word scans of its terrain's map (`jps`) or the
/// map's jump table (`jps+`). The search is the same generic code on either; this is the one
/// place that picks.
#[derive(Debug, Clone, Copy)]
pub enum JumpSource<'a> {
    Scans(&'a JumpMap),
    Table(&'a JumpTable),
}

/// Runs `$call` with `$jumps` bound to the source's map or table.
macro_rules! on_source {
    ($source:expr, $jumps:ident => $call:expr) => {
        match $source {
            JumpSource::Scans($jumps) => $call,
            JumpSource::Table($jumps) => $call,
        }
    };
}

impl JumpSource<'_> {
    /// [`Jps::begin`] on this source.
    pub fn begin(self, search: &mut Jps, spec: SearchSpec) {
        on_source!(self, jumps => search.begin(jumps, spec))
    }

    /// [`Jps::expand`] on this source.
    pub fn expand(self, search: &mut Jps, budget: u64) -> Status {
        on_source!(self, jumps => search.expand(jumps, budget))
    }

    /// [`jps_within`] on this source.
    pub fn search_within(
        self,
        search: &mut Jps,
        start: Cell,
        goal: Cell,
        heuristic: Heuristic,
        limit: u64,
    ) -> Option<Outcome> {
        on_source!(self, jumps => jps_within(search, jumps, start, goal, heuristic, limit))
    }

    /// [`jps_resume`] on this source.
    pub fn resume(self, search: &mut Jps, goal: Cell, limit: u64) -> Option<Outcome> {
        on_source!(self, jumps => jps_resume(search, jumps, goal, limit))
    }
}
