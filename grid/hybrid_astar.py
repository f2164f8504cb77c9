"""Risk-aware Hybrid A*: a car-like robot on the grid, with arcs and straights of one length.

Poses
    (x, y, yaw) in cell units (cell (r, c) is x in [c, c+1), y in [r, r+1)), yaw in radians.
    The search runs on bins: a cell and one of ``headings`` heading sectors. Each bin keeps
    the one continuous pose that reached it with the smallest cost so far (Hybrid A*,
    Dolgov et al. 2008; Nav2's Smac Hybrid-A*).

Motion primitives
    From a pose, the car drives an arc length L forwards (and, with ``reverse``, backwards):
    straight, or on a circle of radius ``turning_radius`` to the left or to the right.
    L = rho dtheta m, dtheta = 2 pi / headings, with m the least integer making L >= sqrt(2)
    (a primitive leaves its cell and turns by exactly m heading sectors, as in Nav2).

Validity
    The disc of ``robot_radius`` is checked at points every ``h`` = 0.25 cells of arc length
    along a primitive, widened to ``robot_radius + h / 2``: every point of the primitive is
    within h / 2 of a checked point, so no obstacle can hide between checks. The map border
    counts as an obstacle for a disc (radius > 0 or the widening). A cell whose centre has a
    free disc of radius ``robot_radius + 0.125 + sqrt(2) / 2`` passes every point in it at
    once (each such point's widened disc lies inside that one); the search remembers this
    per cell, so open space costs one look-up per point.

Cost
    J = integral of (1 + phi) ds along the primitive, by the midpoint rule on the same
    points (phi is constant per cell, so the rule errs only on the pieces that cross a cell
    edge). Without ``phi`` the cost is the arc length.

Heuristic
    The Euclidean distance to the goal disc (distance to the goal point minus
    ``goal_radius``, at least 0), for both motions: admissible, since the cost density is
    >= 1 forwards and backwards alike and no curve is shorter than the straight line. (A
    Dubins or Reeds-Shepp distance would be tighter but is not a lower bound for reaching a
    region within tolerances: the curve to the goal pose itself is longer than one ending
    anywhere in the goal disc.)

Analytic expansion
    From every fourth expanded pose (the start first) the shortest Dubins curve (forwards)
    or, with ``reverse``, Reeds-Shepp curve (forwards and backwards, cusps allowed; the
    shortest of the 44 words of Reeds and Shepp 1990, section 8) to the goal pose (with no
    goal yaw, to the heading pointing at the goal) is tried, as in Nav2; a collision-free
    one is a candidate solution of cost g + its J. A shot is checked and costed piece by
    piece like a primitive; a word whose pieces do not end at the goal pose (1e-6, the
    closed forms' rounding) is passed over. Shots no shorter than the best candidate's
    margin (best - g) are not tried: their J is at least their length. Reaching the goal region through primitives
    is a candidate too. The search stops when the smallest f on the open list is no less
    than the best candidate. The heuristic is consistent (a primitive costs at least its
    chord, which changes the distance to the goal by at most its length), so with bins that
    keep every pose apart (``bin_size`` tiny) the result is never costlier than the
    cheapest primitive path into the goal region: the shots only add candidates. With
    cell-sized bins it is the usual Hybrid A* approximation.

No path is an ordinary result (``found`` is False).

Examples
--------
>>> import numpy as np
>>> plan = hybrid_astar(np.zeros((10, 10), bool), (1.5, 1.5, 0.0), (8.5, 8.5, np.pi / 2),
...                     turning_radius=2.0)
>>> plan.found, plan.poses[0].tolist(), np.round(plan.poses[-1], 6).tolist()
(True, [1.5, 1.5, 0.0], [8.5, 8.5, 1.570796])
>>> round(plan.cost, 6)  # the Dubins shot from the start: OMPL's Dubins distance too
10.21266
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numba
import numpy as np
from numba import types
from numba.typed import Dict

__all__ = ["HybridPlan", "hybrid_astar", "shot_length", "shot_poses", "shot_free",
           "primitive_length"]

_TWO_PI = 2.0 * math.pi
#: Arc length between collision and cost samples along a primitive or a shot (cells).
SAMPLE = 0.25
#: An analytic shot is tried from every this many expanded poses (the first one included).
SHOT_EVERY = 4
#: How many of the shortest words a shot tries (collision-checking each) before giving up.
SHOT_WORDS = 1
#: A shot's row: its length, then the curvature and the signed arc length of up to 5 pieces.
_ROW = 11
#: Reeds-Shepp words: 11 base words (Reeds and Shepp 1990), each time-flipped and reflected.
_RS_WORDS = 44
#: A shot's pieces up to this long (cells) are rounding noise of its closed form: skipped.
_TINY = 1e-9
#: The Reeds-Shepp formulas' tolerance on signs of lengths (radians, for rho = 1).
_ZERO = 10.0 * np.finfo(np.float64).eps


@dataclass(frozen=True)
class HybridPlan:
    """A Hybrid A* result: ``poses`` (k, 3) of (x, y, yaw) from the start into the goal
    region (None without a path), its ``cost`` J (inf without), nodes ``expanded``, and
    whether the search ran out of node slots (``exhausted``)."""

    poses: np.ndarray | None
    cost: float
    expanded: int
    exhausted: bool = False

    @property
    def found(self) -> bool:
        return self.poses is not None


def primitive_length(turning_radius: float, headings: int) -> float:
    """The arc length L of every primitive (module docs).

    >>> round(primitive_length(2.0, 72), 4)
    1.5708
    """
    dtheta = _TWO_PI / headings
    m = max(1, math.ceil(math.sqrt(2.0) / (turning_radius * dtheta) - 1e-12))
    return turning_radius * dtheta * m


@numba.njit(cache=True)
def _mod2pi(a):
    return a - _TWO_PI * math.floor(a / _TWO_PI)


@numba.njit(cache=True)
def _angle_gap(a, b):
    """|a - b| as an angle in [0, pi]."""
    d = _mod2pi(a - b)
    return min(d, _TWO_PI - d)


@numba.njit(cache=True)
def _at(x, y, th, kappa, u):
    """The pose after signed arc length u on curvature kappa (0: straight)."""
    if kappa == 0.0:
        return x + u * math.cos(th), y + u * math.sin(th), th
    t = th + kappa * u
    return (x + (math.sin(t) - math.sin(th)) / kappa,
            y + (math.cos(th) - math.cos(t)) / kappa, t)


@numba.njit(cache=True)
def _disc_free(x, y, radius, blocked):
    h, w = blocked.shape
    if radius <= 0.0:
        if not (0.0 <= x <= w and 0.0 <= y <= h):
            return False
        return not blocked[min(int(y), h - 1), min(int(x), w - 1)]
    if x < radius or y < radius or x > w - radius or y > h - radius:
        return False
    r2 = radius * radius
    for r in range(max(int(y - radius), 0), min(int(y + radius), h - 1) + 1):
        for c in range(max(int(x - radius), 0), min(int(x + radius), w - 1) + 1):
            if blocked[r, c]:
                dx = max(c - x, 0.0, x - (c + 1))
                dy = max(r - y, 0.0, y - (r + 1))
                if dx * dx + dy * dy < r2:
                    return False
    return True


@numba.njit(cache=True)
def _free(x, y, widened, radius, blocked, safe):
    """:func:`_disc_free` for a widened radius <= ``radius`` + SAMPLE / 2, through the memo
    ``safe`` (per cell: 0 unknown, 1 every point of the cell has a free disc of that radius,
    2 not known to): the disc of radius rho around a point of a cell lies inside the disc
    of radius rho + sqrt(2) / 2 around the cell's centre, so one check at the centre covers
    the cell (and keeps the disc inside the map, as the centre's disc is)."""
    h, w = blocked.shape
    r = min(max(int(y), 0), h - 1)
    c = min(max(int(x), 0), w - 1)
    if safe[r, c] == 0:
        big = radius + SAMPLE / 2.0 + math.sqrt(0.5)
        safe[r, c] = 1 if _disc_free(c + 0.5, r + 0.5, big, blocked) else 2
    if safe[r, c] == 1 and 0.0 <= x <= w and 0.0 <= y <= h:
        return True
    return _disc_free(x, y, widened, blocked)


@numba.njit(cache=True)
def _piece(x, y, th, kappa, u, blocked, density, radius, safe):
    """Check and cost the piece of signed arc length u from (x, y, th) on curvature kappa:
    (valid, J, end x, end y, end th); ``safe`` is the memo of :func:`_free` for this map
    and ``radius``."""
    n = max(1, int(math.ceil(abs(u) / SAMPLE)))
    step = u / n
    h, w = blocked.shape
    widened = radius + abs(step) / 2.0
    cost = 0.0
    for j in range(n + 1):
        px, py, _ = _at(x, y, th, kappa, step * j)
        if not _free(px, py, widened, radius, blocked, safe):
            return False, 0.0, x, y, th
        if j < n:
            mx, my, _ = _at(x, y, th, kappa, step * (j + 0.5))
            r = min(max(int(my), 0), h - 1)
            c = min(max(int(mx), 0), w - 1)
            cost += abs(step) * density[r, c]
    ex, ey, et = _at(x, y, th, kappa, u)
    return True, cost, ex, ey, et


@numba.njit(cache=True)
def _dubins_words(x0, y0, t0, x1, y1, t1, rho):
    """The six Dubins words as rows (length, kind, t, p, q) in cells, kind 0..5 = LSL, RSR,
    LSR, RSL, RLR, LRL; length inf where a word does not exist."""
    out = np.full((6, 5), np.inf)
    dx, dy = x1 - x0, y1 - y0
    d = math.hypot(dx, dy) / rho
    theta = _mod2pi(math.atan2(dy, dx)) if d > 0 else 0.0
    a = _mod2pi(t0 - theta)
    b = _mod2pi(t1 - theta)
    sa, sb, ca, cb = math.sin(a), math.sin(b), math.cos(a), math.cos(b)
    cab = math.cos(a - b)
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)
    if p2 >= 0:
        tmp = math.atan2(cb - ca, d + sa - sb)
        out[0, 1:] = (0.0, _mod2pi(-a + tmp), math.sqrt(p2), _mod2pi(b - tmp))
    p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)
    if p2 >= 0:
        tmp = math.atan2(ca - cb, d - sa + sb)
        out[1, 1:] = (1.0, _mod2pi(a - tmp), math.sqrt(p2), _mod2pi(-b + tmp))
    p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out[2, 1:] = (2.0, _mod2pi(-a + tmp), p, _mod2pi(-b + tmp))
    p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out[3, 1:] = (3.0, _mod2pi(a - tmp), p, _mod2pi(b - tmp))
    tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(tmp))
        t = _mod2pi(a - math.atan2(ca - cb, d - sa + sb) + p / 2.0)
        out[4, 1:] = (4.0, t, p, _mod2pi(a - b - t + p))
    tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (-sa + sb)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(tmp))
        t = _mod2pi(-a - math.atan2(ca - cb, d + sa - sb) + p / 2.0)
        out[5, 1:] = (5.0, t, p, _mod2pi(b - a - t + p))
    for i in range(6):
        if math.isfinite(out[i, 2]):
            out[i, 0] = (out[i, 2] + out[i, 3] + out[i, 4]) * rho
        out[i, 1] = i
    return out


