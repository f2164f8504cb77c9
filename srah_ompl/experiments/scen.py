"""Run the problems of a Moving AI ``.scen`` file with any planner and score the results.

For the optimal planners on unit costs (``astar``, ``dijkstra``, ``dstar-lite``, and
``bfs``, which is optimal in length only for 4-connected moves) the report gives the largest
``|cost - optimal length|`` over the solved problems: 0 up to rounding when the planner
and the benchmark use the same move model (8-connected, octile, no corner cutting). For the
risk planners (``srah``, ``astar-risk``, ``dstar-lite-srah``, cost ``length x (1 + phi)``) it
gives ``mean_ratio``, the mean of path length / optimal length, and the risk exposure (phi
summed over the path's cells, start and goal included) against that of the A* path, as
``risk_reduction = 1 - sum(risk) / sum(risk of A*)`` over the problems both solved.

A continuous (OMPL) planner plans from the start cell's centre to the goal cell's centre and
its length and risk are those of its polyline (risk: the integral of phi along it, against
that of the A* path through the cell centres).

The optima in ``.scen`` files are for 8-connected moves; with ``connectivity=4`` the report
leaves ``max_abs_error`` out (``optima_comparable`` is False) instead of reporting the
difference between two move models as an error.

Time per query is the planner's ``plan`` call on a fresh trial (``time.perf_counter``),
after one untimed warm-up query: it includes computing phi, as in a trial.

Examples
--------
>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> with open(os.path.join(d, "m.map"), "w") as f:
...     _ = f.write("type octile\\nheight 2\\nwidth 3\\nmap\\n...\\n...\\n")
>>> with open(os.path.join(d, "m.scen"), "w") as f:
...     _ = f.write("version 1\\n0\\tm.map\\t3\\t2\\t0\\t0\\t2\\t1\\t2.41421356\\n")
>>> r = run_scen(os.path.join(d, "m.scen"))
>>> r["n"], r["solved"], r["max_abs_error"] < 1e-6
(1, 1, True)
"""

from __future__ import annotations

import csv
import math
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

import grid
from srah_ompl.base.geometry import Cell, cell_centre
from srah_ompl.base.planner import MapView, PlannedPath, Planner
from srah_ompl.base.raster import path_cost, path_length
from srah_ompl.base.registry import (
    PLANNERS,
    is_continuous,
    make_planner,
    objective_of,
    resolve,
)
from srah_ompl.worlds.map_files import MapError, ScenProblem, load_blocked, load_scen

__all__ = ["run_scen", "write_per_problem", "JSON_KEYS"]


def _kind(entry: dict[str, Any]) -> str:
    """"optimal" (report the error against the file's optimum) or "risk" (length ratio)."""
    optimal = PLANNERS[entry["name"]].optimal and objective_of(entry) == "length"
    return "optimal" if optimal else "risk"


def _query(planner: Planner, blocked: np.ndarray, start: Cell, goal: Cell) -> PlannedPath | None:
    planner.reset(blocked, 0)
    return planner.plan(MapView(blocked=blocked), cell_centre(start), goal)


def _points(path: PlannedPath) -> np.ndarray:
    return path.points if path.is_continuous else path.cells[:, ::-1] + 0.5


def _resolve_map(scen_path: Path, problem: ScenProblem) -> Path:
    # The file names its map as the benchmark set lays it out ("maps/dao/arena.map"); look
    # for the basename beside the .scen file.
    return scen_path.parent / Path(problem.map_name.replace("\\", "/")).name


