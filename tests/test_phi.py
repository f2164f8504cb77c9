"""Tests for grid.phi: the risk cost against a brute-force count, incremental updates."""

from __future__ import annotations

import doctest
import importlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import brute_force_phi
from grid import phi, risk_table, update_phi

SETTINGS = settings(max_examples=150, deadline=None, database=None)


@st.composite
def maps(draw, max_side: int = 10):
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    density = draw(st.floats(0.0, 1.0))
    seed = draw(st.integers(0, 2**32 - 1))
    return np.random.default_rng(seed).random((h, w)) < density


@st.composite
def tables(draw):
    """Thresholds and values accepted by risk_table."""
    thresholds = sorted(draw(st.sets(st.integers(0, 8), min_size=0, max_size=4)))
    values = draw(
        st.lists(
            st.floats(0.0, 10.0, allow_nan=False),
            min_size=len(thresholds),
            max_size=len(thresholds),
        )
    )
    return thresholds, values


@SETTINGS
@given(maps(), st.booleans())
def test_phi_equals_a_brute_force_neighbour_count(blocked, outside_blocked):
    expected = brute_force_phi(blocked, outside_blocked=outside_blocked)
    np.testing.assert_array_equal(phi(blocked, outside_blocked=outside_blocked), expected)


@SETTINGS
@given(maps(), tables(), st.booleans())
def test_phi_with_a_custom_table_equals_a_brute_force_count(blocked, table, outside_blocked):
    thresholds, values = table
    expected = brute_force_phi(blocked, thresholds, values, outside_blocked)
    got = phi(blocked, table=risk_table(thresholds, values), outside_blocked=outside_blocked)
    np.testing.assert_array_equal(got, expected)


def test_phi_is_zero_on_blocked_cells_and_in_open_space():
    blocked = np.zeros((5, 5), bool)
    blocked[0, 0] = True
    out = phi(blocked)
    assert out[0, 0] == 0.0
    assert not out.any()
    assert phi(np.ones((3, 3), bool)).tolist() == [[0.0] * 3] * 3


def test_outside_cells_count_as_blocked_only_when_asked():
    blocked = np.zeros((3, 3), bool)
    # A corner has 5 outside neighbours, an edge cell 3, the centre none.
    assert phi(blocked, outside_blocked=True).tolist() == [
        [2.0, 2.0, 2.0],
        [2.0, 0.0, 2.0],
        [2.0, 2.0, 2.0],
    ]
    assert not phi(blocked).any()


@SETTINGS
@given(
    maps(),
    st.integers(0, 2**32 - 1),
    st.integers(1, 6),
    st.booleans(),
    st.none() | tables(),
)
def test_update_phi_after_random_changes_equals_a_full_recompute(
    blocked, seed, k, outside_blocked, table
):
    table = None if table is None else risk_table(*table)
    current = phi(blocked, table=table, outside_blocked=outside_blocked)
    rng = np.random.default_rng(seed)
    h, w = blocked.shape
    changed = [(int(rng.integers(h)), int(rng.integers(w))) for _ in range(k)]
    blocked = blocked.copy()
    for rc in changed:
        blocked[rc] = not blocked[rc]
    returned = update_phi(current, blocked, changed, table=table, outside_blocked=outside_blocked)
    assert returned is current
    expected = phi(blocked, table=table, outside_blocked=outside_blocked)
    np.testing.assert_array_equal(current, expected)


def test_update_phi_with_no_changes_leaves_phi_alone():
    blocked = np.eye(4, dtype=bool)
    current = phi(blocked)
    before = current.copy()
    update_phi(current, blocked, [])
    np.testing.assert_array_equal(current, before)


def test_risk_table_maps_counts_to_the_papers_values():
    assert risk_table().tolist() == [0.0, 0.0, 0.8, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0]
    assert risk_table([], []).tolist() == [0.0] * 9


@pytest.mark.parametrize(
    ("thresholds", "values", "message"),
    [
        ((2, 3), (0.8,), "differ in length"),
        ((3, 2), (0.8, 2.0), "strictly increasing"),
        ((2, 9), (0.8, 2.0), r"lie in \[0, 8\]"),
        ((2,), (-1.0,), ">= 0"),
    ],
)
def test_risk_table_rejects_malformed_tables(thresholds, values, message):
    with pytest.raises(ValueError, match=message):
        risk_table(thresholds, values)


def test_phi_rejects_a_map_that_is_not_2d():
    with pytest.raises(ValueError, match="blocked must be a 2-D array"):
        phi(np.zeros((2, 2, 2), bool))


def test_docstring_examples_run():
    # grid.phi names the function (re-exported by the package), not the module.
    result = doctest.testmod(importlib.import_module("grid.phi"))
    assert result.attempted > 0 and result.failed == 0
