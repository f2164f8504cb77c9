"""Continuous planners from OMPL behind the trial engine's :class:`~srah_ompl.base.planner.Planner`.

:class:`OmplPlanner` runs one of OMPL's geometric planners for a point robot in
[0, W] x [0, H] (:mod:`srah_ompl.planners.ompl.space`) under the risk objective
(:mod:`srah_ompl.planners.ompl.objective`) or OMPL's own path-length objective:

============================  ===============================================================
name                          OMPL planner
============================  ===============================================================
``rrtstar``                   ``og.RRTstar``
``informed_rrtstar``          ``og.InformedRRTstar``; with the risk objective it samples the
                              path-length ellipse of the best cost so far (sound, as J >=
                              length) but does not prune its tree (see
                              :mod:`srah_ompl.planners.ompl.objective`)
``bitstar``                   ``og.BITstar``
``fmt``                       ``og.FMT``
``prmstar``                   ``og.PRMstar`` roadmap + our own query (:mod:`srah_ompl.planners.ompl.roadmap`),
                              never ``PRMstar.solve()``, which deadlocks with a Python objective
``rrtconnect``                ``og.RRTConnect``: feasibility only, its path's cost is still
                              measured under the objective
============================  ===============================================================

Budget (:class:`Budget`): either ``iterations`` or ``seconds``.

* iterations (deterministic): the planner runs until an ``ob.PlannerTerminationCondition``
  has been evaluated that many times; OMPL's planners evaluate it once per iteration of
  their main loop (RRT*, RRT-Connect: one sample and extension; BIT*: one pass of its
  search loop, with OMPL's default 100 samples per batch; PRM*: about two evaluations per
  milestone added). FMT* takes the budget as its sample count (``setNumSamples``) and runs
  to completion on those samples (``setExtendedFMT(False)``: OMPL's default would keep
  adding samples while no solution is found). Same seed + iteration budget -> the same path.
* seconds: wall time (not repeatable). FMT* then uses OMPL's default sample count (1000)
  and stops early if the time runs out.

Every budget is also capped by a wall-clock guard (``hang_guard_s``) so that no call can hang.

RRT* and Informed RRT* rewire by the RRT* radius here (``setKNearest(False)``), not by OMPL's
default k-nearest rule, whose k = 2^(d+1) e (1 + 1/d) log n is about 36 log n neighbours in
the plane: every neighbour costs a Python ``motionCost`` callback, so an iteration is about
ten times slower, and at equal planning time the radius rule reaches lower risk costs
(``rewiring="knearest"`` restores OMPL's default). Other planners keep OMPL's defaults
(BIT*: 100 samples per batch, k-nearest; FMT*: k-nearest), with two exceptions:

* BIT* runs without graph pruning (``setPruning(False)``): with it, OMPL 2.0.1's BIT*
  occasionally segfaults in ``BITstar::bestPathFromGoalToStart`` (ompl/ompl#1317; one
  static 15 x 15 map at 3,000 iterations did here).
* Informed RRT* under the risk objective runs without tree pruning (see
  :mod:`srah_ompl.planners.ompl.objective`). Its rewiring radius then stays that of the whole map while
  its samples crowd into the informed ellipse, so short queries (replans near the goal)
  make several times more ``motionCost`` calls per iteration than RRT*.

``planner_params`` are applied after these settings, so ``{"setPruning": True}`` (BIT*) or
``{"setTreePruning": True}`` (Informed RRT*) restores OMPL's behaviour.

Seeding: before each planner is constructed, OMPL is seeded (:func:`seed_ompl`) with a seed
derived from the trial's seed and the index of the plan within the trial
(:func:`derive_seed`), which makes the run repeat exactly.

A plan starts at the agent's continuous position and ends at the goal cell's centre. Only an
exact solution counts (an approximate one is a failure); the returned path is checked with
the exact motion validator, and its ``cost`` is the path's exact cost under the planner's
objective. Optional shortcutting (off by default) is the project's one simplifier,
:func:`srah_ompl.base.shortcut.shortcut`, under the same validator and the objective's exact
segment cost, so it never makes a path invalid or costlier.
"""

from __future__ import annotations

