//! The map a server plans on, and what a patch does to it: on an occupancy map, cells made
//! free or blocked, the planning map rebuilt around them by the server's [`MapSpec`]; on a
//! nav2 costmap (`serve --costmap`), planned on as it is, its values set (a free cell is cost
//! 0, a blocked one lethal) and split again where they changed.

use costmap::values::{LETHAL, UNKNOWN};
use costmap::{CostGrid, InflationError, split_costmap};
use planner::planning_map::{MapSpec, PlanningMap};
use search::{Cell, Grid, Rect};
use twinstar_api::{CellState, MapPatch, PatchKind};

/// What a server plans on.
#[derive(Debug, Clone)]
pub struct ServedMap {
    /// The obstacles the robot's body must clear.
    pub obstacles: Grid,
    /// Which cells are of unknown occupancy, when the map says.
    pub unknown: Option<Vec<bool>>,
    /// What the planner plans on.
    pub planning: PlanningMap,
    /// A costmap's values, when the server plans on one as it is.
    costmap: Option<Costmap>,
}

/// A nav2 costmap's values, row by row, and what its unknown cells are.
#[derive(Debug, Clone)]
struct Costmap {
    values: Vec<u8>,
    unknown_free: bool,
}

impl ServedMap {
    /// An occupancy map: `obstacles` (with `unknown`, when the map says), planned on as
    /// `planning` (the server's [`MapSpec`] made it).
    pub fn occupancy(obstacles: Grid, unknown: Option<Vec<bool>>, planning: PlanningMap) -> Self {
        Self {
            obstacles,
            unknown,
            planning,
            costmap: None,
        }
    }

    /// A nav2 costmap's `values` (row by row from the top left), split as `split` (by
    /// [`split_costmap`] with `unknown_free`), its costs weighing the moves at `weight`.
    pub fn costmap(values: Vec<u8>, unknown_free: bool, split: CostGrid, weight: f64) -> Self {
        let unknown = values.iter().map(|&value| value == UNKNOWN).collect();
        Self {
            obstacles: split.obstacles,
            unknown: Some(unknown),
            planning: PlanningMap::saved_costmap(split.planning, split.costs, weight),
            costmap: Some(Costmap {
                values,
                unknown_free,
            }),
        }
    }

    /// Why a patch's bytes `cells` cannot apply here, naming the first bad one.
    pub fn check(&self, patch: &MapPatch, cells: &[u8]) -> Result<(), String> {
        let kind = patch
            .kind()
            .map_err(|e| format!("patch version {}: {e}", patch.version))?;
        match (kind, &self.costmap) {
            (PatchKind::Costs, None) => Err(format!(
                "patch version {}: a patch of costmap values for a server on an occupancy \
                 map (it takes free and blocked cells; costmap values go to `serve --costmap`)",
                patch.version
            )),
            (PatchKind::Costs, Some(_)) => Ok(()),
            (PatchKind::Cells, _) => {
                match cells.iter().position(|&c| MapPatch::cell_state(c).is_err()) {
                    Some(at) => {
                        let (dx, dy) = (at as u32 % patch.width, at as u32 / patch.width);
                        Err(format!(
                            "patch version {}: cell ({}, {}) has state {}, which is none (0 free, 1 blocked)",
                            patch.version,
                            patch.x + dx,
                            patch.y + dy,
                            cells[at]
                        ))
                    }
                    None => Ok(()),
                }
            }
        }
    }

    /// Writes a checked patch's cells; the planning map follows in [`Self::rebuild`].
    pub fn apply(&mut self, patch: &MapPatch, cells: &[u8]) {
        let costs = patch.kind() == Ok(PatchKind::Costs);
        let width = self.obstacles.width() as usize;
        for (row, line) in cells.chunks(patch.width as usize).enumerate() {
            for (column, &byte) in line.iter().enumerate() {
                let cell = Cell::new(patch.x + column as u32, patch.y + row as u32);
                let at = cell.y as usize * width + cell.x as usize;
                let free = MapPatch::cell_state(byte) == Ok(CellState::Free);
                match &mut self.costmap {
                    Some(costmap) => {
                        costmap.values[at] = match (costs, free) {
                            (true, _) => byte,
                            (false, true) => 0,
                            (false, false) => LETHAL,
                        };
                    }
                    None => self.obstacles.set_passable(cell, free),
                }
                if let Some(unknown) = &mut self.unknown {
                    unknown[at] = costs && byte == UNKNOWN;
                }
            }
        }
    }

