//! Errors of the search core: map sizes and queries it refuses.

/// A map size the planner refuses.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "map size {width}x{height} is not supported (each side 1..={max_side}, at most {max_cells} cells)",
    max_side = crate::grid::MAX_SIDE,
    max_cells = crate::grid::MAX_CELLS
)]
pub struct GridError {
    pub width: u32,
    pub height: u32,
}

/// A start or goal the planner cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QueryError {
    #[error("{which} {cell} is outside the {width}x{height} map")]
    Outside {
        which: &'static str,
        cell: crate::grid::Cell,
        width: u32,
        height: u32,
    },
    #[error(
        "{which} ({x}, {y}) m is outside the map (corners ({:.3}, {:.3}) and ({:.3}, {:.3}) m)",
        low[0], low[1], high[0], high[1]
    )]
    OutsideFrame {
        which: &'static str,
        x: f64,
        y: f64,
        low: [f64; 2],
        high: [f64; 2],
    },
    #[error("{which} {cell} is a blocked cell")]
    Blocked {
        which: &'static str,
        cell: crate::grid::Cell,
    },
}
