//! nav2's planner actions as Jazzy defines them (nav2_msgs 1.3): goals with `use_start`,
//! results with an error code and message. Humble's results have neither; Kilted's
//! `compute_path_through_poses` takes `nav_msgs/Goals`.

use crate::builtin::Duration;
use crate::geometry::PoseStamped;
use crate::nav::Path;
use serde::{Deserialize, Serialize};

/// nav2_msgs/action/ComputePathToPose's goal.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ComputePathToPoseGoal {
    pub goal: PoseStamped,
    pub start: PoseStamped,
    pub planner_id: String,
    /// Plan from `start`; otherwise from the robot's pose (TF).
    pub use_start: bool,
}

/// nav2_msgs/action/ComputePathToPose's result.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ComputePathToPoseResult {
    pub path: Path,
    pub planning_time: Duration,
    pub error_code: u16,
    pub error_msg: String,
}

/// nav2_msgs/action/ComputePathThroughPoses's goal.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ComputePathThroughPosesGoal {
    pub goals: Vec<PoseStamped>,
    pub start: PoseStamped,
    pub planner_id: String,
    pub use_start: bool,
}

/// nav2_msgs/action/ComputePathThroughPoses's result.
pub type ComputePathThroughPosesResult = ComputePathToPoseResult;

/// The feedback of both actions: none. An empty ROS 2 message is one byte on the wire (IDL
/// structs need a member), which is this one.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NoFeedback {
    structure_needs_at_least_one_member: u8,
}

/// The error codes of `compute_path_to_pose`'s result; `compute_path_through_poses` uses the
/// same less 200 plus 300 ([`through_poses_code`]).
pub mod error_code {
    pub const NONE: u16 = 0;
    pub const UNKNOWN: u16 = 200;
    pub const INVALID_PLANNER: u16 = 201;
    pub const TF_ERROR: u16 = 202;
    pub const START_OUTSIDE_MAP: u16 = 203;
    pub const GOAL_OUTSIDE_MAP: u16 = 204;
    pub const START_OCCUPIED: u16 = 205;
    pub const GOAL_OCCUPIED: u16 = 206;
    pub const TIMEOUT: u16 = 207;
    pub const NO_VALID_PATH: u16 = 208;
    /// `compute_path_through_poses` only, given no goal.
    pub const NO_VIAPOINTS_GIVEN: u16 = 309;
}

/// `compute_path_to_pose`'s `code` as `compute_path_through_poses` numbers it.
pub fn through_poses_code(code: u16) -> u16 {
    match code {
        error_code::NONE | error_code::NO_VIAPOINTS_GIVEN => code,
        code => code + 100,
    }
}
