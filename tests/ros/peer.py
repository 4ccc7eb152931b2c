"""An rmw_zenoh peer of `twinstar ros` written apart from twinstar: zenoh's Python API and
rosbags' CDR. It publishes a map on /map as map_server does, asks compute_path_to_pose through
the action's services, reads /plan, and checks that the path is optimal by a Dijkstra of its
own and that /plan carries it. Usage: python peer.py PORT (the node connects to
tcp/127.0.0.1:PORT). Exits non-zero with the reason when a check fails.

Type hashes: ros2-client names nav2's and nav_msgs' types by a placeholder hash, so this peer
addresses them with a wildcard in the hash slot where a C++ rmw_zenoh node would name the
REP-2016 hash (ARCHITECTURE.md, "The ROS 2 node").
"""

import heapq
import json
import math
import os
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import zenoh
import zenoh.ext as ze
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "ros-msgs" / "golden"))
from write import EXTRA  # noqa: E402  the nav2 and map_msgs definitions, shared

ACTION = "nav2_msgs/action/ComputePathToPose"
SERVICES = {
    f"{ACTION}_SendGoal_Request": f"unique_identifier_msgs/msg/UUID goal_id\n{ACTION}_Goal goal\n",
    f"{ACTION}_SendGoal_Response": "bool accepted\nbuiltin_interfaces/Time stamp\n",
    f"{ACTION}_GetResult_Request": "unique_identifier_msgs/msg/UUID goal_id\n",
    f"{ACTION}_GetResult_Response": f"int8 status\n{ACTION}_Result result\n",
}
WIDTH, HEIGHT, RESOLUTION, ORIGIN = 30, 20, 0.05, (0.5, -0.25)
SUCCEEDED = 4


def blocked(x, y):
    """The test map, in rows from the top: a wall with a gap at the bottom."""
    return x == 15 and y < 17


def dijkstra(start, goal):
    """8-connected, no corner cutting, diagonals sqrt 2."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return d
        if d > dist[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nx, ny = x + dx, y + dy
                if (dx, dy) == (0, 0) or not (0 <= nx < WIDTH and 0 <= ny < HEIGHT):
                    continue
                if blocked(nx, ny) or (dx and dy and (blocked(nx, y) or blocked(x, ny))):
                    continue
                nd = d + (math.sqrt(2) if dx and dy else 1.0)
                if nd < dist.get((nx, ny), math.inf) - 1e-12:
                    dist[(nx, ny)] = nd
                    heapq.heappush(heap, (nd, (nx, ny)))
    return math.inf


class Peer:
    def __init__(self, port):
        config = zenoh.Config()
        config.insert_json5("mode", '"peer"')
        config.insert_json5("scouting/multicast/enabled", "false")
        # The Python package's shared memory leaves a segment in /dev/shm behind; TCP is
        # what two hosts would use anyway.
        config.insert_json5("transport/shared_memory/enabled", "false")
        config.insert_json5("listen/endpoints", f'["tcp/127.0.0.1:{port}"]')
        self.session = zenoh.open(config)
        self.store = get_typestore(Stores.ROS2_JAZZY)
        for name, text in {**EXTRA, **SERVICES}.items():
            self.store.register(get_types_from_msg(text, name))
        self.gid = uuid.uuid4().bytes
        self.sequence = 0
        self.plans = []
        self.session.declare_subscriber("0/plan/nav_msgs::msg::dds_::Path_/*", self.on_plan)

    def on_plan(self, sample):
        path = self.store.deserialize_cdr(sample.payload.to_bytes(), "nav_msgs/msg/Path")
        self.plans.append(path)

    def attachment(self):
        self.sequence += 1
        stamp = time.time_ns()
        return ze.z_serialize((ze.Int64(self.sequence), ze.Int64(stamp), self.gid))

    def types(self, name):
        return self.store.types[name]

    def publish_map(self):
        t = self.types
        data = np.array(
            [100 if blocked(x, HEIGHT - 1 - ros_y) else 0 for ros_y in range(HEIGHT) for x in range(WIDTH)],
            dtype=np.int8,
        )
        origin = t("geometry_msgs/msg/Pose")(
            position=t("geometry_msgs/msg/Point")(x=ORIGIN[0], y=ORIGIN[1], z=0.0),
            orientation=t("geometry_msgs/msg/Quaternion")(x=0.0, y=0.0, z=0.0, w=1.0),
        )
        grid = t("nav_msgs/msg/OccupancyGrid")(
            header=self.header(),
            info=t("nav_msgs/msg/MapMetaData")(
                map_load_time=t("builtin_interfaces/msg/Time")(sec=0, nanosec=0),
                resolution=RESOLUTION, width=WIDTH, height=HEIGHT, origin=origin,
            ),
            data=data,
        )
        payload = bytes(self.store.serialize_cdr(grid, "nav_msgs/msg/OccupancyGrid"))
        key = "0/map/nav_msgs::msg::dds_::OccupancyGrid_/" + self.store.hash_rihs01("nav_msgs/msg/OccupancyGrid")
        self.session.put(key, payload, attachment=self.attachment())

    def header(self):
        t = self.types
        return t("std_msgs/msg/Header")(stamp=t("builtin_interfaces/msg/Time")(sec=1, nanosec=2), frame_id="map")

    def pose(self, cell, yaw):
        t = self.types
        x = ORIGIN[0] + (cell[0] + 0.5) * RESOLUTION
        y = ORIGIN[1] + (HEIGHT - 1 - cell[1] + 0.5) * RESOLUTION
        return t("geometry_msgs/msg/PoseStamped")(
            header=self.header(),
            pose=t("geometry_msgs/msg/Pose")(
                position=t("geometry_msgs/msg/Point")(x=x, y=y, z=0.0),
                orientation=t("geometry_msgs/msg/Quaternion")(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
            ),
        )

    def call(self, service, request, timeout):
        """One request of the action's `service` (send_goal, get_result); its response or None."""
        name = f"{ACTION}_{''.join(p.capitalize() for p in service.split('_'))}"
        payload = bytes(self.store.serialize_cdr(request, f"{name}_Request"))
        dds = name.replace("/action/", "::action::dds_::").replace("/", "::") + "_"
        key = f"0/compute_path_to_pose/_action/{service}/{dds}/*"
        for reply in self.session.get(key, payload=payload, attachment=self.attachment(), timeout=timeout):
            if reply.ok is not None:
                return self.store.deserialize_cdr(reply.ok.payload.to_bytes(), f"{name}_Response")
        return None

    def plan(self, start, goal, yaw, timeout=5.0):
        t = self.types
        goal_id = t("unique_identifier_msgs/msg/UUID")(uuid=np.frombuffer(uuid.uuid4().bytes, dtype=np.uint8))
        request = t(f"{ACTION}_SendGoal_Request")(
            goal_id=goal_id,
            goal=t(f"{ACTION}_Goal")(goal=self.pose(goal, yaw), start=self.pose(start, 0.0), planner_id="", use_start=True),
        )
        sent = self.call("send_goal", request, timeout)
        if sent is None or not sent.accepted:
            return None
        return self.call("get_result", t(f"{ACTION}_GetResult_Request")(goal_id=goal_id), timeout)


