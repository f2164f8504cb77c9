"""D* Lite: after any sequence of map changes and agent moves, the cost of a fresh search."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import grid
from grid.dstar_lite import DStarLite
from grid.inflation_cost import inflation_phi
from srah_ompl.base.planner import MapView, as_goal
from srah_ompl.planners.dstar_planner import DStarLitePlanner
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import run_trial
from srah_ompl.worlds.world import random_world

SQRT2 = math.sqrt(2.0)


def _check_path(plan, blocked, phi, start, goal, connectivity):
    """The path is a valid move sequence from start to goal and its cost is its own."""
    cells = plan.cells
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    cost = 0.0
    for (ur, uc), (vr, vc) in zip(cells[:-1], cells[1:]):
        dr, dc = abs(vr - ur), abs(vc - uc)
        assert not blocked[vr, vc] and (dr, dc) != (0, 0) and max(dr, dc) == 1
        if dr and dc:
            assert connectivity == 8 and not blocked[vr, uc] and not blocked[ur, vc]
        length = SQRT2 if dr and dc else 1.0
        cost += length * (1.0 + (phi[vr, vc] if phi is not None else 0.0))
    assert cost == pytest.approx(plan.cost, rel=1e-12, abs=1e-12)


@st.composite
def scenarios(draw):
    h = draw(st.integers(2, 9))
    w = draw(st.integers(2, 9))
    density = draw(st.sampled_from([0.0, 0.15, 0.3]))
    seed = draw(st.integers(0, 2**31 - 1))
    blocked = np.random.default_rng(seed).random((h, w)) < density
    cells = st.tuples(st.integers(0, h - 1), st.integers(0, w - 1))
    start = draw(cells)
    goal = draw(cells)
    blocked[start] = blocked[goal] = False
    # Each step: some cells to block (or free, with toggle), then move along the plan or not.
    steps = draw(st.lists(
        st.tuples(st.lists(cells, max_size=4), st.booleans(), st.integers(0, 3)),
        min_size=1, max_size=8,
    ))
    probes = draw(st.lists(cells, max_size=3))
    return blocked, start, goal, steps, probes


@settings(max_examples=200)
@given(scenarios(), st.sampled_from([4, 8]), st.booleans(), st.booleans())
def test_replans_cost_what_a_fresh_dijkstra_costs(case, connectivity, use_phi, toggle):
    blocked, start, goal, steps, probes = case
    blocked = blocked.copy()
    phi = grid.phi(blocked) if use_phi else None
    d = DStarLite(blocked, goal, phi=phi, connectivity=connectivity)
    for changes, move, k in steps:
        plan = d.plan(start)
        ref = grid.dijkstra(blocked, start, goal, phi=phi, connectivity=connectivity)
        assert plan.found == ref.found
        if ref.found:
            assert plan.cost == pytest.approx(ref.cost, abs=1e-9)
            _check_path(plan, blocked, phi, start, goal, connectivity)
            if move and len(plan.cells) > 1:  # the agent walks up to k + 1 steps of the plan
                start = tuple(int(v) for v in plan.cells[min(k + 1, len(plan.cells) - 1)])
        changed = []
        for c in changes:
            if c in (start, goal):
                continue
            if toggle or not blocked[c]:
                blocked[c] = not blocked[c]
                changed.append(c)
        if use_phi:
            phi = grid.phi(blocked)  # a fresh phi: update() must find what changed itself
        d.update(changed, blocked, phi)
    # The start may also jump anywhere (km covers any move): every free cell plans right.
    for cell in [start] + probes:
        if blocked[cell]:
            continue
        plan = d.plan(cell)
        ref = grid.dijkstra(blocked, cell, goal, phi=phi, connectivity=connectivity)
        assert plan.found == ref.found
        if ref.found:
            assert plan.cost == pytest.approx(ref.cost, abs=1e-9)


@settings(max_examples=40)
@given(scenarios(), st.sampled_from([4, 8]))
def test_replans_with_the_inflation_risk(case, connectivity):
    blocked, start, goal, steps, _ = case
    blocked = blocked.copy()
    params = dict(inscribed_radius=1.0, inflation_radius=2.5, cost_scaling_factor=0.7)
    risk = inflation_phi(blocked, **params)
    d = DStarLite(blocked, goal, phi=risk, connectivity=connectivity)
    for changes, _, _ in steps:
        changed = [c for c in changes if c not in (start, goal) and not blocked[c]]
        for c in changed:
            blocked[c] = True
        risk = inflation_phi(blocked, **params)
        d.update(changed, blocked, risk, phi_radius=2)
        plan = d.plan(start)
        ref = grid.dijkstra(blocked, start, goal, phi=risk, connectivity=connectivity)
        assert plan.found == ref.found
        if ref.found:
            assert plan.cost == pytest.approx(ref.cost, abs=1e-9)


def test_phi_change_two_cells_from_the_new_obstacle():
    """Blocking (2, 0) raises phi of (3, 1); the move from (3, 2) into it, two cells from the
    obstacle, must be repriced (found by a seeded random search; a regression test)."""
    rows = [".#.", "...", "...", "##.", "#.."]  # top row first
    blocked = np.array([[ch == "#" for ch in row] for row in rows[::-1]])
    start, goal = (3, 2), (2, 1)
    d = DStarLite(blocked, goal, phi=grid.phi(blocked), connectivity=8)
    d.plan(start)
    blocked[2, 0] = True
    phi = grid.phi(blocked)
    d.update([(2, 0)], blocked, phi)
    ref = grid.dijkstra(blocked, start, goal, phi=phi, connectivity=8)
    assert d.plan(start).cost == pytest.approx(ref.cost)


def test_keys_that_tie_exactly_stay_tied():
    """Two keys that are equal sums of move costs added in different orders must compare
    equal, or the tie-break on the second key is lost and the search stops early with a
    wrong cost (a regression test, found by a seeded random search)."""
    rows = [".......#", "###..###", "....##..", ".#...##.", ".....##.", ".......#", "....#..."]
    blocked = np.array([[ch == "#" for ch in row] for row in rows])  # row 0 first here
    goal = (2, 3)
    phi = grid.phi(blocked)
    d = DStarLite(blocked, goal, phi=phi, connectivity=8)
    d.plan((6, 6))
    for changed, start in (([(4, 7)], (6, 5)), ([(4, 5), (3, 4)], (5, 5))):
        for c in changed:
            blocked[c] = not blocked[c]
        phi = grid.phi(blocked)
        d.update(changed, blocked, phi)
        ref = grid.dijkstra(blocked, start, goal, phi=phi, connectivity=8)
        assert d.plan(start).cost == pytest.approx(ref.cost, abs=1e-9)


def test_no_path_then_a_path_again():
    blocked = np.zeros((3, 5), bool)
    d = DStarLite(blocked, (1, 4), connectivity=8)
    assert d.plan((1, 0)).cost == 4.0
    blocked[:, 2] = True
    d.update([(0, 2), (1, 2), (2, 2)], blocked)
    plan = d.plan((1, 0))
    assert not plan.found and plan.cost == math.inf and plan.cells is None
    blocked[2, 2] = False
    d.update([(2, 2)], blocked)
    assert d.plan((1, 0)).cost == pytest.approx(grid.dijkstra(blocked, (1, 0), (1, 4), connectivity=8).cost)


def test_no_corner_cutting():
    blocked = np.zeros((2, 2), bool)
    blocked[0, 1] = True
    d = DStarLite(blocked, (1, 1), connectivity=8)
    assert d.plan((0, 0)).cost == 2.0  # not the diagonal past the blocked corner


def test_start_at_goal_and_invalid_arguments():
    blocked = np.zeros((3, 3), bool)
    blocked[0, 2] = True
    d = DStarLite(blocked, (1, 1))
    plan = d.plan((1, 1))
    assert plan.cost == 0.0 and plan.cells.tolist() == [[1, 1]]
    with pytest.raises(ValueError, match="start \\(0, 2\\) is blocked"):
        d.plan((0, 2))
    with pytest.raises(ValueError, match="outside"):
        d.plan((3, 0))
    with pytest.raises(ValueError, match="goal \\(0, 2\\) is blocked"):
        DStarLite(blocked, (0, 2))
    with pytest.raises(ValueError, match="connectivity"):
        DStarLite(blocked, (1, 1), connectivity=6)
    with pytest.raises(ValueError, match="phi"):
        DStarLite(blocked, (1, 1), phi=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="pass the updated phi"):
        DStarLite(blocked, (1, 1), phi=grid.phi(blocked)).update([(0, 0)], blocked)
    for bad, kind in (("2", TypeError), (True, TypeError), (math.inf, ValueError),
                      (-1.0, ValueError)):
        with pytest.raises(kind, match="^max_phi must be finite and >= 0"):
            DStarLite(blocked, (1, 1), max_phi=bad)
    with pytest.raises(ValueError, match="^probe_cells must be >= 1, got 0"):
        DStarLite(blocked, (1, 1), probe_cells=0)


@pytest.mark.parametrize("connectivity", [4, 8])
def test_replans_expand_less_than_fresh_searches(connectivity):
    """Obstacles appear around the agent, one on its next step, as the agent walks."""
    rng = np.random.default_rng(5)
    blocked = rng.random((64, 64)) < 0.2
    start, goal = (0, 0), (63, 63)
    blocked[start] = blocked[goal] = False
    d = DStarLite(blocked, goal, connectivity=connectivity)
    plan = d.plan(start)
    incremental = fresh = events = 0
    for _ in range(30):
        if not plan.found or len(plan.cells) < 4:
            break
        here, ahead = (tuple(int(v) for v in plan.cells[i]) for i in (2, 3))
        if ahead == goal:
            break
        r, c = here
        around = [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
                  if 0 <= r + dr < 64 and 0 <= c + dc < 64 and (dr, dc) != (0, 0)
                  and not blocked[r + dr, c + dc] and (r + dr, c + dc) not in (goal, ahead)]
        for extra in (2, 1, 0):  # as many cells as still leave a way to the goal
            changed = [ahead] + around[:extra]
            trial = blocked.copy()
            trial[tuple(np.transpose(changed))] = True
            if grid.astar(trial, here, goal, connectivity=connectivity).found:
                break
        else:  # any obstacle on the next step walls the agent in: it walks on
            plan = d.plan(here)
            continue
        blocked = trial
        d.update(changed, blocked)
        plan = d.plan(here)
        ref = DStarLite(blocked, goal, connectivity=connectivity).plan(here)
        assert plan.cost == pytest.approx(ref.cost)
        incremental += plan.expanded
        fresh += ref.expanded
        events += 1
    assert events >= 10 and 1.2 * incremental < fresh


# ----------------------------------------------------------------- the engine's planner


class _Checked(DStarLitePlanner):
    """Checks every plan of a trial against a fresh Dijkstra on the planner's view."""

    def plan(self, view, start, goal):
        path = super().plan(view, start, goal)
        cell = (int(start[1]), int(start[0]))
        phi = grid.phi(view.blocked) if self.risk == "phi" else None
        ref = grid.dijkstra(view.blocked, cell, as_goal(goal).cell, phi=phi,
                            connectivity=self.connectivity)
        assert (path is not None) == ref.found
        if path is not None:
            assert path.cost == pytest.approx(ref.cost, abs=1e-9)
        self.calls = getattr(self, "calls", 0) + 1
        return path