def run_scen(
    scen_path: str | Path,
    map_path: str | Path | None = None,
    planner: str = "astar",
    connectivity: int = 8,
    limit: int | None = None,
    seed: int = 0,
    budget: int | float | str | None = None,
) -> dict[str, Any]:
    """Run the problems of a ``.scen`` file and report how the planner did.

    Parameters
    ----------
    scen_path : str or Path
        The Moving AI ``.scen`` file (version 1).
    map_path : str or Path, optional
        The map for every problem; by default the basename of each problem's map name,
        looked up in the ``.scen`` file's folder.
    planner : str
        Any planner of the registry; OMPL planners plan between the cell centres.
    connectivity : {4, 8}
        The grid planner's moves (the benchmark's optimal lengths assume 8: with 4 the
        errors against them are not reported).
    limit : int, optional
        Run a sample of this many problems, drawn without replacement from ``seed``
        (``numpy.random.default_rng(seed)``) and run in file order.
    seed : int
        The sample's seed, and the OMPL planners' seed.
    budget : int, float or str, optional
        OMPL planners' budget per problem (default: the registry's).

    Returns
    -------
    dict
        ``n``, ``solved``, ``max_abs_error`` (optimal planners; None otherwise),
        ``within_tolerance`` (problems whose cost matches the optimum to the file's printed
        precision), ``mean_ratio`` (risk planners), ``risk_exposure``,
        ``astar_risk_exposure`` and ``risk_reduction`` (risk planners), ``median_ms``,
        ``p95_ms``, ``planner``, ``connectivity``, ``scen``, ``maps``, and ``problems``:
        one dict per problem (``line``, ``start``, ``goal``, ``optimal``, ``solved``,
        ``cost``, ``length``, ``ms``).

    Raises
    ------
    MapError
        For a malformed or missing file, a map whose size differs from the one the
        ``.scen`` file states, or a start or goal on a blocked cell.
    ValueError
        For an unknown planner, a connectivity other than 4 or 8, or a negative limit.
    """
    entry: dict[str, Any] = {"name": planner}
    if is_continuous(planner):
        if budget is not None:
            entry["budget"] = budget
    else:
        if budget is not None:
            raise ValueError(f"budget applies to OMPL planners only, not to {planner!r}")
        entry["connectivity"] = connectivity
    impl = make_planner(entry)
    entry = resolve(entry)
    reference = make_planner("astar", connectivity=connectivity)
    scen_path = Path(scen_path)
    problems = load_scen(scen_path)
    if not problems:
        raise MapError(f"{scen_path}: holds no problems (nothing after the version line)")
    if limit is not None:
        if limit < 0:
            raise ValueError(f"limit must be >= 0, got {limit}")
        if limit < len(problems):
            rng = np.random.default_rng(seed)
            keep = np.sort(rng.choice(len(problems), size=limit, replace=False))
            problems = [problems[i] for i in keep]
    kind = _kind(entry)
    compare_optimum = connectivity == 8 or is_continuous(planner)

    maps: dict[Path, tuple[np.ndarray, np.ndarray]] = {}
    times: list[float] = []
    solved = 0
    within = 0
    max_err = 0.0
    ratios: list[float] = []
    risk_sum = 0.0
    ref_risk_sum = 0.0
    warmed = False
    rows: list[dict[str, Any]] = []
    for p in problems:
        mpath = Path(map_path) if map_path is not None else _resolve_map(scen_path, p)
        if mpath not in maps:
            blocked = load_blocked(mpath)
            maps[mpath] = (blocked, grid.phi(blocked))
        blocked, phi = maps[mpath]
        if blocked.shape != (p.height, p.width):
            raise MapError(
                f"{scen_path}:{p.line}: the problem is for a {p.width} x {p.height} map, "
                f"{mpath} is {blocked.shape[1]} x {blocked.shape[0]}"
            )
        for what, cell in (("start", p.start), ("goal", p.goal)):
            if blocked[cell]:
                raise MapError(f"{scen_path}:{p.line}: {what} cell {cell} is blocked on {mpath}")
        if not warmed:
            _query(impl, blocked, p.start, p.goal)
            _query(reference, blocked, p.start, p.goal)
            warmed = True
        t0 = time.perf_counter()
        plan = _query(impl, blocked, p.start, p.goal)
        ms = (time.perf_counter() - t0) * 1000.0
        times.append(ms)
        row = {"line": p.line, "start": list(p.start), "goal": list(p.goal),
               "optimal": p.optimal, "solved": plan is not None, "cost": None, "length": None,
               "ms": ms}
        rows.append(row)
        if plan is None:
            continue
        solved += 1
        length = path_length(_points(plan))
        row.update(cost=float(plan.cost), length=length)
        if kind == "optimal":
            err = abs(plan.cost - p.optimal)
            max_err = max(max_err, err)
            within += err <= p.tolerance
        else:
            if p.optimal > 0:
                ratios.append(length / p.optimal)
            elif length == 0:
                ratios.append(1.0)
            ref = _query(reference, blocked, p.start, p.goal)
            if ref is not None:
                risk_sum += _exposure(phi, plan)
                ref_risk_sum += _exposure(phi, ref)
            within += abs(length - p.optimal) <= p.tolerance
    sorted_t = sorted(times)
    # p95 by the nearest-rank method
    p95 = sorted_t[max(0, math.ceil(0.95 * len(sorted_t)) - 1)] if times else None
    reduction = None
    if kind == "risk" and ref_risk_sum > 0:
        reduction = 1.0 - risk_sum / ref_risk_sum
    return {
        "scen": str(scen_path),
        "maps": [str(m) for m in maps],
        "planner": planner,
        "connectivity": connectivity,
        "n": len(problems),
        "solved": solved,
        "within_tolerance": within,
        "max_abs_error": max_err if kind == "optimal" and solved and compare_optimum else None,
        "optima_comparable": compare_optimum,
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "risk_exposure": risk_sum if kind == "risk" else None,
        "astar_risk_exposure": ref_risk_sum if kind == "risk" else None,
        "risk_reduction": reduction,
        "median_ms": statistics.median(times) if times else None,
        "p95_ms": p95,
        "problems": rows,
    }


def _exposure(phi: np.ndarray, path: PlannedPath) -> float:
    """phi summed over a grid path's cells, or integrated along a continuous one."""
    if path.is_continuous:
        return path_cost(phi, path.points)
    return float(phi[path.cells[:, 0], path.cells[:, 1]].sum())


def write_per_problem(report: dict[str, Any], path: str | Path) -> Path:
    """Write a report's per-problem rows as CSV; returns the path."""
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=("line", "start_row", "start_col", "goal_row",
                                               "goal_col", "optimal", "solved", "cost",
                                               "length", "ms"))
        writer.writeheader()
        for r in report["problems"]:
            writer.writerow({"line": r["line"], "start_row": r["start"][0],
                             "start_col": r["start"][1], "goal_row": r["goal"][0],
                             "goal_col": r["goal"][1], "optimal": r["optimal"],
                             "solved": int(r["solved"]), "cost": r["cost"],
                             "length": r["length"], "ms": r["ms"]})
    return path


JSON_KEYS = ("n", "solved", "max_abs_error", "mean_ratio", "median_ms", "p95_ms")
