"""The Nav2 inflation risk model: exact distances, Nav2's cost formula, exact incremental updates."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import distance_transform_edt

from grid.inflation_cost import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    InflationParams,
    inflation_costmap,
    inflation_phi,
    nearest_obstacle_distance,
    update_inflation_phi,
)
from srah_ompl.base.risk import RiskModel


def _edt(blocked: np.ndarray) -> np.ndarray:
    """Distance from each cell centre to the nearest blocked centre (scipy, the oracle)."""
    if not blocked.any():
        return np.full(blocked.shape, np.inf)
    return distance_transform_edt(~blocked)


def _nav2_cost(d: float, p: InflationParams) -> float:
    """Nav2 InflationLayer::computeCost, distances in cells."""
    if d == 0:
        return LETHAL_OBSTACLE
    if d <= p.inscribed_radius:
        return INSCRIBED_INFLATED_OBSTACLE
    if d > p.inflation_radius:
        return 0
    v = (INSCRIBED_INFLATED_OBSTACLE - 1) * math.exp(-p.cost_scaling_factor * (d - p.inscribed_radius))
    return math.floor(v) if p.quantise else v


maps = st.tuples(st.integers(1, 14), st.integers(1, 14), st.integers(0, 2**31 - 1),
                 st.sampled_from([0.0, 0.03, 0.1, 0.3])).map(
    lambda t: np.random.default_rng(t[2]).random((t[0], t[1])) < t[3])
params = st.builds(
    lambda ins, extra, csf, q: InflationParams(ins, ins + extra, csf, q),
    st.sampled_from([0.0, 0.5, 1.0, 1.5]), st.sampled_from([0.0, 1.0, 2.3, 3.0, 4.5]),
    st.sampled_from([0.3, 1.0, 3.0]), st.booleans())


@settings(max_examples=120)
@given(maps, st.sampled_from([0.0, 1.0, 2.5, 4.0]))
def test_distances_equal_scipy_within_the_radius(blocked, radius):
    ours = nearest_obstacle_distance(blocked, radius)
    ref = _edt(blocked)
    ref = np.where(ref <= radius, ref, np.inf)
    assert np.array_equal(ours, ref)


@settings(max_examples=120)
@given(maps, params)
def test_costs_follow_nav2_formula(blocked, p):
    d = _edt(blocked)
    expected = np.vectorize(lambda v: _nav2_cost(v, p), otypes=[float])(d)
    costs = inflation_costmap(blocked, p)
    assert costs.dtype == (np.uint8 if p.quantise else np.float64)
    assert np.array_equal(costs.astype(np.float64), expected.astype(np.float64))
    risk = inflation_phi(blocked, p)
    scaled = np.where(blocked, 0.0, expected * 2.0 / 253.0)
    assert np.array_equal(risk, scaled)
    assert risk.max(initial=0.0) <= 2.0


@settings(max_examples=120)
@given(maps, params, st.lists(st.tuples(st.integers(0, 13), st.integers(0, 13)), max_size=12),
       st.booleans())
def test_incremental_update_equals_full_recompute(blocked, p, cells, toggle):
    blocked = blocked.copy()
    h, w = blocked.shape
    risk = inflation_phi(blocked, p)
    for r, c in cells:
        r, c = r % h, c % w
        if toggle:
            blocked[r, c] = not blocked[r, c]
        else:
            blocked[r, c] = True
        update_inflation_phi(risk, blocked, [(r, c)], p)
        assert np.array_equal(risk, inflation_phi(blocked, p))


def test_batch_update_and_scaling():
    blocked = np.zeros((20, 20), bool)
    p = InflationParams(inscribed_radius=1.0, inflation_radius=4.0, cost_scaling_factor=0.5)
    risk = inflation_phi(blocked, p)
    assert not risk.any()
    new = [(3, 3), (3, 4), (10, 15), (19, 0)]
    for c in new:
        blocked[c] = True
    update_inflation_phi(risk, blocked, new, p)
    assert np.array_equal(risk, inflation_phi(blocked, p))
    assert risk[3, 5] == 2.0  # a neighbour inside the inscribed radius: phi's maximum
    assert risk[3, 3] == 0.0  # blocked cells carry no risk, as in grid.phi
    assert inflation_costmap(blocked, p)[3, 3] == 254


def test_nav2_example_numbers():
    blocked = np.zeros((1, 12), bool)
    blocked[0, 0] = True
    costs = inflation_costmap(blocked, inscribed_radius=2.0, inflation_radius=10.0,
                              cost_scaling_factor=0.5)
    expected = [254, 253, 253] + [int(252 * math.exp(-0.5 * (d - 2))) for d in range(3, 11)] + [0]
    assert costs[0].tolist() == expected


def test_parameter_checks():
    with pytest.raises(ValueError, match="inflation_radius"):
        InflationParams(inscribed_radius=2.0, inflation_radius=1.0)
    with pytest.raises(ValueError, match="cost_scaling_factor"):
        InflationParams(cost_scaling_factor=-1.0)
    with pytest.raises(TypeError, match="either params or keyword"):
        inflation_phi(np.zeros((2, 2), bool), InflationParams(), inflation_radius=2.0)


def test_risk_field_dispatch():
    blocked = np.zeros((6, 6), bool)
    blocked[2, 2] = True
    f = RiskModel("inflation", inflation={"inflation_radius": 3.0})
    assert f.radius == 3
    assert np.array_equal(f.full(blocked), inflation_phi(blocked, inflation_radius=3.0))
    with pytest.raises(ValueError, match="risk model"):
        RiskModel("fog")
