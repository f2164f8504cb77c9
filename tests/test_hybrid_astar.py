"""Risk-aware Hybrid A*: its Dubins shots against OMPL, its paths against the turning radius,
and its cost against a brute-force search over the same primitives on small maps."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import grid
from grid.hybrid_astar import _piece, hybrid_astar, primitive_length, shot_length
from srah_ompl.base.footprint import blocked_geometry
from srah_ompl.base.poses import curvatures, poses_along


def _brute_force(blocked, density, start, goal, rho, headings, goal_radius, reverse, radius):
    """Uniform-cost search over every pose reachable by the planner's primitives, poses kept
    apart (rounded to 1e-9, no bins): the cheapest primitive path into the goal disc."""
    length = primitive_length(rho, headings)
    moves = [(d, k) for d in ((1.0, -1.0) if reverse else (1.0,)) for k in (0.0, 1 / rho, -1 / rho)]

    def key(p):
        return (round(p[0], 9), round(p[1], 9), round(math.remainder(p[2], 2 * math.pi), 9))

    best = {key(start): 0.0}
    heap = [(0.0, start)]
    safe = np.zeros(blocked.shape, np.int8)  # the check's memo for this map and radius
    while heap:
        g, p = heapq.heappop(heap)
        if g > best[key(p)]:
            continue
        if math.hypot(p[0] - goal[0], p[1] - goal[1]) <= goal_radius:
            return g
        for d, k in moves:
            ok, c, x, y, t = _piece(p[0], p[1], p[2], k, d * length, blocked, density, radius,
                                    safe)
            if ok and g + c < best.get(key((x, y, t)), math.inf):
                best[key((x, y, t))] = g + c
                heapq.heappush(heap, (g + c, (x, y, t)))
    return math.inf


@settings(max_examples=30)
@given(st.integers(0, 10_000), st.sampled_from([False, True]), st.sampled_from([4, 8]))
def test_never_worse_than_a_brute_force_search_over_the_same_primitives(seed, reverse, headings):
    rng = np.random.default_rng(seed)
    blocked = rng.random((7, 7)) < 0.2
    blocked[0, 0] = blocked[6, 6] = False
    phi = grid.phi(blocked)
    start, goal = (0.5, 0.5, float(rng.choice([0.0, math.pi / 2]))), (6.5, 6.5)
    plan = hybrid_astar(blocked, start, goal, 1.0, phi=phi, headings=headings, reverse=reverse,
                        goal_radius=0.5, bin_size=1e-6)
    brute = _brute_force(blocked, 1.0 + phi, start, goal, 1.0, headings, 0.5, reverse, 0.0)
    assert plan.cost <= brute + 1e-9
    if plan.found:
        assert np.hypot(*(plan.poses[-1, :2] - goal)) <= 0.5 + 1e-9
    # cell-sized bins (Hybrid A* proper) find a path whenever the exact search does here
    binned = hybrid_astar(blocked, start, goal, 1.0, phi=phi, headings=headings,
                          reverse=reverse, goal_radius=0.5)
    assert binned.found or not math.isfinite(brute) or not plan.found


@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("seed", range(40))
def test_shots_have_ompls_dubins_and_reeds_shepp_lengths(seed, reverse):
    from ompl import base as ob

    rng = np.random.default_rng(seed)
    a, b, rho = (*rng.uniform(0, 10, 2), rng.uniform(-3, 3)), (*rng.uniform(0, 10, 2),
                                                                rng.uniform(-3, 3)), rng.uniform(0.3, 3)
    if seed % 4 == 0:  # close poses: the short words with cusps
        b = (a[0] + rng.uniform(-0.4, 0.4), a[1] + rng.uniform(-0.4, 0.4), b[2])
    space = ob.ReedsSheppStateSpace(rho) if reverse else ob.DubinsStateSpace(rho)
    s1, s2 = space.allocState(), space.allocState()
    for s, p in ((s1, a), (s2, b)):
        s.setX(p[0])
        s.setY(p[1])
        s.setYaw(p[2])
    # the shot is integrated piece by piece and must end at b: its length is OMPL's
    assert shot_length(a, b, rho, reverse=reverse) == pytest.approx(space.distance(s1, s2),
                                                                    abs=1e-9)


@pytest.mark.parametrize("reverse", [False, True])
def test_paths_keep_the_turning_radius_avoid_obstacles_and_reach_the_goal_pose(reverse):
    blocked = np.zeros((24, 24), bool)
    blocked[4:18, 10:13] = True
    phi = grid.phi(blocked)
    plan = hybrid_astar(blocked, (3.5, 3.5, math.pi / 2), (20.5, 4.5, -math.pi / 2), 2.0,
                        phi=phi, robot_radius=0.4, reverse=reverse, goal_radius=0.5,
                        goal_yaw_tolerance=0.1)
    assert plan.found
    assert curvatures(plan.poses).max() <= 0.5 * (1 + 1e-6)
    assert _dense_swept_disc_free(blocked, plan.poses, 0.4)
    assert np.hypot(*(plan.poses[-1, :2] - (20.5, 4.5))) <= 0.5
    assert abs(math.remainder(plan.poses[-1, 2] + math.pi / 2, 2 * math.pi)) <= 0.1
    # J is the integral of 1 + phi along the path: at least its length
    assert plan.cost >= np.hypot(*np.diff(plan.poses[:, :2], axis=0).T).sum() - 1e-9


def _dense_swept_disc_free(blocked, poses, radius):
    """The disc swept along the path's own curves (poses_along interpolates the arc between
    consecutive poses) every 0.02 cells, by shapely."""
    dense = poses_along(poses, spacing=0.02)
    swept = shapely.LineString(dense[:, :2]).buffer(radius, quad_segs=32)
    return not swept.intersects(blocked_geometry(blocked).buffer(-1e-9))


def test_reeds_shepp_shots_drive_backwards_where_that_is_shortest():
    blocked = np.zeros((10, 10), bool)
    # the goal 3 cells straight behind the start (no whole number of primitives): the shot is
    # one backward straight, J = 3
    plan = hybrid_astar(blocked, (6.5, 5.0, 0.0), (3.5, 5.0, 0.0), 1.0, reverse=True,
                        goal_radius=1e-3, goal_yaw_tolerance=0.01)
    assert plan.found and plan.cost == pytest.approx(3.0, abs=1e-9)
    assert np.allclose(plan.poses[:, 1:], [5.0, 0.0]) and (np.diff(plan.poses[:, 0]) < 0).all()
    forwards = hybrid_astar(blocked, (6.5, 5.0, 0.0), (3.5, 5.0, 0.0), 1.0, goal_radius=1e-3,
                            goal_yaw_tolerance=0.01)
    assert forwards.cost > 3.0 + 1.0


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000))
def test_reeds_shepp_paths_keep_curvature_and_a_free_swept_disc(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((12, 12)) < 0.12
    blocked[:3, :3] = blocked[-3:, -3:] = False
    phi = grid.phi(blocked)
    goal = (10.5, 10.5, float(rng.uniform(-math.pi, math.pi)))
    plan = hybrid_astar(blocked, (1.5, 1.5, float(rng.uniform(-math.pi, math.pi))), goal, 1.0,
                        phi=phi, robot_radius=0.3, reverse=True, goal_radius=0.5,
                        goal_yaw_tolerance=0.2)
    if not plan.found:
        return
    assert curvatures(plan.poses).max() <= 1.0 * (1 + 1e-6)
    assert _dense_swept_disc_free(blocked, plan.poses, 0.3)
    assert np.hypot(*(plan.poses[-1, :2] - goal[:2])) <= 0.5 + 1e-9
    assert abs(math.remainder(plan.poses[-1, 2] - goal[2], 2 * math.pi)) <= 0.2 + 1e-9


def test_no_path_and_bad_arguments():
    blocked = np.zeros((6, 6), bool)
    blocked[:, 3] = True
    assert not hybrid_astar(blocked, (0.5, 0.5, 0.0), (5.5, 5.5), 1.0).found
    with pytest.raises(ValueError, match="turning_radius must be"):
        hybrid_astar(blocked, (0.5, 0.5, 0.0), (5.5, 5.5), 0.0)
    with pytest.raises(ValueError, match="start must be a pose"):
        hybrid_astar(blocked, (0.5, 0.5), (5.5, 5.5), 1.0)
    with pytest.raises(ValueError, match="headings must be"):
        hybrid_astar(blocked, (0.5, 0.5, 0.0), (5.5, 5.5), 1.0, headings=2)


def test_registered_and_in_the_trial_engine():
    from srah_ompl.api import plan
    from srah_ompl.planners.registry import make_planner
    from srah_ompl.sim.dynamics import Dynamics
    from srah_ompl.sim.engine import run_trial
    from srah_ompl.worlds.world import World, random_world

    w = random_world(15, 0.1, 2)
    r = plan(w, start=(0.5, 0.5, 0.0), goal=(14.5, 14.5, math.pi / 2), planner="hybrid-astar",
             turning_radius=1.5, spacing=0.25)
    assert r.failure is None and r.objective == "risk" and r.poses[0].tolist() == [0.5, 0.5, 0.0]
    assert curvatures(r.poses).max() <= 1 / 1.5 * (1 + 1e-6)
    with pytest.raises(ValueError, match="needs a turning_radius"):
        plan(w, planner="hybrid-astar")
    world = World(w.blocked, (0.5, 0.5, 0.0), (14.5, 14.5), goal_radius=0.5)
    trial = run_trial(world, Dynamics(p_dyn=0.03), make_planner("hybrid-astar",
                                                                turning_radius=1.5), seed=4)
    assert trial.success or trial.failure == "no_path_replan"


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(["dubins", "reeds-shepp"]))
def test_simplify_keeps_the_kinematics_validity_and_never_raises_j(seed, motion):
    from srah_ompl.api import plan
    from srah_ompl.worlds.world import random_world

    rng = np.random.default_rng(seed)
    w = random_world(16, 0.12, seed)
    w.blocked[:2, :2] = w.blocked[-2:, -2:] = False
    start, goal = (0.9, 0.9, float(rng.uniform(-3, 3))), (15.1, 15.1, float(rng.uniform(-3, 3)))
    kw = dict(start=start, goal=goal, planner="hybrid-astar", motion=motion, turning_radius=1.5,
              robot_radius=0.3, goal_radius=0.5, goal_yaw_tolerance=0.2)
    raw = plan(w, **kw)
    simple = plan(w, simplify=True, **kw)
    assert (raw.failure is None) == (simple.failure is None)
    if raw.failure is not None:
        return
    assert simple.cost <= raw.cost + 1e-9
    assert simple.poses[0] == pytest.approx(start, abs=1e-12)
    assert np.hypot(*(simple.poses[-1, :2] - goal[:2])) <= 0.5 + 1e-9
    assert abs(math.remainder(simple.poses[-1, 2] - goal[2], 2 * math.pi)) <= 0.2 + 1e-9
    assert curvatures(simple.poses).max() <= 1 / 1.5 * (1 + 1e-6)
    assert _dense_swept_disc_free(w.blocked, simple.poses, 0.3)


def test_simplify_shortens_a_lattice_detour():
    from srah_ompl.api import plan

    blocked = np.zeros((20, 20), bool)
    kw = dict(start=(2.5, 2.5, 0.0), goal=(17.5, 9.5, 0.0), planner="hybrid-astar",
              turning_radius=2.0, goal_radius=0.5, goal_yaw_tolerance=0.1, risk="none")
    raw, simple = plan(blocked, **kw), plan(blocked, simplify=True, **kw)
    assert simple.cost <= raw.cost
    from grid.hybrid_astar import shot_length

    # nothing in the way: the shortcut from the start is the one Dubins curve to the pose the
    # search ended at, measured along its chords 0.25 cells apart (each shorter than its
    # arc of length d by at most d^3 / (24 rho^2))
    end = (*raw.poses[-1, :2], raw.poses[-1, 2])
    curve = shot_length((2.5, 2.5, 0.0), end, 2.0)
    assert curve - (curve / 0.25 + 1) * 0.25 ** 3 / (24 * 2.0 ** 2) <= simple.cost <= curve + 1e-9
