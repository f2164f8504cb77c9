"""The any-angle planners (theta-risk, theta-srah): path cost and planning time against the
grid planners, ratios measured in one run.

Run from the repository root::

    python benchmarks/bench_theta.py                       # the full run (a few minutes)
    python benchmarks/bench_theta.py --quick               # fewer maps, trials and repeats
    python benchmarks/bench_theta.py --save benchmarks/results/theta.json

What is measured:

1. Path cost on `continuous-static`'s maps (15 x 15, density 0.2, seeds 0..N-1, no dynamic
   obstacles): J = the exact integral of 1 + phi along the path (grid paths through their
   cell centres), each planner's J over J(astar-risk) (4-connected, w = 1), the mean over
   the maps both solved (target for theta-risk: <= 0.80), and how often each is costlier
   than the cheapest 8-connected centre path under the same exact cost (scipy's Dijkstra).
2. Plan time per trial on `continuous-vs-grid`'s trials (Table 1: p_dyn = 0.06, t_max =
   300): the trial engine's summed plan time (risk field included), the planners run on
   the same trial one after the other, their order alternating from trial to trial;
   ratios of the means and of the medians against srah (target <= 5; on a loaded machine
   a few trials that wait for the processor dominate the means).
3. One plan on Berlin_1_256 (Moving AI, problems of its .scen from the longest buckets;
   looked up in SRAH_MAP_PATH, skipped with a note when absent) and on random 512 x 512 maps
   (density 0.2, endpoints the free cells of the largest region nearest two opposite
   corners): a fresh plan through the planner interface (the risk field built inside),
   theta-risk and astar-risk 8-connected (A* with w = 1 on 1 + phi) alternating call by
   call; the median over the repeats per problem, summed over the problems; ratio against
   the 8-connected A* (target <= 3).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import machine  # noqa: E402
from bench_grid import DEFAULT_MAP, _in_map_path, far_endpoints  # noqa: E402

import grid  # noqa: E402
from srah_ompl.base.planner import MapView  # noqa: E402
from srah_ompl.planners.registry import make_planner  # noqa: E402
from srah_ompl.base.risk import RiskField  # noqa: E402
from srah_ompl.sim.dynamics import Dynamics  # noqa: E402
from srah_ompl.sim.engine import run_trial  # noqa: E402
from srah_ompl.worlds.map_input import MapError  # noqa: E402
from srah_ompl.worlds.movingai import load_movingai_map, load_scen  # noqa: E402
from srah_ompl.worlds.world import random_world  # noqa: E402

ANY_ANGLE = ("theta-risk", "theta-srah")


def points_of(path) -> np.ndarray:
    return path.points if path.is_continuous else path.cells[:, ::-1] + 0.5


def grid8_optimum(blocked: np.ndarray, cost: np.ndarray, start, goal) -> float:
    """The cheapest 8-connected centre path (no corner cutting), a move costing its length
    times the mean density of its two cells (scipy's Dijkstra)."""
    h, w = blocked.shape
    free = ~blocked
    rows, cols, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = np.zeros_like(free)
        a[r0:r1, c0:c1] = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc:
            a[r0:r1, c0:c1] &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
        rr, cc = np.nonzero(a)
        u, v = rr * w + cc, (rr + dr) * w + cc + dc
        length = math.sqrt(2.0) if dr and dc else 1.0
        rows += [u, v]
        cols += [v, u]
        wt = length * (cost.ravel()[u] + cost.ravel()[v]) / 2
        weights += [wt, wt]
    m = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(h * w, h * w)).tocsr()
    d = dijkstra(m, indices=start[0] * w + start[1])
    return float(d[goal[0] * w + goal[1]])


def path_quality(maps: int) -> dict:
    names = ("astar-risk", "srah", *ANY_ANGLE)
    planners = {n: make_planner(n) for n in names}
    ratios = {n: [] for n in names}
    worse = {n: 0 for n in names}
    solved = 0
    for seed in range(maps):
        world = random_world(15, 0.2, seed)
        field = RiskField(world.blocked)
        js = {}
        for n, p in planners.items():
            p.reset(world.blocked.copy(), seed)
            path = p.plan(MapView(world.blocked.copy()), world.start_raster, world.goal_region)
            if path is not None:
                js[n] = field.path_cost(points_of(path))
        if "astar-risk" not in js:
            continue
        solved += 1
        best8 = grid8_optimum(world.blocked, field.cost.reshape(world.blocked.shape),
                              world.start_cell, world.goal_cell)
        for n, j in js.items():
            ratios[n].append(j / js["astar-risk"])
            worse[n] += j > best8 + 1e-9
    return {"maps": maps, "solved": solved,
            "j_ratio_mean": {n: float(np.mean(r)) for n, r in ratios.items()},
            "worse_than_8_connected": {n: worse[n] for n in names}}


