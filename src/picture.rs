//! Pictures of a plan: the map with what each side explored, the paths and the robot's run,
//! beside the curvature along the smooth path and the tracking error over time. Written as
//! SVG (the map and explored cells as one embedded raster, the rest as vectors) and, through
//! resvg, as PNG.

use anyhow::Context;
use base64::Engine;
use coordinator::Explored;
use search::costs::CostLayer;
use search::grid::Terrain;
use search::{Cell, Grid};
use shared::robot::Robot;
use std::fmt::Write as _;
use std::path::Path;
use tracker::pipeline::Outcome;

/// Everything a picture shows; all but the map and the query are optional.
pub struct Scene<'a> {
    pub title: String,
    /// The real obstacles.
    pub obstacles: &'a Grid,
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

const MAP_BOX: (f64, f64) = (760.0, 600.0);
const PLOT: (f64, f64) = (460.0, 250.0);
const MARGIN: f64 = 20.0;
const TITLE_HEIGHT: f64 = 34.0;
const LEGEND_HEIGHT: f64 = 110.0;

const FREE: [u8; 3] = [255, 255, 255];
const BLOCKED: [u8; 3] = [64, 64, 64];
const OTHER_TERRAIN: [u8; 3] = [150, 175, 150];
const MARGIN_CELL: [u8; 3] = [222, 222, 222];
const FORWARD: [u8; 3] = [160, 200, 255];
const BACKWARD: [u8; 3] = [255, 200, 140];
const BOTH: [u8; 3] = [205, 170, 235];

const GRID_PATH: &str = "#555555";
const SMOOTH: &str = "#0a7d2c";
const RUN: &str = "#d62728";
const RUN_POLYLINE: &str = "#ff9f1c";
const KEY: &str = "#111111";
const MEET: &str = "#c000c0";

/// The colours of the cost gradient, from cost 0 to 252, evenly spaced.
const COST_STOPS: [[u8; 3]; 4] = [FREE, [255, 214, 120], [240, 110, 50], [150, 20, 60]];

/// The colour of a traversal cost.
fn cost_colour(cost: u8) -> [u8; 3] {
    let t = f64::from(cost) / f64::from(search::costs::MAX_COST) * (COST_STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(COST_STOPS.len() - 2);
    let f = t - i as f64;
    std::array::from_fn(|k| {
        let (a, b) = (f64::from(COST_STOPS[i][k]), f64::from(COST_STOPS[i + 1][k]));
        (a + (b - a) * f).round() as u8
    })
}

fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// The map and the explored cells, one pixel per cell, as PNG bytes.
fn map_raster(scene: &Scene<'_>) -> anyhow::Result<Vec<u8>> {
    let grid = scene.obstacles;
    let (w, h) = (grid.width(), grid.height());
    let mut image = image::RgbImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let cell = Cell::new(x, y);
            let colour = match grid.terrain(cell) {
                Terrain::Ground if scene.grown.is_some_and(|g| !g.is_passable(cell)) => MARGIN_CELL,
                Terrain::Ground => scene.costs.map_or(FREE, |c| cost_colour(c.cost(cell))),
                Terrain::Blocked => BLOCKED,
                _ => OTHER_TERRAIN,
            };
            image.put_pixel(x, y, image::Rgb(colour));
        }
    }
    if let Some(explored) = scene.explored.filter(|_| scene.costs.is_none()) {
        let mut seen = vec![0u8; w as usize * h as usize];
        for (bit, cells) in [(1u8, &explored.forward), (2u8, &explored.backward)] {
            for c in cells.iter().filter(|c| c.x < w && c.y < h) {
                seen[c.y as usize * w as usize + c.x as usize] |= bit;
            }
        }
        for (i, &s) in seen.iter().enumerate() {
            let colour = match s {
                1 => FORWARD,
                2 => BACKWARD,
                3 => BOTH,
                _ => continue,
            };
            image.put_pixel(i as u32 % w, i as u32 / w, image::Rgb(colour));
        }
    }
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .context("cannot encode the map picture")?;
    Ok(bytes)
}

fn points(points: impl Iterator<Item = (f64, f64)>) -> String {
    let mut text = String::new();
    for (x, y) in points {
        let _ = write!(text, "{x:.3},{y:.3} ");
    }
    text
}

