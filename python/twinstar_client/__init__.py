"""A Python client of a twinstar server (`twinstar serve --name NAME`), over iceoryx2.

    from twinstar_client import Client

    client = Client("robot")
    answer = client.plan((2, 2), (60, 38))
    print(answer.cost_m, answer.map_version, answer.path[:3])

Calls block until the answer comes or the timeout passes; a server that dies during a
call raises `ServerDied`, and the next call connects again (to a restarted server).
"""

import ctypes
import os
import re
import time
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import iceoryx2 as iox2

from . import wire

__all__ = [
    "Answer",
    "Client",
    "ClientError",
    "NoServer",
    "PatchRefused",
    "Refused",
    "ServerDied",
    "ServerFailed",
    "Smooth",
    "Status",
    "Timeout",
]

# How long a call polls for its answer before it blocks, and how often a waiting call checks
# that the server lives (as the Rust client does).
_SPIN = 50e-6
_LIVENESS_CHECK = 0.02
_NAME = re.compile(r"^[A-Za-z0-9_-]{1,32}$")


class ClientError(Exception):
    """A call that did not give an answer."""


class NoServer(ClientError):
    """No server of that name is up (for this user)."""


class ServerDied(ClientError):
    """The server died while the call waited for it."""


class Timeout(ClientError):
    """The server did not answer within the timeout."""


class Refused(ClientError):
    """The server refused the query; the message says why."""


class ServerFailed(ClientError):
    """The server could not plan (its process group failed)."""


class PatchRefused(ClientError):
    """The server refused a map patch; the message says why."""


@dataclass
class Status:
    map_version: int
    patches_applied: int
    width: int
    height: int
    resolution: float
    origin: Tuple[float, float, float]
    # The radius of the robot the server plans for (0: the map as it is).
    robot_radius: float
    # The weight of traversal costs (0: distance alone; else `cost` is the weighted cost).
    cost_weight: float
    pairs: int
    pid: int


@dataclass
class Smooth:
    """A smooth path in the map frame: metres, radians, 1/m."""

    valid: bool
    key_points: List[Tuple[float, float]]
    # (x, y, heading, curvature) along the path.
    samples: List[Tuple[float, float, float, float]]
    length_m: float
    min_clearance_m: float
    peak_curvature: float
    # With tracking: the robot's largest distance from the path, and its time to the goal
    # (None when it did not get there in the time allowed).
    tracking_max_m: Optional[float]
    time_to_goal_s: Optional[float]


@dataclass
class Answer:
    found: bool
    map_version: int
    # Path length in cells and metres; None without a path.
    cost: Optional[float]
    cost_m: Optional[float]
    # The path's length in metres (``cost_m`` is the weighted cost on a server with costs).
    length_m: Optional[float]
    optimal: bool
    # The path's cells (column, row), start first; empty without a path.
    path: List[Tuple[int, int]]
    engine: str
    answered_by: str
    expansions: int
    server_us: float
    # With smoothing asked for and a path: the smooth path.
    smooth: Optional[Smooth] = None


def _config():
    """The per-user folder and file prefix the Rust side uses (`twinstar-api`)."""
    uid = os.geteuid()
    config = iox2.config.default()
    config.global_cfg.prefix = iox2.FileName.new(f"iox2_twinstar{uid}_")
    config.global_cfg.root_path = iox2.Path.new(f"/tmp/iceoryx2-{uid}/")
    return config


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _service_name(text: str):
    return iox2.ServiceName.new(text)


_CLIENTS = 0


