"""Car-like motion for OMPL planners: Dubins and Reeds-Shepp curves checked and costed exactly
up to a stated margin.

:class:`CarSpace` is the car-like twin of :class:`~srah_ompl.planners.ompl.space.RasterSpace`:

* the state space is OMPL's ``ob.DubinsStateSpace(rho)`` (forwards only) or
  ``ob.ReedsSheppStateSpace(rho)`` (forwards and backwards) over [0, W] x [0, H], rho the
  turning radius in cells; a motion is OMPL's own shortest curve between two poses, and its
  length OMPL's ``distance``;
* a state is valid when the disc of ``robot_radius`` around its position is free (exactly,
  :class:`~srah_ompl.base.footprint.DiscFootprint`);
* a motion is valid when the disc swept along its curve is free, decided conservatively
  with a proven margin ``margin`` (below): never a gap between checks.

The check (docs/design.md, "Car-like motion"). The curve between two poses is sampled by
``space.interpolate`` at parameters t_0 = 0 < t_1 < ... < t_n = 1; OMPL parametrises its
Dubins and Reeds-Shepp curves by arc length, so the piece between t_i and t_{i+1} has length
d_i = (t_{i+1} - t_i) L, L the curve's length. Every point p of that piece satisfies
``|p - p_i| + |p - p_{i+1}| <= d_i`` (the piece is a path of length d_i through p), so p lies in
the ellipse with foci p_i, p_{i+1} and major axis d_i, whose points are at most
b_i = sqrt(d_i^2 - c_i^2) / 2 from the chord p_i p_{i+1} of length c_i. This holds for any
curve, cusps included. Pieces with b_i > margin are split (at the cusp of a Reeds-Shepp
curve, found as the extremum of the motion along the heading, else in the middle) until every
b_i <= margin. Then every position of the robot lies within ``margin`` of a chord, so the
disc of radius r around it lies inside the disc of radius r + margin around a chord point:
the motion is valid if the disc of radius r + margin swept along every chord is free, which
:class:`DiscFootprint` decides exactly. The first samples are spaced s = sqrt(4 sqrt(3) rho
margin) / 1.1 apart (at most rho): an arc of radius rho and length d has
d^2 - c^2 <= d^4 / (12 rho^2), so b <= d^2 / (4 sqrt(3) rho) < margin and only pieces
across a cusp need splitting.

The risk objective along a curve, J = integral of (1 + lambda phi) ds, is the sum over the
pieces of the exact integral along the chord scaled by d_i / c_i (the piece's length over
the chord's). Where the chord and the curve lie in cells of the same density the piece's
term is exact; so the error is at most (max density - min density) times the total length of
the pieces whose ellipse meets a cell edge between cells of different densities
(:meth:`CarSpace.cost_error_bound` computes that bound for a motion). The same samples are
the poses of the returned path.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Iterable

import numpy as np
from ompl import base as ob

from srah_ompl.base.footprint import DiscFootprint, check_radius
from srah_ompl.base.risk import RiskField
from srah_ompl.base.settings import Positive
from srah_ompl.planners.ompl.space import ompl_bounds, sampling_bounds

__all__ = ["CarSpace", "CarRiskObjective", "DEFAULT_MARGIN"]

#: How far (cells) the swept disc is widened to cover the curve between its chords.
DEFAULT_MARGIN = 0.05


def _golden_extremum(f, a: float, b: float, iterations: int = 30) -> float:
    """The t in [a, b] maximising the unimodal f (golden-section search)."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iterations):
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return (a + b) / 2.0


