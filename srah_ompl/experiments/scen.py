"""Run the problems of a Moving AI ``.scen`` file with a grid planner and score the results.

For the optimal planners on unit costs (``astar``, ``dijkstra``, ``dstar-lite``, and
``bfs``, which is optimal in length only for 4-connected moves) the report gives the largest
``|cost - optimal length|`` over the solved problems: 0 up to rounding when the planner
and the benchmark use the same move model (8-connected, octile, no corner cutting). For the
risk planners (``srah``, ``astar-risk``, ``dstar-lite-srah``, cost ``length x (1 + phi)``) it
gives ``mean_ratio``, the mean of path length / optimal length, and the risk exposure (phi
summed over the path's cells, start and goal included) against that of the A* path, as
``risk_reduction = 1 - sum(risk) / sum(risk of A*)`` over the problems both solved.

Time per query is the planner call alone (``time.perf_counter``), after one untimed warm-up
query; phi is computed once per map, outside the timing, as a static map's phi would be.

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

import argparse
import json
import math
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path as FilePath
from typing import Any

import numpy as np

import grid
from grid.dstar_lite import DStarLite
from srah_ompl.worlds.map_files import MapError, ScenProblem, load_map, load_scen

__all__ = ["run_scen", "scen_command", "add_scen_arguments", "run_scen_args", "SCEN_PLANNERS"]

SRAH_WEIGHT = 1.2

#: planner name -> (kind, uses phi); kind "optimal" reports max_abs_error, "risk" mean_ratio.
SCEN_PLANNERS: dict[str, tuple[str, bool]] = {
    "astar": ("optimal", False),
    "dijkstra": ("optimal", False),
    "bfs": ("optimal", False),
    "dstar-lite": ("optimal", False),
    "srah": ("risk", True),
    "astar-risk": ("risk", True),
    "dstar-lite-srah": ("risk", True),
    "greedy": ("risk", False),
}


def _query(name: str, connectivity: int) -> Callable:
    def q(blocked, phi, start, goal):
        if name == "astar":
            return grid.astar(blocked, start, goal, connectivity=connectivity)
        if name == "dijkstra":
            return grid.dijkstra(blocked, start, goal, connectivity=connectivity)
        if name == "bfs":
            return grid.bfs(blocked, start, goal, connectivity=connectivity)
        if name == "greedy":
            return grid.greedy_best_first(blocked, start, goal, connectivity=connectivity)
        if name == "srah":
            return grid.astar(blocked, start, goal, weight=SRAH_WEIGHT, phi=phi,
                              connectivity=connectivity)
        if name == "astar-risk":
            return grid.astar(blocked, start, goal, phi=phi, connectivity=connectivity)
        if name in ("dstar-lite", "dstar-lite-srah"):
            use = phi if name == "dstar-lite-srah" else None
            return DStarLite(blocked, goal, use, connectivity).plan(start)
        raise ValueError(name)

    return q


def _length(cells: np.ndarray) -> float:
    steps = np.abs(np.diff(cells, axis=0))
    diagonal = (steps[:, 0] == 1) & (steps[:, 1] == 1)
    return float(np.count_nonzero(~diagonal) + math.sqrt(2.0) * np.count_nonzero(diagonal))


def _resolve_map(scen_path: FilePath, problem: ScenProblem) -> FilePath:
    # The file names its map as the benchmark set lays it out ("maps/dao/arena.map"); look
    # for the basename beside the .scen file.
    return scen_path.parent / FilePath(problem.map_name.replace("\\", "/")).name


def run_scen(
    scen_path: str | FilePath,
    map_path: str | FilePath | None = None,
    planner: str = "astar",
    connectivity: int = 8,
    limit: int | None = None,
    seed: int = 0,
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
        One of :data:`SCEN_PLANNERS`.
    connectivity : {4, 8}
        The planner's moves (the benchmark's optimal lengths assume 8).
    limit : int, optional
        Run a sample of this many problems, drawn without replacement from ``seed``
        (``numpy.random.default_rng(seed)``) and run in file order.
    seed : int
        The sample's seed.

    Returns
    -------
    dict
        ``n``, ``solved``, ``max_abs_error`` (optimal planners; None otherwise),
        ``within_tolerance`` (problems whose cost matches the optimum to the file's printed
        precision), ``mean_ratio`` (risk planners), ``risk_exposure``,
        ``astar_risk_exposure`` and ``risk_reduction`` (risk planners), ``median_ms``,
        ``p95_ms``, and ``planner``, ``connectivity``, ``scen``, ``maps``.

    Raises
    ------
    MapError
        For a malformed or missing file, a map whose size differs from the one the
        ``.scen`` file states, or a start or goal on a blocked cell.
    ValueError
        For an unknown planner, a connectivity other than 4 or 8, or a negative limit.
    """
    if planner not in SCEN_PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; one of {', '.join(SCEN_PLANNERS)}")
    if connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")
    scen_path = FilePath(scen_path)
    problems = load_scen(scen_path)
    if limit is not None:
        if limit < 0:
            raise ValueError(f"limit must be >= 0, got {limit}")
        if limit < len(problems):
            rng = np.random.default_rng(seed)
            keep = np.sort(rng.choice(len(problems), size=limit, replace=False))
            problems = [problems[i] for i in keep]
    kind, uses_phi = SCEN_PLANNERS[planner]
    query = _query(planner, connectivity)
    reference = _query("astar", connectivity)

    maps: dict[FilePath, tuple[np.ndarray, np.ndarray]] = {}
    times: list[float] = []
    solved = 0
    within = 0
    max_err = 0.0
    ratios: list[float] = []
    risk_sum = 0.0
    ref_risk_sum = 0.0
    warmed = False
    for p in problems:
        mpath = FilePath(map_path) if map_path is not None else _resolve_map(scen_path, p)
        if mpath not in maps:
            blocked = load_map(mpath)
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
            query(blocked, phi, p.start, p.goal)
            reference(blocked, phi, p.start, p.goal)
            warmed = True
        t0 = time.perf_counter()
        plan = query(blocked, phi, p.start, p.goal)
        times.append((time.perf_counter() - t0) * 1000.0)
        if not plan.found:
            continue
        solved += 1
        if kind == "optimal":
            err = abs(plan.cost - p.optimal)
            max_err = max(max_err, err)
            within += err <= p.tolerance
        else:
            length = _length(plan.cells)
            if p.optimal > 0:
                ratios.append(length / p.optimal)
            elif length == 0:
                ratios.append(1.0)
            ref = reference(blocked, phi, p.start, p.goal)
            if ref.found:
                risk_sum += float(phi[plan.cells[:, 0], plan.cells[:, 1]].sum())
                ref_risk_sum += float(phi[ref.cells[:, 0], ref.cells[:, 1]].sum())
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
        "max_abs_error": max_err if kind == "optimal" and solved else None,
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "risk_exposure": risk_sum if kind == "risk" else None,
        "astar_risk_exposure": ref_risk_sum if kind == "risk" else None,
        "risk_reduction": reduction,
        "median_ms": statistics.median(times) if times else None,
        "p95_ms": p95,
    }


