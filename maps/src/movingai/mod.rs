//! Moving AI benchmark formats: `.map` grids and `.scen` scenario lists.
//!
//! Quirks handled (see the data README): CRLF line endings, `version 1` and `version 1.0`
//! (the latter space separated), map fields carrying a directory (the map is found by base
//! name), swamp `S` passable, blank trailing lines, start == goal rows. Water `W` follows the
//! format's own definition, and so do trees `T`: crossable from the same terrain, not enterable
//! from ground. For a robot on ground both are obstacles; scenarios that start in water or
//! among trees stay there.

pub mod weighted;

use crate::error::{LoadError, ParseErrorKind, WriteError};
use crate::text::{MAP_FILE_LIMIT, SCEN_FILE_LIMIT, read_text};
use search::grid::{Cell, Grid, Terrain, check_size};
use std::path::{Path, PathBuf};

/// Reads a `.map` file.
pub fn read_map(path: &Path) -> Result<Grid, LoadError> {
    parse_map(&read_text(path, "map file", MAP_FILE_LIMIT)?, path)
}

/// Parses `.map` text; `path` only names the source in errors.
pub fn parse_map(text: &str, path: &Path) -> Result<Grid, LoadError> {
    parse_cells(text, path, Grid::new, |grid, cell, ch| {
        let terrain = match ch {
            '.' | 'G' | 'S' => Terrain::Ground,
            'W' => Terrain::Water,
            'T' => Terrain::Trees,
            '@' | 'O' => Terrain::Blocked,
            _ => {
                return Err(ParseErrorKind::Terrain {
                    found: ch,
                    column: cell.x as usize + 1,
                });
            }
        };
        if terrain != Terrain::Ground {
            grid.set_terrain(cell, terrain);
        }
        Ok(())
    })
}

/// Parses the header and rows of `.map` text: `make` makes what the map becomes from its
/// width and height, `cell` takes in each cell's character in turn (its error is reported at
/// the cell's line). `path` only names the source in errors.
pub(crate) fn parse_cells<T>(
    text: &str,
    path: &Path,
    make: impl FnOnce(u32, u32) -> Result<T, search::GridError>,
    mut cell: impl FnMut(&mut T, Cell, char) -> Result<(), ParseErrorKind>,
) -> Result<T, LoadError> {
    let text = without_bom(text);
    let fail = |line: usize, kind: ParseErrorKind| LoadError::Parse {
        path: path.to_path_buf(),
        line,
        kind,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (mut width, mut height) = (None, None);
    let mut map_line = 0;
    for (number, line) in lines.by_ref() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let (key, value) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let value = value.trim();
        match key {
            "map" if value.is_empty() => {
                map_line = number;
                break;
            }
            "type" if value == "octile" => {}
            "type" => return Err(fail(number, ParseErrorKind::MapType(value.to_string()))),
            "height" | "width" => {
                let field = if key == "height" { "height" } else { "width" };
                let n: u32 = value.parse().map_err(|_| {
                    fail(
                        number,
                        ParseErrorKind::BadHeaderNumber {
                            field,
                            value: value.to_string(),
                        },
                    )
                })?;
                let slot = if field == "height" {
                    &mut height
                } else {
                    &mut width
                };
                if let Some((_, first)) = *slot {
                    return Err(fail(
                        number,
                        ParseErrorKind::RepeatedHeader { field, first },
                    ));
                }
                *slot = Some((n, number));
            }
            _ => return Err(fail(number, ParseErrorKind::BadHeader(line.to_string()))),
        }
    }
    if map_line == 0 {
        let last = text.lines().count().max(1);
        let kind = if text.trim().is_empty() {
            ParseErrorKind::Empty
        } else {
            ParseErrorKind::MissingHeader("map")
        };
        return Err(fail(last, kind));
    }
    let (width, _) = width.ok_or_else(|| fail(map_line, ParseErrorKind::MissingHeader("width")))?;
    let (height, height_line) =
        height.ok_or_else(|| fail(map_line, ParseErrorKind::MissingHeader("height")))?;
    check_size(width, height).map_err(|e| fail(height_line, e.into()))?;

    let mut map = make(width, height).map_err(|e| fail(height_line, e.into()))?;
    let mut last_line = map_line;
    for y in 0..height {
        let Some((number, row)) = lines.next() else {
            return Err(fail(
                last_line,
                ParseErrorKind::MissingRows {
                    found: y,
                    expected: height,
                },
            ));
        };
        last_line = number;
        let row = row.strip_suffix('\r').unwrap_or(row);
        let found = row.chars().count();
        if found != width as usize {
            return Err(fail(
                number,
                ParseErrorKind::RowLength {
                    found,
                    expected: width,
                },
            ));
        }
        for (x, ch) in row.chars().enumerate() {
            cell(&mut map, Cell::new(x as u32, y), ch).map_err(|kind| fail(number, kind))?;
        }
    }
    if let Some((number, _)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(fail(number, ParseErrorKind::TrailingText));
    }
    Ok(map)
}

