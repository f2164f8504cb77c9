"""Checks of a scenario against its bounds and against what its values meet at run time.

The loader (:mod:`srah_ompl.experiments.scenario`) calls these so that a scenario it accepts
never fails in a worker: the size of the run (trials x replications x sweep points x
planners) against :mod:`srah_ompl.base.limits`, the number of sweep points before the sweep
is expanded, and each planner's radii and risk scales against every map of the sweep.

Every check raises ValueError with a message that the caller prefixes with the file name.

Examples
--------
>>> sweep_points([("world", "density", [0.1, 0.2]), ("", "t_max", [10, 20, 30])])
6
>>> max_risk({"risk": "phi", "phi_values": [0.5, 2.0]})
2.0
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from grid.dstar_lite import PHI_MAX
from grid.inflation_cost import InflationParams
from grid.shut_in import DEFAULT_P_MAX
from srah_ompl.base.limits import (
    MAX_PLANNERS,
    MAX_REPLICATIONS,
    MAX_SWEEP_POINTS,
    MAX_TOTAL_TRIALS,
    check_count,
    shown,
)
from srah_ompl.planners.registry import PLANNERS, resolve

__all__ = ["MAX_RISK", "sweep_points", "check_sweep", "check_replications", "check_run_size",
           "max_risk", "check_planner_on_map", "check_goal_radius"]

#: The largest risk (times its weight) a planner may give a cell: a move costs
#: length x (1 + risk), so a path over a whole map of MAX_MAP_PIXELS cells stays far inside
#: the float range and the exact integer keys of D* Lite.
MAX_RISK = 1e6


def sweep_points(axes: Iterable[tuple[str, str, Sequence]]) -> int:
    """The number of points of a sweep: the product of the lengths of its value lists."""
    return math.prod(len(values) for _, _, values in axes)


def check_sweep(axes: Sequence[tuple[str, str, Sequence]]) -> None:
    """Refuse a sweep of more than MAX_SWEEP_POINTS points, before it is expanded."""
    n = sweep_points(axes)
    if n > MAX_SWEEP_POINTS:
        lists = " x ".join(f"{len(v)} ({key})" for _, key, v in axes if len(v) > 1)
        check_count(f"the sweep's points, {lists}", n, MAX_SWEEP_POINTS,
                    "each point is a world and its trials")


def check_replications(replications: Any) -> None:
    """Refuse more than MAX_REPLICATIONS replication streams (the type is checked before)."""
    check_count("replications", replications, MAX_REPLICATIONS, "one event stream each")


def check_run_size(trials: int, replications: int, points: int, planners: int) -> None:
    """Refuse a run of more than MAX_TOTAL_TRIALS stored rows (or MAX_PLANNERS planners)."""
    check_count("the number of planners", planners, MAX_PLANNERS, "planner entries")
    total = trials * replications * points * planners
    check_count(f"trials x replications x sweep points x planners ({trials} x {replications} "
                f"x {points} x {planners})", total, MAX_TOTAL_TRIALS,
                "one stored row of up to 2 KB each, and about 200 bytes of memory")


def max_risk(entry: Mapping[str, Any]) -> float:
    """The largest risk the planner entry's risk model gives any cell (0 without one)."""
    risk = entry.get("risk", "none")
    if risk == "phi":
        return float(max(entry["phi_values"], default=0.0))
    if risk == "inflation":
        return float(InflationParams().scale_max)
    if risk == "shut-in":
        return float(entry["shut_in_scale"]) * -math.log1p(-DEFAULT_P_MAX)
    return 0.0


def _risk_key(entry: Mapping[str, Any]) -> str:
    """The key that sets the scale of the entry's risk model, for messages."""
    return {"phi": "phi_values", "shut-in": "shut_in_scale"}.get(entry.get("risk"), "risk")


def check_planner_on_map(entry: Mapping[str, Any], shape: tuple[int, int],
                         resolution: float) -> None:
    """Refuse radii and risk scales of a planner entry that a map of ``shape`` cells of
    ``resolution`` map units could not take at run time."""
    entry = resolve(entry)
    h, w = shape
    extent = max(h, w) * resolution
    r = entry.get("robot_radius", 0.0)
    if r > extent:
        raise ValueError(f"robot_radius = {shown(r)} is larger than the map "
                         f"({h} x {w} cells, {extent:g} map units across): the disc fits nowhere")
    risk = max_risk(entry)
    weight = entry.get("risk_weight", 1.0) if PLANNERS[entry["name"]].continuous else 1.0
    if not risk * weight <= MAX_RISK:
        what = "risk_weight" if risk <= MAX_RISK else _risk_key(entry)
        raise ValueError(f"{what} gives a cell the risk {risk:.3g}"
                         + (f" (times risk_weight {weight:g})" if weight != 1.0 else "")
                         + f": at most {MAX_RISK:g}, so that path costs stay finite")
    if entry.get("weight", 1.0) > MAX_RISK:
        raise ValueError(f"weight = {shown(entry['weight'])} is too large: at most {MAX_RISK:g}, "
                         "so that path costs stay finite")
    if PLANNERS[entry["name"]].family == "dstar" and risk > PHI_MAX:
        raise ValueError(f"{_risk_key(entry)}: D* Lite takes a risk of at most {PHI_MAX:g} per cell (its "
                         f"exact integer keys), but the risk model reaches {risk:.3g}")


def check_goal_radius(goal_radius: float | None, shape: tuple[int, int], resolution: float,
                      start: tuple[float, float] | None = None,
                      goal: tuple[float, float] | None = None) -> None:
    """Refuse a goal disc that holds the whole map, or the start (points in map units)."""
    if goal_radius is None:
        return
    h, w = shape
    diagonal = math.hypot(h, w) * resolution
    if goal_radius >= diagonal:
        raise ValueError(f"goal_radius = {shown(goal_radius)} covers the whole map ({h} x {w} "
                         f"cells, {diagonal:g} map units across the diagonal), so every start "
                         "is in the goal region")
    if start is not None and goal is not None and math.dist(start, goal) <= goal_radius:
        raise ValueError(f"goal_radius = {goal_radius:g} puts the start {list(start)} inside "
                         f"the goal region around {list(goal)}")