class CarSpace:
    """SpaceInformation, validity and sampled curves of a car-like robot on one map.

    Parameters
    ----------
    blocked : (H, W) bool array
        The map (copied).
    motion : "dubins" or "reeds-shepp"
    turning_radius : float
        The smallest turning radius rho, in cells (> 0).
    robot_radius : float
        The disc robot's radius in cells (0: a point, checked as a disc of ``margin``).
    margin : float
        The proven bound on the distance between the curve and the chords it is checked
        along (cells, > 0; module docs).
    """

    def __init__(self, blocked: np.ndarray, motion: str, turning_radius: float, *,
                 robot_radius: float = 0.0, margin: float = DEFAULT_MARGIN) -> None:
        if motion not in ("dubins", "reeds-shepp"):
            raise ValueError(f"motion must be 'dubins' or 'reeds-shepp' here, got {motion!r}")
        self.rho = Positive()("turning_radius", turning_radius)
        self.margin = Positive()("margin", margin)
        self.blocked = np.array(blocked, dtype=bool)
        self.height, self.width = self.blocked.shape
        self.motion = motion
        self.robot_radius = check_radius(robot_radius)
        self.step = min(math.sqrt(4.0 * math.sqrt(3.0) * self.rho * self.margin) / 1.1, self.rho)
        self.footprint = DiscFootprint(self.blocked, self.robot_radius)
        self.swept = DiscFootprint(self.blocked, self.robot_radius + self.margin)
        self.space = (ob.DubinsStateSpace(self.rho) if motion == "dubins"
                      else ob.ReedsSheppStateSpace(self.rho))
        self.space.setBounds(ompl_bounds(sampling_bounds(self.blocked, self.robot_radius)))
        self.si = ob.SpaceInformation(self.space)
        self._scratch = self.space.allocState()
        self._cache: dict[tuple, np.ndarray] = {}
        footprint = self.footprint

        def is_valid(state) -> bool:
            return footprint.point_valid(state.getX(), state.getY())

        self.state_valid = is_valid
        self.motion_validator = _CarMotionValidator(self.si, self)
        self.si.setStateValidityChecker(is_valid)
        self.si.setMotionValidator(self.motion_validator)
        self.si.setup()

    # -- states and curves ------------------------------------------------------------------

    def make_state(self, x: float, y: float, yaw: float):
        """A new OMPL state at the pose (x, y, yaw) (cells, radians)."""
        s = self.si.allocState()
        s.setX(float(x))
        s.setY(float(y))
        s.setYaw(float(yaw))
        return s

    def distance(self, a, b) -> float:
        """OMPL's length of the shortest curve from pose a to pose b (cells)."""
        return float(self.space.distance(self._state(a), self._state(b, second=True)))

    def _state(self, pose, second: bool = False):
        if not isinstance(pose, (tuple, list, np.ndarray)):
            return pose
        return self.make_state(*pose)

    def _at(self, s1, s2, t: float) -> tuple[float, float, float]:
        out = self._scratch
        self.space.interpolate(s1, s2, t, out)
        return out.getX(), out.getY(), out.getYaw()

    def curve(self, s1, s2) -> tuple[np.ndarray, np.ndarray]:
        """The samples of the curve s1 -> s2: ((k, 3) poses, (k,) parameters t in [0, 1]),
        every piece within :attr:`margin` of its chord (module docs)."""
        key = (s1.getX(), s1.getY(), s1.getYaw(), s2.getX(), s2.getY(), s2.getYaw())
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        length = float(self.space.distance(s1, s2))
        n = max(1, math.ceil(length / self.step))
        ts = [i / n for i in range(n + 1)]
        poses = [self._at(s1, s2, t) for t in ts]
        out_t, out_p = [ts[0]], [poses[0]]
        for i in range(n):
            self._refine(s1, s2, length, ts[i], poses[i], ts[i + 1], poses[i + 1], out_t, out_p, 0)
        result = (np.array(out_p), np.array(out_t))
        if len(self._cache) > 256:
            self._cache.clear()
        self._cache[key] = result
        return result

    def _bound(self, length, ta, pa, tb, pb) -> float:
        d = (tb - ta) * length
        c = math.hypot(pb[0] - pa[0], pb[1] - pa[1])
        return math.sqrt(max(d * d - c * c, 0.0)) / 2.0

    def _refine(self, s1, s2, length, ta, pa, tb, pb, out_t, out_p, depth) -> None:
        """Append the samples after ``pa`` up to ``pb``, splitting while the bound exceeds
        the margin."""
        if self._bound(length, ta, pa, tb, pb) <= self.margin or depth > 40:
            out_t.append(tb)
            out_p.append(pb)
            return
        tm = self._split_at(s1, s2, ta, pa, tb, depth)
        pm = self._at(s1, s2, tm)
        self._refine(s1, s2, length, ta, pa, tm, pm, out_t, out_p, depth + 1)
        self._refine(s1, s2, length, tm, pm, tb, pb, out_t, out_p, depth + 1)

    def _split_at(self, s1, s2, ta, pa, tb, depth) -> float:
        """Where to split a piece: at a Reeds-Shepp cusp (the extremum of the motion along
        the heading at its start), else in the middle."""
        mid = (ta + tb) / 2.0
        if self.motion != "reeds-shepp" or depth > 0:
            return mid
        hx, hy = math.cos(pa[2]), math.sin(pa[2])

        def along(t: float) -> float:
            x, y, _ = self._at(s1, s2, t)
            return (x - pa[0]) * hx + (y - pa[1]) * hy

        sign = 1.0 if along(ta + (tb - ta) * 1e-3) >= 0 else -1.0
        t = _golden_extremum(lambda u: sign * along(u), ta, tb)
        return t if ta < t < tb else mid

    # -- validity ---------------------------------------------------------------------------

    def point_valid(self, x: float, y: float) -> bool:
        return self.footprint.point_valid(x, y)

    def chords_valid(self, poses: np.ndarray) -> bool:
        """Whether the disc of radius r + margin swept along every chord is free."""
        xy = poses[:, :2]
        if len(xy) < 2:
            return self.swept.point_valid(*xy[0])
        return bool(self.swept.segments_valid(xy[:-1], xy[1:]).all())

    def motion_valid(self, s1, s2) -> bool:
        """Whether the motion s1 -> s2 is valid (conservatively, module docs)."""
        if not (self.state_valid(s1) and self.state_valid(s2)):
            return False
        return self.chords_valid(self.curve(s1, s2)[0])

    def path_valid(self, poses: np.ndarray) -> bool:
        """Whether the sampled path (the chords of consecutive poses) is valid."""
        p = np.asarray(poses, dtype=np.float64)
        return bool(self.footprint.points_valid(p[:, :2]).all()) and self.chords_valid(p)

    def connected(self, p, q) -> bool:
        """Whether the disc robot could join the positions p and q at all (necessary for a
        car; used to tell "no path" from "budget exhausted")."""
        return self.footprint.connected((p[0], p[1]), (q[0], q[1]))

    # -- costs ------------------------------------------------------------------------------

    def curve_cost(self, s1, s2, field: RiskField | None) -> float:
        """J of the motion s1 -> s2 (module docs), or its length without a field."""
        length = float(self.space.distance(s1, s2))
        if field is None:
            return length
        return self.poses_cost(self.curve(s1, s2)[0], field, length)

    def poses_cost(self, poses: np.ndarray, field: RiskField, length: float | None = None) -> float:
        """J along sampled poses: each chord's exact integral scaled to the curve's length
        (``length``: the curve's, default the chords' own)."""
        xy = poses[:, :2]
        if len(xy) < 2:
            return 0.0
        chords = np.hypot(*np.diff(xy, axis=0).T)
        total = chords.sum()
        if total == 0.0:
            return 0.0
        # A curve that leaves the map is invalid, and its cost never used: clip it.
        xy = np.column_stack([np.clip(xy[:, 0], 0.0, self.width), np.clip(xy[:, 1], 0.0, self.height)])
        integrals = field.segment_costs(xy[:-1], xy[1:])
        return float(integrals.sum() * ((length if length is not None else total) / total))

    def cost_error_bound(self, poses: np.ndarray, field: RiskField) -> float:
        """An upper bound on the absolute difference between J of the curve and J of
        :meth:`poses_cost` (module docs)."""
        xy = poses[:, :2]
        dens = field.cost.reshape(self.height, self.width)
        spread = float(dens.max() - dens.min())
        bound = 0.0
        for a, b in zip(xy[:-1], xy[1:]):
            d = math.hypot(b[0] - a[0], b[1] - a[1]) + 2 * self.margin
            x0, x1 = min(a[0], b[0]) - self.margin, max(a[0], b[0]) + self.margin
            y0, y1 = min(a[1], b[1]) - self.margin, max(a[1], b[1]) + self.margin
            c0, c1 = max(int(math.floor(x0)), 0), min(int(math.floor(x1)), self.width - 1)
            r0, r1 = max(int(math.floor(y0)), 0), min(int(math.floor(y1)), self.height - 1)
            block = dens[r0:r1 + 1, c0:c1 + 1]
            if block.size and block.max() != block.min():
                bound += spread * d
        return bound

    # -- map changes ------------------------------------------------------------------------

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> None:
        cells = [(int(r), int(c)) for r, c in cells]
        for r, c in cells:
            self.blocked[r, c] = bool(blocked[r, c])
        self.footprint.apply_changes(self.blocked, cells)
        self.swept.apply_changes(self.blocked, cells)
        self._cache.clear()


