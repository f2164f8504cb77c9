"""Benchmarks of the continuous (OMPL) planners: callback rates and budget ladders.

(a) RRT* iterations per second with the project's validity checker, exact motion validator
    and risk objective, against RRT* with OMPL's C++ path-length objective and C++ all-valid
    checker, on the same 15 x 15 paper map, same process, same seed; also with Python
    objectives that do no work or only read the two states (the floor of the callback
    overhead), and the number of motionCost callbacks per iteration.
(b) motionCost and checkMotion calls per second on a three-cell segment as OMPL calls them
    (from C++: ``PathGeometric.cost`` and ``PathGeometric.check`` loop over a long path),
    and the raw kernels called from Python.
(c) Per planner, the smallest iteration budget in a ladder at which >= 95% of static paper
    maps (15 x 15, rho = 0.2 Bernoulli from ``np.random.default_rng(seed)``, cells (0, 0)
    and (14, 14) free, only maps with a 4-connected path) are solved at the first try, and
    the median planning time at that budget.
(d) PRM*'s multi-query advantage: the time of a replan after a cell on the path is blocked,
    with the roadmap kept across replans against rebuilt for every plan.

Usage: python benchmarks/bench_ompl.py [--maps 40] [--objective risk] [--json out.json]
       [--skip-ladder] [--planners rrtstar,fmt]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from collections import deque

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from ompl import base as ob  # noqa: E402
from ompl import geometric as og  # noqa: E402
from ompl import util as ou  # noqa: E402

from srah_ompl import raster  # noqa: E402
from srah_ompl.base.planner import MapView  # noqa: E402
from srah_ompl.planners.ompl.objective import RiskField, RiskObjective, length_objective  # noqa: E402
from srah_ompl.planners.registry import PLANNERS as REGISTRY  # noqa: E402
from srah_ompl.planners.ompl.planners import OmplPlanner  # noqa: E402
from srah_ompl.planners.ompl.space import RasterSpace  # noqa: E402

N = 15
RHO = 0.2
LADDER = (250, 500, 1000, 2000, 4000, 8000)


def paper_map(seed: int, n: int = N, rho: float = RHO) -> np.ndarray:
    rng = np.random.default_rng(seed)
    blocked = rng.random((n, n)) < rho
    blocked[0, 0] = blocked[n - 1, n - 1] = False
    return blocked


def connected4(blocked: np.ndarray) -> bool:
    """Whether a 4-connected path joins cell (0, 0) and the opposite corner."""
    h, w = blocked.shape
    seen = np.zeros_like(blocked)
    seen[0, 0] = True
    todo = deque([(0, 0)])
    while todo:
        r, c = todo.popleft()
        if (r, c) == (h - 1, w - 1):
            return True
        for rr, cc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc] and not seen[rr, cc]:
                seen[rr, cc] = True
                todo.append((rr, cc))
    return False


def solvable_maps(count: int) -> list[tuple[int, np.ndarray]]:
    out, seed = [], 0
    while len(out) < count:
        b = paper_map(seed)
        if connected4(b):
            out.append((seed, b))
        seed += 1
    return out


# -- (a) RRT* iteration rate ------------------------------------------------------------------


def _rrtstar_rate(si, objective, iterations: int, seed: int, knearest: bool = True) -> tuple[float, bool]:
    ou.RNG.setSeed(seed)
    planner = og.RRTstar(si)
    planner.setKNearest(knearest)
    pdef = ob.ProblemDefinition(si)
    a, g = si.allocState(), si.allocState()
    a[0], a[1], g[0], g[1] = 0.5, 0.5, N - 0.5, N - 0.5
    pdef.setStartAndGoalStates(a, g)
    pdef.setOptimizationObjective(objective)
    planner.setProblemDefinition(pdef)
    planner.setup()
    count = [0]

    def fn():
        count[0] += 1
        return count[0] > iterations

    t0 = time.perf_counter()
    planner.solve(ob.PlannerTerminationCondition(fn))
    dt = time.perf_counter() - t0
    return iterations / dt, pdef.hasExactSolution()


class _NoWorkObjective(ob.PathLengthOptimizationObjective):
    """A Python objective that does no work (the same base class as RiskObjective): the
    floor of the callback overhead."""

    def motionCost(self, s1, s2):  # noqa: N802
        return ob.Cost(1.0)

    def stateCost(self, s):  # noqa: N802
        return ob.Cost(1.0)


class _ReadOnlyObjective(_NoWorkObjective):
    """A Python objective that only reads the two states' coordinates."""

    def motionCost(self, s1, s2):  # noqa: N802
        s1[0], s1[1], s2[0], s2[1]
        return ob.Cost(1.0)


def _motion_cost_calls(space, field, iterations: int, seed: int, knearest: bool) -> float:
    """motionCost callbacks per RRT* iteration (the risk objective, counted)."""
    obj = RiskObjective(space.si, field)
    fast, calls = obj.motionCost, [0]

    def counted(s1, s2):
        calls[0] += 1
        return fast(s1, s2)

    obj.motionCost = counted
    _rrtstar_rate(space.si, obj, iterations, seed, knearest)
    return calls[0] / iterations