def cell_of(pose):
    x = math.floor((pose.position.x - ORIGIN[0]) / RESOLUTION)
    ros_y = math.floor((pose.position.y - ORIGIN[1]) / RESOLUTION)
    return (x, HEIGHT - 1 - ros_y)


def finish(report, code):
    """Prints the report and exits at once: zenoh's session would hold the interpreter's exit."""
    print(json.dumps(report), flush=True)
    os._exit(code)


def check(condition, why):
    if not condition:
        finish({"failed": why}, 1)


def main():
    peer = Peer(int(sys.argv[1]))
    start, goal, yaw = (2, 3), (27, 2), 1.25
    deadline = time.monotonic() + 30
    while True:
        peer.publish_map()
        time.sleep(0.1)
        answer = peer.plan(start, goal, yaw, timeout=1.0)
        if answer is not None and answer.result.error_code == 0:
            break
        check(time.monotonic() < deadline, "the node never planned on the map")
    check(answer.status == SUCCEEDED, f"status {answer.status}")
    poses = [p.pose for p in answer.result.path.poses]
    cells = [cell_of(p) for p in poses]
    check(cells[0] == start and cells[-1] == goal, f"ends {cells[0]}, {cells[-1]}")
    cost = 0.0
    for (ax, ay), (bx, by) in zip(cells, cells[1:]):
        dx, dy = bx - ax, by - ay
        check(max(abs(dx), abs(dy)) == 1 and not blocked(bx, by), f"move {ax, ay} -> {bx, by}")
        cost += math.sqrt(2) if dx and dy else 1.0
    best = dijkstra(start, goal)
    check(abs(cost - best) < 1e-9, f"cost {cost} against {best}")
    last = poses[-1].orientation
    check(abs(2 * math.atan2(last.z, last.w) - yaw) < 1e-9, "the goal's orientation at the end")
    check(answer.result.path.header.frame_id == "map", "the map frame")
    time.sleep(0.5)
    check(peer.plans, "nothing on /plan")
    sent = [cell_of(p.pose) for p in peer.plans[-1].poses]
    check(sent == cells, "/plan carries the result's path")
    finish({"cost": cost, "optimum": best, "poses": len(cells), "plans": len(peer.plans)}, 0)


if __name__ == "__main__":
    main()
