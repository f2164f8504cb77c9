"""The trial engine: time, dynamic-obstacle events, the replan trigger, movement and metrics.

One loop runs every planner, grid or continuous. Per time step t (docs/design.md, "The trial
loop"):

1. with ``timing="before"`` (default), events: free cells around the agent's cell become
   blocked where u(seed, t, cell) < p_dyn (transient ones from the previous phase vanish);
   at the robot's scale (``obstacle_radius`` and ``spawn_distance`` set), discs appear near
   the agent instead (:func:`srah_ompl.sim.dynamics.spawn_discs`);
2. if the stretch of the current plan that the next step covers is blocked, a replanning
   planner replans from where the agent stands (one replan), a non-replanning one fails;
3. the agent moves one step (one grid move, or 1.0 unit of arc length along continuous
   waypoints, less on the last step; with a ``speed``, round(speed) grid moves or that arc
   length, and with physical events and no speed, one risk cell of the planner); with
   ``timing="after"`` the events come now, around the cell just entered; t += 1.

A disc robot (the planner's ``robot_radius`` > 0) checks the next step on its configuration
map (grid agents) or by the swept disc (continuous agents), as its planner does.

A trial succeeds when the agent enters the world's goal region within ``t_max`` steps: the
goal cell (the paper's reading, and always for grid agents), or for a continuous agent with a
``goal_radius`` the disc around the goal point. A plan that fails is "no path" when no path
exists and "budget exhausted" when a sampling planner ran out of budget although one does
(:attr:`srah_ompl.base.planner.Planner.exhausted`).

The engine computes in raster units (cells); what it records is in the world's map units
(metres for a ROS map): the executed ``path``, ``distance``, ``risk_integral`` and
``min_clearance``; events are cell indices (row, col). The risk metrics use phi at the
planner's scale (its robot radius and risk cell, :class:`srah_ompl.base.risk.RiskModel`):
the paper's phi for a point robot with one-cell risk cells, whatever risk model the planner
itself minimises, so that every planner of a trial is measured alike.

For planners whose plans are chains of grid moves (every grid planner of the registry), a
point robot with the paper's phi, and the paper's dynamic-obstacle options, the steps
between two plans run in the compiled loop of :mod:`srah_ompl.sim.trial_kernel`, which
gives the same results; this module's Python loop is the reference, and runs every other
trial (continuous planners, disc robots, risk at the robot's scale, goal discs, map frames
other than the unit frame, dynamics options the compiled loop does not know).
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

import grid
from srah_ompl.base.clearance import CLEARANCE_CAP, segment_clearance
from srah_ompl.base.footprint import DiscFootprint, GridFootprint
from srah_ompl.base.geometry import Cell, cell_of
from srah_ompl.base.planner import GoalRegion, MapView, Planner
from srah_ompl.base.raster import segment_cost
from srah_ompl.base.risk import RiskModel
from srah_ompl.sim import trial_kernel as tk
from srah_ompl.sim.dynamics import NEIGHBOURHOODS, Dynamics, spawn_discs, spawn_events
from srah_ompl.sim.motion import CellCursor, make_cursor
from srah_ompl.worlds.world import World

__all__ = ["TrialResult", "run_trial", "compiled_supported", "FAILURE_REASONS"]

#: "could not" (no path exists) kept apart from "gave up" (a sampling planner's budget ran
#: out while a path exists), "ran out of time" and "did not adapt".
FAILURE_REASONS = ("no_path_start", "no_path_replan", "budget_exhausted_start",
                   "budget_exhausted_replan", "blocked", "timeout")


@dataclass
class TrialResult:
    """What one planner did in one trial (docs/design.md, "What a trial records").

    ``risk_exposure`` sums phi over the cells occupied at t = 0..steps; ``risk_integral`` is
    the integral of phi along the executed path (exact over the raster, phi as it was when
    each step was taken); ``min_clearance`` the smallest distance from the executed path to a
    cell blocked at that time, capped at CLEARANCE_CAP risk cells. ``distance``,
    ``risk_integral`` and ``min_clearance`` are in map units.
    """

    success: bool
    failure: str | None
    steps: int
    distance: float
    plan_time_ms: float
    replans: int
    plans: int
    expanded: int
    risk_exposure: float
    risk_integral: float = 0.0
    min_clearance: float = CLEARANCE_CAP
    path: list[list[float]] = field(default_factory=list)
    events: list[list[int]] = field(default_factory=list)
    replan_steps: list[int] = field(default_factory=list)


class _Robot:
    """The disc robot's view of the map for the engine's own checks (the next step's
    stretch): grid agents test the cells of their configuration map, continuous agents the
    swept disc; both kept current with the map's changes. Built when first needed."""

    def __init__(self, blocked, radius: float) -> None:
        self.blocked, self.radius = blocked, radius
        self._grid: GridFootprint | None = None
        self._disc: DiscFootprint | None = None

    def grid_map(self):
        if self._grid is None:
            self._grid = GridFootprint(self.blocked, self.radius)
        return self._grid.blocked

    def valid(self, blocked, p, q) -> bool:
        if self._disc is None:
            self._disc = DiscFootprint(self.blocked, self.radius)
        return self._disc.segment_valid(p, q)

    def apply_changes(self, cells) -> None:
        for fp in (self._grid, self._disc):
            if fp is not None:
                fp.apply_changes(self.blocked, cells)


