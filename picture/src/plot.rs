//! The line plots beside the map: curvature along the smooth path, and the tracking error.

use crate::points;
use std::fmt::Write as _;

/// A plot's size in pixels.
pub const PLOT: (f64, f64) = (460.0, 250.0);

/// Axis ticks at 1, 2 or 5 times a power of ten, about `n` of them over `[low, high]`, with
/// their labels (as many decimals as the step needs: `0.3`, not `0.30000000000000004`).
pub fn ticks(low: f64, high: f64, n: usize) -> Vec<(f64, String)> {
    ticks_every(low, high, tick_step(high - low, n))
}

/// The step of about `n` ticks over `span`: 1, 2 or 5 times a power of ten.
pub fn tick_step(span: f64, n: usize) -> f64 {
    let raw = span.max(1e-12) / n.max(1) as f64;
    let power = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power)
}

/// The multiples of `step` within `[low, high]`, with their labels.
pub fn ticks_every(low: f64, high: f64, step: f64) -> Vec<(f64, String)> {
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
pub struct Series<'a> {
    pub label: &'a str,
    pub colour: &'a str,
    pub dashed: bool,
    pub points: Vec<(f64, f64)>,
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
pub fn plot(svg: &mut String, at: (f64, f64), title: &str, axes: (&str, &str), series: &[Series]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_numbers_with_clean_labels() {
        let t = ticks(0.0, 1.0, 5);
        assert_eq!(t.first().map(|t| t.1.as_str()), Some("0.0"));
        assert!(t.iter().any(|t| t.1 == "0.6"), "{t:?}");
        let labels: Vec<String> = ticks(-20.5, 20.5, 5).into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["-20", "-10", "0", "10", "20"]);
    }
}