@numba.njit(cache=True)
def _dubins_rows(x0, y0, t0, x1, y1, t1, rho):
    """The six Dubins words as :func:`_rs_words` rows (length, 5 curvatures, 5 signed arc
    lengths, in cells), the last two pieces unused."""
    words = _dubins_words(x0, y0, t0, x1, y1, t1, rho)
    out = np.zeros((6, _ROW))
    k = 1.0 / rho
    curv = ((k, 0.0, k), (-k, 0.0, -k), (k, 0.0, -k), (-k, 0.0, k), (-k, k, -k), (k, -k, k))
    for i in range(6):
        out[i, 0] = words[i, 0]
        if not math.isfinite(words[i, 0]):
            continue
        for j in range(3):
            out[i, 1 + j] = curv[i][j]
            out[i, 6 + j] = words[i, 2 + j] * rho
    return out


@numba.njit(cache=True)
def _wrap(a):
    """a in [-pi, pi] (the Reeds-Shepp formulas' angle range)."""
    v = a - _TWO_PI * math.trunc(a / _TWO_PI)  # C's fmod
    if v < -math.pi:
        v += _TWO_PI
    elif v > math.pi:
        v -= _TWO_PI
    return v


@numba.njit(cache=True)
def _tau_omega(u, v, xi, eta, phi):
    delta = _wrap(u - v)
    a = math.sin(u) - math.sin(delta)
    b = math.cos(u) - math.cos(delta) - 1.0
    t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0
    tau = _wrap(t1 + math.pi) if t2 < 0 else _wrap(t1)
    return tau, _wrap(tau - u + v - phi)


