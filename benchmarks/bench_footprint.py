"""Timing of the exact disc robot on the TurtleBot3 map: set-up, checks, updates, plans.

Run from the repository root::

    python benchmarks/bench_footprint.py
    python benchmarks/bench_footprint.py --radii 0 1 2.1 5 --json

For each robot radius r (cells) it reports, against r = 0 in the same run:

* set-up: building the OMPL geometry (``RasterSpace``, which builds the disc footprint),
  the footprint alone, and the grid planners' planning map (``GridFootprint``);
* per-call cost of a state check and of motion checks of three lengths through OMPL's
  ``si.isValid`` / ``si.checkMotion`` (what the planners pay), and of the same callbacks
  called straight from Python (columns ending in K: the kernel plus the call overhead),
  and of the compiled motion kernel alone in one batch call (columns ending in B);
* an incremental map update (per changed cell) and the connectivity query (first call,
  which builds the components, and a cached call);
* one RRT* plan with an iteration budget (the time the engine would report).

Every figure is the median over individually timed repetitions after one untimed warm-up
call, so numba compilation and cache loading are not counted.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ompl import util as ou  # noqa: E402

from machine import cpu_model  # noqa: E402
from timing import median_s  # noqa: E402
from srah_ompl.base.footprint import DiscFootprint, GridFootprint, centre_blocked  # noqa: E402
from srah_ompl.base.planner import MapView  # noqa: E402
from srah_ompl.planners.ompl.planners import OmplPlanner  # noqa: E402
from srah_ompl.planners.ompl.space import RasterSpace  # noqa: E402
from srah_ompl.experiments.scenario import map_candidates  # noqa: E402
from srah_ompl.worlds.map_files import load_map  # noqa: E402

# The map is not shipped: it is looked up in the folders of SRAH_MAP_PATH, as scenarios do.
DEFAULT_MAP = "ros/turtlebot3_world/map.yaml"


def machine() -> str:
    cpu = cpu_model()
    import numba
    import shapely
    return (f"{cpu}; {os.cpu_count()} cores visible; {platform.system()} {platform.release()}; "
            f"Python {platform.python_version()}, numpy {np.__version__}, numba "
            f"{numba.__version__}, shapely {shapely.__version__}")


def per_call_us(fn, args: list, repeat: int = 5) -> float:
    """Median over ``repeat`` passes of the mean time per call of fn(*a) over ``args``."""
    def one_pass():
        for a in args:
            fn(*a)
    return median_s(one_pass, repeat) / len(args) * 1e6


def motions(rng, lo, hi, length: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n motions of the given length from uniform points of the box [lo, hi], clipped to it."""
    a = lo + rng.random((n, 2)) * (hi - lo)
    ang = rng.random(n) * 2 * np.pi
    b = a + length * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return a, np.clip(b, lo, hi)


