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
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from srah_ompl.base.clearance import CLEARANCE_CAP, segment_clearance
from srah_ompl.base.footprint import DiscFootprint, GridFootprint
from srah_ompl.base.geometry import Cell, cell_of
from srah_ompl.base.planner import GoalRegion, MapView, Planner
from srah_ompl.base.raster import segment_cost
from srah_ompl.base.risk import RiskModel
from srah_ompl.sim.dynamics import Dynamics, spawn_discs, spawn_events
from srah_ompl.sim.motion import CellCursor, make_cursor
from srah_ompl.worlds.world import World

__all__ = ["TrialResult", "run_trial", "FAILURE_REASONS"]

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


def _timed_plan(planner: Planner, view: MapView, pos, goal: GoalRegion, out: TrialResult,
                speed: float | None = None, robot: _Robot | None = None):
    """Plan from ``pos``, counting the plan and its time in ``out``; a cursor, or None."""
    t0 = time.perf_counter()
    path = planner.plan(view, pos, goal)
    out.plan_time_ms += (time.perf_counter() - t0) * 1000.0
    out.plans += 1
    if path is None:
        return None
    out.expanded += path.expanded
    if robot is None:
        return make_cursor(path, pos, speed)
    return make_cursor(path, pos, speed, robot.valid)


def run_trial(
    world: World, dynamics: Dynamics, planner: Planner, seed: int, t_max: int = 300
) -> TrialResult:
    """Run one trial of ``planner`` on ``world`` under ``dynamics``; a pure function of its
    inputs except for the measured planning time.

    Examples
    --------
    >>> from srah_ompl.worlds.world import random_world
    >>> from srah_ompl.base.registry import make_planner
    >>> r = run_trial(random_world(15, 0.0, 1), Dynamics(p_dyn=0.0), make_planner("bfs"), 1)
    >>> r.success, r.steps, r.replans
    (True, 28, 0)
    """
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
