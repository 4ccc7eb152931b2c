"""The Python client against the Rust side: the payload layouts, and a real server.

`TWINSTAR_BIN` names the twinstar executable (the Rust test that runs these sets it).
"""

import contextlib
import ctypes
import json
import os
import signal
import subprocess
import time

import pytest

from twinstar_client import Client, NoServer, PatchRefused, Refused, ServerDied, wire

BIN = os.environ.get("TWINSTAR_BIN") or os.path.join(
    os.path.dirname(__file__), "..", "..", "target", "release", "twinstar"
)


def twinstar(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True, check=True).stdout


def test_payload_layouts_and_codes_match_the_rust_side():
    layout = json.loads(twinstar("client", "layout"))
    assert set(layout["types"]) == set(wire.PAYLOADS)
    for name, rust in layout["types"].items():
        ours = wire.PAYLOADS[name]
        assert ours.type_name() == rust["type_name"], name
        assert ctypes.sizeof(ours) == rust["size"], name
        assert ctypes.alignment(ours) == rust["align"], name
        fields = [
            (field, getattr(ours, field).offset, getattr(ours, field).size)
            for field, _ in ours._fields_
        ]
        assert fields == [tuple(f) for f in rust["fields"]], name
    assert layout["codes"] == wire.CODES
    assert layout["reason_len"] == wire.REASON_LEN


@contextlib.contextmanager
def serving(name, *args):
    """`twinstar serve --name NAME args` until the block ends (then Ctrl-C's signal), once
    its status says it is up."""
    process = subprocess.Popen(
        [BIN, "serve", "--name", name, *args],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        client = Client(name, timeout=0.5)
        deadline = time.monotonic() + 60
        while True:
            try:
                if client.status().pid == process.pid:
                    break
            except NoServer:
                pass
            assert time.monotonic() < deadline, "the server did not come up"
            time.sleep(0.05)
        yield process
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            assert process.wait(timeout=30) == 0, process.stderr.read()


@pytest.fixture
def server():
    """A server on the embedded map."""
    name = f"py{os.getpid()}"
    with serving(name) as process:
        yield name, process


def reference_cost(start, goal):
    """The in-process planner's answer (checked against Dijkstra by the Rust tests)."""
    plan = json.loads(
        twinstar(
            "plan", "--mode", "inproc", "--json",
            "--start", f"{start[0]},{start[1]}", "--goal", f"{goal[0]},{goal[1]}",
        )
    )
    return plan["cost"]


def test_plans_through_a_running_server(server):
    name, _ = server
    client = Client(name, timeout=30)
    status = client.status()
    assert (status.width, status.height, status.map_version) == (64, 48, 0)
    answer = client.plan((2, 2), (60, 38))
    assert answer.found and answer.optimal and answer.map_version == 0
    assert answer.cost == pytest.approx(reference_cost((2, 2), (60, 38)), abs=1e-9)
    assert answer.cost_m == pytest.approx(answer.cost * status.resolution)
    # Without traversal costs the cost is the length.
    assert answer.length_m == pytest.approx(answer.cost_m)
    assert answer.path[0] == (2, 2) and answer.path[-1] == (60, 38)
    for (x0, y0), (x1, y1) in zip(answer.path, answer.path[1:]):
        assert max(abs(x1 - x0), abs(y1 - y0)) == 1
    # In metres (cell centres), and with A*.
    def centre(cell):
        x, y = cell
        return ((x + 0.5) * 0.05, (48 - y - 0.5) * 0.05)

    assert client.plan(centre((2, 2)), centre((60, 38)), metres=True).path == answer.path
    astar = client.plan((2, 2), (60, 38), engine="astar")
    assert astar.engine == "astar" and astar.cost == pytest.approx(answer.cost, abs=1e-9)
    with pytest.raises(Refused, match=r"start \(0, 0\) is a blocked cell"):
        client.plan((0, 0), (60, 38))
    # A wall across the map, then the same query finds no path on version 1.
    status = client.patch_map(1, 30, 0, [[1, 1]] * 48)
    assert status.map_version == 1
    walled = client.plan((2, 2), (60, 38))
    assert not walled.found and walled.map_version == 1 and walled.path == []
    with pytest.raises(PatchRefused, match="not the map's next version, 2"):
        client.patch_map(1, 30, 0, [[0, 0]] * 48)
    client.patch_map(2, 30, 0, [[0, 0]] * 48)
    assert client.plan((2, 2), (60, 38)).map_version == 2


def test_smooth_paths_from_a_server_for_a_robot():
    name = f"pysmooth{os.getpid()}"
    with serving(name, "--smooth"):
        client = Client(name, timeout=30)
        answer = client.plan((2, 2), (60, 38), smooth="track", speed=0.05)
        smooth = answer.smooth
        assert smooth is not None and smooth.valid
        x, y, heading, curvature = smooth.samples[0]
        assert (x, y) == pytest.approx((2.5 * 0.05, (48 - 2.5) * 0.05))
        assert smooth.time_to_goal_s == pytest.approx(smooth.length_m / 0.05, rel=0.2)


def test_a_dead_server_is_reported(server):
    name, process = server
    client = Client(name, timeout=5)
    client.plan((2, 2), (60, 38))
    process.kill()
    process.wait()
    with pytest.raises((ServerDied, NoServer)):
        client.plan((2, 2), (60, 38))


def test_no_server_is_reported_at_once():
    started = time.monotonic()
    with pytest.raises(NoServer):
        Client("nobody-serves-this-py").plan((0, 0), (1, 1))
    assert time.monotonic() - started < 2
    with pytest.raises(ValueError):
        Client("no spaces")


def test_the_readme_example_runs(server, capsys):
    """The README's Python example as it is written, against this server (its name in
    place of "robot")."""
    name, _ = server
    readme = open(os.path.join(os.path.dirname(__file__), "..", "..", "README.md")).read()
    example = readme.split("```python\n", 1)[1].split("```", 1)[0]
    assert 'Client("robot"' in example
    exec(example.replace('Client("robot"', f'Client("{name}"'), {})
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].split()[1] == "0", printed  # planned on the map version 0
    assert printed[1] == "query refused: start (0, 0) is a blocked cell", printed
    assert Client(name).status().map_version == 1  # the example's wall went in
