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

Seeding: before each planner is constructed, ``ou.RNG.setSeed`` is called with a seed
derived from the trial's seed and the index of the plan within the trial
(:func:`derive_seed`), which makes the run repeat exactly.

A plan starts at the agent's continuous position and ends at the goal cell's centre. Only an
exact solution counts (an approximate one is a failure); the returned path is checked with
the exact motion validator, and its ``cost`` is the path's exact cost under the planner's
objective. Optional shortcutting with ``og.PathSimplifier`` (off by default) uses the same
validator; the simplified path is kept only when it is valid and no costlier.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from srah_ompl.planners.ompl.objective import OBJECTIVES, RiskField, make_objective
from srah_ompl.planners.ompl.space import RasterSpace
from srah_ompl.base.planner import MapView, Path, Planner
from srah_ompl.base.raster import path_length
from srah_ompl.base.risk import RISK_MODEL_NAMES, make_risk_model

__all__ = [
    "PLANNERS",
    "Budget",
    "PlanOutcome",
    "OmplPlanner",
    "solve_once",
    "plan_points",
    "derive_seed",
    "DEFAULT_BUDGETS",
]

PLANNERS: tuple[str, ...] = ("rrtstar", "informed_rrtstar", "bitstar", "fmt", "prmstar", "rrtconnect")

_CONSTRUCTORS = {
    "rrtstar": og.RRTstar,
    "informed_rrtstar": og.InformedRRTstar,
    "bitstar": og.BITstar,
    "fmt": og.FMT,
    "rrtconnect": og.RRTConnect,
}


@dataclass(frozen=True)
class Budget:
    """How long a planner may work: ``kind`` is "iterations" or "seconds"."""

    kind: str
    value: float

    def __post_init__(self) -> None:
        if self.kind not in ("iterations", "seconds"):
            raise ValueError(f"budget kind must be 'iterations' or 'seconds', got {self.kind!r}")
        if not self.value > 0:
            raise ValueError(f"budget must be > 0, got {self.value!r}")
        if self.kind == "iterations" and int(self.value) != self.value:
            raise ValueError(f"an iteration budget must be a whole number, got {self.value!r}")

    @classmethod
    def parse(cls, spec) -> Budget:
        """A budget from an int (iterations), a float (seconds), "2000", "2000it", "0.5s"."""
        if isinstance(spec, Budget):
            return spec
        if isinstance(spec, bool):
            raise ValueError(f"not a budget: {spec!r}")
        if isinstance(spec, int):
            return cls("iterations", spec)
        if isinstance(spec, float):
            return cls("seconds", spec)
        if isinstance(spec, str):
            m = re.fullmatch(r"\s*(\d+)\s*(it|iter|iterations)?\s*", spec)
            if m:
                return cls("iterations", int(m.group(1)))
            m = re.fullmatch(r"\s*(\d+(?:\.\d*)?|\.\d+)\s*(s|sec|seconds)\s*", spec)
            if m:
                return cls("seconds", float(m.group(1)))
        raise ValueError(f"not a budget: {spec!r} (use e.g. 2000, '2000it' or '0.5s')")

    def __str__(self) -> str:
        return f"{int(self.value)}it" if self.kind == "iterations" else f"{self.value:g}s"


#: Default iteration budgets. They sit above the smallest budget at which >= 95% of 15 x 15
#: paper maps (rho = 0.2) are solved at the first try with the risk objective, as measured
#: by benchmarks/bench_ompl.py (RRT* 500, Informed RRT* 1000, BIT* 4000, FMT* 250 samples,
#: PRM* 250, RRT-Connect 500), leaving the optimising planners room to improve the cost.
DEFAULT_BUDGETS: dict[str, int] = {
    "rrtstar": 5000,
    "informed_rrtstar": 5000,
    "bitstar": 5000,
    "fmt": 1000,
    "prmstar": 2000,
    "rrtconnect": 2000,
}


def derive_seed(trial_seed: int, plan_index: int = 0) -> int:
    """An OMPL seed in [1, 2^31 - 1] from a trial's seed and a plan's index (splitmix64)."""
    z = (int(trial_seed) * 0x9E3779B97F4A7C15 + int(plan_index) + 0x632BE59BD9B4E019) % 2**64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) % 2**64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) % 2**64
    z ^= z >> 31
    return 1 + z % (2**31 - 2)


