//! ROS map_server occupancy maps: a YAML description beside a PGM or PNG image, and plain
//! images with a given resolution.
//!
//! Semantics (as nav2's map_server reads them): a pixel's occupancy is
//! `p = (255 - gray) / 255`, or `gray / 255` with `negate`; `p >= occupied_thresh` is
//! occupied, `p <= free_thresh` free (both inclusive), anything between unknown. Colour
//! pixels are read as the mean of their channels, and a fully transparent pixel is unknown.
//! With `mode: scale` a pixel between the thresholds is free ground with a traversal cost
//! (map_server's occupancy `rint(100 (p - free) / (occupied - free))`, and nav2's static layer
//! with `trinary_costmap: false` makes a cost of `occupancy * 254 / 100` of it); `mode: raw`
//! is refused. The image's first row is the top of the map, and `origin` is the pose of its
//! lower-left pixel's outer corner.

use crate::error::{ImageProblem, LoadError, ParseErrorKind};
use search::costs::{CostLayer, MAX_COST};
use search::grid::{Cell, Grid, MAX_CELLS, MAX_SIDE, check_size};
use search::range::{COORDINATE, RESOLUTION, show};
use std::path::{Path, PathBuf};

/// What cells of unknown occupancy are for the planner.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Unknown {
    /// Not entered (the safe default).
    #[default]
    Blocked,
    Free,
}

/// How gray levels become occupancy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    pub occupied: f64,
    pub free: f64,
    pub negate: bool,
    /// `mode: scale`: pixels between the thresholds are graded, not unknown.
    pub scale: bool,
}

impl Default for Thresholds {
    /// map_server's defaults.
    fn default() -> Self {
        Self {
            occupied: 0.65,
            free: 0.196,
            negate: false,
            scale: false,
        }
    }
}

pub use search::frame::MapFrame;

/// A map read from a file, and where it lies in the world.
#[derive(Debug, Clone)]
pub struct LoadedMap {
    pub grid: Grid,
    pub frame: MapFrame,
    /// The traversal costs the file gives its free cells (a `mode: scale` map), if any.
    pub costs: Option<CostLayer>,
    /// Which cells are of unknown occupancy, row by row from the top left (maps that can
    /// say so: map_server maps and images), whatever the planner takes them for.
    pub unknown: Option<Vec<bool>>,
    /// What the reader ignored in the file, for the user to hear.
    pub warnings: Vec<String>,
}

/// The fields of a map_server YAML file.
#[derive(Debug, serde::Deserialize)]
struct RosYaml {
    image: String,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(default)]
    negate: Flag,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: Option<String>,
    /// Keys map_server does not know: it ignores them, and so does this reader (saying so).
    #[serde(flatten)]
    unknown: std::collections::BTreeMap<String, serde::de::IgnoredAny>,
}

/// `negate` is 0/1 in most files and a boolean in some.
#[derive(Debug, Default, serde::Deserialize)]
#[serde(untagged)]
enum Flag {
    #[default]
    Unset,
    Bool(bool),
    Number(i64),
}

/// Reads a map_server YAML file and its image (found relative to the YAML file).
pub fn read_ros_map(path: &Path, unknown: Unknown) -> Result<LoadedMap, LoadError> {
    let text = crate::text::read_text(path, "map_server YAML file", crate::text::YAML_FILE_LIMIT)?;
    let meta = parse_ros_yaml(&text, path)?;
    let (grid, costs, unknown) = read_image_grid(&meta.image, meta.thresholds, unknown)?;
    Ok(LoadedMap {
        frame: MapFrame {
            resolution: meta.resolution,
            origin: meta.origin,
            height: grid.height(),
            width: grid.width(),
        },
        grid,
        costs: meta.thresholds.scale.then_some(costs),
        unknown: Some(unknown),
        warnings: meta.warnings(path),
    })
}

/// What a map_server YAML file says, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMeta {
    /// The image, relative to the YAML file's folder unless absolute.
    pub image: PathBuf,
    pub resolution: f64,
    pub origin: [f64; 3],
    pub thresholds: Thresholds,
    /// The keys it ignored, as map_server does.
    pub ignored_keys: Vec<String>,
}

impl RosMeta {
    /// What the user should hear of the file at `path`: the keys it ignored.
    pub fn warnings(&self, path: &Path) -> Vec<String> {
        let warn = |key: &String| {
            format!(
                "{}: ignored the key `{key}`, which map_server does not know (it ignores it too)",
                path.display()
            )
        };
        self.ignored_keys.iter().map(warn).collect()
    }
}

