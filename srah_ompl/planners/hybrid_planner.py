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
from srah_ompl.base.registry import PLANNERS, resolve
from srah_ompl.base.risk import risk_model_of

__all__ = ["HybridAStarPlanner"]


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
        p = resolve({"name": name, **params})
        if PLANNERS[name].family != "hybrid":
            raise ValueError(f"{name!r} is not a Hybrid A* planner")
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
