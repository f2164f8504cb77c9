"""Our risk model and the upper bound in the trial engine: the shut-in planner plans what
weighted A* plans on the shut-in raster, OMPL optimises the same raster, and the clairvoyant
planner's verdicts agree with a brute force over trajectories."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import path_exists, small_scenario

import grid
from grid.shut_in import shut_in_risk
from srah_ompl.analysis.ours import ours_document, ours_markdown
from srah_ompl.base.planner import MapView
from srah_ompl.planners.registry import make_planner
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.scenario import ScenarioError
from srah_ompl.experiments.store import ResultStore
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import run_trial
from srah_ompl.worlds.world import World, random_world


@pytest.mark.parametrize("seed", range(5))
def test_the_shut_in_planner_is_weighted_astar_on_the_shut_in_raster(seed):
    w = random_world(15, 0.2, 1_000_000 + seed)
    path = make_planner("shut-in").plan(MapView(w.blocked.copy()), w.start_raster, w.goal_cell)
    ref = grid.astar(w.blocked, w.start_cell, w.goal_cell, weight=1.2,
                     phi=shut_in_risk(w.blocked, w.goal_cell))
    assert (path is None) == (not ref.found)
    if path is not None:
        assert path.cells.tolist() == ref.cells.tolist() and path.cost == pytest.approx(ref.cost)


def test_ompl_plans_under_the_same_shut_in_raster():
    w = random_world(15, 0.2, 1_000_007)
    p = make_planner("rrtstar", risk="shut-in", budget=300)
    p.reset(w.blocked.copy(), 1)
    path = p.plan(MapView(w.blocked.copy()), w.start_raster, w.goal_region)
    assert p.label == "rrtstar-risk-shut-in"
    assert np.array_equal(p._field.phi, shut_in_risk(w.blocked, w.goal_cell))
    assert path is None or path.cost == pytest.approx(p._field.path_cost(path.points))


def _brute_force(blocked, start, goal, hits, t_max):
    """Whether any sequence of 4-moves reaches the goal, by enumeration (tiny maps only)."""
    moves = ((1, 0), (0, 1), (-1, 0), (0, -1))
    h, w = blocked.shape
    for n in range(1, t_max + 1):
        for seq in itertools.product(moves, repeat=n):
            cur, cell, ok = blocked.copy(), start, True
            for t, (dr, dc) in enumerate(seq):
                for c in hits(t, cell):
                    cur[c] = True
                nxt = (cell[0] + dr, cell[1] + dc)
                if not (0 <= nxt[0] < h and 0 <= nxt[1] < w) or cur[nxt]:
                    ok = False
                    break
                cell = nxt
                if cell == goal:
                    return True
            if ok and cell == goal:
                return True
    return False


@pytest.mark.parametrize("seed", range(12))
def test_the_clairvoyant_planner_succeeds_exactly_where_some_trajectory_does(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((3, 4)) < 0.2
    blocked[0, 0] = blocked[2, 3] = False
    world = World.from_cells(blocked, (0, 0), (2, 3))
    dyn = Dynamics(p_dyn=0.35)
    planner = make_planner("clairvoyant")
    r = run_trial(world, dyn, planner, seed, t_max=7)
    hits = planner._hits((2, 3), blocked.shape)
    assert r.success == _brute_force(blocked, (0, 0), (2, 3), hits, 7)
    assert r.replans == 0
    if not r.success:
        assert r.failure == "no_path_start"
    if not path_exists(blocked, (0, 0), (2, 3)):
        assert not r.success


def test_no_online_planner_beats_the_clairvoyant_one():
    for seed in range(9_000_000, 9_000_040):
        w = random_world(15, 0.2, seed)
        oracle = run_trial(w, Dynamics(p_dyn=0.06), make_planner("clairvoyant"), seed)
        for name in ("srah", "shut-in"):
            if run_trial(w, Dynamics(p_dyn=0.06), make_planner(name), seed).success:
                assert oracle.success, (seed, name)


def test_the_clairvoyant_planner_refuses_transient_obstacles():
    with pytest.raises(ScenarioError, match="clairvoyant planner needs persistent obstacles"):
        small_scenario(dynamics={"persistent": False}, planners=[{"name": "clairvoyant"}])


def test_the_evaluation_text_comes_from_the_stored_trials(tmp_path):
    heldout = small_scenario(name="shut-in-heldout", trials=12, replications=2,
                             independent_maps=True, seed=9_000_000,
                             planners=[{"name": "srah"}, {"name": "shut-in"}, {"name": "bfs"}])
    ceiling = small_scenario(name="shut-in-ceiling", trials=12, seed=9_000_000,
                             planners=[{"name": "srah"}, {"name": "shut-in"}, {"name": "bfs"},
                                       {"name": "clairvoyant"}])
    with ResultStore(tmp_path / "results.sqlite") as store:
        for s in (heldout, ceiling):
            run_scenario(s, store, workers=1)
        doc = ours_document(store)
    assert doc["heldout"]["planners"]["shut-in"]["n"] == 24 and doc["heldout"]["streams"] == 2
    text = ours_markdown(doc)
    assert "24 paired trials" in text and "clairvoyant" in text
    assert doc["ceiling"]["lower"] <= doc["ceiling"]["upper"] <= doc["ceiling"]["solvable"]