/// Parses and checks map_server YAML text; `path` names the file in errors and anchors the
/// image's relative path.
pub fn parse_ros_yaml(text: &str, path: &Path) -> Result<RosMeta, LoadError> {
    let fail = |key: &str, kind: ParseErrorKind| LoadError::Parse {
        path: path.to_path_buf(),
        line: line_of(text, key),
        kind,
    };
    let yaml: RosYaml = serde_saphyr::from_str(text).map_err(|e| LoadError::Parse {
        path: path.to_path_buf(),
        line: e.location().map_or(0, |l| l.line() as usize),
        kind: ParseErrorKind::Yaml(yaml_message(&e.to_string())),
    })?;
    let bad = |key: &'static str, value: String, expected: &'static str| {
        fail(
            key,
            ParseErrorKind::BadField {
                field: key,
                value,
                expected,
            },
        )
    };
    if RESOLUTION.check(yaml.resolution).is_err() {
        return Err(bad(
            "resolution",
            show(yaml.resolution),
            "number of metres per cell from 0.0001 to 100",
        ));
    }
    let within = |v: f64| COORDINATE.check(v).is_ok();
    let origin: [f64; 3] = match yaml.origin.as_slice() {
        &[x, y, yaw] if within(x) && within(y) && yaw.is_finite() => [x, y, yaw],
        other => {
            let shown: Vec<String> = other.iter().map(|&v| show(v)).collect();
            return Err(bad(
                "origin",
                format!("[{}]", shown.join(", ")),
                "list [x, y, yaw] with x and y within 1000 km and a finite yaw",
            ));
        }
    };
    let negate = match yaml.negate {
        Flag::Unset | Flag::Bool(false) | Flag::Number(0) => false,
        Flag::Bool(true) | Flag::Number(1) => true,
        Flag::Number(n) => return Err(bad("negate", n.to_string(), "0 or 1")),
    };
    for (key, value) in [
        ("occupied_thresh", yaml.occupied_thresh),
        ("free_thresh", yaml.free_thresh),
    ] {
        if !(0.0..=1.0).contains(&value) {
            return Err(bad(key, value.to_string(), "number from 0 to 1"));
        }
    }
    if yaml.free_thresh > yaml.occupied_thresh {
        return Err(bad(
            "free_thresh",
            yaml.free_thresh.to_string(),
            "threshold no larger than occupied_thresh",
        ));
    }
    let scale = match yaml.mode.as_deref() {
        None | Some("trinary") => false,
        Some("scale") => true,
        Some(other) => {
            return Err(bad(
                "mode",
                other.to_string(),
                "mode: `trinary` or `scale` (`raw` is not supported)",
            ));
        }
    };
    if yaml.image.trim().is_empty() {
        return Err(bad("image", yaml.image.clone(), "image file name"));
    }
    let image = path
        .parent()
        .unwrap_or(Path::new("."))
        .join(yaml.image.trim());
    Ok(RosMeta {
        image,
        resolution: yaml.resolution,
        origin,
        thresholds: Thresholds {
            occupied: yaml.occupied_thresh,
            free: yaml.free_thresh,
            negate,
            scale,
        },
        ignored_keys: yaml.unknown.into_keys().collect(),
    })
}

/// Reads a PGM or PNG image as an occupancy grid with map_server's default thresholds.
pub fn read_image_map(
    path: &Path,
    resolution: f64,
    unknown: Unknown,
) -> Result<LoadedMap, LoadError> {
    let (grid, _, unknown) = read_image_grid(path, Thresholds::default(), unknown)?;
    Ok(LoadedMap {
        frame: MapFrame::at_origin(&grid, resolution),
        grid,
        costs: None,
        unknown: Some(unknown),
        warnings: Vec::new(),
    })
}

/// A map image's pixels classified: the grid, the costs of graded pixels (`mode: scale`),
/// and which pixels are of unknown occupancy.
type Classified = (Grid, CostLayer, Vec<bool>);

/// Decodes an image file (refusing sizes the planner would refuse, before decoding them)
/// and classifies its pixels.
fn read_image_grid(
    path: &Path,
    thresholds: Thresholds,
    unknown: Unknown,
) -> Result<Classified, LoadError> {
    let image = read_image(path)?;
    classify_pixels(&image, path, thresholds, unknown)
}

/// A PGM or PNG image file's pixels.
pub fn read_image(path: &Path) -> Result<image::RgbaImage, LoadError> {
    let open = || crate::text::open_file(path).map(std::io::BufReader::new);
    decode_image(open, path)
}

/// [`read_image_grid`] on bytes in memory; `path` only names the source in errors.
pub fn image_bytes_grid(
    bytes: &[u8],
    path: &Path,
    thresholds: Thresholds,
    unknown: Unknown,
) -> Result<Grid, LoadError> {
    let image = decode_image(|| Ok(std::io::Cursor::new(bytes)), path)?;
    Ok(classify_pixels(&image, path, thresholds, unknown)?.0)
}

