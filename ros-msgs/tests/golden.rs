//! Every message type's CDR bytes against rosbags' (a Python serializer written apart from
//! ours): `golden/*.cdr` were written by `golden/write.py`; ros-msgs must write the same
//! bytes for the same samples and read them back. That the script still writes the committed
//! copies is checked beside the other Python peers, in the workspace's `tests/ros_python.rs`.

use byteorder::LittleEndian;
use ros_msgs::jazzy::{
    ComputePathThroughPosesGoal, ComputePathToPoseGoal, ComputePathToPoseResult, NoFeedback,
};
use ros_msgs::*;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::Debug;
use std::path::{Path as FsPath, PathBuf};

/// CDR's encapsulation header of little-endian plain CDR, which every ROS 2 payload starts with.
const CDR_LE: [u8; 4] = [0, 1, 0, 0];

fn golden() -> PathBuf {
    FsPath::new(env!("CARGO_MANIFEST_DIR")).join("golden")
}

fn header(frame: &str) -> Header {
    Header {
        stamp: Time {
            sec: 1_700_000_000,
            nanosec: 123_456_789,
        },
        frame_id: frame.into(),
    }
}

fn pose(x: f64, y: f64, orientation: Quaternion) -> Pose {
    Pose {
        position: Point { x, y, z: 0.0 },
        orientation,
    }
}

fn stamped(x: f64, y: f64, orientation: Quaternion) -> PoseStamped {
    PoseStamped {
        header: header("map"),
        pose: pose(x, y, orientation),
    }
}

const IDENTITY: Quaternion = Quaternion {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};
const TURNED: Quaternion = Quaternion {
    x: 0.0,
    y: 0.0,
    z: 0.6,
    w: 0.8,
};

fn path() -> Path {
    Path {
        header: header("map"),
        poses: vec![stamped(1.25, -2.5, TURNED), stamped(1.3, -2.45, IDENTITY)],
    }
}

fn transform(parent: &str, child: &str, x: f64, y: f64, rotation: Quaternion) -> TransformStamped {
    TransformStamped {
        header: header(parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 { x, y, z: 0.0 },
            rotation,
        },
    }
}

/// Checks that `message` is written as `golden/NAME.cdr` and read back from it.
fn check<M: Serialize + DeserializeOwned + PartialEq + Debug>(name: &str, message: M) {
    let file = golden().join(format!("{name}.cdr"));
    let theirs = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let mut ours = CDR_LE.to_vec();
    ours.extend(cdr_encoding::to_vec::<M, LittleEndian>(&message).expect("serializes"));
    assert_eq!(ours, theirs, "{name}: our bytes, then rosbags'");
    let (read, _) = cdr_encoding::from_bytes::<M, LittleEndian>(&theirs[4..]).expect("reads");
    assert_eq!(read, message, "{name}: rosbags' bytes read back");
}

#[test]
fn every_message_is_written_as_rosbags_writes_it() {
    check("pose_stamped", stamped(1.25, -2.5, TURNED));
    check(
        "occupancy_grid",
        OccupancyGrid {
            header: header("map"),
            info: MapMetaData {
                map_load_time: Time {
                    sec: 12,
                    nanosec: 34,
                },
                resolution: 0.05,
                width: 3,
                height: 2,
                origin: pose(-1.5, 2.0, IDENTITY),
            },
            data: vec![0, 100, -1, 50, 0, 99],
        },
    );
    check(
        "occupancy_grid_update",
        OccupancyGridUpdate {
            header: header("map"),
            x: 1,
            y: 0,
            width: 2,
            height: 1,
            data: vec![100, -1],
        },
    );
    check("path", path());
    check(
        "tf",
        TfMessage {
            transforms: vec![
                transform("map", "odom", 0.5, -0.25, IDENTITY),
                transform("odom", "base_link", 1.0, 2.0, TURNED),
            ],
        },
    );
    check(
        "compute_path_to_pose_goal",
        ComputePathToPoseGoal {
            goal: stamped(1.25, -2.5, TURNED),
            start: stamped(0.0, 0.5, IDENTITY),
            planner_id: "GridBased".into(),
            use_start: true,
        },
    );
    check(
        "compute_path_to_pose_result",
        ComputePathToPoseResult {
            path: path(),
            planning_time: Duration {
                sec: 0,
                nanosec: 1_500_000,
            },
            error_code: 0,
            error_msg: String::new(),
        },
    );
    check(
        "compute_path_to_pose_refusal",
        ComputePathToPoseResult {
            path: Path {
                header: header("map"),
                poses: vec![],
            },
            planning_time: Duration { sec: 2, nanosec: 7 },
            error_code: jazzy::error_code::NO_VALID_PATH,
            error_msg: "no path between the start and the goal".into(),
        },
    );
    check(
        "compute_path_through_poses_goal",
        ComputePathThroughPosesGoal {
            goals: vec![stamped(1.25, -2.5, TURNED), stamped(3.0, 4.0, IDENTITY)],
            start: stamped(0.0, 0.5, IDENTITY),
            planner_id: String::new(),
            use_start: false,
        },
    );
    check("feedback", NoFeedback::default());
}
