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
>>> w.start != w.goal and (w.start[1] < 2) == (w.goal[1] < 2)
True
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from grid.components import label_components
from srah_ompl.worlds.map_files import load_map
from srah_ompl.worlds.world import World

__all__ = ["map_world", "random_endpoints", "cached_map"]

Cell = tuple[int, int]


@functools.lru_cache(maxsize=8)
def _cached(path: str, unknown_free: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    blocked = load_map(path, unknown_free=unknown_free)
    blocked.setflags(write=False)
    labels, sizes = label_components(blocked)
    return blocked, labels, sizes


def cached_map(path: str | Path, *, unknown_free: bool = False) -> np.ndarray:
    """The map file's ``blocked`` array (read-only, read once per process)."""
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
    blocked_or_path, seed: int, *, start: Cell | None = None, goal: Cell | None = None,
    unknown_free: bool = False,
) -> World:
    """The world of one trial on a map: given endpoints, or drawn from ``seed`` when None.

    With one endpoint given the other is drawn uniformly from the cells connected to it.

    ``blocked_or_path`` is a ``blocked`` array or a map file (.map, .yaml). The World holds
    a fresh copy of the map.
    """
    if isinstance(blocked_or_path, np.ndarray):
        blocked = blocked_or_path
        labels = sizes = None
    else:
        blocked, labels, sizes = _cached(str(Path(blocked_or_path).resolve()), bool(unknown_free))
    if start is None and goal is None:
        start, goal = random_endpoints(blocked, seed, labels, sizes)
    elif start is None or goal is None:
        # One endpoint given: draw the other from its region.
        if labels is None:
            labels, sizes = label_components(blocked)
        fixed = tuple(start if start is not None else goal)
        World(np.asarray(blocked), fixed, fixed)  # validates the given endpoint
        region = np.flatnonzero(labels.ravel() == labels[fixed])
        region = region[region != fixed[0] * blocked.shape[1] + fixed[1]]
        if region.size == 0:
            raise ValueError(f"cell {fixed} has no free cell connected to it")
        k = int(region[np.random.default_rng(seed).integers(region.size)])
        other = (k // blocked.shape[1], k % blocked.shape[1])
        start, goal = (fixed, other) if start is not None else (other, fixed)
    return World(np.array(blocked, dtype=bool), tuple(start), tuple(goal))
