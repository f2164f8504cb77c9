"""Exact geometry of straight segments over a unit-cell raster, compiled: the cost integral
and the validity of a point robot and of a disc robot.

The one implementation of these walks: :mod:`srah_ompl.base.raster` (the OMPL objective and
motion validator) and :mod:`srah_ompl.base.footprint` (the disc robot) use these functions,
and so does the any-angle planner of :mod:`grid.theta`. The conventions (cells are half-open
unit squares, which cells a segment traverses, the corner rule, the disc's tie rule) are
written out in those two modules' docstrings.

Every raster here is flat in row-major order (``flat[r * W + c]``); numpy arrays for the
compiled functions. :func:`motion_cost` and :func:`valid_code` are plain Python in the subset
that numba compiles, so the same source also runs interpreted over flat Python lists (the
readable reference); ``*_compiled`` are their compiled twins.

Examples
--------
>>> import numpy as np
>>> cost = np.array([1.0, 2.0, 3.0])           # a 1 x 3 map
>>> motion_cost_compiled(0.5, 0.5, 2.5, 0.5, cost, 3, 1)  # 0.5 * 1 + 1 * 2 + 0.5 * 3
4.0
>>> int(valid_code_compiled(0.5, 0.5, 2.5, 0.5, np.array([0, 1, 0], np.uint8), 3, 1))
0
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.extending import register_jitable

__all__ = [
    "cell_index",
    "walk_axis",
    "motion_cost",
    "motion_cost_compiled",
    "valid_code",
    "valid_code_compiled",
    "pt_box_d2",
    "pt_seg_d2",
    "seg_box_near",
    "point_free",
    "segment_free",
    "row_prefix",
]


# ------------------------------------------------------------------ point robot: the raster walk

@register_jitable
def cell_index(p, size):
    """The column (or row) of the cell holding coordinate p in [0, size]: the far edge
    belongs to the last cell."""
    c = int(p)
    return c if c < size else size - 1


@register_jitable
def walk_axis(p0, p1, d, size):
    """The walk along one axis of a segment from p0 to p1 (d = p1 - p0) over ``size`` cells:
    ``(first cell, grid lines crossed, first line crossed, step)``.

    A segment leaving p0 backwards from a grid line starts in the cell behind it, and one
    ending on a grid line does not cross it; a coordinate at the map's far edge lies in the
    last cell. Plain Python that numba inlines into the compiled walks (``register_jitable``);
    the exact walk of :mod:`srah_ompl.base.raster` calls it too.

    Examples
    --------
    >>> walk_axis(2.0, 0.5, -1.5, 4)  # from a grid line backwards: cell 1, crossing line 1
    (1, 1, 1, -1)
    >>> walk_axis(0.5, 3.0, 2.5, 4)  # ending on line 3: lines 1 and 2 crossed
    (0, 2, 1, 1)
    """
    c0 = int(p0)
    c1 = int(p1)
    first = cell_index(p0, size)
    if d > 0.0:
        return first, (c1 - 1 if p1 == c1 else c1) - first, first + 1, 1
    if d < 0.0:
        cell = c0 - 1 if p0 == c0 else first
        return cell, cell - c1, cell, -1
    return first, 0, 0, 0


def valid_code(x0, y0, x1, y1, blocked, width, height):
    """Motion validity without exact arithmetic: 1 valid, 0 invalid, 2 undecided.

    2 means two grid-line crossings are too close to order in floats (the segment passes
    through or within rounding of a grid vertex); the caller then decides exactly. Written
    in the subset of Python that numba compiles, so the same code runs interpreted on flat
    lists and compiled on numpy arrays. Raises ValueError unless ``blocked`` holds
    ``width * height`` cells (the compiled code indexes without bounds checks).
    """
    if width < 1 or height < 1 or len(blocked) != width * height:
        raise ValueError("motion_valid: blocked must hold width * height cells, width and "
                         "height >= 1; got (len(blocked), width, height) =",
                         len(blocked), width, height)
    if not (0.0 <= x0 <= width and 0.0 <= y0 <= height and 0.0 <= x1 <= width and 0.0 <= y1 <= height):
        return 0
    c0 = int(x0)
    r0 = int(y0)
    c1 = int(x1)
    r1 = int(y1)
    pc0 = cell_index(x0, width)
    pr0 = cell_index(y0, height)
    pc1 = cell_index(x1, width)
    pr1 = cell_index(y1, height)
    if blocked[pr0 * width + pc0] or blocked[pr1 * width + pc1]:
        return 0
    if x0 == c0 and y0 == r0 and 0 < c0 < width and 0 < r0 < height:
        if blocked[(r0 - 1) * width + c0] and blocked[r0 * width + c0 - 1]:
            return 0
    if x1 == c1 and y1 == r1 and 0 < c1 < width and 0 < r1 < height:
        if blocked[(r1 - 1) * width + c1] and blocked[r1 * width + c1 - 1]:
            return 0
    if pc0 == pc1 and pr0 == pr1:
        return 1  # a cell is convex: the whole segment lies in it
    dx = x1 - x0
    dy = y1 - y0
    cx, nx, xb, sx = walk_axis(x0, x1, dx, width)
    cy, ny, yb, sy = walk_axis(y0, y1, dy, height)
    k = cy * width + cx
    if blocked[k]:
        return 0
    sk = sy * width
    # The nearer grid-line crossing first, as in motion_cost; crossings nearer each other
    # than 1e-12 are left to the exact decision.
    tx = (xb - x0) / dx if nx else math.inf
    ty = (yb - y0) / dy if ny else math.inf
    while nx or ny:
        diff = tx - ty
        if diff <= -1e-12:
            k += sx
            xb += sx
            nx -= 1
            tx = (xb - x0) / dx if nx else math.inf
        elif diff >= 1e-12:
            k += sk
            yb += sy
            ny -= 1
            ty = (yb - y0) / dy if ny else math.inf
        else:
            return 2
        if blocked[k]:
            return 0
    return 1

#: :func:`valid_code` compiled; ``blocked`` a flat uint8 (or bool) numpy array.
valid_code_compiled = numba.njit(cache=True, nogil=True)(valid_code)


def motion_cost(x0: float, y0: float, x1: float, y1: float, cost, width: int, height: int) -> float:
    """The exact integral of the cell cost field along (x0, y0) -> (x1, y1).

    ``cost`` is the cost of every cell as a flat row-major list. Both endpoints must lie in
    the map, and ``cost`` must hold ``width * height`` cells (ValueError otherwise; a few
    comparisons, also in the compiled twins). Blocked cells count with whatever cost the
    field gives them; validity is :func:`valid_code`'s business.
    """
    if not (0.0 <= x0 <= width and 0.0 <= y0 <= height and 0.0 <= x1 <= width and 0.0 <= y1 <= height):
        raise ValueError("motion_cost: an endpoint is not finite or lies outside the map "
                         "[0, width] x [0, height]; got (x0, y0, x1, y1, width, height) =",
                         x0, y0, x1, y1, width, height)
    if width < 1 or height < 1 or len(cost) != width * height:
        raise ValueError("motion_cost: cost must hold width * height cells, width and height "
                         ">= 1; got (len(cost), width, height) =", len(cost), width, height)
    dx = x1 - x0
    dy = y1 - y0
    length = math.hypot(dx, dy)
    pc0 = cell_index(x0, width)
    pr0 = cell_index(y0, height)
    pc1 = cell_index(x1, width)
    pr1 = cell_index(y1, height)
    if pc0 == pc1 and pr0 == pr1:
        return cost[pr0 * width + pc0] * length
    cx, nx, xb, sx = walk_axis(x0, x1, dx, width)
    cy, ny, yb, sy = walk_axis(y0, y1, dy, height)
    k = cy * width + cx
    if not nx and not ny:
        return cost[k] * length
    # Breakpoints at the grid lines, the nearer crossing first (an axis crossed no more
    # has its next crossing at infinity).
    sk = sy * width
    acc = 0.0
    t_prev = 0.0
    tx = (xb - x0) / dx if nx else math.inf
    ty = (yb - y0) / dy if ny else math.inf
    while nx or ny:
        if tx <= ty:
            acc += cost[k] * (tx - t_prev)
            t_prev = tx
            k += sx
            xb += sx
            nx -= 1
            tx = (xb - x0) / dx if nx else math.inf
        else:
            acc += cost[k] * (ty - t_prev)
            t_prev = ty
            k += sk
            yb += sy
            ny -= 1
            ty = (yb - y0) / dy if ny else math.inf
    return (acc + cost[k] * (1.0 - t_prev)) * length

#: :func:`motion_cost` compiled; ``cost`` must be a flat float64 numpy array.
motion_cost_compiled = numba.njit(cache=True, nogil=True)(motion_cost)


# ------------------------------------------------------------------ disc robot

@numba.njit(cache=True, nogil=True, inline="always")
def pt_box_d2(x, y, bx, by):
    """Squared distance from (x, y) to the closed square [bx, bx + 1] x [by, by + 1]."""
    dx = bx - x
    if dx < 0.0:
        dx = x - (bx + 1.0)
        if dx < 0.0:
            dx = 0.0
    dy = by - y
    if dy < 0.0:
        dy = y - (by + 1.0)
        if dy < 0.0:
            dy = 0.0
    return dx * dx + dy * dy


@numba.njit(cache=True, nogil=True, inline="always")
def pt_seg_d2(px, py, x0, y0, dx, dy, l2):
    """Squared distance from (px, py) to the segment (x0, y0) + t (dx, dy), t in [0, 1]."""
    ex = px - x0
    ey = py - y0
    if l2 > 0.0:
        t = (ex * dx + ey * dy) / l2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
        ex = px - (x0 + t * dx)
        ey = py - (y0 + t * dy)
    return ex * ex + ey * ey


@numba.njit(cache=True, nogil=True)
def seg_box_near(x0, y0, x1, y1, bx, by, r2):
    """Whether the segment comes closer than sqrt(r2) to the unit square at (bx, by)."""
    if pt_box_d2(x0, y0, bx, by) < r2 or pt_box_d2(x1, y1, bx, by) < r2:
        return True
    dx = x1 - x0
    dy = y1 - y0
    l2 = dx * dx + dy * dy
    bx1 = bx + 1.0
    by1 = by + 1.0
    if (pt_seg_d2(bx, by, x0, y0, dx, dy, l2) < r2 or pt_seg_d2(bx1, by, x0, y0, dx, dy, l2) < r2
            or pt_seg_d2(bx, by1, x0, y0, dx, dy, l2) < r2
            or pt_seg_d2(bx1, by1, x0, y0, dx, dy, l2) < r2):
        return True
    # Disjoint unless they intersect (distance 0): separating axes x, y and the normal.
    if max(x0, x1) < bx or min(x0, x1) > bx1 or max(y0, y1) < by or min(y0, y1) > by1:
        return False
    s0 = dx * (by - y0) - dy * (bx - x0)
    s1 = dx * (by - y0) - dy * (bx1 - x0)
    s2 = dx * (by1 - y0) - dy * (bx - x0)
    s3 = dx * (by1 - y0) - dy * (bx1 - x0)
    if s0 > 0.0 and s1 > 0.0 and s2 > 0.0 and s3 > 0.0:
        return False
    if s0 < 0.0 and s1 < 0.0 and s2 < 0.0 and s3 < 0.0:
        return False
    return True


@numba.njit(cache=True, nogil=True)
def point_free(x, y, blocked, prefix, width, height, radius):
    """Disc validity of (x, y) (r > 0); ``prefix`` holds per-row prefix sums, W + 1 a row."""
    if not (radius <= x <= width - radius and radius <= y <= height - radius):
        return False
    r2 = radius * radius
    j0 = int(math.floor(y - radius)) - 1
    j1 = int(math.floor(y + radius)) + 1
    c0 = int(math.floor(x - radius)) - 1
    c1 = int(math.floor(x + radius)) + 1
    if j0 < 0:
        j0 = 0
    if j1 > height - 1:
        j1 = height - 1
    if c0 < 0:
        c0 = 0
    if c1 > width - 1:
        c1 = width - 1
    w1 = width + 1
    for j in range(j0, j1 + 1):
        base = j * w1
        if prefix[base + c1 + 1] == prefix[base + c0]:
            continue
        dy = j - y
        if dy < 0.0:
            dy = y - (j + 1.0)
            if dy < 0.0:
                dy = 0.0
        dy2 = dy * dy
        if dy2 >= r2:
            continue
        row = j * width
        for c in range(c0, c1 + 1):
            if blocked[row + c]:
                dx = c - x
                if dx < 0.0:
                    dx = x - (c + 1.0)
                    if dx < 0.0:
                        dx = 0.0
                if dx * dx + dy2 < r2:
                    return False
    return True


@numba.njit(cache=True, nogil=True)
def segment_free(x0, y0, x1, y1, blocked, prefix, width, height, radius):
    """Disc validity of the motion (x0, y0) -> (x1, y1) (r > 0)."""
    if not (radius <= x0 <= width - radius and radius <= y0 <= height - radius
            and radius <= x1 <= width - radius and radius <= y1 <= height - radius):
        return False
    if x0 == x1 and y0 == y1:
        return point_free(x0, y0, blocked, prefix, width, height, radius)
    r2 = radius * radius
    dx = x1 - x0
    dy = y1 - y0
    ylo = min(y0, y1)
    yhi = max(y0, y1)
    j0 = int(math.floor(ylo - radius)) - 1
    j1 = int(math.floor(yhi + radius)) + 1
    if j0 < 0:
        j0 = 0
    if j1 > height - 1:
        j1 = height - 1
    reach = radius + 1e-9 * (1.0 + width + height)
    w1 = width + 1
    for j in range(j0, j1 + 1):
        lo = j - reach
        hi = j + 1.0 + reach
        if dy == 0.0:
            if y0 < lo or y0 > hi:
                continue
            xa = min(x0, x1)
            xb = max(x0, x1)
        else:
            ta = (lo - y0) / dy
            tb = (hi - y0) / dy
            if ta > tb:
                ta, tb = tb, ta
            if ta < 0.0:
                ta = 0.0
            if tb > 1.0:
                tb = 1.0
            if ta > tb:
                continue
            xa = x0 + dx * ta
            xb = x0 + dx * tb
            if xa > xb:
                xa, xb = xb, xa
        c0 = int(math.floor(xa - radius)) - 1
        c1 = int(math.floor(xb + radius)) + 1
        if c0 < 0:
            c0 = 0
        if c1 > width - 1:
            c1 = width - 1
        base = j * w1
        if prefix[base + c1 + 1] == prefix[base + c0]:
            continue
        row = j * width
        fj = float(j)
        for c in range(c0, c1 + 1):
            if blocked[row + c] and seg_box_near(x0, y0, x1, y1, float(c), fj, r2):
                return False
    return True


@numba.njit(cache=True, nogil=True)
def row_prefix(blocked, prefix, width, height):
    for j in range(height):
        acc = 0
        base = j * (width + 1)
        prefix[base] = 0
        for c in range(width):
            acc += blocked[j * width + c]
            prefix[base + c + 1] = acc
