"""Compiled search kernels behind :mod:`grid.search`; the callers validate the arguments.

Nodes are flat indices ``row * W + col``. Every kernel returns ``(status, cells, cost,
expanded)``: ``status`` is 1 (path found), 0 (no path), -1 (a negative or NaN phi was met)
or 2 (the heap ran out of room; retry with more entries), and ``cells`` is a (k, 2) int64
array of (row, col), start first (empty unless found).

The searches work in caller-supplied buffers (see :func:`buffers`) instead of allocating
per call: on large maps, first-touch page faults on fresh arrays cost more than the search
itself. Node state lives in a stamp array: a node is open in the current search when its
stamp equals ``tag`` and closed when it equals ``tag + 1``, where ``tag`` grows by 2 per search
(kept in ``ibuf[0]``), so nothing needs clearing between searches.
"""

from __future__ import annotations

import numba
import numpy as np

from grid import _heap as heap

SQRT2 = float(np.sqrt(2.0))

# (drow, dcol) in the fixed neighbour order: 4 orthogonal moves, then the diagonals.
DROW = np.array([1, 0, -1, 0, 1, -1, -1, 1], dtype=np.int64)
DCOL = np.array([0, 1, 0, -1, 1, 1, -1, -1], dtype=np.int64)


def buffers(cells: int, entries: int) -> tuple[np.ndarray, np.ndarray]:
    """Return fresh search buffers for ``cells`` map cells and ``entries`` heap entries.

    ``fbuf`` holds g per cell, then the heap entries' f and h. ``ibuf`` holds a header
    (tag, cells, entries), then stamps and parents per cell, then the heap entries' nodes
    and the heap itself.
    """
    fbuf = np.empty(cells + 2 * entries, dtype=np.float64)
    ibuf = np.zeros(3 + 2 * cells + 2 * entries, dtype=np.int64)
    ibuf[1] = cells
    ibuf[2] = entries
    return fbuf, ibuf


@numba.njit(cache=True, inline="always")
def _heuristic(r, c, gr, gc, diagonal):
    dr = abs(r - gr)
    dc = abs(c - gc)
    if diagonal:
        if dr < dc:
            return dc + (SQRT2 - 1.0) * dr
        return dr + (SQRT2 - 1.0) * dc
    return float(dr + dc)


@numba.njit(cache=True)
def _trace(parent, goal, w):
    k = 1
    n = goal
    while parent[n] != n:
        n = parent[n]
        k += 1
    cells = np.empty((k, 2), dtype=np.int64)
    n = goal
    for i in range(k - 1, -1, -1):
        cells[i, 0] = n // w
        cells[i, 1] = n % w
        n = parent[n]
    return cells


@numba.njit(cache=True)
def best_first(blocked, sr, sc, gr, gc, phi, g_weight, h_weight, diagonal, fbuf, ibuf):
    """Best-first search with priority ``g_weight * g + h_weight * h``.

    With ``g_weight == 0`` (greedy) an open node's priority never changes, so a shorter way
    to it only updates its parent and g instead of pushing a new entry.
    """
    h_, w_ = blocked.shape
    n_cells = h_ * w_
    use_phi = phi.shape[0] > 0
    n_moves = 8 if diagonal else 4
    repush = g_weight != 0.0

    tag = ibuf[0] + 2
    ibuf[0] = tag
    closed = tag + 1
    nc = ibuf[1]
    cap = ibuf[2]
    stamp = ibuf[3 : 3 + n_cells]
    parent = ibuf[3 + nc : 3 + nc + n_cells]
    g = fbuf[:n_cells]
    # The heap of grid._heap: entries (f, h, push counter), the counter's node in hn (so
    # ties on (f, h) go to the entry pushed first). Improved nodes are pushed again; their
    # outdated entries are skipped when popped.
    hn = ibuf[3 + 2 * nc : 3 + 2 * nc + cap]
    hi = ibuf[3 + 2 * nc + cap : 3 + 2 * nc + 2 * cap]
    hf = fbuf[nc : nc + cap]
    hh = fbuf[nc + cap : nc + 2 * cap]
    no_pos = ibuf[:0]

    start = sr * w_ + sc
    goal = gr * w_ + gc
    g[start] = 0.0
    parent[start] = start
    stamp[start] = tag
    h0 = _heuristic(sr, sc, gr, gc, diagonal)
    hn[0] = start
    heap.push(hf, hh, hi, no_pos, 0, h_weight * h0, h0, 0)
    n_pushed = 1
    n_heap = 1

    expanded = 0
    while n_heap > 0:
        u = hn[hi[0]]
        n_heap -= 1
        heap.pop(hf, hh, hi, no_pos, n_heap)

        if stamp[u] == closed:
            continue
        stamp[u] = closed
        expanded += 1
        if u == goal:
            return 1, _trace(parent, goal, w_), g[goal], expanded

        ur = u // w_
        uc = u % w_
        gu = g[u]
        for m in range(n_moves):
            vr = ur + DROW[m]
            vc = uc + DCOL[m]
            if vr < 0 or vr >= h_ or vc < 0 or vc >= w_ or blocked[vr, vc]:
                continue
            length = 1.0
            if m >= 4:
                if blocked[vr, uc] or blocked[ur, vc]:
                    continue
                length = SQRT2
            v = vr * w_ + vc
            sv = stamp[v]
            if sv == closed:
                continue
            is_open = sv == tag
            cost = length
            if use_phi:
                p = phi[vr, vc]
                if not p >= 0.0:
                    return -1, np.empty((0, 2), dtype=np.int64), np.inf, expanded
                cost = length * (1.0 + p)
            gv = gu + cost
            if is_open and gv >= g[v]:
                continue
            g[v] = gv
            parent[v] = u
            if is_open and not repush:
                continue
            stamp[v] = tag
            if n_pushed == cap:
                # More pushes than the buffers hold: the caller retries with more room.
                return 2, np.empty((0, 2), dtype=np.int64), np.inf, expanded

            xh = _heuristic(vr, vc, gr, gc, diagonal)
            hn[n_pushed] = v
            heap.push(hf, hh, hi, no_pos, n_heap, g_weight * gv + h_weight * xh, xh, n_pushed)
            n_pushed += 1
            n_heap += 1

    return 0, np.empty((0, 2), dtype=np.int64), np.inf, expanded


