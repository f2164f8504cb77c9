"""The ROS 2 node on the real middleware: `srah ros-node` in a subprocess, a client here.

Each node runs on its own ROS_DOMAIN_ID with discovery on localhost only; every wait is
bounded. The client publishes the TurtleBot3 map (from ../shared) as an OccupancyGrid and
calls /srah_planner/get_plan; paths are checked against the map with shapely (exact
distances from the path to the blocked cells' squares), independent of the planners'
collision checks. Skipped without rclpy (the `ros` extra) or without the shared maps.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import shapely

rclpy = pytest.importorskip("rclpy", reason="the ROS 2 wheels (srah-ompl[ros]) are not installed")
from srah_ompl.ros.client import PlanClient, path_points  # noqa: E402
from srah_ompl.worlds.ros_map import load_ros_map  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TB3 = ROOT.parent / "shared" / "data" / "maps" / "ros" / "turtlebot3_world" / "map.yaml"

RADIUS = 0.2  # m
SPACING = 0.1  # m
START, GOAL, TOLERANCE = (-1.9, -0.5), (1.7, 0.6), 0.25  # m, in the TurtleBot3 world
WAIT = 120.0  # s: the most any one wait may take (the node's first plan compiles kernels)
EPS = 1e-6  # m: rounding of coordinates (the message's float32 resolution, float64 sums)


def _domain(k: int) -> int:
    """A ROS domain for this run (10..99), distinct for each k: runs in parallel do not meet."""
    return 10 + (os.getpid() * 7 + k) % 90


def _env(domain: int) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT), "ROS_DOMAIN_ID": str(domain),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "RCUTILS_COLORIZED_OUTPUT": "0",
            "RCUTILS_LOGGING_BUFFERED_STREAM": "0"}


class Client(PlanClient):
    """The test's client: the map of an OccupancyMap, bounded waits of WAIT seconds."""

    def __init__(self, domain: int):
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        super().__init__(domain, "srah_test_client")

    def plan(self, start=START, goal=GOAL, tolerance=TOLERANCE, frame="map", goal_yaw=0.0):
        return super().plan(start, goal, tolerance, frame=frame, goal_yaw=goal_yaw,
                            timeout=WAIT)

    def set(self, **values):
        return self.set_parameters(WAIT, **values)

    def publish(self, m, blocked=None) -> None:
        occ = m.occupancy.copy()
        if blocked is not None:
            occ[blocked] = 100
        self.publish_map(occ, m.resolution, m.origin)

    def last_plan(self):
        """The last path on /plan (transient local: a late subscriber gets it too)."""
        got = []
        sub = self.node.create_subscription(self.ros.Path, "/plan", got.append,
                                            self.maps.qos_profile)
        deadline = time.monotonic() + WAIT
        while not got and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.5)
        self.node.destroy_subscription(sub)
        assert got, f"nothing on /plan within {WAIT} s"
        return got[-1]

    def plan_until(self, done, what: str):
        """Call get_plan until ``done(path)`` holds (the node has taken a new map)."""
        deadline = time.monotonic() + WAIT
        while time.monotonic() < deadline:
            path = self.plan()
            if done(path):
                return path
        pytest.fail(f"no {what} within {WAIT} s")


_points = path_points


def _start_node(domain: int, log: Path, *params: str) -> subprocess.Popen:
    args = [x for p in params for x in ("-p", p)]
    with log.open("w") as err:  # the node writes its log to its own copy of the file
        return subprocess.Popen([sys.executable, "-m", "srah_ompl", "ros-node", "--ros-args",
                                 *args], env=_env(domain), stdout=subprocess.DEVNULL,
                                stderr=err, cwd=ROOT)


def _stop(proc: subprocess.Popen) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=30)
        pytest.fail("the node did not end within 30 s of SIGINT")


