"""Timing on benchmark maps: large optimal queries, `srah scen` on Berlin, D* Lite replans.

Run from the repository root::

    python benchmarks/bench_maps.py
    python benchmarks/bench_maps.py --json

1. An optimal (A*, w = 1) query on a 512 x 512 map. No such map is at hand,
   so a perfect maze is generated deterministically (a depth-first spanning tree of a
   255 x 255 cell lattice from ``numpy.random.default_rng(0)``, walls in between, padded
   to 512 x 512), and a random map (density 0.2, seed 0) is timed too. Corridors of width
   one allow no diagonal move, so the maze's 4- and 8-connected optima coincide. Endpoints:
   the connected free cells nearest two opposite corners. Target: median <= 50 ms.
2. ``srah scen`` over all 1,010 problems of Berlin_1_256.scen (A*, 8-connected), wall
   time of the whole command (a fresh interpreter: imports and map loading included) and
   of :func:`srah_ompl.experiments.scen.run_scen` alone. Target: < 10 s.
3. D* Lite on 256 x 256 maps: the agent walks its plan; every few steps up to 5 free cells
   around it become blocked, one of them its next step, so it must replan. A replan
   (phi update + D* Lite update + plan) is timed against a fresh D* Lite search on the
   updated map (phi + search from scratch) and against compiled A* (phi update + A*), for
   unit costs and for the cost 1 + phi. Target: replans >= 10 x cheaper than fresh D* Lite.

Every figure is a median over individually timed calls (``time.perf_counter``), after an
untimed warm-up, so compilation and cache loading are not counted (except in the whole
command of item 2, which is the point there).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import grid  # noqa: E402
from timing import samples  # noqa: E402
from grid.components import label_components  # noqa: E402
from grid.dstar_lite import DStarLite  # noqa: E402
from srah_ompl.experiments.scen import run_scen  # noqa: E402
from srah_ompl.experiments.scenario import map_candidates  # noqa: E402
from srah_ompl.worlds.movingai import load_movingai_map  # noqa: E402
from srah_ompl.worlds.world import maze  # noqa: E402


def _in_map_path(name: str) -> Path:
    """``name`` in the first folder of SRAH_MAP_PATH that holds it (else as given)."""
    return next((p for p in map_candidates(name) if p.exists()), Path(name))


# The same data folder as benchmarks/bench_grid.py's default map.
# The maps are not shipped: they are looked up in the folders of SRAH_MAP_PATH, as scenarios do.
DEFAULT_MOVINGAI = "movingai"


def maze_512() -> np.ndarray:
    out = np.ones((512, 512), bool)
    out[:511, :511] = maze(255, seed=0)
    return out


def far_endpoints(blocked: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """Free cells of the largest region nearest (0, 0) and nearest the opposite corner."""
    labels, sizes = label_components(blocked)
    cells = np.argwhere(labels == int(np.argmax(sizes)))
    s = cells[int(np.argmin(cells.sum(axis=1)))]
    g = cells[int(np.argmax(cells.sum(axis=1)))]
    return (int(s[0]), int(s[1])), (int(g[0]), int(g[1]))


def timed(call, repeat: int) -> list[float]:
    return samples([call], repeat)[0]


def row(name: str, seconds: list[float], note: str = "") -> dict:
    return {"name": name, "median_ms": 1e3 * statistics.median(seconds), "n": len(seconds),
            "note": note}


def bench_large(repeat: int) -> list[dict]:
    rows = []
    random_map = np.random.default_rng(0).random((512, 512)) < 0.2
    for name, blocked in (("maze 512x512 (generated, seed 0)", maze_512()),
                          ("random 512x512 rho0.2 seed 0", random_map)):
        start, goal = far_endpoints(blocked)
        for connectivity in (4, 8):
            plan = grid.astar(blocked, start, goal, connectivity=connectivity)
            samples = timed(lambda: grid.astar(blocked, start, goal, connectivity=connectivity), repeat)
            rows.append(row(f"{name}: A* {connectivity}-conn", samples,
                            f"{start}->{goal}, cost {plan.cost:.1f}, {plan.expanded} expanded"))
    return rows


def bench_scen(folder: Path) -> list[dict]:
    scen = folder / "Berlin_1_256.scen"
    if not scen.is_file():
        return []
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "srah_ompl", "scen", str(scen), "--json"],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    whole = time.perf_counter() - t0
    doc = json.loads(out.stdout)
    run_scen(scen, limit=5)  # warm up
    t0 = time.perf_counter()
    report = run_scen(scen)
    inner = time.perf_counter() - t0
    note = (f"n {doc['n']}, solved {doc['solved']}, max |err| {doc['max_abs_error']:.2g}, "
            f"median {doc['median_ms']:.3f} ms, p95 {doc['p95_ms']:.3f} ms per query")
    return [
        {"name": "srah scen Berlin_1_256.scen (whole command)", "total_s": whole, "note": note},
        {"name": "run_scen Berlin_1_256.scen (in process)", "total_s": inner,
         "note": f"{report['n']} problems"},
    ]


def _events(blocked, cells, step, rng, goal, k):
    """Up to k free cells around the agent's cell, the next step of its plan first."""
    here = tuple(int(v) for v in cells[step])
    ahead = tuple(int(v) for v in cells[step + 1])
    r, c = here
    h, w = blocked.shape
    around = [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
              if (dr, dc) != (0, 0) and 0 <= r + dr < h and 0 <= c + dc < w
              and not blocked[r + dr, c + dc] and (r + dr, c + dc) not in (ahead, goal)]
    rng.shuffle(around)
    return here, [ahead] + around[: int(rng.integers(0, k))]