import difflib
import functools
import math
import re
import time
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from srah_ompl.base.budget import Budget
from srah_ompl.base.geometry import Cell
from srah_ompl.base.planner import (
    GoalRegion,
    MapView,
    PlannedPath,
    Planner,
    as_goal,
    start_pose,
)
from srah_ompl.base.risk import RiskField, risk_model_of
from srah_ompl.base.shortcut import shortcut
from srah_ompl.planners.ompl.car import CarRiskObjective, CarSpace
from srah_ompl.planners.ompl.objective import length_objective, make_objective
from srah_ompl.planners.ompl.query import (
    PlanOutcome,
    derive_seed,
    path_cost,
    quiet,
    seed_ompl,
    state_xy,
    termination,
)
from srah_ompl.planners.ompl.roadmap import Roadmap
from srah_ompl.planners.ompl.settings import OMPL
from srah_ompl.planners.ompl.space import RasterSpace

__all__ = ["OmplPlanner", "solve_once", "solve_car", "new_planner", "plan_points", "ompl_class",
           "check_planner_params", "planner_setters"]


def ompl_class(name: str) -> str:
    """The OMPL geometric planner class behind a registered OMPL planner name."""
    try:
        return OMPL.spec(name).fixed["ompl_class"]
    except ValueError:
        known = ", ".join(s.name for s in OMPL.planners)
        raise ValueError(f"unknown OMPL planner {name!r}; known: {known}") from None


# ------------------------------------------------------------------ planner_params checks
#
# The Python bindings of OMPL 2.0.1 do not expose a planner's ParamSet (``planner.params()``
# cannot convert its return value), but ``printSettings()`` lists the declared parameters.
# A setter is accepted when it sets one of them: ``setGoalBias`` -> ``goal_bias`` by its name
# in snake case, or by the aliases below where OMPL names the two differently. The value
# rules follow the ranges OMPL declares (``declareParam(..., "low:step:high")``), read as
# hard limits where a value outside makes no sense (a goal bias is a probability, a range
# and a count are positive).

#: Setters whose parameter name is not their own name in snake case.
_SETTER_ALIASES = {
    "setDelayCC": "delay_collision_checking",
    "setKNearest": "use_k_nearest",
    "setUseKNearest": "use_k_nearest",
    "setNearestK": "use_k_nearest",
    "setBatchSize": "ordering_batch_size",
    "setNumSamplingAttempts": "number_sampling_attempts",
    "setAdmissibleCostToCome": "use_admissible_heuristic",
    "setPruning": "use_graph_pruning",
    "setPruneThresholdFraction": "prune_threshold_as_fractional_cost_change",
    "setDelayRewiringUntilInitialSolution": "delay_rewiring_to_first_solution",
    "setDropSamplesOnPrune": "drop_unconnected_samples_on_prune",
    "setJustInTimeSampling": "use_just_in_time_sampling",
    "setStopOnSolnImprovement": "stop_on_each_solution_improvement",
    "setStrictQueueOrdering": "use_strict_queue_ordering",
    "setConsiderApproximateSolutions": "find_approximate_solutions",
    "setExtendedFMT": "extended_fmt",
    "setCacheCC": "cache_cc",
}
#: Setters accepted although the planner does not declare their parameter: Informed RRT*
#: hides tree_pruning, which this module turns off under the risk objective (see above).
_EXTRA_SETTERS = {"InformedRRTstar": {"setTreePruning": "tree_pruning"}}
_BOOLEAN = {"delay_collision_checking", "focus_search", "informed_sampling",
            "new_state_rejection", "ordered_sampling", "pruned_measure", "sample_rejection",
            "tree_pruning", "use_admissible_heuristic", "use_k_nearest",
            "delay_rewiring_to_first_solution", "drop_unconnected_samples_on_prune",
            "find_approximate_solutions", "stop_on_each_solution_improvement",
            "use_graph_pruning", "use_just_in_time_sampling", "use_strict_queue_ordering",
            "cache_cc", "extended_fmt", "heuristics", "intermediate_states"}
#: Integer parameters and their least value.
_INTEGER = {"number_sampling_attempts": 1, "ordering_batch_size": 1, "samples_per_batch": 1,
            "num_samples": 1}
#: Real parameters: (low, high, whether low itself is allowed).
_REAL = {"goal_bias": (0.0, 1.0, True), "range": (0.0, math.inf, False),
         "rewire_factor": (1.0, math.inf, True), "prune_threshold": (0.0, 1.0, True),
         "prune_threshold_as_fractional_cost_change": (0.0, 1.0, True),
         "radius_multiplier": (0.0, math.inf, False)}