def assert_collision_free(points: np.ndarray, m, blocked: np.ndarray, r: float) -> None:
    """The disc of radius r swept along the polyline keeps out of every blocked cell square
    and inside the map: exact shapely distances, in metres."""
    line = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    (ox, oy, _), res = m.origin, m.resolution
    h, w = blocked.shape
    inner = shapely.box(ox + r, oy + r, ox + w * res - r, oy + h * res - r)
    assert inner.covers(line), "the path leaves the map or comes within r of its border"
    x0, y0, x1, y1 = line.bounds
    c0, c1 = max(0, int((x0 - r - ox) / res) - 1), min(w, int((x1 + r - ox) / res) + 2)
    r0, r1 = max(0, int((y0 - r - oy) / res) - 1), min(h, int((y1 + r - oy) / res) + 2)
    rows, cols = np.nonzero(blocked[r0:r1, c0:c1])
    rows, cols = rows + r0, cols + c0
    squares = shapely.box(ox + cols * res, oy + rows * res, ox + (cols + 1) * res,
                          oy + (rows + 1) * res)
    d = np.append(shapely.distance(squares, line), np.inf)
    assert d.min() >= r - EPS, f"the path comes {d.min():.4f} m from a blocked cell (r = {r})"


def assert_valid(path, m, blocked, start=START, goal=GOAL, tol=TOLERANCE) -> np.ndarray:
    pts = _points(path)
    assert len(pts) >= 2, "empty path"
    assert path.header.frame_id == "map" and path.header.stamp.sec > 0
    assert all(p.header.frame_id == "map" for p in path.poses)
    # grid planners start at the centre of the start's cell: within half its diagonal
    assert np.hypot(*(pts[0] - start)) <= m.resolution * math.sqrt(0.5) + EPS
    assert np.hypot(*(pts[-1] - goal)) <= tol + EPS
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert steps.max() <= SPACING + EPS  # poses at most `spacing` apart, in metres
    length, direct = steps.sum(), math.dist(start, goal)
    assert direct - tol <= length <= 2 * direct  # metres: in cells it would be 20 times more
    assert_collision_free(pts, m, blocked, RADIUS)
    return pts


@pytest.fixture(scope="module")
def tb3():
    if not TB3.is_file():
        pytest.skip("shared ROS maps not available")
    return load_ros_map(TB3)


@pytest.fixture(scope="module")
def node(tmp_path_factory, tb3):
    """One node for the module (radius 0.2 m, spacing 0.1 m), with the TurtleBot3 map
    published; yields (client, log file)."""
    domain = _domain(0)
    log = tmp_path_factory.mktemp("ros") / "node.log"
    proc = _start_node(domain, log, f"robot_radius:={RADIUS}", f"spacing:={SPACING}")
    client = Client(domain)
    try:
        client.publish(tb3)
        client.plan_until(lambda p: len(p.poses) > 0, "path on the published map")
        yield client, log
    finally:
        client.close()
        code = _stop(proc)
        assert code == 0, log.read_text()


def test_a_plan_on_the_turtlebot3_map(node, tb3):
    client, _ = node
    path = client.plan(goal_yaw=1.0)
    pts = assert_valid(path, tb3, tb3.blocked)
    # the map's origin and resolution kept: the path starts at the start cell's centre
    assert np.allclose(pts[0], tb3.cell_to_world(*tb3.world_to_cell(*START)), atol=1e-12)
    assert np.array_equal(_points(client.last_plan()), pts)  # the plan, published on /plan
    q = path.poses[-1].pose.orientation
    assert math.isclose(2 * math.atan2(q.z, q.w), 1.0, abs_tol=1e-9)  # the goal's heading


def test_bad_requests_give_empty_paths_and_the_node_answers_the_next(node, tb3):
    client, log = node
    bad = {"expected the map's frame": dict(frame="odom"),
           "must be finite": dict(goal=(math.nan, 0.6)),
           "outside the map": dict(goal=(50.0, 50.0)),
           "blocked cell": dict(start=(-8.0, -8.0)),
           "in collision for a robot of radius": dict(start=(-1.9, -1.5)),
           "tolerance must be": dict(tolerance=-1.0)}
    for kwargs in bad.values():
        assert len(client.plan(**kwargs).poses) == 0, kwargs
    assert_valid(client.plan(), tb3, tb3.blocked)
    text = log.read_text()
    for reason in bad:
        assert "get_plan: empty path: " in text and reason in text, reason
    assert "Traceback" not in text


