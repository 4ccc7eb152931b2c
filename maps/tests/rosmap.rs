//! map_server maps written by the test itself, cell by cell, and malformed ones.

use maps::LoadError;
use maps::rosmap::{LoadedMap, Unknown, load_map, read_image_map, read_ros_map};
use search::Cell;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A binary PGM (P5) of `rows` (first row on top).
fn pgm(rows: &[&[u8]]) -> Vec<u8> {
    let mut bytes = format!("P5\n{} {}\n255\n", rows[0].len(), rows.len()).into_bytes();
    for row in rows {
        bytes.extend_from_slice(row);
    }
    bytes
}

fn yaml(image: &str, extra: &str) -> String {
    format!(
        "image: {image}\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.6\nfree_thresh: 0.2\n{extra}"
    )
}

fn passable(map: &LoadedMap) -> Vec<Vec<bool>> {
    (0..map.grid.height())
        .map(|y| {
            (0..map.grid.width())
                .map(|x| map.grid.is_passable(Cell::new(x, y)))
                .collect()
        })
        .collect()
}

/// Gray 102 is p = 0.6 exactly (occupied, inclusive); 204 is p = 0.2 (free, inclusive);
/// 103 and 203 lie between (unknown).
#[test]
fn thresholds_are_inclusive_and_the_first_row_is_the_top() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "m.pgm",
        &pgm(&[&[102, 103, 203, 204], &[0, 255, 255, 255]]),
    );
    let path = write(
        dir.path(),
        "m.yaml",
        yaml("m.pgm", "mode: trinary\n").as_bytes(),
    );
    let map = read_ros_map(&path, Unknown::Blocked).unwrap();
    assert_eq!(
        passable(&map),
        [[false, false, false, true], [false, true, true, true]]
    );
    let map = read_ros_map(&path, Unknown::Free).unwrap();
    assert_eq!(
        passable(&map),
        [[false, true, true, true], [false, true, true, true]]
    );
}

/// With `negate`, white is occupied.
#[test]
fn negate_swaps_black_and_white() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.pgm", &pgm(&[&[0, 255]]));
    let path = write(
        dir.path(),
        "m.yaml",
        yaml("m.pgm", "")
            .replace("negate: 0", "negate: 1")
            .as_bytes(),
    );
    let map = read_ros_map(&path, Unknown::Blocked).unwrap();
    assert_eq!(passable(&map), [[true, false]]);
}

/// The origin is the lower-left corner of the lower-left pixel: the top-left cell's centre
/// is (origin.x + 0.5 r, origin.y + (height - 0.5) r).
#[test]
fn origin_places_the_lower_left_corner() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "m.pgm",
        &pgm(&[&[255; 4], &[255; 4], &[255; 4]]),
    );
    let path = write(dir.path(), "m.yaml", yaml("m.pgm", "").as_bytes());
    let map = read_ros_map(&path, Unknown::Blocked).unwrap();
    let frame = map.frame;
    let close =
        |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
    assert!(close(frame.cell_centre(Cell::new(0, 2)), [-0.95, 2.05]));
    assert!(close(frame.cell_centre(Cell::new(0, 0)), [-0.95, 2.25]));
    assert!(close(frame.cell_centre(Cell::new(3, 0)), [-0.65, 2.25]));
    assert_eq!(frame.cell_at([-0.95, 2.05]), Some(Cell::new(0, 2)));
    assert_eq!(frame.cell_at([-0.61, 2.29]), Some(Cell::new(3, 0)));
    assert_eq!(frame.cell_at([-1.01, 2.05]), None);
    assert_eq!(frame.cell_at([-0.95, 2.31]), None);
    // A quarter turn: the map's x axis points along the world's y.
    let turned = write(
        dir.path(),
        "turned.yaml",
        yaml("m.pgm", "")
            .replace("[-1.0, 2.0, 0.0]", "[0.0, 0.0, 1.5707963267948966]")
            .as_bytes(),
    );
    let frame = read_ros_map(&turned, Unknown::Blocked).unwrap().frame;
    assert!(close(frame.cell_centre(Cell::new(0, 2)), [-0.05, 0.05]));
    assert!(close(frame.cell_centre(Cell::new(3, 2)), [-0.05, 0.35]));
    assert_eq!(frame.cell_at([-0.05, 0.35]), Some(Cell::new(3, 2)));
}

