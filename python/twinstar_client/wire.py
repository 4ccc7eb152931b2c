"""The service's payloads as ctypes structures, and its codes.

The layout is defined once, on the Rust side (the crate `twinstar-api`);
`twinstar client layout` prints it, and the tests compare these structures with it
field by field, so a change on either side that the other lacks fails the tests.
"""

import ctypes

REASON_LEN = 256


class _Payload(ctypes.Structure):
    """A payload with the iceoryx2 type name the Rust side gives it."""

    _type_name = ""

    @classmethod
    def type_name(cls) -> str:
        return cls._type_name


class PlanQuery(_Payload):
    _type_name = "twinstar::api::PlanQuery"
    _fields_ = [
        ("client", ctypes.c_uint64),
        ("start", ctypes.c_double * 2),
        ("goal", ctypes.c_double * 2),
        ("max_curvature", ctypes.c_double),
        ("speed", ctypes.c_double),
        ("max_angular_speed", ctypes.c_double),
        ("max_angular_accel", ctypes.c_double),
        ("control_period", ctypes.c_double),
        ("units", ctypes.c_uint32),
        ("engine", ctypes.c_uint32),
        ("heuristic", ctypes.c_uint32),
        ("smooth", ctypes.c_uint32),
    ]


class Point(_Payload):
    _type_name = "twinstar::api::Point"
    _fields_ = [("x", ctypes.c_double), ("y", ctypes.c_double)]


class PlanAnswer(_Payload):
    _type_name = "twinstar::api::PlanAnswer"
    _fields_ = [
        ("map_version", ctypes.c_uint64),
        ("cost", ctypes.c_double),
        ("cost_m", ctypes.c_double),
        ("length_m", ctypes.c_double),
        ("expansions", ctypes.c_uint64),
        ("server_us", ctypes.c_double),
        ("smooth_length_m", ctypes.c_double),
        ("min_clearance_m", ctypes.c_double),
        ("peak_curvature", ctypes.c_double),
        ("tracking_max_m", ctypes.c_double),
        ("time_to_goal_s", ctypes.c_double),
        ("status", ctypes.c_uint32),
        ("answered_by", ctypes.c_uint32),
        ("engine", ctypes.c_uint32),
        ("optimal", ctypes.c_uint32),
        ("points", ctypes.c_uint32),
        ("key_points", ctypes.c_uint32),
        ("samples", ctypes.c_uint32),
        ("smoothing", ctypes.c_uint32),
        ("reason_len", ctypes.c_uint32),
        ("reason", ctypes.c_uint8 * REASON_LEN),
    ]


class MapPatch(_Payload):
    _type_name = "twinstar::api::MapPatch"
    _fields_ = [
        ("version", ctypes.c_uint64),
        ("publisher", ctypes.c_uint64),
        ("x", ctypes.c_uint32),
        ("y", ctypes.c_uint32),
        ("width", ctypes.c_uint32),
        ("height", ctypes.c_uint32),
    ]


class PatchAck(_Payload):
    _type_name = "twinstar::api::PatchAck"
    _fields_ = [
        ("publisher", ctypes.c_uint64),
        ("version", ctypes.c_uint64),
        ("applied", ctypes.c_uint32),
        ("reason_len", ctypes.c_uint32),
        ("reason", ctypes.c_uint8 * REASON_LEN),
    ]


class ServerStatus(_Payload):
    _type_name = "twinstar::api::ServerStatus"
    _fields_ = [
        ("map_version", ctypes.c_uint64),
        ("patches_applied", ctypes.c_uint64),
        ("resolution", ctypes.c_double),
        ("origin", ctypes.c_double * 3),
        ("robot_radius", ctypes.c_double),
        ("cost_weight", ctypes.c_double),
        ("pid", ctypes.c_uint32),
        ("width", ctypes.c_uint32),
        ("height", ctypes.c_uint32),
        ("pairs", ctypes.c_uint32),
    ]


PAYLOADS = {
    cls.__name__: cls
    for cls in (PlanQuery, Point, PlanAnswer, MapPatch, PatchAck, ServerStatus)
}

# Codes, by kind as `twinstar client layout` names them.
CODES = {
    "units": {"cells": 0, "metres": 1},
    "engine": {"server": 0, "astar": 1, "jps": 2, "jps+": 3},
    "heuristic": {
        "server": 0,
        "octile": 1,
        "euclidean": 2,
        "chebyshev": 3,
        "manhattan": 4,
        "zero": 5,
    },
    "status": {"found": 1, "no path": 2, "refused": 3, "failed": 4},
    "answered by": {"nobody": 0, "in process": 1, "coordinator": 2, "pair": 3},
    "cell": {"free": 0, "blocked": 1},
    "smooth": {"none": 0, "smooth": 1, "track": 2},
    "smoothing": {"not asked": 0, "valid": 1, "invalid": 2},
}


def name_of(kind: str, code: int) -> str:
    """The name of `code` among the codes of `kind`."""
    for name, value in CODES[kind].items():
        if value == code:
            return name
    raise ValueError(f"unknown {kind} code {code}")


def reason(buffer, length: int) -> str:
    """The UTF-8 text in the first `length` bytes of `buffer`."""
    return bytes(buffer[: min(length, REASON_LEN)]).decode("utf-8", "replace")
