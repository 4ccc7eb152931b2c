//! The ROS 2 messages a planner in nav2's place reads and writes, as serde structs whose
//! fields are the `.msg` files' in order, so that any CDR serializer of serde (ros2-client's)
//! writes ROS 2's bytes. Layouts that differ between distributions live in one module each:
//! [`jazzy`] (Jazzy, the long-term release that ships rmw_zenoh). `tests/golden.rs` checks
//! every type's bytes against those of rosbags, a serializer that is not ours.

pub mod builtin;
pub mod geometry;
pub mod jazzy;
pub mod nav;

pub use builtin::{Duration, Header, Time};
pub use geometry::{Point, Pose, PoseStamped, Quaternion, Transform, TransformStamped, Vector3};
pub use nav::{MapMetaData, OccupancyGrid, OccupancyGridUpdate, Path, TfMessage};
