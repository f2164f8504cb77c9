"""The dynamic-obstacle process: cells around the agent become blocked with probability p_dyn."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from srah_ompl.sim.events import cell_u, step_key

__all__ = ["Dynamics", "spawn_events", "NEIGHBOURHOODS"]

Cell = tuple[int, int]

NEIGHBOURHOODS: dict[int, tuple[Cell, ...]] = {
    4: ((1, 0), (0, 1), (-1, 0), (0, -1)),
    8: ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)),
}


@dataclass(frozen=True)
class Dynamics:
    """Parameters of the dynamic-obstacle process (defaults: our reading of the paper, see
    docs/design.md).

    Attributes
    ----------
    p_dyn : float
        Probability that a free cell next to the agent becomes blocked at a time step.
    neighbourhood : {8, 4}
        Which cells around the agent's cell can be hit (default 8).
    persistent : bool
        True (default): a dynamic obstacle stays for the rest of the trial; False: it lasts
        one time step and is gone at the next event phase.
    goal_exempt : bool
        True (default): the goal cell is never blocked.
    timing : {"before", "after"}
        "before" (default): events happen before the agent's move in a time step; "after":
        after it, around the cell the agent has just entered.
    """

    p_dyn: float = 0.06
    neighbourhood: int = 8
    persistent: bool = True
    goal_exempt: bool = True
    timing: str = "before"

    def __post_init__(self) -> None:
        if not 0.0 <= self.p_dyn <= 1.0:
            raise ValueError(f"p_dyn must be in [0, 1], got {self.p_dyn}")
        if self.neighbourhood not in NEIGHBOURHOODS:
            raise ValueError(f"neighbourhood must be 4 or 8, got {self.neighbourhood}")
        if self.timing not in ("before", "after"):
            raise ValueError(f"timing must be 'before' or 'after', got {self.timing!r}")


def spawn_events(
    dynamics: Dynamics, seed: int, t: int, blocked: np.ndarray, cell: Cell, goal: Cell
) -> list[Cell]:
    """Cells that become blocked at time ``t`` around ``cell``: free and u(seed, t, c) < p_dyn.

    ``blocked`` is not modified; the caller applies the returned cells.
    """
    if dynamics.p_dyn <= 0.0:
        return []
    h, w = blocked.shape
    key = step_key(seed, t)
    r0, c0 = cell
    hits = []
    for dr, dc in NEIGHBOURHOODS[dynamics.neighbourhood]:
        r, c = r0 + dr, c0 + dc
        if not (0 <= r < h and 0 <= c < w) or blocked[r, c]:
            continue
        if dynamics.goal_exempt and (r, c) == goal:
            continue
        if cell_u(key, r, c) < dynamics.p_dyn:
            hits.append((r, c))
    return hits
