"""Car-like motion on OMPL's Dubins and Reeds-Shepp curves, checked against independent oracles:
OMPL's own distance functions, dense shapely checks of the swept disc, dense integrals of J,
and the curvature of every returned path read from its poses."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from srah_ompl.api import plan
from srah_ompl.base.footprint import blocked_geometry
from srah_ompl.base.poses import curvatures
from srah_ompl.base.risk import RiskField
from srah_ompl.planners.ompl.car import CarSpace
from srah_ompl.worlds.world import World, random_world

ROS = Path(__file__).resolve().parents[2] / "shared" / "data" / "maps" / "ros"
MOTIONS = ("dubins", "reeds-shepp")

poses = st.tuples(st.floats(2.0, 18.0), st.floats(2.0, 18.0), st.floats(-math.pi, math.pi))


def _dense(car: CarSpace, s1, s2, n: int = 2000) -> np.ndarray:
    """The curve at n + 1 equally spaced parameters, by OMPL's own interpolation."""
    out = car.space.allocState()
    pts = []
    for t in np.linspace(0.0, 1.0, n + 1):
        car.space.interpolate(s1, s2, float(t), out)
        pts.append((out.getX(), out.getY(), out.getYaw()))
    return np.array(pts)


def _chord_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    l2 = float(d @ d)
    t = np.clip(((points - a) @ d) / l2, 0.0, 1.0) if l2 > 0 else np.zeros(len(points))
    return np.hypot(*(points - (a + t[:, None] * d)).T)


@settings(max_examples=30)
@given(st.sampled_from(MOTIONS), poses, poses, st.floats(0.5, 4.0))
@example("reeds-shepp", (2.0, 2.0, 0.0), (2.0, 2.0, 0.5), 1.0)  # turning on the spot: cusps
def test_sampled_curve_has_ompls_length_and_stays_within_the_margin(motion, p, q, rho):
    car = CarSpace(np.zeros((20, 20), bool), motion, rho)
    s1, s2 = car.make_state(*p), car.make_state(*q)
    samples, ts = car.curve(s1, s2)
    length = car.space.distance(s1, s2)
    chords = np.hypot(*np.diff(samples[:, :2], axis=0).T)
    # OMPL's distance is the curve's length: the chords are never longer, and each is at
    # least sqrt(d^2 - 4 m^2) for its piece of length d (the bound b <= m of the module docs)
    assert chords.sum() <= length + 1e-9
    d = np.diff(ts) * length
    assert (chords <= d + 1e-9).all()
    assert (chords >= np.sqrt(np.maximum(d * d - 4 * car.margin ** 2, 0.0)) - 1e-9).all()
    assert samples[0, :2] == pytest.approx(p[:2]) and samples[-1, :2] == pytest.approx(q[:2])
    # every point of the curve lies within the margin of the chord of its piece
    dense = _dense(car, s1, s2)
    t_dense = np.linspace(0.0, 1.0, len(dense))
    piece = np.clip(np.searchsorted(ts, t_dense, side="right") - 1, 0, len(ts) - 2)
    for i in np.unique(piece):
        pts = dense[piece == i, :2]
        assert _chord_distance(pts, samples[i, :2], samples[i + 1, :2]).max() <= car.margin + 1e-9


@settings(max_examples=25)
@given(st.sampled_from(MOTIONS), poses, poses, st.integers(0, 1000))
def test_a_valid_motion_has_a_free_swept_disc_by_shapely(motion, p, q, seed):
    blocked = random_world(20, 0.08, seed).blocked
    radius = 0.4
    car = CarSpace(blocked, motion, 2.0, robot_radius=radius)
    s1, s2 = car.make_state(*p), car.make_state(*q)
    if not car.motion_valid(s1, s2):
        return
    dense = _dense(car, s1, s2)
    swept = shapely.LineString(dense[:, :2]).buffer(radius, quad_segs=32)
    assert not swept.intersects(blocked_geometry(blocked).buffer(-1e-9))
    assert shapely.box(0, 0, 20, 20).buffer(1e-9).contains(swept)


@pytest.mark.parametrize("motion", MOTIONS)
def test_risk_integral_along_a_curve_within_its_stated_bound(motion):
    w = random_world(20, 0.2, 4)
    field = RiskField(w.blocked)
    car = CarSpace(w.blocked, motion, 1.5)
    rng = np.random.default_rng(1)
    for _ in range(20):
        p, q = rng.uniform(1, 19, 2), rng.uniform(1, 19, 2)
        s1 = car.make_state(*p, rng.uniform(-math.pi, math.pi))
        s2 = car.make_state(*q, rng.uniform(-math.pi, math.pi))
        dense = _dense(car, s1, s2, 20000)
        xy = np.clip(dense[:, :2], 0, 20 - 1e-9)
        mid = (xy[:-1] + xy[1:]) / 2
        density = field.cost.reshape(20, 20)[mid[:, 1].astype(int), mid[:, 0].astype(int)]
        exact = float((density * (car.space.distance(s1, s2) / (len(dense) - 1))).sum())
        samples = car.curve(s1, s2)[0]
        if not ((samples[:, :2] >= 0).all() and (samples[:, :2] <= 20).all()):
            continue
        ours = car.curve_cost(s1, s2, field)
        bound = car.cost_error_bound(samples, field)
        # the midpoint rule itself errs by at most one density step per crossed edge piece
        assert abs(ours - exact) <= bound + 0.05 * float(field.cost.max())


