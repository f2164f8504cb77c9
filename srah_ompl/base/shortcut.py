"""Shortcutting a path: the one simplifier of every planner's path, grid or continuous.

:func:`shortcut` replaces runs of vertices by one direct connection wherever that
connection is valid and costs no more than the run it replaces, so the result is valid
whenever every connection it keeps was checked, and its cost J never exceeds the input's:
J is a sum over connections, and each replacement only lowers or keeps its part of the sum.
The connection is whatever the caller's two functions describe: a straight segment for a
holonomic robot (:func:`segment_rules`), a Dubins or Reeds-Shepp curve between poses for a
car (:class:`CurveRules`, the pluggable local planner: the curve between two poses is its
sampled poses, valid when it exists for the disc, costed along those samples, and
:meth:`CurveRules.expand` turns the kept vertices back into the sampled path).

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

from grid.hybrid_astar import shot_free, shot_poses
from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.base.raster import motion_cost_compiled, motion_costs

__all__ = ["shortcut", "segment_rules", "CurveRules"]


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
        The connection's cost under the objective (J, or its length), defined for invalid
        connections too: it is asked first, and ``valid`` only where the cost would do.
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
            if cost(v[i], v[j]) <= acc[j] - acc[i] and valid(v[i], v[j]):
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


class CurveRules:
    """The local planner of a car's shortcuts, in raster units (cells): the connection from
    pose a to pose b is the shortest Dubins (``reverse``: Reeds-Shepp) curve at
    ``turning_radius``, as poses at most 0.25 cells apart
    (:func:`grid.hybrid_astar.shot_poses`); it is valid when it is free for the disc of
    ``robot_radius`` (:func:`grid.hybrid_astar.shot_free`, the primitives' proven cover of
    the swept disc). :meth:`cost` is the exact integral of ``cost_grid`` (e.g. 1 + phi;
    None: the length) along the chords of those poses, the J that the sampled path is
    measured by, so a shortcut that keeps J of its connections keeps J of the expanded
    path.

    Examples
    --------
    >>> rules = CurveRules(np.zeros((6, 6), bool), 1.0)
    >>> path = rules.expand(np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [4.0, 1.0, 0.0]]))
    >>> simple = shortcut(path, rules.valid, rules.cost)
    >>> simple.tolist(), round(rules.cost(simple[0], simple[-1]), 6)
    ([[1.0, 1.0, 0.0], [4.0, 1.0, 0.0]], 3.0)
    """

    def __init__(self, blocked: np.ndarray, turning_radius: float, *, reverse: bool = False,
                 robot_radius: float = 0.0, cost_grid: np.ndarray | None = None) -> None:
        self.blocked = np.asarray(blocked, dtype=bool)
        self.rho, self.reverse = float(turning_radius), bool(reverse)
        self.robot_radius = float(robot_radius)
        self._cost = None if cost_grid is None else np.ascontiguousarray(
            np.asarray(cost_grid, dtype=np.float64).ravel())
        self._cache: dict[tuple, np.ndarray] = {}

    def curve(self, a, b) -> np.ndarray:
        """The poses (k, 3) of the connection a -> b."""
        key = (*map(float, a[:3]), *map(float, b[:3]))
        if key not in self._cache:
            if len(self._cache) > 4096:
                self._cache.clear()
            poses = shot_poses(a, b, self.rho, reverse=self.reverse)
            poses[-1] = key[3:]  # b itself, not its integration (within 1e-6)
            self._cache[key] = poses
        return self._cache[key]

    def valid(self, a, b) -> bool:
        return shot_free(a, b, self.rho, self.blocked, reverse=self.reverse,
                         robot_radius=self.robot_radius)

    def cost(self, a, b) -> float:
        """J of the connection (inf where it leaves the map)."""
        xy = self.curve(a, b)[:, :2]
        h, w = self.blocked.shape
        if not (xy.min() >= 0.0 and xy[:, 0].max() <= w and xy[:, 1].max() <= h):
            return float("inf")
        if self._cost is None:
            return float(np.hypot(*np.diff(xy, axis=0).T).sum())
        return float(motion_costs(xy[:-1], xy[1:], self._cost, w, h).sum())

    def expand(self, vertices: np.ndarray) -> np.ndarray:
        """The sampled path through ``vertices`` (poses): each connection's poses, joined."""
        v = np.asarray(vertices, dtype=np.float64)
        return np.concatenate([v[:1]] + [self.curve(a, b)[1:] for a, b in zip(v[:-1], v[1:])])
