"""Map files of either family, read by their extension: Moving AI ``.map``
(:mod:`srah_ompl.worlds.movingai`) and ROS map_server ``.yaml`` (:mod:`srah_ompl.worlds.ros_map`).

Every loader returns maps in the project's convention, ``blocked[row, col]`` of shape
(H, W) with row 0 at the *bottom*. Both file families store the top row first, so the rows
are flipped exactly once, in the family's module. Every problem with an input file raises
:class:`MapError` (a ValueError, from :mod:`srah_ompl.worlds.map_input`) whose message names
the file, and the line where there is one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from srah_ompl.base.geometry import UNIT_FRAME
from srah_ompl.worlds.map_input import MapError
from srah_ompl.worlds.movingai import load_movingai_map
from srah_ompl.worlds.ros_map import load_ros_map
from srah_ompl.worlds.world import GridMap

__all__ = ["MapError", "load_map", "load_blocked"]


def load_map(path: str | Path, *, unknown_free: bool = False) -> GridMap:
    """Read a map file, by its extension, as a :class:`~srah_ompl.worlds.world.GridMap`:
    ``blocked[row, col]`` (row 0 at the bottom) and its map frame.

    A ROS map's frame is its yaml's ``resolution`` and ``origin`` (metres); a Moving AI
    map's is one unit per cell with the origin at the bottom-left corner.

    Raises
    ------
    MapError
        For another extension, or any problem with the file.
    """
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        ros = load_ros_map(path, unknown_free=unknown_free)
        return GridMap(ros.blocked, ros.frame, str(path))
    return GridMap(load_blocked(path), UNIT_FRAME, str(path))


def load_blocked(path: str | Path, *, unknown_free: bool = False) -> np.ndarray:
    """Read a map file as ``blocked[row, col]`` (row 0 at the bottom), by its extension.

    ``.map``: Moving AI (:func:`load_movingai_map`); ``.yaml`` / ``.yml``: ROS map_server
    (:func:`load_ros_map`, with ``unknown_free``).

    Raises
    ------
    MapError
        For another extension, or any problem with the file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".map":
        return load_movingai_map(path)
    if suffix in (".yaml", ".yml"):
        return load_ros_map(path, unknown_free=unknown_free).blocked
    raise MapError(
        f"{path}: unknown map format {path.suffix!r} (expected a Moving AI .map or a ROS .yaml)"
    )
