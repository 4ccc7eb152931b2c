//! What a planner in nav2's place translates, apart from any transport (the ROS node,
//! `twinstar ros`, is a loop around it, as nav2's planner server is around its plugins):
//! map topics and their updates into nav2's cell values in twinstar's frame and row order
//! ([`map`]), poses into cells and cell paths into `nav_msgs/Path` ([`pose`]), and the
//! robot's pose from `/tf` and `/tf_static` ([`tf`]).

pub mod map;
pub mod pose;
pub mod tf;

pub use map::{MapTopic, TopicMap, read_map, read_update};
pub use pose::{Planar, along, along_cells, cell_of, path_message};
pub use tf::{TfError, TfTree};

/// A message that cannot be planned on, and why, naming the field and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BridgeError {
    #[error("{field} is {value}: {expected}")]
    Field {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error("cell ({x}, {y}) of the {what} is {value}: {expected}")]
    Value {
        what: &'static str,
        x: u32,
        y: u32,
        value: i8,
        expected: &'static str,
    },
}
