//! A map published as ROS publishes it (rows from the origin upwards, costmap_2d's
//! translation of costs) and its updates, read back: every cell at the place and with the
//! value ROS means, written out here apart from the bridge.

use maps::rosmap::MapFrame;
use nav2_bridge::{BridgeError, MapTopic, read_map, read_update};
use proptest::prelude::*;
use ros_msgs::{MapMetaData, OccupancyGrid, OccupancyGridUpdate, Point, Pose, Quaternion};
use search::Cell;

/// costmap_2d's translation of a cost into an OccupancyGrid value.
fn published(cost: u8) -> i8 {
    match cost {
        0 => 0,
        253 => 99,
        254 => 100,
        255 => -1,
        c => (1 + 97 * (i32::from(c) - 1) / 251) as i8,
    }
}

/// The world centre of ROS cell `(x, y)` (row `y` from the origin up) of a map at `origin`.
fn ros_centre(origin: [f64; 3], resolution: f64, x: u32, y: u32) -> [f64; 2] {
    let (lx, ly) = (
        (f64::from(x) + 0.5) * resolution,
        (f64::from(y) + 0.5) * resolution,
    );
    let (sin, cos) = origin[2].sin_cos();
    [
        origin[0] + cos * lx - sin * ly,
        origin[1] + sin * lx + cos * ly,
    ]
}

fn grid(width: u32, height: u32, origin: [f64; 3], data: Vec<i8>) -> OccupancyGrid {
    OccupancyGrid {
        info: MapMetaData {
            resolution: 0.25,
            width,
            height,
            origin: Pose {
                position: Point {
                    x: origin[0],
                    y: origin[1],
                    z: 0.0,
                },
                orientation: Quaternion::from_yaw(origin[2]),
            },
            ..MapMetaData::default()
        },
        data,
        ..OccupancyGrid::default()
    }
}

fn costs() -> impl Strategy<Value = u8> {
    prop_oneof![Just(0u8), 1u8..=252, Just(253u8), Just(254u8), Just(255u8)]
}

proptest! {
    #[test]
    fn a_costmap_and_its_updates_read_as_ros_means_them(
        (width, height, cells, rect) in (1u32..12, 1u32..12).prop_flat_map(|(w, h)| (
            Just(w), Just(h),
            prop::collection::vec(costs(), (w * h) as usize),
            (0..w, 0..h).prop_flat_map(move |(x, y)| (Just(x), Just(y), 1..=w - x, 1..=h - y)),
        )),
        yaw in -3.0f64..3.0,
        update_costs in prop::collection::vec(costs(), 144),
    ) {
        let origin = [1.5, -2.0, yaw];
        let data: Vec<i8> = cells.iter().map(|&c| published(c)).collect();
        let map = read_map(&grid(width, height, origin, data.clone()), MapTopic::Costmap).unwrap();
        let frame: MapFrame = map.frame;
        prop_assert_eq!((frame.width, frame.height), (width, height));
        for ros_y in 0..height {
            for x in 0..width {
                let value = data[(ros_y * width + x) as usize];
                let centre = ros_centre(origin, 0.25, x, ros_y);
                let cell = frame.cell_at(centre).expect("on the map");
                let ours = map.values[(cell.y * width + cell.x) as usize];
                prop_assert_eq!(published(ours), value, "cell ({}, {})", x, ros_y);
                let back = frame.cell_centre(cell);
                prop_assert!((back[0] - centre[0]).abs() < 1e-9 && (back[1] - centre[1]).abs() < 1e-9);
            }
        }
        let (ux, uy, uw, uh) = rect;
        let update_data: Vec<i8> = update_costs[..(uw * uh) as usize].iter().map(|&c| published(c)).collect();
        let update = OccupancyGridUpdate {
            x: ux as i32, y: uy as i32, width: uw, height: uh, data: update_data.clone(),
            ..OccupancyGridUpdate::default()
        };
        let (changed, values) = read_update(&update, &frame, MapTopic::Costmap).unwrap();
        prop_assert_eq!((changed.width, changed.height), (uw, uh));
        for j in 0..uh {
            for i in 0..uw {
                let value = update_data[(j * uw + i) as usize];
                let cell = frame.cell_at(ros_centre(origin, 0.25, ux + i, uy + j)).unwrap();
                let (dx, dy) = (cell.x - changed.x, cell.y - changed.y);
                prop_assert!(dx < uw && dy < uh, "{:?} outside {:?}", cell, changed);
                prop_assert_eq!(published(values[(dy * uw + dx) as usize]), value);
            }
        }
    }
}

#[test]
fn maps_that_cannot_be_read_say_why() {
    let origin = [0.0, 0.0, 0.0];
    let short = read_map(&grid(3, 2, origin, vec![0; 5]), MapTopic::Occupancy).unwrap_err();
    assert!(short.to_string().contains("5 values"), "{short}");
    let value = read_map(&grid(2, 1, origin, vec![0, 101]), MapTopic::Occupancy).unwrap_err();
    assert_eq!(
        value,
        BridgeError::Value {
            what: "map",
            x: 1,
            y: 0,
            value: 101,
            expected: "an occupancy of 0 to 100, or -1 unknown",
        }
    );
    let mut flat = grid(2, 1, origin, vec![0, 0]);
    flat.info.resolution = 0.0;
    let resolution = read_map(&flat, MapTopic::Occupancy).unwrap_err();
    assert!(
        resolution.to_string().starts_with("info.resolution is 0"),
        "{resolution}"
    );
    let map = read_map(&grid(4, 4, origin, vec![0; 16]), MapTopic::Occupancy).unwrap();
    for (x, y, width, height) in [(3, 0, 2, 1), (-1, 0, 1, 1), (0, 0, 0, 1), (0, 4, 1, 1)] {
        let update = OccupancyGridUpdate {
            x,
            y,
            width,
            height,
            data: vec![0; (width * height) as usize],
            ..OccupancyGridUpdate::default()
        };
        let outside = read_update(&update, &map.frame, MapTopic::Occupancy).unwrap_err();
        assert!(outside.to_string().contains("inside the map"), "{outside}");
    }
    // Occupancy: a value the static layer takes as free is free, 100 lethal.
    let occupancy = read_map(&grid(3, 1, origin, vec![65, 100, -1]), MapTopic::Occupancy).unwrap();
    assert_eq!(occupancy.values, [0, 254, 255]);
    assert_eq!(map.frame.cell_at([0.1, 0.9]), Some(Cell::new(0, 0)));
}
