"""Shortcutting a path: the one simplifier of every planner's path, grid or continuous.

:func:`shortcut` replaces runs of vertices by one direct connection wherever that
connection is valid and costs no more than the run it replaces, so the result is valid
whenever every connection it keeps was checked, and its cost J never exceeds the input's:
J is a sum over connections, and each replacement only lowers or keeps its part of the sum.
The connection is whatever the caller's two functions describe: a straight segment for a
holonomic robot (:func:`segment_rules`), a Dubins or Reeds-Shepp curve between poses for a
car.

The search is greedy and deterministic: from the current vertex it tries the later
vertices in order, remembers the farthest acceptable one, and gives up after
``lookahead`` unacceptable ones in a row; then it continues from the vertex it jumped to.
Passes repeat until one changes nothing (at most ``passes``). Each pass checks at most
n (``lookahead`` + the longest jump) connections.

Examples
--------
>>> import numpy as np
>>> stairs = np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [2.5, 1.5], [2.5, 2.5]])
>>> valid, cost = segment_rules(np.zeros((3, 3), bool))
>>> shortcut(stairs, valid, cost).tolist()
[[0.5, 0.5], [2.5, 2.5]]
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.base.raster import motion_cost_compiled

__all__ = ["shortcut", "segment_rules"]


def shortcut(
    vertices: np.ndarray,
    valid: Callable[[np.ndarray, np.ndarray], bool],
    cost: Callable[[np.ndarray, np.ndarray], float],
    *,
    lookahead: int = 16,
    passes: int = 4,
) -> np.ndarray:
    """The path ``vertices`` ((n, d) rows) with runs replaced by cheaper valid connections.

    Parameters
    ----------
    vertices : (n, d) array
        The path's vertices (points or poses); the first and the last are always kept.
    valid : callable (a, b) -> bool
        Whether the connection from vertex a to vertex b is valid.
    cost : callable (a, b) -> float
        The connection's cost under the objective (J, or its length).
    lookahead, passes : int
        How many unacceptable vertices in a row end the search from one vertex, and the
        most passes over the path.

    Returns
    -------
    (m, d) array
        m <= n rows, a subsequence of ``vertices``; the sum of ``cost`` over its
        connections is at most that over the input's.
    """
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or len(v) == 0:
        raise ValueError(f"shortcut: vertices must be an (n, d) array with n >= 1, got "
                         f"shape {v.shape}")
    if lookahead < 1 or passes < 1:
        raise ValueError(f"shortcut: lookahead and passes must be >= 1, got {lookahead}, "
                         f"{passes}")
    for _ in range(passes):
        out = _one_pass(v, valid, cost, lookahead)
        if len(out) == len(v):
            return out
        v = out
    return v


def _one_pass(v: np.ndarray, valid, cost, lookahead: int) -> np.ndarray:
    n = len(v)
    if n <= 2:
        return v
    acc = np.concatenate([[0.0], np.cumsum([cost(v[k], v[k + 1]) for k in range(n - 1)])])
    keep = [0]
    i = 0
    while i < n - 1:
        best, misses, j = i + 1, 0, i + 2
        while j < n and misses < lookahead:
            if valid(v[i], v[j]) and cost(v[i], v[j]) <= acc[j] - acc[i]:
                best, misses = j, 0
            else:
                misses += 1
            j += 1
        keep.append(best)
        i = best
    return v[keep]


def segment_rules(blocked: np.ndarray, robot_radius: float = 0.0,
                  cost_grid: np.ndarray | None = None):
    """``(valid, cost)`` for straight segments on a map, in raster units (cells).

    ``valid`` is the exact rule of a disc robot of ``robot_radius`` cells (the raster rule
    for a point, :class:`~srah_ompl.base.footprint.DiscFootprint`); ``cost`` the exact
    integral of the (H, W) ``cost_grid`` along the segment (e.g. 1 + phi), or the length
    when it is None.
    """
    footprint = DiscFootprint(blocked, robot_radius)

    def valid(a, b) -> bool:
        return footprint.segment_valid((a[0], a[1]), (b[0], b[1]))

    if cost_grid is None:
        def cost(a, b) -> float:
            return float(np.hypot(b[0] - a[0], b[1] - a[1]))
    else:
        flat = np.ascontiguousarray(np.asarray(cost_grid, dtype=np.float64).ravel())
        h, w = np.shape(cost_grid)

        def cost(a, b) -> float:
            return float(motion_cost_compiled(float(a[0]), float(a[1]), float(b[0]),
                                              float(b[1]), flat, w, h))
    return valid, cost
