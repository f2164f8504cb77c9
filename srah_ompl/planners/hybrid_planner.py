"""The grid family's car-like planner: risk-aware Hybrid A* (:mod:`grid.hybrid_astar`) behind
the planner interface.

Examples
--------
>>> import numpy as np
>>> from srah_ompl.base.planner import GoalRegion, MapView
>>> p = HybridAStarPlanner("hybrid-astar", turning_radius=2.0)
>>> path = p.plan(MapView(np.zeros((10, 10), bool)), (1.5, 1.5, 0.0),
...               GoalRegion((8.5, 8.5), (8, 8), 0.5, yaw=np.pi / 2))
>>> path.points[0].tolist(), round(float(path.yaws[-1]), 6)
([1.5, 1.5], 1.570796)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid.hybrid_astar import hybrid_astar
from srah_ompl.base.geometry import Cell
from srah_ompl.base.planner import (
    GoalRegion,
    MapView,
    PlannedPath,
    Planner,
    as_goal,
    start_pose,
)
from srah_ompl.base.risk import risk_model_of
from srah_ompl.base.risk_settings import RiskSettings, motion_setting, turning_radius_setting
from srah_ompl.base.settings import IntRange, setting
from srah_ompl.planners.family import Family, PlannerSpec

__all__ = ["HybridAStarPlanner", "HybridSettings", "HYBRID"]


@dataclass(frozen=True)
class HybridSettings(RiskSettings):
    """The settings of Hybrid A* (lengths in map units)."""

    motion: str = motion_setting("dubins")
    turning_radius: float | None = turning_radius_setting()
    headings: int = setting(72, IntRange(4, 720, "heading bins"),
                            "heading bins (Nav2's angle_quantization_bins)")

    def check_together(self, name: str, fixed: Mapping[str, Any]) -> None:
        super().check_together(name, fixed)
        if self.motion == "holonomic":
            raise ValueError(f"{name!r} is a car: motion must be 'dubins' or 'reeds-shepp'")
        if self.turning_radius is None:
            raise ValueError(f"{name!r} needs a turning_radius (> 0)")


class HybridAStarPlanner(Planner):
    """Hybrid A* on the map's cells for a car (Nav2 Smac Hybrid-A*'s settings, in cells).

    Parameters
    ----------
    name : str
        ``hybrid-astar``.
    **params
        ``motion`` ("dubins": forwards only, "reeds-shepp": also backwards),
        ``turning_radius`` (cells; Nav2's ``minimum_turning_radius``), ``headings`` (heading
        bins, Nav2's ``angle_quantization_bins``, default 72), ``robot_radius`` (cells),
        ``risk`` and the risk model's parameters (the cost density is 1 + risk), ``label``.

    The risk is computed for the whole map at every plan (inside the planning time). A
    plan starts at the start pose (a replan: the heading of the last path at the nearest
    point, or towards the goal) and ends in the goal region: its disc or cell, and within
    its yaw tolerance when it has a yaw.
    """

    steers_heading = True

    def __init__(self, name: str, **params: Any) -> None:
        p = HYBRID.resolve({"name": name, **params})
        self.name, self.label = name, p["label"]
        self.motion: str = p["motion"]
        self.turning_radius: float = p["turning_radius"]
        self.headings: int = p["headings"]
        self.robot_radius: float = p["robot_radius"]
        self.risk = p["risk"]
        self._model = risk_model_of(p)
        self._last: np.ndarray | None = None

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._last = None

    def plan(self, view: MapView, start, goal: GoalRegion | Cell) -> PlannedPath | None:
        region = as_goal(goal)
        if view.blocked[region.cell]:
            return None
        phi = None if self._model is None else self._model.full(view.blocked, region.cell)
        goal_pose = region.point if region.yaw is None else (*region.point, region.yaw)
        out = hybrid_astar(view.blocked, start_pose(start, region, self._last), goal_pose,
                           self.turning_radius, phi=phi, robot_radius=self.robot_radius,
                           headings=self.headings, reverse=self.motion == "reeds-shepp",
                           goal_radius=region.reach(), goal_yaw_tolerance=region.yaw_tolerance)
        if not out.found:
            return None
        self._last = out.poses
        return PlannedPath(points=out.poses[:, :2].copy(), cost=out.cost, expanded=out.expanded,
                           yaws=out.poses[:, 2].copy())


#: The car-like grid planner.
HYBRID = Family("hybrid", HybridSettings, (
    PlannerSpec("hybrid-astar", "hybrid",
                "risk-aware Hybrid A*: a car on arcs and straights at turning_radius, binned "
                "headings, Dubins (or Reeds-Shepp) shots, cost 1 + phi, replans", "risk",
                defaults={"risk": "phi"}),
), HybridAStarPlanner, "a Hybrid A* planner")
