"""Timing of the grid planners: the SRAH plan (phi + weighted A*) on small and 256 x 256 maps.

Run from the repository root::

    python benchmarks/bench_grid.py --repeat 50
    python benchmarks/bench_grid.py --json

Every figure is the median over individually timed calls (``time.perf_counter``), after one
untimed warm-up call, so compilation and cache loading are not counted.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from grid import astar, dijkstra, phi, update_phi  # noqa: E402
from timing import fmt, samples  # noqa: E402
from srah_ompl.experiments.scenario import map_candidates  # noqa: E402
from srah_ompl.planners.registry import PLANNERS  # noqa: E402
from srah_ompl.worlds.map_input import MapError  # noqa: E402
from srah_ompl.worlds.movingai import load_movingai_map  # noqa: E402


def _in_map_path(name: str) -> Path:
    """``name`` in the first folder of SRAH_MAP_PATH that holds it (else as given)."""
    return next((p for p in map_candidates(name) if p.exists()), Path(name))


SRAH_WEIGHT = PLANNERS["srah"].defaults["weight"]
# The map is not shipped: it is looked up in the folders of SRAH_MAP_PATH, as scenarios do.
DEFAULT_MAP = "movingai/Berlin_1_256.map"


def paper_maps(count: int = 200, side: int = 15, density: float = 0.2) -> list[np.ndarray]:
    """The paper's random maps: seeds 0..count-1, corners (0, 0) and (side-1, side-1) free."""
    maps = []
    for seed in range(count):
        blocked = np.random.default_rng(seed).random((side, side)) < density
        blocked[0, 0] = blocked[side - 1, side - 1] = False
        maps.append(blocked)
    return maps


def largest_component(blocked: np.ndarray) -> np.ndarray:
    """The free cells (as (row, col) rows) of the largest 4-connected free region."""
    h, w = blocked.shape
    label = np.full((h, w), -1, dtype=np.int64)
    sizes = []
    for r0, c0 in np.argwhere(~blocked):
        if label[r0, c0] >= 0:
            continue
        k = len(sizes)
        label[r0, c0] = k
        queue = deque([(r0, c0)])
        size = 0
        while queue:
            r, c = queue.popleft()
            size += 1
            for rr, cc in ((r + 1, c), (r, c + 1), (r - 1, c), (r, c - 1)):
                if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc] and label[rr, cc] < 0:
                    label[rr, cc] = k
                    queue.append((rr, cc))
        sizes.append(size)
    return np.argwhere(label == int(np.argmax(sizes)))


def far_endpoints(blocked: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """Connected free cells nearest the (0, 0) and the opposite corner (first in row order)."""
    cells = largest_component(blocked)
    diagonal = cells.sum(axis=1)
    start = cells[int(np.argmin(diagonal))]
    goal = cells[int(np.argmax(diagonal))]
    return (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))


def timed(call: Callable[[], object], repeat: int) -> list[float]:
    """Seconds per call, one sample per call, after one warm-up call."""
    return samples([call], repeat)[0]


def srah(blocked: np.ndarray, start, goal, risk: np.ndarray | None = None):
    """The SRAH plan: weighted A* over phi, computing phi unless it is given."""
    if risk is None:
        risk = phi(blocked)
    return astar(blocked, start, goal, weight=SRAH_WEIGHT, phi=risk)


def bench_paper_maps(repeat: int) -> list[dict]:
    maps = paper_maps()
    risks = [phi(b) for b in maps]
    start, goal = (0, 0), (14, 14)
    plans = [srah(b, start, goal, p) for b, p in zip(maps, risks)]
    solved = sum(plan.found for plan in plans)
    expanded = statistics.median(plan.expanded for plan in plans)

    plan_t, phi_t, query_t = [], [], []
    for blocked, risk in zip(maps, risks):
        plan_t += timed(lambda: srah(blocked, start, goal), repeat)
        phi_t += timed(lambda: phi(blocked), repeat)
        query_t += timed(lambda: srah(blocked, start, goal, risk), repeat)
    note = f"{len(maps)} maps, {solved} solvable, median {expanded:.0f} expanded"
    return [
        row("15x15 rho0.2: SRAH plan (phi + A* w=1.2)", plan_t, note),
        row("15x15 rho0.2: phi", phi_t, ""),
        row("15x15 rho0.2: A* w=1.2 (phi given)", query_t, ""),
    ]


