"""The trial engine: events, the replan trigger, movement, failure reasons and metrics."""

import numpy as np
import pytest
from conftest import path_exists
from hypothesis import given, settings
from hypothesis import strategies as st

import grid
from srah_ompl.base.planner import PlannedPath, Planner
from srah_ompl.planners.registry import make_planner, validate_planner_entry
from srah_ompl.sim.dynamics import Dynamics, spawn_events
from srah_ompl.sim.engine import run_trial
from srah_ompl.sim.events import event_u
from srah_ompl.worlds.world import World, random_world


def planner(name, **kw):
    return make_planner(validate_planner_entry({"name": name, **kw}))


class Replay(Planner):
    """Follows a fixed list of cells and never replans."""

    name = label = "replay"
    replans = False

    def __init__(self, cells):
        self.cells = np.asarray(cells)

    def plan(self, view, start, goal):
        return PlannedPath(cells=self.cells)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([0.1, 0.2, 0.3]))
def test_static_maps_complete_planners_succeed_together(seed, density):
    world = random_world(12, density, seed)
    exists = path_exists(world.blocked, world.start_cell, world.goal_cell)
    for name in ("bfs", "srah", "greedy", "astar-risk"):
        r = run_trial(world, Dynamics(p_dyn=0.0), planner(name), seed)
        assert r.success == exists, name
        assert r.replans == 0
        assert r.failure == (None if exists else "no_path_start")


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_common_random_numbers_identical_moves_see_identical_events(seed):
    world = random_world(15, 0.2, seed)
    dyn = Dynamics(p_dyn=0.2)
    first = run_trial(world, dyn, planner("bfs"), seed)
    cells = [(int(y - 0.5), int(x - 0.5)) for x, y in first.path]
    if len(cells) < 2:
        return
    # a planner that makes the same moves without planning sees the same obstacles appear
    replay = run_trial(world, dyn, Replay(cells), seed)
    n = min(len(replay.path), len(first.path))
    assert replay.path[:n] == first.path[:n]
    # up to the step where either trial ended, both saw exactly the same obstacles appear
    last = min(first.steps, replay.steps)
    assert [e for e in first.events if e[0] <= last] == [e for e in replay.events if e[0] <= last]


def test_events_follow_the_field_in_the_eight_neighbourhood():
    blocked = np.zeros((5, 5), bool)
    dyn = Dynamics(p_dyn=0.5)
    hits = spawn_events(dyn, 7, 3, blocked, (2, 2), goal=(4, 4))
    expected = [(2 + dr, 2 + dc) for dr, dc in
                ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))
                if event_u(7, 3, 2 + dr, 2 + dc) < 0.5]
    assert hits == expected
    four = spawn_events(Dynamics(p_dyn=0.5, neighbourhood=4), 7, 3, blocked, (2, 2), (4, 4))
    assert four == [c for c in expected if abs(c[0] - 2) + abs(c[1] - 2) == 1]


def test_goal_is_exempt_by_default_and_can_be_hit_when_allowed():
    blocked = np.zeros((3, 3), bool)
    assert (2, 2) not in spawn_events(Dynamics(p_dyn=1.0), 0, 0, blocked, (1, 1), (2, 2))
    assert (2, 2) in spawn_events(Dynamics(p_dyn=1.0, goal_exempt=False), 0, 0, blocked, (1, 1), (2, 2))


def test_blocked_next_step_fails_a_planner_that_does_not_replan():
    world = World.from_cells(np.zeros((1, 6), bool), (0, 0), (0, 5))
    r = run_trial(world, Dynamics(p_dyn=1.0, goal_exempt=True), planner("greedy"), 0)
    assert (r.success, r.failure, r.steps) == (False, "blocked", 0)


def test_replanning_planner_replans_and_reports_no_path_in_a_corridor():
    world = World.from_cells(np.zeros((1, 6), bool), (0, 0), (0, 5))
    r = run_trial(world, Dynamics(p_dyn=1.0), planner("bfs"), 0)
    assert (r.success, r.failure, r.replans, r.plans) == (False, "no_path_replan", 1, 2)