def _snake(camel: str) -> str:
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", camel).lower()


@functools.lru_cache(maxsize=None)
def _declared(kind: str) -> tuple[str, ...]:
    """The parameter names OMPL planner ``kind`` declares (built once on a 2 x 2 map)."""
    lines = quiet(lambda: _scratch_planner(kind).printSettings()).splitlines()[1:]
    return tuple(line.split(" = ")[0].strip() for line in lines if " = " in line)


@functools.lru_cache(maxsize=None)
def planner_setters(name: str) -> dict[str, str]:
    """The ``planner_params`` setters of a registered OMPL planner: setter -> parameter."""
    kind = ompl_class(name)
    if kind == "PRMstar":
        return {}  # its roadmap is grown and queried by our own code (roadmap.py)
    declared = set(_declared(kind))
    out = {}
    for attr in dir(getattr(og, kind)):
        if attr.startswith("set") and attr[3:4].isupper():
            param = _SETTER_ALIASES.get(attr, _snake(attr[3:]))
            if param in declared:
                out[attr] = param
    out.update(_EXTRA_SETTERS.get(kind, {}))
    return dict(sorted(out.items()))


def _scratch_planner(kind: str) -> ob.Planner:
    return getattr(og, kind)(RasterSpace(np.zeros((2, 2), dtype=bool)).si)


def _param_value(where: str, param: str, v: Any) -> Any:
    if param in _BOOLEAN:
        if not isinstance(v, bool):
            raise ValueError(f"{where} must be true or false, got {v!r}")
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{where} must be a finite number, got {v!r}")
    if param in _INTEGER:
        if not isinstance(v, int) or v < _INTEGER[param]:
            raise ValueError(f"{where} must be an integer >= {_INTEGER[param]}, got {v!r}")
        return v
    low, high, closed = _REAL.get(param, (-math.inf, math.inf, True))
    if not ((low <= v if closed else low < v) and v <= high):
        bound = (f"in [{low:g}, {high:g}]" if high < math.inf
                 else f"{'>=' if closed else '>'} {low:g}")
        raise ValueError(f"{where} must be {bound}, got {v!r}")
    return float(v)


def check_planner_params(name: str, params: dict | None) -> dict:
    """``planner_params`` checked against OMPL planner ``name``'s own parameters.

    Each key must be a setter of a parameter the planner declares (e.g. ``setRange`` for
    ``range``), each value of that parameter's type and range; the setters are then applied
    once to a planner, so that nothing fails later inside a trial. Returns the checked
    table; ValueError naming the key otherwise.
    """
    kind = ompl_class(name)
    params = dict(params or {})
    setters = planner_setters(name)
    out = {}
    for key, value in params.items():
        where = f"planner_params.{key}"
        if key not in setters:
            if not setters:
                raise ValueError(f"{where}: OMPL {kind} takes no planner_params here "
                                 "(its roadmap is built and queried by this package)")
            near = difflib.get_close_matches(str(key), list(setters), n=1, cutoff=0.5)
            hint = f"did you mean {near[0]!r}? " if near else ""
            raise ValueError(f"{where}: not a parameter setter of OMPL {kind}; {hint}"
                             f"valid: {', '.join(setters)}")
        out[key] = _param_value(f"{where} (OMPL's {setters[key]})", setters[key], value)
    if out:
        planner = _scratch_planner(kind)
        for key, value in out.items():
            try:
                quiet(lambda: getattr(planner, key)(value))
            except Exception as exc:  # noqa: BLE001 - reported as the key's error
                raise ValueError(f"planner_params.{key} = {value!r}: OMPL refuses it: "
                                 f"{exc}") from None
    return out


def _finish(points: list[tuple[float, float]], goal_xy, space: RasterSpace):
    """End the path exactly at the goal point; None if that is not a valid motion."""
    if points[-1] != goal_xy:
        if not space.segment_valid(points[-1], goal_xy):
            return None
        points.append(goal_xy)
    return points


