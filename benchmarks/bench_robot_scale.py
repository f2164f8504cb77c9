"""Risk at the robot's scale on the shared ROS maps: where phi lives, and what SRAH does with it.

For a disc robot of radius 0.2 m on each ROS map (TurtleBot3 world, 5 cm cells; Nav2
warehouse, 3 cm cells):

* the fraction of valid positions (cells whose centre the disc can occupy) with phi > 0,
  for the paper's phi (the 8 neighbouring map cells) and for phi at the robot's scale (risk
  cells of the robot's diameter on its configuration map, :mod:`srah_ompl.base.risk`);
* over start/goal pairs drawn where the robot fits (connected on its configuration map, at
  least 1 m apart),
  SRAH and the shut-in planner (the shut-in hazard over the same risk cells) against A*
  with the same robot: how often the paths differ, mean length, the mean and the least
  clearance along the path (exact distance from each path point to the nearest blocked
  square, capped at 2 m), and the paired differences with bootstrap 95% intervals.

Everything is in metres. Usage::

    python benchmarks/bench_robot_scale.py --save benchmarks/results/robot_scale.json
    python benchmarks/bench_robot_scale.py --readme benchmarks/results/robot_scale.json README.md

The README shows the committed run as written by ``--readme``; a test checks that they agree.
Maps are read from ``--maps`` (default: ``../shared/data/maps/ros`` beside the repository).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
for folder in (ROOT, ROOT / "benchmarks"):
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))

import grid  # noqa: E402
from machine import describe  # noqa: E402
from readme_block import output_options, save_report, write_readme_block  # noqa: E402
from srah_ompl.analysis.stats import bootstrap_mean_ci  # noqa: E402
from srah_ompl.api import plan  # noqa: E402
from srah_ompl.base.clearance import segment_clearance  # noqa: E402
from srah_ompl.base.footprint import centre_blocked  # noqa: E402
from srah_ompl.base.geometry import cell_centre  # noqa: E402
from srah_ompl.base.risk import RiskModel  # noqa: E402
from srah_ompl.worlds.map_files import load_map  # noqa: E402
from srah_ompl.worlds.map_world import random_endpoints  # noqa: E402

BLOCK = "robot_scale"  # the README block (between <!-- results:robot_scale --> markers)
RESULTS = ROOT / "benchmarks" / "results" / "robot_scale.json"
MAPS = {"turtlebot3_world": "turtlebot3_world/map.yaml",
        "nav2_warehouse": "nav2_warehouse/warehouse.yaml"}
RADIUS = 0.2  # metres
CAP = 2.0  # metres: clearance is searched this far
MIN_APART = 1.0  # metres between start and goal
PLANNERS = ("srah", "shut-in", "astar")  # the last one is the baseline


def clearances(blocked: np.ndarray, path: np.ndarray, frame) -> np.ndarray:
    """The exact clearance (m) of each point of a map-frame path, capped at CAP."""
    cap = frame.length_to_raster(CAP)
    pts = frame.points_to_raster(path)
    return np.array([segment_clearance(blocked, tuple(p), tuple(p), cap) for p in pts]) \
        * frame.resolution


def one_map(name: str, path: Path, pairs: int, seed: int) -> dict:
    grid_map = load_map(path)
    frame, blocked = grid_map.frame, grid_map.blocked
    r = frame.length_to_raster(RADIUS)
    config = centre_blocked(blocked, r)
    valid = ~config
    paper = grid.phi(blocked)[valid]
    scaled = RiskModel("phi", robot_radius=r).full(blocked)[valid]
    out = {"map": name, "shape": list(blocked.shape), "resolution_m": frame.resolution,
           "valid_positions": int(valid.sum()),
           "paper_phi_positive": float(np.mean(paper > 0)),
           "robot_phi_positive": float(np.mean(scaled > 0)),
           "robot_phi_bottleneck": float(np.mean(scaled >= 2.0)),
           "risk_cell_m": 2 * RADIUS, "pairs": []}
    for k in range(pairs):
        for attempt in range(1000):  # pairs at least MIN_APART apart
            draw = seed + k * 1000 + attempt
            s, g = random_endpoints(config, draw)
            start, goal = frame.to_map(*cell_centre(s)), frame.to_map(*cell_centre(g))
            if np.hypot(start[0] - goal[0], start[1] - goal[1]) >= MIN_APART:
                break
        row = {"seed": draw, "start": list(start), "goal": list(goal)}
        for planner in PLANNERS:
            t0 = time.perf_counter()
            res = plan(grid_map, start, goal, planner=planner, robot_radius=RADIUS)
            c = clearances(blocked, res.path, frame)
            row[planner] = {"length": res.length, "risk": res.risk, "cost": res.cost,
                            "mean_clearance": float(c.mean()), "min_clearance": float(c.min()),
                            "seconds": time.perf_counter() - t0,
                            "path": np.round(res.path, 6).tolist()}
        row["differ"] = row["srah"]["path"] != row["astar"]["path"]
        row["shut_in_differ"] = row["shut-in"]["path"] != row["astar"]["path"]
        for p in PLANNERS:
            del row[p]["path"]
        out["pairs"].append(row)
        print(f"  {name} pair {k}: " + "; ".join(
            f"{p} {row[p]['length']:.2f} m, clearance {row[p]['mean_clearance']:.3f} m"
            for p in PLANNERS), flush=True)
    return out


def summary(m: dict, planner: str = "srah") -> dict:
    """``planner`` against A* over a map's pairs: means and paired differences."""
    rows = m["pairs"]

    def col(p, key):
        return np.array([r[p][key] for r in rows])

    differ = "differ" if planner == "srah" else "shut_in_differ"
    out = {"n": len(rows), "differ": sum(r[differ] for r in rows)}
    for key in ("length", "mean_clearance", "min_clearance", "risk"):
        a, b = col(planner, key), col("astar", key)
        lo, hi = bootstrap_mean_ci(a - b)
        out[key] = {"srah": float(a.mean()), "astar": float(b.mean()),
                    "diff": float((a - b).mean()), "ci": [float(lo), float(hi)]}
    return out