class _CheckedInflation(DStarLitePlanner):
    """Checks the incrementally kept inflation risk and every plan's cost."""

    def plan(self, view, start, goal):
        path = super().plan(view, start, goal)
        risk = inflation_phi(view.blocked, inscribed_radius=0.5, inflation_radius=2.0)
        assert np.array_equal(self._risk, risk)
        cell = (int(start[1]), int(start[0]))
        ref = grid.dijkstra(view.blocked, cell, as_goal(goal).cell, phi=risk, connectivity=8)
        assert (path is not None) == ref.found
        if path is not None:
            assert path.cost == pytest.approx(ref.cost, abs=1e-9)
        self.calls = getattr(self, "calls", 0) + 1
        return path


def test_planner_with_the_inflation_risk_in_trials():
    planner = _CheckedInflation("dstar-lite-srah", connectivity=8, risk="inflation",
                                inscribed_radius=0.5, inflation_radius=2.0)
    replans = 0
    for seed in range(15):
        replans += run_trial(random_world(15, 0.2, seed), Dynamics(p_dyn=0.06), planner, seed).replans
    assert replans > 5


@pytest.mark.parametrize("name", ["dstar-lite", "dstar-lite-srah"])
@pytest.mark.parametrize("connectivity", [4, 8])
def test_planner_in_trials_with_dynamic_obstacles(name, connectivity):
    planner = _Checked(name, connectivity=connectivity)
    replans = 0
    for seed in range(25):
        world = random_world(15, 0.2, seed)
        r = run_trial(world, Dynamics(p_dyn=0.06), planner, seed)
        replans += r.replans
    assert replans > 10 and planner.calls > 25


def test_planner_without_events_walks_the_optimal_path():
    world = random_world(15, 0.1, 3)
    r = run_trial(world, Dynamics(p_dyn=0.0), DStarLitePlanner("dstar-lite"), 3)
    ref = grid.astar(world.blocked, world.start_cell, world.goal_cell)
    assert r.success and r.steps == ref.cost and r.replans == 0


def test_planner_reset_starts_a_new_search():
    p = DStarLitePlanner("dstar-lite-srah", connectivity=8)
    a = np.zeros((5, 5), bool)
    view = MapView(a.copy())
    p.reset(a, 0)
    assert p.plan(view, (0.5, 0.5), (4, 4)).cost == pytest.approx(4 * SQRT2)
    b = np.zeros((5, 5), bool)
    b[2, :4] = True
    p.reset(b, 1)
    fresh = p.plan(MapView(b.copy()), (0.5, 0.5), (4, 4))
    ref = grid.dijkstra(b, (0, 0), (4, 4), phi=grid.phi(b), connectivity=8)
    assert fresh.cost == pytest.approx(ref.cost)
    with pytest.raises(ValueError, match="unknown planner name"):
        DStarLitePlanner("dstar")