def solve_once(
    space: RasterSpace,
    field: RiskField,
    name: str,
    objective: str,
    budget: Budget,
    seed: int,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    *,
    simplify: bool = False,
    goal_threshold: float = 0.0,
    goal_radius: float | None = None,
    hang_guard_s: float = 60.0,
    planner_params: dict | None = None,
) -> PlanOutcome:
    """One OMPL query on ``space`` (not PRM*: see :mod:`srah_ompl.planners.ompl.roadmap`).

    With ``goal_radius`` the goal is the disc of that radius around ``goal_xy``, and the
    path ends where it enters it; without, the path ends exactly at ``goal_xy`` (OMPL
    stops within ``goal_threshold`` of it and the last segment is added).
    """
    kind = ompl_class(name)
    if kind == "PRMstar":
        raise ValueError("PRM* is answered by srah_ompl.planners.ompl.roadmap.Roadmap")
    start_xy = (float(start_xy[0]), float(start_xy[1]))
    goal_xy = (float(goal_xy[0]), float(goal_xy[1]))
    if not (space.point_valid(*start_xy) and space.point_valid(*goal_xy)):
        return PlanOutcome(None, math.inf, 0)
    if space.segment_valid(start_xy, goal_xy) and (
            _same_cell(start_xy, goal_xy, space) if goal_radius is None
            else math.dist(start_xy, goal_xy) <= goal_radius):
        pts = np.array([start_xy, goal_xy])
        return PlanOutcome(pts, path_cost(pts, objective, field), 0)
    seed_ompl(seed)
    planner = new_planner(name, objective, space.si, budget, planner_params)
    pdef = ob.ProblemDefinition(space.si)
    s, g = space.make_state(*start_xy), space.make_state(*goal_xy)
    threshold = goal_threshold if goal_radius is None else goal_radius
    if threshold > 0:
        pdef.setStartAndGoalStates(s, g, float(threshold))
    else:
        pdef.setStartAndGoalStates(s, g)
    obj = make_objective(objective, space.si, field)
    pdef.setOptimizationObjective(obj)
    planner.setProblemDefinition(pdef)
    planner.setup()
    term = termination(budget, hang_guard_s, counted=(kind != "FMT"))
    planner.solve(term.ptc())
    if not pdef.hasExactSolution():
        return PlanOutcome(None, math.inf, term.calls)
    path = pdef.getSolutionPath()
    points = [state_xy(st) for st in path.getStates()]
    if goal_radius is None:
        points = _finish(points, goal_xy, space)
    if points is None or points[0] != start_xy:
        return PlanOutcome(None, math.inf, term.calls)
    pts = np.array(points, dtype=np.float64)
    if simplify:
        pts = _simplified(space, field, objective, pts)
    if not space.path_valid(pts):
        return PlanOutcome(None, math.inf, term.calls)
    return PlanOutcome(pts, path_cost(pts, objective, field), term.calls)


def _goal_tolerance(region: GoalRegion, car: CarSpace) -> float:
    """How near (in the car's curve length) a state must come to the goal pose: within it
    the position is within the goal region's radius (or inside the goal cell) and the yaw
    within its tolerance, as a curve of length d moves at most d and turns at most d / rho."""
    reach = region.reach()
    if region.yaw is not None:
        reach = min(reach, car.rho * region.yaw_tolerance)
    return max(reach, 1e-6)


def _reached(region: GoalRegion, pose) -> bool:
    x, y, yaw = pose
    if region.radius is not None:
        if math.hypot(x - region.point[0], y - region.point[1]) > region.radius + 1e-9:
            return False
    elif (min(int(y), 10**9), min(int(x), 10**9)) != region.cell:
        return False
    if region.yaw is None:
        return True
    return abs(math.remainder(yaw - region.yaw, 2 * math.pi)) <= region.yaw_tolerance + 1e-9


