//! `nav_msgs`, `map_msgs` and `tf2_msgs`: maps, their updates, paths and transforms, the same
//! in every distribution since Humble.

use crate::builtin::{Header, Time};
use crate::geometry::{Pose, PoseStamped, TransformStamped};
use serde::{Deserialize, Serialize};

/// nav_msgs/MapMetaData.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMetaData {
    pub map_load_time: Time,
    /// Metres a cell.
    pub resolution: f32,
    pub width: u32,
    pub height: u32,
    /// The pose of cell (0, 0)'s outer corner in the map frame.
    pub origin: Pose,
}

/// nav_msgs/OccupancyGrid: `data` row by row from the origin upwards, 0-100 occupancy (or
/// a costmap's translated costs), -1 unknown.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    pub header: Header,
    pub info: MapMetaData,
    pub data: Vec<i8>,
}

/// map_msgs/OccupancyGridUpdate: new values of a rectangle of an OccupancyGrid, its rows
/// from `y` upwards.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGridUpdate {
    pub header: Header,
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
    pub data: Vec<i8>,
}

/// nav_msgs/Path.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    pub header: Header,
    pub poses: Vec<PoseStamped>,
}

/// tf2_msgs/TFMessage: what `/tf` and `/tf_static` carry.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    pub transforms: Vec<TransformStamped>,
}
