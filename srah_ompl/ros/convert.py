"""ROS message contents to the project's types and back, without importing ROS.

A ``nav_msgs/OccupancyGrid`` holds ``width * height`` values, row-major from cell (0, 0) at
the map's origin, row index along the map's y axis: the project's ``blocked[row, col]``
with row 0 at the bottom. Values are read as map_server's trinary mode does: occupied at
>= 65, free at <= 25 (from 0), unknown at -1 and, here, at anything between or outside
[-1, 100]; unknown cells are blocked or free as the ``unknown`` setting says.

Examples
--------
>>> m = grid_map_of([0, 100, -1, 30], 2, 2, 0.5, (1.0, 2.0, 0.0), unknown="free")
>>> m.blocked.tolist(), m.frame.resolution, m.frame.origin
([[False, True], [False, False]], 0.5, (1.0, 2.0, 0.0))
>>> grid_map_of([0, 100, -1, 30], 2, 2, 0.5, (1.0, 2.0, 0.0)).blocked.tolist()
[[False, True], [True, True]]
>>> round(yaw_of(*quaternion_of(1.0)), 12)
1.0
"""

from __future__ import annotations

import math

import numpy as np

from srah_ompl.base.geometry import MapFrame
from srah_ompl.worlds.world import MAX_SIZE, GridMap

__all__ = ["OCCUPIED_AT", "FREE_AT", "grid_map_of", "yaw_of", "quaternion_of"]

#: map_server's trinary reading of occupancy values (percent): occupied from, free up to.
OCCUPIED_AT = 65
FREE_AT = 25


def grid_map_of(data, width: int, height: int, resolution: float,
                origin: tuple[float, float, float], *, unknown: str = "blocked") -> GridMap:
    """The map of an occupancy grid's values; ``origin`` is (x, y, yaw) of cell (0, 0)'s
    outer corner, ``resolution`` metres per cell. ValueError naming the field if the grid
    is inconsistent (size, resolution, origin)."""
    if unknown not in ("blocked", "free"):
        raise ValueError(f"unknown must be 'blocked' or 'free', got {unknown!r}")
    if not (0 < width <= MAX_SIZE and 0 < height <= MAX_SIZE):
        raise ValueError(f"info.width and info.height must lie in 1..{MAX_SIZE}, got "
                         f"{width} x {height}")
    values = np.asarray(data, dtype=np.int16).ravel()  # int8 messages arrive as bytes/arrays
    if values.size != width * height:
        raise ValueError(f"data holds {values.size} values, not width * height = "
                         f"{width} x {height} = {width * height}")
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"info.resolution must be a finite number > 0, got {resolution!r}")
    if not all(math.isfinite(v) for v in origin):
        raise ValueError(f"info.origin must be finite, got {origin!r}")
    grid = values.reshape(height, width)
    blocked = (grid >= OCCUPIED_AT) & (grid <= 100)
    if unknown == "blocked":
        blocked |= ~(((grid >= 0) & (grid <= FREE_AT)) | blocked)
    return GridMap(np.ascontiguousarray(blocked), MapFrame(float(resolution),
                                                           tuple(map(float, origin))))


def yaw_of(x: float, y: float, z: float, w: float) -> float:
    """The yaw (rotation about z, radians) of a quaternion; NaN if it is not finite or zero."""
    n = x * x + y * y + z * z + w * w
    if not (math.isfinite(n) and n > 0):
        return math.nan
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def quaternion_of(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a rotation by ``yaw`` about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)