def bench_rrtstar(iterations: int = 2000, seed: int = 1, repeats: int = 7, knearest: bool = True) -> dict:
    blocked = next(b for _, b in solvable_maps(1))
    space, field = RasterSpace(blocked), RiskField(blocked)
    plain = ob.RealVectorStateSpace(2)
    plain.setBounds(0.0, float(N))
    si_cpp = ob.SpaceInformation(plain)
    si_cpp.setStateValidityChecker(ob.AllValidStateValidityChecker(si_cpp))
    si_cpp.setup()
    runs = {
        "ours: raster checker + exact validator + risk objective":
            lambda: _rrtstar_rate(space.si, RiskObjective(space.si, field), iterations, seed, knearest),
        "ours, C++ length objective":
            lambda: _rrtstar_rate(space.si, length_objective(space.si), iterations, seed, knearest),
        "ours, Python objective doing no work":
            lambda: _rrtstar_rate(space.si, _NoWorkObjective(space.si), iterations, seed, knearest),
        "ours, Python objective only reading the states":
            lambda: _rrtstar_rate(space.si, _ReadOnlyObjective(space.si), iterations, seed, knearest),
        "C++: all-valid checker + C++ length objective":
            lambda: _rrtstar_rate(si_cpp, length_objective(si_cpp), iterations, seed, knearest),
    }
    for fn in runs.values():
        fn()  # warm-up (compilation, caches)
    rates: dict[str, list[float]] = {label: [] for label in runs}
    for _ in range(repeats):  # interleaved, so that drifting machine load hits all alike
        for label, fn in runs.items():
            rates[label].append(fn()[0])
    out = {label: statistics.median(r) for label, r in rates.items()}
    keys = list(runs)
    cpp = out[keys[4]]
    out["ratio ours / C++"] = out[keys[0]] / cpp
    out["ratio no-work Python objective / C++"] = out[keys[2]] / cpp
    out["ratio reading-only Python objective / C++"] = out[keys[3]] / cpp
    out["motionCost calls per iteration"] = _motion_cost_calls(space, field, iterations, seed, knearest)
    return out


# -- (b) callback rates -----------------------------------------------------------------------


def bench_callbacks(n: int = 200_000) -> dict:
    blocked = np.zeros((N, N), bool)
    blocked[7, 7] = blocked[9, 3] = True  # some risk around the segment
    space, field = RasterSpace(blocked), RiskField(blocked)
    obj = RiskObjective(space.si, field)
    p, q = (3.5, 3.5), (4.6, 4.2)  # crosses x = 4 and y = 4: three cells
    assert len(raster.traverse(p, q, (N, N))) == 3
    a, b = space.make_state(*p), space.make_state(*q)
    path = og.PathGeometric(space.si)
    for i in range(n + 1):
        path.append(a if i % 2 == 0 else b)
    t0 = time.perf_counter()
    ok = path.check()
    dt_check = time.perf_counter() - t0
    assert ok
    t0 = time.perf_counter()
    path.cost(obj)
    dt_cost = time.perf_counter() - t0
    out = {
        "checkMotion calls/s (from C++)": n / dt_check,
        "motionCost calls/s (from C++)": n / dt_cost,
    }
    for label, objective in (("no-work objective", _NoWorkObjective(space.si)),
                             ("reading-only objective", _ReadOnlyObjective(space.si)),
                             ("risk objective", obj)):
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            path.cost(objective)
            best = min(best, time.perf_counter() - t0)
        out[f"motionCost ns per call (from C++), {label}"] = best / n * 1e9
    flat_list = blocked.ravel().tolist()
    flat_u8 = blocked.ravel().astype(np.uint8)
    cost_list = field.cost.tolist()
    m = 100_000
    for label, fn, grid in (
        ("motion_valid interpreted (list)", raster.motion_valid, flat_list),
        ("motion_valid compiled (array)", raster.motion_valid_compiled, flat_u8),
        ("motion_cost interpreted (list)", raster.motion_cost, cost_list),
        ("motion_cost compiled (array)", raster.motion_cost_compiled, field.cost),
    ):
        fn(*p, *q, grid, N, N)
        t0 = time.perf_counter()
        for _ in range(m):
            fn(3.5, 3.5, 4.6, 4.2, grid, N, N)
        out[f"{label} calls/s from Python"] = m / (time.perf_counter() - t0)
    return out


# -- (c) budget ladder ------------------------------------------------------------------------


