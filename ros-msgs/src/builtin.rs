//! `builtin_interfaces` and `std_msgs/Header`.

use serde::{Deserialize, Serialize};

/// builtin_interfaces/Time: seconds and nanoseconds since the epoch (or since the clock began).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

/// builtin_interfaces/Duration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    pub sec: i32,
    pub nanosec: u32,
}

impl Duration {
    /// The duration of `time`, rounded down to a nanosecond (saturating at `i32::MAX` s).
    pub fn from_std(time: std::time::Duration) -> Self {
        Self {
            sec: i32::try_from(time.as_secs()).unwrap_or(i32::MAX),
            nanosec: time.subsec_nanos(),
        }
    }
}

/// std_msgs/Header: when and in which frame.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}
