"""Exact geometry of straight segments over a unit-cell occupancy raster.

Conventions (those of the whole project):

* A map is ``blocked[row, col]`` of shape (H, W); cell (r, c) is the half-open unit square
  x in [c, c+1), y in [r, r+1). A point (x, y) of the map [0, W] x [0, H] lies in cell
  (floor(y), floor(x)), except that points on the top or right map boundary (x == W or
  y == H) belong to the last column or row.
* The cells *traversed* by a segment p -> q are the cells that contain at least one point of
  the closed segment under that convention. With each comes the length of the part of the
  segment inside it; these lengths sum to ``|pq|``. Some cells hold a single point of the segment
  and have length 0: the cell of an endpoint that lies on the cell's lower/left edge while the
  segment leaves it at once (p = (1, 0.5) heading left: p is in cell (0, 1), the rest in
  (0, 0)), and the cell owning a grid vertex that the segment crosses diagonally downward to
  the right or upward to the left ((0.5, 1.5) -> (1.5, 0.5) passes through (1, 1), which
  belongs to cell (1, 1)).
* A segment along a grid line lies in the cells above / to the right of the line, because the
  points of the line x = k belong to column k (and of y = k to row k); on the map's top/right
  boundary, in the last row/column.

Validity of a motion (:func:`motion_valid`): the motion p -> q is invalid if an endpoint lies
outside [0, W] x [0, H], if any traversed cell is blocked (zero-length ones included), or if
the closed segment contains a grid vertex (i, j) with 0 < i < W, 0 < j < H whose two
diagonally adjacent cells (j-1, i) and (j, i-1) are both blocked: the segment would squeeze
through the shared corner of two blocked cells. (The other diagonal pair at that vertex
contains the cell (j, i), which owns the vertex point, so it is already caught by the cell
rule.) A state that sits exactly on such a pinch vertex is valid when its cell is free, but
every motion from it is invalid.

Cost of a motion (:func:`motion_cost`): the sum over traversed cells of cost(cell) x length
inside the cell, the exact integral of a piecewise-constant cost field along the segment.

The cell walk is the Amanatides-Woo traversal: the numbers of vertical and horizontal grid
lines crossed are known exactly from the endpoints' floors, and at each step the nearer line
crossing is taken. When the two crossing parameters are within 1e-12 of each other the order
(or the tie, i.e. a vertex) is decided in exact rational arithmetic on the float inputs, so the
set of traversed cells and vertices is exact for every pair of float endpoints; lengths are
float products of exact-order breakpoints. :func:`motion_cost` needs no exact ordering: two
crossings misordered within 1e-12 change the integral by less than 1e-12 x length x the
spread of the costs.

The fast functions take the map flat in row-major order (``flat[r * W + c]``).
:func:`motion_valid` and :func:`motion_cost` are plain Python (a flat Python list is the
fastest structure to index from interpreted code; :func:`flatten` builds one) and are the
readable reference. :func:`motion_valid_compiled` and :func:`motion_cost_compiled` are the
very same source compiled by numba, over flat numpy arrays; the OMPL callbacks use them
(through :data:`valid_code_entry` / :data:`motion_cost_entry`, which skip numba's type
dispatch). ``benchmarks/bench_ompl.py`` (part b) measures the calls per second of each on
a three-cell segment called from Python: the compiled twins are the faster, and the gap
grows with the number of cells. The walks of :func:`motion_cost` and of the validity code behind
:func:`motion_valid` are defined once, in :mod:`grid.segments`, and imported here (the grid
package's any-angle planner uses the same code). The array-based helpers (:func:`segment_valid`, :func:`segment_cost`,
:func:`path_valid`, :func:`path_cost`) are for callers outside the planning loop.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numba
import numpy as np

from grid._checks import (
    _finite_nonnegative,
    _grid,
    _number,
    _point,
    _points,
    _raster,
    _shape,
    _size,
)
from grid.segments import motion_cost, motion_cost_compiled, walk_axis
from grid.segments import valid_code as _valid_code
from grid.segments import valid_code_compiled as _valid_code_compiled
from srah_ompl.base.geometry import cell_of

__all__ = [
    "flatten",
    "traverse",
    "segment_vertices",
    "motion_valid",
    "motion_cost",
    "motion_valid_compiled",
    "motion_cost_compiled",
    "valid_code_entry",
    "motion_cost_entry",
    "motion_costs",
    "motions_valid",
    "valid_exact",
    "cell_path_integral",
    "segment_valid",
    "segment_cost",
    "path_valid",
    "path_cost",
    "path_length",
    "cost_grid",
]

#: Crossing parameters closer than this are ordered exactly (rational arithmetic).
_TIE_EPS = 1e-12


# Argument checks of the public functions: the compiled code indexes without bounds checks,
# so shapes, dtypes and coordinates are validated first (:mod:`grid._checks`, shared with the
# grid package).

def flatten(grid: np.ndarray) -> list:
    """A 2-D array as a flat row-major Python list of Python scalars."""
    return np.asarray(grid).ravel().tolist()


def cost_grid(phi_arr: np.ndarray, risk_weight: float = 1.0) -> np.ndarray:
    """The cost field 1 + risk_weight * phi of every cell."""
    risk_weight = _number(risk_weight, "cost_grid", "risk_weight")
    phi_arr = np.asarray(_grid(phi_arr, "cost_grid", "phi_arr"), dtype=np.float64)
    _finite_nonnegative(phi_arr, "cost_grid", "phi_arr")
    return 1.0 + risk_weight * phi_arr


def _exact_order(xb: int, yb: int, x0: float, y0: float, x1: float, y1: float) -> int:
    """Sign of t_x - t_y, where t_x / t_y are the parameters at which p -> q meets the lines
    x = xb and y = yb, computed exactly on the (rational) float inputs."""
    fx0 = Fraction(x0)
    fy0 = Fraction(y0)
    ddx = Fraction(x1) - fx0
    ddy = Fraction(y1) - fy0
    v = (xb - fx0) * ddy - (yb - fy0) * ddx
    if (ddx > 0) != (ddy > 0):
        v = -v
    return (v > 0) - (v < 0)


def _walk(x0: float, y0: float, x1: float, y1: float, width: int, height: int):
    """Yield the traversal of p -> q in order.

    Items are ("cell", r, c, t_from, t_to) for every traversed cell (t the segment
    parameter; t_from == t_to for a zero-length cell) and ("vertex", i, j) for every grid
    vertex (x = i, y = j) contained in the closed segment. Both endpoints must lie in the map.
    """
    pr0, pc0 = cell_of(x0, y0, width, height)
    pr1, pc1 = cell_of(x1, y1, width, height)
    if x0 == int(x0) and y0 == int(y0):
        yield ("vertex", int(x0), int(y0))
    dx = x1 - x0
    dy = y1 - y0
    cx, nx, xb, sx = walk_axis(x0, x1, dx, width)
    cy, ny, yb, sy = walk_axis(y0, y1, dy, height)
    if dx == 0.0 and dy == 0.0:
        yield ("cell", pr0, pc0, 0.0, 1.0)
        return
    if (pr0, pc0) != (cy, cx):
        yield ("cell", pr0, pc0, 0.0, 0.0)
    t_prev = 0.0
    tx = (xb - x0) / dx if nx else 2.0
    ty = (yb - y0) / dy if ny else 2.0
    while nx or ny:
        if nx and ny:
            diff = tx - ty
            if -_TIE_EPS < diff < _TIE_EPS:
                order = _exact_order(xb, yb, x0, y0, x1, y1)
            else:
                order = -1 if diff < 0 else 1
        else:
            order = -1 if nx else 1
        if order == 0:
            t = min(tx, ty)
            t = t if t > t_prev else t_prev
            yield ("cell", cy, cx, t_prev, t)
            yield ("vertex", xb, yb)
            if (yb, xb) != (cy, cx) and (yb, xb) != (cy + sy, cx + sx):
                yield ("cell", yb, xb, t, t)
            cx += sx
            cy += sy
            xb += sx
            yb += sy
            nx -= 1
            ny -= 1
        elif order < 0:
            t = tx if tx > t_prev else t_prev
            if ny and t > ty:
                t = ty if ty > t_prev else t_prev
            yield ("cell", cy, cx, t_prev, t)
            cx += sx
            xb += sx
            nx -= 1
        else:
            t = ty if ty > t_prev else t_prev
            if nx and t > tx:
                t = tx if tx > t_prev else t_prev
            yield ("cell", cy, cx, t_prev, t)
            cy += sy
            yb += sy
            ny -= 1
        t_prev = t
        tx = (xb - x0) / dx if nx else 2.0
        ty = (yb - y0) / dy if ny else 2.0
    yield ("cell", cy, cx, t_prev, 1.0)
    if (pr1, pc1) != (cy, cx):
        yield ("cell", pr1, pc1, 1.0, 1.0)
    if x1 == int(x1) and y1 == int(y1):
        yield ("vertex", int(x1), int(y1))


def _in_map(x0, y0, x1, y1, width, height) -> bool:
    return 0.0 <= x0 <= width and 0.0 <= y0 <= height and 0.0 <= x1 <= width and 0.0 <= y1 <= height


def traverse(
    p: tuple[float, float], q: tuple[float, float], shape: tuple[int, int]
) -> list[tuple[int, int, float]]:
    """The cells that the closed segment p -> q traverses, in order, with lengths.

    Returns a list of (row, col, length); zero-length cells (see the module docs) are
    included, and the lengths sum to ``|pq|`` up to rounding.

    Raises
    ------
    ValueError
        If an endpoint lies outside the map [0, W] x [0, H] of ``shape`` = (H, W).

    Examples
    --------
    >>> traverse((0.5, 0.5), (2.5, 0.5), (1, 3))
    [(0, 0, 0.5), (0, 1, 1.0), (0, 2, 0.5)]
    """
    height, width = _shape(shape, "traverse")
    x0, y0 = _point(p, "traverse", "p")
    x1, y1 = _point(q, "traverse", "q")
    if not _in_map(x0, y0, x1, y1, width, height):
        raise ValueError(f"traverse: segment {p} -> {q} leaves the map [0, {width}] x [0, {height}]")
    length = math.hypot(x1 - x0, y1 - y0)
    return [
        (item[1], item[2], (item[4] - item[3]) * length)
        for item in _walk(x0, y0, x1, y1, width, height)
        if item[0] == "cell"
    ]


def segment_vertices(
    p: tuple[float, float], q: tuple[float, float], shape: tuple[int, int]
) -> list[tuple[int, int]]:
    """The grid vertices (x, y), both integers, that the closed segment p -> q contains."""
    height, width = _shape(shape, "segment_vertices")
    x0, y0 = _point(p, "segment_vertices", "p")
    x1, y1 = _point(q, "segment_vertices", "q")
    if not _in_map(x0, y0, x1, y1, width, height):
        raise ValueError(
            f"segment_vertices: segment {p} -> {q} leaves the map [0, {width}] x [0, {height}]"
        )
    out: list[tuple[int, int]] = []
    if x0 == x1 and x0 == int(x0) or y0 == y1 and y0 == int(y0):
        # Axis-parallel segment on a grid line: every integer coordinate along it.
        if x0 == x1 and x0 == int(x0):
            lo, hi = sorted((y0, y1))
            out = [(int(x0), j) for j in range(math.ceil(lo), math.floor(hi) + 1)]
            if y1 < y0:
                out.reverse()
        else:
            lo, hi = sorted((x0, x1))
            out = [(i, int(y0)) for i in range(math.ceil(lo), math.floor(hi) + 1)]
            if x1 < x0:
                out.reverse()
        return out
    for item in _walk(x0, y0, x1, y1, width, height):
        if item[0] == "vertex" and (item[1], item[2]) not in out:
            out.append((item[1], item[2]))
    return out


def valid_exact(x0, y0, x1, y1, blocked, width, height) -> bool:
    """Motion validity by the exact walk (:func:`_walk`) on a flat raster."""
    for item in _walk(x0, y0, x1, y1, width, height):
        if item[0] == "cell":
            if blocked[item[1] * width + item[2]]:
                return False
        else:
            i, j = item[1], item[2]
            if 0 < i < width and 0 < j < height and blocked[(j - 1) * width + i] and blocked[j * width + i - 1]:
                return False
    return True


def motion_valid(
    x0: float, y0: float, x1: float, y1: float, blocked, width: int, height: int
) -> bool:
    """Whether the motion (x0, y0) -> (x1, y1) is collision-free (rules in the module docs).

    ``blocked`` is the map flat in row-major order (``blocked[r * width + c]`` truthy when
    cell (r, c) is blocked), a Python list or a numpy array. Interpreted Python; see
    :func:`motion_valid_compiled` for the compiled twin that the planners use.
    """
    code = _valid_code(x0, y0, x1, y1, blocked, width, height)
    if code == 2:
        return valid_exact(x0, y0, x1, y1, blocked, width, height)
    return code == 1


def segment_valid(blocked: np.ndarray, p: tuple[float, float], q: tuple[float, float]) -> bool:
    """Whether the motion p -> q is valid on the (H, W) bool array ``blocked``.

    Same rules as :func:`motion_valid`, reading the array directly (for callers outside the
    planning loop, such as the trial engine checking the agent's next step).
    """
    blocked = _grid(blocked, "segment_valid", "blocked", "biu")
    height, width = blocked.shape
    x0, y0 = _point(p, "segment_valid", "p")
    x1, y1 = _point(q, "segment_valid", "q")
    if not _in_map(x0, y0, x1, y1, width, height):
        return False
    for item in _walk(x0, y0, x1, y1, width, height):
        if item[0] == "cell":
            if blocked[item[1], item[2]]:
                return False
        else:
            i, j = item[1], item[2]
            if 0 < i < width and 0 < j < height and blocked[j - 1, i] and blocked[j, i - 1]:
                return False
    return True


def segment_cost(cost: np.ndarray, p: tuple[float, float], q: tuple[float, float]) -> float:
    """The integral of the (H, W) cell cost field ``cost`` along p -> q.

    Raises ValueError if an endpoint is not finite or lies outside the map, or if the cost
    met along the segment is not finite (checked on the result: the field itself is not
    scanned).
    """
    cost = _grid(cost, "segment_cost", "cost")
    height, width = cost.shape
    x0, y0 = _point(p, "segment_cost", "p")
    x1, y1 = _point(q, "segment_cost", "q")
    if not _in_map(x0, y0, x1, y1, width, height):
        raise ValueError(
            f"segment_cost: segment {p} -> {q} leaves the map [0, {width}] x [0, {height}]"
        )
    length = math.hypot(x1 - x0, y1 - y0)  # as in traverse, without checking again
    total = sum(float(cost[it[1], it[2]]) * ((it[4] - it[3]) * length)
                for it in _walk(x0, y0, x1, y1, width, height) if it[0] == "cell")
    if not math.isfinite(total):
        raise ValueError(f"segment_cost: cost is not finite along {p} -> {q} (got {total})")
    return total


def path_valid(blocked: np.ndarray, points: np.ndarray) -> bool:
    """Whether every segment of the polyline ``points`` ((k, 2) of (x, y)) is valid."""
    blocked = _grid(blocked, "path_valid", "blocked", "biu")
    pts = [(float(x), float(y)) for x, y in _points(points, "path_valid")]
    if len(pts) == 1:
        return segment_valid(blocked, pts[0], pts[0])
    return all(segment_valid(blocked, a, b) for a, b in zip(pts, pts[1:]))


def path_cost(cost: np.ndarray, points: np.ndarray) -> float:
    """The integral of the cell cost field along the polyline ``points``."""
    cost = _grid(cost, "path_cost", "cost")
    pts = [(float(x), float(y)) for x, y in _points(points, "path_cost")]
    return sum(segment_cost(cost, a, b) for a, b in zip(pts, pts[1:]))


def path_length(points: np.ndarray) -> float:
    """The Euclidean length of the polyline ``points``."""
    pts = _points(points, "path_length")
    if len(pts) < 2:
        return 0.0
    return float(np.sum(np.hypot(*(pts[1:] - pts[:-1]).T)))


# --------------------------------------------------------------------------------------------
# Compiled twins of the hot paths (the same source, compiled by numba for numpy arrays).
# Called from OMPL's callbacks, numba's dispatch (~0.25 us) beats the interpreted walk
# (~0.8 us for three cells, ~0.15 us per further cell). The walks themselves live in
# grid.segments (plain Python in numba's subset, and their compiled twins), so that the
# grid package's any-angle planner integrates and validates with exactly this code.
# --------------------------------------------------------------------------------------------


def motion_valid_compiled(
    x0: float, y0: float, x1: float, y1: float, blocked: np.ndarray, width: int, height: int
) -> bool:
    """:func:`motion_valid` compiled; ``blocked`` must be a flat uint8 (or bool) numpy array
    of ``width * height`` cells (ValueError otherwise)."""
    code = _valid_code_compiled(x0, y0, x1, y1, blocked, width, height)
    if code == 2:
        return valid_exact(x0, y0, x1, y1, blocked, width, height)
    return code == 1


def _direct_entry(dispatcher, raster_type):
    """The compiled function for (4 x float64, raster_type[::1], int64, int64), called
    without numba's type dispatch (about 0.15 us less per call). Arguments are converted
    to exactly those types: the raster MUST be a C-contiguous 1-D array of that dtype."""
    return dispatcher.compile((numba.float64,) * 4 + (raster_type[::1], numba.int64, numba.int64))


#: Hot-path entries used by the OMPL callbacks: a flat C-contiguous uint8 / float64 array.
valid_code_entry = _direct_entry(_valid_code_compiled, numba.uint8)
motion_cost_entry = _direct_entry(motion_cost_compiled, numba.float64)


@numba.njit(cache=True, nogil=True)
def _batch_costs(a, b, cost, width, height):
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = motion_cost_compiled(a[i, 0], a[i, 1], b[i, 0], b[i, 1], cost, width, height)
    return out


@numba.njit(cache=True, nogil=True)
def _batch_codes(a, b, blocked, width, height):
    out = np.empty(a.shape[0], dtype=np.int8)
    for i in range(a.shape[0]):
        out[i] = _valid_code_compiled(a[i, 0], a[i, 1], b[i, 0], b[i, 1], blocked, width, height)
    return out


def _check_motions(a, b, fn: str) -> tuple[np.ndarray, np.ndarray]:
    """Motion endpoints a[i] -> b[i]: two finite (n, 2) float64 arrays of one shape."""
    a = _points(a, fn, "a")
    b = _points(b, fn, "b")
    if a.shape != b.shape:
        raise ValueError(f"{fn}: a has shape {a.shape} but b has {b.shape}")
    return a, b


def motion_costs(a: np.ndarray, b: np.ndarray, cost: np.ndarray, width: int, height: int) -> np.ndarray:
    """:func:`motion_cost` of every motion a[i] -> b[i] ((n, 2) arrays), compiled.

    Raises ValueError if a and b differ in shape, a point is not finite or lies outside the
    map, or ``cost`` does not hold ``width * height`` cells.
    """
    width, height = _size(width, height, "motion_costs")
    a, b = _check_motions(a, b, "motion_costs")
    for name, arr in (("a", a), ("b", b)):
        if arr.size and not (arr.min() >= 0.0 and arr[:, 0].max() <= width and arr[:, 1].max() <= height):
            raise ValueError(f"motion_costs: {name} has points outside the map [0, {width}] x [0, {height}]")
    cost = _raster(cost, width, height, "motion_costs", "cost", np.float64)
    return _batch_costs(a, b, cost, width, height)


def motions_valid(a: np.ndarray, b: np.ndarray, blocked: np.ndarray, width: int, height: int) -> np.ndarray:
    """:func:`motion_valid` of every motion a[i] -> b[i] ((n, 2) arrays), compiled.

    Raises ValueError if a and b differ in shape, a point is not finite, or ``blocked`` does
    not hold ``width * height`` cells (points outside the map give False).
    """
    width, height = _size(width, height, "motions_valid")
    a, b = _check_motions(a, b, "motions_valid")
    flat = _raster(blocked, width, height, "motions_valid", "blocked", np.uint8)
    codes = _batch_codes(a, b, flat, int(width), int(height))
    out = codes == 1
    for i in np.nonzero(codes == 2)[0]:
        out[i] = valid_exact(a[i, 0], a[i, 1], b[i, 0], b[i, 1], flat, width, height)
    return out


@numba.njit(cache=True, nogil=True)
def _cell_path_integral(cells, phi):
    h, w = phi.shape
    for i in range(cells.shape[0]):
        if not (0 <= cells[i, 0] < h and 0 <= cells[i, 1] < w):
            raise ValueError("cell_path_integral: a cell lies outside phi")
    length = 0.0
    risk = 0.0
    for i in range(cells.shape[0] - 1):
        r0, c0, r1, c1 = cells[i, 0], cells[i, 1], cells[i + 1, 0], cells[i + 1, 1]
        step = math.sqrt(float((r1 - r0) * (r1 - r0) + (c1 - c0) * (c1 - c0)))
        length += step
        risk += 0.5 * step * (phi[r0, c0] + phi[r1, c1])
    return length, risk


def cell_path_integral(cells: np.ndarray, phi: np.ndarray) -> tuple[float, float]:
    """(length, integral of ``phi``) of the polyline through the centres of a grid path.

    A move between adjacent cells (orthogonal or diagonal) spends half its length in each of
    its two cells, so the integral over the raster is a closed-form sum.

    Examples
    --------
    >>> cell_path_integral(np.array([[0, 0], [0, 1], [1, 2]]), np.ones((2, 3)))
    (2.414213562373095, 2.414213562373095)
    """
    cells = np.ascontiguousarray(cells, dtype=np.int64)
    phi = np.ascontiguousarray(phi, dtype=np.float64)
    if cells.ndim != 2 or cells.shape[1] != 2:
        raise ValueError(f"cell_path_integral: cells must have shape (k, 2), got {cells.shape}")
    if phi.ndim != 2:
        raise ValueError(f"cell_path_integral: phi must be 2-D, got shape {phi.shape}")
    length, risk = _cell_path_integral(cells, phi)
    return float(length), float(risk)