def bench_dstar(name: str, blocked0: np.ndarray, use_phi: bool, connectivity: int = 8,
                events: int = 40, every: int = 6) -> list[dict]:
    blocked = blocked0.copy()
    start, goal = far_endpoints(blocked)
    risk = grid.phi(blocked) if use_phi else None
    d = DStarLite(blocked, goal, phi=risk, connectivity=connectivity)
    t0 = time.perf_counter()
    plan = d.plan(start)
    first = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    replan_t, fresh_t, astar_t, replan_x, fresh_x = [], [], [], [], []
    grid.astar(blocked, start, goal, phi=risk, connectivity=connectivity)  # warm up
    attempts = 0
    while len(replan_t) < events and attempts < 4 * events:
        attempts += 1
        if len(plan.cells) <= every + 2:
            break
        here, changed = _events(blocked, plan.cells, every, rng, goal, 5)
        if changed[0] == goal:
            break
        for cell in changed:
            blocked[cell] = True
        # incremental: phi update + D* Lite update + plan
        t0 = time.perf_counter()
        if use_phi:
            grid.update_phi(risk, blocked, changed)
        d.update(changed, blocked, risk)
        new_plan = d.plan(here)
        elapsed = time.perf_counter() - t0
        if not new_plan.found:
            # Walled in: take the obstacles back (untimed) and draw other ones.
            for cell in changed:
                blocked[cell] = False
            if use_phi:
                grid.update_phi(risk, blocked, changed)
            d.update(changed, blocked, risk)
            plan = d.plan(tuple(int(v) for v in plan.cells[0]))
            continue
        plan = new_plan
        replan_t.append(elapsed)
        replan_x.append(plan.expanded)
        # from scratch: phi + a new D* Lite search
        t0 = time.perf_counter()
        fresh_phi = grid.phi(blocked) if use_phi else None
        fresh = DStarLite(blocked, goal, phi=fresh_phi, connectivity=connectivity).plan(here)
        fresh_t.append(time.perf_counter() - t0)
        fresh_x.append(fresh.expanded)
        # compiled A* on the same costs (phi kept incrementally, as the grid planners do)
        t0 = time.perf_counter()
        if use_phi:
            grid.update_phi(risk.copy(), blocked, changed)
        ref = grid.astar(blocked, here, goal, phi=risk, connectivity=connectivity)
        astar_t.append(time.perf_counter() - t0)
        assert abs(ref.cost - plan.cost) <= 1e-6 * max(1.0, ref.cost), (ref.cost, plan.cost)
        assert abs(fresh.cost - plan.cost) <= 1e-6 * max(1.0, ref.cost)
    cost = "1 + phi" if use_phi else "unit"
    label = f"{name}: D* Lite {connectivity}-conn, {cost}"
    speed = statistics.median(fresh_t) / statistics.median(replan_t)
    total = sum(fresh_t) / sum(replan_t)
    return [
        row(f"{label}: first search", [first], f"{start}->{goal}"),
        row(f"{label}: replan (<= 5 new obstacles)", replan_t,
            f"median {statistics.median(replan_x):.0f} expanded, max {max(replan_x)}; "
            f"{len(replan_t)} replans, slowest {1e3 * max(replan_t):.1f} ms"),
        row(f"{label}: fresh D* Lite on the new map", fresh_t,
            f"median {statistics.median(fresh_x):.0f} expanded; speedup of replans: "
            f"{speed:.1f}x (medians), {total:.1f}x (totals)"),
        row(f"{label}: compiled A* on the new map", astar_t,
            f"A* / replan time: {statistics.median(astar_t) / statistics.median(replan_t):.2f}"),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="timed calls per query figure")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument(
        "--movingai", type=Path, default=_in_map_path(DEFAULT_MOVINGAI),
        help=f"folder with Berlin_1_256.map/.scen (default: {DEFAULT_MOVINGAI} in a folder of "
             "SRAH_MAP_PATH); its figures are skipped without it")
    args = parser.parse_args(argv)
    rows = bench_large(args.repeat)
    rows += bench_scen(args.movingai)
    maps = [("random 256x256 rho0.2", np.random.default_rng(0).random((256, 256)) < 0.2)]
    berlin = args.movingai / "Berlin_1_256.map"
    if berlin.is_file():
        maps.append(("Berlin_1_256", load_movingai_map(berlin)))
    for name, blocked in maps:
        for use_phi in (False, True):
            rows += bench_dstar(name, blocked, use_phi)
    if args.json:
        print(json.dumps({"rows": rows}, indent=2))
        return 0
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        value = f"{r['median_ms']:9.3f} ms" if "median_ms" in r else f"{r['total_s']:9.3f} s "
        print(f"{r['name']:<{width}}  {value}  {r['note']}")
    if not berlin.is_file():
        print(f"{berlin} not found: Berlin figures skipped")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
