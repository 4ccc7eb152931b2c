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
/// The title's font size and line height, pixels; the first line's baseline.
const TITLE_SIZE: f64 = 17.0;
const TITLE_LINE: f64 = 22.0;
const TITLE_BASELINE: f64 = 26.0;
/// The width of a character of the title, at most, as a share of its font size (bold sans
/// serif averages about 0.6), so that a wrapped line always fits.
const TITLE_CHAR: f64 = 0.62;

/// The embedded typeface every picture's text is drawn with, so that a PNG looks the same on
/// every machine, fonts installed or not (Ubuntu Light, under the Ubuntu Font Licence).
const FONT: &[u8] = epaint_default_fonts::UBUNTU_LIGHT;
const FONT_FAMILY: &str = "Ubuntu";

/// `title` in lines of at most `width` pixels, broken between words (a word longer than a
/// line is broken where the line ends).
fn wrap(title: &str, width: f64) -> Vec<String> {
    let per_line = ((width / (TITLE_SIZE * TITLE_CHAR)) as usize).max(8);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in title.split_whitespace() {
        let mut word: Vec<char> = word.chars().collect();
        while !word.is_empty() {
            let used = line.chars().count();
            let room = per_line.saturating_sub(used + usize::from(used > 0));
            if word.len() <= room {
                if used > 0 {
                    line.push(' ');
                }
                line.extend(word.drain(..));
            } else if used > 0 {
                lines.push(std::mem::take(&mut line));
            } else {
                line.extend(word.drain(..per_line));
                lines.push(std::mem::take(&mut line));
            }
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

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
    let title = wrap(&scene.title, width - 2.0 * MARGIN);
    let title_height = TITLE_BASELINE + 8.0 + TITLE_LINE * (title.len() - 1) as f64;
    let legend_height = legend::height(scene);
    let height = title_height + MARGIN + (map_h + legend_height).max(plots_h) + MARGIN;
    let (mx, my) = (MARGIN, title_height + MARGIN);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="{FONT_FAMILY}, DejaVu Sans, Helvetica, Arial, sans-serif">
<rect width="100%" height="100%" fill="#f7f7f7"/>"##
    );
    for (i, line) in title.iter().enumerate() {
        let y = TITLE_BASELINE + TITLE_LINE * i as f64;
        let _ = writeln!(
            svg,
            r#"<text x="{MARGIN}" y="{y}" font-size="{TITLE_SIZE}" font-weight="bold">{}</text>"#,
            escape(line)
        );
    }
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
    legend::legend(&mut svg, (mx, my + map_h), scene);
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

/// The SVG `text` laid out for rendering, its text in the embedded typeface.
fn png_tree(text: &str) -> Result<resvg::usvg::Tree, PictureError> {
    let mut usvg_options = resvg::usvg::Options::default();
    let fonts = usvg_options.fontdb_mut();
    fonts.load_font_data(FONT.to_vec());
    fonts.set_sans_serif_family(FONT_FAMILY);
    resvg::usvg::Tree::from_str(text, &usvg_options).map_err(PictureError::Layout)
}

/// Writes the picture as PNG: the SVG rendered by resvg with the embedded typeface alone.
pub fn write_png(path: &Path, scene: &Scene<'_>, options: Options) -> Result<(), PictureError> {
    let tree = png_tree(&svg(scene, options)?)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The number after `name="` in `element`.
    fn number(element: &str, name: &str) -> f64 {
        let at = element.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
        let rest = &element[at..];
        rest[..rest.find('"').unwrap()].parse().unwrap()
    }

    /// A scene with every legend row there is but the smooth path's, and a long title.
    fn crowded<'a>(
        grid: &'a Grid,
        frame: &'a MapFrame,
        unknown: &'a [bool],
        explored: &'a Explored,
    ) -> Scene<'a> {
        Scene {
            title: "a very long title with the map's file name, the query, its cost in cells \
                    and metres, how many nodes were expanded, and more words than any picture \
                    of a small map is wide: /home/robot/maps/warehouse_floor_2_after_refit.yaml"
                .to_string(),
            obstacles: grid,
            frame,
            unknown: Some(unknown),
            grown: Some(grid),
            start: Cell::new(0, 0),
            goal: Cell::new(9, 7),
            path: &[],
            explored: Some(explored),
            smooth: None,
            robot: None,
            costs: None,
        }
    }

    /// Every text of the picture, title lines and legend rows, lies inside it.
    #[test]
    fn long_titles_wrap_and_every_legend_row_is_inside_the_picture() {
        let grid = Grid::new(10, 8).unwrap();
        let frame = MapFrame::at_origin(&grid, 0.05);
        let mut unknown = vec![false; 80];
        unknown[5] = true;
        let explored = Explored {
            forward: vec![Cell::new(1, 1)],
            backward: vec![Cell::new(2, 2)],
            meet: Some(Cell::new(2, 2)),
        };
        let scene = crowded(&grid, &frame, &unknown, &explored);
        let svg = svg(&scene, Options::default()).unwrap();
        let header = &svg[..svg.find('>').unwrap()];
        let (width, height) = (number(header, "width"), number(header, "height"));
        let texts: Vec<&str> = svg.split("<text").skip(1).collect();
        assert!(texts.len() > 10);
        let mut title_lines = 0;
        for text in &texts {
            let (x, y) = (number(text, "x"), number(text, "y"));
            assert!(
                x >= 0.0 && x < width && y > 0.0 && y <= height - 4.0,
                "{text} in {width}x{height}"
            );
            if text.contains("font-size=\"17\"") {
                title_lines += 1;
                let chars = text[text.find('>').unwrap() + 1..text.find("</text>").unwrap()]
                    .chars()
                    .count();
                assert!(
                    x + chars as f64 * TITLE_SIZE * TITLE_CHAR <= width,
                    "{text}"
                );
            }
        }
        assert!(title_lines >= 2, "{svg}");
        assert_eq!(wrap(&scene.title, 1e6).len(), 1);
        // Nothing is lost: the lines hold every character of the title, in order.
        let kept: String = wrap(&scene.title, 200.0)
            .concat()
            .split_whitespace()
            .collect();
        assert_eq!(kept, scene.title.split_whitespace().collect::<String>());
    }

    /// The PNG's text is drawn with the embedded typeface: no system font is needed.
    #[test]
    fn png_text_needs_no_system_font() {
        let grid = Grid::new(10, 8).unwrap();
        let frame = MapFrame::at_origin(&grid, 0.05);
        let unknown = vec![false; 80];
        let explored = Explored {
            forward: Vec::new(),
            backward: Vec::new(),
            meet: None,
        };
        let scene = crowded(&grid, &frame, &unknown, &explored);
        let tree = png_tree(&svg(&scene, Options::default()).unwrap()).unwrap();
        fn glyphs(group: &resvg::usvg::Group) -> usize {
            group
                .children()
                .iter()
                .map(|node| match node {
                    resvg::usvg::Node::Group(g) => glyphs(g),
                    resvg::usvg::Node::Text(t) => t.flattened().children().len(),
                    _ => 0,
                })
                .sum()
        }
        assert!(glyphs(tree.root()) > 10);
    }
}