/// Axis ticks at 1, 2 or 5 times a power of ten, about `n` of them over `[low, high]`, with
/// their labels (as many decimals as the step needs: `0.3`, not `0.30000000000000004`).
fn ticks(low: f64, high: f64, n: usize) -> Vec<(f64, String)> {
    let span = (high - low).max(1e-12);
    let raw = span / n as f64;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (low / step).ceil() as i64;
    let last = (high / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let value = k as f64 * step;
            (value, format!("{value:.decimals$}"))
        })
        .collect()
}

/// One line series of a plot.
struct Series<'a> {
    label: &'a str,
    colour: &'a str,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

impl Series<'_> {
    fn dash(&self) -> &'static str {
        if self.dashed {
            r#" stroke-dasharray="5 3""#
        } else {
            ""
        }
    }
}

/// A line plot at `(x0, y0)` of size [`PLOT`].
fn plot(svg: &mut String, at: (f64, f64), title: &str, axes: (&str, &str), series: &[Series]) {
    let (x0, y0) = at;
    let (w, h) = PLOT;
    let (left, bottom, top, right) = (58.0, 36.0, 44.0, 12.0);
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        xmin = xmin.min(x);
        xmax = xmax.max(x);
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    if xmin > xmax {
        (xmin, xmax, ymin, ymax) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = ((ymax - ymin) * 0.08).max(1e-9);
    let (ymin, ymax) = (ymin - pad, ymax + pad);
    let xmax = if xmax > xmin { xmax } else { xmin + 1.0 };
    let sx = |x: f64| x0 + left + (x - xmin) / (xmax - xmin) * (w - left - right);
    let sy = |y: f64| y0 + top + (ymax - y) / (ymax - ymin) * (h - top - bottom);
    let _ = write!(
        svg,
        r##"<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="white" stroke="#bbbbbb"/>
<text x="{tx}" y="{ty}" font-size="13" font-weight="bold">{title}</text>
"##,
        tx = x0 + left,
        ty = y0 + 16.0,
    );
    // Grid lines across the plot, labelled below (x) and to the left (y).
    let mut grid_line = |(x1, y1, x2, y2): (f64, f64, f64, f64),
                         (lx, ly): (f64, f64),
                         anchor,
                         label: &str| {
        let _ = writeln!(
            svg,
            r##"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="#eeeeee"/><text x="{lx:.1}" y="{ly:.1}" font-size="10" text-anchor="{anchor}">{label}</text>"##
        );
    };
    for (x, label) in ticks(xmin, xmax, 6) {
        let px = sx(x);
        grid_line(
            (px, sy(ymin), px, sy(ymax)),
            (px, sy(ymin) + 13.0),
            "middle",
            &label,
        );
    }
    for (y, label) in ticks(ymin, ymax, 5) {
        let py = sy(y);
        grid_line(
            (sx(xmin), py, sx(xmax), py),
            (sx(xmin) - 4.0, py + 3.5),
            "end",
            &label,
        );
    }
    let _ = write!(
        svg,
        r##"<text x="{cx:.1}" y="{by:.1}" font-size="11" text-anchor="middle">{xl}</text>
<text x="{lx:.1}" y="{cy:.1}" font-size="11" text-anchor="middle" transform="rotate(-90 {lx:.1} {cy:.1})">{yl}</text>
"##,
        cx = (sx(xmin) + sx(xmax)) / 2.0,
        by = y0 + h - 6.0,
        xl = axes.0,
        lx = x0 + 14.0,
        cy = (sy(ymin) + sy(ymax)) / 2.0,
        yl = axes.1,
    );
    for s in series {
        let dash = s.dash();
        let _ = writeln!(
            svg,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.4"{dash} points="{}"/>"#,
            s.colour,
            points(s.points.iter().map(|&(x, y)| (sx(x), sy(y))))
        );
    }
    // The legend, one row under the title.
    let mut lx = x0 + left;
    for s in series.iter().filter(|s| !s.label.is_empty()) {
        let dash = s.dash();
        let ly = y0 + 32.0;
        let _ = writeln!(
            svg,
            r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{}" stroke-width="2"{dash}/><text x="{}" y="{}" font-size="10">{}</text>"#,
            lx + 18.0,
            s.colour,
            lx + 22.0,
            ly + 3.5,
            s.label
        );
        lx += 36.0 + 5.6 * s.label.len() as f64;
    }
}

/// The picture as SVG text.
pub fn svg(scene: &Scene<'_>) -> anyhow::Result<String> {
    let grid = scene.obstacles;
    let (gw, gh) = (f64::from(grid.width()), f64::from(grid.height()));
    let scale = (MAP_BOX.0 / gw).min(MAP_BOX.1 / gh);
    let (map_w, map_h) = (gw * scale, gh * scale);
    let width = MARGIN * 3.0 + map_w.max(300.0) + PLOT.0;
    let height =
        TITLE_HEIGHT + MARGIN + (map_h + LEGEND_HEIGHT).max(2.0 * PLOT.1 + MARGIN) + MARGIN;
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
    let raster = base64::engine::general_purpose::STANDARD.encode(map_raster(scene)?);
    let _ = write!(
        svg,
        r##"<image x="{mx}" y="{my}" width="{map_w:.2}" height="{map_h:.2}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{raster}"/>
<rect x="{mx}" y="{my}" width="{map_w:.2}" height="{map_h:.2}" fill="none" stroke="#888888"/>
"##
    );
    // Vectors in cell units: (x, y) in cells is (mx + x s, my + y s).
    let at = |x: f64, y: f64| (mx + x * scale, my + y * scale);
    let centre = |c: Cell| at(f64::from(c.x) + 0.5, f64::from(c.y) + 0.5);
    let line_width = (scale * 0.25).clamp(1.0, 3.0);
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
        let r = (scale * 0.35).clamp(2.0, 5.0);
        for k in &outcome.key_points {
            let (x, y) = at(k[0], k[1]);
            let _ = writeln!(
                svg,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{KEY}"/>"#,
                x - r / 2.0,
                y - r / 2.0,
                r,
                r
            );
        }
    }
    let dot = (scale * 0.6).clamp(4.0, 8.0);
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
    for (cell, colour) in [(scene.start, "#1f9e1f"), (scene.goal, "#d62728")] {
        let (x, y) = centre(cell);
        let _ = writeln!(
            svg,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{dot:.2}" fill="{colour}" stroke="white" stroke-width="1.5"/>"#
        );
    }
    if let (Some(robot), Some(_)) = (scene.robot, scene.smooth) {
        let (x, y) = centre(scene.start);
        let _ = writeln!(
            svg,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="none" stroke="#1f9e1f" stroke-dasharray="2 2"/>"##,
            robot.radius_cells() * scale
        );
    }
    legend(&mut svg, (mx, my + map_h + 14.0), scene);

    // The plots: curvature along the smooth path, and the tracking error over time.
    let px = mx + map_w.max(300.0) + MARGIN;
    if let (Some(outcome), Some(robot)) = (scene.smooth, scene.robot) {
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
        plot(
            &mut svg,
            (px, my),
            "Curvature along the smooth path",
            ("arc length (m)", "curvature (1/m)"),
            &[
                Series {
                    label: "smooth path",
                    colour: SMOOTH,
                    dashed: false,
                    points: curvature,
                },
                Series {
                    label: "robot limit",
                    colour: RUN,
                    dashed: true,
                    points: vec![(0.0, limit), (length, limit)],
                },
                Series {
                    label: "",
                    colour: RUN,
                    dashed: true,
                    points: vec![(0.0, -limit), (length, -limit)],
                },
            ],
        );
        let error_series = |label, colour, run: &Option<tracker::follow::Tracking>| {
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
                &mut svg,
                (px, my + PLOT.1 + MARGIN),
                "Cross-track error of the simulated robot",
                ("time (s)", "error (mm)"),
                &series,
            );
        }
    }
    svg.push_str("</svg>\n");
    Ok(svg)
}

