"""The boundary walks of the faces of the free 4-connected grid graph.

The free cells, with an edge between 4-adjacent free cells, drawn with each cell at its centre,
form a plane graph. Its directed edges are numbered ``(r * W + c) * 4 + d`` for the edge from
cell ``(r, c)`` in direction ``d`` (0 north, 1 east, 2 south, 3 west: clockwise). The walk
that follows edge ``u -> v`` leaves ``v`` by the first edge of ``v`` met turning from the
left: left, straight on, right, back. This successor is a permutation of the directed edges
(the rotation system of the drawing composed with reversal), and its cycles are the boundary
walks of the faces: a unit square of four free cells, or the region around an obstacle, which
is an 8-connected set of blocked cells (the outside of the map counts as one). Each directed
edge lies on exactly one walk. One pass over the edges, O(H W).

Examples
--------
>>> import numpy as np
>>> walk, pos, length = face_walks(np.zeros((2, 2), bool))
>>> int((length > 0).sum())        # the unit square's walk, the outer face's walk
2
>>> sorted(length[length > 0].tolist())
[4, 4]
>>> int(walk[0 * 4 + 1]) == int(walk[1 * 4 + 2])   # (0,0)->(0,1) then (0,1)->(1,1)
True
"""

from __future__ import annotations

import numba
import numpy as np

from grid._checks import _map

__all__ = ["face_walks", "EDGE_DR", "EDGE_DC"]

#: Row and column steps of the directions 0 north, 1 east, 2 south, 3 west.
EDGE_DR = np.array([-1, 0, 1, 0], dtype=np.int64)
EDGE_DC = np.array([0, 1, 0, -1], dtype=np.int64)


# _TURN[d * 16 + exits]: the direction in which a walk that arrives at a cell heading ``d``
# leaves it, the cell's free 4-neighbours being ``exits`` (bit d' for direction d'): the
# first of left, straight on, right, back.
_TURN = np.array([next(((d + t) & 3 for t in (3, 0, 1, 2) if (exits >> ((d + t) & 3)) & 1), 0)
                  for d in range(4) for exits in range(16)], dtype=np.int64)


@numba.njit(cache=True)
def _exits(blocked):
    """The free 4-neighbours of every cell, bit d for direction d (flat, row-major)."""
    h, w = blocked.shape
    out = np.empty(h * w, dtype=np.int64)
    for r in range(h):
        for c in range(w):
            m = 0
            if r > 0 and not blocked[r - 1, c]:
                m |= 1
            if c + 1 < w and not blocked[r, c + 1]:
                m |= 2
            if r + 1 < h and not blocked[r + 1, c]:
                m |= 4
            if c > 0 and not blocked[r, c - 1]:
                m |= 8
            out[r * w + c] = m
    return out


@numba.njit(cache=True)
def _trace_walk(exits, w, e0, f, walk, pos):
    """Follow the walk of edge ``e0`` around its cycle, recording walk ``f`` and the place of
    each edge on it; return its length. ``exits``: :func:`_exits` of the map, ``w`` its
    width. The edge after ``u -> v`` leaves ``v`` by the first turn from the left."""
    step = (-w, 1, w, -1)
    e = e0
    k = 0
    while True:
        walk[e] = f
        pos[e] = k
        k += 1
        d = e & 3
        v = (e >> 2) + step[d]
        e = v * 4 + _TURN[d * 16 + exits[v]]
        if e == e0:
            break
    return k


@numba.njit(cache=True)
def _face_walks_kernel(blocked, walk, pos, length):
    h, w = blocked.shape
    exits = _exits(blocked)
    n_walks = 0
    for v in range(h * w):
        for d in range(4):
            e0 = v * 4 + d
            if walk[e0] >= 0 or not (exits[v] >> d) & 1 or blocked[v // w, v % w]:
                continue
            length[n_walks] = _trace_walk(exits, w, e0, n_walks, walk, pos)
            n_walks += 1
    return n_walks


def face_walks(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the face walk of every directed edge of the free grid: ``(walk, pos, length)``.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.

    Returns
    -------
    walk : (4 H W,) int64 array
        The index of the walk that holds each directed edge, -1 where there is no edge.
    pos : (4 H W,) int64 array
        The edge's place along its walk (0, 1, ...; the walk continues at ``pos + 1`` modulo
        its length).
    length : (4 H W,) int64 array
        The number of edges of each walk (0 past the last walk).

    Examples
    --------
    >>> import numpy as np
    >>> b = np.ones((3, 3), bool); b[1, :] = False      # a corridor of three cells
    >>> walk, pos, length = face_walks(b)
    >>> length[:2].tolist()                             # one walk: along and back
    [4, 0]
    """
    blocked = _map(blocked, "face_walks")
    h, w = blocked.shape
    n = 4 * h * w
    walk = np.full(n, -1, dtype=np.int64)
    pos = np.full(n, -1, dtype=np.int64)
    length = np.zeros(n, dtype=np.int64)
    _face_walks_kernel(blocked, walk, pos, length)
    return walk, pos, length
