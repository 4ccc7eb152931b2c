//! The jump point maps of a grid, their jump tables and the cells of weighted jump point
//! search, by terrain, each built the first time a query asks for it: moves connect cells of
//! one terrain, so a query runs on the map of its start's terrain.

use crate::astar::{Outcome, SearchSpec, Status};
use crate::bitgrid::JumpMap;
use crate::costs::{CostView, factors};
use crate::engine::Engine;
use crate::grid::{Cell, Terrain, padded_node};
use crate::heuristic::Heuristic;
use crate::jps::{Jps, jps_resume, jps_within};
use crate::jpsw::CostCells;
use crate::jump_table::JumpTable;
use crate::rect::Rect;

/// Terrain codes ([`crate::grid::Terrain::code`]) index the maps.
const TERRAINS: usize = 4;

#[derive(Debug, Default)]
pub struct JumpMaps {
    maps: [Option<JumpMap>; TERRAINS],
    tables: [Option<JumpTable>; TERRAINS],
    cost_cells: [Option<CostCells>; TERRAINS],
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
            Engine::Astar | Engine::Jpsw => panic!("{engine} reads no jump map"),
        }
    }

    /// [`Self::source`] once it has been built.
    pub fn built(&self, engine: Engine, code: u8) -> Option<JumpSource<'_>> {
        let code = usize::from(code);
        match engine {
            Engine::Jps => self.maps.get(code)?.as_ref().map(JumpSource::Scans),
            Engine::JpsPlus => self.tables.get(code)?.as_ref().map(JumpSource::Table),
            Engine::Astar | Engine::Jpsw => None,
        }
    }

    /// The cells weighted jump point search reads for terrain `code` on a `width` x `height`
    /// map whose cells' codes `terrain(x, y)` gives, each of the cost class `costs` gives it
    /// (every class 0, of factor 1, without costs), built on first use.
    ///
    /// # Panics
    /// If `code` is not a terrain code.
    pub fn cost_cells(
        &mut self,
        code: u8,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8,
        costs: Option<CostView<'_>>,
    ) -> &CostCells {
        self.cost_cells[usize::from(code)].get_or_insert_with(|| {
            let uniform = factors(0.0);
            let table = costs.map_or(&uniform, |costs| costs.factors());
            let ours = |x, y| terrain(x, y) == code;
            CostCells::new(width, height, ours, class_of(costs, width), table)
        })
    }

    /// [`Self::cost_cells`] once they have been built.
    pub fn built_cost_cells(&self, code: u8) -> Option<&CostCells> {
        self.cost_cells.get(usize::from(code))?.as_ref()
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

    /// Takes the cells of `rect` (the map changed there) into every map, table and set of
    /// cells built so far, rebuilding only what the change reaches (all of it when the change
    /// covers half the map or more: following it would cost more); `terrain` and `costs` are
    /// the changed map's, as [`Self::cost_cells`] reads them.
    pub fn update(
        &mut self,
        rect: Rect,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8 + Copy,
        costs: Option<CostView<'_>>,
    ) {
        let area = |w: u32, h: u32| u64::from(w) * u64::from(h);
        let anew = 2 * area(rect.width, rect.height) >= area(width, height);
        for code in 0..TERRAINS {
            let ours = |x, y| usize::from(terrain(x, y)) == code;
            if let Some(map) = &mut self.maps[code] {
                match anew {
                    true => *map = JumpMap::from_fn(width, height, ours),
                    false => map.update(rect, ours),
                }
                if let Some(table) = &mut self.tables[code] {
                    match anew {
                        true => *table = JumpTable::new(map),
                        false => table.update(map, rect),
                    }
                }
            }
            match &mut self.cost_cells[code] {
                Some(_) if anew => {
                    self.cost_cells[code] = None;
                    _ = self.cost_cells(code as u8, width, height, terrain, costs);
                }
                Some(cells) => cells.update(rect, ours, class_of(costs, width)),
                None => {}
            }
        }
    }

    /// Builds what `engine` needs (the maps for `jps`, the tables for `jps+`, the cells of
    /// `jpsw` on `costs`, nothing for `astar`) for every passable terrain of the map, so that
    /// no query pays for it.
    pub fn prepare(
        &mut self,
        engine: Engine,
        width: u32,
        height: u32,
        terrain: impl Fn(u32, u32) -> u8 + Copy,
        costs: Option<CostView<'_>>,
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
                Engine::Astar => {}
                Engine::Jpsw => _ = self.cost_cells(code, width, height, terrain, costs),
                Engine::Jps | Engine::JpsPlus => {
                    _ = self.source(engine, code, width, height, terrain)
                }
            }
        }
    }
}

/// The cost class of the cell `(x, y)` of a map `width` cells wide in `costs` (0 without).
fn class_of(costs: Option<CostView<'_>>, width: u32) -> impl Fn(u32, u32) -> u8 + '_ {
    move |x, y| {
        costs.map_or(0, |costs| {
            costs.class(padded_node(width + 2, Cell::new(x, y)))
        })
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

    /// [`crate::jps::sweep`] on this source: the stretches the expansion of the jump point at
    /// `here`, reached from `came`, covers.
    pub fn sweep(self, here: Cell, came: Option<Cell>, visit: impl FnMut(crate::jps::Stretch)) {
        on_source!(self, jumps => crate::jps::sweep(jumps, here, came, visit))
    }

    /// [`jps_resume`] on this source.
    pub fn resume(self, search: &mut Jps, goal: Cell, limit: u64) -> Option<Outcome> {
        on_source!(self, jumps => jps_resume(search, jumps, goal, limit))
    }
}
