"""Writes ROS 2 CDR bytes of twinstar's sample messages with rosbags (not twinstar's code).

Usage: python write.py OUTDIR. Each sample goes to OUTDIR/NAME.cdr; ros-msgs' `tests/golden.rs`
builds the same samples in Rust and checks that ros-msgs writes these bytes and reads them
back, and the workspace's `tests/ros_python.rs` that this script still writes the committed
copies. The message definitions that the Jazzy
type store lacks are nav2's and map_msgs' `.msg` and `.action` texts.
"""

import sys
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

EXTRA = {
    "map_msgs/msg/OccupancyGridUpdate": """
std_msgs/Header header
int32 x
int32 y
uint32 width
uint32 height
int8[] data
""",
    "nav2_msgs/action/ComputePathToPose_Goal": """
geometry_msgs/PoseStamped goal
geometry_msgs/PoseStamped start
string planner_id
bool use_start
""",
    "nav2_msgs/action/ComputePathToPose_Result": """
uint16 NONE=0
uint16 UNKNOWN=200
uint16 NO_VALID_PATH=208
nav_msgs/Path path
builtin_interfaces/Duration planning_time
uint16 error_code
string error_msg
""",
    "nav2_msgs/action/ComputePathThroughPoses_Goal": """
geometry_msgs/PoseStamped[] goals
geometry_msgs/PoseStamped start
string planner_id
bool use_start
""",
    "nav2_msgs/action/ComputePathToPose_Feedback": "",
}


def main(out: Path) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    for name, text in EXTRA.items():
        store.register(get_types_from_msg(text, name))
    t = store.types

    def time(sec, nanosec):
        return t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)

    def header(frame):
        return t["std_msgs/msg/Header"](stamp=time(1_700_000_000, 123_456_789), frame_id=frame)

    def quaternion(x, y, z, w):
        return t["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)

    def pose(x, y, q):
        point = t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)
        return t["geometry_msgs/msg/Pose"](position=point, orientation=q)

    def stamped(x, y, q):
        return t["geometry_msgs/msg/PoseStamped"](header=header("map"), pose=pose(x, y, q))

    identity = quaternion(0.0, 0.0, 0.0, 1.0)
    turned = quaternion(0.0, 0.0, 0.6, 0.8)
    def int8(values):
        return np.array(values, dtype=np.int8)

    info = t["nav_msgs/msg/MapMetaData"](
        map_load_time=time(12, 34),
        resolution=0.05,
        width=3,
        height=2,
        origin=pose(-1.5, 2.0, identity),
    )
    path = t["nav_msgs/msg/Path"](
        header=header("map"), poses=[stamped(1.25, -2.5, turned), stamped(1.3, -2.45, identity)]
    )

    def transform(parent, child, x, y, q):
        v = t["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0)
        tr = t["geometry_msgs/msg/Transform"](translation=v, rotation=q)
        return t["geometry_msgs/msg/TransformStamped"](
            header=header(parent), child_frame_id=child, transform=tr
        )

    result = t["nav2_msgs/action/ComputePathToPose_Result"]
    samples = {
        "pose_stamped": (stamped(1.25, -2.5, turned), "geometry_msgs/msg/PoseStamped"),
        "occupancy_grid": (
            t["nav_msgs/msg/OccupancyGrid"](
                header=header("map"), info=info, data=int8([0, 100, -1, 50, 0, 99])
            ),
            "nav_msgs/msg/OccupancyGrid",
        ),
        "occupancy_grid_update": (
            t["map_msgs/msg/OccupancyGridUpdate"](
                header=header("map"), x=1, y=0, width=2, height=1, data=int8([100, -1])
            ),
            "map_msgs/msg/OccupancyGridUpdate",
        ),
        "path": (path, "nav_msgs/msg/Path"),
        "tf": (
            t["tf2_msgs/msg/TFMessage"](
                transforms=[
                    transform("map", "odom", 0.5, -0.25, identity),
                    transform("odom", "base_link", 1.0, 2.0, turned),
                ]
            ),
            "tf2_msgs/msg/TFMessage",
        ),
        "compute_path_to_pose_goal": (
            t["nav2_msgs/action/ComputePathToPose_Goal"](
                goal=stamped(1.25, -2.5, turned),
                start=stamped(0.0, 0.5, identity),
                planner_id="GridBased",
                use_start=True,
            ),
            "nav2_msgs/action/ComputePathToPose_Goal",
        ),
        "compute_path_to_pose_result": (
            result(path=path, planning_time=t["builtin_interfaces/msg/Duration"](sec=0, nanosec=1_500_000),
                   error_code=0, error_msg=""),
            "nav2_msgs/action/ComputePathToPose_Result",
        ),
        "compute_path_to_pose_refusal": (
            result(path=t["nav_msgs/msg/Path"](header=header("map"), poses=[]),
                   planning_time=t["builtin_interfaces/msg/Duration"](sec=2, nanosec=7),
                   error_code=208, error_msg="no path between the start and the goal"),
            "nav2_msgs/action/ComputePathToPose_Result",
        ),
        "compute_path_through_poses_goal": (
            t["nav2_msgs/action/ComputePathThroughPoses_Goal"](
                goals=[stamped(1.25, -2.5, turned), stamped(3.0, 4.0, identity)],
                start=stamped(0.0, 0.5, identity),
                planner_id="",
                use_start=False,
            ),
            "nav2_msgs/action/ComputePathThroughPoses_Goal",
        ),
        "feedback": (
            t["nav2_msgs/action/ComputePathToPose_Feedback"](),
            "nav2_msgs/action/ComputePathToPose_Feedback",
        ),
    }
    out.mkdir(parents=True, exist_ok=True)
    for name, (message, typename) in samples.items():
        data = bytes(store.serialize_cdr(message, typename))
        (out / f"{name}.cdr").write_bytes(data)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