def trial_times(trials: int) -> dict:
    names = ("srah", *ANY_ANGLE)
    planners = {n: make_planner(n) for n in names}
    times = {n: [] for n in names}
    success = {n: 0 for n in names}
    for seed in range(trials):
        world = random_world(15, 0.2, seed)
        order = names if seed % 2 == 0 else names[::-1]
        for n in order:
            r = run_trial(world, Dynamics(p_dyn=0.06), planners[n], seed)
            times[n].append(r.plan_time_ms)
            success[n] += r.success
    out = {"trials": trials, "success": success,
           "mean_ms": {n: float(np.mean(t)) for n, t in times.items()},
           "median_ms": {n: float(np.median(t)) for n, t in times.items()}}
    out["ratio_vs_srah"] = {n: out["mean_ms"][n] / out["mean_ms"]["srah"] for n in ANY_ANGLE}
    out["median_ratio_vs_srah"] = {n: out["median_ms"][n] / out["median_ms"]["srah"]
                                   for n in ANY_ANGLE}
    return out


def one_plan(planner, blocked, start_xy, goal) -> tuple[float, object]:
    planner.reset(blocked, 0)
    view = MapView(blocked.copy())
    t0 = time.perf_counter()
    path = planner.plan(view, start_xy, goal)
    return time.perf_counter() - t0, path


def large_maps(problems: int, repeat: int, sizes: int) -> dict:
    theta = make_planner("theta-risk")
    astar8 = make_planner("astar-risk", connectivity=8)
    cases = []
    path = _in_map_path(DEFAULT_MAP)
    notes = []
    try:
        berlin = load_movingai_map(path)
        scen_file = next((f for f in (path.with_suffix(".scen"), Path(str(path) + ".scen"))
                          if f.exists()), path.with_suffix(".scen"))
        scen = sorted(load_scen(scen_file), key=lambda p: -p.optimal)
        for prob in scen[:problems]:
            cases.append(("Berlin_1_256", berlin, prob.start, prob.goal))
    except (MapError, OSError) as exc:
        notes.append(f"Berlin_1_256 skipped: {exc}")
    for seed in range(sizes):
        b = np.random.default_rng(seed).random((512, 512)) < 0.2
        s, g = far_endpoints(b)
        cases.append(("random 512 x 512", b, s, g))
    out: dict = {"notes": notes}
    for name in dict.fromkeys(c[0] for c in cases):
        mine = [c for c in cases if c[0] == name]
        t_theta, t_astar, j_theta, j_astar = [], [], [], []
        for _, b, s, g in mine:
            sxy = (s[1] + 0.5, s[0] + 0.5)
            a_s, t_s = [], []
            for k in range(repeat + 1):
                pair = [(theta, t_s), (astar8, a_s)]
                for planner, sink in (pair if k % 2 == 0 else pair[::-1]):
                    dt, path = one_plan(planner, b, sxy, g)
                    if k:  # the first round warms caches
                        sink.append(dt)
                    if planner is theta:
                        pt = path
                    else:
                        pa = path
            t_theta.append(statistics.median(t_s))
            t_astar.append(statistics.median(a_s))
            field = RiskField(b)
            j_theta.append(field.path_cost(points_of(pt)))
            j_astar.append(field.path_cost(points_of(pa)))
        out[name] = {"problems": len(mine), "theta_ms": 1e3 * sum(t_theta),
                     "astar8_ms": 1e3 * sum(t_astar),
                     "ratio": sum(t_theta) / sum(t_astar),
                     "j_ratio_mean": float(np.mean(np.array(j_theta) / np.array(j_astar)))}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer maps, trials and repeats")
    ap.add_argument("--save", help="write the results as JSON to this file")
    args = ap.parse_args(argv)
    maps, trials, problems, repeat, sizes = (40, 60, 4, 2, 1) if args.quick else (200, 400, 10, 5, 2)
    doc = {"machine": machine.describe(), "command": "python benchmarks/bench_theta.py"
           + (" --quick" if args.quick else "")}
    print(doc["machine"])
    doc["path_quality"] = q = path_quality(maps)
    print(f"1. continuous-static maps ({q['solved']} of {q['maps']} solved): "
          "mean J / J(astar-risk): " + ", ".join(
              f"{n} {v:.3f}" for n, v in q["j_ratio_mean"].items())
          + "; costlier than the 8-connected optimum on " + ", ".join(
              f"{n} {v}" for n, v in q["worse_than_8_connected"].items()) + " maps")
    doc["trial_times"] = t = trial_times(trials)
    print(f"2. plan ms per trial, {t['trials']} dynamic trials (mean; median): " + ", ".join(
        f"{n} {t['mean_ms'][n]:.3f}; {t['median_ms'][n]:.3f}" for n in t["mean_ms"])
          + "; ratio vs srah (of means; of medians): " + ", ".join(
              f"{n} {v:.2f}; {t['median_ratio_vs_srah'][n]:.2f}"
              for n, v in t["ratio_vs_srah"].items()))
    doc["large_maps"] = big = large_maps(problems, repeat, sizes)
    for note in big["notes"]:
        print("   " + note)
    for name, r in big.items():
        if name != "notes":
            print(f"3. {name}, {r['problems']} problems: theta-risk {r['theta_ms']:.1f} ms, "
                  f"8-connected A* {r['astar8_ms']:.1f} ms (summed medians), ratio "
                  f"{r['ratio']:.2f}; mean J ratio {r['j_ratio_mean']:.3f}")
    if args.save:
        Path(args.save).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {args.save}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
