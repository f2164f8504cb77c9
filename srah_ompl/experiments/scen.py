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
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

import grid
from srah_ompl.base.geometry import Cell, cell_centre
from srah_ompl.base.planner import MapView, PlannedPath, Planner
from srah_ompl.base.raster import path_cost, path_length
from srah_ompl.planners.registry import (
    PLANNERS,
    check_budget_applies,
    is_continuous,
    make_planner,
    objective_of,
    resolve,
)
from srah_ompl.worlds.map_files import MapError, load_blocked
from srah_ompl.worlds.movingai import ScenProblem, load_scen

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


def _sample(problems: list, limit: int | None, seed: int) -> list:
    """``limit`` of ``problems`` drawn without replacement from ``seed``, in file order."""
    if limit is None:
        return problems
    if limit < 0:
        raise ValueError(f"limit must be >= 0, got {limit}")
    if limit >= len(problems):
        return problems
    keep = np.sort(np.random.default_rng(seed).choice(len(problems), size=limit, replace=False))
    return [problems[i] for i in keep]


def _problem_map(maps: dict, scen_path: Path, map_path, p) -> tuple[np.ndarray, np.ndarray]:
    """The blocked map and phi of problem ``p`` (read once per file into ``maps``), checked
    against the problem's size and endpoints."""
    mpath = Path(map_path) if map_path is not None else _resolve_map(scen_path, p)
    if mpath not in maps:
        blocked = load_blocked(mpath)
        maps[mpath] = (blocked, grid.phi(blocked))
    blocked, phi = maps[mpath]
    if blocked.shape != (p.height, p.width):
        raise MapError(f"{scen_path}:{p.line}: the problem is for a {p.width} x {p.height} map, "
                       f"{mpath} is {blocked.shape[1]} x {blocked.shape[0]}")
    for what, cell in (("start", p.start), ("goal", p.goal)):
        if blocked[cell]:
            raise MapError(f"{scen_path}:{p.line}: {what} cell {cell} is blocked on {mpath}")
    return blocked, phi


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
        ``cost``, ``length``, ``ms``, and those the totals are computed from: ``error``,
        ``within_tolerance``, ``ratio``, ``risk_exposure``, ``astar_risk_exposure``; None
        where they do not apply).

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
            check_budget_applies(planner)
        entry["connectivity"] = connectivity
    impl = make_planner(entry)
    entry = resolve(entry)
    reference = make_planner("astar", connectivity=connectivity)
    scen_path = Path(scen_path)
    problems = load_scen(scen_path)
    if not problems:
        raise MapError(f"{scen_path}: holds no problems (nothing after the version line)")
    problems = _sample(problems, limit, seed)
    kind = _kind(entry)
    compare_optimum = connectivity == 8 or is_continuous(planner)

    maps: dict[Path, tuple[np.ndarray, np.ndarray]] = {}
    warmed = False
    rows: list[dict[str, Any]] = []
    for p in problems:
        blocked, phi = _problem_map(maps, scen_path, map_path, p)
        if not warmed:
            _query(impl, blocked, p.start, p.goal)
            _query(reference, blocked, p.start, p.goal)
            warmed = True
        t0 = time.perf_counter()
        plan = _query(impl, blocked, p.start, p.goal)
        ms = (time.perf_counter() - t0) * 1000.0
        ref = _query(reference, blocked, p.start, p.goal) if plan and kind == "risk" else None
        rows.append(_row(p, plan, ms, kind, phi, ref))
    return {
        "scen": str(scen_path),
        "maps": [str(m) for m in maps],
        "planner": planner,
        "connectivity": connectivity,
        **_totals(rows, kind, compare_optimum),
        "problems": rows,
    }


def _row(p: ScenProblem, plan: PlannedPath | None, ms: float, kind: str, phi: np.ndarray,
         ref: PlannedPath | None) -> dict[str, Any]:
    """One problem's row: what the report lists, and what its totals are computed from."""
    row = {"line": p.line, "start": list(p.start), "goal": list(p.goal), "optimal": p.optimal,
           "solved": plan is not None, "cost": None, "length": None, "ms": ms, "error": None,
           "within_tolerance": False, "ratio": None, "risk_exposure": None,
           "astar_risk_exposure": None}
    if plan is None:
        return row
    length = path_length(_points(plan))
    row.update(cost=float(plan.cost), length=length)
    if kind == "optimal":
        row["error"] = abs(plan.cost - p.optimal)
        row["within_tolerance"] = bool(row["error"] <= p.tolerance)
        return row
    if p.optimal > 0:
        row["ratio"] = length / p.optimal
    elif length == 0:
        row["ratio"] = 1.0
    if ref is not None:
        row.update(risk_exposure=_exposure(phi, plan), astar_risk_exposure=_exposure(phi, ref))
    row["within_tolerance"] = bool(abs(length - p.optimal) <= p.tolerance)
    return row


def _totals(rows: list[dict[str, Any]], kind: str, compare_optimum: bool) -> dict[str, Any]:
    """The report's totals over its rows (see :func:`run_scen`)."""
    solved = [r for r in rows if r["solved"]]
    times = [r["ms"] for r in rows]
    ratios = [r["ratio"] for r in solved if r["ratio"] is not None]
    both = [r for r in solved if r["astar_risk_exposure"] is not None]
    risk = sum(r["risk_exposure"] for r in both)
    ref_risk = sum(r["astar_risk_exposure"] for r in both)
    optimal = kind == "optimal"
    return {
        "n": len(rows),
        "solved": len(solved),
        "within_tolerance": sum(r["within_tolerance"] for r in rows),
        "max_abs_error": (max([0.0] + [r["error"] for r in solved])
                          if optimal and solved and compare_optimum else None),
        "optima_comparable": compare_optimum,
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "risk_exposure": risk if not optimal else None,
        "astar_risk_exposure": ref_risk if not optimal else None,
        "risk_reduction": 1.0 - risk / ref_risk if not optimal and ref_risk > 0 else None,
        "median_ms": statistics.median(times) if times else None,
        # the nearest-rank p95 (the smallest time with at least 95% of the times at or below)
        "p95_ms": float(np.percentile(times, 95, method="inverted_cdf")) if times else None,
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
