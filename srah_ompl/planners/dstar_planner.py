"""D* Lite behind the trial engine's planner interface: one incremental search per trial.

``dstar-lite`` plans on unit costs (length only); ``dstar-lite-srah`` on SRAH's costs
``length x (1 + phi)`` (weight 1, so its plans are optimal under that cost, like
``astar-risk``, where SRAH's weighted A* is within 1.2 of it). The planner builds one
:class:`grid.dstar_lite.DStarLite` at the first plan of a trial and, at every replan, feeds
it the cells changed since (the map view's change log) and the risk updated incrementally,
so a replan repairs the previous search instead of starting again. All of it happens inside
:meth:`DStarLitePlanner.plan` and so counts as planning time.

Examples
--------
>>> import numpy as np
>>> from srah_ompl.base.planner import MapView
>>> p = DStarLitePlanner("dstar-lite")
>>> view = MapView(np.zeros((4, 4), bool))
>>> p.reset(view.blocked.copy(), seed=0)
>>> p.plan(view, (0.5, 0.5), (3, 3)).cost
6.0
>>> view.blocked[1, 0] = view.blocked[0, 1] = True; view.changes += [(1, 0), (0, 1)]
>>> p.plan(view, (0.5, 0.5), (3, 3)) is None  # walled in
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from grid.dstar_lite import DStarLite
from srah_ompl.base.footprint import GridFootprint
from srah_ompl.base.geometry import Cell, cell_of
from srah_ompl.base.planner import GoalRegion, MapView, PlannedPath, Planner, as_goal
from srah_ompl.base.risk import risk_model_of
from srah_ompl.base.risk_settings import RiskSettings
from srah_ompl.base.settings import Choice, setting
from srah_ompl.planners.family import Family, PlannerSpec

__all__ = ["DStarLitePlanner", "DStarSettings", "DSTAR"]


@dataclass(frozen=True)
class DStarSettings(RiskSettings):
    """The settings of the D* Lite planners (lengths in map units)."""

    connectivity: int = setting(4, Choice(4, 8), "moves to the 4 or the 8 neighbours")

class DStarLitePlanner(Planner):
    """D* Lite kept across the replans of a trial.

    Parameters
    ----------
    name : {"dstar-lite", "dstar-lite-srah"}
    **params
        ``label``, ``connectivity``, ``robot_radius`` and the risk model (``risk``: none,
        phi or inflation, with its parameters), checked by
        :class:`DStarSettings`; by default no risk for ``dstar-lite`` and
        phi for ``dstar-lite-srah``.

    With ``robot_radius`` r > 0 the search runs on the cells whose centre is a valid disc
    configuration (:class:`srah_ompl.base.footprint.GridFootprint`); at each replan the
    search is told both the map cells that changed (for the risk, computed on the map
    itself) and the planning cells that changed with them.
    """

    grid_moves = True
    replans = True

    def __init__(self, name: str, **params: Any) -> None:
        p = DSTAR.resolve({"name": name, **params})
        self.name, self.label = name, p["label"]
        self.connectivity: int = p["connectivity"]
        self.risk: str = p["risk"]
        self._field = risk_model_of(p)
        self.robot_radius: float = p["robot_radius"]
        self.risk_cell: float | None = p["risk_cell"]  # cells; None: from the robot
        self.reset(np.zeros((0, 0), bool), 0)

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._search = None
        self._risk = None
        self._cursor = 0
        self._goal = None
        self._footprint = None

    def plan(self, view: MapView, start: tuple[float, float],
             goal: GoalRegion | Cell) -> PlannedPath | None:
        cell = cell_of(start[0], start[1], view.blocked.shape[1], view.blocked.shape[0])
        goal = as_goal(goal).cell
        world = view.blocked
        disc = self.robot_radius > 0
        if self._search is None or goal != self._goal:
            self._footprint = GridFootprint(world, self.robot_radius) if disc else None
            blocked = self._footprint.blocked if disc else world
            if blocked[goal]:
                self._search = None
                return None
            self._risk = None if self._field is None else self._field.full(world, goal)
            self._search = DStarLite(blocked, goal, self._risk, self.connectivity)
            self._goal = goal
        else:
            blocked = self._footprint.blocked if disc else world
            changed = list(view.changes_since(self._cursor))
            if changed:
                if self._field is not None:
                    self._field.update(self._risk, world, changed, goal)
                if disc:
                    moved = self._footprint.apply_changes(world, changed)
                    changed = sorted(set(map(tuple, changed)) | set(moved))
                self._search.update(changed, blocked, self._risk,
                                    phi_radius=1 if self._field is None else self._field.radius)
        self._cursor = len(view.changes)
        if blocked[goal]:
            return None
        if disc and blocked[cell]:  # the disc is in collision: no path
            return None
        result = self._search.plan(cell)
        if result.cells is None:
            return None
        return PlannedPath(cells=result.cells, cost=result.cost, expanded=result.expanded)


#: The D* Lite planners.
DSTAR = Family("dstar", DStarSettings, (
    PlannerSpec("dstar-lite", "dstar", "D* Lite, unit cost, incremental replans", "length",
                True, defaults={"risk": "none"}),
    PlannerSpec("dstar-lite-srah", "dstar", "D* Lite, cost 1 + phi (w = 1), incremental replans",
                "risk", True, defaults={"risk": "phi"}),
), DStarLitePlanner, "a D* Lite planner")
