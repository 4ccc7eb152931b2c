//! Weighted maps as Warthog reads them (`warthog --costs FILE`): a `.map` file whose
//! characters are terrains, and a costs file pricing each, one `<terrain> <cost>` a line; a
//! cost of 0 closes the terrain. Each cell's factor is its terrain's cost over the lowest
//! cost on the map, so a path's cost here times that lowest cost is Warthog's.

use super::parse_cells;
use crate::error::{LoadError, ParseErrorKind};
use crate::text::{MAP_FILE_LIMIT, YAML_FILE_LIMIT, read_text};
use search::Grid;
use search::costs::{CostLayer, Factors, MAX_COST, MoveCosts};
use std::collections::BTreeMap;
use std::path::Path;

/// What each terrain costs, from a costs file: each terrain's cost class (`None`: closed),
/// the classes being the free terrains' distinct costs, lowest first.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainCosts {
    class_of: BTreeMap<char, Option<u8>>,
    /// Each class's cost.
    levels: Vec<f64>,
}

/// A weighted map: the grid (terrains of cost 0 blocked), each free cell's cost class, the
/// factor of each class, and the lowest cost the factors are relative to.
#[derive(Debug, Clone)]
pub struct WeightedMap {
    pub grid: Grid,
    pub classes: CostLayer,
    pub factors: Factors,
    /// The lowest cost of a free cell: a path's cost in factors times this is its cost in
    /// the costs file's units.
    pub lowest_cost: f64,
}

impl WeightedMap {
    /// The moves weighted by the map's factors.
    pub fn move_costs(&self) -> MoveCosts {
        MoveCosts::with_factors(&self.grid, &self.classes, self.factors)
            .expect("factors are costs over the lowest cost: at least 1")
    }
}

/// Reads a costs file.
pub fn read_costs(path: &Path) -> Result<TerrainCosts, LoadError> {
    parse_costs(&read_text(path, "costs file", YAML_FILE_LIMIT)?, path)
}

/// Parses a costs file's text; `path` only names the source in errors.
pub fn parse_costs(text: &str, path: &Path) -> Result<TerrainCosts, LoadError> {
    let fail = |line: usize, kind: ParseErrorKind| LoadError::Parse {
        path: path.to_path_buf(),
        line,
        kind,
    };
    // Each terrain's cost, and the line that priced it.
    let mut costs: BTreeMap<char, (f64, usize)> = BTreeMap::new();
    let mut levels: Vec<f64> = Vec::new();
    for (number, line) in text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())) {
        if line.is_empty() {
            continue;
        }
        let mut fields = line.split_whitespace();
        let (Some(terrain), Some(cost), None) = (fields.next(), fields.next(), fields.next())
        else {
            return Err(fail(number, ParseErrorKind::CostLine(line.to_string())));
        };
        let mut chars = terrain.chars();
        let (Some(terrain), None) = (chars.next(), chars.next()) else {
            return Err(fail(number, ParseErrorKind::CostLine(line.to_string())));
        };
        let value = cost
            .parse::<f64>()
            .ok()
            .filter(|c| c.is_finite() && *c >= 0.0);
        let Some(value) = value else {
            let cost = cost.to_string();
            return Err(fail(number, ParseErrorKind::TerrainCost { terrain, cost }));
        };
        if let Some(&(_, first)) = costs.get(&terrain) {
            return Err(fail(
                number,
                ParseErrorKind::RepeatedTerrain { terrain, first },
            ));
        }
        if value > 0.0 && !levels.contains(&value) {
            if levels.len() > usize::from(MAX_COST) {
                return Err(fail(number, ParseErrorKind::TooManyCosts(levels.len() + 1)));
            }
            levels.push(value);
        }
        costs.insert(terrain, (value, number));
    }
    if costs.is_empty() {
        return Err(fail(text.lines().count().max(1), ParseErrorKind::Empty));
    }
    levels.sort_by(f64::total_cmp);
    let class_of = (costs.into_iter())
        .map(|(terrain, (cost, _))| {
            let class = levels.iter().position(|&l| l == cost).map(|k| k as u8);
            (terrain, class)
        })
        .collect();
    Ok(TerrainCosts { class_of, levels })
}