def test_parameters_are_checked_and_applied(node, tb3):
    client, log = node
    refused = client.set(budget="2000")  # not a key of grid planner srah
    assert not refused.successful and "budget" in refused.reason
    assert not client.set(connectivity=6).successful  # the descriptor's range: 0, 4, 8
    assert not client.set(planner="nope").successful
    assert not client.set(robot_radius=math.nan).successful
    # one by one, each change is checked against the settings in force
    first, second = client.set_parameters_one_by_one(WAIT, budget="1500", planner="rrtstar")
    assert not first.successful and second.successful
    assert client.set(planner="srah").successful
    assert client.set(planner="rrtstar", budget="1500").successful
    try:
        path = client.plan()
        pts = _points(path)
        assert np.allclose(pts[0], START)  # continuous planners start at the start itself
        assert np.hypot(*(pts[-1] - GOAL)) <= TOLERANCE + EPS
        assert_collision_free(pts, tb3, tb3.blocked, RADIUS)
    finally:
        assert client.set(planner="srah", budget="").successful
    assert "parameter change refused: budget" in log.read_text()


def test_unknown_free_reads_the_map_again(node, tb3):
    client, _ = node
    outside = dict(start=(-8.0, -8.0), goal=(-6.0, -7.0), tolerance=0.25)  # unknown cells
    assert tb3.occupancy[tb3.world_to_cell(-8.0, -8.0)] == -1
    assert len(client.plan(**outside).poses) == 0
    assert client.set(unknown="free").successful
    try:
        path = client.plan(**outside)
        unknown_free = tb3.occupancy >= 65
        assert_valid(path, tb3, unknown_free, outside["start"], outside["goal"])
    finally:
        assert client.set(unknown="blocked").successful
    assert len(client.plan(**outside).poses) == 0


def test_a_map_update_that_blocks_the_path_gives_a_path_around_it(node, tb3):
    client, log = node
    old = _points(client.plan())
    # block a disc of 0.3 m around the old path's middle pose
    mid = old[len(old) // 2]
    rows, cols = np.indices(tb3.blocked.shape)
    (ox, oy, _), res = tb3.origin, tb3.resolution
    wall = np.hypot(ox + (cols + 0.5) * res - mid[0], oy + (rows + 0.5) * res - mid[1]) < 0.3
    client.publish(tb3, wall)
    try:
        path = client.plan_until(lambda p: len(p.poses) > 0 and not np.array_equal(
            _points(p), old), "new path after the map update")
        pts = assert_valid(path, tb3, tb3.blocked | wall)
        assert f"map update: {int((wall & ~tb3.blocked).sum())} cells changed" in log.read_text()
        assert shapely.LineString(pts).distance(shapely.Point(mid)) >= 0.3 + RADIUS - res
    finally:
        client.publish(tb3)
        client.plan_until(lambda p: np.array_equal(_points(p), old), "old path back")


def test_sigint_ends_a_node_without_a_map_cleanly(tmp_path):
    domain = _domain(1)
    log = tmp_path / "node.log"
    proc = _start_node(domain, log)
    client = Client(domain)
    try:
        assert len(client.plan().poses) == 0  # no map yet: an empty path, the node lives on
        assert proc.poll() is None
    finally:
        client.close()
        code = _stop(proc)
    text = log.read_text()
    assert code == 0, text
    assert "no map received on /map yet" in text and "Traceback" not in text
    assert "shut down" in text


def test_a_parameter_of_the_wrong_type_at_start_up_is_a_one_line_error():
    # (values of the right type are checked by srah_ompl.ros.settings.check, tested apart)
    done = subprocess.run([sys.executable, "-m", "srah_ompl", "ros-node", "--ros-args", "-p",
                           "robot_radius:=0"], env=_env(_domain(2)), capture_output=True,
                          text=True, timeout=WAIT, cwd=ROOT)
    assert done.returncode == 2
    assert done.stderr.startswith("srah: error: ros-node: parameter robot_radius: ")
    assert "write it with a decimal point" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
