"""Worlds: a static occupancy map with a start and a goal cell, and the paper's random maps."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from srah_ompl.base.geometry import Cell

__all__ = ["World", "random_world", "maze"]


@dataclass(frozen=True)
class World:
    """A static map ``blocked[row, col]`` (row 0 at the bottom) with start and goal cells."""

    blocked: np.ndarray
    start: Cell
    goal: Cell

    def __post_init__(self) -> None:
        h, w = self.blocked.shape
        for name, (r, c) in (("start", self.start), ("goal", self.goal)):
            if not (0 <= r < h and 0 <= c < w):
                raise ValueError(f"{name} cell {(r, c)} is outside the {h}x{w} map")
            if self.blocked[r, c]:
                raise ValueError(f"{name} cell {(r, c)} is blocked")


def random_world(
    size: int,
    density: float,
    seed: int,
    *,
    obstacles: str = "bernoulli",
    start: Cell | None = None,
    goal: Cell | None = None,
) -> World:
    """The paper's random world: an N x N map with static obstacles drawn from ``seed``.

    ``obstacles="bernoulli"`` (default) blocks each cell independently with probability
    ``density`` (the paper's "placed uniformly at random with density rho"), drawn as
    ``np.random.default_rng(seed).random((N, N)) < density``; ``"exact"`` blocks exactly
    ``round(density * (N * N - 2))`` cells chosen uniformly among the cells other than start
    and goal. Start (default (0, 0)) and goal (default (N-1, N-1)) are then made free.

    Examples
    --------
    >>> w = random_world(15, 0.2, seed=7)
    >>> w.blocked.shape, w.start, w.goal
    ((15, 15), (0, 0), (14, 14))
    """
    if size < 2:
        raise ValueError(f"size must be >= 2, got {size}")
    if not 0.0 <= density < 1.0:
        raise ValueError(f"density must be in [0, 1), got {density}")
    start = (0, 0) if start is None else tuple(start)
    goal = (size - 1, size - 1) if goal is None else tuple(goal)
    rng = np.random.default_rng(seed)
    if obstacles == "bernoulli":
        blocked = rng.random((size, size)) < density
    elif obstacles == "exact":
        blocked = np.zeros((size, size), dtype=bool)
        others = np.array(
            [r * size + c for r in range(size) for c in range(size) if (r, c) not in (start, goal)]
        )
        k = int(round(density * others.size))
        blocked.flat[rng.choice(others, size=k, replace=False)] = True
    else:
        raise ValueError(f"obstacles must be 'bernoulli' or 'exact', got {obstacles!r}")
    for r, c in (start, goal):
        if 0 <= r < size and 0 <= c < size:
            blocked[r, c] = False
    return World(blocked=blocked, start=start, goal=goal)


def maze(cells: int, seed: int = 0) -> np.ndarray:
    """A perfect maze (a random spanning tree by iterative depth-first search) as
    ``blocked`` on a (2 cells + 1)^2 grid: corridors one cell wide, no 2 x 2 free block, so
    no diagonal move is possible without corner cutting.

    Examples
    --------
    >>> b = maze(3, seed=1)
    >>> b.shape, int((~b).sum())  # 9 rooms joined by 8 passages
    ((7, 7), 17)
    """
    side = 2 * cells + 1
    blocked = np.ones((side, side), bool)
    rng = np.random.default_rng(seed)
    seen = np.zeros((cells, cells), bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    blocked[1, 1] = False
    while stack:
        r, c = stack[-1]
        options = [(r + dr, c + dc) for dr, dc in ((1, 0), (0, 1), (-1, 0), (0, -1))
                   if 0 <= r + dr < cells and 0 <= c + dc < cells and not seen[r + dr, c + dc]]
        if not options:
            stack.pop()
            continue
        nr, nc = options[int(rng.integers(len(options)))]
        seen[nr, nc] = True
        blocked[2 * nr + 1, 2 * nc + 1] = False
        blocked[r + nr + 1, c + nc + 1] = False
        stack.append((nr, nc))
    return blocked
