"""One call that plans with any planner, grid or continuous, in the map frame, and measures
the path alike.

Points, lengths and radii are in the map frame's units (metres for a ROS map, cells for
random and Moving AI maps). Grid planners snap the start and the goal to their cells and
return the cell centres; continuous (OMPL) planners start at the start point itself and end
at the goal point, or on entering the disc of ``goal_radius`` around it.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from srah_ompl.base.footprint import DiscFootprint
from srah_ompl.base.planner import MapView, PlannedPath
from srah_ompl.base.poses import SPACING, poses_along
from srah_ompl.base.raster import cell_path_integral, motion_costs, path_length
from srah_ompl.planners.registry import (
    DEFAULT_PLANNER,
    check_budget_applies,
    choices_of,
    is_continuous,
    make_planner,
    objective_of,
    resolve,
)
from srah_ompl.base.risk import RiskModel, risk_model_of
from srah_ompl.base.settings import SEED, Boolean, Choice, Finite, FrozenEntry
from srah_ompl.base.units import entry_in_cells, unit_name
from srah_ompl.base.shortcut import CurveRules, segment_rules, shortcut
from srah_ompl.planners.grid_planner import warm_up
from srah_ompl.worlds.world import GridMap, World

__all__ = ["PlanResult", "plan", "measure"]


@dataclass(frozen=True)
class PlanResult:
    """A plan measured in the map frame.

    ``path`` is (k, 2) points (x, y) in the map frame (cell centres for grid planners), or
    None when no path was found; ``poses`` the (m, 3) poses (x, y, yaw) along it
    (:func:`srah_ompl.base.poses.poses_along`: every vertex, more at ``spacing``, yaw in
    radians in the map frame ``frame_id``); then ``failure`` says why: "no_path" (none exists) or
    "budget_exhausted" (a sampling planner gave up although one exists). ``cost`` is J under
    ``objective`` (the integral of 1 + risk_weight * phi along the path for "risk", the length
    for "length"), ``length`` the Euclidean length, ``risk`` the integral of the risk under
    the planner's risk model (phi at the robot's scale unless it minimises another, e.g.
    Nav2's inflation cost), all in map units (None without a path); ``unit`` names them
    ("m" or "cells"); ``plan_time_ms`` the planning time (phi included).
    """

    path: np.ndarray | None
    cost: float | None
    length: float | None
    risk: float | None
    plan_time_ms: float
    objective: str
    failure: str | None = None
    unit: str = "cells"
    poses: np.ndarray | None = None
    frame_id: str = "map"

    def to_json(self) -> dict[str, Any]:
        """A dict that :func:`json.dumps` writes as valid JSON (``null`` without a path)."""
        return {"path": None if self.path is None else self.path.tolist(), "cost": self.cost,
                "length": self.length, "risk": self.risk, "plan_time_ms": self.plan_time_ms,
                "objective": self.objective, "failure": self.failure, "unit": self.unit,
                "frame_id": self.frame_id,
                "poses": None if self.poses is None else [
                    {"x": float(x), "y": float(y), "yaw": float(t)} for x, y, t in self.poses]}


def measure(phi: np.ndarray, path: PlannedPath, risk_weight: float = 1.0) -> tuple[float, float, float]:
    """(J = length + risk_weight * risk, length, risk = integral of ``phi``, the risk field
    given) of a path, in cells.

    A grid path's moves join the centres of two adjacent cells and spend half their length
    in each, so its integral is a closed-form sum; a polyline's is the exact integral over
    the raster (:func:`srah_ompl.base.raster.motion_costs`).
    """
    if path.is_continuous:
        pts = np.asarray(path.points, dtype=np.float64)
        h, w = phi.shape
        risk = float(motion_costs(pts[:-1], pts[1:], phi, w, h).sum()) if len(pts) > 1 else 0.0
        length = path_length(pts)
    else:
        length, risk = cell_path_integral(path.cells, phi)
    return length + risk_weight * risk, length, risk


_WARM = False


def _planner(entry: dict[str, Any]) -> tuple[Any, str]:
    """The planner of an entry and the objective it minimises, built once per process for
    the same resolved settings (the planner is reset for every plan)."""
    resolved = resolve(entry)
    try:
        key = FrozenEntry(entry, key=resolved)
    except TypeError:  # a value that is not plain: built every time
        return make_planner(entry), objective_of(resolved)
    return _built(key)


@functools.lru_cache(maxsize=64)
def _built(key: FrozenEntry) -> tuple[Any, str]:
    return make_planner(key.entry), objective_of(resolve(key.entry))


def _warm_once() -> None:
    """Compile (or load) the grid kernels once per process, not at every call."""
    global _WARM
    if not _WARM:
        warm_up()
        _WARM = True


def _world(where: World | GridMap | np.ndarray, start, goal, goal_radius,
           goal_yaw_tolerance=None) -> World:
    if isinstance(where, np.ndarray):
        if where.ndim != 2 or 0 in where.shape:
            raise ValueError(f"plan: world as an array must be a non-empty 2-D blocked array "
                             f"(rows, cols), got shape {where.shape}")
        where = GridMap(where)
    tol = {} if goal_yaw_tolerance is None else {"goal_yaw_tolerance": goal_yaw_tolerance}
    if isinstance(where, GridMap):
        if start is None or goal is None:
            raise ValueError("plan on a map needs start=(x, y) and goal=(x, y)")
        return World(where.blocked, start, goal, goal_radius, where.frame, **tol)
    if not isinstance(where, World):
        raise TypeError(f"plan: world must be a World, a GridMap or a blocked array, "
                        f"got {type(where).__name__}")
    if start is None and goal is None and goal_radius is None and not tol:
        return where
    kept = {"start_yaw": where.start_yaw if start is None else None,
            "goal_yaw": where.goal_yaw if goal is None else None,
            "goal_yaw_tolerance": where.goal_yaw_tolerance, **tol}
    return World(where.blocked, where.start if start is None else start,
                 where.goal if goal is None else goal,
                 where.goal_radius if goal_radius is None else goal_radius, where.frame, **kept)


def _simplified_grid_path(w: World, path: PlannedPath, entry: dict[str, Any],
                          risk: np.ndarray | None) -> PlannedPath:
    """A grid plan as the polyline of its cell centres, shortcut under the exact rules of a
    disc robot (a point for radius 0) and the cost J it is measured by (1 + ``risk``, or the
    length when ``risk`` is None)."""
    points = np.asarray(path.cells, dtype=np.float64)[:, ::-1] + 0.5
    cost = None if risk is None else 1.0 + risk
    valid, segment_cost = segment_rules(w.blocked, entry.get("robot_radius", 0.0), cost)
    return PlannedPath(points=shortcut(points, valid, segment_cost), cost=path.cost,
                       expanded=path.expanded)


def _simplified_car_path(w: World, path: PlannedPath, entry: dict[str, Any],
                         risk: np.ndarray | None) -> PlannedPath:
    """A car's plan (poses in cells) shortcut by Dubins or Reeds-Shepp curves at its turning
    radius, free for its disc, never costlier in J (:class:`CurveRules`)."""
    p = resolve(entry)
    rules = CurveRules(w.blocked, p["turning_radius"], reverse=p["motion"] == "reeds-shepp",
                       robot_radius=p.get("robot_radius", 0.0),
                       cost_grid=None if risk is None else 1.0 + risk)
    vertices = np.column_stack([path.points, path.yaws])
    poses = rules.expand(shortcut(vertices, rules.valid, rules.cost, lookahead=64))
    return PlannedPath(points=poses[:, :2].copy(), cost=path.cost, expanded=path.expanded,
                       yaws=poses[:, 2].copy())


def _poses(w: World, path: PlannedPath, points: np.ndarray, spacing) -> np.ndarray:
    """Poses along a plan in the map frame (the planner's own headings when it has them)."""
    if path.yaws is not None:
        yaws = np.asarray(path.yaws, dtype=np.float64) + w.frame.origin[2]
        return poses_along(np.column_stack([points, yaws]), spacing)
    return poses_along(points, spacing, w.start_yaw, w.goal_yaw)


def plan(
    world: World | GridMap | np.ndarray,
    start: tuple[float, float] | None = None,
    goal: tuple[float, float] | None = None,
    *,
    planner: str = DEFAULT_PLANNER,
    objective: str | None = None,
    budget: int | float | str | None = None,
    seed: int = 0,
    risk_weight: float = 1.0,
    goal_radius: float | None = None,
    robot_radius: float | None = None,
    goal_yaw_tolerance: float | None = None,
    simplify: bool = False,
    spacing: float | None = None,
    **params: Any,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` (points in the map frame; default the world's).

    ``start`` and ``goal`` may be poses (x, y, yaw), yaw in radians in the map frame; the
    goal yaw is reached within ``goal_yaw_tolerance`` (radians, default 0.1). A disc robot
    (every planner but a car-like one) turns on the spot at the start and at the goal, so
    its first and last poses carry the given yaws exactly. ``simplify`` shortcuts any
    planner's path (:func:`srah_ompl.base.shortcut.shortcut`: never invalid for the robot,
    never costlier in J); a grid path then becomes a polyline. ``spacing`` (map units) puts
    the poses of :attr:`PlanResult.poses` at most that far apart along the path.

    ``world`` is a :class:`World`, or a map (:class:`GridMap`, or a ``blocked`` array in
    cell units) with ``start`` and ``goal``. ``budget`` (OMPL planners): an iteration count
    (int or "2000") or seconds (float or "0.5s"); the same seed and iteration budget give the
    same path. ``objective`` defaults to the planner's own. ``goal_radius`` and
    ``robot_radius`` are in map units, and so are the planner's length keys among the other
    keyword parameters (``risk_cell``, ``inscribed_radius``, ``inflation_radius``; Nav2's
    ``cost_scaling_factor`` per map unit; :mod:`srah_ompl.base.units`,
    :mod:`srah_ompl.planners.registry`).

    Raises
    ------
    ValueError, TypeError
        For a start or goal off the map, blocked or already in the goal region, a bad
        radius, an unknown planner or a bad parameter; the message names the argument.

    Examples
    --------
    >>> from srah_ompl.worlds.world import random_world
    >>> r = plan(random_world(15, 0.0, 1), planner="astar")
    >>> r.length, r.cost, r.risk, r.path[0].tolist()
    (28.0, 28.0, 0.0, [0.5, 0.5])
    >>> plan(random_world(15, 0.0, 1), start=(2.7, 0.3), planner="rrtstar", budget=300,
    ...      goal_radius=0.5).path[0].tolist()
    [2.7, 0.3]
    >>> r = plan(random_world(15, 0.0, 1), start=(0.5, 0.5, 1.0), goal=(14.5, 14.5, 0.0),
    ...          planner="astar", simplify=True, spacing=5.0)
    >>> r.path.tolist(), r.poses[[0, -1], 2].tolist(), len(r.poses)
    ([[0.5, 0.5], [14.5, 14.5]], [1.0, 0.0], 5)
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an integer >= 0, got {type(seed).__name__} {seed!r}")
    seed = SEED("seed", seed)
    if not isinstance(planner, str):
        raise TypeError(f"planner must be a planner name (str), got {type(planner).__name__} "
                        f"{planner!r}")
    if objective is not None:
        try:
            Choice(*choices_of("objective"), either=True)("objective", objective)
        except ValueError as exc:  # the planners' own check, with what None means here
            raise ValueError(str(exc).replace(", got", " (or None: the planner's own), got",
                                              1)) from None
    risk_weight = Finite()("risk_weight", risk_weight)
    simplify = Boolean()("simplify", simplify)
    spacing = SPACING("spacing", spacing)
    w = _world(world, start, goal, goal_radius, goal_yaw_tolerance)
    frame = w.frame
    entry: dict[str, Any] = {"name": planner, **params}
    continuous = is_continuous(planner)
    if continuous:
        entry.update(objective=objective or "risk", risk_weight=risk_weight)
        if simplify:
            entry["simplify"] = True
        if budget is not None:
            entry["budget"] = budget
    else:
        if budget is not None:
            check_budget_applies(planner)
        if risk_weight != 1.0:
            raise ValueError(f"risk_weight applies to OMPL planners only (grid planners weigh "
                             f"phi by 1), not to {planner!r}")
        if objective is not None and objective != objective_of(resolve(entry)):
            raise ValueError(f"objective {objective!r} is not what grid planner {planner!r} "
                             f"minimises ({objective_of(resolve(entry))!r})")
    if robot_radius is not None:
        robot_radius = Finite()("robot_radius", robot_radius)
        entry["robot_radius"] = robot_radius
    entry = dict(entry_in_cells(entry, frame))
    if robot_radius is not None:
        if robot_radius > 0:
            disc = DiscFootprint(w.blocked, entry["robot_radius"])
            for name in ("start", "goal"):
                if not disc.point_valid(*getattr(w, f"{name}_raster")):
                    raise ValueError(f"{name} {getattr(w, name)} is in collision for a robot "
                                     f"of radius {robot_radius:g} (the disc meets an obstacle "
                                     "or the map border)")
    impl, kind = _planner(entry)
    if not continuous:
        _warm_once()
    impl.reset(w.blocked.copy(), seed)
    view = MapView(blocked=w.blocked.copy())
    start_arg = w.start_pose_raster if getattr(impl, "steers_heading", False) else w.start_raster
    t0 = time.perf_counter()
    path = impl.plan(view, start_arg, w.goal_region)
    field = None
    if path is not None and simplify and not continuous:
        field = _risk_of(entry).full(w.blocked, w.goal_cell)
        simplified = (_simplified_car_path if path.yaws is not None else _simplified_grid_path)
        path = simplified(w, path, entry, field if kind == "risk" else None)
    ms = (time.perf_counter() - t0) * 1000.0
    if path is None:
        return PlanResult(None, None, None, None, ms, kind,
                          "budget_exhausted" if impl.exhausted else "no_path",
                          unit=unit_name(frame))
    if field is None:
        field = _risk_of(entry).full(w.blocked, w.goal_cell)
    j, length, risk = measure(field, path, risk_weight if continuous else 1.0)
    points = path.points if path.is_continuous else np.asarray(path.cells)[:, ::-1] + 0.5
    scale = frame.resolution
    points = frame.points_to_map(points)
    if continuous:
        points[0] = w.start  # where it starts, exactly, not a round trip through cells
    return PlanResult(points, (j if kind == "risk" else length) * scale,
                      length * scale, risk * scale, ms, kind, unit=unit_name(frame),
                      poses=_poses(w, path, points, spacing))


def _risk_of(entry: dict[str, Any]) -> RiskModel:
    """The risk model a plan is measured under: the planner's own, or phi at its robot's
    scale for a planner without one (lengths in cells)."""
    p = resolve(entry)
    if p.get("risk", "none") != "none":
        return risk_model_of(p)
    return RiskModel("phi", robot_radius=p.get("robot_radius", 0.0),
                     risk_cell=p.get("risk_cell"))
