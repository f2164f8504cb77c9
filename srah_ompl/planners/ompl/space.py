"""The OMPL geometry of a map: a point robot in [0, W] x [0, H] over the occupancy raster.

:class:`RasterSpace` builds an ``ob.SpaceInformation`` for a map:

* the state space is ``ob.RealVectorStateSpace(2)`` bounded by the box of the free cells
  grown by the robot radius (:func:`sampling_bounds`; the whole map [0, W] x [0, H] when
  free cells touch its four sides, as on the paper's maps, whose start and goal cells are
  opposite corners): samplers draw only there, so a map that is mostly unknown (blocked)
  space costs no samples outside what is known;
* a state is valid when it lies inside the bounds and its cell is free (a plain Python
  callable given to ``si.setStateValidityChecker``);
* a motion is valid by :func:`srah_ompl.base.raster.motion_valid`: exactly, by walking the cells
  that the segment crosses (a Python subclass of ``ob.MotionValidator``), so planners never
  sample states along motions.

With a robot radius r > 0 the robot is an exact disc (:class:`srah_ompl.base.footprint.DiscFootprint`):
a state is valid when the disc around it meets no blocked square and stays inside the map,
a motion when the disc swept along it does (touching at distance exactly r is allowed). The
validity checker and the motion validator call the footprint's compiled kernels directly
(:data:`~srah_ompl.base.footprint.point_entry`, :data:`~srah_ompl.base.footprint.segment_entry`).
With r = 0 everything is as for the point robot above.

The validity data are flat numpy arrays that the compiled kernels read (the map as uint8,
and with a radius its per-row prefix sums). When dynamic obstacles change the map,
:meth:`RasterSpace.apply_changes` updates them in place for just the changed cells, so the
callbacks, which hold references to the same arrays, see the new map at once.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from ompl import base as ob

from srah_ompl.base.footprint import (
    DiscFootprint,
    check_radius,
    point_entry,
    segment_entry,
)
from srah_ompl.base.raster import (
    motion_valid_compiled,
    motions_valid,
    valid_code_entry,
    valid_exact,
)
from srah_ompl.planners.family import INFLATION_FACTOR_GONE

__all__ = ["RasterSpace", "RasterMotionValidator", "DiscMotionValidator", "sampling_bounds",
           "ompl_bounds"]


class RasterMotionValidator(ob.MotionValidator):
    """Exact motion validity on a unit-cell raster (the map's own resolution).

    ``flat`` is the raster as a flat uint8 numpy array, read (never copied) at every call.
    """

    def __init__(self, si: ob.SpaceInformation, flat: np.ndarray, width: int, height: int) -> None:
        super().__init__(si)
        self._flat = flat
        self._w = width
        self._h = height
        if not (flat.dtype == np.uint8 and flat.ndim == 1 and flat.flags.c_contiguous):
            raise ValueError("the validity raster must be a flat C-contiguous uint8 array")
        kernel = valid_code_entry
        exact = valid_exact

        def check_motion_fast(s1, s2):
            x0 = s1[0]
            y0 = s1[1]
            x1 = s2[0]
            y1 = s2[1]
            code = kernel(x0, y0, x1, y1, flat, width, height)
            if code == 2:
                return exact(x0, y0, x1, y1, flat, width, height)
            return code == 1

        # The binding looks the override up on the instance: a closure skips attribute lookups.
        self.checkMotion = check_motion_fast

    def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
        x0 = s1[0]
        y0 = s1[1]
        x1 = s2[0]
        y1 = s2[1]
        code = valid_code_entry(x0, y0, x1, y1, self._flat, self._w, self._h)
        if code == 2:  # through (or within rounding of) a grid vertex: decide exactly
            return valid_exact(x0, y0, x1, y1, self._flat, self._w, self._h)
        return code == 1


class DiscMotionValidator(ob.MotionValidator):
    """Exact motion validity of a disc robot: the disc swept along the motion is free.

    Reads the footprint's flat arrays (never copied) at every call.
    """

    def __init__(self, si: ob.SpaceInformation, footprint: DiscFootprint) -> None:
        super().__init__(si)
        self._footprint = footprint
        flat, prefix = footprint.flat, footprint.prefix
        width, height, radius = footprint.width, footprint.height, footprint.radius
        kernel = segment_entry

        def check_motion_fast(s1, s2):
            return kernel(s1[0], s1[1], s2[0], s2[1], flat, prefix, width, height, radius)

        self.checkMotion = check_motion_fast

    def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
        f = self._footprint
        return segment_entry(s1[0], s1[1], s2[0], s2[1], f.flat, f.prefix, f.width, f.height,
                             f.radius)


def _state_checker(flat: list, width: int, height: int):
    """A validity callable over ``flat`` (the map as a flat list) for a point robot."""

    def is_valid(state) -> bool:
        x = state[0]
        y = state[1]
        if not (0.0 <= x <= width and 0.0 <= y <= height):
            return False
        c = int(x)
        r = int(y)
        return not flat[(r if r < height else height - 1) * width + (c if c < width else width - 1)]

    return is_valid


def _disc_checker(footprint: DiscFootprint):
    """A validity callable for a disc robot (the footprint's compiled point kernel)."""
    flat, prefix = footprint.flat, footprint.prefix
    width, height, radius = footprint.width, footprint.height, footprint.radius
    kernel = point_entry

    def is_valid(state) -> bool:
        return kernel(state[0], state[1], flat, prefix, width, height, radius)

    return is_valid


def sampling_bounds(blocked: np.ndarray, radius: float = 0.0) -> tuple[tuple[float, float],
                                                                       tuple[float, float]]:
    """((x_min, x_max), (y_min, y_max)): the bounding box of the free cells grown by
    ``radius`` and clipped to the map, the box OMPL samples (the whole map when no cell is
    free). Every valid state lies in it: a valid state's cell is free.

    Examples
    --------
    >>> b = np.ones((10, 10), bool); b[2:4, 5:8] = False
    >>> sampling_bounds(b, 0.5)
    ((4.5, 8.5), (1.5, 4.5))
    """
    h, w = blocked.shape
    rows = np.flatnonzero((~blocked).any(axis=1))
    cols = np.flatnonzero((~blocked).any(axis=0))
    if rows.size == 0:
        return (0.0, float(w)), (0.0, float(h))
    c0, c1, r0, r1 = (float(v) for v in (cols[0], cols[-1] + 1, rows[0], rows[-1] + 1))
    return ((max(c0 - radius, 0.0), min(c1 + radius, float(w))),
            (max(r0 - radius, 0.0), min(r1 + radius, float(h))))


def ompl_bounds(box: tuple[tuple[float, float], tuple[float, float]]) -> ob.RealVectorBounds:
    """OMPL bounds of a box ((x_min, x_max), (y_min, y_max)) in cells."""
    (x0, x1), (y0, y1) = box
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0)
    bounds.setLow(1, y0)
    bounds.setHigh(0, x1)
    bounds.setHigh(1, y1)
    return bounds


class RasterSpace:
    """SpaceInformation, validity checker and motion validator for one map.

    Parameters
    ----------
    blocked : (H, W) bool array
        The map; copied (the caller keeps ownership of its array).
    robot_radius : float
        0 for a point robot (the raster rules); otherwise the exact disc robot of that
        radius (:class:`~srah_ompl.base.footprint.DiscFootprint`; the map border counts as
        an obstacle).

    Attributes
    ----------
    si : ob.SpaceInformation
        Set up, with the validity checker and motion validator installed.
    space : ob.RealVectorStateSpace
    blocked : (H, W) bool array
        This object's copy of the map, updated by :meth:`apply_changes`.
    footprint : DiscFootprint
        The robot (radius 0 for a point robot): validity, batches and :meth:`connected`.
    valid_raster : (H, W) bool array or None
        The raster that validity is decided on for a point robot (the map); None for a disc.
    scale : int
        1 (cells of the validity data per map unit; kept for callers that pad by it).
    bounds : ((x_min, x_max), (y_min, y_max))
        The box the state space samples (:func:`sampling_bounds`).
    """

    def __init__(self, blocked: np.ndarray, *, robot_radius: float = 0.0, **kwargs) -> None:
        if "inflation_factor" in kwargs:
            raise ValueError(INFLATION_FACTOR_GONE)
        if kwargs:
            raise TypeError(f"RasterSpace got unexpected keyword arguments {sorted(kwargs)}")
        self.blocked = np.array(blocked, dtype=bool)
        if self.blocked.ndim != 2 or 0 in self.blocked.shape:
            raise ValueError(f"blocked must be a non-empty 2-D array, got shape {self.blocked.shape}")
        self.height, self.width = self.blocked.shape
        self.robot_radius = check_radius(robot_radius)
        self.scale = 1
        self.footprint = DiscFootprint(self.blocked, self.robot_radius)
        if self.robot_radius > 0:
            self.valid_raster = None
            self.flat = self.footprint.flat
            self._flat_list = None
        else:
            self.valid_raster = self.blocked.copy()
            self.flat = self.valid_raster.astype(np.uint8).ravel()
            self._flat_list = self.valid_raster.ravel().tolist()  # faster to index from Python

        self.space = ob.RealVectorStateSpace(2)
        self.bounds = sampling_bounds(self.blocked, self.robot_radius)
        self.space.setBounds(ompl_bounds(self.bounds))
        self.si = ob.SpaceInformation(self.space)
        if self.robot_radius > 0:
            self.state_valid = _disc_checker(self.footprint)
            self.motion_validator = DiscMotionValidator(self.si, self.footprint)
        else:
            self.state_valid = _state_checker(self._flat_list, self.width, self.height)
            self.motion_validator = RasterMotionValidator(self.si, self.flat, self.width,
                                                          self.height)
        self.si.setStateValidityChecker(self.state_valid)
        self.si.setMotionValidator(self.motion_validator)
        self.si.setup()

    # -- queries in plain coordinates ------------------------------------------------------

    def point_valid(self, x: float, y: float) -> bool:
        """Whether the point (x, y) is a valid state."""
        if self.robot_radius > 0:
            return self.footprint.point_valid(x, y)
        state = (float(x), float(y))
        return self.state_valid(state)

    def segment_valid(self, p: tuple[float, float], q: tuple[float, float]) -> bool:
        """Whether the motion p -> q is valid (the rule the planners use)."""
        if self.robot_radius > 0:
            return self.footprint.segment_valid(p, q)
        return motion_valid_compiled(float(p[0]), float(p[1]), float(q[0]), float(q[1]),
                                     self.flat, self.width, self.height)

    def segments_valid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Validity of every motion a[i] -> b[i] ((n, 2) arrays of (x, y)), vectorised."""
        if self.robot_radius > 0:
            return self.footprint.segments_valid(a, b)
        return motions_valid(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64),
                             self.flat, self.width, self.height)

    def path_valid(self, points: np.ndarray) -> bool:
        """Whether the polyline ``points`` ((k, 2) of (x, y)) is valid, states and motions."""
        pts = [(float(x), float(y)) for x, y in np.asarray(points, dtype=np.float64)]
        if not pts or not all(self.point_valid(*p) for p in pts):
            return False
        return all(self.segment_valid(a, b) for a, b in zip(pts, pts[1:]))

    def connected(self, p: tuple[float, float], q: tuple[float, float]) -> bool:
        """Whether any valid path joins p and q (:meth:`DiscFootprint.connected`)."""
        return self.footprint.connected(p, q)

    def make_state(self, x: float, y: float):
        """A new OMPL state at (x, y) (owned by ``si``)."""
        s = self.si.allocState()
        s[0] = float(x)
        s[1] = float(y)
        return s

    # -- map changes -----------------------------------------------------------------------

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> None:
        """Bring the validity data up to date after ``cells`` of ``blocked`` changed."""
        cells = [(int(r), int(c)) for r, c in cells]
        if not cells:
            return
        for r, c in cells:
            self.blocked[r, c] = bool(blocked[r, c])
        self.footprint.apply_changes(self.blocked, cells)  # updates self.flat with a radius
        if self.robot_radius > 0:
            return
        w = self.width
        for r, c in cells:
            v = bool(self.blocked[r, c])
            self.valid_raster[r, c] = v
            self.flat[r * w + c] = v
            self._flat_list[r * w + c] = v
