//! Map topics: an OccupancyGrid (map_server's `/map`, or a costmap as nav2 publishes one)
//! and its OccupancyGridUpdates, as nav2's cell values (0 free, 1-252 a cost, 253 inscribed,
//! 254 lethal, 255 unknown) row by row from the top, as twinstar's maps run; ROS's rows run
//! from the origin upwards.

use crate::BridgeError;
use maps::costmap_image::cost_of_occupancy;
use maps::rosmap::MapFrame;
use ros_msgs::{MapMetaData, OccupancyGrid, OccupancyGridUpdate};
use search::rect::Rect;

/// nav2's values of lethal and unknown cells.
const LETHAL: u8 = 254;
const UNKNOWN: u8 = 255;

/// What an OccupancyGrid's values mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapTopic {
    /// Occupancy (map_server's `/map`): read as nav2's static layer reads it by default
    /// (`trinary_costmap`, `lethal_threshold` 100): 100 lethal, -1 unknown, else free.
    Occupancy,
    /// A costmap (`/global_costmap/costmap`): costmap_2d's translation of its costs (0 free,
    /// 1-98 the costs 1-252, 99 inscribed, 100 lethal, -1 unknown) undone.
    Costmap,
}

impl MapTopic {
    /// nav2's value of a cell the message gives as `v`, if `v` is one this topic can hold.
    pub fn value(self, v: i8) -> Option<u8> {
        match (self, v) {
            (_, -1) => Some(UNKNOWN),
            (Self::Occupancy, 100) => Some(LETHAL),
            (Self::Occupancy, 0..=99) => Some(0),
            (Self::Costmap, 0..=100) => Some(cost_of_occupancy(v as u8)),
            _ => None,
        }
    }
}

/// A map topic's message, read: where the map lies and its cells' values from the top row.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicMap {
    pub frame: MapFrame,
    pub values: Vec<u8>,
}

/// Reads a map topic's message, refusing one whose size, resolution, origin or values
/// cannot be a map.
pub fn read_map(grid: &OccupancyGrid, topic: MapTopic) -> Result<TopicMap, BridgeError> {
    let frame = frame_of(&grid.info)?;
    let (width, height) = (frame.width, frame.height);
    if grid.data.len() as u64 != u64::from(width) * u64::from(height) {
        return Err(BridgeError::Field {
            field: "data",
            value: format!("{} values", grid.data.len()),
            expected: "one value a cell: info.width x info.height",
        });
    }
    let values = values_from_top(&grid.data, width, "map", topic)?;
    Ok(TopicMap { frame, values })
}

/// Where a map lies: its resolution, its origin's position and yaw, its size.
fn frame_of(info: &MapMetaData) -> Result<MapFrame, BridgeError> {
    let resolution = f64::from(info.resolution);
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(BridgeError::Field {
            field: "info.resolution",
            value: info.resolution.to_string(),
            expected: "metres a cell, above 0",
        });
    }
    if search::grid::check_size(info.width, info.height).is_err() {
        return Err(BridgeError::Field {
            field: "info.width x info.height",
            value: format!("{} x {}", info.width, info.height),
            expected: "a map of 1 to 32,768 cells a side and at most 2^27 cells",
        });
    }
    let origin = info.origin;
    let yaw = origin.orientation.yaw();
    if !(origin.position.x.is_finite() && origin.position.y.is_finite() && yaw.is_finite()) {
        return Err(BridgeError::Field {
            field: "info.origin",
            value: format!("{origin:?}"),
            expected: "a finite position and orientation",
        });
    }
    Ok(MapFrame {
        resolution,
        origin: [origin.position.x, origin.position.y, yaw],
        height: info.height,
        width: info.width,
    })
}

/// `data`'s rows (from the bottom, `width` values each) as nav2's values from the top.
fn values_from_top(
    data: &[i8],
    width: u32,
    what: &'static str,
    topic: MapTopic,
) -> Result<Vec<u8>, BridgeError> {
    let rows = data.len() / width as usize;
    let mut values = Vec::with_capacity(data.len());
    for (top, row) in data.chunks_exact(width as usize).rev().enumerate() {
        for (x, &v) in row.iter().enumerate() {
            let value = topic.value(v).ok_or(BridgeError::Value {
                what,
                x: x as u32,
                y: (rows - 1 - top) as u32,
                value: v,
                expected: match topic {
                    MapTopic::Occupancy => "an occupancy of 0 to 100, or -1 unknown",
                    MapTopic::Costmap => "a costmap's 0 to 100, or -1 unknown",
                },
            })?;
            values.push(value);
        }
    }
    Ok(values)
}

/// Reads an update of the map at `frame`: the rectangle it changes, in twinstar's cells
/// (rows from the top), and its new values from the rectangle's top row.
pub fn read_update(
    update: &OccupancyGridUpdate,
    frame: &MapFrame,
    topic: MapTopic,
) -> Result<(Rect, Vec<u8>), BridgeError> {
    let outside = || BridgeError::Field {
        field: "x, y, width, height",
        value: format!(
            "{}, {}, {}, {}",
            update.x, update.y, update.width, update.height
        ),
        expected: "a rectangle of at least one cell inside the map",
    };
    let (x, y) = (
        u32::try_from(update.x).map_err(|_| outside())?,
        u32::try_from(update.y).map_err(|_| outside())?,
    );
    let inside = update.width > 0
        && update.height > 0
        && x.checked_add(update.width)
            .is_some_and(|end| end <= frame.width)
        && y.checked_add(update.height)
            .is_some_and(|end| end <= frame.height);
    if !inside {
        return Err(outside());
    }
    if update.data.len() as u64 != u64::from(update.width) * u64::from(update.height) {
        return Err(BridgeError::Field {
            field: "data",
            value: format!("{} values", update.data.len()),
            expected: "one value a cell of the rectangle: width x height",
        });
    }
    let values = values_from_top(&update.data, update.width, "update", topic)?;
    let top = frame.height - (y + update.height);
    Ok((Rect::new(x, top, update.width, update.height), values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_topic_reads_values_as_nav2_does() {
        let occupancy: Vec<_> = [-1, 0, 50, 99, 100]
            .map(|v| MapTopic::Occupancy.value(v))
            .to_vec();
        assert_eq!(occupancy, [Some(255), Some(0), Some(0), Some(0), Some(254)]);
        let costmap: Vec<_> = [-1, 0, 1, 98, 99, 100]
            .map(|v| MapTopic::Costmap.value(v))
            .to_vec();
        assert_eq!(
            costmap,
            [Some(255), Some(0), Some(1), Some(252), Some(253), Some(254)]
        );
        assert_eq!(MapTopic::Occupancy.value(101), None);
        assert_eq!(MapTopic::Costmap.value(-2), None);
    }
}
