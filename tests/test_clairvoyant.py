"""The clairvoyant search against exhaustive enumeration of move sequences on tiny maps."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from grid.clairvoyant import clairvoyant_search, simulate_trajectory

N8 = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def _field(seed, p, shape, goal):
    rng = np.random.default_rng(seed)
    u = rng.random((64,) + shape)  # u[t, r, c]

    def hits(t, cell):
        out = []
        for dr, dc in N8:
            r, c = cell[0] + dr, cell[1] + dc
            if 0 <= r < shape[0] and 0 <= c < shape[1] and (r, c) != goal and u[t, r, c] < p:
                out.append((r, c))
        return out
    return hits


def _brute(blocked, start, goal, hits, t_max):
    """Depth-first over every move sequence, no memo, no pruning: is any one feasible?"""
    h, w = blocked.shape

    def rec(cell, t, cur):
        if cell == goal:
            return True
        if t >= t_max:
            return False
        cur = cur.copy()
        for c in hits(t, cell):
            cur[c] = True
        for dr, dc in ((1, 0), (0, 1), (-1, 0), (0, -1)):
            r, c = cell[0] + dr, cell[1] + dc
            if 0 <= r < h and 0 <= c < w and not cur[r, c] and rec((r, c), t + 1, cur):
                return True
        return False
    return rec(start, 0, blocked.copy())


@settings(max_examples=60, deadline=None)
@given(arrays(np.bool_, (3, 4), elements=st.booleans()), st.integers(0, 10**6),
       st.sampled_from([0.1, 0.3, 0.5]), st.integers(1, 9))
def test_matches_exhaustive_enumeration(blocked, seed, p, t_max):
    start, goal = (0, 0), (2, 3)
    blocked = blocked.copy()
    blocked[start] = blocked[goal] = False
    hits = _field(seed, p, blocked.shape, goal)
    res = clairvoyant_search(blocked, start, goal, hits, t_max=t_max, budget=10**6)
    assert res.status in ("solved", "impossible")
    assert (res.status == "solved") == _brute(blocked, start, goal, hits, t_max)
    if res.status == "solved":
        assert len(res.trajectory) - 1 <= t_max
        assert res.trajectory[0] == start
        assert simulate_trajectory(blocked, res.trajectory, goal, hits)


def test_budget_gives_unknown():
    blocked = np.zeros((6, 6), bool)
    hits = _field(3, 0.0, blocked.shape, (5, 5))
    res = clairvoyant_search(blocked, (0, 0), (5, 5), hits, t_max=300, budget=1)
    assert res.status == "unknown"


def test_no_waiting_parity():
    # the goal at odd Manhattan distance can only be reached in an odd number of moves
    blocked = np.zeros((1, 2), bool)
    res = clairvoyant_search(blocked, (0, 0), (0, 1), lambda t, s: [], t_max=0)
    assert res.status == "impossible"
    res = clairvoyant_search(blocked, (0, 0), (0, 1), lambda t, s: [], t_max=1)
    assert res.trajectory == [(0, 0), (0, 1)]