def solve_car(car: CarSpace, field: RiskField, name: str, objective: str, budget: Budget,
              seed: int, start: tuple[float, float, float], region: GoalRegion, *,
              simplify: bool = False, hang_guard_s: float = 60.0,
              planner_params: dict | None = None) -> tuple[np.ndarray | None, float, int]:
    """One car-like OMPL query from the pose ``start`` into ``region`` (raster units).

    Returns ``(poses or None, cost, iterations)``: the sampled curve as (k, 3) poses
    (:meth:`CarSpace.curve`), its cost under ``objective`` and the iterations used. The goal
    is OMPL's goal state (the goal yaw, or the heading from the start without one) within
    :func:`_goal_tolerance`; a path that ends short of the goal pose is completed by the
    exact curve to it when that is valid, so it ends at the goal pose exactly.
    """
    goal_yaw = region.yaw if region.yaw is not None else math.atan2(
        region.point[1] - start[1], region.point[0] - start[0])
    s = car.make_state(*start)
    g = car.make_state(region.point[0], region.point[1], goal_yaw)
    if not (car.state_valid(s) and car.state_valid(g)):
        return None, math.inf, 0
    risk = field if objective == "risk" else None
    ou.RNG.setSeed(int(seed))
    kind = ompl_class(name)
    if car.motion_valid(s, g):
        states = [s, g]
        iterations = 0
    else:
        planner = new_planner(name, objective, car.si, budget, planner_params)
        pdef = ob.ProblemDefinition(car.si)
        pdef.setStartAndGoalStates(s, g, _goal_tolerance(region, car))
        obj = CarRiskObjective(car, field) if risk is not None else length_objective(car.si)
        pdef.setOptimizationObjective(obj)
        planner.setProblemDefinition(pdef)
        planner.setup()
        term = termination(budget, hang_guard_s, counted=(kind != "FMT"))
        planner.solve(term.ptc())
        iterations = term.calls
        if not pdef.hasExactSolution():
            return None, math.inf, iterations
        states = list(pdef.getSolutionPath().getStates())
        last = states[-1]
        if (last.getX(), last.getY(), last.getYaw()) != (g.getX(), g.getY(), g.getYaw()) \
                and region.yaw is not None and car.motion_valid(last, g):
            states.append(g)
    vertices = np.array([[st.getX(), st.getY(), st.getYaw()] for st in states])
    if simplify:
        vertices = shortcut(
            vertices, lambda a, b: car.motion_valid(car.make_state(*a), car.make_state(*b)),
            lambda a, b: car.curve_cost(car.make_state(*a), car.make_state(*b), risk))
    states = [car.make_state(*v) for v in vertices]
    pieces, cost = [], 0.0
    for a, b in zip(states, states[1:]):
        poses = car.curve(a, b)[0]
        pieces.append(poses if not pieces else poses[1:])
        cost += car.curve_cost(a, b, risk)
    poses = np.vstack(pieces) if pieces else vertices
    poses[0] = start
    if not (car.path_valid(poses) and _reached(region, poses[-1])):
        return None, math.inf, iterations
    return poses, cost, iterations


def new_planner(name: str, objective: str, si: ob.SpaceInformation, budget: Budget,
                planner_params: dict | None = None) -> ob.Planner:
    """OMPL planner ``name`` configured for ``objective`` and ``budget`` (not PRM*)."""
    kind = ompl_class(name)
    planner = getattr(og, kind)(si)
    if kind == "InformedRRTstar" and objective == "risk":
        # Its pruning bounds the cost-to-come by motionCost(start, x): not a lower bound of J.
        planner.setTreePruning(False)
    if kind == "BITstar":
        # BIT*'s graph pruning can leave a dangling parent on the solution path: a segfault
        # in BITstar::bestPathFromGoalToStart (ompl/ompl#1317), reproduced here.
        planner.setPruning(False)
    for key, value in (planner_params or {}).items():
        getattr(planner, key)(value)
    if kind == "FMT" and budget.kind == "iterations":
        planner.setNumSamples(int(budget.value))
        planner.setExtendedFMT(False)  # else it keeps adding samples while unsolved
    return planner


def _same_cell(a, b, space: RasterSpace) -> bool:
    w, h = space.width, space.height
    return (min(int(a[0]), w - 1), min(int(a[1]), h - 1)) == (min(int(b[0]), w - 1), min(int(b[1]), h - 1))


def _simplified(space: RasterSpace, field: RiskField, objective: str,
                points: np.ndarray) -> np.ndarray:
    """``points`` shortcut by :func:`srah_ompl.base.shortcut.shortcut` under the exact motion
    validator and the objective's exact segment cost (never costlier, never invalid)."""
    if objective == "risk":
        def cost(a, b) -> float:
            return field.segment_cost(a, b)
    else:
        def cost(a, b) -> float:
            return math.hypot(b[0] - a[0], b[1] - a[1])
    return shortcut(points, lambda a, b: space.segment_valid(a, b), cost)