def _timed_path(planner: Planner, view: MapView, pos, goal: GoalRegion, out: TrialResult):
    """Plan from ``pos``, counting the plan, its time and expansions in ``out``; the
    PlannedPath, or None."""
    t0 = time.perf_counter()
    path = planner.plan(view, pos, goal)
    out.plan_time_ms += (time.perf_counter() - t0) * 1000.0
    out.plans += 1
    if path is not None:
        out.expanded += path.expanded
    return path


def _timed_plan(planner: Planner, view: MapView, pos, goal: GoalRegion, out: TrialResult,
                speed: float | None = None, robot: _Robot | None = None):
    """Plan from ``pos``, counting the plan and its time in ``out``; a cursor, or None."""
    path = _timed_path(planner, view, pos, goal, out)
    if path is None:
        return None
    if robot is None:
        return make_cursor(path, pos, speed)
    return make_cursor(path, pos, speed, robot.valid)


def run_trial(
    world: World, dynamics: Dynamics, planner: Planner, seed: int, t_max: int = 300,
    *, compiled: bool | None = None,
) -> TrialResult:
    """Run one trial of ``planner`` on ``world`` under ``dynamics``; a pure function of its
    inputs except for the measured planning time.

    ``compiled`` chooses the loop: None (default) the compiled one of
    :mod:`srah_ompl.sim.trial_kernel` whenever it models the trial (:func:`compiled_supported`,
    and every plan a chain of grid moves), else this Python loop, the reference; False
    always the reference; True the compiled one, or ValueError where it cannot model the
    trial. Both loops give the same result but for the measured planning time.

    Examples
    --------
    >>> from srah_ompl.worlds.world import random_world
    >>> from srah_ompl.planners.registry import make_planner
    >>> r = run_trial(random_world(15, 0.0, 1), Dynamics(p_dyn=0.0), make_planner("bfs"), 1)
    >>> r.success, r.steps, r.replans
    (True, 28, 0)
    """
    if compiled is not False:
        fixed = _compiled_settings(world, dynamics, planner)
        out = None if fixed is None else _run_compiled(world, dynamics, fixed, planner, seed,
                                                       t_max)
        if out is not None:
            return out
        if compiled:
            raise ValueError(_UNSUPPORTED)
    view = MapView(blocked=world.blocked.copy())
    blocked = view.blocked
    region = world.goal_region
    goal = region.cell
    frame = world.frame
    # phi at the planner's scale (the paper's for a point robot), for the risk metrics
    scale = RiskModel("phi", robot_radius=getattr(planner, "robot_radius", 0.0) or 0.0,
                      risk_cell=getattr(planner, "risk_cell", None))
    phi = scale.full(blocked)
    cap = CLEARANCE_CAP * scale.step
    transient: list[Cell] = []

    radius = float(getattr(planner, "robot_radius", 0.0) or 0.0)
    robot = _Robot(blocked, radius) if radius > 0 else None
    speed = dynamics.speed
    if speed is None and dynamics.physical:  # at the robot's scale: a risk cell per step
        speed = scale.risk_cell

    def apply_events(t: int, cell: Cell, out: TrialResult) -> None:
        changed = []
        for c in transient:
            blocked[c] = False
            changed.append(c)
        transient.clear()
        if dynamics.physical:
            hits = spawn_discs(dynamics, seed, t, blocked, pos, world.goal_raster, radius)
        else:
            hits = spawn_events(dynamics, seed, t, blocked, cell, goal)
        for c in hits:
            blocked[c] = True
            changed.append(c)
            out.events.append([t, c[0], c[1]])
        if not dynamics.persistent:
            transient.extend(hits)
        if changed:
            view.changes.extend(changed)
            scale.update(phi, blocked, changed)
            if robot is not None:
                robot.apply_changes(changed)

    planner.reset(world.blocked.copy(), seed)
    if getattr(planner, "needs_dynamics", False):  # an oracle (an upper bound), not a robot
        planner.attach(dynamics, t_max)
    pos = world.start_raster
    cell = world.start_cell
    out = TrialResult(False, None, 0, 0.0, 0.0, 0, 0, 0, float(phi[cell]),
                      path=[list(frame.to_map(*pos))])
    out.min_clearance = segment_clearance(blocked, pos, pos, cap)
    # A planner that steers its heading (a car) starts from the start pose; replans from
    # where the agent stands take the heading from the planner's own last path.
    first = world.start_pose_raster if getattr(planner, "steers_heading", False) else pos
    cursor = _timed_plan(planner, view, first, region, out, speed, robot)
    if cursor is None:
        out.failure = "budget_exhausted_start" if planner.exhausted else "no_path_start"
        return _in_map_units(out, frame)
    t = 0
    while not region.contains(pos, cell) and out.steps < t_max:
        if dynamics.timing == "before":
            apply_events(t, cell, out)
        grid_cursor = robot is not None and isinstance(cursor, CellCursor)
        if cursor.next_blocked(robot.grid_map() if grid_cursor else blocked):
            if not planner.replans:
                out.failure = "blocked"
                return _in_map_units(out, frame)
            out.replans += 1
            out.replan_steps.append(out.steps)
            cursor = _timed_plan(planner, view, pos, region, out, speed, robot)
            if cursor is None:
                out.failure = "budget_exhausted_replan" if planner.exhausted else "no_path_replan"
                return _in_map_units(out, frame)
        stretch = cursor.advance()
        pos = stretch[-1]
        cell = cell_of(pos[0], pos[1], blocked.shape[1], blocked.shape[0])
        out.steps += 1
        for p, q in zip(stretch, stretch[1:]):
            out.distance += math.hypot(q[0] - p[0], q[1] - p[1])
            out.risk_integral += segment_cost(phi, p, q)
            out.min_clearance = min(out.min_clearance, segment_clearance(blocked, p, q, cap))
        out.path.append([round(v, 9) for v in frame.to_map(*pos)])
        out.risk_exposure += float(phi[cell])
        reached = region.contains(pos, cell)
        if dynamics.timing == "after" and not reached:
            apply_events(t, cell, out)
        t += 1
    out.success = region.contains(pos, cell)
    if not out.success:
        out.failure = "timeout"
    return _in_map_units(out, frame)


