"""Risk-aware any-angle search: Theta* over the cell centres with exact segment costs.

Vertices
    The centres (c + 0.5, r + 0.5) of the cells, and the start point itself when it is not a
    centre (an agent replanning mid-segment); the goal is the centre of the goal cell. A
    vertex's neighbours are the 8 adjacent centres (the start point's: those around its cell
    and its own cell's centre), tried in the order of :mod:`grid.search`.

Costs
    A path is a polyline; its cost J is the exact integral of the cost density along it:
    the sum over the cells each segment crosses of cost(cell) x the length inside the cell
    (:func:`grid.segments.motion_cost`, the very walk of the OMPL risk objective). The
    density must be >= 1 everywhere (1 + lambda * phi is), so the Euclidean distance to the
    goal centre is a consistent heuristic.

Validity
    A segment is valid as the OMPL planners decide it: for a point robot by the raster rules
    (every crossed cell free, no squeeze through the shared corner of two diagonally blocked
    cells), for a disc of radius r > 0 when the disc swept along it meets no blocked square and
    stays in the map (:func:`grid.segments.segment_free`).

Theta* with an exact shortcut test
    Theta* (Nash, Daniel, Koenig and Felner, "Theta*: Any-Angle Path Planning on Grids",
    AAAI 2007), changed in one test. When vertex u (parent p) is expanded, each unclosed neighbour v gets the better of two
    paths: through u (g(u) + J(u, v), if the move u -> v is valid) and, when the segment
    p -> v is valid, the shortcut g(p) + J(p, v). Under path length the shortcut never costs
    more (triangle inequality) and Theta* takes it whenever p sees v; under a risk density
    it can, so it is taken only when its exact cost is no larger. A shortcut is not tried when
    its lower bound, g(p) plus the length of p -> v, already loses. Priority f = g + weight * h, ties broken by
    the smaller h, then first in, first out; closed vertices are never reopened.

Optimality
    None in the continuum: Theta* paths need not be the cheapest any-angle paths (nor the
    shortest, even under length; Nash et al.). With ``weight <= 1`` the returned cost is
    never larger than that of the cheapest path over the 8-connected centre graph with the
    same exact edge costs (orthogonal and diagonal moves between centres, diagonal ones
    allowed where the corner rule allows): path 1 is always considered, so the A* argument
    for a consistent heuristic gives every closed vertex a g no larger than its value in that
    graph. With ``weight > 1`` there is no such bound.

Examples
--------
>>> import numpy as np
>>> blocked = np.zeros((3, 5), bool); blocked[1, 2] = True
>>> plan = theta_star(blocked, np.ones(15), (0.5, 0.5), (2, 4))
>>> plan.points.tolist()  # past the corner of the blocked cell, touching it at (2, 2)
[[0.5, 0.5], [2.5, 2.5], [4.5, 2.5]]
>>> round(plan.cost, 9) == round(8 ** 0.5 + 2, 9)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from grid import _theta_kernel
from grid._checks import _map
from grid.segments import row_prefix

__all__ = ["AnyAnglePlan", "theta_star", "theta_star_flat"]


@dataclass(frozen=True, eq=False)
class AnyAnglePlan:
    """The result of :func:`theta_star`.

    Attributes
    ----------
    points : (k, 2) float array or None
        The path as (x, y) waypoints, the start point first and the goal centre last
        (read-only); None without a path.
    cost : float
        J of the path (``math.inf`` without one).
    expanded : int
        Vertices expanded.
    """

    points: np.ndarray | None
    cost: float
    expanded: int

    @property
    def found(self) -> bool:
        """Whether a path was found."""
        return self.points is not None


def theta_star_flat(flat: np.ndarray, prefix: np.ndarray, radius: float, cost: np.ndarray,
                    width: int, height: int, start: tuple[float, float],
                    goal: tuple[int, int], weight: float = 1.0) -> AnyAnglePlan:
    """:func:`theta_star` on already checked flat arrays (no copies, no checks).

    ``flat`` is the map as C-contiguous uint8 (``flat[r * W + c]``), ``prefix`` its per-row
    prefix sums (int32, W + 1 per row; only read when ``radius > 0``), ``cost`` the flat
    float64 density; ``start`` and ``goal`` must be valid.
    """
    found, pts, c, expanded = _theta_kernel.theta_search(
        flat, prefix, float(radius), cost, int(width), int(height), float(start[0]),
        float(start[1]), int(goal[0]), int(goal[1]), float(weight))
    if not found:
        return AnyAnglePlan(None, math.inf, int(expanded))
    pts.flags.writeable = False
    return AnyAnglePlan(pts, float(c), int(expanded))


def theta_star(blocked: np.ndarray, cost: np.ndarray, start: tuple[float, float],
               goal: tuple[int, int], *, weight: float = 1.0,
               robot_radius: float = 0.0) -> AnyAnglePlan:
    """Theta* with exact risk costs from the point ``start`` to the centre of cell ``goal``.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    cost : (H, W) or (H * W,) float array
        The cost density of every cell, finite and >= 1 (e.g. 1 + phi).
    start : (x, y)
        A valid point of the map [0, W] x [0, H].
    goal : (row, col)
        A cell whose centre is valid.
    weight : float
        The heuristic weight, >= 0 (module docs: the bound needs weight <= 1).
    robot_radius : float
        0 for a point robot, else the disc robot's radius (cells).

    Returns
    -------
    AnyAnglePlan
        No path is an ordinary result (``found`` False).

    Raises
    ------
    ValueError
        If an argument is malformed, the cost is not >= 1 and finite, or the start or the
        goal is not valid for the robot.
    """
    blocked = _map(blocked, "theta_star")
    h, w = blocked.shape
    if blocked.size == 0:
        raise ValueError("theta_star: blocked must not be empty")
    cost = np.ascontiguousarray(np.asarray(cost, dtype=np.float64)).ravel()
    if cost.size != blocked.size:
        raise ValueError(f"theta_star: cost has {cost.size} cells but the map {blocked.size}")
    if not (np.isfinite(cost).all() and cost.min() >= 1.0):
        raise ValueError("theta_star: cost must be finite and >= 1 on every cell")
    if isinstance(weight, bool) or not (isinstance(weight, (int, float)) and math.isfinite(weight)
                                        and weight >= 0.0):
        raise ValueError(f"theta_star: weight must be a finite number >= 0, got {weight!r}")
    if not (isinstance(robot_radius, (int, float)) and math.isfinite(robot_radius)
            and robot_radius >= 0):
        raise ValueError(f"theta_star: robot_radius must be finite and >= 0, got {robot_radius!r}")
    x, y = float(start[0]), float(start[1])
    gr, gc = int(goal[0]), int(goal[1])
    if not (0 <= gr < h and 0 <= gc < w):
        raise ValueError(f"theta_star: goal {goal!r} is outside the map of shape {blocked.shape}")
    flat = np.ascontiguousarray(blocked, dtype=np.uint8).ravel()
    prefix = np.zeros(h * (w + 1), dtype=np.int32)
    row_prefix(flat, prefix, w, h)
    for name, (px, py) in (("start", (x, y)), ("goal", (gc + 0.5, gr + 0.5))):
        if not _theta_kernel.segment_ok(px, py, px, py, flat, prefix, w, h, float(robot_radius),
                                        True):
            raise ValueError(f"theta_star: {name} {(px, py)} is not a valid position")
    return theta_star_flat(flat, prefix, robot_radius, cost, w, h, (x, y), (gr, gc), weight)
