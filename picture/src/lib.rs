//! Pictures of a plan: the map (cropped to what is known, with the map frame in metres and a
//! scale bar) with what each side explored or the costs, the paths and the robot to scale,
//! beside the curvature along the smooth path and the tracking error over time. Written as
//! SVG (the map as one embedded raster, the rest as vectors) and, through resvg, as PNG.

mod axes;
mod colours;
mod legend;
mod plot;
mod raster;
mod view;

pub use view::{DEFAULT_SIZE, Options, View};

use base64::Engine;
use colours::*;
use maps::rosmap::MapFrame;
use planner::Explored;
use plot::{PLOT, Series, plot};
use search::costs::CostLayer;
use search::{Cell, Grid};
use smoothing::pipeline::Outcome;
use smoothing::robot::Robot;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What a picture shows.
pub struct Scene<'a> {
    pub title: String,
    /// The real obstacles.
    pub obstacles: &'a Grid,
    /// Where the map lies in the world.
    pub frame: &'a MapFrame,
    /// Which cells are of unknown occupancy, when the map says ([`maps::rosmap::LoadedMap`]).
    pub unknown: Option<&'a [bool]>,
    /// The map the robot's centre was planned on (obstacles grown by its radius).
    pub grown: Option<&'a Grid>,
    pub start: Cell,
    pub goal: Cell,
    pub path: &'a [Cell],
    pub explored: Option<&'a Explored>,
    pub smooth: Option<&'a Outcome>,
    pub robot: Option<&'a Robot>,
    /// The traversal costs the path was planned on, drawn as a gradient under it (in place
    /// of the explored cells, which would hide it).
    pub costs: Option<&'a CostLayer>,
}

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    #[error("cannot encode the map picture")]
    Encode(#[source] image::ImageError),
    #[error("cannot lay out the picture")]
    Layout(#[source] resvg::usvg::Error),
    #[error("the picture has no area")]
    NoArea,
    #[error("cannot write the picture {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

const MARGIN: f64 = 20.0;
const TITLE_HEIGHT: f64 = 34.0;
const LEGEND_HEIGHT: f64 = 138.0;

fn points(points: impl Iterator<Item = (f64, f64)>) -> String {
    let mut text = String::new();
    for (x, y) in points {
        let _ = write!(text, "{x:.3},{y:.3} ");
    }
    text
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The picture as SVG text.
pub fn svg(scene: &Scene<'_>, options: Options) -> Result<String, PictureError> {
    let view = View::of(scene, options);
    let (map_w, map_h) = view.pixels();
    // The plots need a smooth path, and the robot it was made for.
    let plotted = scene.smooth.zip(scene.robot);
    let plots_w = if plotted.is_some() {
        PLOT.0 + MARGIN
    } else {
        0.0
    };
    let plots_h = if plotted.is_some() {
        2.0 * PLOT.1 + MARGIN
    } else {
        0.0
    };
    let width = MARGIN * 2.0 + map_w.max(560.0) + plots_w;
    let height = TITLE_HEIGHT + MARGIN + (map_h + LEGEND_HEIGHT).max(plots_h) + MARGIN;
    let (mx, my) = (MARGIN, TITLE_HEIGHT + MARGIN);
    let mut svg = String::new();
    let _ = write!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="DejaVu Sans, Helvetica, Arial, sans-serif">
<rect width="100%" height="100%" fill="#f7f7f7"/>
<text x="{MARGIN}" y="26" font-size="17" font-weight="bold">{}</text>
"##,
        escape(&scene.title)
    );
    let (raster, raster_w, raster_h) = raster::map_raster(scene, &view)?;
    let raster = base64::engine::general_purpose::STANDARD.encode(raster);
    // The raster's pixels may cover a little more than the view (a last partial block).
    let block = f64::from(view.width.div_ceil(raster_w).max(1));
    let (image_w, image_h) = (
        f64::from(raster_w) * block * view.scale,
        f64::from(raster_h) * block * view.scale,
    );
    let _ = write!(
        svg,
        r##"<svg x="{mx}" y="{my}" width="{map_w:.2}" height="{map_h:.2}" viewBox="0 0 {map_w:.2} {map_h:.2}"><image x="0" y="0" width="{image_w:.2}" height="{image_h:.2}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{raster}"/></svg>
<rect x="{mx}" y="{my}" width="{map_w:.2}" height="{map_h:.2}" fill="none" stroke="#888888"/>
"##
    );
    axes::metric_grid(&mut svg, scene.frame, &view, (mx, my));
    // Strokes in pixels, whatever the scale, so that they stay visible on large maps.
    let at = |x: f64, y: f64| {
        let (px, py) = view.at(x, y);
        (mx + px, my + py)
    };
    let centre = |c: Cell| at(f64::from(c.x) + 0.5, f64::from(c.y) + 0.5);
    let line_width = (view.scale * 0.25).clamp(1.5, 3.0);
    let _ = writeln!(
        svg,
        r#"<polyline fill="none" stroke="{GRID_PATH}" stroke-width="{:.2}" stroke-dasharray="4 3" points="{}"/>"#,
        line_width,
        points(scene.path.iter().map(|&c| centre(c)))
    );
    if let Some(outcome) = scene.smooth {
        let _ = writeln!(
            svg,
            r#"<polyline fill="none" stroke="{SMOOTH}" stroke-width="{:.2}" points="{}"/>"#,
            line_width * 1.6,
            points(outcome.smooth.samples.iter().map(|s| at(s[0], s[1])))
        );
        if let Some(run) = &outcome.tracking {
            let _ = writeln!(
                svg,
                r#"<polyline fill="none" stroke="{RUN}" stroke-width="{:.2}" points="{}"/>"#,
                line_width * 0.6,
                points(run.trajectory.iter().map(|p| at(p[1], p[2])))
            );
        }
        let r = (view.scale * 0.35).clamp(3.0, 5.0);
        for k in &outcome.key_points {
            let (x, y) = at(k[0], k[1]);
            let _ = writeln!(
                svg,
                r#"<rect x="{:.2}" y="{:.2}" width="{r:.2}" height="{r:.2}" fill="{KEY}"/>"#,
                x - r / 2.0,
                y - r / 2.0,
            );
        }
    }
    let dot = (view.scale * 0.6).clamp(4.0, 8.0);
    if let Some(meet) = scene.explored.and_then(|e| e.meet) {
        let (x, y) = centre(meet);
        let _ = writeln!(
            svg,
            r#"<path d="M {x:.2} {:.2} L {:.2} {y:.2} L {x:.2} {:.2} L {:.2} {y:.2} Z" fill="{MEET}" stroke="white" stroke-width="1"/>"#,
            y - dot * 1.3,
            x + dot,
            y + dot * 1.3,
            x - dot
        );
    }
    for (cell, colour) in [(scene.start, START), (scene.goal, GOAL)] {
        let (x, y) = centre(cell);
        if let Some(robot) = scene.robot {
            // The robot's disc, to scale.
            let _ = writeln!(
                svg,
                r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="{colour}" fill-opacity="0.2" stroke="{colour}" stroke-width="1.2"/>"#,
                robot.radius_cells() * view.scale
            );
        }
        let _ = writeln!(
            svg,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{dot:.2}" fill="{colour}" stroke="white" stroke-width="1.5"/>"#
        );
    }
    legend::legend(&mut svg, (mx, my + map_h + 26.0), scene);
    if let Some((outcome, robot)) = plotted {
        plots(
            &mut svg,
            (mx + map_w.max(560.0) + MARGIN, my),
            outcome,
            robot,
        );
    }
    svg.push_str("</svg>\n");
    Ok(svg)
}

/// The plots at `at`: curvature along the smooth path, and the tracking error over time.
fn plots(svg: &mut String, at: (f64, f64), outcome: &Outcome, robot: &Robot) {
    let m = robot.resolution;
    let mut s = 0.0;
    let mut curvature = Vec::with_capacity(outcome.smooth.samples.len());
    for (i, p) in outcome.smooth.samples.iter().enumerate() {
        if i > 0 {
            let q = outcome.smooth.samples[i - 1];
            s += (p[0] - q[0]).hypot(p[1] - q[1]) * m;
        }
        curvature.push((s, p[3] / m));
    }
    let limit = robot.max_curvature;
    let length = s;
    let limit_line = |label, sign: f64| Series {
        label,
        colour: RUN,
        dashed: true,
        points: vec![(0.0, sign * limit), (length, sign * limit)],
    };
    plot(
        svg,
        at,
        "Curvature along the smooth path",
        ("arc length (m)", "curvature (1/m)"),
        &[
            Series {
                label: "smooth path",
                colour: SMOOTH,
                dashed: false,
                points: curvature,
            },
            limit_line("robot limit", 1.0),
            limit_line("", -1.0),
        ],
    );
    let error_series = |label, colour, run: &Option<smoothing::follow::Tracking>| {
        run.as_ref().map(|run| Series {
            label,
            colour,
            dashed: false,
            points: run
                .trajectory
                .iter()
                .zip(&run.cross_track)
                .map(|(p, e)| (p[0], e * m * 1000.0))
                .collect(),
        })
    };
    let series: Vec<Series> = [
        error_series("following the smooth path", RUN, &outcome.tracking),
        error_series(
            "following the key-point polyline",
            RUN_POLYLINE,
            &outcome.tracking_polyline,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    if !series.is_empty() {
        plot(
            svg,
            (at.0, at.1 + PLOT.1 + MARGIN),
            "Cross-track error of the simulated robot",
            ("time (s)", "error (mm)"),
            &series,
        );
    }
}

/// Writes the picture as SVG.
pub fn write_svg(path: &Path, scene: &Scene<'_>, options: Options) -> Result<(), PictureError> {
    std::fs::write(path, svg(scene, options)?).map_err(|source| PictureError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes the picture as PNG (the SVG rendered by resvg, with the system's fonts).
pub fn write_png(path: &Path, scene: &Scene<'_>, options: Options) -> Result<(), PictureError> {
    let text = svg(scene, options)?;
    let mut usvg_options = resvg::usvg::Options::default();
    usvg_options.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(&text, &usvg_options).map_err(PictureError::Layout)?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or(PictureError::NoArea)?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap.save_png(path).map_err(|e| PictureError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })
}