class OmplPlanner(Planner):
    """An OMPL planner for the trial engine.

    Parameters
    ----------
    name : str
        An OMPL planner of the registry (:data:`srah_ompl.planners.ompl.settings.OMPL`).
    **params
        Its keys, checked by :class:`srah_ompl.planners.ompl.settings.OmplSettings`:

        objective : "risk" or "length"
            The risk integral (1 + risk_weight * phi) or OMPL's C++ path length.
        budget : int, float, str or Budget
            Per plan; see :class:`srah_ompl.base.budget.Budget` (default: the registry's).
        risk_weight : float
            lambda in the cost density; also used to measure the cost of length paths.
        simplify : bool
            Shortcut each path (:func:`srah_ompl.base.shortcut.shortcut`: never invalid,
            never costlier).
        goal_threshold : float
            Distance to the goal centre within which OMPL counts the goal reached (< 0.5;
            the path is then completed to the centre). 0 means OMPL's default.
        label : str
            Default ``<name>-<objective>``.
        robot_radius : float
            A disc robot of that radius (cells), exact (:mod:`srah_ompl.base.footprint`);
            0 (the default) is the point robot. Its set-up happens in the first
            :meth:`plan` of a trial, so it counts as planning time.
        reuse_roadmap : bool
            PRM* only: keep the roadmap across the replans of a trial (True) or rebuild it
            for every plan (False).
        rewiring : "radius" or "knearest"
            RRT* and Informed RRT* only: rewire to the neighbours within the shrinking RRT*
            radius (``setKNearest(False)``, the default here) or to the k nearest (OMPL's
            default, about 36 log n in the plane). Every neighbour costs one Python
            ``motionCost`` callback, so the k-nearest rule makes an iteration about ten
            times slower with the risk objective.
        planner_params : dict
            Setter name -> value applied to the OMPL planner (e.g. ``{"setRange": 2.0}``);
            applied after ``rewiring``.
        risk : "phi" or "inflation"
            The risk model in the cost density, with its parameters.
        motion : "holonomic", "dubins" or "reeds-shepp"
            A disc that turns on the spot (the default), or a car-like robot on OMPL's
            Dubins (forwards only) or Reeds-Shepp (forwards and backwards) curves
            (:mod:`srah_ompl.planners.ompl.car`). A car plans from the start pose (the
            heading towards the goal without one); a replan takes the heading of the last
            path at the point nearest the agent.
        turning_radius : float
            The car's smallest turning radius (cells); needed with a car-like motion.
    hang_guard_s : float
        Wall-clock cap on every plan, whatever the budget.
    """

    replans = True

    def __init__(self, name: str, objective: str | None = None, *, hang_guard_s: float = 60.0,
                 **params) -> None:
        if objective is not None:
            params["objective"] = objective
        self.ompl_class = ompl_class(name)
        p = OMPL.resolve({"name": name, **params})
        self.name = name
        self.label = p["label"]
        self.objective = p["objective"]
        self.budget = p["budget"]
        self.risk_weight = p["risk_weight"]
        self.simplify = p["simplify"]
        self.goal_threshold = p["goal_threshold"]
        self.robot_radius = p["robot_radius"]
        self.risk_cell: float | None = p["risk_cell"]  # cells; None: from the robot
        self.reuse_roadmap = p["reuse_roadmap"]
        self.hang_guard_s = float(hang_guard_s)
        self.rewiring = p["rewiring"]
        self.planner_params = _rewiring_params(name, self.rewiring)
        self.planner_params.update(check_planner_params(name, p["planner_params"]))
        self.risk = p["risk"]
        self.motion = p["motion"]
        self.turning_radius = p["turning_radius"]
        self.steers_heading = self.motion != "holonomic"
        self._last_poses: np.ndarray | None = None
        self._risk_model = risk_model_of(p)
        self.log_level = ou.LOG_NONE
        self.last_iterations = 0
        self._space: RasterSpace | None = None
        self._field: RiskField | None = None
        self._roadmap: Roadmap | None = None
        self._cursor = 0
        self._seed = 0
        self._plan_index = 0

    # -- trial lifecycle ---------------------------------------------------------------------

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        # The geometry (and the disc footprint) and the risk field are built at the first
        # plan, inside the time the engine measures.
        self._space = None
        self._field = None
        self._roadmap = None
        self._cursor = 0
        self._seed = int(seed)
        self._plan_index = 0
        self._last_poses = None

    def _build(self, blocked: np.ndarray, cursor: int) -> None:
        if self.steers_heading:
            self._space = CarSpace(blocked, self.motion, self.turning_radius,
                                   robot_radius=self.robot_radius)
        else:
            self._space = RasterSpace(blocked, robot_radius=self.robot_radius)
        self._field = RiskField(blocked, self.risk_weight, model=self._risk_model)
        self._roadmap = None
        self._cursor = cursor

    def _sync(self, view: MapView) -> None:
        blocked = view.blocked
        if self._space is None or self._space.blocked.shape != blocked.shape or self._cursor > len(view.changes):
            self._build(blocked, len(view.changes))
            return
        cells = list(view.changes_since(self._cursor))
        self._cursor = len(view.changes)
        if cells:
            self._space.apply_changes(blocked, cells)
            self._field.apply_changes(blocked, cells)
            if self._roadmap is not None:
                self._roadmap.apply_changes(cells)

    def plan(self, view: MapView, start: tuple[float, float],
             goal: GoalRegion | Cell) -> PlannedPath | None:
        ou.setLogLevel(self.log_level)
        self._sync(view)
        region = as_goal(goal)
        goal_xy = region.point
        self.exhausted = False
        self._field.set_goal(region.cell)
        seed = derive_seed(self._seed, self._plan_index)
        self._plan_index += 1
        if self.steers_heading:
            return self._plan_car(start_pose(start, region, self._last_poses), region, seed)
        if self.ompl_class == "PRMstar":
            if self._roadmap is None or not self.reuse_roadmap:
                self._roadmap = Roadmap(self._space, self._field, self.objective, seed,
                                        hang_guard_s=self.hang_guard_s)
            out = self._roadmap.plan(start, goal_xy, self.budget)
        else:
            out = solve_once(self._space, self._field, self.name, self.objective, self.budget, seed,
                             start, goal_xy, simplify=self.simplify,
                             goal_threshold=self.goal_threshold, goal_radius=region.radius,
                             hang_guard_s=self.hang_guard_s, planner_params=self.planner_params)
        self.last_iterations = out.iterations
        if out.points is None:
            self.exhausted = self._space.connected(start, goal_xy)
            return None
        return PlannedPath(points=out.points, cost=float(out.cost), expanded=int(out.iterations))

    def _plan_car(self, start, region: GoalRegion, seed: int) -> PlannedPath | None:
        poses, cost, iterations = solve_car(
            self._space, self._field, self.name, self.objective, self.budget, seed, start,
            region, simplify=self.simplify, hang_guard_s=self.hang_guard_s,
            planner_params=self.planner_params)
        self.last_iterations = iterations
        if poses is None:
            self.exhausted = self._space.connected(start, region.point)
            return None
        self._last_poses = poses
        return PlannedPath(points=poses[:, :2].copy(), cost=float(cost), expanded=int(iterations),
                           yaws=poses[:, 2].copy())