fn legend(svg: &mut String, at: (f64, f64), scene: &Scene<'_>) {
    let (x0, y0) = at;
    let mut items: Vec<(String, &str)> = vec![(hex(BLOCKED), "obstacle"), (hex(FREE), "free")];
    if scene.grown.is_some() {
        items.push((hex(MARGIN_CELL), "too close for the robot's centre"));
    }
    if scene.costs.is_some() {
        items.push((hex(cost_colour(63)), "traversal cost 63"));
        items.push((hex(cost_colour(189)), "traversal cost 189 (of 252)"));
    }
    if let Some(explored) = scene.explored.filter(|_| scene.costs.is_none()) {
        items.push((hex(FORWARD), "closed by the forward search"));
        if !explored.backward.is_empty() {
            items.push((hex(BACKWARD), "closed by the backward search"));
            items.push((hex(BOTH), "closed by both"));
        }
    }
    let mut lines: Vec<(&str, &str, bool)> = vec![(GRID_PATH, "optimal grid path", true)];
    if scene.smooth.is_some() {
        lines.push((SMOOTH, "smooth path (key points: black squares)", false));
        if scene.smooth.is_some_and(|o| o.tracking.is_some()) {
            lines.push((RUN, "simulated robot", false));
        }
    }
    for (i, (colour, label)) in items.iter().enumerate() {
        let (x, y) = (x0 + 250.0 * (i % 2) as f64, y0 + 16.0 * (i / 2) as f64);
        let _ = writeln!(
            svg,
            r##"<rect x="{x}" y="{y}" width="12" height="12" fill="{colour}" stroke="#888888"/><text x="{}" y="{}" font-size="11">{label}</text>"##,
            x + 17.0,
            y + 10.0
        );
    }
    let rows = items.len().div_ceil(2) as f64;
    for (i, (colour, label, dashed)) in lines.iter().enumerate() {
        let y = y0 + 16.0 * (rows + i as f64) + 6.0;
        let dash = if *dashed {
            r#" stroke-dasharray="4 3""#
        } else {
            ""
        };
        let _ = writeln!(
            svg,
            r#"<line x1="{x0}" y1="{y}" x2="{}" y2="{y}" stroke="{colour}" stroke-width="2.5"{dash}/><text x="{}" y="{}" font-size="11">{label}</text>"#,
            x0 + 24.0,
            x0 + 30.0,
            y + 4.0
        );
    }
    let y = y0 + 16.0 * (rows + lines.len() as f64) + 6.0;
    let _ = writeln!(
        svg,
        r##"<circle cx="{}" cy="{y}" r="5" fill="#1f9e1f"/><text x="{}" y="{}" font-size="11">start</text><circle cx="{}" cy="{y}" r="5" fill="#d62728"/><text x="{}" y="{}" font-size="11">goal</text>"##,
        x0 + 6.0,
        x0 + 16.0,
        y + 4.0,
        x0 + 66.0,
        x0 + 76.0,
        y + 4.0
    );
    if scene.explored.is_some_and(|e| e.meet.is_some()) {
        let _ = writeln!(
            svg,
            r#"<path d="M {a} {b} L {c} {y} L {a} {d} L {e} {y} Z" fill="{MEET}"/><text x="{t}" y="{ty}" font-size="11">meeting node</text>"#,
            a = x0 + 131.0,
            b = y - 6.0,
            c = x0 + 136.0,
            d = y + 6.0,
            e = x0 + 126.0,
            t = x0 + 142.0,
            ty = y + 4.0
        );
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes the picture as SVG.
pub fn write_svg(path: &Path, scene: &Scene<'_>) -> anyhow::Result<()> {
    std::fs::write(path, svg(scene)?)
        .with_context(|| format!("cannot write the picture {}", path.display()))
}

/// Writes the picture as PNG (the SVG rendered by resvg, with the system's fonts).
pub fn write_png(path: &Path, scene: &Scene<'_>) -> anyhow::Result<()> {
    let text = svg(scene)?;
    let mut options = resvg::usvg::Options::default();
    options.fontdb_mut().load_system_fonts();
    let tree =
        resvg::usvg::Tree::from_str(&text, &options).context("cannot lay out the picture")?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .context("the picture has no area")?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .save_png(path)
        .with_context(|| format!("cannot write the picture {}", path.display()))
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

    #[test]
    fn ticks_are_round_numbers_with_clean_labels() {
        let t = ticks(0.0, 1.0, 5);
        assert_eq!(t.first().map(|t| t.1.as_str()), Some("0.0"));
        assert!(t.iter().any(|t| t.1 == "0.6"), "{t:?}");
        let labels: Vec<String> = ticks(-20.5, 20.5, 5).into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["-20", "-10", "0", "10", "20"]);
    }
}
