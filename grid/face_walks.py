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


@numba.njit(cache=True)
def _has_edge(blocked, r, c, d, dr, dc):
    h, w = blocked.shape
    rr = r + dr[d]
    cc = c + dc[d]
    return 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc]


@numba.njit(cache=True)
def _successor(blocked, e, dr, dc):
    """The edge after ``e`` on its face walk: the first turn from the left at its head."""
    w = blocked.shape[1]
    cell = e >> 2
    d = e & 3
    r = cell // w + dr[d]
    c = cell % w + dc[d]
    for t in (3, 0, 1, 2):
        nd = (d + t) & 3
        if _has_edge(blocked, r, c, nd, dr, dc):
            return (r * w + c) * 4 + nd
    return -1  # unreachable: the reverse edge always exists


@numba.njit(cache=True)
def _trace_walk(blocked, e0, f, walk, pos, dr, dc):
    """Follow the walk of edge ``e0`` around its cycle, recording walk ``f`` and the place of
    each edge on it; return its length."""
    e = e0
    k = 0
    while True:
        walk[e] = f
        pos[e] = k
        k += 1
        e = _successor(blocked, e, dr, dc)
        if e == e0:
            break
    return k


@numba.njit(cache=True)
def _face_walks_kernel(blocked, walk, pos, length, dr, dc):
    h, w = blocked.shape
    n_walks = 0
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                continue
            for d in range(4):
                e0 = (r * w + c) * 4 + d
                if walk[e0] >= 0 or not _has_edge(blocked, r, c, d, dr, dc):
                    continue
                length[n_walks] = _trace_walk(blocked, e0, n_walks, walk, pos, dr, dc)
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
    _face_walks_kernel(blocked, walk, pos, length, EDGE_DR, EDGE_DC)
    return walk, pos, length