def _in_map_units(out: TrialResult, frame) -> TrialResult:
    """The result's lengths (computed in cells) in map units; as they are on a unit frame."""
    if not frame.is_unit:
        k = frame.resolution
        out.distance *= k
        out.risk_integral *= k
        out.min_clearance *= k
    return out


#: The compiled loop's (ist, fst) templates of a dynamics (:func:`trial_kernel.settings`).
_Templates = tuple[np.ndarray, np.ndarray]


def compiled_supported(world: World, dynamics: Dynamics, planner: Planner) -> bool:
    """Whether the compiled loop models this trial: a point robot with the paper's phi whose
    planner moves on grid cells (:attr:`Planner.grid_moves`) on a unit-frame map with a goal
    cell, under a
    :class:`Dynamics` whose every option is one of the five it knows (any other option at
    its default)."""
    return _compiled_settings(world, dynamics, planner) is not None


def _compiled_settings(world: World, dynamics: Dynamics,
                       planner: Planner) -> _Templates | None:
    """The compiled loop's fixed settings of ``dynamics`` (:func:`_settings_of`) when it
    models this trial (:func:`compiled_supported`), else None."""
    if (getattr(planner, "grid_moves", False) and world.goal_radius is None
            and world.frame.is_unit and _paper_scale(planner)):
        return _settings_of(dynamics)
    return None