/// Reads the image's header first and refuses sizes out of range; only then decodes the
/// pixels, with allocation limits for that size. `open` gives a fresh reader each time.
fn decode_image<R: std::io::BufRead + std::io::Seek>(
    open: impl Fn() -> std::io::Result<R>,
    path: &Path,
) -> Result<image::RgbaImage, LoadError> {
    let image_error = |problem: ImageProblem| LoadError::Image {
        path: path.to_path_buf(),
        problem,
    };
    let decode_error = |e: image::ImageError| match e {
        image::ImageError::Limits(_) => image_error(ImageProblem::TooLarge),
        other => image_error(ImageProblem::Decode(other)),
    };
    let reader = |limits: image::Limits| -> Result<image::ImageReader<R>, LoadError> {
        let mut reader = open()
            .and_then(|r| image::ImageReader::new(r).with_guessed_format())
            .map_err(|source| LoadError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        reader.limits(limits);
        Ok(reader)
    };
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    // Four bytes a pixel for the widest decoded form, and room for the decoder's own.
    limits.max_alloc = Some(MAX_CELLS * 8);
    let (width, height) = reader(limits)?.into_dimensions().map_err(decode_error)?;
    check_size(width, height).map_err(|e| image_error(e.into()))?;
    let image = reader(limits_for(width, height))?
        .decode()
        .map_err(decode_error)?;
    Ok(image.to_rgba8())
}

/// The grid of an image's pixels, the costs of its graded ones, and its unknown ones.
fn classify_pixels(
    image: &image::RgbaImage,
    path: &Path,
    thresholds: Thresholds,
    unknown: Unknown,
) -> Result<Classified, LoadError> {
    let (width, height) = image.dimensions();
    let mut grid = Grid::new(width, height).map_err(|e| LoadError::Image {
        path: path.to_path_buf(),
        problem: e.into(),
    })?;
    let mut costs = CostLayer::new(width, height);
    let mut unknown_cells = vec![false; width as usize * height as usize];
    for (x, y, pixel) in image.enumerate_pixels() {
        let cell = Cell::new(x, y);
        let free = match classify(gray_of(pixel.0), pixel.0[3], thresholds) {
            Occupancy::Free => true,
            Occupancy::Occupied => false,
            Occupancy::Unknown => {
                unknown_cells[y as usize * width as usize + x as usize] = true;
                unknown == Unknown::Free
            }
            Occupancy::Graded(occupancy) => {
                let cost = (u32::from(occupancy) * 254 / 100) as u8;
                costs.set(cell, cost.min(MAX_COST)).expect("clamped");
                true
            }
        };
        grid.set_passable(cell, free);
    }
    Ok((grid, costs, unknown_cells))
}

/// A pixel's gray level: the mean of its colour channels.
pub fn gray_of([r, g, b, _]: [u8; 4]) -> f64 {
    (u16::from(r) + u16::from(g) + u16::from(b)) as f64 / 3.0
}

fn limits_for(width: u32, height: u32) -> image::Limits {
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(width);
    limits.max_image_height = Some(height);
    limits.max_alloc = Some(u64::from(width) * u64::from(height) * 16 + (1 << 20));
    limits
}

/// A pixel's class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Occupancy {
    Free,
    Occupied,
    Unknown,
    /// `mode: scale`, between the thresholds: map_server's occupancy, 1 to 99.
    Graded(u8),
}

/// Classifies a gray level (0-255) with its alpha.
pub fn classify(gray: f64, alpha: u8, t: Thresholds) -> Occupancy {
    if alpha == 0 {
        return Occupancy::Unknown;
    }
    let p = if t.negate {
        gray / 255.0
    } else {
        (255.0 - gray) / 255.0
    };
    if p >= t.occupied {
        Occupancy::Occupied
    } else if p <= t.free {
        Occupancy::Free
    } else if t.scale {
        // Strictly between the thresholds, so the span is not zero; the ends round to 0 or
        // 100 at most, which are free and occupied as map_server has them.
        match (100.0 * (p - t.free) / (t.occupied - t.free)).round() as u8 {
            0 => Occupancy::Free,
            100.. => Occupancy::Occupied,
            occupancy => Occupancy::Graded(occupancy),
        }
    } else {
        Occupancy::Unknown
    }
}

/// The 1-based line where `key:` is set, or 0.
pub(crate) fn line_of(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| {
            l.trim_start()
                .strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(':'))
        })
        .map_or(0, |i| i + 1)
}

/// The first line of a YAML error, without its own `error:` prefix.
fn yaml_message(message: &str) -> String {
    let first = message.lines().next().unwrap_or("").trim();
    first
        .strip_prefix("error:")
        .unwrap_or(first)
        .trim()
        .to_string()
}

/// Metres per cell assumed for maps that do not say (Moving AI maps, plain images).
pub const DEFAULT_RESOLUTION: f64 = 0.05;

/// Reads a map of any supported format, by its extension: `.yaml`/`.yml` (map_server),
/// `.png`/`.pgm` (a plain image, at `resolution`), anything else a Moving AI `.map`.
/// `resolution` applies to the formats that carry none (default [`DEFAULT_RESOLUTION`]).
pub fn load_map(
    path: &Path,
    unknown: Unknown,
    resolution: Option<f64>,
) -> Result<LoadedMap, LoadError> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let resolution = resolution.unwrap_or(DEFAULT_RESOLUTION);
    match extension.as_str() {
        "yaml" | "yml" => read_ros_map(path, unknown),
        "png" | "pgm" => read_image_map(path, resolution, unknown),
        _ => {
            let grid = crate::movingai::read_map(path)?;
            Ok(LoadedMap {
                frame: MapFrame::at_origin(&grid, resolution),
                grid,
                costs: None,
                unknown: None,
                warnings: Vec::new(),
            })
        }
    }
}
