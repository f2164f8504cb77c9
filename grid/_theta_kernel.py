"""Compiled kernel behind :mod:`grid.theta`; the caller validates the arguments.

Vertices are the cell centres, flat index ``row * W + col``, plus one extra vertex ``H * W``
for a start point that is not a cell centre. Segments are integrated and checked by the one
implementation in :mod:`grid.segments`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from grid import _heap as heap
from grid._kernels import DCOL, DROW
from grid.segments import motion_cost_compiled, segment_free, valid_code_compiled


@numba.njit(cache=True, nogil=True)
def lattice_valid(x0, y0, x1, y1, flat, width):
    """Point-robot validity of a segment between two cell centres, in exact integer
    arithmetic (the raster rules of :mod:`srah_ompl.base.raster`, corner rule included).

    Decides what :func:`grid.segments.valid_code` leaves undecided (code 2): a segment
    through, or within rounding of, a grid vertex. Centres are half-integers, so the
    crossing parameters are compared exactly on the doubled lattice.
    """
    c0 = int(x0)
    r0 = int(y0)
    c1 = int(x1)
    r1 = int(y1)
    sx = 1 if c1 > c0 else (-1 if c1 < c0 else 0)
    sy = 1 if r1 > r0 else (-1 if r1 < r0 else 0)
    nx = abs(c1 - c0)
    ny = abs(r1 - r0)
    adx = 2 * nx  # |dx| and |dy| on the doubled lattice
    ady = 2 * ny
    cx = c0
    cy = r0
    xb = cx + 1 if sx > 0 else cx
    yb = cy + 1 if sy > 0 else cy
    if flat[cy * width + cx]:
        return False
    while nx > 0 or ny > 0:
        if nx > 0 and ny > 0:
            # t_x = |2 xb - (2 c0 + 1)| / adx against t_y, cross-multiplied.
            ax = abs(2 * xb - (2 * c0 + 1))
            ay = abs(2 * yb - (2 * r0 + 1))
            diff = ax * ady - ay * adx
        elif nx > 0:
            diff = -1
        else:
            diff = 1
        if diff == 0:  # through the vertex (xb, yb)
            if sx == sy:
                if flat[(yb - 1) * width + xb] and flat[yb * width + xb - 1]:
                    return False
            elif flat[yb * width + xb]:
                return False
            cx += sx
            cy += sy
            xb += sx
            yb += sy
            nx -= 1
            ny -= 1
        elif diff < 0:
            cx += sx
            xb += sx
            nx -= 1
        else:
            cy += sy
            yb += sy
            ny -= 1
        if flat[cy * width + cx]:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def segment_ok(x0, y0, x1, y1, flat, prefix, width, height, radius, lattice):
    """Motion validity as the OMPL planners decide it: the disc kernel for ``radius > 0``,
    the raster walk otherwise. A walk left undecided (code 2) is decided exactly when both
    ends are cell centres (``lattice``) and counts as invalid otherwise (conservative)."""
    if radius > 0.0:
        return segment_free(x0, y0, x1, y1, flat, prefix, width, height, radius)
    code = valid_code_compiled(x0, y0, x1, y1, flat, width, height)
    if code == 2:
        if lattice:
            return lattice_valid(x0, y0, x1, y1, flat, width)
        return False
    return code == 1


@numba.njit(cache=True, nogil=True, inline="always")
def adjacent_ok(ur, uc, vr, vc, flat, width):
    """Point-robot validity of the move between the centres of two adjacent cells, the first
    free: the second free and, for a diagonal, the corner rule at the shared vertex."""
    if flat[vr * width + vc]:
        return False
    dr = vr - ur
    dc = vc - uc
    if dr == 0 or dc == 0:
        return True
    i = max(uc, vc)
    j = max(ur, vr)
    if dr == dc:
        return not (flat[(j - 1) * width + i] and flat[j * width + i - 1])
    return not flat[j * width + i]


@numba.njit(cache=True, nogil=True, inline="always")
def _xy(k, n, sx, sy, width):
    if k == n:
        return sx, sy
    return (k % width) + 0.5, (k // width) + 0.5


@numba.njit(cache=True, nogil=True)
def _grown(a):
    """``a`` in an array twice as long."""
    out = np.empty(2 * a.shape[0], dtype=a.dtype)
    out[: a.shape[0]] = a
    return out


@numba.njit(cache=True, nogil=True)
def theta_search(flat, prefix, radius, cost, width, height, sx, sy, gr, gc, weight):
    """Theta* from the point (sx, sy) to the centre of cell (gr, gc), shortcuts kept only
    when their exact cost is no larger (see :mod:`grid.theta`).

    Returns ``(found, points, cost, expanded)``; ``points`` is (k, 2) of (x, y).
    """
    n = width * height
    g = np.full(n + 1, np.inf)
    parent = np.full(n + 1, -1, dtype=np.int64)
    state = np.zeros(n + 1, dtype=np.uint8)  # 0 new, 1 open, 2 closed
    scol = min(int(sx), width - 1)
    srow = min(int(sy), height - 1)
    extra = not (sx == scol + 0.5 and sy == srow + 0.5)
    start = n if extra else srow * width + scol
    goal = gr * width + gc
    gx = gc + 0.5
    gy = gr + 0.5
    g[start] = 0.0
    parent[start] = start
    state[start] = 1
    h0 = math.hypot(sx - gx, sy - gy)
    # The heap of grid._heap: entries (f, h, push counter), the counter's vertex in hv_of
    # (ties on (f, h) go to the entry pushed first); it grows when the pushes fill it.
    cap = 4 * (n + 1)
    hf = np.empty(cap)
    hh = np.empty(cap)
    hi = np.empty(cap, dtype=np.int64)
    hv_of = np.empty(cap, dtype=np.int64)
    no_pos = np.empty(0, dtype=np.int64)
    hv_of[0] = start
    heap.push(hf, hh, hi, no_pos, 0, weight * h0, h0, 0)
    n_heap = 1
    pushed = 1
    expanded = 0
    found = False
    while n_heap > 0:
        u = hv_of[hi[0]]
        n_heap -= 1
        heap.pop(hf, hh, hi, no_pos, n_heap)
        if state[u] == 2:
            continue
        state[u] = 2
        expanded += 1
        if u == goal:
            found = True
            break
        ux, uy = _xy(u, n, sx, sy, width)
        gu = g[u]
        p = parent[u]
        px, py = _xy(p, n, sx, sy, width)
        gp = g[p]
        if u == n:
            ur = srow
            uc = scol
            moves = 9
        else:
            ur = u // width
            uc = u % width
            moves = 8
        for m in range(moves):
            if m == 8:
                vr = ur
                vc = uc
            else:
                vr = ur + DROW[m]
                vc = uc + DCOL[m]
                if vr < 0 or vr >= height or vc < 0 or vc >= width:
                    continue
            v = vr * width + vc
            if state[v] == 2:
                continue
            vx = vc + 0.5
            vy = vr + 0.5
            if radius > 0.0 or u == n:
                ok = segment_ok(ux, uy, vx, vy, flat, prefix, width, height, radius, u != n)
            else:
                ok = adjacent_ok(ur, uc, vr, vc, flat, width)
            if not ok:
                continue
            best = gu + motion_cost_compiled(ux, uy, vx, vy, cost, width, height)
            via = u
            if p != u and not (state[v] == 1 and parent[v] == p):
                # The shortcut from u's parent costs at least its length (density >= 1);
                # an open v whose parent is already p holds that shortcut's cost.
                bound = gp + math.hypot(vx - px, vy - py)
                if bound <= best and (state[v] != 1 or bound < g[v]):
                    if segment_ok(px, py, vx, vy, flat, prefix, width, height, radius, p != n):
                        c2 = gp + motion_cost_compiled(px, py, vx, vy, cost, width, height)
                        if c2 <= best:
                            best = c2
                            via = p
            if state[v] == 1 and best >= g[v]:
                continue
            g[v] = best
            parent[v] = via
            state[v] = 1
            hv = math.hypot(vx - gx, vy - gy)
            if pushed == hv_of.shape[0]:
                hf = _grown(hf)
                hh = _grown(hh)
                hi = _grown(hi)
                hv_of = _grown(hv_of)
            hv_of[pushed] = v
            heap.push(hf, hh, hi, no_pos, n_heap, best + weight * hv, hv, pushed)
            pushed += 1
            n_heap += 1
    if not found:
        return False, np.empty((0, 2)), np.inf, expanded
    k = 1
    v = goal
    while parent[v] != v:
        v = parent[v]
        k += 1
    pts = np.empty((k, 2))
    v = goal
    for i in range(k - 1, -1, -1):
        x, y = _xy(v, n, sx, sy, width)
        pts[i, 0] = x
        pts[i, 1] = y
        v = parent[v]
    return True, pts, g[goal], expanded
