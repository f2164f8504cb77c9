"""The planner interface of the trial engine: a path from here to the goal on this map."""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from srah_ompl.base.geometry import Cell

__all__ = ["MapView", "PlannedPath", "Planner"]


@dataclass
class MapView:
    """What a planner sees of the world at one moment.

    ``blocked`` is owned by the trial engine and must not be written by a planner.
    ``changes`` is an append-only log of every cell whose state changed since the trial
    started (blocked or, with transient obstacles, freed again), in the order the changes
    happened; a planner keeps a cursor into it to update derived data such as phi
    incrementally.
    """

    blocked: np.ndarray
    changes: list[Cell] = field(default_factory=list)

    def changes_since(self, cursor: int) -> Sequence[Cell]:
        """Cells changed after the first ``cursor`` entries of the log."""
        return self.changes[cursor:]


@dataclass(frozen=True)
class PlannedPath:
    """A plan: grid cells (one move per timestep) or continuous waypoints (1.0 arc per step).

    Exactly one of ``cells`` ((k, 2) int rows of (row, col)) and ``points`` ((k, 2) float
    rows of (x, y)) is set; the first row is where the agent stands, the last the goal.
    ``cost`` is the path's cost under the planner's own objective.
    """

    cells: np.ndarray | None = None
    points: np.ndarray | None = None
    cost: float = 0.0
    expanded: int = 0

    def __post_init__(self) -> None:
        if (self.cells is None) == (self.points is None):
            raise ValueError("a PlannedPath has exactly one of cells and points")

    @property
    def is_continuous(self) -> bool:
        return self.points is not None


class Planner(abc.ABC):
    """A planner that the trial engine calls; it owns no time, events or metrics.

    Subclasses set ``label`` (the key in every output), ``name`` (the registered planner
    name) and ``replans`` (whether the engine replans when the next step is blocked, or
    fails the trial).
    """

    name: str = ""
    label: str = ""
    replans: bool = True

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        """Prepare for a new trial on the static map ``blocked`` with the trial's ``seed``."""

    @abc.abstractmethod
    def plan(self, view: MapView, start: tuple[float, float], goal: Cell) -> PlannedPath | None:
        """Return a path from the point ``start`` (x, y) to the cell ``goal``, or None.

        Grid planners start from the cell containing ``start``
        (row = floor(y), col = floor(x)); continuous planners from the point itself and end
        at the goal cell's centre.
        """
