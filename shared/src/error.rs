//! Error types of the shared library.

use std::path::PathBuf;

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

/// A file that could not be read or understood.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("cannot read {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: {kind}", path.display())]
    Parse {
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        kind: ParseErrorKind,
    },
    #[error("{}: {message}", path.display())]
    Image { path: PathBuf, message: String },
}

/// What is wrong at a line of a map or scenario file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseErrorKind {
    #[error("the file is empty")]
    Empty,
    #[error("the file is not UTF-8 text")]
    NotText,
    #[error("unexpected header line `{0}`: expected `type octile`, `height N`, `width N` or `map`")]
    BadHeader(String),
    #[error("unsupported map type `{0}`: only `octile` grids are supported")]
    MapType(String),
    #[error("the header has no `{0}` line")]
    MissingHeader(&'static str),
    #[error("`{field}` value `{value}` is not a whole number")]
    BadHeaderNumber { field: &'static str, value: String },
    #[error(transparent)]
    Size(#[from] GridError),
    #[error("row has {found} cells, the header says width {expected}")]
    RowLength { found: usize, expected: u32 },
    #[error("unknown terrain {found:?} at column {column} (known: . G S @ O T W)")]
    Terrain { found: char, column: usize },
    #[error("the map ends after {found} of {expected} rows")]
    MissingRows { found: u32, expected: u32 },
    #[error("unexpected text after the last map row")]
    TrailingText,
    #[error("expected `version 1` or `version 1.0`, found `{0}`")]
    Version(String),
    #[error(
        "expected 9 fields (bucket map width height start_x start_y goal_x goal_y optimal_length), found {0}"
    )]
    FieldCount(usize),
    #[error("YAML: {0}")]
    Yaml(String),
    #[error("field `{field}`: `{value}` is not a valid {expected}")]
    BadField {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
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