/// Reads a `.map` file whose characters are priced by `costs`.
pub fn read_weighted_map(path: &Path, costs: &TerrainCosts) -> Result<WeightedMap, LoadError> {
    parse_weighted_map(&read_text(path, "map file", MAP_FILE_LIMIT)?, path, costs)
}

/// Parses `.map` text priced by `costs`; `path` only names the source in errors.
pub fn parse_weighted_map(
    text: &str,
    path: &Path,
    costs: &TerrainCosts,
) -> Result<WeightedMap, LoadError> {
    let make = |width, height| Ok((Grid::new(width, height)?, CostLayer::new(width, height)));
    let (grid, classes) = parse_cells(text, path, make, |(grid, classes), cell, ch| {
        match costs.class_of.get(&ch) {
            Some(Some(class)) => classes
                .set(cell, *class)
                .expect("at most 253 classes, each a cost"),
            Some(None) => grid.set_passable(cell, false),
            None => {
                return Err(ParseErrorKind::UnpricedTerrain {
                    found: ch,
                    column: cell.x as usize + 1,
                });
            }
        }
        Ok(())
    })?;
    let lowest_cost = costs.levels.first().copied().unwrap_or(1.0);
    let mut factors: Factors = [1.0; MAX_COST as usize + 1];
    for (class, level) in costs.levels.iter().enumerate() {
        factors[class] = level / lowest_cost;
    }
    Ok(WeightedMap {
        grid,
        classes,
        factors,
        lowest_cost,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use search::Cell;

    fn costs(text: &str) -> Result<TerrainCosts, LoadError> {
        parse_costs(text, Path::new("c.costs"))
    }

    /// A map priced by its costs file: cost 0 closes a terrain, the factors are the costs
    /// over the lowest, and the cells keep their classes.
    #[test]
    fn terrains_are_priced_by_the_costs_file() {
        let table = costs(". 2\na 3\nb 8\n@ 0\n").unwrap();
        let text = "type octile\nheight 2\nwidth 3\nmap\n.ab\n@..\n";
        let map = parse_weighted_map(text, Path::new("w.map"), &table).unwrap();
        assert_eq!(map.lowest_cost, 2.0);
        assert!(!map.grid.is_passable(Cell::new(0, 1)));
        let factor = |x, y| map.factors[usize::from(map.classes.cost(Cell::new(x, y)))];
        assert_eq!([factor(0, 0), factor(1, 0), factor(2, 0)], [1.0, 1.5, 4.0]);
        assert_eq!(factor(2, 1), 1.0);
    }

    /// Each bad line or terrain is refused with its file, line and value.
    #[test]
    fn bad_costs_and_unpriced_terrains_are_refused_with_their_line() {
        let cases = [
            (
                ". 1\na\n",
                "c.costs:2: expected `<terrain> <cost>`, found `a`",
            ),
            (
                ". 1\nab 2\n",
                "c.costs:2: expected `<terrain> <cost>`, found `ab 2`",
            ),
            (". -1\n", "c.costs:1: terrain '.' costs `-1`"),
            (". NaN\n", "c.costs:1: terrain '.' costs `NaN`"),
            (
                ". 1\n. 2\n",
                "c.costs:2: terrain '.' is priced a second time (first at line 1)",
            ),
            ("\n", "c.costs:1: the file is empty"),
        ];
        for (text, says) in cases {
            let error = costs(text).unwrap_err().to_string();
            assert!(error.starts_with(says), "{text:?}: {error}");
        }
        // 254 terrains of 254 costs: one more than there are cost classes.
        let many: String = (0..254u32)
            .map(|k| format!("{} {}\n", char::from_u32(0x100 + k).unwrap(), k + 1))
            .collect();
        let error = costs(&many).unwrap_err().to_string();
        assert_eq!(
            error,
            "c.costs:254: the costs file has 254 different costs of free terrain: at most 253"
        );
        let table = costs(". 1\n").unwrap();
        let text = "type octile\nheight 1\nwidth 2\nmap\n.x\n";
        let error = parse_weighted_map(text, Path::new("w.map"), &table).unwrap_err();
        assert_eq!(
            error.to_string(),
            "w.map:5: terrain 'x' at column 2 has no cost in the costs file"
        );
    }
}