def _paper_scale(planner: Planner) -> bool:
    """Whether the planner's robot sees the map and the paper's phi as a point robot does:
    a disc of radius < 0.5 cells blocks no more cell centres than a point, and risk cells
    of one cell are the paper's (the compiled loop knows neither a larger disc's
    configuration map nor larger risk cells)."""
    radius = float(getattr(planner, "robot_radius", 0.0) or 0.0)
    return radius < 0.5 and _unit_step(radius, getattr(planner, "risk_cell", None))


@lru_cache(maxsize=256)
def _unit_step(radius: float, risk_cell: float | None) -> bool:
    """Whether phi at this robot's scale has risk cells of one cell (checked once per
    distinct robot)."""
    return RiskModel("phi", robot_radius=radius, risk_cell=risk_cell).step == 1


def _settings_of(dynamics: Dynamics) -> _Templates | None:
    """The compiled loop's templates (ist, fst) of :func:`trial_kernel.settings` for
    ``dynamics``, or None when one of its options is not one the compiled loop models.

    Made once per distinct value: the dynamics object of the last lookups is recognised by
    its identity (a block of trials passes the same one), any other by its value."""
    kept = _BY_ID.get(id(dynamics))
    if kept is not None and kept[0] is dynamics:
        return kept[1]
    try:
        fixed = _SETTINGS[dynamics]
    except KeyError:
        fixed = _SETTINGS[dynamics] = _new_settings(dynamics)
    except TypeError:  # an unhashable option: not one of ours
        return None
    if len(_SETTINGS) > 1024:
        _SETTINGS.clear()
    if len(_BY_ID) > 64:
        _BY_ID.clear()
    _BY_ID[id(dynamics)] = (dynamics, fixed)  # the object kept alive: its id stays its own
    return fixed


def _new_settings(dynamics: Dynamics) -> _Templates | None:
    known = type(dynamics) is Dynamics and dynamics == Dynamics(
        p_dyn=dynamics.p_dyn, neighbourhood=dynamics.neighbourhood,
        persistent=dynamics.persistent, goal_exempt=dynamics.goal_exempt,
        timing=dynamics.timing)
    if not known:
        return None
    return tk.settings(float(dynamics.p_dyn), NEIGHBOURHOODS[dynamics.neighbourhood],
                       bool(dynamics.persistent), bool(dynamics.goal_exempt),
                       dynamics.timing == "before", _TABLE, _SQRT2)


_SETTINGS: dict[Dynamics, _Templates | None] = {}
_BY_ID: dict[int, tuple[Dynamics, _Templates | None]] = {}


_UNSUPPORTED = ("the compiled trial loop models point robots with the paper's phi whose plans "
                "are chains of grid moves, on unit-frame maps with a goal cell, under the "
                "dynamic-obstacle options "
                "p_dyn, neighbourhood, persistent, goal_exempt and timing only")