def _rewiring_params(name: str, rewiring: str) -> dict:
    if ompl_class(name) in ("RRTstar", "InformedRRTstar"):
        return {"setKNearest": rewiring == "knearest"}
    return {}


def plan_points(
    blocked: np.ndarray,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    planner: str = "rrtstar",
    objective: str = "risk",
    budget=None,
    seed: int = 0,
    risk_weight: float = 1.0,
    simplify: bool = False,
) -> tuple[np.ndarray | None, float, float]:
    """Plan once on a static map: ``(points or None, cost, planning_ms)``.

    ``points`` is a (k, 2) array of (x, y) from ``start_xy`` to ``goal_xy``; ``cost`` its
    exact cost under ``objective`` (inf without a path). The time covers building the OMPL
    geometry, phi and the search.
    """
    entry = {"name": planner, "objective": objective, "risk_weight": risk_weight}
    p = OMPL.resolve({**entry, "budget": budget} if budget is not None else entry)
    ou.setLogLevel(ou.LOG_NONE)
    b = p["budget"]
    t0 = time.perf_counter()
    space = RasterSpace(blocked)
    field = RiskField(blocked, risk_weight)
    seed0 = derive_seed(seed, 0)
    if ompl_class(planner) == "PRMstar":
        out = Roadmap(space, field, objective, seed0).plan(start_xy, goal_xy, b)
    else:
        out = solve_once(space, field, planner, objective, b, seed0, start_xy, goal_xy,
                         simplify=simplify, planner_params=_rewiring_params(planner, "radius"))
    ms = (time.perf_counter() - t0) * 1e3
    return out.points, float(out.cost), ms
