"""The shut-in hazard against an independent brute force over networkx graphs."""

from itertools import product

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from grid.shut_in import ShutInRisk, shut_in_probability, shut_in_risk


def _free_graph(blocked):
    h, w = blocked.shape
    g = nx.Graph()
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                continue
            g.add_node((r, c))
            for rr, cc in ((r + 1, c), (r, c + 1)):
                if rr < h and cc < w and not blocked[rr, cc]:
                    g.add_edge((r, c), (rr, cc))
    return g


def _brute_probability(blocked, goal, q):
    """Enumerate every blocked subset of each cell's ring and ask networkx for a path."""
    h, w = blocked.shape
    out = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if blocked[r, c] or (r, c) == tuple(goal):
                continue
            ring = [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
                    if (dr, dc) != (0, 0) and 0 <= r + dr < h and 0 <= c + dc < w
                    and not blocked[r + dr, c + dc] and (r + dr, c + dc) != tuple(goal)]
            p = 0.0
            for bits in product((0, 1), repeat=len(ring)):
                b = blocked.copy()
                for cell, bit in zip(ring, bits):
                    if bit:
                        b[cell] = True
                if not nx.has_path(_free_graph(b), (r, c), tuple(goal)):
                    k = sum(bits)
                    p += q ** k * (1 - q) ** (len(ring) - k)
            out[r, c] = p
    return out


maps = arrays(np.bool_, st.tuples(st.integers(1, 5), st.integers(1, 5)),
              elements=st.booleans())


@settings(max_examples=40, deadline=None)
@given(maps, st.integers(0, 24), st.sampled_from([0.06, 0.3, 0.5, 1.0]))
def test_matches_brute_force(blocked, goal_index, q):
    h, w = blocked.shape
    goal = divmod(goal_index % (h * w), w)
    blocked = blocked.copy()
    blocked[goal] = False
    np.testing.assert_allclose(shut_in_probability(blocked, goal, q),
                               _brute_probability(blocked, goal, q), atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(arrays(np.bool_, (6, 6), elements=st.booleans()), st.floats(0.0, 1.0))
def test_probability_properties(blocked, q):
    blocked = blocked.copy()
    blocked[5, 5] = False
    p = shut_in_probability(blocked, (5, 5), q)
    assert np.all((p >= 0) & (p <= 1 + 1e-12))
    assert np.all(p[blocked] == 0) and p[5, 5] == 0
    g = _free_graph(blocked)
    for r, c in zip(*np.nonzero(~blocked)):
        if (r, c) != (5, 5) and not nx.has_path(g, (r, c), (5, 5)):
            assert p[r, c] == 1.0  # already cut off


@settings(max_examples=30, deadline=None)
@given(arrays(np.bool_, (6, 6), elements=st.booleans()),
       st.floats(0.0, 0.5), st.floats(0.0, 0.5))
def test_monotone_in_q(blocked, q1, q2):
    blocked = blocked.copy()
    blocked[0, 0] = False
    lo, hi = sorted((q1, q2))
    assert np.all(shut_in_probability(blocked, (0, 0), lo)
                  <= shut_in_probability(blocked, (0, 0), hi) + 1e-12)


@settings(max_examples=30, deadline=None)
@given(arrays(np.bool_, (5, 7), elements=st.booleans()), st.floats(0.0, 100.0))
def test_risk_raster_and_model(blocked, scale):
    blocked = blocked.copy()
    blocked[4, 6] = False
    risk = shut_in_risk(blocked, (4, 6), 0.15, scale)
    assert risk.dtype == np.float64 and np.all(risk >= 0) and np.all(np.isfinite(risk))
    assert np.all(risk[blocked] == 0)
    model = ShutInRisk((4, 6), q=0.15, scale=scale)
    full = model.full(blocked)
    np.testing.assert_array_equal(full, risk)
    b2 = blocked.copy()
    b2[2, 3] = not b2[2, 3]
    np.testing.assert_array_equal(model.update(full, b2, [(2, 3)]), model.full(b2))


def test_corridor_hazard_is_q():
    b = np.ones((3, 7), bool)
    b[1, :] = False
    p = shut_in_probability(b, (1, 6), 0.2)
    np.testing.assert_allclose(p[1, :5], 0.2)
    assert p[1, 5] == 0.0  # next to the goal, which no event can block


def test_rejects_bad_arguments():
    with pytest.raises(ValueError):
        shut_in_probability(np.zeros((3, 3), bool), (0, 0), q=1.5)
    with pytest.raises(ValueError):
        shut_in_probability(np.zeros((3, 3), bool), (5, 0))
    with pytest.raises(ValueError):
        shut_in_risk(np.zeros((3, 3), bool), (0, 0), scale=-1.0)
