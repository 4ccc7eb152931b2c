//! The legend under the map, and the room it takes.

use crate::Scene;
use crate::colours::*;
use std::fmt::Write as _;

/// What the legend shows: swatches of cells (two a row), lines, and whether the meeting
/// node is drawn.
struct Entries<'a> {
    items: Vec<(String, &'a str)>,
    lines: Vec<(&'a str, &'a str, bool)>,
    meet: bool,
}

/// Row height and the space under the map before the first row, pixels.
const ROW: f64 = 16.0;
const ABOVE: f64 = 26.0;

fn entries<'a>(scene: &Scene<'_>) -> Entries<'a> {
    let mut items: Vec<(String, &str)> = vec![(hex(BLOCKED), "obstacle"), (hex(FREE), "free")];
    if scene.grown.is_some() {
        items.push((hex(MARGIN_CELL), "too close for the robot's centre"));
    }
    if scene.unknown.is_some_and(|u| u.iter().any(|&u| u)) {
        items.push((hex(UNKNOWN), "unknown"));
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
    let meet = scene.explored.is_some_and(|e| e.meet.is_some());
    Entries { items, lines, meet }
}

/// The height the legend takes under the map, its last row and a margin included: every
/// row is inside the picture, however many there are.
pub fn height(scene: &Scene<'_>) -> f64 {
    let e = entries(scene);
    let rows = e.items.len().div_ceil(2) + e.lines.len() + 1 + usize::from(e.meet);
    ABOVE + ROW * rows as f64 + 12.0
}

/// The legend under the map, whose bottom left corner is `under`.
pub fn legend(svg: &mut String, under: (f64, f64), scene: &Scene<'_>) {
    let (x0, y0) = (under.0, under.1 + ABOVE);
    let Entries { items, lines, meet } = entries(scene);
    for (i, (colour, label)) in items.iter().enumerate() {
        let (x, y) = (x0 + 250.0 * (i % 2) as f64, y0 + ROW * (i / 2) as f64);
        let _ = writeln!(
            svg,
            r##"<rect x="{x}" y="{y}" width="12" height="12" fill="{colour}" stroke="#888888"/><text x="{}" y="{}" font-size="11">{label}</text>"##,
            x + 17.0,
            y + 10.0
        );
    }
    let rows = items.len().div_ceil(2) as f64;
    for (i, (colour, label, dashed)) in lines.iter().enumerate() {
        let y = y0 + ROW * (rows + i as f64) + 6.0;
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
    let y = y0 + ROW * (rows + lines.len() as f64) + 6.0;
    let _ = writeln!(
        svg,
        r##"<circle cx="{}" cy="{y}" r="5" fill="{START}"/><text x="{}" y="{}" font-size="11">start</text><circle cx="{}" cy="{y}" r="5" fill="{GOAL}"/><text x="{}" y="{}" font-size="11">goal{}; blue lines: the map frame, metres</text>"##,
        x0 + 6.0,
        x0 + 16.0,
        y + 4.0,
        x0 + 66.0,
        x0 + 76.0,
        y + 4.0,
        if scene.robot.is_some() {
            " (the robot's disc to scale around each)"
        } else {
            ""
        }
    );
    if meet {
        let y = y + ROW;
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
