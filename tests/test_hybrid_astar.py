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
from grid.hybrid_astar import _piece, dubins_shot, hybrid_astar, primitive_length
from srah_ompl.base.footprint import blocked_geometry
from srah_ompl.base.poses import curvatures


def _brute_force(blocked, density, start, goal, rho, headings, goal_radius, reverse, radius):
    """Uniform-cost search over every pose reachable by the planner's primitives, poses kept
    apart (rounded to 1e-9, no bins): the cheapest primitive path into the goal disc."""
    length = primitive_length(rho, headings)
    moves = [(d, k) for d in ((1.0, -1.0) if reverse else (1.0,)) for k in (0.0, 1 / rho, -1 / rho)]

    def key(p):
        return (round(p[0], 9), round(p[1], 9), round(math.remainder(p[2], 2 * math.pi), 9))

    best = {key(start): 0.0}
    heap = [(0.0, start)]
    while heap:
        g, p = heapq.heappop(heap)
        if g > best[key(p)]:
            continue
        if math.hypot(p[0] - goal[0], p[1] - goal[1]) <= goal_radius:
            return g
        for d, k in moves:
            ok, c, x, y, t = _piece(p[0], p[1], p[2], k, d * length, blocked, density, radius)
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


@pytest.mark.parametrize("seed", range(40))
def test_dubins_shots_have_ompls_dubins_length(seed):
    from ompl import base as ob

    rng = np.random.default_rng(seed)
    a, b, rho = (*rng.uniform(0, 10, 2), rng.uniform(-3, 3)), (*rng.uniform(0, 10, 2),
                                                                rng.uniform(-3, 3)), rng.uniform(0.3, 3)
    space = ob.DubinsStateSpace(rho)
    s1, s2 = space.allocState(), space.allocState()
    for s, p in ((s1, a), (s2, b)):
        s.setX(p[0])
        s.setY(p[1])
        s.setYaw(p[2])
    assert dubins_shot(a, b, rho) == pytest.approx(space.distance(s1, s2), abs=1e-9)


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
    swept = shapely.LineString(plan.poses[:, :2]).buffer(0.4, quad_segs=32)
    assert not swept.intersects(blocked_geometry(blocked).buffer(-1e-9))
    assert np.hypot(*(plan.poses[-1, :2] - (20.5, 4.5))) <= 0.5
    assert abs(math.remainder(plan.poses[-1, 2] + math.pi / 2, 2 * math.pi)) <= 0.1
    # J is the integral of 1 + phi along the path: at least its length
    assert plan.cost >= np.hypot(*np.diff(plan.poses[:, :2], axis=0).T).sum() - 1e-9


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


def test_simplify_is_refused_for_hybrid_astar_in_one_line():
    from srah_ompl.api import plan
    from srah_ompl.worlds.world import random_world

    with pytest.raises(ValueError, match="simplify is not offered for 'hybrid-astar'"):
        plan(random_world(15, 0.1, 2), planner="hybrid-astar", turning_radius=1.5, simplify=True)
