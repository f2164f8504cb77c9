"""OMPL planners behind the Planner interface: valid paths, exact costs, determinism, PRM*."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import run_isolated
from ompl import base as ob

from grid.phi import phi
from srah_ompl.base import raster
from srah_ompl.base.budget import Budget
from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.base.planner import MapView
from srah_ompl.planners.registry import PLANNERS as REGISTRY
from srah_ompl.planners.ompl.objective import RiskField, make_objective
from srah_ompl.planners.ompl.planners import OmplPlanner, new_planner, plan_points
from srah_ompl.planners.ompl.query import derive_seed
from srah_ompl.planners.ompl.roadmap import Roadmap

PLANNERS = [name for name, s in REGISTRY.items() if s.continuous]
from srah_ompl.planners.ompl.space import RasterSpace

#: Small budgets: the tests check correctness, not quality.
BUDGETS = {"rrtstar": 400, "informed_rrtstar": 400, "bitstar": 1000, "fmt": 600, "prmstar": 600,
           "rrtconnect": 400}


def paper_map(seed, n=12, rho=0.2):
    rng = np.random.default_rng(seed)
    blocked = rng.random((n, n)) < rho
    blocked[0, 0] = blocked[n - 1, n - 1] = False
    return blocked


def _check_path(path, blocked, start, goal_cell, objective, weight=1.0):
    pts = path.points
    assert pts.shape[1] == 2 and len(pts) >= 2
    assert tuple(pts[0]) == tuple(start)
    assert tuple(pts[-1]) == (goal_cell[1] + 0.5, goal_cell[0] + 0.5)
    assert raster.path_valid(blocked, pts)  # the exact validator, on the array itself
    length = raster.path_length(pts)
    assert path.cost >= length * (1 - 1e-12)
    if objective == "risk":
        expected = raster.path_cost(raster.cost_grid(phi(blocked), weight), pts)
    else:
        expected = length
    assert path.cost == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("name", PLANNERS)
@pytest.mark.parametrize("objective", ["risk", "length"])
def test_paths_are_valid_and_costed_exactly(name, objective):
    solved = 0
    for seed in (1, 2):
        blocked = paper_map(seed)
        planner = OmplPlanner(name, objective, budget=BUDGETS[name])
        assert planner.label == f"{name}-{objective}"
        planner.reset(blocked, seed)
        path = planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (11, 11))
        if path is not None:
            solved += 1
            _check_path(path, blocked, (0.5, 0.5), (11, 11), objective)
    assert solved >= 1


@pytest.mark.parametrize("name", PLANNERS)
def test_same_seed_and_iterations_give_the_same_path(name):
    blocked = paper_map(5)
    paths = []
    for _ in range(2):
        planner = OmplPlanner(name, "risk", budget=BUDGETS[name])
        planner.reset(blocked, 42)
        path = planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (11, 11))
        paths.append(None if path is None else path.points)
    assert paths[0] is not None
    np.testing.assert_array_equal(paths[0], paths[1])


@pytest.mark.parametrize("objective", ["risk", "length"])
def test_informed_rrtstar_prunes_only_under_the_length_objective(objective):
    """RRT*'s pruning bounds the cost-to-come by motionCost(start, x), a lower bound of the
    length but not of J; informed sampling (the length ellipse) is sound for both."""
    space = RasterSpace(np.zeros((5, 5), bool))
    planner = new_planner("informed_rrtstar", objective, space.si, Budget("iterations", 10))
    assert planner.getInformedSampling()
    assert planner.getTreePruning() == (objective == "length")


def test_risk_objective_cost_to_go_is_a_lower_bound():
    """The Euclidean cost-to-go under-estimates the exact cost of every path to the goal."""
    blocked = paper_map(4)
    space, field = RasterSpace(blocked), RiskField(blocked)
    obj = make_objective("risk", space.si, field)
    goal = ob.GoalState(space.si)
    goal.setState(space.make_state(11.5, 11.5))
    assert obj.hasCostToGoHeuristic()
    rng = np.random.default_rng(0)
    for _ in range(50):
        a, b = rng.uniform(0, 12, 2), rng.uniform(0, 12, 2)
        pts = np.array([a, b, (11.5, 11.5)])
        h = obj.costToGo(space.make_state(*a), goal).value()
        assert h == pytest.approx(math.dist(a, (11.5, 11.5)))
        assert h <= field.path_cost(pts) + 1e-12


def test_replan_sees_new_obstacles():
    blocked = np.zeros((10, 10), bool)
    view = MapView(blocked=blocked.copy())
    planner = OmplPlanner("rrtstar", "length", budget=600)
    planner.reset(view.blocked, 3)
    first = planner.plan(view, (0.5, 0.5), (9, 9))
    assert first is not None
    # Wall off the middle except a gap in the top-left corner, reported through the log.
    for c in range(0, 9):
        view.blocked[5, c] = True
        view.changes.append((5, c))
    second = planner.plan(view, (0.5, 0.5), (9, 9))
    assert second is not None
    _check_path(second, view.blocked, (0.5, 0.5), (9, 9), "length")
    assert raster.path_length(second.points) > raster.path_length(first.points)


def test_start_in_goal_cell_and_blocked_start():
    blocked = np.zeros((4, 4), bool)
    planner = OmplPlanner("rrtstar", "risk", budget=50)
    planner.reset(blocked, 0)
    path = planner.plan(MapView(blocked=blocked.copy()), (3.2, 3.9), (3, 3))
    assert path is not None and len(path.points) == 2
    blocked[0, 0] = True
    planner.reset(blocked, 0)
    assert planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (3, 3)) is None


def test_unreachable_goal_returns_none():
    blocked = np.zeros((6, 6), bool)
    blocked[3, :] = True
    for name in ("rrtstar", "bitstar", "fmt", "prmstar", "rrtconnect"):
        planner = OmplPlanner(name, "risk", budget=200)
        planner.reset(blocked, 0)
        assert planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (5, 5)) is None


def _risk_band_map():
    """A checkerboard block in the middle of the map: hugging it is short but risky."""
    blocked = np.zeros((14, 14), bool)
    for r in range(4, 10):
        for c in range(4, 10):
            blocked[r, c] = (r + c) % 2 == 0
    return blocked


def test_risk_paths_are_less_risky_than_length_paths():
    blocked = _risk_band_map()
    field = RiskField(blocked)
    risk, length = [], []
    for seed in (1, 2, 3):
        for objective, out in (("risk", risk), ("length", length)):
            planner = OmplPlanner("rrtstar", objective, budget=1500)
            planner.reset(blocked, seed)
            path = planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (13, 13))
            assert path is not None
            out.append((field.path_risk(path.points), raster.path_length(path.points)))
    assert np.mean([r for r, _ in risk]) < np.mean([r for r, _ in length])
    assert np.mean([ln for _, ln in length]) <= np.mean([ln for _, ln in risk])


def test_roadmap_reuse_without_changes_equals_rebuild():
    blocked = paper_map(7)
    view = MapView(blocked=blocked.copy())
    reuse = OmplPlanner("prmstar", "risk", budget=800, reuse_roadmap=True)
    reuse.reset(blocked, 9)
    a = reuse.plan(view, (0.5, 0.5), (11, 11))
    b = reuse.plan(view, (0.5, 0.5), (11, 11))
    rebuild = OmplPlanner("prmstar", "risk", budget=800, reuse_roadmap=False)
    rebuild.reset(blocked, 9)
    c = rebuild.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (11, 11))
    assert a is not None
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.points, c.points)
    assert a.cost == b.cost == c.cost


def test_roadmap_drops_edges_through_new_obstacles():
    blocked = paper_map(8)
    space, field = RasterSpace(blocked), RiskField(blocked)
    roadmap = Roadmap(space, field, "risk", derive_seed(1))
    out = roadmap.plan((0.5, 0.5), (11.5, 11.5), Budget("iterations", 800))
    assert out.points is not None
    # Block an interior cell of the found path and update everything.
    live = blocked.copy()
    mid = out.points[len(out.points) // 2]
    cell = raster.cell_of(mid[0], mid[1], 12, 12)
    if cell in ((0, 0), (11, 11)):
        pytest.skip("path midpoint in an end cell")
    live[cell] = True
    space.apply_changes(live, [cell])
    field.apply_changes(live, [cell])
    checked = roadmap.apply_changes([cell])
    assert checked > 0
    a, b = roadmap.xy[roadmap.edges[:, 0]], roadmap.xy[roadmap.edges[:, 1]]
    for e in range(len(roadmap.edges)):  # every kept edge is valid on the new map
        assert roadmap.edge_ok[e] == raster.segment_valid(live, tuple(a[e]), tuple(b[e]))
    again = roadmap.plan((0.5, 0.5), (11.5, 11.5), Budget("iterations", 800))
    if again.points is not None:
        assert raster.path_valid(live, again.points)


def _plan_isolated(name: str, budget: int, map_seed: int, plan_seed: int, plans: int = 1):
    """Plan ``plans`` times on a 15 x 15 paper map in a fresh interpreter (under a timeout):
    whether the last plan found a path."""
    out = run_isolated(f"""
        import numpy as np
        from srah_ompl.planners.ompl.planners import OmplPlanner
        from srah_ompl.base.planner import MapView
        rng = np.random.default_rng({map_seed})
        b = rng.random((15, 15)) < 0.2; b[0, 0] = b[14, 14] = False
        p = OmplPlanner("{name}", "risk", budget={budget})
        p.reset(b, {plan_seed})
        for _ in range({plans}):
            path = p.plan(MapView(blocked=b.copy()), (0.5, 0.5), (14, 14))
        print("done", path is not None)
    """)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[0] == "done"
    return out.stdout.split()[1] == "True"


def test_prmstar_with_risk_objective_completes_under_a_timeout():
    _plan_isolated("prmstar", 2000, map_seed=0, plan_seed=1, plans=3)


@pytest.mark.parametrize("objective", ["risk", "length"])
def test_bitstar_runs_without_graph_pruning(objective):
    space = RasterSpace(np.zeros((5, 5), bool))
    assert not new_planner("bitstar", objective, space.si, Budget("iterations", 10)).getPruning()


def test_bitstar_case_that_crashed_with_pruning_completes():
    """With graph pruning on, this query segfaulted in BITstar::bestPathFromGoalToStart."""
    assert _plan_isolated("bitstar", 3000, map_seed=224, plan_seed=224)


def test_plan_points_api():
    blocked = paper_map(3)
    pts, cost, ms = plan_points(blocked, (0.5, 0.5), (11.5, 11.5), planner="rrtstar",
                                objective="risk", budget=400, seed=4)
    assert pts is not None and ms > 0
    assert cost == pytest.approx(raster.path_cost(raster.cost_grid(phi(blocked)), pts))
    pts2, cost2, _ = plan_points(blocked, (0.5, 0.5), (11.5, 11.5), planner="rrtstar",
                                 objective="risk", budget=400, seed=4)
    np.testing.assert_array_equal(pts, pts2)
    pts3, cost3, _ = plan_points(blocked, (0.5, 0.5), (11.5, 11.5), planner="rrtstar",
                                 objective="risk", budget=400, seed=4, simplify=True)
    assert pts3 is not None and raster.path_valid(blocked, pts3) and cost3 <= cost + 1e-9
    none, inf, _ = plan_points(np.ones((3, 3), bool), (0.5, 0.5), (2.5, 2.5), budget=50)
    assert none is None and math.isinf(inf)


def test_budget_and_seed_helpers():
    assert Budget.parse(300) == Budget("iterations", 300)
    assert Budget.parse(0.5) == Budget("seconds", 0.5)
    assert Budget.parse("2000it") == Budget("iterations", 2000)
    assert Budget.parse("1.5s") == Budget("seconds", 1.5)
    for bad in ("fast", -1, 0, True):
        with pytest.raises(ValueError):
            Budget.parse(bad)
    seeds = {derive_seed(s, i) for s in range(20) for i in range(20)}
    assert len(seeds) == 400 and all(1 <= s < 2**31 for s in seeds)
    with pytest.raises(ValueError):
        OmplPlanner("aitstar")
    with pytest.raises(ValueError):
        OmplPlanner("rrtstar", objective="clearance")


def test_seconds_budget_and_robot_radius():
    blocked = paper_map(2)
    planner = OmplPlanner("rrtstar", "risk", budget="0.2s", robot_radius=0.2)
    planner.reset(blocked, 1)
    path = planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (11, 11))
    if path is not None:
        assert DiscFootprint(blocked, 0.2).path_valid(path.points)