# The base words of Reeds and Shepp (1990, section 8), for rho = 1 and the goal (x, y, phi)
# in the start's frame: (exists, t, u, v), signed arc lengths (negative: backwards).

@numba.njit(cache=True)
def _lp_sp_lp(x, y, phi):  # 8.1: L+ S+ L+
    u, t = math.hypot(x - math.sin(phi), y - 1.0 + math.cos(phi)), math.atan2(
        y - 1.0 + math.cos(phi), x - math.sin(phi))
    v = _wrap(phi - t)
    return t >= -_ZERO and v >= -_ZERO, t, u, v


@numba.njit(cache=True)
def _lp_sp_rp(x, y, phi):  # 8.2: L+ S+ R+
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    r2 = xi * xi + eta * eta
    if r2 < 4.0:
        return False, 0.0, 0.0, 0.0
    u = math.sqrt(r2 - 4.0)
    t = _wrap(math.atan2(eta, xi) + math.atan2(2.0, u))
    v = _wrap(t - phi)
    return t >= -_ZERO and v >= -_ZERO, t, u, v


@numba.njit(cache=True)
def _lp_rm_l(x, y, phi):  # 8.3: L+ R- L
    xi, eta = x - math.sin(phi), y - 1.0 + math.cos(phi)
    r = math.hypot(xi, eta)
    if r > 4.0:
        return False, 0.0, 0.0, 0.0
    u = -2.0 * math.asin(0.25 * r)
    t = _wrap(math.atan2(eta, xi) + 0.5 * u + math.pi)
    v = _wrap(phi - t + u)
    return t >= -_ZERO and u <= _ZERO, t, u, v


