"""A Python client of a twinstar server (`twinstar serve --name NAME`).

    from twinstar_client import Client

    client = Client("robot")
    answer = client.plan((2, 2), (60, 38))
    print(answer.cost_m, answer.map_version, answer.path[:3])

The calls are the Rust client's (the crate `twinstar-client`, bound with PyO3 as
`twinstar_client._native`): one implementation of the service's wire, with its checks and
its speed. Calls block until the answer comes or the timeout passes, without holding the
GIL; a server that dies during a call raises `ServerDied`, one that is up but does not
answer in time `Timeout`, and the next call connects again (to a restarted server). A
`Client` may be shared between threads: each thread gets its own connection. A value that
cannot be sent exactly (a cell out of range, a float where a whole number goes, NaN) is
refused with `ValueError` or `TypeError`, never wrapped or rounded.
"""

import threading
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from . import _native
from ._native import (
    Answer,
    ClientError,
    NoServer,
    OutOfTime,
    PatchRefused,
    Refused,
    ServerDied,
    ServerFailed,
    ServerFull,
    Smooth,
    Timeout,
)

__all__ = [
    "Answer",
    "Client",
    "ClientError",
    "NoServer",
    "OutOfTime",
    "PatchRefused",
    "Refused",
    "ServerDied",
    "ServerFailed",
    "ServerFull",
    "Smooth",
    "Status",
    "Timeout",
    "nav2_rect",
]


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
    # The most time the server spends on one query, seconds (0: no limit).
    max_planning_time: float
    pairs: int
    pid: int


class Client:
    """A client of the server `name`, each call waiting at most `timeout` seconds. Not
    connected until the first call; each thread that calls it has its own connection."""

    def __init__(self, name: str, timeout: float = 5.0):
        self.name = name
        self.timeout = timeout
        self._local = threading.local()
        # Made now, so that a bad name or timeout is refused here.
        self._local.native = _native.Client(name, timeout)

    def _native(self):
        native = getattr(self._local, "native", None)
        if native is None:
            native = self._local.native = _native.Client(self.name, self.timeout)
        return native

    def status(self) -> Status:
        return Status(**self._native().status())

    def plan(
        self,
        start: Sequence[float],
        goal: Sequence[float],
        metres: bool = False,
        engine: str = "server",
        heuristic: str = "server",
        smooth: str = "none",
        max_planning_time: Optional[float] = None,
        **limits: float,
    ) -> Answer:
        """Plans from `start` to `goal`: cells (column, row), or metres in the map frame.

        `smooth` is "smooth" or "track" for the smooth path (and the robot's simulated run)
        from a server started with `--smooth`; `limits` may set `max_curvature`, `speed`,
        `max_angular_speed`, `max_angular_accel`, `control_period` for this query.
        `max_planning_time` (seconds, at most the server's) bounds the server's work on it;
        past it the call raises `OutOfTime`.
        """
        if not isinstance(metres, bool):
            raise TypeError(f"metres must be True or False, not {metres!r}")
        return self._native().plan(
            start, goal, metres, engine, heuristic, smooth, limits, max_planning_time
        )

    def patch_map(self, version: int, x: int, y: int, rows: Sequence[Sequence[int]]) -> Status:
        """Sets the rectangle at cell (x, y) to `rows` (0 free, 1 blocked, row by row) as map
        version `version`, the map's next (its `map_version` plus one); returns once the
        server has applied it."""
        return Status(**self._native().patch(version, x, y, rows, "cells"))

    def patch_costs(self, version: int, x: int, y: int, rows: Sequence[Sequence[int]]) -> Status:
        """Sets the rectangle at cell (x, y) to `rows` of nav2 costmap values (0 to 252 a cost,
        253 inscribed and 254 lethal closed to the robot's centre, 255 unknown as the server's
        `--unknown` says; rows from the top, as `nav2_rect` gives them) as map version
        `version`, on a server started on a costmap (`serve --costmap`); returns once the
        server has applied it."""
        return Status(**self._native().patch(version, x, y, rows, "costs"))


def nav2_rect(
    map_height: int, x: int, y: int, width: int, height: int, data: Sequence[int]
) -> Tuple[int, int, list]:
    """A rectangle of a nav2 costmap update (`map_msgs/OccupancyGridUpdate`'s x, y, width,
    height and data: cells from the map's bottom left, rows from the bottom up, on a map of
    `map_height` rows) as the (x, y, rows) that `patch_costs` takes: y from the top, rows top
    down."""
    return _native.nav2_rect(map_height, (x, y, width, height), data)
