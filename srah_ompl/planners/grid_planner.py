"""The grid planners of the paper behind the trial engine's planner interface."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import grid
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES
from srah_ompl.base.planner import MapView, Path, Planner
from srah_ompl.base.risk import RISK_MODEL_NAMES, make_risk_model

__all__ = ["GridPlanner", "GRID_PLANNERS", "GridPlannerSpec", "RISK_MODELS", "warm_up"]

#: Risk models of a move's cost: length x (1 + risk(target)). "phi" is the paper's
#: blocked-neighbour count, "inflation" the cost of ROS 2 Nav2's inflation layer scaled to
#: phi's range (:mod:`grid.inflation_cost`).
RISK_MODELS = ("none",) + RISK_MODEL_NAMES

Cell = tuple[int, int]


@dataclass(frozen=True)
class GridPlannerSpec:
    """A registered grid planner: its algorithm and default parameters."""

    algorithm: str  # one of "bfs", "astar", "dijkstra", "greedy", "greedy-walk"
    weight: float = 1.0
    risk: str = "none"  # the risk model of the move cost: "none" (cost = length) or "phi"
    replans: bool = True
    doc: str = ""


GRID_PLANNERS: dict[str, GridPlannerSpec] = {
    "bfs": GridPlannerSpec("bfs", doc="breadth-first shortest path, replans"),
    "astar": GridPlannerSpec("astar", doc="A*, unit cost, w = 1, replans"),
    "astar-risk": GridPlannerSpec(
        "astar", risk="phi", doc="A*, cost 1 + phi, w = 1 (the optimal risk-cost path), replans"
    ),
    "srah": GridPlannerSpec(
        "astar", weight=1.2, risk="phi", doc="SRAH: weighted A*, cost 1 + phi, w = 1.2, replans"
    ),
    "dijkstra": GridPlannerSpec("dijkstra", doc="Dijkstra, unit cost, replans"),
    "greedy": GridPlannerSpec(
        "greedy", replans=False, doc="greedy best-first search planned once, no replan"
    ),
    "greedy-walk": GridPlannerSpec(
        "greedy-walk", replans=False,
        doc="walk to the free unvisited 4-neighbour nearest the goal, no replan",
    ),
}


@dataclass
class GridPlanner(Planner):
    """A grid planner with per-entry parameters; keeps its risk up to date incrementally.

    The risk (phi, or the inflation cost) is computed in full at the first plan of a trial
    and updated from the map's change log at each replan; both happen inside :meth:`plan`,
    so they count as planning time.
    """

    name: str
    label: str = ""
    weight: float | None = None
    connectivity: int = 4
    replans: bool | None = None  # type: ignore[assignment]
    risk: str | None = None
    phi_thresholds: tuple[int, ...] = PAPER_THRESHOLDS
    phi_values: tuple[float, ...] = PAPER_VALUES
    outside_blocked: bool = False
    inscribed_radius: float = 1.0
    inflation_radius: float = 3.0
    cost_scaling_factor: float = 1.0
    _phi: np.ndarray | None = field(default=None, init=False, repr=False)
    _cursor: int = field(default=0, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.name not in GRID_PLANNERS:
            raise ValueError(f"unknown grid planner {self.name!r}")
        spec = GRID_PLANNERS[self.name]
        self.label = self.label or self.name
        self.weight = spec.weight if self.weight is None else float(self.weight)
        self.replans = spec.replans if self.replans is None else bool(self.replans)
        self.risk = spec.risk if self.risk is None else self.risk
        if self.risk not in RISK_MODELS:
            raise ValueError(f"risk must be one of {', '.join(RISK_MODELS)}, got {self.risk!r}")
        if self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity}")
        self._field = make_risk_model(
            self.risk, phi_thresholds=self.phi_thresholds, phi_values=self.phi_values,
            outside_blocked=self.outside_blocked, inscribed_radius=self.inscribed_radius,
            inflation_radius=self.inflation_radius, cost_scaling_factor=self.cost_scaling_factor)
        self._algorithm = spec.algorithm

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._phi = None
        self._cursor = 0

    def _current_phi(self, view: MapView) -> np.ndarray:
        if self._phi is None:
            self._phi = self._field.full(view.blocked)
        else:
            self._field.update(self._phi, view.blocked, view.changes_since(self._cursor))
        self._cursor = len(view.changes)
        return self._phi

    def plan(self, view: MapView, start: tuple[float, float], goal: Cell) -> Path | None:
        cell = (int(math.floor(start[1])), int(math.floor(start[0])))
        blocked = view.blocked
        if blocked[goal]:  # a dynamic obstacle on a non-exempt goal: no path, not an error
            return None
        if self._algorithm == "bfs":
            result = grid.bfs(blocked, cell, goal, connectivity=self.connectivity)
        elif self._algorithm == "astar":
            phi = self._current_phi(view) if self.risk != "none" else None
            result = grid.astar(
                blocked, cell, goal, weight=self.weight, phi=phi, connectivity=self.connectivity
            )
        elif self._algorithm == "dijkstra":
            phi = self._current_phi(view) if self.risk != "none" else None
            result = grid.dijkstra(blocked, cell, goal, phi=phi, connectivity=self.connectivity)
        elif self._algorithm == "greedy":
            result = grid.greedy_best_first(blocked, cell, goal, connectivity=self.connectivity)
        else:
            result = grid.greedy_walk(blocked, cell, goal)
        if result.cells is None:
            return None
        return Path(cells=result.cells, cost=result.cost, expanded=result.expanded)


def warm_up() -> None:
    """Load (or compile) every search kernel once, so that no plan's time includes it."""
    blocked = np.zeros((2, 2), dtype=bool)
    view = MapView(blocked=blocked)
    for name in GRID_PLANNERS:
        for connectivity in (4, 8) if name != "greedy-walk" else (4,):
            GridPlanner(name, connectivity=connectivity).plan(view, (0.5, 0.5), (1, 1))
