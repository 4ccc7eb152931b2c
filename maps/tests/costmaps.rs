//! Costs read from files: a map_server map in scale mode, and a costmap as nav2's map_saver
//! writes it, each written by the test pixel by pixel; and costmaps that make no sense.

use maps::LoadError;
use maps::costmap_image::read_costmap;
use maps::rosmap::{Unknown, read_ros_map};
use search::Cell;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A binary PGM (P5) of one row.
fn pgm(row: &[u8]) -> Vec<u8> {
    let mut bytes = format!("P5\n{} 1\n255\n", row.len()).into_bytes();
    bytes.extend_from_slice(row);
    bytes
}

fn yaml(image: &str, mode: &str) -> String {
    format!(
        "image: {image}\nmode: {mode}\nresolution: 0.05\norigin: [1.0, -2.0, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.25\n"
    )
}

/// The full message of an error and its sources.
fn chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        text += &format!(": {e}");
        source = e.source();
    }
    text
}

/// p = (255 - gray) / 255 against free 0.25 and occupied 0.65: gray 191 is p = 0.251 (just
/// graded), 127 is p = 0.502 (64 % of the way), 90 is p = 0.647 (99 %).
#[test]
fn a_scale_map_grades_the_pixels_between_its_thresholds() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.pgm", &pgm(&[255, 191, 127, 90, 89, 0]));
    let path = write(dir.path(), "m.yaml", yaml("m.pgm", "scale").as_bytes());
    let map = read_ros_map(&path, Unknown::Blocked).unwrap();
    let free: Vec<bool> = (0..6)
        .map(|x| map.grid.is_passable(Cell::new(x, 0)))
        .collect();
    assert_eq!(free, [true, true, true, true, false, false]);
    let costs = map.costs.expect("a scale map has costs");
    let cost = |x| costs.cost(Cell::new(x, 0));
    let graded = |gray: f64| {
        let p = (255.0 - gray) / 255.0;
        let occupancy = (100.0 * (p - 0.25) / 0.4f64).round() as u32;
        (occupancy * 254 / 100) as u8
    };
    assert_eq!(cost(0), 0);
    assert_eq!(cost(1), graded(191.0));
    assert_eq!(cost(2), graded(127.0));
    assert_eq!(cost(3), graded(90.0));
    assert!(cost(1) < cost(2) && cost(2) < cost(3) && cost(3) <= 252);
    // The same image in trinary mode: the graded pixels are unknown, and there are no costs.
    let path = write(dir.path(), "t.yaml", yaml("m.pgm", "trinary").as_bytes());
    let map = read_ros_map(&path, Unknown::Blocked).unwrap();
    assert!(map.costs.is_none());
    assert!(!map.grid.is_passable(Cell::new(2, 0)));
}

/// Every occupancy nav2 publishes for a costmap, saved as map_saver does in scale mode, reads
/// back as the cost nav2 meant (to the resolution of the table), unknown cells transparent.
#[test]
fn a_saved_costmap_reads_back_its_costs() {
    let dir = tempfile::tempdir().unwrap();
    let occupancies: Vec<u8> = (0..=100).collect();
    let mut image = image::RgbaImage::new(occupancies.len() as u32 + 1, 1);
    for (x, &v) in occupancies.iter().enumerate() {
        let gray = (255.0 * (100.0 - f64::from(v)) / 100.0).round() as u8;
        image.put_pixel(x as u32, 0, image::Rgba([gray, gray, gray, 255]));
    }
    image.put_pixel(occupancies.len() as u32, 0, image::Rgba([0, 0, 0, 0]));
    image.save(dir.path().join("costmap.png")).unwrap();
    let path = write(
        dir.path(),
        "costmap.yaml",
        yaml("costmap.png", "scale").as_bytes(),
    );
    let saved = read_costmap(&path).unwrap();
    assert_eq!((saved.frame.width, saved.frame.height), (102, 1));
    assert_eq!(saved.frame.origin, [1.0, -2.0, 0.0]);
    // Each value read publishes as the occupancy it was saved from, by costmap_2d's own
    // table (written out here, not taken from the reader).
    let published = |c: u8| match c {
        0 => 0,
        253 => 99,
        254 => 100,
        c => (1 + 97 * (u32::from(c) - 1) / 251) as u8,
    };
    assert_eq!(saved.values.len(), occupancies.len() + 1);
    for (&v, &cost) in occupancies.iter().zip(&saved.values) {
        assert!(cost <= 254, "occupancy {v} read as {cost}");
        assert_eq!(published(cost), v, "occupancy {v} read as cost {cost}");
        // The smallest such cost.
        if (2..=252).contains(&cost) {
            assert!(published(cost - 1) < v, "occupancy {v} read as cost {cost}");
        }
    }
    assert_eq!(&saved.values[98..], [252, 253, 254, 255]);
}

#[test]
fn costmaps_that_make_no_sense_are_refused_with_the_file_and_value() {
    let dir = tempfile::tempdir().unwrap();
    // A colour in a costmap.
    let mut image = image::RgbaImage::new(3, 2);
    image.put_pixel(2, 1, image::Rgba([200, 10, 10, 255]));
    image.save(dir.path().join("red.png")).unwrap();
    let path = write(dir.path(), "red.yaml", yaml("red.png", "scale").as_bytes());
    let error = read_costmap(&path).unwrap_err();
    assert!(matches!(error, LoadError::Image { .. }));
    let message = chain(&error);
    assert!(
        message.contains("red.png") && message.contains("pixel (2, 1) is coloured (red 200"),
        "{message}"
    );
    // A costmap saved in trinary mode has no costs.
    write(dir.path(), "t.pgm", &pgm(&[254, 0]));
    let path = write(dir.path(), "t.yaml", yaml("t.pgm", "trinary").as_bytes());
    let message = chain(&read_costmap(&path).unwrap_err());
    assert!(message.contains("t.yaml:2: field `mode`"), "{message}");
    // Thresholds the wrong way round.
    let text = yaml("t.pgm", "scale").replace("free_thresh: 0.25", "free_thresh: 0.8");
    let path = write(dir.path(), "f.yaml", text.as_bytes());
    let message = chain(&read_costmap(&path).unwrap_err());
    assert!(
        message.contains("f.yaml:7: field `free_thresh`: `0.8`"),
        "{message}"
    );
}
