"""The risk objective and the OMPL geometry: exact costs, admissible heuristic, map updates."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from grid.phi import phi
from srah_ompl.base import raster
from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.planners.ompl.objective import (
    RiskField,
    RiskObjective,
    length_objective,
    make_objective,
)
from srah_ompl.planners.ompl.space import RasterSpace

ou.setLogLevel(ou.LOG_NONE)


def _map(seed, h=8, w=9, rho=0.25):
    rng = np.random.default_rng(seed)
    return rng.random((h, w)) < rho


def _points(rng, n, w, h):
    return rng.random((n, 2)) * [w, h]


@pytest.mark.parametrize("weight", [0.0, 1.0, 2.5])
def test_motion_cost_is_the_exact_integral(weight):
    blocked = _map(1)
    h, w = blocked.shape
    space, field = RasterSpace(blocked), RiskField(blocked, weight)
    obj = RiskObjective(space.si, field)
    cost = raster.cost_grid(phi(blocked), weight)
    rng = np.random.default_rng(2)
    for p, q in zip(_points(rng, 200, w, h), _points(rng, 200, w, h)):
        a, b = space.make_state(*p), space.make_state(*q)
        expected = raster.segment_cost(cost, tuple(p), tuple(q))
        assert obj.motionCost(a, b).value() == pytest.approx(expected, rel=1e-12)
        assert RiskObjective.motionCost(obj, a, b).value() == pytest.approx(expected, rel=1e-12)
        heuristic = obj.motionCostHeuristic(a, b).value()
        assert heuristic == pytest.approx(math.dist(p, q))
        assert heuristic <= expected * (1 + 1e-12)  # admissible


def test_objective_called_from_cpp_matches_field_cost():
    blocked = _map(3)
    space, field = RasterSpace(blocked), RiskField(blocked)
    obj = RiskObjective(space.si, field)
    pts = [(0.5, 0.5), (3.2, 1.7), (6.9, 7.5), (8.0, 2.0)]
    path = og.PathGeometric(space.si)
    for p in pts:
        path.append(space.make_state(*p))
    assert path.cost(obj).value() == pytest.approx(field.path_cost(np.array(pts)), rel=1e-12)


def test_state_cost_is_the_cell_density():
    blocked = _map(4)
    space, field = RasterSpace(blocked), RiskField(blocked, 1.5)
    obj = RiskObjective(space.si, field)
    ph = phi(blocked)
    h, w = blocked.shape
    for x, y in [(0.0, 0.0), (w, h), (3.5, 2.25), (4.0, 5.0)]:
        r, c = raster.cell_of(x, y, w, h)
        assert obj.stateCost(space.make_state(x, y)).value() == pytest.approx(1 + 1.5 * ph[r, c])
        assert field.density(x, y) == pytest.approx(1 + 1.5 * ph[r, c])


def test_length_objective_is_cpp_path_length():
    blocked = _map(5)
    space, field = RasterSpace(blocked), RiskField(blocked)
    obj = length_objective(space.si)
    assert type(obj) is ob.PathLengthOptimizationObjective
    a, b = space.make_state(0.5, 0.5), space.make_state(3.5, 4.5)
    assert obj.motionCost(a, b).value() == pytest.approx(5.0)
    assert isinstance(make_objective("risk", space.si, field), RiskObjective)
    with pytest.raises(ValueError):
        make_objective("nope", space.si, field)


def test_path_risk_is_the_phi_integral():
    blocked = np.zeros((3, 4), bool)
    blocked[0, :] = True
    field = RiskField(blocked, 2.0)
    pts = np.array([[0.5, 1.5], [3.5, 1.5]])
    # Row 1 under a fully blocked row: phi = 0.8 at the ends, 2.0 inside.
    assert field.path_risk(pts) == pytest.approx(0.5 * 0.8 + 2.0 + 2.0 + 0.5 * 0.8)
    assert RiskField(blocked, 0.0).path_risk(pts) == pytest.approx(4.8)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.tuples(st.integers(0, 7), st.integers(0, 8)), min_size=1, max_size=12))
def test_incremental_updates_equal_a_rebuild(seed, changes):
    blocked = _map(seed)
    space, field = RasterSpace(blocked), RiskField(blocked, 1.3)
    live = blocked.copy()
    for r, c in changes:
        live[r, c] = not live[r, c]  # blocked or freed again
        space.apply_changes(live, [(r, c)])
        field.apply_changes(live, [(r, c)])
    fresh_space, fresh_field = RasterSpace(live), RiskField(live, 1.3)
    assert (space.flat == fresh_space.flat).all()
    assert (space.blocked == live).all()
    np.testing.assert_array_equal(field.phi, phi(live))
    np.testing.assert_allclose(field.cost, fresh_field.cost)
    rng = np.random.default_rng(seed)
    for p, q in zip(_points(rng, 30, 9, 8), _points(rng, 30, 9, 8)):
        assert space.segment_valid(p, q) == raster.segment_valid(live, p, q)


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.tuples(st.integers(0, 7), st.integers(0, 8)), min_size=1, max_size=5))
def test_incremental_disc_equals_a_rebuild(seed, changes):
    blocked = _map(seed)
    space = RasterSpace(blocked, robot_radius=0.35)
    live = blocked.copy()
    for r, c in changes:
        live[r, c] = not live[r, c]
        space.apply_changes(live, [(r, c)])
    fresh = DiscFootprint(live, 0.35)
    assert (space.blocked == live).all()
    assert (space.flat == fresh.flat).all() and (space.footprint.prefix == fresh.prefix).all()
    rng = np.random.default_rng(seed)
    a, b = _points(rng, 200, 9, 8), _points(rng, 200, 9, 8)
    assert (space.segments_valid(a, b) == fresh.segments_valid(a, b)).all()
    assert all(space.si.isValid(space.make_state(*p)) == fresh.point_valid(*p) for p in a)


def test_state_validity_checker_and_bounds():
    blocked = np.zeros((3, 3), bool)
    blocked[1, 1] = True
    space = RasterSpace(blocked)
    si = space.si
    assert si.isValid(space.make_state(0.5, 0.5))
    assert not si.isValid(space.make_state(1.5, 1.5))
    assert si.isValid(space.make_state(3.0, 3.0))  # top-right corner: last cell
    assert not space.point_valid(3.01, 1.0)
    assert not space.point_valid(-0.01, 1.0)
    assert si.checkMotion(space.make_state(0.5, 0.5), space.make_state(2.5, 0.5))
    assert not si.checkMotion(space.make_state(0.5, 1.5), space.make_state(2.5, 1.5))
    assert not space.path_valid(np.array([[0.5, 0.5], [2.5, 2.5]]))


def test_robot_radius_space_is_a_disc():
    blocked = np.zeros((5, 5), bool)
    blocked[2, 2] = True
    point = RasterSpace(blocked)
    disc = RasterSpace(blocked, robot_radius=0.4)
    p, q = (0.5, 2.1), (4.5, 2.1)  # through the blocked cell
    assert not point.segment_valid(p, q) and not disc.segment_valid(p, q)
    p, q = (0.5, 1.8), (4.5, 1.8)  # 0.2 below the blocked cell: free for a point only
    assert point.segment_valid(p, q)
    assert not disc.segment_valid(p, q)
    p, q = (0.5, 1.2), (4.5, 1.2)  # 0.8 below: free for the disc too
    assert disc.segment_valid(p, q)
    assert not disc.point_valid(2.5, 1.7) and disc.point_valid(2.5, 1.4)