class _Termination:
    """A termination condition: a count of evaluations, a deadline, or both."""

    def __init__(self, limit: int | None, seconds: float | None) -> None:
        self.calls = 0
        self._limit = limit if limit is not None else math.inf
        self._deadline = time.perf_counter() + seconds if seconds is not None else math.inf

    def __call__(self) -> bool:
        self.calls += 1
        return self.calls > self._limit or time.perf_counter() >= self._deadline

    def ptc(self) -> ob.PlannerTerminationCondition:
        return ob.PlannerTerminationCondition(self)


def termination(budget: Budget, hang_guard_s: float, *, counted: bool = True) -> _Termination:
    """The termination condition of ``budget`` (capped by ``hang_guard_s`` seconds)."""
    if budget.kind == "seconds":
        return _Termination(None, min(budget.value, hang_guard_s))
    return _Termination(int(budget.value) if counted else None, hang_guard_s)


def _state_xy(state) -> tuple[float, float]:
    return float(state[0]), float(state[1])


@dataclass
class PlanOutcome:
    """One query's result: waypoints (or None), exact cost (inf without a path), iterations
    used (termination-condition evaluations; PRM*: roadmap vertices)."""

    points: np.ndarray | None
    cost: float
    iterations: int


def _path_cost(points: np.ndarray, objective: str, field: RiskField) -> float:
    return field.path_cost(points) if objective == "risk" else path_length(points)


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
    hang_guard_s: float = 60.0,
    planner_params: dict | None = None,
) -> PlanOutcome:
    """One OMPL query on ``space`` (not PRM*: see :mod:`srah_ompl.planners.ompl.roadmap`)."""
    if name not in _CONSTRUCTORS:
        raise ValueError(f"unknown OMPL planner {name!r}; known: {', '.join(_CONSTRUCTORS)}")
    start_xy = (float(start_xy[0]), float(start_xy[1]))
    goal_xy = (float(goal_xy[0]), float(goal_xy[1]))
    if not (space.point_valid(*start_xy) and space.point_valid(*goal_xy)):
        return PlanOutcome(None, math.inf, 0)
    if space.segment_valid(start_xy, goal_xy) and _same_cell(start_xy, goal_xy, space):
        pts = np.array([start_xy, goal_xy])
        return PlanOutcome(pts, _path_cost(pts, objective, field), 0)
    ou.RNG.setSeed(int(seed))
    planner = new_planner(name, objective, space.si, budget, planner_params)
    pdef = ob.ProblemDefinition(space.si)
    s, g = space.make_state(*start_xy), space.make_state(*goal_xy)
    if goal_threshold > 0:
        pdef.setStartAndGoalStates(s, g, float(goal_threshold))
    else:
        pdef.setStartAndGoalStates(s, g)
    obj = make_objective(objective, space.si, field)
    pdef.setOptimizationObjective(obj)
    planner.setProblemDefinition(pdef)
    planner.setup()
    term = termination(budget, hang_guard_s, counted=(name != "fmt"))
    planner.solve(term.ptc())
    if not pdef.hasExactSolution():
        return PlanOutcome(None, math.inf, term.calls)
    path = pdef.getSolutionPath()
    if simplify:
        path = _simplified(space, pdef, obj, path, objective, field)
    points = _finish([_state_xy(st) for st in path.getStates()], goal_xy, space)
    if points is None or points[0] != start_xy:
        return PlanOutcome(None, math.inf, term.calls)
    pts = np.array(points, dtype=np.float64)
    if not space.path_valid(pts):
        return PlanOutcome(None, math.inf, term.calls)
    return PlanOutcome(pts, _path_cost(pts, objective, field), term.calls)


def new_planner(name: str, objective: str, si: ob.SpaceInformation, budget: Budget,
                planner_params: dict | None = None) -> ob.Planner:
    """OMPL planner ``name`` configured for ``objective`` and ``budget`` (not PRM*)."""
    planner = _CONSTRUCTORS[name](si)
    if name == "informed_rrtstar" and objective == "risk":
        # Its pruning bounds the cost-to-come by motionCost(start, x): not a lower bound of J.
        planner.setTreePruning(False)
    if name == "bitstar":
        # BIT*'s graph pruning can leave a dangling parent on the solution path: a segfault
        # in BITstar::bestPathFromGoalToStart (ompl/ompl#1317), reproduced here.
        planner.setPruning(False)
    for key, value in (planner_params or {}).items():
        getattr(planner, key)(value)
    if name == "fmt" and budget.kind == "iterations":
        planner.setNumSamples(int(budget.value))
        planner.setExtendedFMT(False)  # else it keeps adding samples while unsolved
    return planner