def test_transient_obstacles_vanish_and_persistent_ones_stay():
    world = World.from_cells(np.zeros((3, 8), bool), (1, 0), (1, 7))
    persistent = run_trial(world, Dynamics(p_dyn=0.3), planner("bfs"), 5)
    transient = run_trial(world, Dynamics(p_dyn=0.3, persistent=False), planner("bfs"), 5)
    assert persistent.events and transient.events
    assert transient.success


def test_timeout_is_kept_apart_from_no_path():
    world = random_world(15, 0.0, 1)
    r = run_trial(world, Dynamics(p_dyn=0.0), planner("bfs"), 1, t_max=10)
    assert (r.success, r.failure, r.steps) == (False, "timeout", 10)


def test_metrics_of_a_free_map_trial():
    world = random_world(15, 0.0, 1)
    r = run_trial(world, Dynamics(p_dyn=0.0), planner("srah"), 1)
    assert r.success and r.steps == 28 and r.distance == 28.0
    assert r.risk_exposure == 0.0 and r.plans == 1 and r.plan_time_ms > 0
    assert r.path[0] == [0.5, 0.5] and r.path[-1] == [14.5, 14.5]


def test_risk_exposure_sums_phi_of_occupied_cells():
    blocked = np.zeros((3, 6), bool)
    blocked[0, :] = True
    blocked[2, :] = True
    world = World.from_cells(blocked, (1, 0), (1, 5))
    r = run_trial(world, Dynamics(p_dyn=0.0), planner("bfs"), 0)
    phi = grid.phi(blocked)
    assert r.risk_exposure == pytest.approx(sum(phi[1, c] for c in range(6)))


def test_risk_integral_of_a_grid_walk_is_half_of_each_end_cell_per_move():
    world = random_world(15, 0.2, 4)
    r = run_trial(world, Dynamics(p_dyn=0.0), planner("srah"), 4)
    phi = grid.phi(world.blocked)
    cells = [(int(y - 0.5), int(x - 0.5)) for x, y in r.path]
    expected = sum(0.5 * (phi[a] + phi[b]) for a, b in zip(cells, cells[1:]))
    assert r.success and r.risk_integral == pytest.approx(expected, abs=1e-9)
    assert 0.5 <= r.min_clearance <= 5.0  # a path through cell centres keeps half a cell


class Polyline(Planner):
    """A continuous planner that returns fixed waypoints and never replans."""

    name = label = "polyline"
    replans = False

    def __init__(self, points):
        self.points = np.asarray(points, dtype=float)

    def plan(self, view, start, goal):
        return PlannedPath(points=self.points)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_continuous_and_grid_agents_in_the_same_cell_see_the_same_events(seed):
    world = random_world(15, 0.2, seed)
    dyn = Dynamics(p_dyn=0.15)
    cells = grid.bfs(world.blocked, world.start_cell, world.goal_cell).cells
    if cells is None:
        return
    on_grid = run_trial(world, dyn, Replay(cells), seed)
    continuous = run_trial(world, dyn, Polyline(cells[:, ::-1] + 0.5), seed)
    # one unit of arc per step along cell centres: the same cell at the same time
    assert continuous.path == on_grid.path
    assert continuous.events == on_grid.events
    assert (continuous.success, continuous.failure, continuous.steps) == \
        (on_grid.success, on_grid.failure, on_grid.steps)
    assert continuous.risk_integral == pytest.approx(on_grid.risk_integral)


def test_continuous_agent_moves_one_unit_of_arc_per_step_and_less_on_the_last():
    world = World.from_cells(np.zeros((1, 5), bool), (0, 0), (0, 4))
    r = run_trial(world, Dynamics(p_dyn=0.0), Polyline([(0.5, 0.5), (2.5, 0.5), (4.0, 0.5)]), 0)
    assert r.success and r.steps == 4 and r.distance == pytest.approx(3.5)
    assert r.path == [[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [3.5, 0.5], [4.0, 0.5]]


def test_a_trial_succeeds_as_soon_as_the_agent_enters_the_goal_cell():
    world = World.from_cells(np.zeros((3, 5), bool), (0, 0), (2, 4))
    r = run_trial(world, Dynamics(p_dyn=0.0), Polyline([(0.5, 0.5), (4.5, 2.5)]), 0)
    assert r.success and r.steps == 4 and r.distance == pytest.approx(4.0)