def bench_large_map(name: str, blocked: np.ndarray, repeat: int) -> list[dict]:
    start, goal = far_endpoints(blocked)
    risk = phi(blocked)
    rows = [row(f"{name}: full phi", timed(lambda: phi(blocked), repeat), "")]

    # A new obstacle on a free cell, removed again (untimed) after each run.
    free = np.argwhere(~blocked)
    cell = tuple(int(v) for v in free[len(free) // 2])
    work = blocked.copy()
    current = risk.copy()
    samples = []
    update_phi(current, work, [cell])
    for _ in range(repeat):
        work[cell] = True
        t0 = time.perf_counter()
        update_phi(current, work, [cell])
        samples.append(time.perf_counter() - t0)
        work[cell] = False
        update_phi(current, work, [cell])
    rows.append(row(f"{name}: update_phi, one new obstacle", samples, f"cell {cell}"))

    plan = srah(blocked, start, goal, risk)
    note = f"{start}->{goal}, cost {plan.cost:.1f}, {plan.expanded} expanded"
    samples = timed(lambda: srah(blocked, start, goal, risk), repeat)
    rows.append(row(f"{name}: SRAH query (A* w=1.2, phi given)", samples, note))
    samples = timed(lambda: srah(blocked, start, goal), repeat)
    rows.append(row(f"{name}: SRAH plan (phi + A* w=1.2)", samples, ""))

    for label, planner in [("A* w=1", astar), ("dijkstra", dijkstra)]:
        plan = planner(blocked, start, goal, phi=risk)
        note = f"cost {plan.cost:.1f}, {plan.expanded} expanded"
        samples = timed(lambda: planner(blocked, start, goal, phi=risk), repeat)
        rows.append(row(f"{name}: {label} (phi given)", samples, note))
    rows += bench_scipy(name, blocked, risk, start, goal, repeat)
    return rows


def bench_scipy(name: str, blocked, risk, start, goal, repeat: int) -> list[dict]:
    """scipy's compiled Dijkstra over the same 4-connected phi-weighted graph, for scale."""
    try:
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra
    except ImportError:
        return []
    h, w = blocked.shape
    index = np.arange(h * w).reshape(h, w)
    src, dst, cost = [], [], []
    for dr, dc in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        ok = ~blocked[r0:r1, c0:c1] & ~blocked[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        src.append(index[r0:r1, c0:c1][ok])
        dst.append(index[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        cost.append(1.0 + risk[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
    graph = csr_matrix(
        (np.concatenate(cost), (np.concatenate(src), np.concatenate(dst))), shape=(h * w, h * w)
    )
    s = index[start]
    g = index[goal]
    value = float(csgraph_dijkstra(graph, directed=True, indices=s)[g])
    samples = timed(lambda: csgraph_dijkstra(graph, directed=True, indices=s), repeat)
    note = f"one source to all cells; cost {value:.1f}"
    return [row(f"{name}: scipy csgraph dijkstra", samples, note)]


def row(name: str, samples: list[float], note: str) -> dict:
    return {"name": name, "median_s": statistics.median(samples), "n": len(samples), "note": note}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--repeat", type=int, default=30, help="timed calls per figure (per map on the 15x15 set)"
    )
    parser.add_argument(
        "--map",
        type=Path,
        default=_in_map_path(DEFAULT_MAP),
        help=f"Moving AI map to time (default: {DEFAULT_MAP} in a folder of SRAH_MAP_PATH)",
    )
    parser.add_argument("--json", action="store_true", help="print the results as JSON instead")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")

    rows = bench_paper_maps(args.repeat)
    random_map = np.random.default_rng(0).random((256, 256)) < 0.2
    rows += bench_large_map("random 256x256 rho0.2", random_map, args.repeat)
    skipped = None
    if args.map.is_file():
        try:
            blocked = load_movingai_map(args.map)
        except MapError as exc:
            parser.error(str(exc))
        rows += bench_large_map(args.map.stem, blocked, args.repeat)
    else:
        skipped = f"map {args.map} not found, skipped"

    if args.json:
        report = {"repeat": args.repeat, "rows": rows, "skipped": skipped}
        print(json.dumps(report, indent=2))
        return 0
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"{r['name']:<{width}}  {fmt(r['median_s']):>11}  {r['note']}")
    if skipped:
        print(skipped)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