/// The `.map` text of a grid (`.` ground, `W` water, `@` blocked).
pub fn format_map(grid: &Grid) -> String {
    let mut out = format!(
        "type octile\nheight {}\nwidth {}\nmap\n",
        grid.height(),
        grid.width()
    );
    out.reserve((grid.width() as usize + 1) * grid.height() as usize);
    for y in 0..grid.height() {
        out.extend(
            (0..grid.width()).map(|x| match grid.terrain(Cell::new(x, y)) {
                Terrain::Ground => '.',
                Terrain::Water => 'W',
                Terrain::Trees => 'T',
                Terrain::Blocked => '@',
            }),
        );
        out.push('\n');
    }
    out
}

/// Writes a grid as a `.map` file.
pub fn write_map(grid: &Grid, path: &Path) -> Result<(), WriteError> {
    std::fs::write(path, format_map(grid)).map_err(|source| WriteError {
        path: path.to_path_buf(),
        source,
    })
}

/// How a scenario file prints its optimal lengths, which sets how closely a cost must match.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// A fixed number of decimals (`%.8f`, `%.2f`).
    Decimals(u32),
    /// A number of significant digits (`%.6g` in older releases).
    Significant(u32),
}

/// One row of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// 1-based line in the scenario file.
    pub line: usize,
    pub bucket: u32,
    /// The map field as written (it may carry a directory).
    pub map: String,
    pub width: u32,
    pub height: u32,
    pub start: Cell,
    pub goal: Cell,
    pub optimal_length: f64,
}

/// A parsed `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFile {
    pub path: PathBuf,
    pub scenarios: Vec<Scenario>,
    pub precision: Precision,
}

impl ScenarioFile {
    /// The map file these scenarios name, looked up by base name beside the scenario file.
    pub fn map_path(&self) -> Option<PathBuf> {
        let name = self.scenarios.first()?.map.rsplit(['/', '\\']).next()?;
        Some(self.path.with_file_name(name))
    }

    /// Whether a path of `straight` unit moves and `diagonal` diagonal moves has the printed
    /// optimal length of `scenario`.
    ///
    /// The published lengths were not computed with an exact sqrt(2): the 8-decimal files
    /// match `1.414213562` and the older 6-digit files single-precision `1.4142135`, which
    /// moves long paths off by more than the printed precision. So the test is whether the
    /// printed length equals `straight + diagonal * c` for some `c` between
    /// [`SQRT_2_LOW`] and sqrt(2), within half a unit of the last printed digit. The widest
    /// such window (below 4e-5 cells on a 1024-cell path) is far narrower than the gap between
    /// two distinct path costs (about 1e-4 or more), so a wrong cost never matches.
    pub fn matches(&self, scenario: &Scenario, straight: u64, diagonal: u64) -> bool {
        let expected = scenario.optimal_length;
        let half_unit = self.half_unit(expected);
        // Slack for the binary representation of the bounds themselves.
        let slack = half_unit * 1e-6 + 1e-12;
        let low = straight as f64 + diagonal as f64 * SQRT_2_LOW;
        let high = straight as f64 + diagonal as f64 * std::f64::consts::SQRT_2;
        expected >= low - half_unit - slack && expected <= high + half_unit + slack
    }

    /// Half the last printed digit of `expected`: how far a value may lie from it and
    /// print the same.
    fn half_unit(&self, expected: f64) -> f64 {
        match self.precision {
            Precision::Decimals(d) => 0.5 * 10f64.powi(-(d as i32)),
            Precision::Significant(_) if expected == 0.0 => 0.0,
            Precision::Significant(s) => {
                0.5 * 10f64.powi(expected.abs().log10().floor() as i32 - (s as i32 - 1))
            }
        }
    }

