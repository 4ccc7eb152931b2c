//! Costmaps as nav2 saves them: `map_saver_cli -t /global_costmap/costmap --mode scale`
//! writes the occupancy grid nav2 publishes for a costmap (costmap_2d's translation of its
//! costs: 0 free, 1 to 98 for the costs 1 to 252, 99 inscribed, 100 lethal) as a gray image,
//! a cell of occupancy `v` at the level `255 (100 - v) / 100` (`v / 100 * 255` negated), and
//! unknown cells transparent, beside a map_server YAML file with `mode: scale`.
//!
//! The costs are read back from the gray levels themselves, not through the YAML's
//! thresholds: map_server would turn every cost above the saved `occupied_thresh` into an
//! obstacle. The thresholds are still checked, as in any map_server file.

use crate::error::{ImageProblem, LoadError, ParseErrorKind};
use crate::rosmap::{MapFrame, line_of, parse_ros_yaml, read_image};
use std::path::Path;

/// A costmap read from a file: nav2's value of every cell, row by row from the top left
/// (0 free, 1 to 252 a cost, 253 inscribed, 254 lethal, 255 unknown).
#[derive(Debug, Clone, PartialEq)]
pub struct SavedCostmap {
    pub frame: MapFrame,
    pub values: Vec<u8>,
    /// What the reader ignored in the YAML file, for the user to hear.
    pub warnings: Vec<String>,
}

/// costmap_2d's values of the special cells.
const INSCRIBED: u8 = 253;
const LETHAL: u8 = 254;
const UNKNOWN: u8 = 255;

/// Reads a costmap saved by nav2's map_saver in scale mode (a map_server YAML file and its
/// image).
pub fn read_costmap(path: &Path) -> Result<SavedCostmap, LoadError> {
    let text = crate::text::read_text(path, "map_server YAML file", crate::text::YAML_FILE_LIMIT)?;
    let meta = parse_ros_yaml(&text, path)?;
    if !meta.thresholds.scale {
        return Err(LoadError::Parse {
            path: path.to_path_buf(),
            line: line_of(&text, "mode"),
            kind: ParseErrorKind::BadField {
                field: "mode",
                value: "trinary".into(),
                expected: "costmap mode: `scale` (a costmap saved with `--mode trinary` keeps \
                           free, occupied and unknown, no costs)",
            },
        });
    }
    let image = read_image(&meta.image)?;
    let mut values = Vec::with_capacity(image.len() / 4);
    for (x, y, pixel) in image.enumerate_pixels() {
        let [r, g, b, a] = pixel.0;
        if a < u8::MAX {
            values.push(UNKNOWN);
            continue;
        }
        if r != g || g != b {
            return Err(LoadError::Image {
                path: meta.image.clone(),
                problem: ImageProblem::Coloured { x, y, r, g, b },
            });
        }
        let p = if meta.thresholds.negate {
            f64::from(r) / 255.0
        } else {
            f64::from(255 - r) / 255.0
        };
        values.push(cost_of_occupancy((100.0 * p).round() as u8));
    }
    let (width, height) = image.dimensions();
    Ok(SavedCostmap {
        frame: MapFrame {
            resolution: meta.resolution,
            origin: meta.origin,
            height,
            width,
        },
        values,
        warnings: meta.warnings(path),
    })
}

/// The cost costmap_2d publishes as occupancy `v` (0 to 100): the inverse of its translation
/// `v = 1 + 97 (c - 1) / 251` for the costs 1 to 252, the smallest cost that gives `v`.
pub fn cost_of_occupancy(v: u8) -> u8 {
    match v {
        0 => 0,
        1..=98 => (1 + (251 * (u32::from(v) - 1)).div_ceil(97)) as u8,
        99 => INSCRIBED,
        _ => LETHAL,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// costmap_2d's translation table, as its publisher builds it.
    fn occupancy_of_cost(c: u8) -> u8 {
        match c {
            0 => 0,
            253 => 99,
            254 => 100,
            c => (1 + 97 * (u32::from(c) - 1) / 251) as u8,
        }
    }

    #[test]
    fn occupancy_goes_back_to_a_cost_that_publishes_as_it() {
        for c in 0..=254u8 {
            let v = occupancy_of_cost(c);
            let back = cost_of_occupancy(v);
            assert_eq!(occupancy_of_cost(back), v, "cost {c}");
            assert!(back <= c, "cost {c} read back as {back}");
        }
    }
}
