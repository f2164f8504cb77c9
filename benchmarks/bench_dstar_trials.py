"""D* Lite against A* in dynamic trials: planning time per trial on the same trials, as p_dyn
and the map size grow, and where incremental search starts to pay.

Both planners are 4-connected on unit costs (``dstar-lite`` and ``astar``), run by the trial
engine on the same random maps (density 0.2, start and goal in opposite corners, T_max =
max(300, 8 N)) and the same event field, trial by trial in alternating order. A trial's
planning time is the CPU time of its planner calls (the first plan and every replan; a
shared machine stretches wall time, not CPU time). The ratio at a setting is D* Lite's total
over A*'s on the same trials. Each replan of D* Lite first takes in every cell that changed
since its last plan (every event, on its path or not), A* searches from scratch only when
its path is blocked. The crossing is where the ratio falls through 1, linearly interpolated
between the settings measured (in p_dyn at a fixed size, in log N at a fixed p_dyn).

Usage::

    python benchmarks/bench_dstar_trials.py [--quick] [--save benchmarks/results/dstar_trials.json]
    python benchmarks/bench_dstar_trials.py --readme benchmarks/results/dstar_trials.json README.md

The README's ``dstar-trials`` block is the committed run, rendered by ``--readme``; a test
checks that the two agree.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_engine import CpuTimed  # noqa: E402
from machine import describe  # noqa: E402
from readme_block import output_options, save_report, write_readme_block  # noqa: E402

from srah_ompl.planners.registry import make_planner  # noqa: E402
from srah_ompl.sim.dynamics import Dynamics  # noqa: E402
from srah_ompl.sim.engine import run_trial  # noqa: E402
from srah_ompl.worlds.world import random_world  # noqa: E402

BLOCK = "dstar-trials"  # the README block (between <!-- results:dstar-trials --> markers)
RESULTS = Path(__file__).resolve().parent / "results" / "dstar_trials.json"
DENSITY = 0.2
SIZES = (15, 32, 64, 128, 256)
P_DYNS = (0.0, 0.005, 0.02, 0.06, 0.12, 0.25)
#: Trials per setting: fewer on larger maps, where a trial costs more.
TRIALS = {15: 400, 32: 160, 64: 64, 128: 24, 256: 8}
PLANNERS = ("astar", "dstar-lite")


def t_max_for(size: int) -> int:
    return max(300, 8 * size)


def measure_setting(size: int, p_dyn: float, trials: int) -> dict:
    """Both planners on the same ``trials`` trials: totals per planner and the ratio."""
    planners = {name: CpuTimed(make_planner(name)) for name in PLANNERS}
    totals = {name: {"plan_cpu_s": 0.0, "events": 0, "replans": 0, "plans": 0, "success": 0}
              for name in PLANNERS}
    dynamics = Dynamics(p_dyn=p_dyn)
    for seed in range(trials):
        world = random_world(size, DENSITY, seed)
        order = PLANNERS if seed % 2 == 0 else PLANNERS[::-1]
        for name in order:
            p = planners[name]
            p.cpu_s = 0.0
            r = run_trial(world, dynamics, p, seed, t_max_for(size))
            t = totals[name]
            t["plan_cpu_s"] += p.cpu_s
            t["events"] += len(r.events)
            t["replans"] += r.replans
            t["plans"] += r.plans
            t["success"] += r.success
    per_trial = {name: {"plan_ms": t["plan_cpu_s"] / trials * 1000.0,
                        "events": t["events"] / trials, "replans": t["replans"] / trials,
                        "ms_per_plan": t["plan_cpu_s"] * 1000.0 / max(t["plans"], 1),
                        "success": t["success"] / trials}
                 for name, t in totals.items()}
    ratio = per_trial["dstar-lite"]["plan_ms"] / per_trial["astar"]["plan_ms"]
    return {"size": size, "p_dyn": p_dyn, "trials": trials, "t_max": t_max_for(size),
            "per_trial": per_trial, "ratio": ratio}


def crossings(xs: list[float], ratios: list[float], log: bool = False) -> list[list]:
    """Every x where the ratio passes through 1, interpolated (linearly, or in log x), with
    its direction: "pays" where it falls through 1 as x grows, "stops" where it rises."""
    out = []
    for (x0, r0), (x1, r1) in zip(zip(xs, ratios), zip(xs[1:], ratios[1:])):
        if (r0 - 1.0) * (r1 - 1.0) < 0.0 or (r1 == 1.0 != r0):
            a, b = (math.log(x0), math.log(x1)) if log else (x0, x1)
            x = a + (r0 - 1.0) / (r0 - r1) * (b - a)
            out.append([math.exp(x) if log else x, "pays" if r1 < r0 else "stops"])
    return out


def measure(quick: bool = False) -> dict:
    sizes = SIZES[:3] if quick else SIZES
    rows = []
    for size in sizes:
        trials = TRIALS[size] // (8 if quick else 1)
        for p_dyn in P_DYNS:
            row = measure_setting(size, p_dyn, trials)
            rows.append(row)
            a, d = row["per_trial"]["astar"], row["per_trial"]["dstar-lite"]
            print(f"{size:4d} x {size:<4d} p_dyn {p_dyn:<5g}: D* Lite / A* {row['ratio']:5.2f} "
                  f"(A* {a['plan_ms']:.3f} ms, D* Lite {d['plan_ms']:.3f} ms per trial; events "
                  f"{d['events']:.1f}, replans A* {a['replans']:.2f}, D* Lite "
                  f"{d['replans']:.2f} per trial)", flush=True)
    report = {"machine": describe(), "density": DENSITY, "rows": rows}
    report["by_size"] = {str(s): crossings(list(P_DYNS), [r["ratio"] for r in rows
                                                           if r["size"] == s]) for s in sizes}
    report["by_p_dyn"] = {f"{p:g}": crossings(list(sizes), [r["ratio"] for r in rows
                                                            if r["p_dyn"] == p], log=True)
                          for p in P_DYNS}
    return report


def readme_block(report: dict) -> str:
    """The README block: the ratio table, the paper's setting in one line, the crossings."""
    rows = report["rows"]
    sizes = sorted({r["size"] for r in rows})
    p_dyns = sorted({r["p_dyn"] for r in rows})
    by = {(r["size"], r["p_dyn"]): r for r in rows}
    head = ("| map | " + " | ".join(f"p_dyn {p:g}" for p in p_dyns) + " |\n|---|"
            + "---|" * len(p_dyns))
    lines = [head]
    for s in sizes:
        cells = []
        for p in p_dyns:
            r = by[(s, p)]
            d = r["per_trial"]["dstar-lite"]
            cells.append(f"{r['ratio']:.2f} ({d['events']:.1f} ev, {d['replans']:.2f} rp)")
        lines.append(f"| {s} x {s} | " + " | ".join(cells) + " |")
    paper = by.get((15, 0.06))
    out = [f"Measured on {report['machine']} by `python benchmarks/bench_dstar_trials.py`: "
           "D* Lite's planning time per trial over A*'s on the same trials (CPU time of the "
           "planner calls; density 0.2, 4-connected, unit costs), with D* Lite's events and "
           "replans per trial:", "", "\n".join(lines), ""]
    if paper:
        a, d = paper["per_trial"]["astar"], paper["per_trial"]["dstar-lite"]
        out.append(
            f"In the paper's setting (15 x 15, p_dyn = 0.06) D* Lite plans {paper['ratio']:.2f}x "
            f"as long as A* per trial ({d['plan_ms']:.3f} vs {a['plan_ms']:.3f} ms) over "
            f"{d['events']:.1f} events and {d['replans']:.2f} replans per trial (A* "
            f"{a['replans']:.2f}): {d['ms_per_plan']:.3f} ms per plan against A*'s "
            f"{a['ms_per_plan']:.3f} ms.")
    words = {"pays": "pays from", "stops": "stops paying from"}
    size_x = [f"on {s} x {s} it {words[d]} p_dyn = {x:.3f}"
              for s, xs in report["by_size"].items() for x, d in xs]
    p_x = [f"at p_dyn = {p} it {words[d]} N = {x:.0f}"
           for p, xs in report["by_p_dyn"].items() for x, d in xs]
    below = [f"{r['size']} x {r['size']} at p_dyn {r['p_dyn']:g} ({r['ratio']:.2f})"
             for r in rows if r["ratio"] < 1.0]
    out.append("Where the ratio passes through 1 (interpolated between the settings "
               "measured): " + ("; ".join(size_x + p_x) if size_x or p_x else "nowhere")
               + ". D* Lite is cheaper than A* at " + (", ".join(below) if below else
                                                       "none of them") + ".")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and trials")
    output_options(parser)
    args = parser.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, readme_block, "bench_dstar_trials")
    print(f"machine: {describe()}")
    report = measure(args.quick)
    print(readme_block(report))
    save_report(args.save, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
