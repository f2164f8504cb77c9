"""One call that plans with any planner, grid or continuous, and measures the path alike."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

import grid
from srah_ompl.base.geometry import cell_centre
from srah_ompl.base.planner import MapView
from srah_ompl.base.raster import path_cost, path_length
from srah_ompl.base.registry import is_continuous, make_planner, objective_of, resolve
from srah_ompl.planners.grid_planner import warm_up
from srah_ompl.worlds.world import World

__all__ = ["PlanResult", "plan", "measure"]


@dataclass(frozen=True)
class PlanResult:
    """A plan measured in continuous space.

    ``path`` is (k, 2) points (x, y) (cell centres for grid planners), or None when no path
    was found. ``cost`` is J under ``objective`` (the integral of 1 + risk_weight * phi for
    "risk", the length for "length"), ``length`` the Euclidean length, ``risk`` the integral
    of phi along the path, ``plan_time_ms`` the planning time (phi included).
    """

    path: np.ndarray | None
    cost: float
    length: float
    risk: float
    plan_time_ms: float
    objective: str

    def to_json(self) -> dict[str, Any]:
        return {"path": None if self.path is None else self.path.tolist(), "cost": self.cost,
                "length": self.length, "risk": self.risk, "plan_time_ms": self.plan_time_ms,
                "objective": self.objective}


def measure(blocked: np.ndarray, points: np.ndarray, risk_weight: float = 1.0) -> tuple[float, float, float]:
    """(risk cost J, length, risk = integral of phi) of a polyline on a map."""
    phi = grid.phi(blocked)
    risk = path_cost(phi, points)
    length = path_length(points)
    return length + risk_weight * risk, length, risk


def plan(
    world: World,
    start: tuple[int, int] | None = None,
    goal: tuple[int, int] | None = None,
    *,
    planner: str = "srah",
    objective: str | None = None,
    budget: int | float | str | None = None,
    seed: int = 0,
    risk_weight: float = 1.0,
    **params: Any,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` (cells; default the world's) with a named planner.

    Grid planners return the centres of their cells; continuous (OMPL) planners start at the
    start cell's centre and end at the goal cell's centre. The same seed and iteration
    budget give the same path. ``budget`` (OMPL planners): an iteration count (int or "2000")
    or seconds (float or "0.5s"). ``objective`` defaults to the planner's own ("risk" for
    srah and astar-risk, "length" for the other grid planners, "risk" for OMPL planners).

    Examples
    --------
    >>> from srah_ompl.worlds.world import random_world
    >>> r = plan(random_world(15, 0.0, 1), planner="astar")
    >>> r.length, r.cost, r.risk
    (28.0, 28.0, 0.0)
    """
    start = world.start if start is None else tuple(start)
    goal = world.goal if goal is None else tuple(goal)
    World(world.blocked, start, goal)  # validates the endpoints
    entry: dict[str, Any] = {"name": planner, **params}
    continuous = is_continuous(planner)
    if continuous:
        entry.update(objective=objective or "risk", risk_weight=risk_weight)
        if budget:
            entry["budget"] = budget
    elif budget is not None:
        raise ValueError(f"budget applies to OMPL planners only, not to {planner!r}")
    impl = make_planner(entry)
    if not continuous:
        warm_up()
    impl.reset(world.blocked.copy(), seed)
    view = MapView(blocked=world.blocked.copy())
    t0 = time.perf_counter()
    path = impl.plan(view, cell_centre(start), goal)
    ms = (time.perf_counter() - t0) * 1000.0
    kind = objective or objective_of(resolve(entry))
    if path is None:
        return PlanResult(None, float("inf"), float("inf"), float("inf"), ms, kind)
    points = (np.asarray(path.points, dtype=float) if path.points is not None
              else np.asarray(path.cells, dtype=float)[:, ::-1] + 0.5)
    j, length, risk = measure(world.blocked, points, risk_weight)
    return PlanResult(points, j if kind == "risk" else length, length, risk, ms, kind)
