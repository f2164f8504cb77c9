"""The planner interface of the trial engine: a path from here to the goal on this map."""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from srah_ompl.base.geometry import Cell, cell_centre, cell_of
from srah_ompl.base.settings import Finite

#: The check of a goal's yaw tolerance (radians), wherever it is given.
YAW_TOLERANCE = Finite(0.0, math.pi, noun="an angle", text="in [0, pi] radians")

__all__ = ["MapView", "PlannedPath", "Planner", "GoalRegion", "as_goal", "start_pose"]


@dataclass(frozen=True)
class GoalRegion:
    """Where a plan may end, in raster units: the disc of ``radius`` around ``point``, or,
    with ``radius = None``, the whole cell ``cell`` that holds the point (the paper's goal).

    Grid planners plan to ``cell`` whatever the radius (a point snaps to its cell);
    continuous planners plan to ``point`` and stop on entering the disc.

    ``yaw`` (radians, raster axes) is the heading wanted at the goal, to within
    ``yaw_tolerance``; None accepts any heading. A planner that cannot steer its heading
    (a disc robot) turns on the spot at the end; a car-like one must arrive with it.

    Examples
    --------
    >>> g = GoalRegion.of_cell((2, 3))
    >>> g.point, g.contains((3.9, 2.1), (2, 3)), g.contains((3.5, 1.9), (1, 3))
    ((3.5, 2.5), True, False)
    >>> GoalRegion((1.0, 1.0), (1, 1), 0.5).contains((1.3, 1.3), (1, 1))
    True
    """

    point: tuple[float, float]
    cell: Cell
    radius: float | None = None
    yaw: float | None = None
    yaw_tolerance: float = 0.1

    @classmethod
    def of_cell(cls, cell: Cell) -> GoalRegion:
        return cls(cell_centre(cell), (int(cell[0]), int(cell[1])))

    @classmethod
    def around(cls, point: tuple[float, float], shape: tuple[int, int],
               radius: float | None = None) -> GoalRegion:
        """The region of a raster point on a map of ``shape`` (H, W)."""
        return cls((float(point[0]), float(point[1])),
                   cell_of(point[0], point[1], shape[1], shape[0]), radius)

    def reach(self) -> float:
        """How far from :attr:`point` a position is surely in the region: the radius, or
        for a cell the distance from the point to the cell's nearest edge (at least 1e-3).

        >>> GoalRegion.of_cell((2, 3)).reach(), GoalRegion((1.0, 1.0), (1, 1), 0.5).reach()
        (0.5, 0.5)
        """
        if self.radius is not None:
            return float(self.radius)
        (x, y), (r, c) = self.point, self.cell
        return max(min(x - c, c + 1 - x, y - r, r + 1 - y), 1e-3)

    def contains(self, pos: tuple[float, float], cell: Cell) -> bool:
        """Whether an agent at ``pos``, in ``cell``, has reached the goal."""
        if self.radius is None:
            return cell == self.cell
        return math.hypot(pos[0] - self.point[0], pos[1] - self.point[1]) <= self.radius


def start_pose(start, goal: GoalRegion, last: np.ndarray | None) -> tuple[float, float, float]:
    """The pose a car plans from: ``start`` itself when it has a yaw; else the heading of
    ``last`` ((k, 3) poses of its previous path) at the point nearest ``start``; else the
    heading towards the goal.

    >>> start_pose((0.0, 0.0), GoalRegion((0.0, 2.0), (2, 0)), None)[2] == math.pi / 2
    True
    """
    if len(start) == 3:
        return float(start[0]), float(start[1]), float(start[2])
    x, y = float(start[0]), float(start[1])
    if last is not None and len(last):
        d = np.hypot(last[:, 0] - x, last[:, 1] - y)
        return x, y, float(last[int(np.argmin(d)), 2])
    return x, y, math.atan2(goal.point[1] - y, goal.point[0] - x)


def as_goal(goal: GoalRegion | Cell) -> GoalRegion:
    """A goal given as a cell (row, col) is that cell's region."""
    return goal if isinstance(goal, GoalRegion) else GoalRegion.of_cell(goal)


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
    ``cost`` is the path's cost under the planner's own objective. A car-like planner also
    gives ``yaws`` ((k,) radians, raster axes): the heading at each point.
    """

    cells: np.ndarray | None = None
    points: np.ndarray | None = None
    cost: float = 0.0
    expanded: int = 0
    yaws: np.ndarray | None = None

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
    #: Set by :meth:`plan` when it returns None: True when a path exists (decided exactly)
    #: but the planner's budget ran out, False when there is no path.
    exhausted: bool = False
    #: True for a planner whose plans are chains of grid moves (cells, each adjacent to the
    #: last) that depend on nothing but its arguments: the trial engine may then run the
    #: steps between its plans in the compiled loop.
    grid_moves: bool = False

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        """Prepare for a new trial on the static map ``blocked`` with the trial's ``seed``."""

    @abc.abstractmethod
    def plan(self, view: MapView, start: tuple[float, float],
             goal: GoalRegion | Cell) -> PlannedPath | None:
        """Return a path from the raster point ``start`` (u, v) into ``goal``, or None.

        Grid planners start from the cell containing ``start`` and end in ``goal.cell``;
        continuous planners start from the point itself and end at ``goal.point``, or
        inside the disc of ``goal.radius`` around it. A goal given as a cell is that cell's
        region (:func:`as_goal`). After a None the planner's :attr:`exhausted` says whether
        that was its budget (a path exists) or the map (none does).
        """
