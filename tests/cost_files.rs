//! `plan` on costs read from files, as real processes: a costmap nav2 saved, and a
//! map_server map in scale mode, each written by the test pixel by pixel.

mod common;

use common::{code, json, stderr, twinstar, write};
use std::path::Path;

const WIDTH: u32 = 60;
const HEIGHT: u32 = 24;

/// A floor 60 x 24 with a band of high cost (columns 25 to 34, rows 0 to 17) across the
/// straight line from (3, 3) to (56, 3): the way round it, through rows 18 to 23, is free of
/// cost and about 16 cells longer. `band` is the gray level of the band's pixels.
fn banded_image(band: u8, free: u8) -> image::GrayImage {
    image::GrayImage::from_fn(WIDTH, HEIGHT, |x, y| {
        let in_band = (25..35).contains(&x) && y < 18;
        image::Luma([if in_band { band } else { free }])
    })
}

fn yaml(image: &str) -> String {
    format!(
        "image: {image}\nmode: scale\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.25\n"
    )
}

fn plan(map_option: &str, map: &Path, extra: &[&str]) -> serde_json::Value {
    let map = map.to_str().unwrap();
    let mut args = vec![
        "plan", map_option, map, "--start", "3,3", "--goal", "56,3", "--json",
    ];
    if !extra.contains(&"--mode") {
        args.extend(["--mode", "inproc"]);
    }
    args.extend_from_slice(extra);
    let output = twinstar(&args);
    assert_eq!(code(&output), 0, "{}", stderr(&output));
    json(&output)
}

fn crosses_the_band(answer: &serde_json::Value) -> bool {
    answer["path"].as_array().unwrap().iter().any(|cell| {
        let (x, y) = (cell[0].as_u64().unwrap(), cell[1].as_u64().unwrap());
        (25..35).contains(&x) && y < 18
    })
}

#[test]
fn a_saved_costmap_is_planned_on_as_it_is() {
    let dir = tempfile::tempdir().unwrap();
    // Occupancy 90 in the band (cost 234), saved as map_saver does: gray 255 (100 - v) / 100.
    let mut image = banded_image(26, 255);
    // A lethal pillar with a ring of inscribed cells (occupancy 100 and 99) on the way round.
    for (x, y) in [(40, 20), (41, 20), (40, 21), (41, 21)] {
        image.put_pixel(x, y, image::Luma([0]));
    }
    for x in 39..43 {
        for y in [19, 22] {
            image.put_pixel(x, y, image::Luma([3]));
        }
    }
    image.save(dir.path().join("costmap.png")).unwrap();
    let costmap = write(dir.path(), "costmap.yaml", &yaml("costmap.png"));
    let weighted = plan("--costmap", &costmap, &[]);
    assert_eq!(weighted["costs"]["weight"], 2.0, "{weighted}");
    assert!(weighted["costs"]["inflation_radius"].is_null());
    assert!(!crosses_the_band(&weighted), "{weighted}");
    // Neither the pillar nor its inscribed ring is entered.
    for cell in weighted["path"].as_array().unwrap() {
        let (x, y) = (cell[0].as_u64().unwrap(), cell[1].as_u64().unwrap());
        assert!(!((39..43).contains(&x) && (19..23).contains(&y)), "{cell}");
    }
    let flat = plan("--costmap", &costmap, &["--cost-weight", "0"]);
    assert!(crosses_the_band(&flat), "{flat}");
    assert!(flat["cost"].as_f64() < weighted["cost"].as_f64());
    assert!(
        flat["costs"]["cost_integral"].as_f64().unwrap()
            > 3.0 * weighted["costs"]["cost_integral"].as_f64().unwrap()
    );
}

/// The group's tracker process gets the costs with the terrain: its smooth path keeps off
/// the band as the in-process pipeline's does, and reports the same costs.
#[test]
fn smooth_paths_keep_to_the_costs_in_the_tracker_process() {
    let dir = tempfile::tempdir().unwrap();
    banded_image(26, 255)
        .save(dir.path().join("costmap.png"))
        .unwrap();
    let costmap = write(dir.path(), "costmap.yaml", &yaml("costmap.png"));
    let smooth = ["--smooth", "--robot-radius", "0.05"];
    let group = plan(
        "--costmap",
        &costmap,
        &[&smooth[..], &["--mode", "group"]].concat(),
    );
    let alone = plan("--costmap", &costmap, &smooth);
    let costs = &group["smooth"]["costs"];
    assert!(costs["smooth"].is_f64(), "{group}");
    assert_eq!(costs, &alone["smooth"]["costs"]);
    // Crossing the band costs 10 cells x 232. The key points keep off it, and so does the
    // curve round its corner (it is shrunk until it does: 302 before it was held to the
    // costs), so no sample of the smooth path enters the band.
    assert_eq!(costs["key_points"], 0.0);
    assert_eq!(costs["smooth"], 0.0, "{costs}");
    for sample in group["smooth"]["smooth"]["samples"].as_array().unwrap() {
        let (x, y) = (sample[0].as_f64().unwrap(), sample[1].as_f64().unwrap());
        assert!(!((25.0..35.0).contains(&x) && y < 18.0), "{sample}");
    }
}

#[test]
fn a_scale_map_weighs_its_gray_cells_when_costs_are_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    // Gray 127 in the band: p = 0.5, occupancy 63 of the way from free to occupied.
    banded_image(127, 254)
        .save(dir.path().join("floor.png"))
        .unwrap();
    let map = write(dir.path(), "floor.yaml", &yaml("floor.png"));
    // Without costs the band is free ground.
    let flat = plan("--map", &map, &[]);
    assert!(crosses_the_band(&flat), "{flat}");
    let weighted = plan("--map", &map, &["--cost-weight"]);
    assert_eq!(weighted["costs"]["weight"], 2.0);
    assert!(!crosses_the_band(&weighted), "{weighted}");
}

#[test]
fn a_costmap_with_colour_is_refused_naming_the_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let mut image = image::RgbImage::from_pixel(4, 4, image::Rgb([255, 255, 255]));
    image.put_pixel(1, 2, image::Rgb([0, 128, 0]));
    image.save(dir.path().join("green.png")).unwrap();
    let costmap = write(dir.path(), "green.yaml", &yaml("green.png"));
    let output = twinstar(&[
        "plan",
        "--costmap",
        costmap.to_str().unwrap(),
        "--start",
        "0,0",
        "--goal",
        "3,3",
    ]);
    assert_eq!(code(&output), 3, "{}", stderr(&output));
    let message = stderr(&output);
    assert!(
        message.contains("green.png") && message.contains("pixel (1, 2) is coloured"),
        "{message}"
    );
}