    /// Whether a path of cost `cost` (in the optima's units: a weighted map's costs) is the
    /// scenario's published optimum, as printed.
    pub fn matches_cost(&self, scenario: &Scenario, cost: f64) -> bool {
        let half_unit = self.half_unit(scenario.optimal_length);
        // A cost summed over many moves carries rounding of its own.
        let slack = half_unit * 1e-6 + 1e-9 * cost.abs() + 1e-12;
        (cost - scenario.optimal_length).abs() <= half_unit + slack
    }
}

/// Single-precision sqrt(2), the lowest value of sqrt(2) the published lengths are
/// computed with.
pub const SQRT_2_LOW: f64 = std::f32::consts::SQRT_2 as f64;

/// Reads a `.scen` file.
pub fn read_scenarios(path: &Path) -> Result<ScenarioFile, LoadError> {
    parse_scenarios(&read_text(path, "scenario file", SCEN_FILE_LIMIT)?, path)
}

/// Parses `.scen` text; `path` names the source in errors and locates the map.
pub fn parse_scenarios(text: &str, path: &Path) -> Result<ScenarioFile, LoadError> {
    let text = without_bom(text);
    let fail = |line: usize, kind: ParseErrorKind| LoadError::Parse {
        path: path.to_path_buf(),
        line,
        kind,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end()));
    let (_, version) = lines
        .by_ref()
        .find(|(_, l)| !l.is_empty())
        .ok_or_else(|| fail(1, ParseErrorKind::Empty))?;
    let version_value = version.strip_prefix("version").map(str::trim);
    if !matches!(version_value, Some("1" | "1.0")) {
        return Err(fail(1, ParseErrorKind::Version(version.to_string())));
    }
    let mut scenarios = Vec::new();
    let mut decimals = Vec::new();
    let mut max_significant = 0u32;
    for (number, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = if line.contains('\t') {
            line.split('\t').map(str::trim).collect()
        } else {
            line.split_whitespace().collect()
        };
        if fields.len() != 9 {
            return Err(fail(number, ParseErrorKind::FieldCount(fields.len())));
        }
        let int = |i: usize, field: &'static str| -> Result<u32, LoadError> {
            fields[i].parse().map_err(|_| {
                fail(
                    number,
                    ParseErrorKind::BadField {
                        field,
                        value: fields[i].to_string(),
                        expected: "whole number",
                    },
                )
            })
        };
        let length_text = fields[8];
        let optimal_length: f64 = length_text
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                fail(
                    number,
                    ParseErrorKind::BadField {
                        field: "optimal_length",
                        value: length_text.to_string(),
                        expected: "non-negative number",
                    },
                )
            })?;
        decimals.push(
            length_text
                .split_once('.')
                .map_or(0, |(_, f)| f.len() as u32),
        );
        max_significant = max_significant.max(significant_digits(length_text));
        // Every row is run on the map of the first (`map_path`): one that names another
        // would be checked against the wrong map.
        if let Some(first) = scenarios.first().map(|s: &Scenario| s.map.as_str())
            && fields[1] != first
        {
            let kind = ParseErrorKind::OtherMap {
                found: fields[1].to_string(),
                expected: first.to_string(),
            };
            return Err(fail(number, kind));
        }
        scenarios.push(Scenario {
            line: number,
            bucket: int(0, "bucket")?,
            map: fields[1].to_string(),
            width: int(2, "width")?,
            height: int(3, "height")?,
            start: Cell::new(int(4, "start_x")?, int(5, "start_y")?),
            goal: Cell::new(int(6, "goal_x")?, int(7, "goal_y")?),
            optimal_length,
        });
    }
    // Fixed-decimal files print every length with the same number of decimals; `%g` files
    // drop trailing zeros, so their decimal counts vary.
    let precision = match decimals.first() {
        Some(&d) if d > 0 && decimals.iter().all(|&x| x == d) => Precision::Decimals(d),
        _ => Precision::Significant(max_significant.max(1)),
    };
    Ok(ScenarioFile {
        path: path.to_path_buf(),
        scenarios,
        precision,
    })
}

/// `text` without a UTF-8 byte-order mark, which some editors write first and which is not
/// part of the format.
fn without_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

fn significant_digits(number: &str) -> u32 {
    let digits: String = number.chars().filter(char::is_ascii_digit).collect();
    let trimmed = digits.trim_start_matches('0');
    trimmed.len() as u32
}

#[cfg(test)]
mod tests;
