"""The shut-in hazard over risk cells: against the reference implementation on the subsampled
maps with a goal snapped by networkx, bit-identical to today's field on one-cell risk cells,
its incremental update against the full field after random events, and the OMPL objective's
exact integral over it."""

from __future__ import annotations


import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import dense_segment_integral

from grid.shut_in import shut_in_risk, update_shut_in_risk
from grid.shut_in_lattice import (
    lattice_goals,
    shut_in_lattice_probability,
    shut_in_lattice_risk,
    update_shut_in_lattice_risk,
)
from grid.shut_in_reference import shut_in_probability_reference
from srah_ompl.base.footprint import centre_blocked
from srah_ompl.planners.registry import resolve
from srah_ompl.base.risk import RiskField, RiskModel, risk_model_of
from srah_ompl.worlds.world import random_world


def _map(seed: int, low: int = 3, high: int = 16, density: float = 0.3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.random((int(rng.integers(low, high)), int(rng.integers(low, high)))) < density


maps = st.integers(0, 2**32 - 1).map(_map)


def _goal(blocked: np.ndarray, index: int) -> tuple[int, int]:
    h, w = blocked.shape
    return divmod(index % (h * w), w)


def _snapped(blocked: np.ndarray, goal, step: int):
    """The goal of each sublattice by networkx: the lattice point of the goal's 4-connected
    region nearest the goal, ties by row-major order; None without one."""
    h, w = blocked.shape
    g = nx.grid_2d_graph(h, w)
    g.remove_nodes_from([(r, c) for r in range(h) for c in range(w) if blocked[r, c]])
    region = nx.node_connected_component(g, tuple(goal)) if not blocked[goal] else set()
    out = {}
    for a in range(min(step, h)):
        for b in range(min(step, w)):
            pts = [(r, c) for r, c in region if r % step == a and c % step == b]
            best = min(pts, key=lambda p: ((p[0] - goal[0]) ** 2 + (p[1] - goal[1]) ** 2, p),
                       default=None)
            out[a, b] = None if best is None else ((best[0] - a) // step, (best[1] - b) // step)
    return out


def _oracle(blocked: np.ndarray, goal, step: int, q: float) -> np.ndarray:
    """P over risk cells: the first implementation on each subsampled map."""
    out = np.zeros(blocked.shape)
    for (a, b), g in _snapped(blocked, goal, step).items():
        sub = np.ascontiguousarray(blocked[a::step, b::step])
        out[a::step, b::step] = (shut_in_probability_reference(sub, g, q) if g is not None
                                 else (~sub).astype(float))
    return out


@settings(max_examples=60, deadline=None)
@given(maps, st.integers(0, 10**6), st.sampled_from([0.06, 0.2, 0.5]))
def test_one_cell_risk_cells_are_todays_shut_in_to_the_bit(blocked, goal_index, q):
    goal = _goal(blocked, goal_index)
    today = shut_in_risk(blocked, goal, q)
    assert np.array_equal(shut_in_lattice_risk(blocked, goal, 1, q), today)
    for model in (RiskModel("shut-in", shut_in_q=q), risk_model_of(resolve(
            {"name": "shut-in", "shut_in_q": q}))):
        assert model.paper_scale
        assert np.array_equal(model.full(blocked, goal), today)


@settings(max_examples=60, deadline=None)
@given(maps, st.integers(0, 10**6), st.integers(2, 4), st.sampled_from([0.2, 0.5]))
def test_matches_the_reference_on_the_subsampled_maps(blocked, goal_index, step, q):
    goal = _goal(blocked, goal_index)
    p = shut_in_lattice_probability(blocked, goal, step, q)
    assert np.array_equal(p, _oracle(blocked, goal, step, q))
    risk = shut_in_lattice_risk(blocked, goal, step, q, scale=40.0)
    assert np.array_equal(risk, 40.0 * -np.log1p(-np.minimum(p, 0.999)))
    assert not risk[blocked].any()


@settings(max_examples=60, deadline=None)
@given(maps, st.integers(0, 10**6), st.integers(1, 5))
def test_lattice_goals_against_networkx(blocked, goal_index, step):
    goal = _goal(blocked, goal_index)
    goals = lattice_goals(blocked, goal, step)
    for (a, b), g in _snapped(blocked, goal, step).items():
        assert tuple(goals[a, b]) == (g if g is not None else (-1, -1))


def test_a_lattice_cut_off_from_the_goal_has_p_one():
    b = np.zeros((6, 6), bool)
    b[:, 1] = True  # the goal's region is column 0: the odd columns' lattices never reach it
    p = shut_in_lattice_probability(b, (0, 0), 2)
    assert (p[:, 3::2] == 1.0).all() and (p[:, 1] == 0).all()
    assert (p[1::2, 0] < 1).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([(0.0, 2.0), (0.0, 3.0), (0.7, None),
                                                   (1.5, None), (1.5, 2.0), (1.0, 1.0)]))
def test_incremental_field_equals_the_full_one_after_random_events(seed, scale):
    """Events that block and free cells (transient ones freed later, some listed twice or
    unchanged), near the goal too, through the risk model the planners use."""
    radius, cell = scale
    rng = np.random.default_rng(seed)
    blocked = _map(seed, 8, 20, 0.15)
    config = centre_blocked(blocked, radius) if radius else blocked
    free = np.argwhere(~config)
    goal = tuple(int(v) for v in free[rng.integers(len(free))]) if len(free) else (0, 0)
    model = RiskModel("shut-in", robot_radius=radius, risk_cell=cell)
    risk = model.full(blocked, goal)
    kept = risk.copy()  # updated by a new model each time: without a kept configuration map
    h, w = blocked.shape
    for _ in range(4):
        centre = goal if rng.random() < 0.3 else (int(rng.integers(h)), int(rng.integers(w)))
        cells = [(min(max(centre[0] + int(rng.integers(-2, 3)), 0), h - 1),
                  min(max(centre[1] + int(rng.integers(-2, 3)), 0), w - 1))
                 for _ in range(int(rng.integers(1, 5)))]
        for c in cells[:-1]:
            blocked[c] = not blocked[c]
        model.update(risk, blocked, cells, goal)  # the last cell listed but unchanged
        RiskModel("shut-in", robot_radius=radius, risk_cell=cell).update(kept, blocked, cells, goal)
        full = RiskModel("shut-in", robot_radius=radius, risk_cell=cell).full(blocked, goal)
        assert np.array_equal(risk, full) and np.array_equal(kept, full)


@settings(max_examples=30, deadline=None)
@given(maps, st.integers(0, 10**6), st.integers(1, 4), st.integers(0, 2**32 - 1))
def test_grid_update_equals_the_full_field(blocked, goal_index, step, seed):
    goal = _goal(blocked, goal_index)
    risk = shut_in_lattice_risk(blocked, goal, step)
    rng = np.random.default_rng(seed)
    h, w = blocked.shape
    for _ in range(3):
        cells = [(int(rng.integers(h)), int(rng.integers(w))) for _ in range(int(rng.integers(1, 4)))]
        for c in set(cells):
            blocked[c] = not blocked[c]
        update_shut_in_lattice_risk(risk, blocked, cells, goal, step)
        assert np.array_equal(risk, shut_in_lattice_risk(blocked, goal, step))


def test_update_of_one_cell_risk_cells_is_todays_update():
    blocked = _map(5, 12, 13)
    goal = tuple(int(v) for v in np.argwhere(~blocked)[0])
    a, b = shut_in_risk(blocked, goal), shut_in_risk(blocked, goal)
    blocked[6, 6] = not blocked[6, 6]
    update_shut_in_lattice_risk(a, blocked, [(6, 6)], goal, 1)
    update_shut_in_risk(b, blocked, [(6, 6)], goal)
    assert np.array_equal(a, b)


def test_hazard_lives_where_the_robot_can_be():
    """A 2-cell robot in a room: the hazard is taken over risk cells of its diameter on its
    configuration map, 0 where it cannot stand, highest in the corners."""
    b = np.zeros((40, 40), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    model = RiskModel("shut-in", robot_radius=2.0)
    assert model.step == 4 and not model.paper_scale
    risk = model.full(b, (20, 20))
    config = centre_blocked(b, 2.0)
    assert not risk[config].any()
    assert np.array_equal(risk, shut_in_lattice_risk(config, (20, 20), 4))
    assert risk[3, 3] > risk[3, 20] > risk[12, 20] > 0
    # today's field on the image's cells has its hazard where the robot can never be
    assert shut_in_risk(b, (20, 20))[1, 1] > 0 and config[1, 1]


def test_rejects_bad_arguments():
    b = np.zeros((4, 4), bool)
    with pytest.raises(ValueError, match="step"):
        shut_in_lattice_risk(b, (0, 0), 0)
    with pytest.raises(ValueError, match="outside"):
        shut_in_lattice_risk(b, (4, 0), 2)
    with pytest.raises(ValueError, match="q must be"):
        shut_in_lattice_risk(b, (0, 0), 2, q=1.5)
    with pytest.raises(ValueError, match="risk must be"):
        update_shut_in_lattice_risk(np.zeros((3, 3)), b, [(0, 0)], (0, 0), 2)


@pytest.mark.parametrize("seed", range(3))
def test_objective_over_the_hazard_at_the_robots_scale_is_the_exact_integral(seed):
    blocked = random_world(30, 0.08, seed).blocked
    model = RiskModel("shut-in", robot_radius=1.2)
    field = RiskField(blocked, 0.5, model=model)
    goal = tuple(int(v) for v in np.argwhere(~centre_blocked(blocked, 1.2))[-1])
    field.set_goal(goal)
    assert np.array_equal(field.phi, shut_in_lattice_risk(centre_blocked(blocked, 1.2), goal, 2))
    assert field.phi.max() > 0
    rng = np.random.default_rng(seed)
    for _ in range(5):
        p, q = tuple(rng.uniform(0, 30, 2)), tuple(rng.uniform(0, 30, 2))
        assert field.segment_cost(p, q) == pytest.approx(dense_segment_integral(field, p, q), rel=1e-4)