def readme_block(report: dict) -> str:
    """The README block: the machine, one table row per map, and the paired differences."""
    lines = [f"Robot radius {RADIUS} m, risk cell {2 * RADIUS} m (the diameter); "
             f"{report['pairs']} start/goal pairs per map, at least {MIN_APART:g} m apart, "
             f"where the robot fits (seed "
             f"{report['seed']}); machine: {report['machine']}.", "",
             "| map | valid positions | phi > 0, paper's phi | phi > 0, robot's scale | "
             "paths differ from A*: SRAH / shut-in | length SRAH / shut-in / A* (m) | "
             "mean clearance SRAH / shut-in / A* (m) | least clearance SRAH / shut-in / A* (m) |",
             "|---|---|---|---|---|---|---|---|"]
    for m in report["maps"]:
        s, t = summary(m), summary(m, "shut-in")

        def three(key, spec):
            return f"{s[key]['srah']:{spec}} / {t[key]['srah']:{spec}} / {s[key]['astar']:{spec}}"

        lines.append(
            f"| {m['map']} ({m['resolution_m']:g} m cells) | {m['valid_positions']:,} | "
            f"{100 * m['paper_phi_positive']:.1f}% | {100 * m['robot_phi_positive']:.1f}% | "
            f"{s['differ']} / {t['differ']} of {s['n']} | {three('length', '.2f')} | "
            f"{three('mean_clearance', '.3f')} | {three('min_clearance', '.3f')} |")
    lines.append("")
    for m in report["maps"]:
        for planner, name in (("srah", "SRAH"), ("shut-in", "shut-in")):
            c, L = summary(m, planner)["mean_clearance"], summary(m, planner)["length"]
            lines.append(f"- {m['map']}: {name} - A* mean clearance {c['diff']:+.3f} m "
                         f"(bootstrap 95% [{c['ci'][0]:+.3f}, {c['ci'][1]:+.3f}]), length "
                         f"{L['diff']:+.2f} m ([{L['ci'][0]:+.2f}, {L['ci'][1]:+.2f}]).")
    return "\n".join(lines) + "\n"




def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", default=str(ROOT.parent / "shared" / "data" / "maps" / "ros"),
                        help="the folder holding the ROS maps")
    parser.add_argument("--pairs", type=int, default=30, help="start/goal pairs per map")
    parser.add_argument("--seed", type=int, default=0)
    output_options(parser)
    args = parser.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, readme_block, "bench_robot_scale")
    folder = Path(args.maps)
    if not folder.is_dir():
        print(f"bench_robot_scale: --maps {folder}: no such folder", file=sys.stderr)
        return 2
    report = {"machine": describe(), "pairs": args.pairs, "seed": args.seed, "maps": []}
    for name, rel in MAPS.items():
        report["maps"].append(one_map(name, folder / rel, args.pairs, args.seed))
    print(readme_block(report))
    save_report(args.save, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
