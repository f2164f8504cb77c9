"""The risk-aware any-angle planners against independent oracles: J by a breakpoint
integral, validity by shapely, and the 8-connected risk optimum by networkx."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import grid
from grid import _theta_kernel
from grid.theta import theta_star
from srah_ompl.base import raster
from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.base.planner import MapView
from srah_ompl.planners.registry import make_planner, resolve
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import run_trial
from srah_ompl.worlds.world import random_world

SQRT2 = math.sqrt(2.0)


# ------------------------------------------------------------------------------ oracles

def breakpoint_integral(cost: np.ndarray, points: np.ndarray) -> float:
    """The integral of the cell field along the polyline: every crossing of a grid line
    found with numpy, the field read at the midpoint of each piece between crossings."""
    h, w = cost.shape
    total = 0.0
    for (x0, y0), (x1, y1) in zip(points[:-1], points[1:]):
        dx, dy = x1 - x0, y1 - y0
        ts = [0.0, 1.0]
        for a, d in ((x0, dx), (y0, dy)):
            if d != 0.0:
                lo, hi = sorted((a, a + d))
                ks = np.arange(math.ceil(lo), math.floor(hi) + 1)
                ts.extend(((ks - a) / d).tolist())
        ts = np.unique(np.clip(ts, 0.0, 1.0))
        mids = (ts[:-1] + ts[1:]) / 2
        cols = np.minimum(np.floor(x0 + mids * dx).astype(int), w - 1)
        rows = np.minimum(np.floor(y0 + mids * dy).astype(int), h - 1)
        total += float(np.sum(cost[rows, cols] * np.diff(ts)) * math.hypot(dx, dy))
    return total


def pinch_vertices(blocked: np.ndarray) -> list[tuple[int, int]]:
    """Interior grid vertices (x, y) whose two cells (y - 1, x) and (y, x - 1) are blocked."""
    h, w = blocked.shape
    return [(i, j) for j in range(1, h) for i in range(1, w)
            if blocked[j - 1, i] and blocked[j, i - 1]]


def shapely_valid(blocked: np.ndarray, points: np.ndarray, radius: float = 0.0) -> bool:
    """Every segment valid, decided with shapely alone.

    A point robot's segment must meet no blocked square's interior nor pass through a
    pinch vertex; a disc's must keep distance >= radius (1e-9) from the blocked squares and
    stay at least radius inside the map.
    """
    h, w = blocked.shape
    rows, cols = np.nonzero(blocked)
    boxes = shapely.box(cols, rows, cols + 1, rows + 1)
    union = shapely.union_all(boxes) if len(boxes) else None
    pinches = [shapely.Point(v) for v in pinch_vertices(blocked)]
    for p, q in zip(points[:-1], points[1:]):
        line = shapely.LineString([p, q]) if tuple(p) != tuple(q) else shapely.Point(p)
        if radius > 0:
            lo = min(points[:, 0].min(), points[:, 1].min(), w - points[:, 0].max(),
                     h - points[:, 1].max())
            if lo < radius - 1e-9:
                return False
            if union is not None and line.distance(union) < radius - 1e-9:
                return False
            continue
        if union is not None and any(line.relate_pattern(b, "T********") for b in boxes):
            return False
        if any(line.distance(v) == 0.0 for v in pinches):
            return False
    return True


def grid8_optimum(blocked: np.ndarray, cost: np.ndarray, start, goal) -> float:
    """The cheapest 8-connected path between cell centres (no corner cutting), each move
    costing its length times the mean density of its two cells (half its length in each)."""
    h, w = blocked.shape
    g = nx.Graph()
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                continue
            for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                rr, cc = r + dr, c + dc
                if not (0 <= rr < h and 0 <= cc < w) or blocked[rr, cc]:
                    continue
                if dr and dc and (blocked[r, cc] or blocked[rr, c]):
                    continue
                length = SQRT2 if dr and dc else 1.0
                g.add_edge((r, c), (rr, cc), weight=length * (cost[r, c] + cost[rr, cc]) / 2)
    try:
        return nx.dijkstra_path_length(g, start, goal)
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return math.inf


def paper_map(seed: int, size: int = 15, density: float = 0.2):
    w = random_world(size, density, seed)
    return w.blocked, 1.0 + grid.phi(w.blocked), w.start_cell, w.goal_cell


# ------------------------------------------------------------------------------ the search

@pytest.mark.parametrize("seed", range(40))
def test_theta_risk_cost_is_the_exact_integral_and_no_worse_than_the_8_connected_optimum(seed):
    size, density = (15, 0.2) if seed < 30 else (25, 0.3)
    blocked, cost, start, goal = paper_map(seed, size, density)
    best = grid8_optimum(blocked, cost, start, goal)
    plan = theta_star(blocked, cost, (start[1] + 0.5, start[0] + 0.5), goal)
    if not plan.found:
        assert best == math.inf
        assert not grid.bfs(blocked, start, goal, connectivity=4).found
        return
    pts = np.asarray(plan.points)
    length = raster.path_length(pts)
    assert abs(plan.cost - breakpoint_integral(cost, pts)) <= 1e-6 * max(length, 1.0)
    assert abs(plan.cost - raster.path_cost(cost, pts)) <= 1e-9 * max(length, 1.0)
    assert shapely_valid(blocked, pts)
    assert raster.path_valid(blocked, pts)
    assert plan.cost <= best + 1e-9


def test_theta_srah_is_within_its_weight_of_the_8_connected_optimum():
    worse = 0
    for seed in range(30):
        blocked, cost, start, goal = paper_map(seed)
        best = grid8_optimum(blocked, cost, start, goal)
        plan = theta_star(blocked, cost, (start[1] + 0.5, start[0] + 0.5), goal, weight=1.2)
        if plan.found:
            assert shapely_valid(blocked, np.asarray(plan.points))
            assert plan.cost <= 1.2 * best + 1e-9
            worse += plan.cost > best + 1e-9
    assert worse <= 3  # measured: 0 here, and 0 of the 249 solvable maps of seeds 0-299


@pytest.mark.parametrize("radius", [0.2, 0.45])
@pytest.mark.parametrize("seed", range(6))
def test_disc_robot_paths_keep_their_distance(seed, radius):
    blocked, cost, start, goal = paper_map(seed, 15, 0.15)
    disc = DiscFootprint(blocked, radius)
    s, g = (start[1] + 0.5, start[0] + 0.5), (goal[1] + 0.5, goal[0] + 0.5)
    if not (disc.point_valid(*s) and disc.point_valid(*g)):
        with pytest.raises(ValueError, match="not a valid position"):
            theta_star(blocked, cost, s, goal, robot_radius=radius)
        return
    plan = theta_star(blocked, cost, s, goal, robot_radius=radius)
    if plan.found:
        pts = np.asarray(plan.points)
        assert disc.path_valid(pts)
        assert shapely_valid(blocked, pts, radius)
        assert abs(plan.cost - breakpoint_integral(cost, pts)) <= 1e-6 * raster.path_length(pts)


def test_start_off_the_centre_and_start_in_the_goal_cell():
    blocked = np.zeros((4, 6), bool)
    blocked[1:3, 2] = True
    cost = 1.0 + grid.phi(blocked)
    plan = theta_star(blocked, cost, (0.2, 3.7), (3, 5))
    assert plan.points[0].tolist() == [0.2, 3.7] and plan.points[-1].tolist() == [5.5, 3.5]
    assert shapely_valid(blocked, np.asarray(plan.points))
    assert abs(plan.cost - breakpoint_integral(cost, np.asarray(plan.points))) < 1e-9
    here = theta_star(blocked, cost, (5.9, 3.1), (3, 5))
    assert here.points.tolist() == [[5.9, 3.1], [5.5, 3.5]]
    assert theta_star(blocked, cost, (5.5, 3.5), (3, 5)).points.tolist() == [[5.5, 3.5]]


def test_no_path_is_an_ordinary_result_and_bad_input_a_clear_error():
    blocked = np.zeros((3, 3), bool)
    blocked[:, 1] = True
    assert not theta_star(blocked, np.ones(9), (0.5, 0.5), (0, 2)).found
    with pytest.raises(ValueError, match="cost must be finite and >= 1"):
        theta_star(blocked, np.zeros(9), (0.5, 0.5), (0, 2))
    with pytest.raises(ValueError, match="start .* is not a valid position"):
        theta_star(blocked, np.ones(9), (1.5, 0.5), (0, 2))
    with pytest.raises(ValueError, match="goal .* is outside the map"):
        theta_star(blocked, np.ones(9), (0.5, 0.5), (5, 2))
    with pytest.raises(ValueError, match="weight must be"):
        theta_star(blocked, np.ones(9), (0.5, 0.5), (0, 2), weight=-1.0)


# ------------------------------------------------------------------------------ the walks

@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**31), st.floats(0.0, 0.5))
def test_segments_between_centres_are_decided_as_the_exact_raster_walk(seed, density):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(2, 9, size=2)
    blocked = rng.random((h, w)) < density
    flat = blocked.astype(np.uint8).ravel()
    (r0, r1), (c0, c1) = rng.integers(0, h, 2), rng.integers(0, w, 2)
    p, q = (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)
    want = raster.valid_exact(*p, *q, flat.tolist(), int(w), int(h))
    prefix = np.zeros(1, np.int32)
    assert _theta_kernel.segment_ok(*p, *q, flat, prefix, int(w), int(h), 0.0, True) == want
    if not blocked[r0, c0]:
        assert _theta_kernel.lattice_valid(*p, *q, flat, int(w)) == want


def test_moves_between_adjacent_centres_follow_the_raster_rules_on_every_3x3_pattern():
    for bits in range(1 << 9):
        blocked = np.array([(bits >> k) & 1 for k in range(9)], dtype=bool).reshape(3, 3)
        if blocked[1, 1]:
            continue
        flat = blocked.astype(np.uint8).ravel()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == dc == 0:
                    continue
                want = raster.motion_valid(1.5, 1.5, 1.5 + dc, 1.5 + dr, flat.tolist(), 3, 3)
                assert _theta_kernel.adjacent_ok(1, 1, 1 + dr, 1 + dc, flat, 3) == want


# ------------------------------------------------------------------------------ the planners

def test_registered_as_any_angle_planners_with_their_weights():
    assert resolve({"name": "theta-risk"})["weight"] == 1.0
    assert resolve({"name": "theta-srah"})["weight"] == 1.2
    with pytest.raises(ValueError, match="unknown key 'connectivity'"):
        resolve({"name": "theta-risk", "connectivity": 8})


def test_planner_cost_is_the_risk_field_integral_of_its_polyline():
    blocked, cost, start, goal = paper_map(4)
    for name in ("theta-risk", "theta-srah"):
        p = make_planner(name)
        p.reset(blocked.copy(), 0)
        path = p.plan(MapView(blocked.copy()), (start[1] + 0.5, start[0] + 0.5), goal)
        assert path.is_continuous
        assert abs(path.cost - breakpoint_integral(cost, path.points)) < 1e-9 * len(path.points) * 30


def test_trials_with_events_replan_and_follow_the_polyline_one_unit_per_step():
    planner = make_planner("theta-risk")
    replanned = 0
    for seed in range(30):
        world = random_world(15, 0.2, seed)
        r = run_trial(world, Dynamics(p_dyn=0.06), planner, seed)
        replanned += r.replans
        path = np.asarray(r.path)
        steps = np.hypot(*np.diff(path, axis=0).T)
        assert np.all(steps <= 1.0 + 1e-8)  # positions are stored to 1e-9
        assert r.plans == 1 + r.replans or r.failure in ("no_path_replan",)
        if r.success:
            assert math.isclose(r.distance, r.steps, abs_tol=1.0)
    assert replanned > 0


def test_planner_with_a_radius_returns_valid_disc_paths_after_map_changes():
    blocked, cost, start, goal = paper_map(7, 15, 0.1)
    p = make_planner("theta-risk", robot_radius=0.3)
    view = MapView(blocked.copy())
    p.reset(blocked.copy(), 0)
    s = (start[1] + 0.5, start[0] + 0.5)
    first = p.plan(view, s, goal)
    assert first is not None
    mid = tuple(int(v) for v in np.floor(first.points[len(first.points) // 2][::-1]))
    if mid not in (start, goal):
        view.blocked[mid] = True
        view.changes.append(mid)
    again = p.plan(view, s, goal)
    if again is not None:
        assert DiscFootprint(view.blocked, 0.3).path_valid(again.points)
        assert shapely_valid(view.blocked, np.asarray(again.points), 0.3)


def test_srah_plan_command_plans_with_theta_risk(capsys):
    import json

    from srah_ompl.cli import main

    assert main(["plan", "--random", "15,0.2,3", "--random-endpoints", "--planner",
                 "theta-risk", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    pts = np.asarray(out["path"])
    world = random_world(15, 0.2, 3)
    cost = 1.0 + grid.phi(world.blocked)
    assert out["objective"] == "risk" and out["failure"] is None
    assert abs(out["cost"] - breakpoint_integral(cost, pts)) <= 1e-6 * out["length"]
    assert shapely_valid(world.blocked, pts)
