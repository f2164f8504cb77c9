"""Benchmark: risk-aware Hybrid A* against OMPL's car-like RRT* (Dubins, Reeds-Shepp) on a ROS map.

For a fixed list of start and goal poses on the map, every planner plans every query once
through :func:`srah_ompl.api.plan` (the same measurement of J, in map units, for all); the
planners are called in turn for each query (alternated, so that a change of machine load
falls on all of them), the first call of each one beforehand to compile or load its code.
Hybrid A* runs also with ``simplify=True`` (its shortcut along Dubins or Reeds-Shepp curves,
inside the timed call). Reported: per planner the queries solved, the median J and planning
time, and the medians of the per-query ratios J / J(hybrid-astar) and time /
time(hybrid-astar) over the queries both solved, all from this one run, with the machine
that ran it.

Usage::

    python benchmarks/bench_car.py --map PATH/TO/turtlebot3_world/map.yaml [--budget 1500]
        [--save benchmarks/results/car.json]
    python benchmarks/bench_car.py --readme benchmarks/results/car.json README.md

The README's ``car`` block is the committed run, rendered by ``--readme``; a test checks
that the two agree.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
for folder in (os.path.join(HERE, ".."), HERE):
    if folder not in sys.path:
        sys.path.insert(0, folder)

from machine import describe  # noqa: E402
from readme_block import output_options, save_report, write_readme_block  # noqa: E402
from srah_ompl.api import plan  # noqa: E402
from srah_ompl.worlds.map_files import load_map  # noqa: E402

#: Start and goal poses on the TurtleBot3 world (metres, radians).
QUERIES = (
    ((-2.0, -0.5, 0.0), (1.8, 0.5, 1.57)),
    ((-1.8, 0.6, 0.0), (1.8, -0.6, 0.0)),
    ((0.0, -2.0, 1.57), (0.0, 2.0, 1.57)),
    ((-1.5, -1.5, 0.78), (1.5, 1.5, 0.78)),
    ((1.6, -1.6, 3.14), (-1.6, 1.6, 1.57)),
    ((-0.6, -1.8, 1.57), (0.6, 1.8, -1.57)),
)
BASE = "hybrid-astar-dubins"
BLOCK = "car"
RESULTS = os.path.join(HERE, "results", "car.json")


def planners(budget: int) -> dict[str, dict]:
    car = {"turning_radius": 0.5, "robot_radius": 0.2, "goal_radius": 0.1,
           "goal_yaw_tolerance": 0.2}
    return {
        BASE: {"planner": "hybrid-astar", "motion": "dubins", **car},
        "hybrid-astar-reeds-shepp": {"planner": "hybrid-astar", "motion": "reeds-shepp", **car},
        "hybrid-astar-dubins-simplified": {"planner": "hybrid-astar", "motion": "dubins",
                                           "simplify": True, **car},
        "hybrid-astar-reeds-shepp-simplified": {"planner": "hybrid-astar",
                                                "motion": "reeds-shepp", "simplify": True,
                                                **car},
        "rrtstar-risk-dubins": {"planner": "rrtstar", "motion": "dubins", "budget": budget, **car},
        "rrtstar-risk-reeds-shepp": {"planner": "rrtstar", "motion": "reeds-shepp",
                                     "budget": budget, **car},
    }


def readme_block(report: dict) -> str:
    """The README block: per planner the queries solved, the medians of J and planning time,
    and the median ratios to the base planner on the queries both solved."""
    lines = [f"Measured on {report['machine']} by `python benchmarks/bench_car.py --map "
             ".../turtlebot3_world/map.yaml` ("
             f"{len(report['queries'])} start and goal poses on the TurtleBot3 world; turning "
             "radius 0.5 m, robot radius 0.2 m, goal within 0.1 m and 0.2 rad; RRT* "
             f"{report['budget']} iterations; the planners alternated query by query, wall "
             "time, the machine being shared):", "",
             f"| planner | solved | median J (m) | median plan ms | J / J(`{report['base']}`) "
             f"| time / time(`{report['base']}`) |", "|---|---|---|---|---|---|"]
    for name, r in report["planners"].items():
        solved = [j for j in r["J"] if j is not None]
        med_j = f"{statistics.median(solved):.3f}" if solved else "-"
        lines.append(f"| `{name}` | {len(solved)}/{len(r['J'])} | {med_j} | "
                     f"{statistics.median(r['ms']):.1f} | {r['J_ratio']:.3f} | "
                     f"{r['time_ratio']:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", help="the TurtleBot3 world's map.yaml")
    ap.add_argument("--budget", type=int, default=1500, help="RRT* iterations per plan")
    output_options(ap)
    args = ap.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, readme_block, "bench_car")
    if not args.map:
        ap.error("--map is required (or --readme JSON README)")
    grid_map = load_map(args.map)
    setups = planners(args.budget)
    for kw in setups.values():  # compile or load every kernel before timing
        plan(grid_map, start=QUERIES[0][0], goal=QUERIES[0][1], **kw)
    rows: dict[str, list[tuple[float, float]]] = {name: [] for name in setups}
    for start, goal in QUERIES:
        for name, kw in setups.items():
            r = plan(grid_map, start=start, goal=goal, **kw)
            rows[name].append((math.inf if r.cost is None else r.cost, r.plan_time_ms))
    out = {"machine": describe(), "queries": QUERIES, "base": BASE, "budget": args.budget,
           "planners": {}}
    base = rows[BASE]
    for name, vals in rows.items():
        both = [(v, b) for v, b in zip(vals, base) if math.isfinite(v[0]) and math.isfinite(b[0])]
        out["planners"][name] = {
            "J": [v[0] if math.isfinite(v[0]) else None for v in vals],
            "ms": [v[1] for v in vals],
            "J_ratio": statistics.median(v[0] / b[0] for v, b in both) if both else math.nan,
            "time_ratio": statistics.median(v[1] / b[1] for v, b in both) if both else math.nan}
    print(readme_block(out))
    save_report(args.save, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
