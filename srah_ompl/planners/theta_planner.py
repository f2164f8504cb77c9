"""Risk-aware any-angle planners (``theta-risk``, ``theta-srah``) behind the planner interface.

:func:`grid.theta.theta_star_flat` searches the cell centres with Theta*'s parent shortcuts,
each segment costed by the exact integral of the risk field's density 1 + lambda * phi (the
OMPL risk objective's walk) and validated as the OMPL planners validate motions (the raster
rules for a point, the exact disc for ``robot_radius`` > 0). The plan is a polyline from the
agent's own position, so the trial engine moves along it 1.0 unit of arc length per step, like
an OMPL agent, and replans from where it stands when the next stretch is blocked.

The risk field (:class:`srah_ompl.base.risk.RiskField`) and, with a radius, the disc
footprint (:class:`srah_ompl.base.footprint.DiscFootprint`) are built at the first plan of a
trial and updated from the map's change log at every replan, inside :meth:`ThetaPlanner.plan`,
so they count as planning time. Each plan searches from scratch.

Examples
--------
>>> import numpy as np
>>> from srah_ompl.base.planner import MapView
>>> p = ThetaPlanner("theta-risk")
>>> path = p.plan(MapView(np.zeros((3, 3), bool)), (0.5, 0.5), (2, 2))
>>> path.points.tolist(), round(path.cost, 6)
([[0.5, 0.5], [2.5, 2.5]], 2.828427)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid.theta import theta_star_flat
from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.base.geometry import Cell
from srah_ompl.base.raster import motion_cost_compiled, segment_valid
from srah_ompl.base.planner import GoalRegion, MapView, PlannedPath, Planner, as_goal
from srah_ompl.base.risk import RiskField, risk_model_of
from srah_ompl.base.risk_settings import RiskSettings
from srah_ompl.base.settings import Finite, setting
from srah_ompl.planners.family import Family, PlannerSpec

__all__ = ["ThetaPlanner", "ThetaSettings", "ANYANGLE"]


@dataclass(frozen=True)
class ThetaSettings(RiskSettings):
    """The settings of the any-angle planners (lengths in map units)."""

    weight: float = setting(1.0, Finite(), "the heuristic's weight w (f = g + w h)")
    risk_weight: float = setting(1.0, Finite(), "lambda in the cost density 1 + lambda phi")

_EMPTY_PREFIX = np.zeros(1, dtype=np.int32)
_WARM = False


class ThetaPlanner(Planner):
    """A risk-aware any-angle planner (module docs).

    Parameters
    ----------
    name : str
        ``theta-risk`` (w = 1) or ``theta-srah`` (w = 1.2).
    **params
        Its keys (``weight``, ``robot_radius``, ``risk_weight``, ``risk`` and the risk
        model's parameters, ``label``), checked by :class:`ThetaSettings`.
        ``risk = "none"`` plans by length alone (density 1).
    """

    replans = True

    def __init__(self, name: str, **params: Any) -> None:
        p = ANYANGLE.resolve({"name": name, **params})
        self.name, self.label = name, p["label"]
        self.weight: float = p["weight"]
        self.robot_radius: float = p["robot_radius"]
        self.risk_weight: float = p["risk_weight"]
        self.risk: str = p["risk"]
        self._model = risk_model_of(p)
        self.reset(np.zeros((0, 0), bool), 0)
        _warm_up()

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._field: RiskField | None = None
        self._cost: np.ndarray | None = None
        self._footprint: DiscFootprint | None = None
        self._cursor = 0

    def _sync(self, view: MapView) -> None:
        """Build the risk field (and the disc) at the first plan, then apply the change log."""
        blocked = view.blocked
        if (self._cost is None or self._cost.size != blocked.size
                or self._cursor > len(view.changes)):
            if self._model is None:
                self._field = None
                self._cost = np.ones(blocked.size)
            else:
                self._field = RiskField(blocked, self.risk_weight, model=self._model)
                self._cost = self._field.cost
            self._footprint = (DiscFootprint(blocked, self.robot_radius)
                               if self.robot_radius > 0 else None)
        else:
            cells = list(view.changes_since(self._cursor))
            if cells:
                if self._field is not None:
                    self._field.apply_changes(blocked, cells)
                if self._footprint is not None:
                    self._footprint.apply_changes(blocked, cells)
        self._cursor = len(view.changes)

    def plan(self, view: MapView, start: tuple[float, float],
             goal: GoalRegion | Cell) -> PlannedPath | None:
        self.exhausted = False
        self._sync(view)
        region = as_goal(goal)
        if self._field is not None:
            self._field.set_goal(region.cell)
        h, w = view.blocked.shape
        centre = (region.cell[1] + 0.5, region.cell[0] + 0.5)
        start = (float(start[0]), float(start[1]))
        if self._footprint is not None:
            fp = self._footprint
            flat, prefix = fp.flat, fp.prefix
            if not (fp.point_valid(*start) and fp.point_valid(*centre)):
                return None
        else:
            flat = np.ascontiguousarray(view.blocked).view(np.uint8).ravel()
            prefix = _EMPTY_PREFIX
            if view.blocked[region.cell] or not _in_free_cell(view.blocked, start):
                return None
        result = theta_star_flat(flat, prefix, self.robot_radius, self._cost, w, h, start,
                                 region.cell, self.weight)
        if result.points is None:
            return None
        points = np.array(result.points)
        cost = result.cost
        goal_xy = (float(region.point[0]), float(region.point[1]))
        if goal_xy != centre and self._segment_valid(view.blocked, centre, goal_xy):
            # A goal point off its cell's centre: the last leg, from the centre.
            points = np.vstack([points, [goal_xy]])
            cost += self._segment_cost((h, w), centre, goal_xy)
        if len(points) == 1:  # already at the goal centre
            points = np.vstack([points, points])
        return PlannedPath(points=points, cost=cost, expanded=result.expanded)

    def _segment_valid(self, blocked: np.ndarray, p, q) -> bool:
        if self._footprint is not None:
            return self._footprint.segment_valid(p, q)
        return segment_valid(blocked, p, q)

    def _segment_cost(self, shape: tuple[int, int], p, q) -> float:
        return float(motion_cost_compiled(p[0], p[1], q[0], q[1], self._cost, shape[1],
                                          shape[0]))


def _in_free_cell(blocked: np.ndarray, p: tuple[float, float]) -> bool:
    h, w = blocked.shape
    x, y = p
    if not (0.0 <= x <= w and 0.0 <= y <= h and math.isfinite(x) and math.isfinite(y)):
        return False
    return not blocked[min(int(y), h - 1), min(int(x), w - 1)]


def _warm_up() -> None:
    """Load (or compile) the search kernel once per process, so no plan's time includes it."""
    global _WARM
    if not _WARM:
        _WARM = True
        flat = np.zeros(4, dtype=np.uint8)
        for radius in (0.0, 0.25):
            prefix = np.zeros(2 * 3, dtype=np.int32)
            theta_star_flat(flat, prefix, radius, np.ones(4), 2, 2, (0.5, 0.5), (1, 1))
            theta_star_flat(flat, prefix, radius, np.ones(4), 2, 2, (0.75, 0.5), (1, 1))


#: The any-angle planners.
ANYANGLE = Family("anyangle", ThetaSettings, (
    PlannerSpec("theta-risk", "anyangle", "Theta*, exact cost 1 + phi along each segment, "
                "w = 1, replans (a polyline path)", "risk", defaults={"weight": 1.0}),
    PlannerSpec("theta-srah", "anyangle", "Theta*, exact cost 1 + phi along each segment, "
                "w = 1.2 (SRAH's weight), replans (a polyline path)", "risk",
                defaults={"weight": 1.2}),
), ThetaPlanner, "an any-angle planner")
