"""Our validity rules and risk objective for your own OMPL code: one object from one map.

:class:`RiskSetup` is built once from a map (a :class:`~srah_ompl.worlds.world.GridMap`, in
its frame), a robot radius, a risk model and its weight. It holds the
``ob.SpaceInformation`` with the exact state validity checker and motion validator, the
risk objective J = integral of (1 + risk_weight * risk) ds, and makes ``og.SimpleSetup``
objects for a start and a goal region, so the map is handed over once and the checker and
the objective can never disagree about it (:meth:`RiskSetup.apply_changes` updates both).
:meth:`RiskSetup.seed` seeds OMPL as :func:`srah_ompl.api.plan` does: call it before you
make each planner, and with an iteration budget (:meth:`RiskSetup.iterations`) a run
repeats exactly.

OMPL's states are in raster units (cells: x along columns, y along rows, the map being
[0, W] x [0, H]); the object converts at its boundary: starts, goals and radii go in, and
paths come out (:meth:`RiskSetup.path_to_map`), in the map frame (metres for a ROS map).

Examples
--------
>>> import numpy as np
>>> from ompl import geometric as og
>>> from srah_ompl.worlds.world import GridMap
>>> rs = RiskSetup(GridMap(np.zeros((10, 10), bool)))
>>> rs.seed(1)
>>> ss = rs.simple_setup((0.5, 0.5), (9.5, 9.5), goal_radius=0.2)
>>> ss.setPlanner(og.RRTstar(rs.si))
>>> ss.solve(rs.iterations(500)) and ss.haveExactSolutionPath()
True
>>> path = rs.path_to_map(ss.getSolutionPath())
>>> path[0].tolist(), bool(np.hypot(*(path[-1] - 9.5)) <= 0.2)
([0.5, 0.5], True)
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from srah_ompl.base.budget import Budget
from srah_ompl.base.risk import RiskField, RiskModel
from srah_ompl.planners.ompl.objective import make_objective
from srah_ompl.planners.ompl.query import derive_seed, seed_ompl, state_xy, termination
from srah_ompl.planners.ompl.space import RasterSpace
from srah_ompl.worlds.world import GridMap

__all__ = ["RiskSetup"]


class RiskSetup:
    """SpaceInformation, validators and the risk objective of one map.

    Parameters
    ----------
    grid_map : GridMap
        The map and its frame.
    robot_radius : float
        The disc robot's radius in map units (0: a point).
    risk : RiskModel, optional
        The risk model, lengths in cells (default: phi at the robot's scale, risk cells of
        its diameter on its configuration map; the paper's phi for a point robot).
    risk_weight : float
        lambda in the cost density 1 + lambda * risk.

    Attributes
    ----------
    si : ob.SpaceInformation
        Set up, with our validity checker and motion validator.
    objective : ob.OptimizationObjective
        The risk objective over ``si``.
    space : RasterSpace
    field : RiskField
    """

    def __init__(self, grid_map: GridMap, *, robot_radius: float = 0.0,
                 risk: RiskModel | None = None, risk_weight: float = 1.0) -> None:
        if not isinstance(grid_map, GridMap):
            raise TypeError(f"grid_map must be a GridMap, got {type(grid_map).__name__}")
        self.map = grid_map
        self.frame = grid_map.frame
        radius = self.frame.length_to_raster(robot_radius)
        self.space = RasterSpace(grid_map.blocked, robot_radius=radius)
        if risk is None:  # phi at the robot's scale (the paper's for a point robot)
            risk = RiskModel("phi", robot_radius=radius)
        self.field = RiskField(grid_map.blocked, risk_weight, model=risk)
        self.si = self.space.si
        self.objective = make_objective("risk", self.si, self.field)

    def state(self, point: tuple[float, float]):
        """An OMPL state at a map-frame point."""
        return self.space.make_state(*self.frame.to_raster(*point))

    def problem(self, start: tuple[float, float], goal: tuple[float, float], *,
                goal_radius: float | None = None) -> ob.ProblemDefinition:
        """A ProblemDefinition from ``start`` into the disc of ``goal_radius`` (map units;
        None: OMPL's default tolerance) around ``goal``, under the risk objective."""
        pdef = ob.ProblemDefinition(self.si)
        self._set_problem(pdef.setStartAndGoalStates, start, goal, goal_radius)
        pdef.setOptimizationObjective(self.objective)
        return pdef

    def simple_setup(self, start: tuple[float, float], goal: tuple[float, float], *,
                     goal_radius: float | None = None) -> og.SimpleSetup:
        """An ``og.SimpleSetup`` on :attr:`si` with the start, goal region and objective."""
        ss = og.SimpleSetup(self.si)
        self._set_problem(ss.setStartAndGoalStates, start, goal, goal_radius)
        ss.setOptimizationObjective(self.objective)
        return ss

    def _set_problem(self, setter, start, goal, goal_radius) -> None:
        for name, p in (("start", start), ("goal", goal)):
            if not self.space.point_valid(*self.frame.to_raster(*p)):
                raise ValueError(f"{name} {tuple(p)} is not a valid configuration of the map")
        s, g = self.state(start), self.state(goal)
        if goal_radius is None:
            setter(s, g)
        else:
            if not goal_radius > 0:
                raise ValueError(f"goal_radius must be > 0, got {goal_radius!r}")
            setter(s, g, self.frame.length_to_raster(goal_radius))

    @staticmethod
    def seed(seed: int, plan_index: int = 0) -> None:
        """Seed OMPL's random numbers for the planners made next, as ``plan(seed=seed)``
        seeds its ``plan_index``-th plan (:func:`~srah_ompl.planners.ompl.query.derive_seed`,
        so any integer will do, 0 included); again in the same process without OMPL's
        "Random number generation already started" message, which does not apply to a
        planner made after the call."""
        seed_ompl(derive_seed(seed, plan_index))

    @staticmethod
    def iterations(n: int) -> ob.PlannerTerminationCondition:
        """A termination condition that stops after ``n`` planner iterations (repeatable
        after :meth:`seed`), unlike a time limit."""
        return termination(Budget("iterations", n), hang_guard_s=600.0).ptc()

    def path_to_map(self, path: og.PathGeometric) -> np.ndarray:
        """A solution path's states as an (n, 2) array of map-frame points."""
        return self.frame.points_to_map(np.array([state_xy(s) for s in path.getStates()]))

    def cost(self, points: np.ndarray) -> float:
        """J of a map-frame polyline, in map units."""
        raster = self.frame.points_to_raster(points)
        return self.field.path_cost(raster) * self.frame.resolution

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> None:
        """New obstacles (or freed cells, (row, col)): the validators and the objective
        both see them."""
        cells = list(cells)
        self.space.apply_changes(blocked, cells)
        self.field.apply_changes(blocked, cells)