class _Connection:
    """The client's ports on one server's services."""

    def __init__(self, name: str, client: int, deadline: float):
        self.name = name
        self.client = client
        self.node = (
            iox2.NodeBuilder.new()
            .config(_config())
            .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc)
        )
        base = f"twinstar/{name}"
        try:
            status_service = (
                self.node.service_builder(_service_name(f"{base}/status"))
                .publish_subscribe(wire.ServerStatus)
                .open()
            )
        except Exception as error:
            raise NoServer(f"no twinstar server `{name}` is running") from error
        if status_service.dynamic_config.number_of_publishers == 0:
            raise NoServer(f"no twinstar server `{name}` is running")
        self.status_port = status_service.subscriber_builder().create()
        self.server = None
        while self.server is None:
            self._refresh_status()
            if self.server is None:
                if time.monotonic() >= deadline:
                    raise NoServer(f"no twinstar server `{name}` answered")
                time.sleep(0.001)
        if not _alive(self.server.pid):
            raise NoServer(f"no twinstar server `{name}` is running")
        try:
            plan_service = (
                self.node.service_builder(_service_name(f"{base}/plan"))
                .request_response(wire.PlanQuery, iox2.Slice[wire.Point])
                .response_header(wire.PlanAnswer)
                .open()
            )
            wake = self.node.service_builder(_service_name(f"{base}/wake")).event().open()
        except Exception as error:
            raise NoServer(f"no twinstar server `{name}` is running") from error
        self.plan_port = plan_service.client_builder().create()
        self.wake_server = wake.notifier_builder().create()
        woken = (
            self.node.service_builder(
                _service_name(f"{base}/client/{client:016x}/wake")
            )
            .event()
            .max_notifiers(2)
            .max_listeners(1)
            .max_nodes(4)
            .open_or_create()
        )
        self.woken = woken.listener_builder().create()
        self.maps = None

    def _refresh_status(self):
        while True:
            sample = self.status_port.receive()
            if sample is None:
                return
            self.server = sample.payload().contents
            # A copy: the sample's memory goes back to the server.
            self.server = wire.ServerStatus.from_buffer_copy(self.server)

    def check_server(self, deadline: float):
        self._refresh_status()
        if not _alive(self.server.pid):
            raise ServerDied(
                f"the twinstar server `{self.name}` (pid {self.server.pid}) died during the call"
            )
        if time.monotonic() >= deadline:
            raise Timeout(f"the twinstar server `{self.name}` did not answer in time")

    def _wait_for_server(self, deadline: float):
        """Blocks until the server wakes this client (its answer or its ack is out), for at
        most the next liveness check or the deadline."""
        wait = max(0.0, min(deadline - time.monotonic(), _LIVENESS_CHECK))
        self.woken.timed_wait(iox2.Duration.from_secs_f64(wait))

    def plan(self, query, deadline: float) -> Answer:
        pending = self.plan_port.send_copy(query)
        self.wake_server.notify()
        spin_until = time.monotonic() + _SPIN
        while True:
            response = pending.receive()
            if response is not None:
                self.woken.try_wait()
                header = wire.PlanAnswer.from_buffer_copy(response.user_header().contents)
                # The header says how many points the payload has (the binding's slice
                # length counts bytes, not points); never more than the slice holds.
                count = header.points + header.key_points + 2 * header.samples
                if count > response.payload().number_of_elements:
                    raise ClientError("the server's answer holds fewer points than it says")
                points = ctypes.cast(
                    response.payload_ptr, ctypes.POINTER(wire.Point * count)
                ).contents
                return _answer(header, [(p.x, p.y) for p in points])
            now = time.monotonic()
            if now < spin_until:
                continue
            self.check_server(deadline)
            self._wait_for_server(deadline)

    def patch_map(self, patch, cells: bytes, deadline: float):
        if self.maps is None:
            base = f"twinstar/{self.name}"
            acks = (
                self.node.service_builder(_service_name(f"{base}/map_acks"))
                .publish_subscribe(wire.PatchAck)
                .open()
                .subscriber_builder()
                .create()
            )
            patches = (
                self.node.service_builder(_service_name(f"{base}/map"))
                .publish_subscribe(iox2.Slice[ctypes.c_uint8])
                .user_header(wire.MapPatch)
                .open()
                .publisher_builder()
                .initial_max_slice_len(max(1, len(cells)))
                .allocation_strategy(iox2.AllocationStrategy.PowerOfTwo)
                .create()
            )
            self.maps = (patches, acks)
        patches, acks = self.maps
        patch.publisher = self.client
        sample = patches.loan_slice_uninit(len(cells))
        ctypes.memmove(sample.user_header_ptr, ctypes.byref(patch), ctypes.sizeof(patch))
        ctypes.memmove(sample.payload_ptr, cells, len(cells))
        sample.assume_init().send()
        self.wake_server.notify()
        while True:
            while True:
                sample = acks.receive()
                if sample is None:
                    break
                ack = wire.PatchAck.from_buffer_copy(sample.payload().contents)
                if (ack.publisher, ack.version) != (self.client, patch.version):
                    continue
                if ack.applied != 1:
                    raise PatchRefused(
                        f"map patch version {patch.version} refused: "
                        + wire.reason(ack.reason, ack.reason_len)
                    )
                self._refresh_status()
                return _status(self.server)
            self.check_server(deadline)
            self._wait_for_server(deadline)


def _status(s) -> Status:
    return Status(
        map_version=s.map_version,
        patches_applied=s.patches_applied,
        width=s.width,
        height=s.height,
        resolution=s.resolution,
        origin=tuple(s.origin),
        robot_radius=s.robot_radius,
        cost_weight=s.cost_weight,
        pairs=s.pairs,
        pid=s.pid,
    )


