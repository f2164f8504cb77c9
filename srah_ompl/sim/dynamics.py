"""The dynamic-obstacle process: cells around the agent become blocked with probability p_dyn,
or, at the robot's scale, discs appear near it (:func:`spawn_discs`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from srah_ompl.base.settings import Check, Choice, Finite, Positive
from srah_ompl.sim.events import cell_u, step_key

__all__ = ["Dynamics", "spawn_events", "spawn_discs", "NEIGHBOURHOODS", "PHYSICAL", "CHECKS"]

#: The physical fields of :class:`Dynamics` (lengths; None: the paper's protocol).
PHYSICAL = ("speed", "obstacle_radius", "spawn_distance")

Cell = tuple[int, int]

NEIGHBOURHOODS: dict[int, tuple[Cell, ...]] = {
    4: ((1, 0), (0, 1), (-1, 0), (0, -1)),
    8: ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)),
}

#: The checks of the fields of :class:`Dynamics` that it checks (scenario files use them too).
CHECKS: dict[str, Check] = {
    "p_dyn": Finite(0.0, 1.0, noun=""),
    "neighbourhood": Choice(*NEIGHBOURHOODS, either=True),
    "timing": Choice("before", "after", either=True),
    **{name: Positive() for name in PHYSICAL},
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
    speed : float, optional
        How far the agent moves per time step, in cells here (map units in a scenario):
        ``round(speed)`` grid moves, or that arc length along continuous waypoints. None
        (default): the paper's one grid move, 1.0 of arc.
    obstacle_radius, spawn_distance : float, optional
        Physical events (:func:`spawn_discs`), in cells here (map units in a scenario): a
        dynamic obstacle is a disc of ``obstacle_radius`` that appears within
        ``spawn_distance`` of the agent. None (default): the paper's one-cell events in the
        neighbourhood of the agent's cell. Give both or neither.
    """

    p_dyn: float = 0.06
    neighbourhood: int = 8
    persistent: bool = True
    goal_exempt: bool = True
    timing: str = "before"
    speed: float | None = None
    obstacle_radius: float | None = None
    spawn_distance: float | None = None

    def __post_init__(self) -> None:
        for name, check in CHECKS.items():  # the values are kept as given
            v = getattr(self, name)
            if v is not None:
                check(name, v)
        if (self.obstacle_radius is None) != (self.spawn_distance is None):
            raise ValueError("obstacle_radius and spawn_distance go together: give both "
                             "(physical events) or neither (the paper's one-cell events)")

    @property
    def physical(self) -> bool:
        """Whether events are discs near the agent (:func:`spawn_discs`)."""
        return self.obstacle_radius is not None

    def spec(self) -> dict:
        """The fields as stored with results: the physical ones only when set, so that the
        stored settings of the paper's protocol stay as they were."""
        return {k: v for k, v in self.__dict__.items() if k not in PHYSICAL or v is not None}

    def in_cells(self, resolution: float) -> "Dynamics":
        """These dynamics with the physical lengths (map units) in cells."""
        if resolution == 1.0:
            return self
        return replace(self, **{k: round(getattr(self, k) / resolution, 9) for k in PHYSICAL
                                if getattr(self, k) is not None})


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


def spawn_discs(
    dynamics: Dynamics, seed: int, t: int, blocked: np.ndarray, pos: tuple[float, float],
    goal: tuple[float, float], keep_out: float = 0.0,
) -> list[Cell]:
    """Cells that a physical event blocks at time ``t`` (lengths in cells).

    The candidate obstacles sit on a fixed lattice of the map, one per ``a`` cells in each
    direction (``a = max(1, round(2 obstacle_radius))``, the obstacle's diameter), at the
    centre of cell (a i, a j). A candidate within ``spawn_distance`` of the agent's position
    ``pos`` appears when u(seed, t, i, j) < p_dyn, the event field of the paper's protocol
    indexed by lattice site, so that every planner whose agent stands at the same place at
    the same time meets the same obstacles. It never appears on the robot: its centre is
    more than ``obstacle_radius + keep_out`` (the robot's radius) from ``pos``, and with
    ``goal_exempt`` from the goal point. It blocks the free cells whose centre lies within
    ``obstacle_radius`` of its centre (at least its own cell).
    """
    if dynamics.p_dyn <= 0.0:
        return []
    h, w = blocked.shape
    rad, reach = dynamics.obstacle_radius, dynamics.spawn_distance
    a = max(1, int(round(2.0 * rad)))
    clear = rad + keep_out
    key = step_key(seed, t)
    x, y = pos
    hits: list[Cell] = []
    for i in range(max(0, math.ceil((y - 0.5 - reach) / a)), math.floor((y - 0.5 + reach) / a) + 1):
        for j in range(max(0, math.ceil((x - 0.5 - reach) / a)),
                       math.floor((x - 0.5 + reach) / a) + 1):
            r, c = a * i, a * j
            if r >= h or c >= w:
                continue
            cx, cy = c + 0.5, r + 0.5
            d = math.hypot(cx - x, cy - y)
            if d > reach or d <= clear:
                continue
            if dynamics.goal_exempt and math.hypot(cx - goal[0], cy - goal[1]) <= clear:
                continue
            if cell_u(key, i, j) >= dynamics.p_dyn:
                continue
            k = int(math.floor(rad))
            for rr in range(max(r - k, 0), min(r + k + 1, h)):
                for cc in range(max(c - k, 0), min(c + k + 1, w)):
                    if not blocked[rr, cc] and (rr - r) ** 2 + (cc - c) ** 2 <= rad * rad \
                            and (rr, cc) not in hits:
                        hits.append((rr, cc))
    return hits
