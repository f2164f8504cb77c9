"""The trial engine's cost beside the planning it drives, compiled loop against the reference.

For SRAH and BFS on the paper's setting (15 x 15, rho = 0.2, p_dyn = 0.06, T_max = 300), each
trial is run by the Python reference loop and by the compiled loop, on maps made beforehand,
the two loops alternated in blocks of trials (``--alternate``, default 25: a worker's task,
:data:`srah_ompl.experiments.runner.CHUNK`), the order swapped from block to block, so that
each loop runs as a worker runs it, trial after trial of the same loop. (Alternating trial by
trial, ``--alternate 1``, measures each compiled trial right after a reference trial several
times longer, whose code and data leave the caches cold: a state no worker runs the compiled
loop in, which adds to its measured overhead; the run measures that too, and the README
block gives both.) A trial's engine overhead is its time in ``run_trial`` minus the time of its
planner calls: in CPU time (the planner wrapped to add up its own CPU time; a shared machine
stretches wall time, not CPU time) and in wall time (the ``plan_time_ms`` the trial records,
the same clock around the same calls in both loops). Then whole trials as a worker runs them (``run_chunk``: map, trial, row) for
SRAH alone and for the pair SRAH + BFS, in trials per second on one core, beside the paper's
2.61 ms of SRAH planning per trial (Table 1).

Usage::

    python benchmarks/bench_engine.py [--trials N] [--alternate K]
        [--save benchmarks/results/engine.json]
    python benchmarks/bench_engine.py --readme benchmarks/results/engine.json README.md

The README's ``engine`` block is the committed run, rendered by ``--readme``; a test checks
that the two agree.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import describe  # noqa: E402
from readme_block import output_options, save_report, write_readme_block  # noqa: E402

from srah_ompl.analysis.paper import TABLE1  # noqa: E402
from srah_ompl.base.planner import Planner  # noqa: E402
from srah_ompl.planners.registry import make_planner  # noqa: E402
from srah_ompl.experiments.runner import CHUNK, run_chunk  # noqa: E402
from srah_ompl.experiments.scenario import load_scenario  # noqa: E402
from srah_ompl.sim.dynamics import Dynamics  # noqa: E402
from srah_ompl.sim.engine import run_trial  # noqa: E402
from srah_ompl.worlds.world import random_world  # noqa: E402

SIZE, DENSITY, P_DYN, T_MAX = 15, 0.2, 0.06, 300
BLOCK = "engine"  # the README block (between <!-- results:engine --> markers)
RESULTS = Path(__file__).resolve().parent / "results" / "engine.json"


class CpuTimed(Planner):
    """A planner that adds up the CPU time of its plans (a shared machine stretches wall
    time, not CPU time); the engine sees the planner it wraps."""

    def __init__(self, inner: Planner) -> None:
        self.inner = inner
        self.name, self.label, self.replans = inner.name, inner.label, inner.replans
        self.grid_moves = inner.grid_moves
        self.cpu_s = 0.0

    @property
    def exhausted(self) -> bool:
        return self.inner.exhausted

    def reset(self, blocked, seed) -> None:
        self.inner.reset(blocked, seed)

    def plan(self, view, start, goal):
        t0 = time.process_time()
        path = self.inner.plan(view, start, goal)
        self.cpu_s += time.process_time() - t0
        return path


def engine_overhead(name: str, trials: int, alternate: int = CHUNK) -> dict:
    """Per trial: time in run_trial, planning time and their difference (us), for both
    loops, in wall time (the trials' own plan_time_ms) and in CPU time; the loops alternated
    in blocks of ``alternate`` trials."""
    planner = CpuTimed(make_planner(name))
    dynamics = Dynamics(p_dyn=P_DYN)
    worlds = [random_world(SIZE, DENSITY, seed) for seed in range(trials)]
    for compiled in (False, True):  # compile and warm both before timing
        run_trial(worlds[0], dynamics, planner, 0, T_MAX, compiled=compiled)
    sums = {(c, k): 0.0 for c in (False, True) for k in ("wall", "plan", "cpu", "plan_cpu")}
    for block, first in enumerate(range(0, trials, alternate)):
        order = (False, True) if block % 2 == 0 else (True, False)
        for compiled in order:
            for seed in range(first, min(first + alternate, trials)):
                planner.cpu_s = 0.0
                c0, t0 = time.process_time(), time.perf_counter()
                r = run_trial(worlds[seed], dynamics, planner, seed, T_MAX, compiled=compiled)
                sums[compiled, "wall"] += time.perf_counter() - t0
                sums[compiled, "cpu"] += time.process_time() - c0
                sums[compiled, "plan"] += r.plan_time_ms / 1000.0
                sums[compiled, "plan_cpu"] += planner.cpu_s
    out = {}
    for compiled, key in ((False, "reference"), (True, "compiled")):
        us = {k: sums[compiled, k] / trials * 1e6 for k in ("wall", "plan", "cpu", "plan_cpu")}
        out[key] = {"trial_us": us["wall"], "plan_us": us["plan"],
                    "overhead_us": us["wall"] - us["plan"],
                    "overhead_per_plan": (us["wall"] - us["plan"]) / us["plan"],
                    "trial_cpu_us": us["cpu"], "plan_cpu_us": us["plan_cpu"],
                    "overhead_cpu_us": us["cpu"] - us["plan_cpu"],
                    "overhead_per_plan_cpu": (us["cpu"] - us["plan_cpu"]) / us["plan_cpu"]}
    out["speedup"] = out["reference"]["trial_cpu_us"] / out["compiled"]["trial_cpu_us"]
    return out


def worker_rate(labels: tuple[str, ...], trials: int) -> dict:
    """Trials per second on one core as a worker runs them: map, trial and row per planner."""
    scenario = load_scenario("paper-table1")
    point = scenario.points[0]
    entries = [e for e in scenario.planners if e["label"] in labels]
    work = [(t, t) for t in range(trials)]
    for entry in entries:  # warm
        run_chunk(scenario.name, point, entry, work[:2])
    t0 = time.process_time()
    plan_ms = 0.0
    for entry in entries:
        rows = run_chunk(scenario.name, point, entry, work)
        plan_ms += sum(r["plan_time_ms"] for r in rows if r["label"] == "srah")
    cpu = time.process_time() - t0
    return {"trials_per_s": trials / cpu, "ms_per_trial": cpu / trials * 1000.0,
            "srah_plan_ms_per_trial": plan_ms / trials}


def readme_block(report: dict) -> str:
    """The README block: overhead against planning per loop, and a worker's trial rate."""
    alternate = report.get("alternate", 1)
    how = ("trial by trial" if alternate == 1 else
           f"in blocks of {alternate} trials, as a worker runs them")
    lines = [f"Measured on {report['machine']} by `python benchmarks/bench_engine.py` "
             f"({report['trials']:,} trials of the paper's setting per figure, the two loops "
             f"alternated {how}; CPU time, the machine being shared):", "",
             "| planner | loop | trial | planning | engine overhead | overhead / planning |",
             "|---|---|---|---|---|---|"]
    for name, r in report["engine"].items():
        for key in ("reference", "compiled"):
            e = r[key]
            lines.append(f"| `{name}` | {key} | {e['trial_cpu_us']:.0f} us | "
                         f"{e['plan_cpu_us']:.0f} us | {e['overhead_cpu_us']:.0f} us | "
                         f"{e['overhead_per_plan_cpu']:.2f} |")
    w, p = report["worker"]["srah"], report["worker"]["paired"]
    speed = ", ".join(f"`{n}` {r['speedup']:.1f}x" for n, r in report["engine"].items())
    lines += [""]
    cold = report.get("trial_by_trial")
    if cold:
        each = ", ".join(f"`{n}` {r['compiled']['overhead_per_plan_cpu']:.2f}"
                         for n, r in cold.items())
        lines += [f"Alternated trial by trial instead (each compiled trial right after a "
                  f"reference trial, the caches cold), the compiled loop's overhead / planning "
                  f"is {each}.", ""]
    lines += [f"The compiled loop takes less CPU per trial than the reference ({speed}). "
              f"A worker runs {w['trials_per_s']:,.0f} SRAH trials per second per core "
              f"({w['ms_per_trial']:.3f} ms each with the map, the trial and its row), "
              f"{p['trials_per_s']:,.0f} paired trials (SRAH and BFS on the same trial); "
              f"the paper reports {report['paper_srah_plan_ms']} ms of SRAH planning per "
              "trial alone."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=2000, help="trials per measurement")
    parser.add_argument("--alternate", type=int, default=CHUNK, metavar="K",
                        help=f"alternate the two loops in blocks of K trials (default {CHUNK}, "
                             "a worker's task; 1: trial by trial)")
    output_options(parser)
    args = parser.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, readme_block, "bench_engine")
    if args.trials < 1 or args.alternate < 1:
        parser.error("--trials and --alternate must be at least 1")
    machine = describe()
    print(f"machine: {machine}")
    print(f"{SIZE} x {SIZE}, rho = {DENSITY}, p_dyn = {P_DYN}, T_max = {T_MAX}, "
          f"{args.trials} trials each, loops alternated in blocks of {args.alternate}")
    result = {"machine": machine, "trials": args.trials, "alternate": args.alternate,
              "engine": {}, "worker": {}}
    for name in ("srah", "bfs"):
        r = engine_overhead(name, args.trials, args.alternate)
        result["engine"][name] = r
        for key in ("reference", "compiled"):
            e = r[key]
            print(f"{name:5s} {key:9s}: CPU {e['trial_cpu_us']:8.1f} us per trial, planning "
                  f"{e['plan_cpu_us']:7.1f} us, engine overhead {e['overhead_cpu_us']:8.1f} us "
                  f"= {e['overhead_per_plan_cpu']:5.2f} x planning (wall: "
                  f"{e['overhead_per_plan']:.2f} x)")
        print(f"{name:5s} compiled loop {r['speedup']:.1f}x less CPU per trial")
    if args.alternate > 1:  # the same, trial by trial: each compiled trial with cold caches
        result["trial_by_trial"] = {}
        for name in ("srah", "bfs"):
            r = engine_overhead(name, args.trials, 1)
            result["trial_by_trial"][name] = r
            e = r["compiled"]
            print(f"{name:5s} compiled, alternated trial by trial: overhead "
                  f"{e['overhead_cpu_us']:.1f} us = {e['overhead_per_plan_cpu']:.2f} x planning")
    paper_ms = TABLE1["srah"]["time_mean"]
    for key, labels in (("srah", ("srah",)), ("paired", ("srah", "bfs"))):
        w = worker_rate(labels, args.trials)
        result["worker"][key] = w
        what = "SRAH trials" if key == "srah" else "paired trials (SRAH + BFS)"
        print(f"{what}: {w['trials_per_s']:,.0f} per second per core (CPU time), "
              f"{w['ms_per_trial']:.3f} ms each, all included; SRAH planning "
              f"{w['srah_plan_ms_per_trial']:.3f} ms per trial (wall), the paper's {paper_ms} ms")
    result["paper_srah_plan_ms"] = paper_ms
    save_report(args.save, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
