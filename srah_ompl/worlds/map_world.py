"""Worlds on a map file: a loaded map with endpoints fixed or drawn per trial from its seed.

For scenarios with ``world.map = "path"``: the static map is the file's (read once per
process and cached), and with ``endpoints = "random"`` every trial draws its start and goal
from its seed as a pair of distinct free cells in the same connected region, so that a path
exists on the static map. The draw: ``rng = numpy.random.default_rng(seed)``; the start is
uniform over the free cells whose region has at least two cells, the goal uniform over the
other cells of the start's region. (4- and 8-connected regions coincide without corner
cutting, see :mod:`grid.components`.)

Examples
--------
>>> import numpy as np
>>> b = np.zeros((4, 4), bool); b[:, 2] = True
>>> w = map_world(b, seed=3)
>>> w.start_cell != w.goal_cell and (w.start[0] < 2) == (w.goal[0] < 2)
True
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from grid.components import label_components
from srah_ompl.base.footprint import centre_blocked
from srah_ompl.base.geometry import Cell, cell_centre, cell_of
from srah_ompl.worlds.map_files import load_map
from srah_ompl.worlds.world import GridMap, World

__all__ = ["map_world", "random_endpoints", "cached_map"]


@functools.lru_cache(maxsize=8)
def _cached(path: str, unknown_free: bool) -> tuple[GridMap, np.ndarray, np.ndarray]:
    grid_map = load_map(path, unknown_free=unknown_free)
    grid_map.blocked.setflags(write=False)
    labels, sizes = label_components(grid_map.blocked)
    return grid_map, labels, sizes


@functools.lru_cache(maxsize=8)
def _cached_config(path: str, unknown_free: bool, radius: float):
    grid_map = _cached(path, unknown_free)[0]
    config = centre_blocked(grid_map.blocked, grid_map.frame.length_to_raster(radius))
    config.setflags(write=False)
    labels, sizes = label_components(config)
    return config, labels, sizes


def cached_map(path: str | Path, *, unknown_free: bool = False) -> GridMap:
    """The map file's :class:`GridMap` (its array read-only; read once per process)."""
    return _cached(str(Path(path).resolve()), bool(unknown_free))[0]


def random_endpoints(
    blocked: np.ndarray, seed: int, labels: np.ndarray | None = None, sizes: np.ndarray | None = None
) -> tuple[Cell, Cell]:
    """A start and goal cell drawn from ``seed``: distinct, free and connected.

    Raises
    ------
    ValueError
        If no region of the map has two free cells.
    """
    if labels is None or sizes is None:
        labels, sizes = label_components(blocked)
    flat = labels.ravel()
    ok = flat >= 0
    ok[ok] = sizes[flat[ok]] >= 2
    candidates = np.flatnonzero(ok)
    if candidates.size == 0:
        raise ValueError("the map has no two connected free cells")
    rng = np.random.default_rng(seed)
    s = int(candidates[rng.integers(candidates.size)])
    region = np.flatnonzero(flat == flat[s])
    others = region[region != s]
    g = int(others[rng.integers(others.size)])
    w = blocked.shape[1]
    return (s // w, s % w), (g // w, g % w)


def map_world(
    source, seed: int, *, start: tuple[float, float] | None = None,
    goal: tuple[float, float] | None = None, goal_radius: float | None = None,
    unknown_free: bool = False, robot_radius: float = 0.0,
) -> World:
    """The world of one trial on a map: given endpoints, or drawn from ``seed`` when None.

    ``source`` is a ``blocked`` array, a :class:`GridMap` or a map file (.map, .yaml).
    ``start`` and ``goal`` are points in the map frame; a drawn endpoint is the centre of a
    cell drawn as :func:`random_endpoints` says. With one endpoint given the other is drawn
    uniformly from the cells connected to its cell. With ``robot_radius`` (map units) > 0
    endpoints are drawn where a disc robot of that radius fits, among the cells connected on
    its configuration map (:func:`srah_ompl.base.footprint.centre_blocked`); with 0 the draw
    is the one above. The World holds a fresh copy of the map.
    """
    labels = sizes = None
    if isinstance(source, np.ndarray):
        grid_map = GridMap(source)
    elif isinstance(source, GridMap):
        grid_map = source
    else:
        grid_map, labels, sizes = _cached(str(Path(source).resolve()), bool(unknown_free))
    if robot_radius > 0:
        if labels is not None:  # a map file: its configuration map read once per process
            config, labels, sizes = _cached_config(str(Path(source).resolve()),
                                                   bool(unknown_free), float(robot_radius))
        else:
            config = centre_blocked(grid_map.blocked,
                                    grid_map.frame.length_to_raster(robot_radius))
        try:
            ends = _draw_on(grid_map, config, seed, start, goal, labels, sizes)
        except ValueError as exc:
            raise ValueError(f"{exc} where a robot of radius {robot_radius:g} fits") from None
        return World(np.array(grid_map.blocked, dtype=bool), *ends, goal_radius, grid_map.frame)
    start, goal = _draw_on(grid_map, grid_map.blocked, seed, start, goal, labels, sizes)
    return World(np.array(grid_map.blocked, dtype=bool), tuple(start), tuple(goal), goal_radius,
                 grid_map.frame)


def _draw_on(grid_map: GridMap, blocked: np.ndarray, seed: int, start, goal, labels=None,
             sizes=None) -> tuple[tuple[float, float], tuple[float, float]]:
    """Start and goal points: as given, or drawn among the free cells of ``blocked``."""
    frame = grid_map.frame
    if start is None and goal is None:
        cells = random_endpoints(blocked, seed, labels, sizes)
        start, goal = (frame.to_map(*cell_centre(c)) for c in cells)
    elif start is None or goal is None:
        # One endpoint given: draw the other from its cell's region.
        if labels is None:
            labels, sizes = label_components(blocked)
        fixed = start if start is not None else goal
        cell = _cell_of_point(GridMap(blocked, frame), fixed)
        region = np.flatnonzero(labels.ravel() == labels[cell])
        region = region[region != cell[0] * blocked.shape[1] + cell[1]]
        if region.size == 0:
            raise ValueError(f"the point {fixed} has no free cell connected to its cell")
        k = int(region[np.random.default_rng(seed).integers(region.size)])
        other = frame.to_map(*cell_centre((k // blocked.shape[1], k % blocked.shape[1])))
        start, goal = (fixed, other) if start is not None else (other, fixed)
    return tuple(start), tuple(goal)


def _cell_of_point(grid_map: GridMap, point) -> Cell:
    """The free cell of a map-frame point; ValueError if it is off the map or blocked."""
    h, w = grid_map.blocked.shape
    u, v = grid_map.frame.to_raster(*point)
    if not (0.0 <= u <= w and 0.0 <= v <= h):
        raise ValueError(f"the point {tuple(point)} is outside the map")
    cell = cell_of(u, v, w, h)
    if grid_map.blocked[cell]:
        raise ValueError(f"the point {tuple(point)} lies in the blocked cell (row, col) = {cell}")
    return cell