def bench_ladder(planners, maps: int, objective: str, ladder=LADDER, target: float = 0.95) -> dict:
    cases = solvable_maps(maps)
    out = {}
    for name in planners:
        row = {"budget": None, "success": None, "median_ms": None, "tried": []}
        for budget in ladder:
            times, solved = [], 0
            for seed, blocked in cases:
                planner = OmplPlanner(name, objective, budget=budget)
                planner.reset(blocked, seed)
                t0 = time.perf_counter()
                path = planner.plan(MapView(blocked=blocked.copy()), (0.5, 0.5), (N - 1, N - 1))
                times.append((time.perf_counter() - t0) * 1e3)
                solved += path is not None
            rate = solved / len(cases)
            row["tried"].append({"budget": budget, "success": rate, "median_ms": statistics.median(times)})
            print(f"  {name:17s} budget {budget:5d}: {rate:6.1%} solved, median {statistics.median(times):8.1f} ms",
                  flush=True)
            if rate >= target:
                row.update(budget=budget, success=rate, median_ms=statistics.median(times))
                break
        out[name] = row
    return out


# -- (d) PRM* multi-query advantage ------------------------------------------------------------


def bench_replans(maps: int, budget: int = 2000, objective: str = "risk") -> dict:
    """Plan, block a cell on the path, replan: roadmap kept (reuse) or rebuilt each time."""
    cases = solvable_maps(maps)
    out = {}
    for reuse in (True, False):
        first_ms, replan_ms, solved, tried = [], [], 0, 0
        for seed, blocked in cases:
            planner = OmplPlanner("prmstar", objective, budget=budget, reuse_roadmap=reuse)
            planner.reset(blocked, seed)
            view = MapView(blocked=blocked.copy())
            t0 = time.perf_counter()
            first = planner.plan(view, (0.5, 0.5), (N - 1, N - 1))
            first_ms.append((time.perf_counter() - t0) * 1e3)
            if first is None:
                continue
            cells = [raster.cell_of(x, y, N, N) for x, y in first.points[1:-1]]
            cells = [c for c in cells if c not in ((0, 0), (N - 1, N - 1))]
            if not cells:
                continue
            cell = cells[len(cells) // 2]
            view.blocked[cell] = True
            view.changes.append(cell)
            tried += 1
            t0 = time.perf_counter()
            second = planner.plan(view, (0.5, 0.5), (N - 1, N - 1))
            replan_ms.append((time.perf_counter() - t0) * 1e3)
            solved += second is not None
        key = "reuse" if reuse else "rebuild"
        out[key] = {"first_median_ms": statistics.median(first_ms),
                    "replan_median_ms": statistics.median(replan_ms) if replan_ms else None,
                    "replans": tried, "replans_solved": solved}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", type=int, default=40, help="solvable paper maps in the ladder (40)")
    ap.add_argument("--objective", default="risk", choices=["risk", "length"])
    ap.add_argument("--planners", default=",".join(n for n, s in REGISTRY.items() if s.continuous))
    ap.add_argument("--iterations", type=int, default=2000, help="RRT* iterations in (a)")
    ap.add_argument("--skip-ladder", action="store_true")
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = ap.parse_args(argv)
    ou.setLogLevel(ou.LOG_NONE)

    results: dict = {}
    for knearest, key, what in ((True, "rrtstar_rate", "OMPL default: k-nearest rewiring"),
                                (False, "rrtstar_rate_radius", "setKNearest(False): radius rewiring")):
        print(f"(a) RRT* iterations/s, {N} x {N} paper map, {args.iterations} iterations, same seed, {what}")
        results[key] = bench_rrtstar(args.iterations, knearest=knearest)
        for k, v in results[key].items():
            print(f"  {k:66s} {v:12.3f}" if "ratio" in k or "per" in k else f"  {k:66s} {v:12,.0f}")
    print("(b) callbacks on a three-cell segment")
    results["callbacks"] = bench_callbacks()
    for k, v in results["callbacks"].items():
        print(f"  {k:66s} {v:12,.0f}")
    if not args.skip_ladder:
        planners = [p for p in args.planners.split(",") if p]
        print(f"(c) budget ladder {list(LADDER)}, {args.maps} solvable maps, objective {args.objective}")
        results["ladder"] = bench_ladder(planners, args.maps, args.objective)
        print(f"  {'planner':17s} {'budget':>7s} {'solved':>7s} {'median ms':>10s}")
        for name, row in results["ladder"].items():
            if row["budget"] is None:
                print(f"  {name:17s} {'none':>7s}")
            else:
                print(f"  {name:17s} {row['budget']:7d} {row['success']:7.1%} {row['median_ms']:10.1f}")
    print(f"(d) PRM* replan after a cell on the path is blocked, {args.maps} maps, budget 2000")
    results["prm_replans"] = bench_replans(args.maps, objective=args.objective)
    for key, row in results["prm_replans"].items():
        print(f"  {key:8s} first plan {row['first_median_ms']:7.1f} ms, replan "
              f"{row['replan_median_ms']:7.1f} ms, {row['replans_solved']}/{row['replans']} solved")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    sys.stdout.flush()
    os._exit(0)  # skip interpreter teardown: the bindings print leak reports at exit


if __name__ == "__main__":
    main()
