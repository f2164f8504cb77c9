"""Exact raster geometry: the fast cell walk against an independent rational-arithmetic oracle."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from grid.phi import phi
from srah_ompl.base import raster

# --------------------------------------------------------------------------------------------
# The oracle: brute-force breakpoints in exact arithmetic, cells by floor of exact points.
# --------------------------------------------------------------------------------------------


def _cell_exact(x: Fraction, y: Fraction, width: int, height: int) -> tuple[int, int]:
    return min(math.floor(y), height - 1), min(math.floor(x), width - 1)


def oracle(p, q, width, height):
    """Cells (with exact parameter-length) and grid vertices of the closed segment p -> q.

    Every grid line x = k / y = k met by the segment gives a breakpoint, found by trying
    every integer k over the map; each breakpoint point and each open piece between two
    breakpoints (represented by its exact midpoint) is assigned to a cell by floor.
    """
    x0, y0, x1, y1 = (Fraction(v) for v in (*p, *q))
    dx, dy = x1 - x0, y1 - y0
    ts = {Fraction(0), Fraction(1)}
    for k in range(width + 1):
        if dx != 0:
            t = (k - x0) / dx
            if 0 <= t <= 1:
                ts.add(t)
    for k in range(height + 1):
        if dy != 0:
            t = (k - y0) / dy
            if 0 <= t <= 1:
                ts.add(t)
    ts = sorted(ts)
    cells: dict[tuple[int, int], Fraction] = {}
    vertices = []
    for t in ts:
        x, y = x0 + t * dx, y0 + t * dy
        cells.setdefault(_cell_exact(x, y, width, height), Fraction(0))
        if x.denominator == 1 and y.denominator == 1 and (int(x), int(y)) not in vertices:
            vertices.append((int(x), int(y)))
    for a, b in zip(ts, ts[1:]):
        m = (a + b) / 2
        c = _cell_exact(x0 + m * dx, y0 + m * dy, width, height)
        cells[c] = cells.get(c, Fraction(0)) + (b - a)
    if len(ts) == 1 or dx == dy == 0:  # degenerate segment: one point, whole "length" 0
        cells = {_cell_exact(x0, y0, width, height): Fraction(1)}
    return cells, vertices


def oracle_valid(blocked, p, q):
    height, width = blocked.shape
    if not all(0 <= v <= width for v in (p[0], q[0])) or not all(0 <= v <= height for v in (p[1], q[1])):
        return False
    cells, vertices = oracle(p, q, width, height)
    if any(blocked[c] for c in cells):
        return False
    for i, j in vertices:
        if 0 < i < width and 0 < j < height and blocked[j - 1, i] and blocked[j, i - 1]:
            return False
    return True


def oracle_cost(cost, p, q):
    height, width = cost.shape
    cells, _ = oracle(p, q, width, height)
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    exact = sum(Fraction(float(cost[c])) * frac for c, frac in cells.items())
    return float(exact) * length


def dense_cells(p, q, width, height, n=257):
    """Cells of many sample points along the segment, computed exactly (floor, boundary clamp)."""
    x0, y0, x1, y1 = (Fraction(v) for v in (*p, *q))
    return {
        _cell_exact(x0 + Fraction(k, n - 1) * (x1 - x0), y0 + Fraction(k, n - 1) * (y1 - y0), width, height)
        for k in range(n)
    }


# --------------------------------------------------------------------------------------------
# Strategies: maps, and coordinates biased to integers, halves and boundaries.
# --------------------------------------------------------------------------------------------


@st.composite
def maps(draw, max_side=6):
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    bits = draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    return np.array(bits, dtype=bool).reshape(h, w)


def coordinate(limit):
    return st.one_of(
        st.integers(0, limit).map(float),
        st.integers(0, 4 * limit).map(lambda k: k / 4),
        st.floats(0, limit, allow_nan=False),
        st.sampled_from([0.0, float(limit)]),
    )


@st.composite
def map_and_segment(draw):
    blocked = draw(maps())
    h, w = blocked.shape
    kind = draw(st.sampled_from(["free", "vertical-edge", "horizontal-edge", "diagonal"]))
    x0, y0 = draw(coordinate(w)), draw(coordinate(h))
    if kind == "vertical-edge":
        x0 = float(draw(st.integers(0, w)))
        p, q = (x0, y0), (x0, draw(coordinate(h)))
    elif kind == "horizontal-edge":
        y0 = float(draw(st.integers(0, h)))
        p, q = (x0, y0), (draw(coordinate(w)), y0)
    elif kind == "diagonal":  # through grid vertices: integer start, slope +-1 or +-1/2
        x0, y0 = float(draw(st.integers(0, w))), float(draw(st.integers(0, h)))
        sx, sy = draw(st.sampled_from([(1, 1), (1, -1), (-1, 1), (-1, -1), (2, 1), (1, -2)]))
        k = draw(st.integers(0, 6)) / 2
        x1 = min(max(x0 + sx * k, 0.0), w)
        y1 = min(max(y0 + sy * k, 0.0), h)
        p, q = (x0, y0), (x1, y1)
    else:
        p, q = (x0, y0), (draw(coordinate(w)), draw(coordinate(h)))
    return blocked, p, q


SETTINGS = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# --------------------------------------------------------------------------------------------
# Tests
# --------------------------------------------------------------------------------------------


@SETTINGS
@given(map_and_segment())
def test_traverse_matches_oracle(case):
    blocked, p, q = case
    h, w = blocked.shape
    cells, vertices = oracle(p, q, w, h)
    assert sorted(raster.segment_vertices(p, q, (h, w))) == sorted(vertices)
    got = raster.traverse(p, q, (h, w))
    assert [(r, c) for r, c, _ in got] == list(dict.fromkeys((r, c) for r, c, _ in got))  # no repeats
    assert {(r, c) for r, c, _ in got} == set(cells)
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    for r, c, ln in got:
        assert ln == pytest.approx(float(cells[r, c]) * length, rel=1e-9, abs=1e-12)
    assert sum(ln for *_, ln in got) == pytest.approx(length, rel=1e-12, abs=1e-12)
    # The oracle itself: dense float samples never leave its cells.
    assert dense_cells(p, q, w, h) <= set(cells)


@SETTINGS
@given(map_and_segment())
def test_motion_valid_matches_oracle(case):
    blocked, p, q = case
    h, w = blocked.shape
    expected = oracle_valid(blocked, p, q)
    flat = raster.flatten(blocked)
    arr = blocked.ravel().astype(np.uint8)
    assert raster.motion_valid(p[0], p[1], q[0], q[1], flat, w, h) == expected
    assert raster.motion_valid(q[0], q[1], p[0], p[1], flat, w, h) == expected  # symmetric
    assert raster.motion_valid_compiled(p[0], p[1], q[0], q[1], arr, w, h) == expected
    assert raster.motion_valid_compiled(q[0], q[1], p[0], p[1], arr, w, h) == expected
    assert raster.segment_valid(blocked, p, q) == expected
    if expected:
        assert not any(blocked[c] for c in dense_cells(p, q, w, h))


@SETTINGS
@given(map_and_segment(), st.floats(0.0, 3.0))
def test_motion_cost_matches_exact_integral(case, weight):
    blocked, p, q = case
    h, w = blocked.shape
    cost = raster.cost_grid(phi(blocked), weight)
    expected = oracle_cost(cost, p, q)
    got = raster.motion_cost(p[0], p[1], q[0], q[1], raster.flatten(cost), w, h)
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)
    compiled = raster.motion_cost_compiled(p[0], p[1], q[0], q[1], cost.ravel(), w, h)
    assert compiled == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert raster.segment_cost(cost, p, q) == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert got >= math.hypot(q[0] - p[0], q[1] - p[1]) * (1 - 1e-12)


@SETTINGS
@given(map_and_segment(), st.integers(1, 7))
def test_motion_cost_additive_over_collinear_splits(case, k):
    blocked, p, q = case
    h, w = blocked.shape
    cost = raster.flatten(raster.cost_grid(phi(blocked)))
    s = k / 8  # dyadic split: the split point is exact for dyadic endpoints
    m = (p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1]))
    whole = raster.motion_cost(*p, *q, cost, w, h)
    parts = raster.motion_cost(*p, *m, cost, w, h) + raster.motion_cost(*m, *q, cost, w, h)
    assert parts == pytest.approx(whole, rel=1e-9, abs=1e-9)


@given(st.floats(0, 5), st.floats(0, 5), st.floats(0, 5), st.floats(0, 5))
@settings(max_examples=300, deadline=None)
def test_generic_floats_against_oracle(x0, y0, x1, y1):
    rng = np.random.default_rng(int(1e6 * (x0 + 7 * y0 + 13 * x1 + 29 * y1)) % 2**32)
    blocked = rng.random((5, 5)) < 0.3
    p, q = (x0, y0), (x1, y1)
    flat = raster.flatten(blocked)
    expected = oracle_valid(blocked, p, q)
    assert raster.motion_valid(x0, y0, x1, y1, flat, 5, 5) == expected
    assert raster.motion_valid_compiled(x0, y0, x1, y1, blocked.ravel().astype(np.uint8), 5, 5) == expected
    cost = raster.cost_grid(phi(blocked), 1.0)
    exact = oracle_cost(cost, p, q)
    assert raster.motion_cost(x0, y0, x1, y1, raster.flatten(cost), 5, 5) == pytest.approx(exact, rel=1e-9, abs=1e-12)
    assert raster.motion_cost_compiled(x0, y0, x1, y1, cost.ravel(), 5, 5) == pytest.approx(exact, rel=1e-9, abs=1e-12)


def test_near_vertex_tie_is_exact():
    """Segments passing through, or within one ulp of, a grid vertex are decided exactly."""
    blocked = np.zeros((2, 2), bool)
    blocked[0, 1] = blocked[1, 0] = True  # the pinch at (1, 1)
    flat = raster.flatten(blocked)
    arr = blocked.ravel().astype(np.uint8)
    assert not raster.motion_valid(0.1, 0.1, 1.9, 1.9, flat, 2, 2)  # through (1, 1) exactly
    assert not raster.motion_valid_compiled(0.1, 0.1, 1.9, 1.9, arr, 2, 2)
    for y_end in (float(np.nextafter(1.9, 0.0)), float(np.nextafter(1.9, 2.0))):
        p, q = (0.1, 0.1), (1.9, y_end)
        assert raster.motion_valid(*p, *q, flat, 2, 2) == oracle_valid(blocked, p, q)
        assert raster.motion_valid_compiled(*p, *q, arr, 2, 2) == oracle_valid(blocked, p, q)
        cells, _ = oracle(p, q, 2, 2)
        assert {(r, c) for r, c, _ in raster.traverse(p, q, (2, 2))} == set(cells)


def test_hand_examples():
    blocked = np.zeros((3, 3), bool)
    blocked[1, 0] = True
    flat = raster.flatten(blocked)
    # Along the grid line x = 1: in column 1 (to the right), so valid although column 0 is
    # blocked next to it.
    assert raster.motion_valid(1.0, 0.5, 1.0, 2.5, flat, 3, 3)
    # Along y = 1 from x = 0.5: the line belongs to row 1, whose column 0 is blocked.
    assert not raster.motion_valid(0.5, 1.0, 2.5, 1.0, flat, 3, 3)
    # Along y = 2 (top of the blocked cell): row 2 is free.
    assert raster.motion_valid(0.5, 2.0, 2.5, 2.0, flat, 3, 3)
    # Map boundary: x = W belongs to the last column.
    assert raster.traverse((3.0, 0.5), (3.0, 2.5), (3, 3)) == [(0, 2, 0.5), (1, 2, 1.0), (2, 2, 0.5)]
    # Outside the map.
    assert not raster.motion_valid(0.5, 0.5, 3.5, 0.5, flat, 3, 3)
    assert not raster.motion_valid(-0.1, 0.5, 0.5, 0.5, flat, 3, 3)
    # Diagonal squeeze between (0, 1) and (1, 0) through the vertex (1, 1).
    pinch = np.zeros((2, 2), bool)
    pinch[0, 1] = pinch[1, 0] = True
    pf = raster.flatten(pinch)
    assert not raster.motion_valid(0.5, 0.5, 1.5, 1.5, pf, 2, 2)
    assert not raster.motion_valid(0.5, 0.5, 1.0, 1.0, pf, 2, 2)  # ending at the pinch
    assert raster.motion_valid(0.5, 0.5, 0.9, 0.9, pf, 2, 2)
    # The other diagonal through a vertex touches the top-right cell at one point.
    tr = np.zeros((2, 2), bool)
    tr[1, 1] = True
    assert not raster.motion_valid(0.5, 1.5, 1.5, 0.5, raster.flatten(tr), 2, 2)
    bl = np.zeros((2, 2), bool)
    bl[0, 0] = True
    assert raster.motion_valid(0.5, 1.5, 1.5, 0.5, raster.flatten(bl), 2, 2)


def test_cost_hand_example():
    cost = np.array([[1.0, 3.0]])
    assert raster.motion_cost(0.5, 0.5, 1.5, 0.5, raster.flatten(cost), 2, 1) == pytest.approx(2.0)
    assert raster.path_cost(cost, np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 0.9]])) == pytest.approx(3.2)
    assert raster.path_length(np.array([[0, 0], [3, 4]])) == 5.0


def test_batch_functions_equal_the_scalar_ones():
    rng = np.random.default_rng(3)
    blocked = rng.random((6, 7)) < 0.3
    cost = raster.cost_grid(phi(blocked), 1.0)
    a = np.vstack([rng.random((300, 2)) * [7, 6], rng.integers(0, 7, (100, 2)).astype(float)])
    b = np.vstack([rng.random((300, 2)) * [7, 6], rng.integers(0, 7, (100, 2)).astype(float)])
    a[:, 1] = np.minimum(a[:, 1], 6.0)
    b[:, 1] = np.minimum(b[:, 1], 6.0)
    valid = raster.motions_valid(a, b, blocked, 7, 6)
    costs = raster.motion_costs(a, b, cost, 7, 6)
    flat, cflat = raster.flatten(blocked), raster.flatten(cost)
    for i in range(len(a)):
        assert valid[i] == raster.motion_valid(*a[i], *b[i], flat, 7, 6)
        assert costs[i] == pytest.approx(raster.motion_cost(*a[i], *b[i], cflat, 7, 6), rel=1e-12)
    assert raster.motions_valid(a[:0], b[:0], blocked, 7, 6).shape == (0,)
