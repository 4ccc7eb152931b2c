//! Pictures of a real-looking ROS map ([`common::arena`]: mostly unknown space around a
//! small arena, an origin that is not zero and a yaw, as map_saver writes a robot's map).
//! The picture is cropped to what is known, and its metric grid puts an obstacle at its
//! metric position.
//!
//! `TWINSTAR_PICTURE_OUT=FILE.png` also writes the picture there (the README's).

mod common;

use common::arena::{PILLAR, PILLAR_CELLS, RESOLUTION, cell_of, to_world, write_map};
use common::{code, stderr, twinstar};
use std::path::Path;

/// The value of an attribute of an SVG element's text.
fn attribute(element: &str, name: &str) -> String {
    let key = format!(" {name}=\"");
    let start = element
        .find(&key)
        .unwrap_or_else(|| panic!("{name} in {element}"))
        + key.len();
    element[start..].split('"').next().unwrap().to_string()
}

fn number(element: &str, name: &str) -> f64 {
    attribute(element, name).parse().unwrap()
}

/// The affine map from picture coordinates to the metres of one axis, from its grid lines.
fn axis(svg: &str, class: &str) -> ([f64; 2], f64) {
    let lines: Vec<(f64, [f64; 2], [f64; 2])> = svg
        .split('<')
        .filter(|e| e.starts_with("line") && e.contains(&format!("class=\"{class}\"")))
        .map(|e| {
            (
                number(e, "data-metres"),
                [number(e, "x1"), number(e, "y1")],
                [number(e, "x2"), number(e, "y2")],
            )
        })
        .collect();
    assert!(lines.len() >= 2, "{class}: {} lines", lines.len());
    let (v0, a0, b0) = lines[0];
    let (v1, a1, _) = lines[lines.len() - 1];
    // The metres grow along the lines' normal, at (v1 - v0) over the distance between them.
    let d = [b0[0] - a0[0], b0[1] - a0[1]];
    let norm = d[0].hypot(d[1]);
    let n = [-d[1] / norm, d[0] / norm];
    let across = n[0] * (a1[0] - a0[0]) + n[1] * (a1[1] - a0[1]);
    let gradient = [n[0] * (v1 - v0) / across, n[1] * (v1 - v0) / across];
    (gradient, v0 - gradient[0] * a0[0] - gradient[1] * a0[1])
}

/// Draws the test's query on `map` as SVG, with `extra` options, and returns the SVG text.
fn draw(map: &Path, extra: &[&str]) -> String {
    let svg_path = map.with_extension("svg");
    let mut args = vec![
        "plan",
        "--map",
        map.to_str().unwrap(),
        "--start-m",
        "-1.4,-0.6",
        "--goal-m",
        "1.4,0.9",
        "--mode",
        "inproc",
        "--svg",
        svg_path.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let output = twinstar(&args);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    std::fs::read_to_string(&svg_path).unwrap()
}

#[test]
fn a_robot_map_is_cropped_to_what_is_known_and_drawn_in_metres() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path());
    let mut extra = vec!["--smooth", "--track", "--robot-radius", "0.105"];
    let readme = std::env::var("TWINSTAR_PICTURE_OUT").ok();
    if let Some(png) = &readme {
        extra.extend(["--png", png]);
    }
    let svg = draw(&map, &extra);

    // Picture coordinates to metres, from the grid lines alone.
    let (gx, bx) = axis(&svg, "metric-x");
    let (gy, by) = axis(&svg, "metric-y");
    // Metres to picture coordinates: the 2 x 2 system inverted.
    let to_picture = |w: [f64; 2]| {
        let det = gx[0] * gy[1] - gx[1] * gy[0];
        let (rx, ry) = (w[0] - bx, w[1] - by);
        [
            (rx * gy[1] - ry * gx[1]) / det,
            (ry * gx[0] - rx * gy[0]) / det,
        ]
    };
    // The map's raster and where it lies in the picture.
    let frame = svg.split('<').find(|e| e.starts_with("svg x=")).unwrap();
    let (sx, sy) = (number(frame, "x"), number(frame, "y"));
    let image = svg.split('<').find(|e| e.starts_with("image")).unwrap();
    let data = attribute(image, "href");
    let png = data.strip_prefix("data:image/png;base64,").unwrap();
    use base64::Engine as _;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(png)
        .unwrap();
    let raster = image::load_from_memory(&bytes).unwrap().to_rgb8();
    let (iw, ih) = (number(image, "width"), number(image, "height"));
    let pixel = |p: [f64; 2]| {
        let x = ((p[0] - sx) * f64::from(raster.width()) / iw).floor() as u32;
        let y = ((p[1] - sy) * f64::from(raster.height()) / ih).floor() as u32;
        raster.get_pixel(x, y).0
    };
    // The pillar is where the metric grid says it is: obstacle colour at its centre, free
    // ground a pillar's side away on every side.
    let blocked = [64, 64, 64];
    assert_eq!(pixel(to_picture(PILLAR)), blocked);
    let side = f64::from(PILLAR_CELLS) * RESOLUTION;
    for (dx, dy) in [(side, 0.0), (-side, 0.0), (0.0, side), (0.0, -side)] {
        let p = to_picture([PILLAR[0] + dx, PILLAR[1] + dy]);
        assert_ne!(pixel(p), blocked, "{dx} {dy}");
    }
    // Cropped to the arena: the drawing spans a little more than its 4 m, not the map's 19 m.
    let (drawn_w, drawn_h) = (number(frame, "width"), number(frame, "height"));
    let corners = [
        [0.0, 0.0],
        [drawn_w, 0.0],
        [0.0, drawn_h],
        [drawn_w, drawn_h],
    ]
    .map(|[x, y]| [x + sx, y + sy])
    .map(|p| {
        [
            gx[0] * p[0] + gx[1] * p[1] + bx,
            gy[0] * p[0] + gy[1] * p[1] + by,
        ]
    });
    let extent = |k: usize| {
        let values = corners.map(|c| c[k]);
        values.iter().cloned().fold(f64::MIN, f64::max)
            - values.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(extent(0) < 7.0 && extent(0) > 4.0, "{}", extent(0));
    // The robot's disc at the start, to scale: 0.105 m.
    let start = to_picture(to_world_of_cell_centre([-1.4, -0.6]));
    let disc = svg
        .split('<')
        .filter(|e| e.starts_with("circle") && e.contains("fill-opacity"))
        .find(|e| (number(e, "cx") - start[0]).hypot(number(e, "cy") - start[1]) < 2.0)
        .expect("a disc at the start");
    let metres_a_pixel = 1.0 / gx[0].hypot(gx[1]);
    assert!((number(disc, "r") / metres_a_pixel - 0.105).abs() < 0.005);
}

/// The centre of the cell a world point lies in.
fn to_world_of_cell_centre(world: [f64; 2]) -> [f64; 2] {
    let (x, y) = cell_of(world);
    to_world(f64::from(x) + 0.5, f64::from(y) + 0.5)
}

#[test]
fn the_whole_map_is_drawn_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path());
    let picture = |extra: &[&str]| {
        let svg = draw(&map, extra);
        let (gx, _) = axis(&svg, "metric-x");
        let frame = svg
            .split('<')
            .find(|e| e.starts_with("svg x="))
            .unwrap()
            .to_string();
        // Metres across the drawing's width.
        number(&frame, "width") * gx[0].hypot(gx[1])
    };
    let cropped = picture(&[]);
    let whole = picture(&["--whole-map", "--picture-size", "1200"]);
    assert!(
        whole > 18.0 && cropped < 7.0,
        "{whole} m against {cropped} m"
    );
}
