"""The paper's grid planners (BFS, A*, SRAH, Dijkstra, both Greedy readings) behind the
planner interface, with their family's settings (:class:`GridSettings`) and names (:data:`GRID`).

Examples
--------
>>> import numpy as np
>>> from srah_ompl.base.planner import MapView
>>> p = GridPlanner("srah")
>>> p.weight, p.risk, p.plan(MapView(np.zeros((3, 3), bool)), (0.5, 0.5), (2, 2)).cost
(1.2, 'phi', 4.0)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

import grid
from srah_ompl.base.footprint import GridFootprint
from srah_ompl.base.geometry import Cell, cell_of
from srah_ompl.base.planner import GoalRegion, MapView, PlannedPath, Planner, as_goal
from srah_ompl.base.risk import risk_model_of
from srah_ompl.base.risk_settings import RiskSettings, risk_setting
from srah_ompl.base.settings import Boolean, Choice, Finite, setting
from srah_ompl.planners.family import Family, PlannerSpec

__all__ = ["GridPlanner", "GridSettings", "GRID", "warm_up"]


@dataclass(frozen=True)
class GridSettings(RiskSettings):
    """The settings of the grid planners (lengths in map units)."""

    risk: str = risk_setting("none")
    weight: float = setting(1.0, Finite(), "the heuristic's weight w (f = g + w h)")
    connectivity: int = setting(4, Choice(4, 8), "moves to the 4 or the 8 neighbours")
    replans: bool = setting(True, Boolean(), "replan when the path ahead is blocked")


class GridPlanner(Planner):
    """A grid planner; keeps its risk up to date incrementally.

    Parameters
    ----------
    name : str
        A grid planner of the registry (``bfs``, ``astar``, ``astar-risk``, ``srah``,
        ``shut-in``, ``dijkstra``, ``greedy``, ``greedy-walk``).
    **params
        Its keys (``weight``, ``connectivity``, ``replans``, ``robot_radius``, ``risk`` and
        the risk model's parameters, ``label``), checked by :class:`GridSettings`.

    The risk (phi, or the inflation cost) is computed in full at the first plan of a trial
    and updated from the map's change log at each replan; both happen inside :meth:`plan`,
    so they count as planning time. With ``robot_radius`` r > 0 the search runs on the cells
    whose centre is a valid disc configuration (at distance >= r from every blocked square
    and from the map border; :class:`srah_ompl.base.footprint.GridFootprint`), kept up to
    date from the same change log, and phi is taken at the robot's scale (risk cells of
    ``risk_cell``, default its diameter, on that configuration map;
    :class:`srah_ompl.base.risk.RiskModel`). Lengths here are in cells.
    """

    grid_moves = True

    def __init__(self, name: str, **params: Any) -> None:
        p = GRID.resolve({"name": name, **params})
        self.name, self.label = name, p["label"]
        self.algorithm: str = p["algorithm"]
        self.weight: float = p["weight"]
        self.connectivity: int = p["connectivity"]
        #: The connectivities its search offers (greedy-walk's moves are 4-neighbour only).
        self.connectivities: tuple[int, ...] = p.get("connectivities", (4, 8))
        self.replans = p["replans"]
        self.risk: str = p["risk"]
        self.robot_radius: float = p["robot_radius"]
        self.risk_cell: float | None = p["risk_cell"]  # cells; None: from the robot
        self._model = risk_model_of(p)
        self.reset(np.zeros((0, 0), bool), 0)

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._phi: np.ndarray | None = None
        self._goal: Cell | None = None
        self._cursor = 0
        self._footprint: GridFootprint | None = None
        self._fp_cursor = 0

    def _current_phi(self, view: MapView, goal: Cell) -> np.ndarray | None:
        if self._model is None:
            return None
        if self._phi is None or (self._model.needs_goal and goal != self._goal):
            self._phi = self._model.full(view.blocked, goal)
            self._goal = goal
        else:
            self._model.update(self._phi, view.blocked, view.changes_since(self._cursor), goal)
        self._cursor = len(view.changes)
        return self._phi

    def _planning_map(self, view: MapView) -> np.ndarray:
        """The map the search runs on: the map itself, or the disc robot's cells."""
        if self.robot_radius <= 0:
            return view.blocked
        fp = self._footprint
        if fp is None or fp.map.shape != view.blocked.shape or self._fp_cursor > len(view.changes):
            self._footprint = fp = GridFootprint(view.blocked, self.robot_radius)
        else:
            fp.apply_changes(view.blocked, view.changes_since(self._fp_cursor))
        self._fp_cursor = len(view.changes)
        return fp.blocked

    def search(self, blocked: np.ndarray, phi: np.ndarray | None, start: Cell, goal: Cell) -> grid.Plan:
        """One search of this planner's algorithm from cell ``start`` to cell ``goal``."""
        kw = {"connectivity": self.connectivity}
        if self.algorithm == "bfs":
            return grid.bfs(blocked, start, goal, **kw)
        if self.algorithm == "astar":
            return grid.astar(blocked, start, goal, weight=self.weight, phi=phi, **kw)
        if self.algorithm == "dijkstra":
            return grid.dijkstra(blocked, start, goal, phi=phi, **kw)
        if self.algorithm == "greedy":
            return grid.greedy_best_first(blocked, start, goal, **kw)
        return grid.greedy_walk(blocked, start, goal)

    def plan(self, view: MapView, start: tuple[float, float],
             goal: GoalRegion | Cell) -> PlannedPath | None:
        goal = as_goal(goal).cell
        blocked = self._planning_map(view)
        if blocked[goal]:  # a dynamic obstacle on a non-exempt goal: no path, not an error
            return None
        cell = cell_of(start[0], start[1], blocked.shape[1], blocked.shape[0])
        phi = self._current_phi(view, goal)
        if self.robot_radius > 0 and blocked[cell]:  # the disc is in collision: no path
            return None
        result = self.search(blocked, phi, cell, goal)
        if result.cells is None:
            return None
        return PlannedPath(cells=result.cells, cost=result.cost, expanded=result.expanded)


