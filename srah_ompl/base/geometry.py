"""Cells, points and map frames: the one place where cell indices and points meet.

Three coordinate systems, converted only here:

* **Map frame** (what users speak): points (x, y) in the map's own units. For a ROS
  map_server map that is metres, placed by the yaml's ``origin`` (x, y, yaw: the pose of
  the outer bottom-left corner of cell (0, 0)) and ``resolution`` (metres per cell); for
  Moving AI and random maps one unit per cell with the origin at the bottom-left corner,
  so that map frame and raster coincide (:data:`UNIT_FRAME`).
* **Raster** (what planners compute in): points (u, v) in cells, u along columns, v along
  rows, the map being [0, W] x [0, H].
* **Cells**: indices (row, col), numpy's order, as ``grid/`` uses them.

A map is ``blocked[row, col]`` of shape (H, W); cell (r, c) is the half-open unit square
x in [c, c+1), y in [r, r+1), row 0 at the bottom. A point (x, y) of [0, W] x [0, H] lies in
cell (floor(y), floor(x)), except that points on the top or right boundary (x == W or
y == H) belong to the last column or row. Cell centres are at +0.5.

Examples
--------
>>> cell_of(2.7, 0.3, 15, 15), cell_centre((0, 2))
((0, 2), (2.5, 0.5))
>>> cell_of(15.0, 15.0, 15, 15)
(14, 14)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Cell", "cell_of", "cell_centre", "MapFrame", "UNIT_FRAME"]

#: A cell index (row, col), numpy's order.
Cell = tuple[int, int]


def cell_of(x: float, y: float, width: int, height: int) -> Cell:
    """The cell (row, col) that holds the point (x, y) of [0, W] x [0, H].

    Raises
    ------
    ValueError
        If the point is not a finite point of the map (NaN included).
    """
    try:
        inside = 0.0 <= x <= width and 0.0 <= y <= height and width >= 1 and height >= 1
    except TypeError:
        inside = False
    if not inside:
        raise ValueError(f"cell_of: the point {(x, y)} is not a point of the map "
                         f"[0, {width}] x [0, {height}]")
    c = int(x)
    r = int(y)
    if c >= width:
        c = width - 1
    if r >= height:
        r = height - 1
    return r, c


def cell_centre(cell: Cell) -> tuple[float, float]:
    """The (x, y) centre of cell (row, col)."""
    return (cell[1] + 0.5, cell[0] + 0.5)


@dataclass(frozen=True)
class MapFrame:
    """How a map's raster sits in its map frame: ``resolution`` units per cell and the
    ``origin`` (x, y, yaw) of the outer bottom-left corner of cell (0, 0).

    Examples
    --------
    >>> f = MapFrame(0.25, (-10.0, -10.0, 0.0))
    >>> f.to_raster(-9.875, -9.875), f.to_map(0.5, 0.5)
    ((0.5, 0.5), (-9.875, -9.875))
    >>> g = MapFrame(2.0, (1.0, 1.0, math.pi / 2))  # x along the map's rows
    >>> tuple(round(v, 9) for v in g.to_map(1.0, 0.0))
    (1.0, 3.0)
    """

    resolution: float = 1.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not (isinstance(self.resolution, (int, float)) and math.isfinite(self.resolution)
                and self.resolution > 0):
            raise ValueError(f"resolution must be a finite number > 0, got {self.resolution!r}")
        if len(self.origin) != 3 or not all(math.isfinite(float(v)) for v in self.origin):
            raise ValueError(f"origin must be three finite numbers (x, y, yaw), got {self.origin!r}")
        object.__setattr__(self, "origin", tuple(float(v) for v in self.origin))
        yaw = self.origin[2]
        object.__setattr__(self, "_rot", (math.cos(yaw), math.sin(yaw)))

    @property
    def is_unit(self) -> bool:
        """Whether map frame and raster coincide."""
        return self.resolution == 1.0 and self.origin == (0.0, 0.0, 0.0)

    def to_raster(self, x, y):
        """Map-frame point(s) -> raster (u, v) in cells; scalars or arrays."""
        if isinstance(x, (int, float)) and isinstance(y, (int, float)):  # one point: no numpy
            (ox, oy, _), (c, s), k = self.origin, self._rot, self.resolution
            dx, dy = float(x) - ox, float(y) - oy
            return (c * dx + s * dy) / k, (-s * dx + c * dy) / k
        if self.is_unit:
            return _scalars(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        ox, oy, yaw = self.origin
        dx = np.asarray(x, dtype=np.float64) - ox
        dy = np.asarray(y, dtype=np.float64) - oy
        c, s = math.cos(yaw), math.sin(yaw)
        return _scalars((c * dx + s * dy) / self.resolution, (-s * dx + c * dy) / self.resolution)

    def to_map(self, u, v):
        """Raster point(s) (u, v) in cells -> map frame (x, y); scalars or arrays."""
        if isinstance(u, (int, float)) and isinstance(v, (int, float)):  # one point: no numpy
            (ox, oy, _), (c, s), k = self.origin, self._rot, self.resolution
            a, b = float(u) * k, float(v) * k
            return ox + c * a - s * b, oy + s * a + c * b
        if self.is_unit:
            return _scalars(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
        ox, oy, yaw = self.origin
        a = np.asarray(u, dtype=np.float64) * self.resolution
        b = np.asarray(v, dtype=np.float64) * self.resolution
        c, s = math.cos(yaw), math.sin(yaw)
        return _scalars(ox + c * a - s * b, oy + s * a + c * b)

    def points_to_map(self, points: np.ndarray) -> np.ndarray:
        """An (n, 2) array of raster points in the map frame."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if self.is_unit or not pts.shape[0]:
            return pts.copy()
        x, y = self.to_map(pts[:, 0], pts[:, 1])
        return np.column_stack([x, y])

    def points_to_raster(self, points: np.ndarray) -> np.ndarray:
        """An (n, 2) array of map-frame points in raster units."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if self.is_unit or not pts.shape[0]:
            return pts.copy()
        u, v = self.to_raster(pts[:, 0], pts[:, 1])
        return np.column_stack([u, v])

    def length_to_raster(self, length: float) -> float:
        """A length (radius, distance) in map units, in cells."""
        return float(length) / self.resolution

    def length_to_map(self, length: float) -> float:
        """A length in cells, in map units."""
        return float(length) * self.resolution


def _scalars(a: np.ndarray, b: np.ndarray):
    if a.ndim == 0:
        return float(a), float(b)
    return a, b


#: The frame of random and Moving AI maps: one unit per cell, origin at the bottom-left.
UNIT_FRAME = MapFrame()
