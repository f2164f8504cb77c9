"""The shut-in hazard's cost: plans against SRAH's, the field's growth, incremental updates.

Run from the repository root::

    python benchmarks/bench_shut_in.py              # the full run (a few minutes)
    python benchmarks/bench_shut_in.py --quick      # fewer maps and repeats
    python benchmarks/bench_shut_in.py --save benchmarks/results/shut_in.json
    python benchmarks/bench_shut_in.py --readme benchmarks/results/shut_in.json README.md

What is timed (CPU time, ``time.process_time``: a shared machine stretches wall time, and
a longer call more often than a short one; in one process; ratios are taken between calls
that alternate, so that a burst of load on the machine falls on both):

1. Plans. SRAH's plan is ``grid.phi`` + ``grid.astar(weight=1.2, phi=...)``; the shut-in
   plan is ``grid.shut_in.shut_in_risk`` + the same A*: the field is computed from scratch
   in every call ("first plan, field included"). On the paper's 15 x 15 maps (density 0.2,
   start (0, 0), goal (14, 14), seeds 0..N-1) and on random 64 x 64 maps (density 0.2,
   corners free), times summed over the maps. The hazard of a ring with one outside
   component, or one besides the goal's that links ring cells, is in tables built at the
   first use of q (in the warm-up call, about 50 ms); that of the other rings is kept once
   computed (per q, in the process): "first sight"
   is the first sweep over maps the process has not seen (the rings of earlier maps already
   kept), "median" the median of later sweeps. Targets: shut-in / SRAH <= 3 on 15 x 15,
   <= 10 on 64 x 64.
2. Growth. The full field (``shut_in_risk``) on random maps of 64 x 64 to 512 x 512 (density
   0.2), the median of repeated calls after one warm-up; the exponent of a least-squares fit
   of log time against log cells. Target <= 1.2.
3. Incremental update after one event: a random free cell (not the goal) becomes blocked,
   and ``update_shut_in_risk`` is timed against ``grid.update_phi`` on the same map, calls
   alternating; medians over the events, with the mean number of cells recomputed. The
   update keeps the goal's distances and the obstacle components of the last update's map
   and repairs them: an untimed update that frees the cell again runs after each pair, so
   every timed call starts from the map before the event and includes the repair. Target:
   shut-in / phi <= 10.

Every field is checked against the full computation (the incremental ones, to the bit)
before anything is timed; a mismatch aborts with exit code 1.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
for folder in (ROOT, ROOT / "benchmarks"):
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))

import grid  # noqa: E402
from bench_grid import paper_maps  # noqa: E402
from bench_peers import machine  # noqa: E402
from grid.shut_in import _affected_kernel, shut_in_risk, update_shut_in_risk  # noqa: E402
from machine import describe  # noqa: E402
from readme_block import write_readme_block  # noqa: E402
from timing import fmt, medians  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results" / "shut_in.json"
BLOCK = "shut-in-bench"  # the README block (between <!-- results:shut-in-bench --> markers)
WEIGHT = 1.2
TARGETS = {"plan_15": 3.0, "plan_64": 10.0, "exponent": 1.2, "update": 10.0}
CLOCK = time.process_time  # CPU time


class Mismatch(RuntimeError):
    """An incremental field differs from the full one."""


def srah_plan(blocked, start, goal):
    return grid.astar(blocked, start, goal, weight=WEIGHT, phi=grid.phi(blocked))


def shut_in_plan(blocked, start, goal):
    return grid.astar(blocked, start, goal, weight=WEIGHT, phi=shut_in_risk(blocked, goal))


def random_maps(side: int, count: int, density: float = 0.2, first_seed: int = 0):
    maps = []
    for seed in range(first_seed, first_seed + count):
        b = np.random.default_rng(seed).random((side, side)) < density
        b[0, 0] = b[side - 1, side - 1] = False
        maps.append(b)
    return maps


def plan_row(name: str, maps: list[np.ndarray], sweeps: int) -> dict:
    """Both plans on every map, alternating call by call (and which goes first); per map,
    the first sweep's times and the median of the later sweeps', summed over the maps."""
    side = maps[0].shape[0]
    start, goal = (0, 0), (side - 1, side - 1)
    warm = random_maps(side, 1, first_seed=99_999)[0]  # compiles both, on a map of its own
    srah_plan(warm, start, goal)
    shut_in_plan(warm, start, goal)
    times = np.zeros((len(maps), sweeps, 2))
    for sweep in range(sweeps):
        for i, b in enumerate(maps):
            for k in ((0, 1) if (i + sweep) % 2 == 0 else (1, 0)):
                plan = (srah_plan, shut_in_plan)[k]
                t0 = CLOCK()
                plan(b, start, goal)
                times[i, sweep, k] = CLOCK() - t0
    first = times[:, 0, :].sum(axis=0)
    later = np.median(times[:, 1:, :], axis=1).sum(axis=0) if sweeps > 1 else first
    return {"map": name, "maps": len(maps), "sweeps": sweeps,
            "srah_first_s": float(first[0]), "shut_in_first_s": float(first[1]),
            "ratio_first": float(first[1] / first[0]),
            "srah_s": float(later[0]), "shut_in_s": float(later[1]),
            "ratio": float(later[1] / later[0])}


def plans_part(cfg: argparse.Namespace) -> list[dict]:
    return [plan_row("15x15", paper_maps(cfg.paper_maps), cfg.sweeps),
            plan_row("64x64", random_maps(64, cfg.maps_64, first_seed=1000), cfg.sweeps)]


def growth_part(cfg: argparse.Namespace) -> dict:
    sizes = (64, 128, 256, 512)
    first, times = [], []
    for side in sizes:
        b = random_maps(side, 1, first_seed=2000 + side)[0]
        goal = (side - 1, side - 1)
        t0 = CLOCK()
        shut_in_risk(b, goal)
        first.append(CLOCK() - t0)
        times.append(medians([lambda: shut_in_risk(b, goal)], cfg.repeat, 3.0, CLOCK)[0])
    cells = np.array([s * s for s in sizes], dtype=float)
    exponent = float(np.polyfit(np.log(cells), np.log(np.array(times)), 1)[0])
    return {"sizes": list(sizes), "field_first_s": first, "field_s": times,
            "exponent": exponent}


def update_row(side: int, events: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    b = random_maps(side, 1, first_seed=3000 + side)[0]
    goal = (side - 1, side - 1)
    risk = shut_in_risk(b, goal)
    phi = grid.phi(b)
    shut_t, phi_t, marked = [], [], []
    for _ in range(events):
        free = np.argwhere(~b)
        cell = tuple(int(v) for v in free[rng.integers(len(free))])
        if cell == goal:
            continue
        b_new = b.copy()
        b_new[cell] = True
        mark = np.zeros(b.shape, bool)
        marked.append(_affected_kernel(b_new, np.array([cell]), goal[0], goal[1], mark))
        risks = [risk.copy() for _ in range(64)]
        phis = [phi.copy() for _ in range(64)]
        calls = [0]

        def shut_call():
            update_shut_in_risk(risks[calls[0] % 64], b_new, [cell], goal)

        def phi_call():
            grid.update_phi(phis[calls[0] % 64], b_new, [cell])
            calls[0] += 1

        def undo_call():  # not counted: the next shut_call starts from the map before again
            update_shut_in_risk(risks[(calls[0] - 1) % 64], b, [cell], goal)

        s_t, p_t, _ = medians([shut_call, phi_call, undo_call], 15, 0.5, CLOCK)
        shut_t.append(s_t)
        phi_t.append(p_t)
        got = update_shut_in_risk(risk.copy(), b_new, [cell], goal)
        if not np.array_equal(got, shut_in_risk(b_new, goal)):
            raise Mismatch(f"{side}x{side}: incremental field differs after blocking {cell}")
        b = b_new
        risk = got
        phi = grid.phi(b)
    shut_med = statistics.median(shut_t)
    phi_med = statistics.median(phi_t)
    return {"map": f"{side}x{side}", "events": len(shut_t), "shut_in_s": shut_med,
            "phi_s": phi_med, "ratio": shut_med / phi_med,
            "cells_recomputed_mean": float(np.mean(marked)), "cells": side * side}


def updates_part(cfg: argparse.Namespace) -> list[dict]:
    return [update_row(15, cfg.events, 1), update_row(64, cfg.events, 2)]


# ----------------------------------------------------------------------- output


def met(value: float, target: float) -> str:
    return "met" if value <= target else "not met"


def markdown(report: dict) -> str:
    m = report["machine"]
    lines = [f"Machine: {m['cpu']}, {m['cores']} cores, load average {m['load']} at the start; "
             f"Python {m['python']}, numpy {m['numpy']}, numba {m['numba']}"
             + (" (quick run)" if report["quick"] else "") + ".", "",
             "CPU times (`time.process_time`). Plans, first plan with the field computed in "
             "the call (times summed over the maps; first sight / median of later sweeps):", "",
             "| maps | SRAH | shut-in | shut-in / SRAH | target |",
             "| --- | ---: | ---: | ---: | --- |"]
    for row, key in zip(report["plans"], ("plan_15", "plan_64")):
        lines.append(
            f"| {row['maps']} x {row['map']} | {fmt(row['srah_first_s'])} / {fmt(row['srah_s'])} "
            f"| {fmt(row['shut_in_first_s'])} / {fmt(row['shut_in_s'])} "
            f"| {row['ratio_first']:.1f}x / {row['ratio']:.1f}x "
            f"| <= {TARGETS[key]:g}x: {met(row['ratio_first'], TARGETS[key])} / "
            f"{met(row['ratio'], TARGETS[key])} |")
    g = report["growth"]
    lines += ["", "The full field against the map size (median of repeated calls; first call "
              "in brackets):", "",
              "| map | " + " | ".join(f"{s} x {s}" for s in g["sizes"]) + " | exponent |",
              "| --- |" + " ---: |" * (len(g["sizes"]) + 1),
              "| `shut_in_risk` | " + " | ".join(
                  f"{fmt(t)} ({fmt(f)})" for t, f in zip(g["field_s"], g["field_first_s"]))
              + f" | {g['exponent']:.2f} (target <= {TARGETS['exponent']:g}: "
              f"{met(g['exponent'], TARGETS['exponent'])}) |",
              "", "Incremental update after one new obstacle (medians over the events):", "",
              "| map | events | `update_shut_in_risk` | `grid.update_phi` | ratio | cells "
              "recomputed (mean) | target |",
              "| --- | ---: | ---: | ---: | ---: | ---: | --- |"]
    for row in report["updates"]:
        lines.append(f"| {row['map']} | {row['events']} | {fmt(row['shut_in_s'])} "
                     f"| {fmt(row['phi_s'])} | {row['ratio']:.1f}x "
                     f"| {row['cells_recomputed_mean']:.0f} of {row['cells']} "
                     f"| <= {TARGETS['update']:g}x: {met(row['ratio'], TARGETS['update'])} |")
    return "\n".join(lines)




def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer maps, events and repeats")
    parser.add_argument("--save", metavar="FILE", help="also write the results as JSON to FILE")
    parser.add_argument("--readme", nargs=2, metavar=("JSON", "README"),
                        help="only write the README block from saved results, and exit")
    args = parser.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, markdown, "bench_shut_in")
    cfg = argparse.Namespace(quick=args.quick, paper_maps=20 if args.quick else 200,
                             maps_64=4 if args.quick else 24, sweeps=3 if args.quick else 5,
                             repeat=3 if args.quick else 9, events=5 if args.quick else 40)
    m = machine()
    m["load"] = describe().split("load average ")[1].split(",")[0]
    print(f"machine: {describe()}", file=sys.stderr)
    try:
        report = {"machine": m, "quick": cfg.quick, "updates": updates_part(cfg),
                  "plans": plans_part(cfg), "growth": growth_part(cfg)}
    except Mismatch as exc:
        print(f"bench_shut_in: {exc}", file=sys.stderr)
        return 1
    if args.save:
        Path(args.save).write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
    print(markdown(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