/// PNG images, colour and grey, with transparency read as unknown.
#[test]
fn png_images_are_read_by_the_mean_of_their_channels() {
    let dir = tempfile::tempdir().unwrap();
    let mut image = image::RgbaImage::new(3, 1);
    image.put_pixel(0, 0, image::Rgba([255, 255, 255, 255]));
    image.put_pixel(1, 0, image::Rgba([0, 0, 30, 255]));
    image.put_pixel(2, 0, image::Rgba([255, 255, 255, 0]));
    image.save(dir.path().join("c.png")).unwrap();
    let path = write(dir.path(), "c.yaml", yaml("c.png", "").as_bytes());
    assert_eq!(
        passable(&read_ros_map(&path, Unknown::Blocked).unwrap()),
        [[true, false, false]]
    );
    assert_eq!(
        passable(&read_ros_map(&path, Unknown::Free).unwrap()),
        [[true, false, true]]
    );
    // A plain image, at a given resolution, with the default thresholds.
    let map = read_image_map(&dir.path().join("c.png"), 0.25, Unknown::Blocked).unwrap();
    assert_eq!(map.frame.resolution, 0.25);
    assert_eq!(map.frame.origin, [0.0, 0.0, 0.0]);
    // load_map picks the reader by extension.
    let map = load_map(&path, Unknown::Blocked, None).unwrap();
    assert_eq!(map.frame.resolution, 0.1);
}

fn error_of(dir: &Path, yaml_text: &str) -> String {
    let path = write(dir, "bad.yaml", yaml_text.as_bytes());
    read_ros_map(&path, Unknown::Blocked)
        .expect_err(yaml_text)
        .to_string()
}

#[test]
fn malformed_yaml_is_refused_naming_the_file_line_and_value() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.pgm", &pgm(&[&[255, 0]]));
    let cases: &[(&str, &str)] = &[
        ("image: m.pgm\nresolution: [0.1\n", "bad.yaml:"),
        (
            &yaml("m.pgm", "").replace("resolution: 0.1", "resolution: -2"),
            "bad.yaml:2: field `resolution`: `-2`",
        ),
        (
            &yaml("m.pgm", "").replace("[-1.0, 2.0, 0.0]", "[1, 2]"),
            "bad.yaml:3: field `origin`",
        ),
        (
            &yaml("m.pgm", "").replace("negate: 0", "negate: 7"),
            "bad.yaml:4: field `negate`: `7`",
        ),
        (
            &yaml("m.pgm", "").replace("occupied_thresh: 0.6", "occupied_thresh: 1.5"),
            "bad.yaml:5: field `occupied_thresh`: `1.5`",
        ),
        (
            &yaml("m.pgm", "").replace("free_thresh: 0.2", "free_thresh: 0.9"),
            "bad.yaml:6: field `free_thresh`",
        ),
        (
            &yaml("m.pgm", "mode: raw\n"),
            "bad.yaml:7: field `mode`: `raw`",
        ),
        ("image: m.pgm\nresolution: 0.1\n", "origin"),
        (&yaml("missing.pgm", ""), "missing.pgm"),
    ];
    for (text, expected) in cases {
        let message = error_of(dir.path(), text);
        assert!(message.contains(expected), "{text:?}: {message}");
    }
}

/// nav2's map_server reads the keys it knows and ignores the others; so does this reader,
/// and it says which it ignored.
#[test]
fn unknown_yaml_keys_are_ignored_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.pgm", &pgm(&[&[255, 0]]));
    let path = write(
        dir.path(),
        "extra.yaml",
        yaml(
            "m.pgm",
            "colour: 3\nsaved_by: {tool: map_saver, version: 2}\n",
        )
        .as_bytes(),
    );
    let map = read_ros_map(&path, Unknown::Blocked).unwrap();
    assert_eq!(passable(&map), [[true, false]]);
    assert_eq!(map.warnings.len(), 2, "{:?}", map.warnings);
    assert!(
        map.warnings[0].contains("extra.yaml: ignored the key `colour`"),
        "{:?}",
        map.warnings
    );
    assert!(map.warnings[1].contains("`saved_by`"), "{:?}", map.warnings);
    // A key given twice is still refused.
    let twice = yaml("m.pgm", "resolution: 0.2\n");
    assert!(!error_of(dir.path(), &twice).is_empty());
}

#[test]
fn broken_and_absurd_images_are_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    let check = |bytes: &[u8], expected: &str| {
        write(dir.path(), "i.pgm", bytes);
        let path = write(dir.path(), "i.yaml", yaml("i.pgm", "").as_bytes());
        let error = read_ros_map(&path, Unknown::Blocked).unwrap_err();
        assert!(matches!(error, LoadError::Image { .. }), "{error}");
        let message = error.to_string();
        assert!(
            message.contains("i.pgm") && message.contains(expected),
            "{message}"
        );
    };
    // A width of 10^9 and a height of 10^9, with no pixels at all.
    check(b"P5\n1000000000 1000000000\n255\n", "");
    // Pixels missing.
    check(b"P5\n4 4\n255\n\x00\x00", "");
    // Not an image.
    check(b"hello", "");
}

/// `to_cells` undoes `to_world` on a turned frame.
#[test]
fn cells_and_the_world_go_back_and_forth() {
    let frame = maps::rosmap::MapFrame {
        resolution: 0.05,
        origin: [-3.0, 2.0, 0.4],
        height: 100,
        width: 200,
    };
    let (x, y) = (37.25, 81.5);
    let [bx, by] = frame.to_cells(frame.to_world(x, y));
    assert!((bx - x).abs() < 1e-9 && (by - y).abs() < 1e-9, "{bx} {by}");
}
