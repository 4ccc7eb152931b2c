//! The legend under the map.

use crate::Scene;
use crate::colours::*;
use std::fmt::Write as _;

/// The legend under the map, at `at`.
pub fn legend(svg: &mut String, at: (f64, f64), scene: &Scene<'_>) {
    let (x0, y0) = at;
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
    if scene.explored.is_some_and(|e| e.meet.is_some()) {
        let y = y + 16.0;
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