JSON_KEYS = ("n", "solved", "max_abs_error", "mean_ratio", "median_ms", "p95_ms")


def add_scen_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the arguments of ``srah scen`` to a parser (or subparser)."""
    add = parser.add_argument
    add("scen", metavar="FILE.scen", help="a Moving AI .scen file (version 1)")
    add("--map", metavar="FILE.map", help="the map (default: the one the .scen names, beside it)")
    add("--planner", default="astar", help=f"one of {', '.join(SCEN_PLANNERS)} (default astar)")
    add("--connectivity", type=int, choices=(4, 8), default=8, help="moves (default 8)")
    add("--limit", type=int, metavar="N", help="a seeded sample of N problems")
    add("--seed", type=int, default=0, help="the sample's seed (default 0)")
    add("--json", action="store_true", help=f"print {', '.join(JSON_KEYS)} as JSON")
    return parser


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def run_scen_args(args: argparse.Namespace, out=None, err=None) -> int:
    """Run ``srah scen`` from parsed arguments; returns the exit code (2 on bad input)."""
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    if args.limit is not None and args.limit < 1:
        print(f"srah: error: --limit must be a positive integer, got {args.limit}", file=err)
        return 2
    try:
        report = run_scen(args.scen, args.map, args.planner, args.connectivity, args.limit, args.seed)
    except (MapError, ValueError) as exc:
        print(f"srah: error: {exc}", file=err)
        return 2
    if args.json:
        print(json.dumps({k: report[k] for k in JSON_KEYS}), file=out)
        return 0
    print(f"{report['scen']}: {report['planner']}, {report['connectivity']}-connected", file=out)
    print(f"  solved {report['solved']} / {report['n']}, matching the optimum to the printed "
          f"precision: {report['within_tolerance']}", file=out)
    if report["max_abs_error"] is not None:
        print(f"  max |cost - optimal| {report['max_abs_error']:.3g}", file=out)
    if report["mean_ratio"] is not None:
        print(f"  mean length / optimal {report['mean_ratio']:.4f}", file=out)
    if report["risk_reduction"] is not None:
        print(f"  risk exposure {report['risk_exposure']:.1f} vs A* {report['astar_risk_exposure']:.1f}"
              f" ({100 * report['risk_reduction']:.1f}% less)", file=out)
    print(f"  time per query: median {_fmt(report['median_ms'], '.3f')} ms, "
          f"p95 {_fmt(report['p95_ms'], '.3f')} ms", file=out)
    return 0


def scen_command(argv: Sequence[str] | None = None) -> int:
    """``srah scen FILE.scen [--map FILE.map] [--planner NAME] [--connectivity 4|8]
    [--limit N] [--seed S] [--json]`` as a standalone entry point; returns the exit code."""
    parser = add_scen_arguments(argparse.ArgumentParser(
        prog="srah scen", description="Run the problems of a Moving AI .scen file."))
    return run_scen_args(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(scen_command())