    /// Rebuilds the planning map where the patches applied in `rect` reach (by `spec` on an
    /// occupancy map; on a costmap, its cells in `rect` split again); returns the rectangle of
    /// the planning map that changed.
    pub fn rebuild(&mut self, spec: &MapSpec, rect: Rect) -> Result<Rect, InflationError> {
        let Some(costmap) = &self.costmap else {
            return spec.patch(&self.obstacles, &mut self.planning, rect);
        };
        let width = self.obstacles.width() as usize;
        let values: Vec<u8> = (rect.cells())
            .map(|cell| costmap.values[cell.y as usize * width + cell.x as usize])
            .collect();
        let split = split_costmap(rect.width, rect.height, &values, costmap.unknown_free)
            .expect("a rectangle of the map is a map");
        let (whole, at) = (
            Rect::whole(rect.width, rect.height),
            Cell::new(rect.x, rect.y),
        );
        self.obstacles.copy_rect(&split.obstacles, whole, at);
        self.planning.grid.copy_rect(&split.planning, whole, at);
        if let Some(costs) = &mut self.planning.costs {
            costs.copy_rect(&split.costs, whole, at);
        }
        Ok(rect)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use costmap::values::INSCRIBED;

    fn patch(kind: PatchKind, x: u32, y: u32, width: u32, height: u32) -> MapPatch {
        MapPatch {
            version: 1,
            x,
            y,
            width,
            height,
            kind: kind.code(),
            ..MapPatch::default()
        }
    }

    fn occupancy(grid: Grid) -> ServedMap {
        let planning = MapSpec::point(0.05).build(&grid).unwrap();
        ServedMap::occupancy(grid, None, planning)
    }

    #[test]
    fn a_patch_applies_row_by_row() {
        let mut map = occupancy(Grid::new(4, 3).unwrap());
        let p = patch(PatchKind::Cells, 1, 1, 3, 2);
        let cells = [1, 0, 1, 0, 1, 0];
        map.check(&p, &cells).unwrap();
        map.apply(&p, &cells);
        let rebuilt = map
            .rebuild(&MapSpec::point(0.05), Rect::new(1, 1, 3, 2))
            .unwrap();
        assert_eq!(rebuilt, Rect::new(1, 1, 3, 2).grown(1, 4, 3));
        let blocked: Vec<_> = (Rect::whole(4, 3).cells())
            .filter(|&c| !map.planning.grid.is_passable(c))
            .collect();
        assert_eq!(blocked, [Cell::new(1, 1), Cell::new(3, 1), Cell::new(2, 2)]);
    }

    #[test]
    fn bytes_a_server_cannot_take_are_refused_with_their_value() {
        let map = occupancy(Grid::new(4, 3).unwrap());
        let refused = map
            .check(&patch(PatchKind::Cells, 1, 1, 2, 1), &[0, 7])
            .unwrap_err();
        assert!(refused.contains("cell (2, 1) has state 7"), "{refused}");
        let costs = map
            .check(&patch(PatchKind::Costs, 0, 0, 1, 1), &[40])
            .unwrap_err();
        assert!(costs.contains("`serve --costmap`"), "{costs}");
        let unknown = MapPatch {
            kind: 9,
            ..patch(PatchKind::Cells, 0, 0, 1, 1)
        };
        assert!(map.check(&unknown, &[0]).unwrap_err().contains("9"));
    }

    /// On a costmap a patch of values lands where nav2 means them, and free and blocked cells
    /// are cost 0 and lethal.
    #[test]
    fn a_costmap_takes_values_and_cells() {
        let values = vec![0u8; 5 * 2];
        let split = split_costmap(5, 2, &values, false).unwrap();
        let mut map = ServedMap::costmap(values, false, split, 2.0);
        let costs = patch(PatchKind::Costs, 0, 0, 5, 1);
        let row = [17, 252, INSCRIBED, LETHAL, UNKNOWN];
        map.check(&costs, &row).unwrap();
        map.apply(&costs, &row);
        map.rebuild(&MapSpec::point(0.05), Rect::new(0, 0, 5, 1))
            .unwrap();
        let centre: Vec<bool> = (0..5)
            .map(|x| map.planning.grid.is_passable(Cell::new(x, 0)))
            .collect();
        let body: Vec<bool> = (0..5)
            .map(|x| map.obstacles.is_passable(Cell::new(x, 0)))
            .collect();
        assert_eq!(centre, [true, true, false, false, false]);
        assert_eq!(body, [true, true, true, false, false]);
        let layer = map.planning.costs.as_ref().unwrap();
        assert_eq!(
            (layer.cost(Cell::new(0, 0)), layer.cost(Cell::new(1, 0))),
            (17, 252)
        );
        assert_eq!(
            map.unknown.as_ref().unwrap()[..5],
            [false, false, false, false, true]
        );
        let cells = patch(PatchKind::Cells, 0, 0, 2, 1);
        map.apply(
            &cells,
            &[
                CellState::Blocked.code() as u8,
                CellState::Free.code() as u8,
            ],
        );
        map.rebuild(&MapSpec::point(0.05), Rect::new(0, 0, 2, 1))
            .unwrap();
        assert!(!map.obstacles.is_passable(Cell::new(0, 0)));
        assert!(map.planning.grid.is_passable(Cell::new(1, 0)));
        assert_eq!(
            map.planning.costs.as_ref().unwrap().cost(Cell::new(1, 0)),
            0
        );
    }
}
