"""The Python client (the Rust client bound with PyO3) against a real server: answers,
refusals of values it cannot send, threads, and servers that die or stop.

`TWINSTAR_BIN` names the twinstar executable (the Rust test that runs these sets it).
"""

import contextlib
import json
import os
import signal
import subprocess
import time

import pytest

import threading

from twinstar_client import (
    Client,
    nav2_rect,
    NoServer,
    OutOfTime,
    PatchRefused,
    Refused,
    ServerDied,
    Timeout,
)

BIN = os.environ.get("TWINSTAR_BIN") or os.path.join(
    os.path.dirname(__file__), "..", "..", "target", "release", "twinstar"
)


def twinstar(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True, check=True).stdout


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
            # An interrupted server says so (130), as every interrupted command does.
            assert process.wait(timeout=30) == 130, process.stderr.read()


@pytest.fixture(scope="module")
def shared_server():
    """A server on the embedded map for tests that change nothing on it."""
    name = f"pyshared{os.getpid()}"
    with serving(name) as process:
        yield name, process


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
    with pytest.raises(Refused, match=r"start \(0, 0\) is in an obstacle"):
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
    assert printed[1] == "query refused: start (0, 0) is in an obstacle", printed
    assert Client(name).status().map_version == 1  # the example's wall went in


def test_answers_carry_metres(shared_server):
    name, _ = shared_server
    client = Client(name, timeout=30)
    status = client.status()
    answer = client.plan((2, 2), (60, 38))
    assert len(answer.path_m) == len(answer.path)
    r = status.resolution
    for (x, y), (mx, my) in zip(answer.path, answer.path_m):
        assert (mx, my) == pytest.approx(((x + 0.5) * r, (status.height - y - 0.5) * r))
    assert answer.length_m == pytest.approx(answer.cost_m)


@pytest.mark.parametrize(
    "call, error, says",
    [
        (lambda c: c.plan((5,), (60, 38)), ValueError, "start must be two numbers"),
        (lambda c: c.plan((2, 2, 0), (60, 38)), ValueError, "start must be two numbers"),
        (lambda c: c.plan((2**32 + 1, 2), (60, 38)), ValueError, "out of range (0 to 4294967295)"),
        (lambda c: c.plan((-1, 2), (60, 38)), ValueError, "start's column = -1 is out of range"),
        (lambda c: c.plan((2.5, 2), (60, 38)), TypeError, "must be a whole number, not 2.5"),
        (lambda c: c.plan((True, 2), (60, 38)), TypeError, "not True"),
        (lambda c: c.plan("ab", (60, 38)), ValueError, "start must be two numbers"),
        (lambda c: c.plan((0.1, float("nan")), (1, 1), metres=True), ValueError, "not a finite number"),
        (lambda c: c.plan((2**60 + 1, 0), (1, 1), metres=True), ValueError, "has no exact float"),
        (lambda c: c.plan((2, 2), (60, 38), engine="dijkstra"), ValueError, "engine = \"dijkstra\": one of"),
        (lambda c: c.plan((2, 2), (60, 38), heuristic="fast"), ValueError, "heuristic = \"fast\""),
        (lambda c: c.plan((2, 2), (60, 38), smooth="yes"), ValueError, "smooth = \"yes\""),
        (lambda c: c.plan((2, 2), (60, 38), speed=float("inf")), ValueError, "speed = inf"),
        (lambda c: c.plan((2, 2), (60, 38), speed=-1), ValueError, "negative"),
        (lambda c: c.plan((2, 2), (60, 38), sped=1), ValueError, "no robot limit \"sped\""),
        (lambda c: c.plan((2, 2), (60, 38), max_planning_time=0), ValueError, "max_planning_time = 0 s"),
        (lambda c: c.plan((2, 2), (60, 38), max_planning_time=-1), ValueError, "out of range"),
        (lambda c: c.plan((2, 2), (60, 38), max_planning_time=float("nan")), ValueError, "finite"),
        (lambda c: c.plan((2, 2), (60, 38), max_planning_time=True), TypeError, "not True"),
        (lambda c: c.patch_map(-1, 30, 0, [[1]]), ValueError, "version = -1 is out of range"),
        (lambda c: c.patch_map(2**64, 30, 0, [[1]]), ValueError, "version = 18446744073709551616"),
        (lambda c: c.patch_map(1, 2**32 + 1, 0, [[1]]), ValueError, "x = 4294967297 is out of range"),
        (lambda c: c.patch_map(1, 30, 0, [[1, 2]]), ValueError, "cell (1, 0) of the patch is 2"),
        (lambda c: c.patch_map(1, 30, 0, [[1, 1], [1]]), ValueError, "every row has the same length"),
        (lambda c: c.patch_map(1, 30, 0, []), ValueError, "at least one cell"),
        (lambda c: c.patch_costs(1, 30, 0, [[256]]), ValueError, "cell (0, 0) of the patch = 256"),
        (lambda c: c.patch_costs(1, 30, 0, [[0.5]]), TypeError, "cell (0, 0) of the patch"),
    ],
)
def test_values_that_cannot_be_sent_exactly_are_refused(shared_server, call, error, says):
    name, _ = shared_server
    client = Client(name, timeout=30)
    with pytest.raises(error) as raised:
        call(client)
    assert says in str(raised.value)
    # No patch went through: the map is as it was.
    assert client.status().map_version == 0


