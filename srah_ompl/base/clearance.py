"""Clearance: the Euclidean distance from a segment to the nearest blocked cell."""

from __future__ import annotations

import math

import numba
import numpy as np

from grid._checks import _map, _number, _point

__all__ = ["segment_clearance", "CLEARANCE_CAP"]

#: Clearance is searched within this many cells of the segment and capped there.
CLEARANCE_CAP = 5.0


@numba.njit(cache=True)
def _point_segment(px, py, x0, y0, x1, y1):
    dx, dy = x1 - x0, y1 - y0
    d2 = dx * dx + dy * dy
    t = 0.0 if d2 == 0.0 else min(1.0, max(0.0, ((px - x0) * dx + (py - y0) * dy) / d2))
    ex, ey = x0 + t * dx - px, y0 + t * dy - py
    return math.sqrt(ex * ex + ey * ey)


@numba.njit(cache=True)
def _point_box(px, py, bx, by):
    ex = max(bx - px, 0.0, px - (bx + 1.0))
    ey = max(by - py, 0.0, py - (by + 1.0))
    return math.sqrt(ex * ex + ey * ey)


#: A blocked square whose gap to the segment's bounding box exceeds the best distance so far by
#: more than this (cells) cannot lower it, whatever the rounding of its exact distance; it is
#: passed by without computing that distance.
_PRUNE_MARGIN = 1e-6


@numba.njit(cache=True)
def _clearance(blocked, x0, y0, x1, y1, cap):
    h, w = blocked.shape
    xa, xb = min(x0, x1), max(x0, x1)
    ya, yb = min(y0, y1), max(y0, y1)
    c_lo = max(int(math.floor(xa - cap)), 0)
    c_hi = min(int(math.floor(xb + cap)), w - 1)
    r_lo = max(int(math.floor(ya - cap)), 0)
    r_hi = min(int(math.floor(yb + cap)), h - 1)
    best = cap
    if r_lo > r_hi or c_lo > c_hi:
        return best
    # The rows nearest the segment first, outwards (their gap to it only grows), so that the
    # best distance falls early and the rows and squares too far to lower it are passed by.
    # A minimum does not depend on the order: the same number as over the whole box.
    r_mid = min(max(int(math.floor(ya)), r_lo), r_hi)
    for r in range(r_mid, r_hi + 1):
        gy = max(r - yb, 0.0)
        if gy > best + _PRUNE_MARGIN:
            break
        best = _clearance_row(blocked, r, gy, c_lo, c_hi, x0, y0, x1, y1, xa, xb, best)
    for r in range(r_mid - 1, r_lo - 1, -1):
        gy = max(ya - (r + 1.0), 0.0)
        if gy > best + _PRUNE_MARGIN:
            break
        best = _clearance_row(blocked, r, gy, c_lo, c_hi, x0, y0, x1, y1, xa, xb, best)
    return best


@numba.njit(cache=True)
def _clearance_row(blocked, r, gy, c_lo, c_hi, x0, y0, x1, y1, xa, xb, best):
    """:func:`_clearance` over the blocked squares of row ``r`` (its gap ``gy`` to the
    segment's bounding box, whose columns span [xa, xb])."""
    for c in range(c_lo, c_hi + 1):
        if not blocked[r, c]:
            continue
        bx, by = float(c), float(r)
        gx = max(bx - xb, 0.0, xa - (bx + 1.0))
        lim = best + _PRUNE_MARGIN
        if gx * gx + gy * gy > lim * lim:  # a lower bound of its distance: it cannot win
            continue
        # segment and square disjoint: the minimum is at a segment end or a square corner
        d = min(_point_box(x0, y0, bx, by), _point_box(x1, y1, bx, by))
        for k in range(4):
            cx, cy = bx + (k & 1), by + (k >> 1)
            d = min(d, _point_segment(cx, cy, x0, y0, x1, y1))
        best = min(best, d)
    return best


def segment_clearance(blocked: np.ndarray, p: tuple[float, float], q: tuple[float, float],
                      cap: float = CLEARANCE_CAP) -> float:
    """Distance from segment p -> q to the nearest blocked cell (unit squares), at most ``cap``.

    Exact for a segment that does not cross a blocked cell, as every valid motion does.

    Examples
    --------
    >>> b = np.zeros((3, 3), bool); b[1, 2] = True
    >>> segment_clearance(b, (0.5, 0.5), (0.5, 2.5))
    1.5

    Raises
    ------
    TypeError, ValueError
        If ``blocked`` is not a 2-D bool or integer array, p or q is not a finite point of
        the map [0, W] x [0, H], or ``cap`` is not a finite number >= 0.
    """
    blocked, x0, y0, x1, y1, cap = _check_segment(blocked, p, q, cap)
    return float(_clearance(blocked, x0, y0, x1, y1, cap))


def _check_segment(blocked, p, q, cap):
    """The arguments of :func:`segment_clearance`, checked (O(1) for a bool array)."""
    fn = "segment_clearance"
    blocked = _map(blocked, fn, kinds="biu")
    h, w = blocked.shape
    out = []
    for name, pt in (("p", p), ("q", q)):
        x, y = _point(pt, fn, name)
        if not (0.0 <= x <= w and 0.0 <= y <= h):
            raise ValueError(f"{fn}: {name} must be a finite point of the map [0, {w}] x [0, {h}], "
                             f"got {pt!r}")
        out += (x, y)
    return blocked, out[0], out[1], out[2], out[3], _number(cap, fn, "cap")