@numba.njit(cache=True)
def breadth_first(blocked, sr, sc, gr, gc, diagonal, fbuf, ibuf):
    """Breadth-first search in move count; the cost is the summed move length of its path."""
    h_, w_ = blocked.shape
    n_cells = h_ * w_
    n_moves = 8 if diagonal else 4
    tag = ibuf[0] + 2
    ibuf[0] = tag
    nc = ibuf[1]
    stamp = ibuf[3 : 3 + n_cells]
    parent = ibuf[3 + nc : 3 + nc + n_cells]
    # The queue takes the heap's place, which holds at least 2 * cells entries' worth.
    queue = ibuf[3 + 2 * nc : 3 + 2 * nc + n_cells]
    g = fbuf[:n_cells]

    start = sr * w_ + sc
    goal = gr * w_ + gc
    stamp[start] = tag
    g[start] = 0.0
    parent[start] = start
    queue[0] = start
    head = 0
    tail = 1
    while head < tail:
        u = queue[head]
        head += 1
        if u == goal:
            return 1, _trace(parent, goal, w_), g[goal], head
        ur = u // w_
        uc = u % w_
        for m in range(n_moves):
            vr = ur + DROW[m]
            vc = uc + DCOL[m]
            if vr < 0 or vr >= h_ or vc < 0 or vc >= w_ or blocked[vr, vc]:
                continue
            length = 1.0
            if m >= 4:
                if blocked[vr, uc] or blocked[ur, vc]:
                    continue
                length = SQRT2
            v = vr * w_ + vc
            if stamp[v] == tag:
                continue
            stamp[v] = tag
            g[v] = g[u] + length
            parent[v] = u
            queue[tail] = v
            tail += 1
    return 0, np.empty((0, 2), dtype=np.int64), np.inf, head


@numba.njit(cache=True)
def walk(blocked, sr, sc, gr, gc, max_steps):
    """Greedy walk over 4-neighbours; ``max_steps < 0`` means no limit."""
    h_, w_ = blocked.shape
    visited = np.zeros((h_, w_), dtype=np.uint8)
    # A walk never revisits a cell, so it has at most H * W cells.
    trail = np.empty((h_ * w_, 2), dtype=np.int64)
    r = sr
    c = sc
    visited[r, c] = 1
    trail[0, 0] = r
    trail[0, 1] = c
    moves = 0
    while not (r == gr and c == gc):
        if max_steps >= 0 and moves >= max_steps:
            return 0, np.empty((0, 2), dtype=np.int64), np.inf, moves
        best = -1
        best_d = 0
        for m in range(4):
            vr = r + DROW[m]
            vc = c + DCOL[m]
            if vr < 0 or vr >= h_ or vc < 0 or vc >= w_ or blocked[vr, vc] or visited[vr, vc]:
                continue
            d = abs(vr - gr) + abs(vc - gc)
            if best < 0 or d < best_d:
                best = m
                best_d = d
        if best < 0:
            return 0, np.empty((0, 2), dtype=np.int64), np.inf, moves
        r += DROW[best]
        c += DCOL[best]
        visited[r, c] = 1
        moves += 1
        trail[moves, 0] = r
        trail[moves, 1] = c
    return 1, trail[: moves + 1].copy(), float(moves), moves