def test_a_query_keeps_to_its_time_limit(shared_server):
    name, _ = shared_server
    client = Client(name, timeout=30)
    assert client.status().max_planning_time == 5.0  # serve's default
    # A* closes some 500 cells on this query: more than go between two looks at the clock.
    with pytest.raises(OutOfTime, match="time limit of 1ns"):
        client.plan((2, 2), (60, 38), engine="astar", max_planning_time=1e-9)
    with pytest.raises(Refused, match="more than the server's 5 s"):
        client.plan((2, 2), (60, 38), max_planning_time=60)
    within = client.plan((2, 2), (60, 38), engine="astar", max_planning_time=5)
    # The coordinator or a pair may answer either: a pair's cost sums two halves.
    assert abs(within.cost - client.plan((2, 2), (60, 38), engine="astar").cost) < 1e-9


def test_bad_timeouts_are_refused():
    for timeout in [float("nan"), 0, -1, float("inf"), 1e300]:
        with pytest.raises(ValueError):
            Client("robot", timeout=timeout)


def test_one_client_is_shared_by_threads(shared_server):
    name, _ = shared_server
    client = Client(name, timeout=30)
    expected = client.plan((2, 2), (60, 38)).cost
    costs, errors = [], []

    def plan():
        try:
            for _ in range(50):
                costs.append(client.plan((2, 2), (60, 38)).cost)
        except Exception as error:  # noqa: BLE001 - the test reports any
            errors.append(error)

    threads = [threading.Thread(target=plan) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert not errors, errors
    assert costs == [expected] * 200


def test_a_dead_servers_status_is_not_reported(server):
    name, process = server
    client = Client(name, timeout=5)
    assert client.status().pid == process.pid
    process.kill()
    process.wait()
    with pytest.raises((ServerDied, NoServer)):
        client.status()


def test_a_stopped_server_is_busy_not_gone(server):
    name, process = server
    process.send_signal(signal.SIGSTOP)
    try:
        with pytest.raises(Timeout, match=f"pid {process.pid}"):
            Client(name, timeout=0.05).status()
    finally:
        process.send_signal(signal.SIGCONT)
    assert Client(name, timeout=30).status().pid == process.pid


def test_the_package_leaves_no_files_of_its_own(shared_server):
    """The Rust client's files only: under the user's private folder and prefix."""
    name, _ = shared_server
    before = set(os.listdir("/dev/shm"))
    client = Client(name, timeout=30)
    client.plan((2, 2), (60, 38))
    uid = os.geteuid()
    made = set(os.listdir("/dev/shm")) - before
    assert made, "the client's ports made no shared memory: the test would check nothing"
    for new in made:
        assert new.startswith(f"iox2_twinstar{uid}_"), new
        assert os.stat(os.path.join("/dev/shm", new)).st_mode & 0o077 == 0, new


def test_a_costmap_server_takes_nav2_costmap_values(tmp_path):
    """A server on a saved costmap (a 40 x 20 floor free of cost) takes a nav2 update of
    costmap values, given as nav2 gives it (rows from the bottom up): a dear band across the
    map with a lethal top; a server on an occupancy map refuses such values."""
    width, height = 40, 20
    with open(tmp_path / "costmap.pgm", "wb") as image:
        image.write(b"P5 %d %d 255\n" % (width, height) + bytes([255]) * (width * height))
    (tmp_path / "costmap.yaml").write_text(
        "image: costmap.pgm\nmode: scale\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"
    )
    name = f"pycostmap{os.getpid()}"
    with serving(name, "--costmap", str(tmp_path / "costmap.yaml")):
        client = Client(name, timeout=30)
        status = client.status()
        assert status.cost_weight == 2.0
        flat = client.plan((2, 10), (37, 10))
        # nav2's rows from the bottom: its rows 16 to 19 are the map's top four, lethal.
        data = [254 if row >= 16 else 200 for row in range(height) for _ in range(4)]
        x, y, rows = nav2_rect(height, 18, 0, 4, height, data)
        assert (x, y, len(rows)) == (18, 0, height)
        assert rows[0] == [254] * 4 and rows[-1] == [200] * 4
        assert client.patch_costs(status.map_version + 1, x, y, rows).map_version == 1
        dear = client.plan((2, 10), (37, 10))
        assert dear.map_version == 1 and dear.cost > flat.cost + 1
        assert all(not (18 <= cx < 22 and cy < 4) for cx, cy in dear.path)
        with pytest.raises(ValueError, match="leaves the map"):
            nav2_rect(height, 0, 18, 1, 3, [0, 0, 0])


def test_an_occupancy_server_refuses_costmap_values(server):
    name, _ = server
    client = Client(name, timeout=30)
    with pytest.raises(PatchRefused, match="serve --costmap"):
        client.patch_costs(1, 0, 0, [[100]])
    assert client.status().map_version == 0
