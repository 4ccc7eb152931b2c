//! Errors of the map readers: a file that cannot be read or understood, with its path and line.

use search::GridError;
use std::path::PathBuf;

/// A file that could not be read or understood.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("cannot read {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{} is larger than the {limit} bytes a {what} may have", path.display())]
    TooLarge {
        path: PathBuf,
        what: &'static str,
        limit: u64,
    },
    #[error("{}:{line}: {kind}", path.display())]
    Parse {
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        kind: ParseErrorKind,
    },
    #[error("{}", path.display())]
    Image {
        path: PathBuf,
        #[source]
        problem: ImageProblem,
    },
}

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// Why an image is not a map.
#[derive(Debug, thiserror::Error)]
pub enum ImageProblem {
    #[error(
        "the image is larger than a map may be (each side up to {max_side}, at most {max_cells} cells)",
        max_side = search::grid::MAX_SIDE,
        max_cells = search::grid::MAX_CELLS
    )]
    TooLarge,
    #[error(transparent)]
    Size(#[from] GridError),
    #[error("not a readable PGM or PNG image")]
    Decode(#[source] image::ImageError),
    #[error(
        "pixel ({x}, {y}) is coloured (red {r}, green {g}, blue {b}): a costmap image is gray, \
         one level per cost"
    )]
    Coloured { x: u32, y: u32, r: u8, g: u8, b: u8 },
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
    #[error("`{field}` is given a second time (first at line {first})")]
    RepeatedHeader { field: &'static str, first: usize },
    #[error("the row names map `{found}`, the file's first row `{expected}`: one file, one map")]
    OtherMap { found: String, expected: String },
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
    #[error("terrain {found:?} at column {column} has no cost in the costs file")]
    UnpricedTerrain { found: char, column: usize },
    #[error("expected `<terrain> <cost>`, found `{0}`")]
    CostLine(String),
    #[error("terrain {terrain:?} costs `{cost}`: a cost is a number of 0 (closed) or more")]
    TerrainCost { terrain: char, cost: String },
    #[error("terrain {terrain:?} is priced a second time (first at line {first})")]
    RepeatedTerrain { terrain: char, first: usize },
    #[error("the costs file has {0} different costs of free terrain: at most 253")]
    TooManyCosts(usize),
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
