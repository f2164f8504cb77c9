"""Poses along a path: (x, y, yaw) at a fixed spacing, for a controller to follow.

Conventions (every length in map units, every angle in radians in the map frame, wrapped to
(-pi, pi]):

* a path is an (n, 2) array of points (x, y) or an (n, 3) array of poses (x, y, yaw);
* for points, the yaw of each pose is the tangent of the segment ahead of it (the direction
  to the next distinct point); the last pose takes ``goal_yaw`` when given, else the tangent
  of the last segment; the first takes ``start_yaw`` when given. A disc robot turns on the
  spot at a vertex, so a holonomic path's headings change only there;
* for poses, each keeps its own yaw. Between two consecutive poses the motion is the
  circular arc (or straight line) that leaves the first pose along its heading, forwards or
  backwards, and passes through the second point, when that arc ends at the second pose's
  heading (to :data:`ARC_TOLERANCE`): the pieces of Dubins and Reeds-Shepp curves are such
  arcs. Otherwise the position moves along the chord and the yaw turns by the shorter
  angle in proportion;
* with a ``spacing``, poses are added between the vertices so that consecutive poses are at
  most ``spacing`` apart along the path (arc length, hence also in straight-line distance);
  every vertex is kept.

Examples
--------
>>> poses_along(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]]), spacing=1.0).round(4).tolist()
[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 1.5708], [2.0, 1.0, 1.5708]]
>>> quarter = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, np.pi / 2]])  # a left quarter circle
>>> poses_along(quarter, spacing=0.8).round(4).tolist()
[[0.0, 0.0, 0.0], [0.7071, 0.2929, 0.7854], [1.0, 1.0, 1.5708]]
"""

from __future__ import annotations

import math

import numpy as np

from srah_ompl.base.settings import Finite, Optional, Positive

__all__ = ["poses_along", "wrap_angle", "curvatures", "ARC_TOLERANCE"]

#: How closely (radians) the end heading of the arc through two poses must match the second
#: pose's yaw for :func:`poses_along` to interpolate along that arc.
ARC_TOLERANCE = 1e-6


#: The largest distance between consecutive poses (map units), or None: the vertices only.
SPACING = Optional(Positive("map units"), "the path's vertices only")
_YAW = Optional(Finite(-math.inf, noun="a finite angle", text="in radians"), "from the path")


def wrap_angle(a):
    """Angle(s) wrapped to (-pi, pi].

    >>> float(wrap_angle(3 * math.pi / 2)), float(wrap_angle(-math.pi))
    (-1.5707963267948966, 3.141592653589793)
    """
    out = np.pi - np.mod(np.pi - np.asarray(a, dtype=np.float64), 2 * np.pi)
    return float(out) if out.ndim == 0 else out