@numba.njit(cache=True)
def _lp_rup_lum_rm(x, y, phi):  # 8.7: L+ R+(u) L-(u) R-
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    r = 0.25 * (2.0 + math.hypot(xi, eta))
    if r > 1.0:
        return False, 0.0, 0.0, 0.0
    u = math.acos(r)
    t, v = _tau_omega(u, -u, xi, eta, phi)
    return t >= -_ZERO and v <= _ZERO, t, u, v


@numba.njit(cache=True)
def _lp_rum_lum_rp(x, y, phi):  # 8.8: L+ R-(u) L-(u) R+
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    r = (20.0 - xi * xi - eta * eta) / 16.0
    if not (0.0 <= r <= 1.0):
        return False, 0.0, 0.0, 0.0
    u = -math.acos(r)
    if u < -0.5 * math.pi:
        return False, 0.0, 0.0, 0.0
    t, v = _tau_omega(u, u, xi, eta, phi)
    return t >= -_ZERO and v >= -_ZERO, t, u, v


@numba.njit(cache=True)
def _lp_rm_sm_lm(x, y, phi):  # 8.9: L+ R-(pi/2) S- L-
    xi, eta = x - math.sin(phi), y - 1.0 + math.cos(phi)
    r = math.hypot(xi, eta)
    if r < 2.0:
        return False, 0.0, 0.0, 0.0
    s = math.sqrt(r * r - 4.0)
    u = 2.0 - s
    t = _wrap(math.atan2(eta, xi) + math.atan2(s, -2.0))
    v = _wrap(phi - 0.5 * math.pi - t)
    return t >= -_ZERO and u <= _ZERO and v <= _ZERO, t, u, v


@numba.njit(cache=True)
def _lp_rm_sm_rm(x, y, phi):  # 8.10: L+ R-(pi/2) S- R-
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    r = math.hypot(-eta, xi)
    if r < 2.0:
        return False, 0.0, 0.0, 0.0
    t = math.atan2(xi, -eta)
    u = 2.0 - r
    v = _wrap(t + 0.5 * math.pi - phi)
    return t >= -_ZERO and u <= _ZERO and v <= _ZERO, t, u, v


