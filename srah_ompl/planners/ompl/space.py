"""The OMPL geometry of a map: a point robot in [0, W] x [0, H] over the occupancy raster.

:class:`RasterSpace` builds an ``ob.SpaceInformation`` for a map:

* the state space is ``ob.RealVectorStateSpace(2)`` with bounds [0, W] x [0, H];
* a state is valid when it lies inside the bounds and its cell is free (a plain Python
  callable given to ``si.setStateValidityChecker``);
* a motion is valid by :func:`srah_ompl.base.raster.motion_valid`: exactly, by walking the cells
  that the segment crosses (a Python subclass of ``ob.MotionValidator``), so planners never
  sample states along motions.

With a robot radius the validity raster is the conservative inflation of
:mod:`srah_ompl.base.footprint`, possibly finer than the map by an integer factor; coordinates are
scaled by that factor before the raster walk.

The validity raster is kept as a flat uint8 numpy array that the compiled raster walk
(:func:`srah_ompl.base.raster.motion_valid_compiled`) reads. When dynamic obstacles change the
map, :meth:`RasterSpace.apply_changes` updates it in place for just the changed cells (and,
with a radius, the fine cells within reach of them), so the callbacks, which hold references
to the same array, see the new map at once.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from ompl import base as ob

from grid.components import label_components
from srah_ompl.base.footprint import inflate, update_inflation
from srah_ompl.base.geometry import cell_of
from srah_ompl.base.raster import (
    motion_valid_compiled,
    motions_valid,
    valid_code_entry,
    valid_exact,
)

__all__ = ["RasterSpace", "RasterMotionValidator", "ScaledRasterMotionValidator"]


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


class ScaledRasterMotionValidator(ob.MotionValidator):
    """Exact motion validity on a raster ``scale`` times finer than the map."""

    def __init__(self, si: ob.SpaceInformation, flat: np.ndarray, width: int, height: int,
                 scale: int) -> None:
        super().__init__(si)
        self._flat = flat
        self._w = width
        self._h = height
        self._k = float(scale)

    def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
        k = self._k
        return motion_valid_compiled(s1[0] * k, s1[1] * k, s2[0] * k, s2[1] * k, self._flat,
                                     self._w, self._h)


def _state_checker(flat: list, width: int, height: int, scale: int):
    """A validity callable over ``flat`` (a raster ``scale`` times finer than [0, W] x [0, H])."""
    fw, fh = width * scale, height * scale
    if scale == 1:

        def is_valid(state) -> bool:
            x = state[0]
            y = state[1]
            if not (0.0 <= x <= width and 0.0 <= y <= height):
                return False
            c = int(x)
            r = int(y)
            return not flat[(r if r < height else height - 1) * width + (c if c < width else width - 1)]

    else:
        k = float(scale)

        def is_valid(state) -> bool:
            x = state[0]
            y = state[1]
            if not (0.0 <= x <= width and 0.0 <= y <= height):
                return False
            c = int(x * k)
            r = int(y * k)
            return not flat[(r if r < fh else fh - 1) * fw + (c if c < fw else fw - 1)]

    return is_valid


class RasterSpace:
    """SpaceInformation, validity checker and motion validator for one map.

    Parameters
    ----------
    blocked : (H, W) bool array
        The map; copied (the caller keeps ownership of its array).
    robot_radius : float
        0 for a point robot; otherwise obstacles are inflated by it (conservatively).
    inflation_factor : int
        The validity raster is this many times finer than the map (only with a radius).
    border : bool
        With a radius, whether the map border also counts as an obstacle.

    Attributes
    ----------
    si : ob.SpaceInformation
        Set up, with the validity checker and motion validator installed.
    space : ob.RealVectorStateSpace
    blocked : (H, W) bool array
        This object's copy of the map, updated by :meth:`apply_changes`.
    valid_raster : (H*k, W*k) bool array
        The raster that validity is decided on (the map itself for a point robot).
    scale : int
        k, cells of ``valid_raster`` per map unit.
    """

    def __init__(
        self,
        blocked: np.ndarray,
        *,
        robot_radius: float = 0.0,
        inflation_factor: int = 1,
        border: bool = False,
    ) -> None:
        self.blocked = np.array(blocked, dtype=bool)
        if self.blocked.ndim != 2 or 0 in self.blocked.shape:
            raise ValueError(f"blocked must be a non-empty 2-D array, got shape {self.blocked.shape}")
        self.height, self.width = self.blocked.shape
        self.robot_radius = float(robot_radius)
        self.border = bool(border)
        if self.robot_radius > 0:
            self.valid_raster, self.scale = inflate(self.blocked, self.robot_radius,
                                                    inflation_factor, border=self.border)
        else:
            self.valid_raster, self.scale = self.blocked.copy(), 1
        self.flat = self.valid_raster.astype(np.uint8).ravel()
        self._flat_list = self.valid_raster.ravel().tolist()  # faster to index from Python
        self._fw = self.width * self.scale
        self._fh = self.height * self.scale

        self.space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, 0.0)
        bounds.setLow(1, 0.0)
        bounds.setHigh(0, float(self.width))
        bounds.setHigh(1, float(self.height))
        self.space.setBounds(bounds)
        self.si = ob.SpaceInformation(self.space)
        self.state_valid = _state_checker(self._flat_list, self.width, self.height, self.scale)
        self.si.setStateValidityChecker(self.state_valid)
        if self.scale == 1:
            self.motion_validator = RasterMotionValidator(self.si, self.flat, self._fw, self._fh)
        else:
            self.motion_validator = ScaledRasterMotionValidator(self.si, self.flat, self._fw,
                                                                self._fh, self.scale)
        self.si.setMotionValidator(self.motion_validator)
        self.si.setup()

    # -- queries in plain coordinates ------------------------------------------------------

    def point_valid(self, x: float, y: float) -> bool:
        """Whether the point (x, y) is a valid state."""
        state = (float(x), float(y))
        return self.state_valid(state)

    def segment_valid(self, p: tuple[float, float], q: tuple[float, float]) -> bool:
        """Whether the motion p -> q is valid (the rule the planners use)."""
        k = self.scale
        return motion_valid_compiled(float(p[0]) * k, float(p[1]) * k, float(q[0]) * k,
                                     float(q[1]) * k, self.flat, self._fw, self._fh)

    def segments_valid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Validity of every motion a[i] -> b[i] ((n, 2) arrays of (x, y)), vectorised."""
        k = self.scale
        return motions_valid(np.asarray(a, dtype=np.float64) * k, np.asarray(b, dtype=np.float64) * k,
                             self.flat, self._fw, self._fh)

    def path_valid(self, points: np.ndarray) -> bool:
        """Whether the polyline ``points`` ((k, 2) of (x, y)) is valid, states and motions."""
        pts = [(float(x), float(y)) for x, y in np.asarray(points, dtype=np.float64)]
        if not pts or not all(self.point_valid(*p) for p in pts):
            return False
        return all(self.segment_valid(a, b) for a, b in zip(pts, pts[1:]))

    def make_state(self, x: float, y: float):
        """A new OMPL state at (x, y) (owned by ``si``)."""
        s = self.si.allocState()
        s[0] = float(x)
        s[1] = float(y)
        return s

    # -- map changes -----------------------------------------------------------------------

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> None:
        """Bring the validity raster up to date after ``cells`` of ``blocked`` changed."""
        cells = [(int(r), int(c)) for r, c in cells]
        if not cells:
            return
        for r, c in cells:
            self.blocked[r, c] = bool(blocked[r, c])
        if self.scale == 1 and self.robot_radius <= 0:
            w = self.width
            for r, c in cells:
                v = bool(self.blocked[r, c])
                self.valid_raster[r, c] = v
                self.flat[r * w + c] = v
                self._flat_list[r * w + c] = v
            return
        changed = update_inflation(self.valid_raster, self.blocked, cells, self.robot_radius,
                                   self.scale, border=self.border)
        fw = self._fw
        for r, c in changed:
            v = bool(self.valid_raster[r, c])
            self.flat[r * fw + c] = v
            self._flat_list[r * fw + c] = v

    def connected(self, p: tuple[float, float], q: tuple[float, float]) -> bool:
        """Whether a valid path joins the points p and q: for a point robot exactly when
        their cells are 4-connected through free cells (the corner rule makes a contact
        at a single vertex impassable); with a radius, on the validity raster."""
        if not (self.point_valid(*p) and self.point_valid(*q)):
            return False
        labels, _ = label_components(self.valid_raster)
        k = self.scale
        fh, fw = self.valid_raster.shape
        a = cell_of(p[0] * k, p[1] * k, fw, fh)
        b = cell_of(q[0] * k, q[1] * k, fw, fh)
        return bool(labels[a] >= 0 and labels[a] == labels[b])