def run(path: str, radii: list[float], repeat: int, plan_iters: int, seed: int,
        unknown_free: bool = False) -> dict:
    ou.setLogLevel(ou.LOG_NONE)
    blocked = load_map(path, unknown_free=unknown_free).blocked
    h, w = blocked.shape
    free = np.argwhere(~blocked)
    lo = free.min(axis=0)[::-1].astype(float)  # (x, y) of the free cells' bounding box
    hi = free.max(axis=0)[::-1].astype(float) + 1.0
    rng = np.random.default_rng(seed)
    states = [tuple(p) for p in lo + rng.random((20_000, 2)) * (hi - lo)]
    segs = {L: motions(rng, lo, hi, L, 10_000) for L in (1.0, 10.0, 100.0)}
    flips = [tuple(c) for c in free[rng.choice(len(free), 200, replace=False)]]
    out = {"machine": machine(), "map": path, "shape": [h, w],
           "blocked_fraction": float(blocked.mean()), "radii": {}}

    for r in radii:
        res: dict = {}
        res["setup_space_ms"] = median_s(lambda: RasterSpace(blocked, robot_radius=r), repeat) * 1e3
        res["setup_footprint_ms"] = median_s(lambda: DiscFootprint(blocked, r), repeat) * 1e3
        res["setup_grid_ms"] = median_s(lambda: GridFootprint(blocked, r), repeat) * 1e3
        space = RasterSpace(blocked, robot_radius=r)
        si = space.si
        st = [space.make_state(*p) for p in states]
        res["state_check_us"] = per_call_us(si.isValid, [(s,) for s in st])
        res["state_kernel_us"] = per_call_us(space.state_valid, [(s,) for s in st])
        res["state_valid_fraction"] = float(np.mean([si.isValid(s) for s in st]))
        for L, (a, b) in segs.items():
            sa = [space.make_state(*p) for p in a]
            sb = [space.make_state(*p) for p in b]
            pairs = list(zip(sa, sb))
            res[f"motion_check_len{L:g}_us"] = per_call_us(si.checkMotion, pairs)
            res[f"motion_kernel_len{L:g}_us"] = per_call_us(space.motion_validator.checkMotion,
                                                            pairs)
            res[f"motion_valid_fraction_len{L:g}"] = float(np.mean([si.checkMotion(*p) for p in pairs]))
            # The compiled kernel alone, per motion, in one batch call (no Python per call).
            res[f"motion_batch_len{L:g}_us"] = median_s(lambda: space.segments_valid(a, b),
                                                        repeat) / len(a) * 1e6

        # Incremental update: block then free 200 free cells, one at a time.
        live = blocked.copy()
        fp, gf = space.footprint, GridFootprint(blocked, r)

        def flip_all(apply) -> None:  # every cell of flips blocked, then freed again
            for value in (True, False):
                for c in flips:
                    live[c] = value
                    apply(live, [c])

        per_cell = 2 * len(flips)
        res["update_space_us_per_cell"] = median_s(lambda: flip_all(space.apply_changes), 1) / per_cell * 1e6
        res["update_grid_us_per_cell"] = median_s(lambda: flip_all(gf.apply_changes), 1) / per_cell * 1e6

        # Connectivity: the first query builds the components, later ones are cached.
        centres = np.argwhere(~centre_blocked(blocked, r))
        pick = np.random.default_rng(seed + 1)
        a, b = centres[pick.choice(len(centres), 2, replace=False)]
        p, q = (a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5)
        fp.apply_changes(live, [flips[0]])  # make sure the cache is empty
        t0 = time.perf_counter()
        fp.connected(p, q)
        res["connected_first_ms"] = (time.perf_counter() - t0) * 1e3
        res["connected_cached_us"] = per_call_us(fp.connected, [(p, q)] * 200)

        # One plan of RRT* under the risk objective with an iteration budget, as the engine
        # times it (the set-up happens inside plan()).
        for _ in range(200):
            a, b = centres[pick.choice(len(centres), 2, replace=False)]
            p = (a[1] + 0.5, a[0] + 0.5)
            if np.hypot(*(a - b)) > 40 and fp.connected(p, (b[1] + 0.5, b[0] + 0.5)):
                break
        planner = OmplPlanner("rrtstar", "risk", budget=plan_iters, robot_radius=r)
        planner.reset(blocked.copy(), seed)
        planner.plan(MapView(blocked=blocked.copy()), p, (int(b[0]), int(b[1])))  # warm-up
        planner.reset(blocked.copy(), seed)
        t0 = time.perf_counter()
        path = planner.plan(MapView(blocked=blocked.copy()), p, (int(b[0]), int(b[1])))
        res["plan_rrtstar_ms"] = (time.perf_counter() - t0) * 1e3
        res["plan_solved"] = path is not None
        out["radii"][repr(r)] = res

    base = out["radii"][repr(radii[0])]
    for res in out["radii"].values():
        res["ratios_vs_first"] = {k: (res[k] / base[k] if base[k] else float("nan"))
                                  for k in res if k.endswith(("_ms", "_us", "_us_per_cell"))}
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--map", default=str(next((p for p in map_candidates(DEFAULT_MAP)
                                               if p.exists()), Path(DEFAULT_MAP))))
    ap.add_argument("--radii", type=float, nargs="+", default=[0.0, 0.5, 1.0, 2.1, 5.0, 10.0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--plan-iterations", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--unknown-free", action="store_true", help="unknown cells are free")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if not Path(args.map).exists():
        sys.exit(f"no map at {args.map}")
    radii = args.radii if args.radii[0] == 0.0 else [0.0] + args.radii
    out = run(args.map, radii, args.repeat, args.plan_iterations, args.seed, args.unknown_free)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"machine: {out['machine']}")
    print(f"map: {out['map']} {out['shape'][0]}x{out['shape'][1]}, "
          f"{100 * out['blocked_fraction']:.1f}% blocked")
    cols = [("setup_space_ms", "space ms"), ("setup_footprint_ms", "disc ms"),
            ("setup_grid_ms", "grid ms"), ("state_check_us", "state us"),
            ("state_kernel_us", "stateK us"), ("motion_check_len1_us", "mot1 us"),
            ("motion_check_len10_us", "mot10 us"), ("motion_check_len100_us", "mot100 us"),
            ("motion_kernel_len1_us", "mot1K us"), ("motion_kernel_len10_us", "mot10K us"),
            ("motion_kernel_len100_us", "mot100K us"), ("motion_batch_len1_us", "mot1B us"),
            ("motion_batch_len100_us", "mot100B us"), ("update_space_us_per_cell", "upd us"),
            ("update_grid_us_per_cell", "gupd us"), ("connected_first_ms", "conn ms"),
            ("connected_cached_us", "connc us"), ("plan_rrtstar_ms", "plan ms")]
    print("r".rjust(6) + "".join(name.rjust(11) for _, name in cols))
    for r, res in out["radii"].items():
        print(f"{float(r):6.2f}" + "".join(f"{res[k]:11.3f}" for k, _ in cols))
    print("ratio vs r = 0")
    for r, res in out["radii"].items():
        print(f"{float(r):6.2f}" + "".join(f"{res['ratios_vs_first'][k]:11.2f}" for k, _ in cols))
    print("valid fractions (state, motions of length 1 / 10 / 100); plans solved")
    for r, res in out["radii"].items():
        print(f"{float(r):6.2f}  {res['state_valid_fraction']:.3f}  "
              f"{res['motion_valid_fraction_len1']:.3f} {res['motion_valid_fraction_len10']:.3f} "
              f"{res['motion_valid_fraction_len100']:.3f}  {res['plan_solved']}")


if __name__ == "__main__":
    main()