def warm_up() -> None:
    """Load (or compile) every search kernel once, so that no plan's time includes it."""
    view = MapView(blocked=np.zeros((2, 2), dtype=bool))
    for s in GRID.planners:
        for connectivity in GridPlanner(s.name).connectivities:
            GridPlanner(s.name, connectivity=connectivity).plan(view, (0.5, 0.5), (1, 1))


def _grid(name, doc, objective, optimal=False, **fixed) -> PlannerSpec:
    defaults = {k: fixed.pop(k) for k in ("weight", "risk", "replans") if k in fixed}
    return PlannerSpec(name, "grid", doc, objective, optimal, fixed, defaults)


#: The grid planners: the paper's, with their fixed algorithm and their defaults.
GRID = Family("grid", GridSettings, (
    _grid("bfs", "breadth-first shortest path, replans", "length", True, algorithm="bfs"),
    _grid("astar", "A*, unit cost, w = 1, replans", "length", True, algorithm="astar"),
    _grid("astar-risk", "A*, cost 1 + phi, w = 1 (the optimal risk-cost path), replans",
          "risk", True, algorithm="astar", risk="phi"),
    _grid("srah", "SRAH: weighted A*, cost 1 + phi, w = 1.2, replans", "risk",
          algorithm="astar", weight=1.2, risk="phi"),
    _grid("shut-in", "weighted A*, w = 1.2, cost 1 + the shut-in hazard (ours), replans",
          "risk", algorithm="astar", weight=1.2, risk="shut-in"),
    _grid("dijkstra", "Dijkstra, unit cost, replans", "length", True, algorithm="dijkstra"),
    _grid("greedy", "greedy best-first search planned once, no replan", "length",
          algorithm="greedy", replans=False),
    _grid("greedy-walk", "walk to the free unvisited 4-neighbour nearest the goal, no replan",
          "length", algorithm="greedy-walk", replans=False, connectivities=(4,)),
), GridPlanner, "a grid planner")
