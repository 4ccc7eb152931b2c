//! The picture's colours: cells of the raster, and the strokes drawn over it.

pub const FREE: [u8; 3] = [255, 255, 255];
pub const BLOCKED: [u8; 3] = [64, 64, 64];
pub const OTHER_TERRAIN: [u8; 3] = [150, 175, 150];
/// Free cells too close to an obstacle for the robot's centre.
pub const MARGIN_CELL: [u8; 3] = [222, 222, 222];
/// Cells of unknown occupancy (a map_server map's gray).
pub const UNKNOWN: [u8; 3] = [176, 186, 198];
pub const FORWARD: [u8; 3] = [160, 200, 255];
pub const BACKWARD: [u8; 3] = [255, 200, 140];
pub const BOTH: [u8; 3] = [205, 170, 235];

pub const GRID_PATH: &str = "#555555";
pub const SMOOTH: &str = "#0a7d2c";
pub const RUN: &str = "#d62728";
pub const RUN_POLYLINE: &str = "#ff9f1c";
pub const KEY: &str = "#111111";
pub const MEET: &str = "#c000c0";
pub const START: &str = "#1f9e1f";
pub const GOAL: &str = "#d62728";
/// The metric grid over the map.
pub const METRIC_GRID: &str = "#3a6ea5";

/// The colours of the cost gradient, from cost 0 to 252, evenly spaced.
const COST_STOPS: [[u8; 3]; 4] = [FREE, [255, 214, 120], [240, 110, 50], [150, 20, 60]];

/// The colour of a traversal cost.
pub fn cost_colour(cost: u8) -> [u8; 3] {
    let t = f64::from(cost) / f64::from(search::costs::MAX_COST) * (COST_STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(COST_STOPS.len() - 2);
    let f = t - i as f64;
    std::array::from_fn(|k| {
        let (a, b) = (f64::from(COST_STOPS[i][k]), f64::from(COST_STOPS[i + 1][k]));
        (a + (b - a) * f).round() as u8
    })
}

pub fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn costs_run_from_white_to_dark_red() {
        assert_eq!(cost_colour(0), FREE);
        assert_eq!(cost_colour(252), [150, 20, 60]);
        assert_eq!(cost_colour(84), [255, 214, 120]);
        // Each channel moves one way between two stops.
        let (a, b, c) = (cost_colour(90), cost_colour(120), cost_colour(160));
        assert!(a[1] > b[1] && b[1] > c[1], "{a:?} {b:?} {c:?}");
    }
}