_TABLE = grid.risk_table()  # the paper's phi, for the risk-exposure metric
_SQRT2 = math.hypot(1.0, 1.0)  # the length of a diagonal move, as the reference sums it
_HALF = 1 << 63
_MASK = (1 << 64) - 1
#: Rows of the first event buffer (the change log and the executed points get more); a full
#: buffer is doubled (:data:`srah_ompl.sim.trial_kernel.GROW`).
_FIRST_ROWS = 256
#: A row (row, col) of the change log read as one record, so that ``tolist`` gives the
#: (row, col) tuples of :attr:`MapView.changes` at once.
_CELL = np.dtype([("row", np.int64), ("col", np.int64)])
#: The state slots of ``ist`` and the metrics of ``fst`` (read back, the settings not).
_STATE, _METRICS = tk.I_TRANSIENT + 1, tk.F_MIN_CLEARANCE + 1
assert (tk.I_T, tk.I_STEPS, tk.I_ROW, tk.I_COL, tk.I_CHANGES, _STATE) == (0, 1, 2, 3, 7, 9)


class _Scratch(threading.local):
    """The compiled loop's buffers, kept from trial to trial (per thread: a Dask worker
    may run trials in several); what a trial records is copied out of them."""

    def __init__(self) -> None:
        self.buffers: dict[int, tuple[np.ndarray, ...]] = {}
        self.phi = np.empty((0, 0))


_SCRATCH = _Scratch()


def _buffers(t_max: int) -> tuple[np.ndarray, ...]:
    """(events, changes, points, replan_steps, the change log as records) for a trial of
    ``t_max`` steps: those of the last such trial (grown as it needed), or new ones of the
    first sizes."""
    kept = _SCRATCH.buffers.get(t_max)
    if kept is not None:
        return kept
    if len(_SCRATCH.buffers) > 16:
        _SCRATCH.buffers.clear()
    rows = _FIRST_ROWS
    points = np.empty((min(t_max, 4 * rows - 1) + 1, 2), dtype=np.float64)
    return _kept(t_max, np.empty((rows, 3), dtype=np.int64),
                 np.empty((2 * rows, 2), dtype=np.int64), points,
                 np.empty(points.shape[0], dtype=np.int64))


def _kept(t_max: int, events, changes, points, replan_steps) -> tuple[np.ndarray, ...]:
    """The buffers of trials of ``t_max`` steps, kept for the next ones."""
    kept = (events, changes, points, replan_steps, changes.view(_CELL).reshape(-1))
    _SCRATCH.buffers[t_max] = kept
    return kept


def _phi_buffer(shape: tuple[int, int]) -> np.ndarray:
    """The array phi of a trial on a map of ``shape`` lives in (overwritten at its start):
    that of the last trial, on a map of the same shape (one kept: a large map's phi is
    large)."""
    phi = _SCRATCH.phi
    if phi.shape != shape:
        phi = _SCRATCH.phi = np.empty(shape)
    return phi


def _grown(a: np.ndarray) -> np.ndarray:
    out = np.empty((2 * a.shape[0],) + a.shape[1:], dtype=a.dtype)
    out[:a.shape[0]] = a
    return out


