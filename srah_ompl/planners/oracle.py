"""The clairvoyant planner: an upper bound, not a robot. It knows the event field in advance
and searches for a trajectory that no dynamic obstacle can cut (:mod:`grid.clairvoyant`).

Every other planner sees only the map as it is now. This one is told the trial's dynamics
and time limit by the trial engine (:meth:`ClairvoyantPlanner.attach`) and, since the events
are a pure function of where the agent stands when (:mod:`srah_ompl.sim.events`), it can
simulate any trajectory. Its first plan is the whole trajectory: the agent then never meets
a blocked next step. Where the search proves that no trajectory reaches the goal within
``t_max`` the trial fails with ``no_path_start``; where its budget of expanded states runs
out first, with ``budget_exhausted_start``. So over a set of trials the clairvoyant success
rate bounds from below the best success any planner could reach, and success plus budget
failures bounds it from above.

It needs the protocol's default reading: persistent obstacles, drawn before the move.

Examples
--------
>>> from srah_ompl.sim.dynamics import Dynamics
>>> from srah_ompl.sim.engine import run_trial
>>> from srah_ompl.worlds.world import random_world
>>> p = ClairvoyantPlanner("clairvoyant")
>>> r = run_trial(random_world(15, 0.2, 9000000), Dynamics(p_dyn=0.06), p, 9000000)
>>> r.success, r.replans
(True, 0)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid.clairvoyant import clairvoyant_search
from srah_ompl.base.geometry import Cell, cell_of
from srah_ompl.base.planner import GoalRegion, MapView, PlannedPath, Planner, as_goal
from srah_ompl.base.budget import Budget
from srah_ompl.base.settings import BudgetCheck, Settings, setting
from srah_ompl.planners.family import Family, PlannerSpec
from srah_ompl.sim.dynamics import NEIGHBOURHOODS, Dynamics
from srah_ompl.sim.events import cell_u, step_key

__all__ = ["ClairvoyantPlanner", "OracleSettings", "ORACLE"]


@dataclass(frozen=True)
class OracleSettings(Settings):
    """The settings of the clairvoyant planner."""

    budget: Budget = setting(500_000, BudgetCheck(), "states expanded per trial (iterations)")

    def check_together(self, name: str, fixed: Mapping[str, Any]) -> None:
        if self.budget.kind != "iterations":
            raise ValueError("the clairvoyant planner's budget is a number of expanded "
                             f"states, got {self.budget}")


class ClairvoyantPlanner(Planner):
    """Plans the whole trial at once, knowing the event field (see the module docs).

    Parameters
    ----------
    name : "clairvoyant"
    **params
        ``label`` and ``budget`` (states expanded per trial), checked by :class:`OracleSettings`.
    """

    grid_moves = True
    replans = True
    needs_dynamics = True

    def __init__(self, name: str, **params: Any) -> None:
        p = ORACLE.resolve({"name": name, **params})
        self.name, self.label = name, p["label"]
        self.budget: int = int(p["budget"].value)
        self.dynamics = Dynamics()
        self.t_max = 300
        self._seed = 0

    def attach(self, dynamics: Dynamics, t_max: int) -> None:
        """The trial's dynamics and time limit, which only an oracle may know."""
        if not dynamics.persistent or dynamics.timing != "before":
            raise ValueError("the clairvoyant planner needs persistent obstacles drawn "
                             "before the move")
        self.dynamics, self.t_max = dynamics, int(t_max)

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._seed = int(seed)

    def _hits(self, goal: Cell, shape: tuple[int, int]):
        h, w = shape
        p, hood, exempt, seed = (self.dynamics.p_dyn, NEIGHBOURHOODS[self.dynamics.neighbourhood],
                                 self.dynamics.goal_exempt, self._seed)

        def hits(t: int, cell: Cell) -> list[Cell]:
            key = step_key(seed, t)
            out = []
            for dr, dc in hood:
                r, c = cell[0] + dr, cell[1] + dc
                if 0 <= r < h and 0 <= c < w and not (exempt and (r, c) == goal) \
                        and cell_u(key, r, c) < p:
                    out.append((r, c))
            return out

        return hits

    def plan(self, view: MapView, start: tuple[float, float],
             goal: GoalRegion | Cell) -> PlannedPath | None:
        goal = as_goal(goal).cell
        blocked = view.blocked
        self.exhausted = False
        if view.changes:  # a replan: the trajectory was cut, which knowing the events excludes
            return None
        cell = cell_of(start[0], start[1], blocked.shape[1], blocked.shape[0])
        result = clairvoyant_search(blocked, cell, goal, self._hits(goal, blocked.shape),
                                    t_max=self.t_max, budget=self.budget)
        if result.status != "solved":
            self.exhausted = result.status == "unknown"
            return None
        return PlannedPath(cells=np.array(result.trajectory, dtype=np.int64),
                           cost=float(len(result.trajectory) - 1), expanded=result.expanded)


#: The clairvoyant bound.
ORACLE = Family("oracle", OracleSettings, (
    PlannerSpec("clairvoyant", "oracle",
                "knows the event field in advance and searches every trajectory: an upper "
                "bound on what any planner can reach, not a robot", "length",
                defaults={"budget": 500_000}),
), ClairvoyantPlanner, "an oracle planner")
