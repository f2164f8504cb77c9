"""The trial engine: time, dynamic-obstacle events, the replan trigger, movement and metrics.

One loop runs every planner, grid or continuous. Per time step t (docs/design.md, "The trial
loop"):

1. with ``timing="before"`` (default), events: free cells around the agent's cell become
   blocked where u(seed, t, cell) < p_dyn (transient ones from the previous phase vanish);
2. if the stretch of the current plan that the next step covers is blocked, a replanning
   planner replans from where the agent stands (one replan), a non-replanning one fails;
3. the agent moves one step (one grid move, or 1.0 unit of arc length along continuous
   waypoints, less on the last step); with ``timing="after"`` the events come now, around
   the cell just entered; t += 1.

A trial succeeds when the agent enters the world's goal region within ``t_max`` steps: the
goal cell (the paper's reading, and always for grid agents), or for a continuous agent with a
``goal_radius`` the disc around the goal point. A plan that fails is "no path" when no path
exists and "budget exhausted" when a sampling planner ran out of budget although one does
(:attr:`srah_ompl.base.planner.Planner.exhausted`).

The engine computes in raster units (cells); the executed ``path`` it records is in the
world's map frame (metres for a ROS map), events are cell indices (row, col).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import grid
from srah_ompl.base.clearance import CLEARANCE_CAP, segment_clearance
from srah_ompl.base.geometry import Cell, cell_of
from srah_ompl.base.planner import GoalRegion, MapView, Planner
from srah_ompl.base.raster import segment_cost
from srah_ompl.sim.dynamics import Dynamics, spawn_events
from srah_ompl.sim.motion import make_cursor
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
    cell blocked at that time, capped at CLEARANCE_CAP.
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


def _timed_plan(planner: Planner, view: MapView, pos, goal: GoalRegion, out: TrialResult):
    """Plan from ``pos``, counting the plan and its time in ``out``; a cursor, or None."""
    t0 = time.perf_counter()
    path = planner.plan(view, pos, goal)
    out.plan_time_ms += (time.perf_counter() - t0) * 1000.0
    out.plans += 1
    if path is None:
        return None
    out.expanded += path.expanded
    return make_cursor(path, pos)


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
    table = grid.risk_table()
    phi = grid.phi(blocked, table=table)  # the paper's phi, for the risk-exposure metric
    transient: list[Cell] = []

    def apply_events(t: int, cell: Cell, out: TrialResult) -> None:
        changed = []
        for c in transient:
            blocked[c] = False
            changed.append(c)
        transient.clear()
        hits = spawn_events(dynamics, seed, t, blocked, cell, goal)
        for c in hits:
            blocked[c] = True
            changed.append(c)
            out.events.append([t, c[0], c[1]])
        if not dynamics.persistent:
            transient.extend(hits)
        if changed:
            view.changes.extend(changed)
            grid.update_phi(phi, blocked, changed, table=table)

    planner.reset(world.blocked.copy(), seed)
    if getattr(planner, "needs_dynamics", False):  # an oracle (an upper bound), not a robot
        planner.attach(dynamics, t_max)
    pos = world.start_raster
    cell = world.start_cell
    out = TrialResult(False, None, 0, 0.0, 0.0, 0, 0, 0, float(phi[cell]),
                      path=[list(frame.to_map(*pos))])
    out.min_clearance = segment_clearance(blocked, pos, pos)
    # A planner that steers its heading (a car) starts from the start pose; replans from
    # where the agent stands take the heading from the planner's own last path.
    first = world.start_pose_raster if getattr(planner, "steers_heading", False) else pos
    cursor = _timed_plan(planner, view, first, region, out)
    if cursor is None:
        out.failure = "budget_exhausted_start" if planner.exhausted else "no_path_start"
        return out
    t = 0
    while not region.contains(pos, cell) and out.steps < t_max:
        if dynamics.timing == "before":
            apply_events(t, cell, out)
        if cursor.next_blocked(blocked):
            if not planner.replans:
                out.failure = "blocked"
                return out
            out.replans += 1
            out.replan_steps.append(out.steps)
            cursor = _timed_plan(planner, view, pos, region, out)
            if cursor is None:
                out.failure = "budget_exhausted_replan" if planner.exhausted else "no_path_replan"
                return out
        stretch = cursor.advance()
        pos = stretch[-1]
        cell = cell_of(pos[0], pos[1], blocked.shape[1], blocked.shape[0])
        out.steps += 1
        for p, q in zip(stretch, stretch[1:]):
            out.distance += math.hypot(q[0] - p[0], q[1] - p[1])
            out.risk_integral += segment_cost(phi, p, q)
            out.min_clearance = min(out.min_clearance, segment_clearance(blocked, p, q))
        out.path.append([round(v, 9) for v in frame.to_map(*pos)])
        out.risk_exposure += float(phi[cell])
        reached = region.contains(pos, cell)
        if dynamics.timing == "after" and not reached:
            apply_events(t, cell, out)
        t += 1
    out.success = region.contains(pos, cell)
    if not out.success:
        out.failure = "timeout"
    return out