def _answer(header, points) -> Answer:
    status = wire.name_of("status", header.status)
    text = wire.reason(header.reason, header.reason_len)
    if status == "refused":
        raise Refused(f"query refused: {text}")
    if status == "failed":
        raise ServerFailed(f"the server failed: {text}")
    found = status == "found"
    cells, rest = points[: header.points], points[header.points :]
    keys, halves = rest[: header.key_points], rest[header.key_points :]
    smooth = None
    if wire.name_of("smoothing", header.smoothing) != "not asked":
        nan = lambda v: None if v != v else v  # noqa: E731
        smooth = Smooth(
            valid=header.smoothing == wire.CODES["smoothing"]["valid"],
            key_points=keys,
            samples=[
                (halves[i][0], halves[i][1], halves[i + 1][0], halves[i + 1][1])
                for i in range(0, len(halves) - 1, 2)
            ],
            length_m=header.smooth_length_m,
            min_clearance_m=header.min_clearance_m,
            peak_curvature=header.peak_curvature,
            tracking_max_m=nan(header.tracking_max_m),
            time_to_goal_s=nan(header.time_to_goal_s),
        )
    return Answer(
        smooth=smooth,
        found=found,
        map_version=header.map_version,
        cost=header.cost if found else None,
        cost_m=header.cost_m if found else None,
        length_m=header.length_m if found else None,
        optimal=header.optimal == 1,
        path=[(int(x), int(y)) for x, y in cells],
        engine=wire.name_of("engine", header.engine),
        answered_by=wire.name_of("answered by", header.answered_by),
        expansions=header.expansions,
        server_us=header.server_us,
    )


class Client:
    """A client of the server `name`. Not connected until the first call."""

    def __init__(self, name: str, timeout: float = 5.0):
        if not _NAME.match(name):
            raise ValueError(f"`{name}` is not a server name (1-32 letters, digits, `-` and `_`)")
        global _CLIENTS
        _CLIENTS += 1
        self.name = name
        self.timeout = timeout
        self.id = (os.getpid() << 32) | (_CLIENTS & 0xFFFFFFFF) | (1 << 31)
        self._connection = None

    def _connected(self, deadline: float) -> _Connection:
        if self._connection is None:
            self._connection = _Connection(self.name, self.id, deadline)
        return self._connection

    def _call(self, work):
        deadline = time.monotonic() + self.timeout
        try:
            return work(self._connected(deadline), deadline)
        except (NoServer, ServerDied, Timeout):
            self._connection = None
            raise

    def status(self) -> Status:
        def work(connection, deadline):
            connection._refresh_status()
            return _status(connection.server)

        return self._call(work)

    def plan(
        self,
        start: Sequence[float],
        goal: Sequence[float],
        metres: bool = False,
        engine: str = "server",
        heuristic: str = "server",
        smooth: str = "none",
        **limits: float,
    ) -> Answer:
        """Plans from `start` to `goal`: cells (column, row), or metres in the map frame.

        `smooth` is "smooth" or "track" for the smooth path (and the robot's simulated run)
        from a server started with `--smooth`; `limits` may set `max_curvature`, `speed`,
        `max_angular_speed`, `max_angular_accel`, `control_period` for this query.
        """
        units = "metres" if metres else "cells"
        known = {"max_curvature", "speed", "max_angular_speed", "max_angular_accel", "control_period"}
        if set(limits) - known:
            raise ValueError(f"unknown robot limits {sorted(set(limits) - known)}")
        query = wire.PlanQuery(
            client=self.id,
            start=(ctypes.c_double * 2)(*start),
            goal=(ctypes.c_double * 2)(*goal),
            units=wire.CODES["units"][units],
            engine=wire.CODES["engine"][engine],
            heuristic=wire.CODES["heuristic"][heuristic],
            smooth=wire.CODES["smooth"][smooth],
            **limits,
        )
        return self._call(lambda connection, deadline: connection.plan(query, deadline))

    def patch_map(self, version: int, x: int, y: int, rows: Sequence[Sequence[int]]) -> Status:
        """Sets the rectangle at cell (x, y) to `rows` (0 free, 1 blocked, row by row) as map
        version `version`; returns once the server has applied it."""
        height, width = len(rows), len(rows[0]) if rows else 0
        if any(len(row) != width for row in rows):
            raise ValueError("every row of a patch has the same length")
        cells = bytes(value for row in rows for value in row)
        patch = wire.MapPatch(version=version, x=x, y=y, width=width, height=height)
        return self._call(
            lambda connection, deadline: connection.patch_map(patch, cells, deadline)
        )