def _check(path, spacing, start_yaw, goal_yaw) -> np.ndarray:
    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3) or p.shape[0] < 1:
        raise ValueError(f"poses_along: path must be an (n, 2) or (n, 3) array with n >= 1, "
                         f"got shape {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("poses_along: path must hold finite numbers")
    SPACING("poses_along: spacing", spacing)
    for name, v in (("start_yaw", start_yaw), ("goal_yaw", goal_yaw)):
        _YAW(f"poses_along: {name}", v)
    return p


def _tangent_yaws(xy: np.ndarray, goal_yaw) -> np.ndarray:
    """The yaw of each vertex: the direction to the next distinct vertex."""
    n = len(xy)
    yaws = np.zeros(n)
    d = np.diff(xy, axis=0)
    moving = np.hypot(d[:, 0], d[:, 1]) > 0
    ahead = np.arctan2(d[:, 1], d[:, 0])
    last = None
    for i in range(n - 2, -1, -1):  # a repeated point looks ahead to the next real segment
        if moving[i]:
            last = ahead[i]
        yaws[i] = last if last is not None else np.nan
    back = None
    for i in range(n - 1):  # after the last real segment, keep its heading
        if moving[i]:
            back = ahead[i]
    yaws[n - 1] = goal_yaw if goal_yaw is not None else (back if back is not None else np.nan)
    if np.isnan(yaws).all():
        return np.zeros(n)
    first = yaws[~np.isnan(yaws)][0]
    yaws[np.isnan(yaws)] = first
    return yaws


def _arc(x0, y0, th0, x1, y1, th1):
    """(turn, radius, backwards) of the arc from (x0, y0, th0) through (x1, y1) that ends
    at heading th1, or None when there is none (to ARC_TOLERANCE)."""
    dx, dy = x1 - x0, y1 - y0
    c = math.hypot(dx, dy)
    if c == 0.0:
        return None
    alpha = wrap_angle(math.atan2(dy, dx) - th0)
    backwards = abs(alpha) > math.pi / 2
    if backwards:
        alpha = wrap_angle(alpha - math.pi)
    turn = 2.0 * alpha
    if abs(wrap_angle(th0 + turn - th1)) > ARC_TOLERANCE:
        return None
    if abs(alpha) < 1e-12:
        return 0.0, math.inf, backwards
    return turn, c / (2.0 * abs(math.sin(alpha))), backwards


def _piece(a: np.ndarray, b: np.ndarray, spacing, own_yaws: bool) -> np.ndarray:
    """The poses strictly between poses a and b (x, y, yaw)."""
    arc = _arc(*a, *b) if own_yaws else None
    if arc is not None and math.isfinite(arc[1]):
        turn, radius, backwards = arc
        length = radius * abs(turn)
    else:
        length = math.hypot(b[0] - a[0], b[1] - a[1])
    k = 1 if spacing is None else max(1, math.ceil(length / spacing - 1e-12))
    if k == 1:
        return np.zeros((0, 3))
    t = np.arange(1, k) / k
    if arc is not None and math.isfinite(arc[1]):
        turn, radius, backwards = arc
        th0 = a[2] + (math.pi if backwards else 0.0)
        th = th0 + turn * t
        s = math.copysign(radius, turn)
        x = a[0] + s * (np.sin(th) - math.sin(th0))
        y = a[1] + s * (math.cos(th0) - np.cos(th))
        return np.column_stack([x, y, wrap_angle(a[2] + turn * t)])
    x = a[0] + t * (b[0] - a[0])
    y = a[1] + t * (b[1] - a[1])
    if own_yaws:
        yaw = wrap_angle(a[2] + t * wrap_angle(b[2] - a[2]))
    else:  # the tangent of the segment, whatever yaw its first vertex was given
        yaw = np.full(k - 1, math.atan2(b[1] - a[1], b[0] - a[0]))
    return np.column_stack([x, y, yaw])


def poses_along(path: np.ndarray, spacing: float | None = None, start_yaw: float | None = None,
                goal_yaw: float | None = None) -> np.ndarray:
    """Poses (x, y, yaw) along ``path``, every vertex kept (module docs for the rules).

    Parameters
    ----------
    path : (n, 2) or (n, 3) array
        Points (x, y) or poses (x, y, yaw) in map units and radians, n >= 1.
    spacing : float, optional
        The largest distance along the path between consecutive poses (map units); None
        keeps the vertices only.
    start_yaw, goal_yaw : float, optional
        The yaw of the first and the last pose (radians), overriding what the path gives.

    Returns
    -------
    (m, 3) float array
        m >= n poses, yaws wrapped to (-pi, pi].

    Raises
    ------
    ValueError
        For a path of the wrong shape or with non-finite values, a spacing <= 0 or a
        non-finite yaw, naming the argument.
    """
    p = _check(path, spacing, start_yaw, goal_yaw)
    own = p.shape[1] == 3
    if own:
        poses = p.copy()
        if goal_yaw is not None:
            poses[-1, 2] = goal_yaw
    else:
        poses = np.column_stack([p, _tangent_yaws(p, goal_yaw)])
    if start_yaw is not None:
        poses[0, 2] = start_yaw
    poses[:, 2] = wrap_angle(poses[:, 2])
    if spacing is None or len(poses) == 1:
        return poses
    out = [poses[:1]]
    for a, b in zip(poses[:-1], poses[1:]):
        out.append(_piece(a, b, spacing, own))
        out.append(b[None, :])
    return np.concatenate(out)


def curvatures(poses: np.ndarray) -> np.ndarray:
    """The curvature of the circular arc through each pair of consecutive poses.

    For a step of straight-line length d over which the yaw turns by t, that is
    2 sin(abs(t) / 2) / d: exactly 1 / R for two poses on a circle of radius R (whatever their
    distance), 0 on a straight line. A step of zero length gives inf when the yaw changes
    (a turn on the spot) and 0 when it does not. Poses sampled on a curve whose curvature
    is at most k give at most k for every step within one arc or straight, and for a step
    from a straight into an arc (the chord only grows by the straight part).

    >>> curvatures(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0]])).tolist()
    [0.0, inf]
    """
    p = np.asarray(poses, dtype=np.float64)
    d = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    chord = 2.0 * np.sin(np.abs(wrap_angle(np.diff(p[:, 2]))) / 2.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(d > 0, chord / np.where(d > 0, d, 1.0), np.where(chord > 0, np.inf, 0.0))
    return k