class _CarMotionValidator(ob.MotionValidator):
    """OMPL's motion check through :meth:`CarSpace.motion_valid`. It holds the car by a weak
    reference: the car holds the SpaceInformation that holds this validator, and a cycle
    through OMPL's objects would never be freed."""

    def __init__(self, si: ob.SpaceInformation, car: CarSpace) -> None:
        super().__init__(si)
        self._car = car = weakref.proxy(car)

        def check_motion(s1, s2) -> bool:
            return car.motion_valid(s1, s2)

        self.checkMotion = check_motion

    def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
        return self._car.motion_valid(s1, s2)


class CarRiskObjective(ob.PathLengthOptimizationObjective):
    """J = integral of (1 + lambda phi) ds along the car's curves (module docs).

    Its heuristics are the path-length objective's, OMPL's curve length: admissible for J,
    whose density is >= 1, as no path between two poses is shorter than OMPL's curve.
    """

    def __init__(self, car: CarSpace, field: RiskField) -> None:
        super().__init__(car.si)
        self.car = car
        self.field = field
        make_cost = ob.Cost

        def motion_cost(s1, s2):
            return make_cost(car.curve_cost(s1, s2, field))

        self.motionCost = motion_cost

    def motionCost(self, s1, s2):  # noqa: N802 (OMPL's name)
        return ob.Cost(self.car.curve_cost(s1, s2, self.field))

    def stateCost(self, s):  # noqa: N802
        return ob.Cost(self.field.density(s.getX(), s.getY()))