def _run_compiled(world: World, dynamics: Dynamics, fixed: _Templates, planner: Planner,
                  seed: int, t_max: int) -> TrialResult | None:
    """:func:`run_trial` with the steps between plans in the compiled loop, ``fixed`` the
    templates of :func:`_settings_of`; None when a plan is not a chain of grid moves (the
    caller then runs the reference loop).

    Its planning time is measured as :func:`_timed_path` measures it, inlined here (a
    grid plan on the paper's maps is short beside a Python call)."""
    view = MapView(world.blocked.copy())
    blocked = view.blocked
    region = world.goal_region
    goal_row, goal_col = region.cell
    pos = world.start_raster
    phi = _phi_buffer(blocked.shape)
    ist, fst = fixed[0].copy(), fixed[1].copy()
    tk.start_trial(blocked, phi, ist, fst, pos[0], pos[1], goal_row, goal_col, t_max,
                   bool(planner.replans), ((seed + _HALF) & _MASK) - _HALF, CLEARANCE_CAP)
    planner.reset(world.blocked.copy(), seed)
    if getattr(planner, "needs_dynamics", False):
        planner.attach(dynamics, t_max)
    path = [list(world.frame.to_map(*pos))]
    plan, clock = planner.plan, time.perf_counter
    t0 = clock()
    plan_path = plan(view, pos, region)
    plan_ms = (clock() - t0) * 1000.0
    if plan_path is None:
        metrics = fst.tolist()
        return TrialResult(False, "budget_exhausted_start" if planner.exhausted else
                           "no_path_start", 0, 0.0, plan_ms, 0, 1, 0,
                           metrics[tk.F_RISK_EXPOSURE], 0.0, metrics[tk.F_MIN_CLEARANCE], path)
    plans, expanded = 1, plan_path.expanded
    if plan_path.cells is None:
        return None
    cells = np.ascontiguousarray(plan_path.cells, dtype=np.int64)
    events, changes, points, replan_steps, log = _buffers(t_max)
    run_steps, replan, logged, resume = tk.run_steps, tk.REPLAN, 0, False
    while True:
        code = run_steps(blocked, phi, cells, ist, fst, events, changes, points, replan_steps,
                         resume)
        resume = False  # consumed by the step it resumed, whatever the call returned
        if code == replan:
            _, steps, row, col, _, _, _, n, _ = ist[:_STATE].tolist()
            view.changes.extend(log[logged:n].tolist())  # (row, col) tuples
            logged = n
            here = pos if steps == 0 else (col + 0.5, row + 0.5)
            t0 = clock()
            plan_path = plan(view, here, region)
            plan_ms += (clock() - t0) * 1000.0
            plans += 1
            if plan_path is None:
                failure = "budget_exhausted_replan" if planner.exhausted else "no_path_replan"
                break
            expanded += plan_path.expanded
            if plan_path.cells is None:
                return None
            cells = np.ascontiguousarray(plan_path.cells, dtype=np.int64)
            resume = True
        elif code == tk.GROW:
            events, changes, points, replan_steps, log = _kept(
                t_max, _grown(events), _grown(changes), _grown(points), _grown(replan_steps))
        elif code == tk.JUMP:
            return None
        else:
            failure = "blocked" if code == tk.BLOCKED else None
            break
    return _result(ist, fst, events, points, replan_steps, path, plan_ms, plans, expanded,
                   failure, region.cell)


def _result(ist: np.ndarray, fst: np.ndarray, events: np.ndarray, points: np.ndarray,
            replan_steps: np.ndarray, path: list, plan_ms: float, plans: int, expanded: int,
            failure: str | None, goal: Cell) -> TrialResult:
    """The trial's result from the compiled loop's counts, metrics and records, ``path``
    holding the start point; ``failure`` None for a loop that ran to its end (the goal, or
    a timeout)."""
    state, metrics = ist[:_STATE].tolist(), fst[:_METRICS].tolist()
    steps, replans = state[tk.I_STEPS], state[tk.I_REPLANS]
    success = failure is None and (state[tk.I_ROW], state[tk.I_COL]) == goal
    if failure is None and not success:
        failure = "timeout"
    path += points[1:steps + 1].tolist()
    return TrialResult(success, failure, steps, metrics[tk.F_DISTANCE], plan_ms, replans,
                       plans, expanded, metrics[tk.F_RISK_EXPOSURE],
                       metrics[tk.F_RISK_INTEGRAL], metrics[tk.F_MIN_CLEARANCE], path,
                       events[:state[tk.I_EVENTS]].tolist(), replan_steps[:replans].tolist())