def _same_cell(a, b, space: RasterSpace) -> bool:
    w, h = space.width, space.height
    return (min(int(a[0]), w - 1), min(int(a[1]), h - 1)) == (min(int(b[0]), w - 1), min(int(b[1]), h - 1))


def _simplified(space, pdef, obj, path, objective, field):
    """Shortcut ``path`` with OMPL's simplifier; keep it only if valid and no costlier."""
    before = np.array([_state_xy(s) for s in path.getStates()])
    trial = og.PathGeometric(path)
    simplifier = og.PathSimplifier(space.si, pdef.getGoal(), obj)
    simplifier.simplifyMax(trial)
    after = np.array([_state_xy(s) for s in trial.getStates()])
    if (
        len(after) >= 2
        and tuple(after[0]) == tuple(before[0])
        and space.path_valid(after)
        and _path_cost(after, objective, field) <= _path_cost(before, objective, field)
    ):
        return trial
    return path


class OmplPlanner(Planner):
    """An OMPL planner for the trial engine.

    Parameters
    ----------
    name : str
        One of :data:`PLANNERS`.
    objective : "risk" or "length"
        The risk integral (1 + risk_weight * phi) or OMPL's C++ path length.
    budget : int, float, str or Budget
        Per plan; see :class:`Budget` (default: :data:`DEFAULT_BUDGETS`).
    risk_weight : float
        lambda in the cost density; also used to measure the cost of length paths.
    simplify : bool
        Shortcut each path with ``og.PathSimplifier`` (kept only if valid and no costlier).
    goal_threshold : float
        Distance to the goal centre within which OMPL counts the goal reached (< 0.5; the
        path is then completed to the centre). 0 means OMPL's default (machine epsilon).
    label : str, optional
        Default ``<name>-<objective>``.
    robot_radius, inflation_factor
        A disc robot: obstacles inflated conservatively (:mod:`srah_ompl.base.footprint`).
    reuse_roadmap : bool
        PRM* only: keep the roadmap across the replans of a trial (True) or rebuild it for
        every plan (False).
    hang_guard_s : float
        Wall-clock cap on every plan, whatever the budget.
    rewiring : "radius" or "knearest"
        RRT* and Informed RRT* only: rewire to the neighbours within the shrinking RRT*
        radius (``setKNearest(False)``, the default here) or to the k nearest (OMPL's
        default, k = 2^(d+1) e (1 + 1/d) log n, about 36 log n in the plane). Every neighbour
        costs one Python ``motionCost`` callback, so the k-nearest rule makes an iteration
        about ten times slower with the risk objective; at equal planning time the radius
        rule reaches lower costs.
    planner_params : dict, optional
        Setter name -> value applied to the OMPL planner (e.g. ``{"setRange": 2.0}``);
        applied after ``rewiring``.
    risk : "phi" or "inflation"
        The risk model in the cost density: the paper's phi (default) or Nav2's inflation
        cost scaled to phi's range, with ``inscribed_radius``, ``inflation_radius`` and
        ``cost_scaling_factor`` in cells (:mod:`grid.inflation_cost`).
    """

    replans = True

    def __init__(
        self,
        name: str,
        objective: str = "risk",
        budget=None,
        risk_weight: float = 1.0,
        simplify: bool = False,
        goal_threshold: float = 0.0,
        label: str | None = None,
        *,
        robot_radius: float = 0.0,
        inflation_factor: int = 1,
        reuse_roadmap: bool = True,
        hang_guard_s: float = 60.0,
        rewiring: str = "radius",
        planner_params: dict | None = None,
        risk: str = "phi",
        inscribed_radius: float = 1.0,
        inflation_radius: float = 3.0,
        cost_scaling_factor: float = 1.0,
    ) -> None:
        if name not in PLANNERS:
            raise ValueError(f"unknown OMPL planner {name!r}; known: {', '.join(PLANNERS)}")
        if objective not in OBJECTIVES:
            raise ValueError(f"unknown objective {objective!r}; known: {', '.join(OBJECTIVES)}")
        if not 0 <= goal_threshold < 0.5:
            raise ValueError(f"goal_threshold must be in [0, 0.5), got {goal_threshold!r}")
        if not risk_weight >= 0:
            raise ValueError(f"risk_weight must be >= 0, got {risk_weight!r}")
        self.name = name
        self.objective = objective
        self.budget = Budget.parse(DEFAULT_BUDGETS[name] if budget is None else budget)
        self.risk_weight = float(risk_weight)
        self.simplify = bool(simplify)
        self.goal_threshold = float(goal_threshold)
        self.label = label or f"{name}-{objective}"
        self.robot_radius = float(robot_radius)
        self.inflation_factor = int(inflation_factor)
        self.reuse_roadmap = bool(reuse_roadmap)
        self.hang_guard_s = float(hang_guard_s)
        if rewiring not in ("radius", "knearest"):
            raise ValueError(f"rewiring must be 'radius' or 'knearest', got {rewiring!r}")
        self.rewiring = rewiring
        self.planner_params = _rewiring_params(name, rewiring)
        self.planner_params.update(planner_params or {})
        if risk not in RISK_MODEL_NAMES:
            raise ValueError(f"risk must be one of {', '.join(RISK_MODEL_NAMES)}, got {risk!r}")
        self.risk = risk
        self._risk_model = make_risk_model(
            risk, inscribed_radius=inscribed_radius, inflation_radius=inflation_radius,
            cost_scaling_factor=cost_scaling_factor)
        self.log_level = ou.LOG_NONE
        self.last_iterations = 0
        self._space: RasterSpace | None = None
        self._field: RiskField | None = None
        self._roadmap = None
        self._cursor = 0
        self._seed = 0
        self._plan_index = 0

    # -- trial lifecycle ---------------------------------------------------------------------

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._space = RasterSpace(blocked, robot_radius=self.robot_radius,
                                  inflation_factor=self.inflation_factor)
        self._field = RiskField(blocked, self.risk_weight, model=self._risk_model)
        self._roadmap = None
        self._cursor = 0
        self._seed = int(seed)
        self._plan_index = 0

    def _sync(self, view: MapView) -> None:
        blocked = view.blocked
        if self._space is None or self._space.blocked.shape != blocked.shape or self._cursor > len(view.changes):
            self.reset(blocked, self._seed)
        cells = list(view.changes_since(self._cursor))
        self._cursor = len(view.changes)
        if cells:
            self._space.apply_changes(blocked, cells)
            self._field.apply_changes(blocked, cells)
            if self._roadmap is not None:
                self._roadmap.apply_changes(cells)

    def plan(self, view: MapView, start: tuple[float, float], goal: tuple[int, int]) -> Path | None:
        ou.setLogLevel(self.log_level)
        self._sync(view)
        goal_xy = (goal[1] + 0.5, goal[0] + 0.5)
        seed = derive_seed(self._seed, self._plan_index)
        self._plan_index += 1
        if self.name == "prmstar":
            from srah_ompl.planners.ompl.roadmap import Roadmap

            if self._roadmap is None or not self.reuse_roadmap:
                self._roadmap = Roadmap(self._space, self._field, self.objective, seed,
                                        hang_guard_s=self.hang_guard_s)
            out = self._roadmap.plan(start, goal_xy, self.budget)
        else:
            out = solve_once(self._space, self._field, self.name, self.objective, self.budget, seed,
                             start, goal_xy, simplify=self.simplify,
                             goal_threshold=self.goal_threshold, hang_guard_s=self.hang_guard_s,
                             planner_params=self.planner_params)
        self.last_iterations = out.iterations
        if out.points is None:
            return None
        return Path(points=out.points, cost=float(out.cost), expanded=int(out.iterations))


def _rewiring_params(name: str, rewiring: str) -> dict:
    if name in ("rrtstar", "informed_rrtstar"):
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
    if planner not in PLANNERS:
        raise ValueError(f"unknown OMPL planner {planner!r}; known: {', '.join(PLANNERS)}")
    if objective not in OBJECTIVES:
        raise ValueError(f"unknown objective {objective!r}; known: {', '.join(OBJECTIVES)}")
    ou.setLogLevel(ou.LOG_NONE)
    b = Budget.parse(DEFAULT_BUDGETS[planner] if budget is None else budget)
    t0 = time.perf_counter()
    space = RasterSpace(blocked)
    field = RiskField(blocked, risk_weight)
    seed0 = derive_seed(seed, 0)
    if planner == "prmstar":
        from srah_ompl.planners.ompl.roadmap import Roadmap

        out = Roadmap(space, field, objective, seed0).plan(start_xy, goal_xy, b)
    else:
        out = solve_once(space, field, planner, objective, b, seed0, start_xy, goal_xy,
                         simplify=simplify, planner_params=_rewiring_params(planner, "radius"))
    ms = (time.perf_counter() - t0) * 1e3
    return out.points, float(out.cost), ms