@pytest.mark.parametrize("motion", MOTIONS)
def test_planned_car_paths_obey_the_turning_radius_and_end_at_the_goal_pose(motion):
    w = World(np.zeros((20, 20), bool), (3.5, 3.5, 0.0), (15.5, 14.5, math.pi / 2))
    blocked = w.blocked.copy()
    blocked[6:14, 8:11] = True  # a wall to drive around
    w = World(blocked, (3.5, 3.5, 0.0), (15.5, 14.5, math.pi / 2), goal_radius=0.5)
    r = plan(w, planner="rrtstar", motion=motion, turning_radius=2.0, budget=500, seed=3,
             robot_radius=0.3, spacing=0.2)
    assert r.failure is None, r.failure
    k = curvatures(r.poses)
    assert k.max() <= 1 / 2.0 * (1 + 1e-6)
    assert r.poses[0].tolist() == [3.5, 3.5, 0.0]
    assert np.hypot(*(r.poses[-1, :2] - (15.5, 14.5))) <= 0.5
    assert abs(math.remainder(r.poses[-1, 2] - math.pi / 2, 2 * math.pi)) <= 0.1
    assert np.hypot(*np.diff(r.poses[:, :2], axis=0).T).max() <= 0.2 + 1e-9
    swept = shapely.LineString(r.poses[:, :2]).buffer(0.3, quad_segs=32)
    assert not swept.intersects(blocked_geometry(blocked).buffer(-1e-9))


def test_length_objective_cost_is_ompls_distance_along_the_vertices():
    from ompl import util as ou

    from srah_ompl.base.budget import Budget
    from srah_ompl.base.planner import GoalRegion
    from srah_ompl.planners.ompl.planners import solve_car

    ou.setLogLevel(ou.LOG_NONE)
    blocked = np.zeros((12, 12), bool)
    blocked[3:9, 5:7] = True
    car = CarSpace(blocked, "reeds-shepp", 1.5)
    region = GoalRegion((10.5, 6.5), (6, 10), None, yaw=0.0)
    poses_, cost, _ = solve_car(car, RiskField(blocked), "rrtstar", "length",
                                Budget("iterations", 300), 7, (1.5, 6.5, 0.0), region)
    assert poses_ is not None
    # the cost is OMPL's distance summed over the motions; the sampled chords are shorter by
    # at most the relative margin, and every piece of the sampled curve is an OMPL curve
    chords = np.hypot(*np.diff(poses_[:, :2], axis=0).T)
    assert chords.sum() <= cost + 1e-9 <= chords.sum() * (1 + car.margin / car.rho) + 1e-9
    pieces = sum(car.space.distance(car.make_state(*a), car.make_state(*b))
                 for a, b in zip(poses_[:-1], poses_[1:]))
    assert pieces == pytest.approx(cost, rel=1e-3)


def test_car_keys_are_checked():
    with pytest.raises(ValueError, match="needs a turning_radius"):
        plan(random_world(15, 0.0, 1), planner="rrtstar", motion="dubins")
    with pytest.raises(ValueError, match="not offered for 'prmstar'"):
        plan(random_world(15, 0.0, 1), planner="prmstar", motion="dubins", turning_radius=1.0)
    with pytest.raises(ValueError, match="motion must be one of"):
        plan(random_world(15, 0.0, 1), planner="rrtstar", motion="car", turning_radius=1.0)


@pytest.mark.skipif(not ROS.is_dir(), reason="shared map data not available")
def test_srah_plan_reeds_shepp_on_a_ros_map_gives_followable_poses():
    m = ROS / "turtlebot3_world" / "map.yaml"
    r = subprocess.run([sys.executable, "-m", "srah_ompl", "plan", "--map", str(m),
                        "--start", "-2.0,-0.5,0", "--goal", "1.8,0.5,1.57", "--motion",
                        "reeds-shepp", "--turning-radius", "0.5", "--robot-radius", "0.2",
                        "--spacing", "0.05", "--budget", "1500", "--json"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    doc = json.loads(r.stdout)
    p = np.array([[q["x"], q["y"], q["yaw"]] for q in doc["poses"]])
    assert p[0].tolist() == [-2.0, -0.5, 0.0]
    assert np.hypot(*(p[-1, :2] - (1.8, 0.5))) <= 0.05  # inside the goal cell (5 cm)
    assert abs(math.remainder(p[-1, 2] - 1.57, 2 * math.pi)) <= 0.1
    assert np.hypot(*np.diff(p[:, :2], axis=0).T).max() <= 0.05 + 1e-9
    assert curvatures(p).max() <= 1 / 0.5 * (1 + 1e-6)
    from srah_ompl.worlds.map_files import load_map

    grid_map = load_map(m)
    raster = grid_map.frame.points_to_raster(p[:, :2])
    swept = shapely.LineString(raster).buffer(0.2 / 0.05, quad_segs=32)
    assert not swept.intersects(blocked_geometry(grid_map.blocked).buffer(-1e-9))


def test_car_planners_run_in_the_trial_engine_and_replan_with_their_heading():
    from srah_ompl.planners.registry import make_planner
    from srah_ompl.sim.dynamics import Dynamics
    from srah_ompl.sim.engine import run_trial

    blocked = np.zeros((14, 14), bool)
    blocked[3:11, 6] = True
    w = World(blocked, (2.5, 2.5, math.pi / 2), (11.5, 11.5, 0.0), goal_radius=0.8)
    planner = make_planner("rrtstar", motion="reeds-shepp", turning_radius=1.5, budget=300)
    assert planner.label == "rrtstar-risk-reeds-shepp" and planner.steers_heading
    r = run_trial(w, Dynamics(p_dyn=0.05), planner, seed=2, t_max=200)
    assert r.success or r.failure in ("no_path_replan", "budget_exhausted_replan"), r.failure
    assert r.plans >= 1
    first = np.array(r.path[:2])
    # the first step leaves along the start heading (north), forwards or backwards
    assert abs(first[1, 0] - first[0, 0]) < abs(first[1, 1] - first[0, 1])
