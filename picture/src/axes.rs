//! The map frame over the map: lines of constant x and of constant y in metres (turned with
//! the map's yaw, as the YAML's origin gives it), labelled where they leave the drawing, and
//! a scale bar, so that a picture can be held against what RViz shows.

use crate::colours::METRIC_GRID;
use crate::plot::{tick_step, ticks_every};
use crate::view::View;
use maps::rosmap::MapFrame;
use std::fmt::Write as _;

/// The part of the segment from `a` to `b` inside `[0, w] x [0, h]` (Liang-Barsky).
fn clip(a: (f64, f64), b: (f64, f64), w: f64, h: f64) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0), (dx, w - a.0), (-dy, a.1), (dy, h - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 < t1).then(|| {
        let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
        (at(t0), at(t1))
    })
}

/// Draws the metric grid and the scale bar over the drawing of `view` placed at `at`.
pub fn metric_grid(svg: &mut String, frame: &MapFrame, view: &View, at: (f64, f64)) {
    let (w, h) = view.pixels();
    let corners = [
        (view.x0, view.y0),
        (view.x0 + view.width, view.y0),
        (view.x0, view.y0 + view.height),
        (view.x0 + view.width, view.y0 + view.height),
    ]
    .map(|(x, y)| frame.to_world(f64::from(x), f64::from(y)));
    let low = |k: usize| corners.iter().map(|c| c[k]).fold(f64::INFINITY, f64::min);
    let high = |k: usize| {
        corners
            .iter()
            .map(|c| c[k])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let span = (high(0) - low(0)).max(high(1) - low(1));
    // One step for both axes: about six lines across the longer side.
    let step = tick_step(span, 6);
    let lines = |k: usize| ticks_every(low(k), high(k), step);
    let pixel = |world: [f64; 2]| {
        let [x, y] = frame.to_cells(world);
        view.at(x, y)
    };
    for (k, name) in [(0, "x"), (1, "y")] {
        for (value, label) in lines(k) {
            // A line of constant world x (or y), long enough to cross the whole drawing.
            let ends = [low(1 - k) - span, high(1 - k) + span].map(|other| {
                let mut world = [0.0; 2];
                (world[k], world[1 - k]) = (value, other);
                pixel(world)
            });
            let Some((a, b)) = clip(ends[0], ends[1], w, h) else {
                continue;
            };
            // A line along the drawing's border would hide it, and its label a corner's.
            let along = |p: (f64, f64), q: (f64, f64)| {
                (p.0 - q.0).abs() < 8.0 && (p.0.min(q.0) < 8.0 || p.0.max(q.0) > w - 8.0)
                    || (p.1 - q.1).abs() < 8.0 && (p.1.min(q.1) < 8.0 || p.1.max(q.1) > h - 8.0)
            };
            if along(a, b) {
                continue;
            }
            // The label goes where the line leaves the drawing lowest (x) or leftmost (y).
            let end = match (k, a.1 > b.1, a.0 < b.0) {
                (0, true, _) | (1, _, true) => a,
                _ => b,
            };
            let _ = writeln!(
                svg,
                r#"<line class="metric-{name}" data-metres="{value}" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{METRIC_GRID}" stroke-opacity="0.45" stroke-width="0.8"/>"#,
                at.0 + a.0,
                at.1 + a.1,
                at.0 + b.0,
                at.1 + b.1,
            );
            // Labelled below the drawing where an x line leaves by the bottom, inside its
            // left edge where a y line leaves by the left (with a yaw, some lines leave by
            // the other sides and go unlabelled: their neighbours say what they are).
            let (label_x, label_y, anchor) = match (k, end.1 >= h - 1.0, end.0 <= 1.0) {
                (0, true, _) => (end.0, h + 12.0, "middle"),
                (1, _, true) => (4.0, end.1.clamp(12.0, h - 4.0) - 3.0, "start"),
                _ => continue,
            };
            let _ = writeln!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" font-size="10" fill="{METRIC_GRID}" stroke="white" stroke-width="3" paint-order="stroke" text-anchor="{anchor}">{name} {label} m</text>"#,
                at.0 + label_x,
                at.1 + label_y,
            );
        }
    }
    scale_bar(svg, frame, view, at, step);
}

/// A bar of `length` metres at the drawing's lower left.
fn scale_bar(svg: &mut String, frame: &MapFrame, view: &View, at: (f64, f64), length: f64) {
    let (_, h) = view.pixels();
    let pixels = length / frame.resolution * view.scale;
    let (x, y) = (at.0 + 12.0, at.1 + h - 14.0);
    let _ = writeln!(
        svg,
        r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="22" fill="white" fill-opacity="0.85"/><path d="M {x:.1} {:.1} V {y:.1} H {:.1} V {:.1}" fill="none" stroke="#111111" stroke-width="2"/><text x="{:.1}" y="{:.1}" font-size="10" text-anchor="middle">{length} m</text>"##,
        x - 6.0,
        y - 14.0,
        pixels + 12.0,
        y - 5.0,
        x + pixels,
        y - 5.0,
        x + pixels / 2.0,
        y - 4.0,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_are_clipped_to_the_drawing() {
        let ((ax, ay), (bx, by)) = clip((-10.0, 5.0), (30.0, 5.0), 20.0, 10.0).unwrap();
        assert_eq!((ax, ay, bx, by), (0.0, 5.0, 20.0, 5.0));
        assert!(clip((-10.0, 15.0), (30.0, 15.0), 20.0, 10.0).is_none());
    }
}
