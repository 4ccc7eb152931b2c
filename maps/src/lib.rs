//! Input formats: Moving AI maps and scenarios, ROS map_server maps and plain images with
//! their metric frame, the query lines of `twinstar serve`, and the map embedded in the binary. Each reader names
//! the file and line of what it refuses.

pub mod costmap_image;
pub mod default_map;
pub mod error;
pub mod map_saver;
pub mod movingai;
pub mod queries;
pub mod resample;
pub mod rosmap;
pub mod text;

pub use error::{ImageProblem, LoadError, ParseErrorKind, WriteError};