@numba.njit(cache=True)
def _lp_rm_s_lm_rp(x, y, phi):  # 8.11: L+ R-(pi/2) S- L-(pi/2) R+
    xi, eta = x + math.sin(phi), y - 1.0 - math.cos(phi)
    r = math.hypot(xi, eta)
    if r < 2.0:
        return False, 0.0, 0.0, 0.0
    u = 4.0 - math.sqrt(r * r - 4.0)
    if u > _ZERO:
        return False, 0.0, 0.0, 0.0
    t = _wrap(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = _wrap(t - phi)
    return t >= -_ZERO and v >= -_ZERO, t, u, v


@numba.njit(cache=True)
def _put(out, i, found, turns, lengths, flip, reflect, rho):
    """Row i of :func:`_rs_words`: the word of ``turns`` (+1 left, -1 right, 0 straight)
    and ``lengths`` (rho = 1), time-flipped (every length negated) when ``flip`` is -1 and
    reflected (left and right swapped) when ``reflect`` is -1."""
    if not found:
        return
    total = 0.0
    for j in range(5):
        out[i, 1 + j] = turns[j] * reflect / rho
        out[i, 6 + j] = lengths[j] * flip * rho
        total += abs(lengths[j])
    out[i, 0] = total * rho


@numba.njit(cache=True)
def _rs_words(x0, y0, t0, x1, y1, t1, rho):
    """The Reeds-Shepp words from (x0, y0, t0) to (x1, y1, t1) (cells, radians) at turning
    radius rho: rows (length, 5 curvatures, 5 signed arc lengths) in cells, length inf
    where a word does not exist. The shortest is OMPL's Reeds-Shepp curve."""
    out = np.full((_RS_WORDS, _ROW), np.inf)
    out[:, 1:] = 0.0
    dx, dy = x1 - x0, y1 - y0
    c, s = math.cos(t0), math.sin(t0)
    x, y, phi = (c * dx + s * dy) / rho, (-s * dx + c * dy) / rho, t1 - t0
    xb, yb = x * math.cos(phi) + y * math.sin(phi), x * math.sin(phi) - y * math.cos(phi)
    hp = 0.5 * math.pi
    L, R, S, N = 1.0, -1.0, 0.0, 0.0
    i = 0
    for fx, fy in ((1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)):
        # each word, time-flipped (x -> -x), reflected (y -> -y) and both
        px, py, pp = fx * x, fy * y, fx * fy * phi
        bx, by = fx * xb, fy * yb
        ok, t, u, v = _lp_sp_lp(px, py, pp)
        _put(out, i, ok, (L, S, L, N, N), (t, u, v, 0.0, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_sp_rp(px, py, pp)
        _put(out, i + 1, ok, (L, S, R, N, N), (t, u, v, 0.0, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_l(px, py, pp)
        _put(out, i + 2, ok, (L, R, L, N, N), (t, u, v, 0.0, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_l(bx, by, pp)  # the same word driven from the goal
        _put(out, i + 3, ok, (L, R, L, N, N), (v, u, t, 0.0, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rup_lum_rm(px, py, pp)
        _put(out, i + 4, ok, (L, R, L, R, N), (t, u, -u, v, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rum_lum_rp(px, py, pp)
        _put(out, i + 5, ok, (L, R, L, R, N), (t, u, u, v, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_sm_lm(px, py, pp)
        _put(out, i + 6, ok, (L, R, S, L, N), (t, -hp, u, v, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_sm_rm(px, py, pp)
        _put(out, i + 7, ok, (L, R, S, R, N), (t, -hp, u, v, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_sm_lm(bx, by, pp)
        _put(out, i + 8, ok, (L, S, R, L, N), (v, u, -hp, t, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_sm_rm(bx, by, pp)
        _put(out, i + 9, ok, (R, S, R, L, N), (v, u, -hp, t, 0.0), fx, fy, rho)
        ok, t, u, v = _lp_rm_s_lm_rp(px, py, pp)
        _put(out, i + 10, ok, (L, R, S, L, R), (t, -hp, u, -hp, v), fx, fy, rho)
        i += 11
    return out


@numba.njit(cache=True)
def _one_piece_rows(x0, y0, t0, x1, y1, t1, rho, reverse):
    """The straight and the arcs at rho (forwards; with ``reverse`` backwards too) from
    (x0, y0, t0) that end at (x1, y1, t1) (1e-6): :func:`_rs_words` rows. The words' closed
    forms are ill-conditioned there (an angle of a vector of length ~0), so these are found
    directly; they join consecutive samples of one primitive or shot piece."""
    out = np.full((6, _ROW), np.inf)
    out[:, 1:] = 0.0
    dx, dy = x1 - x0, y1 - y0
    along = math.cos(t0) * dx + math.sin(t0) * dy
    lengths = (along, rho * _mod2pi(t1 - t0), -rho * _mod2pi(t0 - t1),
               rho * _mod2pi(t0 - t1), -rho * _mod2pi(t1 - t0))
    kappas = (0.0, 1.0 / rho, 1.0 / rho, -1.0 / rho, -1.0 / rho)
    for i in range(5):
        u = lengths[i]
        if u < 0.0 and not reverse:
            continue
        x, y, th = _at(x0, y0, t0, kappas[i], u)
        if math.hypot(x - x1, y - y1) < 1e-6 and _angle_gap(th, t1) < 1e-6:
            out[i, 0] = abs(u)
            out[i, 1] = kappas[i]
            out[i, 6] = u
    return out


@numba.njit(cache=True)
def _words(x0, y0, t0, x1, y1, t1, rho, reverse):
    one = _one_piece_rows(x0, y0, t0, x1, y1, t1, rho, reverse)
    if reverse:
        return np.vstack((one, _rs_words(x0, y0, t0, x1, y1, t1, rho)))
    return np.vstack((one, _dubins_rows(x0, y0, t0, x1, y1, t1, rho)))


@numba.njit(cache=True)
def _ends_at(row, x, y, th, x1, y1, t1):
    """Whether the pieces of a word from (x, y, th) end at (x1, y1, t1) (1e-6)."""
    for seg in range(5):
        u = row[6 + seg]
        if abs(u) > _TINY:
            x, y, th = _at(x, y, th, row[1 + seg], u)
    return math.hypot(x - x1, y - y1) < 1e-6 and _angle_gap(th, t1) < 1e-6


@numba.njit(cache=True)
def _shortest(x0, y0, t0, x1, y1, t1, rho, reverse):
    """The row of the shortest word that ends at (x1, y1, t1) (one always does)."""
    words = _words(x0, y0, t0, x1, y1, t1, rho, reverse)
    for i in np.argsort(words[:, 0], kind="mergesort"):
        if math.isfinite(words[i, 0]) and _ends_at(words[i], x0, y0, t0, x1, y1, t1):
            return words[i].copy()
    return np.zeros(_ROW)


@numba.njit(cache=True)
def _shot(x0, y0, t0, x1, y1, t1, rho, reverse, blocked, density, radius, max_words, limit,
          safe):
    """The shortest collision-free Dubins (or, with ``reverse``, Reeds-Shepp) word that
    ends at (x1, y1, t1), among the ``max_words`` shortest ones shorter than ``limit``:
    (found, J, its row of :func:`_rs_words`). A word whose pieces do not end there (the
    closed forms' rounding) is passed over without counting."""
    words = _words(x0, y0, t0, x1, y1, t1, rho, reverse)
    order = np.argsort(words[:, 0], kind="mergesort")
    tried = 0
    for i in order:
        if not (words[i, 0] < limit) or tried == max_words:
            break
        if not _ends_at(words[i], x0, y0, t0, x1, y1, t1):
            continue
        tried += 1
        x, y, th = x0, y0, t0
        cost = 0.0
        ok = True
        for seg in range(5):
            u = words[i, 6 + seg]
            if abs(u) <= _TINY:
                continue
            valid, c, x, y, th = _piece(x, y, th, words[i, 1 + seg], u, blocked, density,
                                        radius, safe)
            if not valid:
                ok = False
                break
            cost += c
        if ok:
            return True, cost, words[i].copy()
    return False, 0.0, np.zeros(_ROW)


@numba.njit(cache=True)
def _search(blocked, density, sx, sy, st, gx, gy, gt, has_yaw, goal_radius, yaw_tol, rho,
            radius, headings, length, reverse, analytic, max_nodes, bin_size, shot_words):
    """The search over bins; node data live in slots handed out as bins are first reached
    (a dictionary from bin to slot), so memory grows with the nodes seen, not the map."""
    h, w = blocked.shape
    g = np.empty(max_nodes)
    px = np.empty(max_nodes)
    py = np.empty(max_nodes)
    pt = np.empty(max_nodes)
    parent = np.empty(max_nodes, dtype=np.int64)
    prim = np.empty(max_nodes, dtype=np.int64)
    closed = np.zeros(max_nodes, dtype=np.bool_)
    slot_of = Dict.empty(key_type=types.int64, value_type=types.int64)
    safe = np.zeros((h, w), dtype=np.int8)
    dth = _TWO_PI / headings
    kappas = np.array([0.0, 1.0 / rho, -1.0 / rho])
    dirs = np.array([1.0, -1.0]) if reverse else np.array([1.0])

    wb = int(math.ceil(w / bin_size)) + 1
    hb = int(math.ceil(h / bin_size)) + 1

    def bin_of(x, y, t):
        r = min(max(int(math.floor(y / bin_size)), 0), hb - 1)
        c = min(max(int(math.floor(x / bin_size)), 0), wb - 1)
        k = int(round(_mod2pi(t) / dth)) % headings
        return (r * wb + c) * headings + k

    def heur(x, y):
        return max(math.hypot(x - gx, y - gy) - goal_radius, 0.0)

    slot_of[bin_of(sx, sy, st)] = 0
    g[0], px[0], py[0], pt[0], parent[0], prim[0] = 0.0, sx, sy, st, -1, -1
    used = 1
    heap = [(heur(sx, sy), heur(sx, sy), 0, 0)]
    counter = 1
    best = np.inf
    best_slot = -1
    best_shot = np.zeros(_ROW)  # the shot's row; length -1: reached by primitives
    best_shot[0] = -1.0
    expanded = 0
    full = False
    while heap:
        f, _, _, b = heapq.heappop(heap)
        if closed[b]:
            continue
        if f >= best:
            break
        closed[b] = True
        expanded += 1
        x, y, t = px[b], py[b], pt[b]
        in_goal = math.hypot(x - gx, y - gy) <= goal_radius and (
            not has_yaw or _angle_gap(t, gt) <= yaw_tol)
        if in_goal and g[b] < best:
            best = g[b]
            best_slot = b
            best_shot[0] = -1.0
            continue
        if analytic and (expanded - 1) % SHOT_EVERY == 0:
            target = gt if has_yaw else math.atan2(gy - y, gx - x)
            found, c, row = _shot(x, y, t, gx, gy, target, rho, reverse, blocked, density,
                                  radius, shot_words, best - g[b], safe)
            if found and g[b] + c < best:
                best = g[b] + c
                best_slot = b
                best_shot[:] = row
        for di in range(len(dirs)):
            for ki in range(3):
                valid, c, nx, ny, nt = _piece(x, y, t, kappas[ki], dirs[di] * length, blocked,
                                              density, radius, safe)
                if not valid:
                    continue
                nb = bin_of(nx, ny, nt)
                ng = g[b] + c
                if nb in slot_of:
                    ns = slot_of[nb]
                    if closed[ns] or ng >= g[ns]:
                        continue
                else:
                    if used == max_nodes:
                        full = True
                        continue
                    ns = used
                    used += 1
                    slot_of[nb] = ns
                g[ns], px[ns], py[ns], pt[ns] = ng, nx, ny, nt
                parent[ns] = b
                prim[ns] = di * 3 + ki
                hh = heur(nx, ny)
                heapq.heappush(heap, (ng + hh, hh, counter, ns))
                counter += 1
    return best, best_slot, best_shot, parent, prim, px, py, pt, expanded, full


def _sample(x, y, t, kappa, u, out):
    n = max(1, math.ceil(abs(u) / SAMPLE))
    for j in range(1, n + 1):
        out.append(_at(x, y, t, kappa, u * j / n))


def _poses(best_bin, shot, parent, prim, px, py, pt, rho, length, start):
    chain = []
    b = best_bin
    while b >= 0:
        chain.append(b)
        b = parent[b]
    chain.reverse()
    out = [tuple(float(v) for v in start)]
    kappas = (0.0, 1.0 / rho, -1.0 / rho)
    for a, b in zip(chain, chain[1:]):
        p = int(prim[b])
        u = (1.0 if p < 3 else -1.0) * length
        _sample(px[a], py[a], pt[a], kappas[p % 3], u, out)
    if shot[0] >= 0:
        _sample_shot(shot, out)
    return _wrapped(out)


def _sample_shot(row, out):
    """Append the samples of a shot (a row of :func:`_rs_words`) from the pose out[-1]."""
    x, y, t = out[-1]
    for seg in range(5):
        u = row[6 + seg]
        if abs(u) > _TINY:
            _sample(x, y, t, row[1 + seg], u, out)
            x, y, t = out[-1]


def _wrapped(poses) -> np.ndarray:
    out = np.array(poses, dtype=np.float64)
    out[:, 2] = np.pi - np.mod(np.pi - out[:, 2], 2 * np.pi)
    return out


def shot_length(start, goal, turning_radius: float, *, reverse: bool = False,
                blocked: np.ndarray | None = None, robot_radius: float = 0.0) -> float:
    """The length of the shortest Dubins curve (with ``reverse``: Reeds-Shepp curve) from
    the pose ``start`` to the pose ``goal`` (cells) that is collision-free on ``blocked``
    (default: an empty map around them), or inf.

    >>> round(shot_length((0.0, 0.0, 0.0), (4.0, 0.0, 0.0), 1.0), 6)
    4.0
    >>> round(shot_length((0.0, 0.0, 0.0), (-4.0, 0.0, 0.0), 1.0, reverse=True), 6)
    4.0
    """
    shift = 0.0
    if blocked is None:  # an empty map around both poses, wide enough for every word
        reach = math.hypot(goal[0] - start[0], goal[1] - start[1]) + 8 * turning_radius + 2
        shift = max(abs(v) for v in (*start[:2], *goal[:2])) + reach
        blocked = np.zeros((int(2 * shift) + 1, int(2 * shift) + 1), bool)
    density = np.ones(blocked.shape)
    found, cost, _ = _shot(start[0] + shift, start[1] + shift, start[2], goal[0] + shift,
                           goal[1] + shift, goal[2], float(turning_radius), bool(reverse),
                           blocked, density, float(robot_radius), _RS_WORDS + 6, np.inf,
                           np.zeros(blocked.shape, np.int8))
    return cost if found else math.inf


def shot_poses(start, goal, turning_radius: float, *, reverse: bool = False) -> np.ndarray:
    """The poses (k, 3) sampled along the shortest Dubins (with ``reverse``: Reeds-Shepp)
    curve from the pose ``start`` to the pose ``goal`` (cells), at most 0.25 cells apart
    along it, as the search samples a shot; the first row is ``start``, the last ``goal``
    (to 1e-6).

    >>> shot_poses((1.0, 1.0, 0.0), (2.0, 1.0, 0.0), 1.0).tolist()
    [[1.0, 1.0, 0.0], [1.25, 1.0, 0.0], [1.5, 1.0, 0.0], [1.75, 1.0, 0.0], [2.0, 1.0, 0.0]]
    """
    x0, y0, t0 = (float(v) for v in start)
    row = _shortest(x0, y0, t0, float(goal[0]), float(goal[1]), float(goal[2]),
                    float(turning_radius), bool(reverse))
    out = [(x0, y0, t0)]
    _sample_shot(row, out)
    return _wrapped(out)


def shot_free(start, goal, turning_radius: float, blocked: np.ndarray, *,
              reverse: bool = False, robot_radius: float = 0.0) -> bool:
    """Whether the curve of :func:`shot_poses` is free for the disc of ``robot_radius`` on
    ``blocked`` (cells), checked as a primitive is (module docs).

    >>> blocked = np.zeros((3, 5), bool)
    >>> shot_free((1.0, 1.5, 0.0), (4.0, 1.5, 0.0), 1.0, blocked, robot_radius=0.3)
    True
    >>> blocked[1, 2] = True
    >>> shot_free((1.0, 1.5, 0.0), (4.0, 1.5, 0.0), 1.0, blocked, robot_radius=0.3)
    False
    """
    blocked = np.asarray(blocked, dtype=bool)
    found, _, _ = _shot(float(start[0]), float(start[1]), float(start[2]), float(goal[0]),
                        float(goal[1]), float(goal[2]), float(turning_radius), bool(reverse),
                        blocked, np.ones(blocked.shape), float(robot_radius), 1, np.inf,
                        np.zeros(blocked.shape, np.int8))
    return bool(found)


def hybrid_astar(
    blocked: np.ndarray,
    start: tuple[float, float, float],
    goal: tuple[float, ...],
    turning_radius: float,
    *,
    phi: np.ndarray | None = None,
    robot_radius: float = 0.0,
    headings: int = 72,
    reverse: bool = False,
    goal_radius: float = 0.5,
    goal_yaw_tolerance: float = 0.1,
    analytic: bool = True,
    max_nodes: int = 500_000,
    bin_size: float = 1.0,
) -> HybridPlan:
    """Hybrid A* from the pose ``start`` into the goal region (module docs).

    Parameters
    ----------
    blocked : (H, W) bool array
    start : (x, y, yaw)
        Cell units and radians.
    goal : (x, y) or (x, y, yaw)
        Without a yaw any heading is accepted.
    turning_radius : float
        rho in cells (> 0).
    phi : (H, W) float array, optional
        The risk; the cost density is 1 + phi (None: 1).
    robot_radius : float
        The disc robot's radius in cells.
    headings : int
        Heading sectors (>= 4).
    reverse : bool
        Also drive backwards (a Reeds-Shepp car): backward primitives, and Reeds-Shepp
        analytic shots in place of Dubins ones.
    goal_radius, goal_yaw_tolerance : float
        The goal region: within ``goal_radius`` cells of the goal point and within the
        tolerance (radians) of the goal yaw.
    analytic : bool
        Try an analytic shot to the goal (module docs).
    bin_size : float
        The side of a position bin (cells; default one cell, as Nav2). A bin keeps one
        pose, so a pose that reaches an occupied bin at no lower cost is dropped: the price
        of Hybrid A*'s speed. With a tiny ``bin_size`` (1e-6) every pose of the primitives'
        lattice is kept apart and the search is exact over that lattice (on small maps).
    max_nodes : int
        The most bins the search may reach (memory: about 50 bytes each); when they run out
        the search goes on without new bins and :attr:`HybridPlan.exhausted` is set.

    Raises
    ------
    ValueError
        For a bad map, pose, radius or count, naming the argument.
    """
    blocked = np.asarray(blocked)
    if blocked.ndim != 2 or 0 in blocked.shape or blocked.dtype != bool:
        raise ValueError(f"blocked must be a non-empty 2-D bool array, got {blocked.dtype} "
                         f"{blocked.shape}")
    h, w = blocked.shape
    for name, p, n in (("start", start, (3,)), ("goal", goal, (2, 3))):
        if len(p) not in n or not all(math.isfinite(float(v)) for v in p):
            raise ValueError(f"{name} must be a pose (x, y, yaw){' or a point (x, y)' if 2 in n else ''} "
                             f"of finite numbers, got {p!r}")
        if not (0 <= p[0] <= w and 0 <= p[1] <= h):
            raise ValueError(f"{name} {tuple(p)} is outside the {h}x{w} map")
    for name, v in (("turning_radius", turning_radius), ("goal_radius", goal_radius)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    if not (math.isfinite(robot_radius) and robot_radius >= 0):
        raise ValueError(f"robot_radius must be a finite number >= 0, got {robot_radius!r}")
    if not (isinstance(headings, int) and headings >= 4):
        raise ValueError(f"headings must be an integer >= 4, got {headings!r}")
    density = np.ones((h, w)) if phi is None else 1.0 + np.asarray(phi, dtype=np.float64)
    if density.shape != (h, w):
        raise ValueError(f"phi must have the map's shape {(h, w)}, got {density.shape}")
    rho = float(turning_radius)
    length = primitive_length(rho, headings)
    has_yaw = len(goal) == 3
    gt = float(goal[2]) if has_yaw else 0.0
    sx, sy, st = (float(v) for v in start)
    if not _disc_free(sx, sy, float(robot_radius), blocked):
        return HybridPlan(None, math.inf, 0)
    if not (math.isfinite(bin_size) and 1e-9 <= bin_size <= 1e3):
        raise ValueError(f"bin_size must be a number in [1e-9, 1000] cells, got {bin_size!r}")
    if not (isinstance(max_nodes, int) and max_nodes >= 1):
        raise ValueError(f"max_nodes must be an integer >= 1, got {max_nodes!r}")
    best, best_slot, shot, parent, prim, px, py, pt, expanded, full = _search(
        blocked, density, sx, sy, st, float(goal[0]), float(goal[1]), gt, has_yaw,
        float(goal_radius), float(goal_yaw_tolerance), rho, float(robot_radius), headings,
        length, bool(reverse), bool(analytic), int(max_nodes), float(bin_size), SHOT_WORDS)
    if best_slot < 0:
        return HybridPlan(None, math.inf, int(expanded), bool(full))
    poses = _poses(best_slot, shot, parent, prim, px, py, pt, rho, length, (sx, sy, st))
    return HybridPlan(poses, float(best), int(expanded), bool(full))
