"""Our grid planners against peers: scipy's Dijkstra, networkx's A*, a plain heapq A*.

Run from the repository root::

    python benchmarks/bench_peers.py              # the full run (a few minutes)
    python benchmarks/bench_peers.py --quick      # fewer maps, events and repeats
    python benchmarks/bench_peers.py --markdown   # the tables as Markdown (as in README.md)
    python benchmarks/bench_peers.py --json
    python benchmarks/bench_peers.py --save benchmarks/results/peers.json
    python benchmarks/bench_peers.py --readme benchmarks/results/peers.json README.md

The README shows the committed run (``benchmarks/results/peers.json``) as written by
``--readme``; a test checks that the two agree.

What is timed (``time.perf_counter``; every figure is the median over repeated calls after
one untimed warm-up call; D* Lite's first search and A* alternate call by call, so that a
burst of load on the shared machine falls on both):

1. Peers, 4-connected, on the paper's 15 x 15 maps (random, density 0.2, start (0, 0), goal
   (14, 14), the solvable ones of seeds 0..N-1; times summed over the maps), a 64 x 64 random
   map, Berlin_1_256 (Moving AI; looked up in the folders of SRAH_MAP_PATH, and skipped
   with a note when absent) and a 512 x 512 random map (density 0.2; endpoints: the free
   cells of the largest region nearest two opposite corners). Ours: ``grid.astar`` on unit costs; SRAH
   (``grid.phi`` + ``grid.astar(weight=1.2, phi=...)``); D* Lite's first search (building
   the planner included) and its replans after 5 new obstacles, on unit costs and on
   ``length * (1 + phi)``. Peers: (a) ``scipy.sparse.csgraph.dijkstra`` from the start on a
   prebuilt CSR graph (its build time shown apart, not in the ratio), (b) ``networkx``'s
   ``astar_path`` on a prebuilt grid graph, (c) a plain ``heapq`` A* written here with our
   tie-breaking. For SRAH, scipy and networkx solve the same risk cost optimally and the
   heapq A* runs SRAH's weighted search; for a replan each peer searches the updated map
   from scratch. A ratio is the peer's time over ours (above 1: ours is faster).
2. D* Lite against our A* on random 64 x 64, 256 x 256, 512 x 512 maps (density 0.2, seeds
   0..S-1, times summed over the seeds; S = 12 on 64 x 64, where a map costs little and
   most draws of 20 obstacles wall the agent in, so that k = 20 rests on more than a few
   events there, and 3 otherwise) and Berlin_1_256, 4- and 8-connected, both costs:
   the first search over A*'s (target <= 1.5), and A*'s time from scratch over a replan
   after k = 1, 5, 20 new obstacles (target >= 5 on 256 x 256 and 512 x 512, >= 1 on
   64 x 64).
3. Growth: A* and a D* Lite replan (k = 5) against the map size, 32 to 512, and the
   exponent of a least-squares fit of log time against log cells.

Replans: the agent follows its plan; at each event k free cells are blocked on and around
the plan a few cells ahead of the agent (the first on the plan itself), the agent walks 3
steps, and D* Lite is updated (``update``) and asked for a plan (``plan``): those two calls
are timed. Events that would wall the agent in are drawn again. The events are recorded
once and replayed on fresh planners for the repeats; A* and the peers are timed on the map
as it is after each event. phi after an event is updated with ``grid.update_phi`` outside
the timings (the same for every planner; a few microseconds).

Every implementation's path cost is checked against ours (within 1e-9) before anything is
timed; a mismatch aborts the benchmark with exit code 1.
"""

from __future__ import annotations

import argparse
import heapq
import json
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
for folder in (ROOT, ROOT / "benchmarks"):
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))

import grid  # noqa: E402
from machine import cpu_model  # noqa: E402
from timing import fmt, median_s, medians  # noqa: E402
from readme_block import output_options, save_report, write_readme_block  # noqa: E402
from bench_grid import DEFAULT_MAP, _in_map_path, far_endpoints, paper_maps  # noqa: E402
from grid.dstar_lite import DStarLite  # noqa: E402
from srah_ompl.worlds.map_input import MapError  # noqa: E402
from srah_ompl.worlds.movingai import load_movingai_map  # noqa: E402

SRAH_WEIGHT = 1.2
BLOCK = "peers"  # the README block (between <!-- results:peers --> markers)
RESULTS = ROOT / "benchmarks" / "results" / "peers.json"  # the committed run
SQRT2 = math.sqrt(2.0)
TOL = 1e-9
STEPS = 3  # the agent's steps between events
AHEAD = 3  # the first new obstacle lies this many plan cells beyond the agent's new cell


class Mismatch(RuntimeError):
    """Two implementations found different path costs."""


def check(label: str, ours: float, theirs: float) -> None:
    if not (abs(ours - theirs) <= TOL or (math.isinf(ours) and math.isinf(theirs))):
        raise Mismatch(f"{label}: cost {theirs!r} differs from ours {ours!r}")


# ----------------------------------------------------------------------- timing


def timed_calls(calls: list[Callable[[], object]], repeat: int,
                budget: float = 1.0) -> list[float]:
    """The median seconds per call of each of ``calls``, alternated, in at most about
    ``budget`` seconds (:func:`timing.medians`)."""
    return medians(calls, repeat, budget)


def timed(call: Callable[[], object], repeat: int, budget: float = 1.0) -> float:
    """:func:`timed_calls` of one call."""
    return median_s(call, repeat, budget)


def machine() -> dict:
    import numba
    import scipy

    try:
        import networkx

        nx_version = networkx.__version__
    except ImportError:
        nx_version = "absent"
    cpu = cpu_model()
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "networkx": nx_version,
    }


# ----------------------------------------------------------------------- peers


def heuristic(r: int, c: int, gr: int, gc: int, diagonal: bool) -> float:
    dr = abs(r - gr)
    dc = abs(c - gc)
    if diagonal:
        return dc + (SQRT2 - 1.0) * dr if dr < dc else dr + (SQRT2 - 1.0) * dc
    return float(dr + dc)


_MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))


def heapq_astar(blocked: np.ndarray, start, goal, phi=None, weight: float = 1.0,
                connectivity: int = 4) -> float:
    """A plain A* with a binary heap: priority g + weight h, ties on the smaller h, then
    first in first out; closed nodes are not reopened (the rules of grid.search). Returns
    the path cost (inf without a path)."""
    h, w = blocked.shape
    diagonal = connectivity == 8
    moves = _MOVES if diagonal else _MOVES[:4]
    free = (~blocked).tolist()
    risk = phi.tolist() if phi is not None else None
    gr, gc = goal
    g = {start: 0.0}
    closed = set()
    h0 = heuristic(start[0], start[1], gr, gc, diagonal)
    heap = [(weight * h0, h0, 0, start)]
    counter = 1
    while heap:
        _, _, _, u = heapq.heappop(heap)
        if u in closed:
            continue
        closed.add(u)
        if u == goal:
            return g[u]
        ur, uc = u
        gu = g[u]
        for dr, dc in moves:
            vr = ur + dr
            vc = uc + dc
            if vr < 0 or vr >= h or vc < 0 or vc >= w or not free[vr][vc]:
                continue
            length = 1.0
            if dr and dc:
                if not (free[vr][uc] and free[ur][vc]):
                    continue
                length = SQRT2
            v = (vr, vc)
            if v in closed:
                continue
            gv = gu + (length if risk is None else length * (1.0 + risk[vr][vc]))
            old = g.get(v)
            if old is not None and gv >= old:
                continue
            g[v] = gv
            hv = heuristic(vr, vc, gr, gc, diagonal)
            heapq.heappush(heap, (1.0 * gv + weight * hv, hv, counter, v))
            counter += 1
    return math.inf


def csr_graph(blocked: np.ndarray, phi=None):
    """The 4-connected map as a scipy CSR matrix; an edge into t weighs 1 + phi[t]."""
    from scipy.sparse import csr_matrix

    h, w = blocked.shape
    index = np.arange(h * w).reshape(h, w)
    src, dst, cost = [], [], []
    for dr, dc in _MOVES[:4]:
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        ok = ~blocked[r0:r1, c0:c1] & ~blocked[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        src.append(index[r0:r1, c0:c1][ok])
        dst.append(index[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        into = np.ones((r1 - r0, c1 - c0)) if phi is None else 1.0 + phi[r0 + dr : r1 + dr,
                                                                           c0 + dc : c1 + dc]
        cost.append(into[ok])
    return csr_matrix((np.concatenate(cost), (np.concatenate(src), np.concatenate(dst))),
                      shape=(h * w, h * w))


def scipy_cost(graph, blocked, start, goal) -> float:
    from scipy.sparse.csgraph import dijkstra

    w = blocked.shape[1]
    return float(dijkstra(graph, directed=True, indices=start[0] * w + start[1])[
        goal[0] * w + goal[1]])


def nx_graph(blocked: np.ndarray, phi=None):
    """The 4-connected map as a networkx DiGraph of free cells; an edge into t weighs
    1 + phi[t]."""
    import networkx as nx

    h, w = blocked.shape
    graph = nx.DiGraph()
    free = ~blocked
    for r, c in np.argwhere(free).tolist():
        graph.add_node((r, c))
    edges = []
    for r, c in np.argwhere(free).tolist():
        for dr, dc in _MOVES[:4]:
            vr, vc = r + dr, c + dc
            if 0 <= vr < h and 0 <= vc < w and free[vr, vc]:
                edges.append(((r, c), (vr, vc), 1.0 if phi is None else 1.0 + float(phi[vr, vc])))
    graph.add_weighted_edges_from(edges)
    return graph


def nx_cost(graph, start, goal) -> float:
    import networkx as nx

    gr, gc = goal

    def h(a, _b):
        return float(abs(a[0] - gr) + abs(a[1] - gc))

    try:
        path = nx.astar_path(graph, start, goal, heuristic=h, weight="weight")
    except nx.NetworkXNoPath:
        return math.inf
    return sum(graph[a][b]["weight"] for a, b in zip(path[:-1], path[1:]))


# ----------------------------------------------------------------------- replans


@dataclass
class Event:
    changed: list
    here: tuple
    blocked: np.ndarray  # the map after the event
    phi: np.ndarray | None


@dataclass
class History:
    blocked: np.ndarray  # the map before the first event
    start: tuple
    goal: tuple
    phi: np.ndarray | None
    events: list[Event] = field(default_factory=list)


def _obstacles(blocked, cells, k, rng, goal):
    """k free cells on and around the plan a few cells ahead of the agent's next cell."""
    h, w = blocked.shape
    first = STEPS + AHEAD
    mine = {tuple(int(v) for v in cells[j]) for j in range(first)} | {goal}
    chosen = [tuple(int(v) for v in cells[first])]
    around = set()
    for i in range(first, min(len(cells) - 1, first + max(2, k // 3 + 1))):
        r, c = (int(v) for v in cells[i])
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc]:
                    around.add((rr, cc))
    around = sorted(around - mine - set(chosen))
    rng.shuffle(around)
    return chosen + around[: k - 1]


def record(blocked0, start, goal, k, use_phi, connectivity, events, seed=0) -> History:
    """Draw the events of one replan run (see the module docstring)."""
    rng = np.random.default_rng(seed)
    blocked = blocked0.copy()
    phi = grid.phi(blocked) if use_phi else None
    hist = History(blocked0.copy(), start, goal, None if phi is None else phi.copy())
    d = DStarLite(blocked, goal, phi=phi, connectivity=connectivity)
    plan = d.plan(start)
    attempts = 0
    while plan.found and len(hist.events) < events and attempts < 5 * events:
        attempts += 1
        if len(plan.cells) <= STEPS + AHEAD + 1:
            break
        changed = _obstacles(blocked, plan.cells, k, rng, goal)
        here = tuple(int(v) for v in plan.cells[STEPS])
        for cell in changed:
            blocked[cell] = True
        if use_phi:
            grid.update_phi(phi, blocked, changed)
        d.update(changed, blocked, phi)
        new = d.plan(here)
        if not new.found:  # walled in: take the obstacles back, draw again
            for cell in changed:
                blocked[cell] = False
            if use_phi:
                grid.update_phi(phi, blocked, changed)
            d.update(changed, blocked, phi)
            continue
        plan = new
        hist.events.append(Event(changed, here, blocked.copy(),
                                 None if phi is None else phi.copy()))
    return hist


def replay(hist: History, connectivity: int, repeat: int) -> tuple[list[float], list[float]]:
    """Per event: the median time of update + plan over ``repeat`` replays after one warm-up
    replay, and the plan's cost."""
    samples = [[] for _ in hist.events]
    costs = []
    for rep in range(repeat + 1):
        blocked = hist.blocked.copy()
        phi = None if hist.phi is None else hist.phi.copy()
        d = DStarLite(blocked, hist.goal, phi=phi, connectivity=connectivity)
        d.plan(hist.start)
        for i, ev in enumerate(hist.events):
            for cell in ev.changed:
                blocked[cell] = True
            if phi is not None:
                grid.update_phi(phi, blocked, ev.changed)
            t0 = time.perf_counter()
            d.update(ev.changed, blocked, phi)
            plan = d.plan(ev.here)
            elapsed = time.perf_counter() - t0
            if rep:
                samples[i].append(elapsed)
            else:
                costs.append(plan.cost)
    return [statistics.median(s) for s in samples], costs


# ----------------------------------------------------------------------- settings


@dataclass
class Settings:
    quick: bool
    paper_maps: int
    seeds: int  # maps per size in the D* Lite targets
    small_seeds: int  # the same on 64 x 64
    events: int
    peer_events: int  # events the slow peers are timed on
    repeat: int
    replays: int

    @classmethod
    def make(cls, quick: bool) -> Settings:
        if quick:
            return cls(True, paper_maps=10, seeds=1, small_seeds=1, events=3, peer_events=1,
                       repeat=3, replays=1)
        return cls(False, paper_maps=40, seeds=3, small_seeds=12, events=8, peer_events=3,
                   repeat=7, replays=3)


def random_map(side: int, seed: int = 0, density: float = 0.2) -> np.ndarray:
    return np.random.default_rng(seed).random((side, side)) < density


def find_berlin() -> Path | None:
    path = _in_map_path(DEFAULT_MAP)
    return path if path.is_file() else None


# ----------------------------------------------------------------------- part 1: peers


def peer_rows(name: str, problems: list[tuple[np.ndarray, tuple, tuple]], cfg: Settings,
              with_nx: bool) -> list[dict]:
    """Rows of the peer table for one map (or a set of maps, times summed)."""
    rows = []
    phis = [grid.phi(b) for b, _, _ in problems]

    def add(task, ours, peers, note=""):
        rows.append({"map": name, "task": task, "ours_s": ours, "peers": peers, "note": note})

    # Costs first: every implementation against ours, before any timing.
    graphs_unit, graphs_phi, nx_unit, nx_phi = [], [], [], []
    build_unit = build_phi = nx_build = 0.0
    for (blocked, s, g), phi in zip(problems, phis):
        t0 = time.perf_counter()
        graphs_unit.append(csr_graph(blocked))
        build_unit += time.perf_counter() - t0
        t0 = time.perf_counter()
        graphs_phi.append(csr_graph(blocked, phi))
        build_phi += time.perf_counter() - t0
        if with_nx:
            t0 = time.perf_counter()
            nx_unit.append(nx_graph(blocked))
            nx_phi.append(nx_graph(blocked, phi))
            nx_build += time.perf_counter() - t0
    for i, ((blocked, s, g), phi) in enumerate(zip(problems, phis)):
        a = grid.astar(blocked, s, g).cost
        opt = grid.astar(blocked, s, g, phi=phi).cost
        srah = grid.astar(blocked, s, g, weight=SRAH_WEIGHT, phi=phi).cost
        check(f"{name} D* Lite unit", a, DStarLite(blocked, g).plan(s).cost)
        check(f"{name} D* Lite phi", opt, DStarLite(blocked, g, phi=phi).plan(s).cost)
        check(f"{name} scipy unit", a, scipy_cost(graphs_unit[i], blocked, s, g))
        check(f"{name} scipy phi", opt, scipy_cost(graphs_phi[i], blocked, s, g))
        check(f"{name} heapq unit", a, heapq_astar(blocked, s, g))
        check(f"{name} heapq SRAH", srah, heapq_astar(blocked, s, g, phi, SRAH_WEIGHT))
        check(f"{name} heapq phi", opt, heapq_astar(blocked, s, g, phi))
        if with_nx:
            check(f"{name} networkx unit", a, nx_cost(nx_unit[i], s, g))
            check(f"{name} networkx phi", opt, nx_cost(nx_phi[i], s, g))

    def total(make_call) -> float:
        return sum(timed(make_call(i), cfg.repeat) for i in range(len(problems)))

    def peers(unit: bool, srah: bool = False) -> dict:
        graphs = graphs_unit if unit else graphs_phi
        out = {
            "scipy": total(lambda i: lambda: scipy_cost(graphs[i], *problems[i])),
            "scipy_build": build_unit if unit else build_phi,
            "heapq": total(lambda i: lambda: heapq_astar(
                *problems[i], None if unit else phis[i], SRAH_WEIGHT if srah else 1.0)),
        }
        if with_nx:
            nxg = nx_unit if unit else nx_phi
            out["networkx"] = total(lambda i: lambda: nx_cost(nxg[i], *problems[i][1:]))
            out["networkx_build"] = nx_build / 2
        return out

    add("A* (unit)", total(lambda i: lambda: grid.astar(*problems[i])), peers(True))
    add("SRAH: phi + A* w=1.2", total(lambda i: lambda: grid.astar(
        *problems[i], weight=SRAH_WEIGHT, phi=grid.phi(problems[i][0]))), peers(False, True),
        "heapq: the same weighted search; scipy, networkx: the optimum")
    add("D* Lite first search (unit)", total(lambda i: lambda: DStarLite(
        problems[i][0], problems[i][2]).plan(problems[i][1])), peers(True))
    add("D* Lite first search (1+phi)", total(lambda i: lambda: DStarLite(
        problems[i][0], problems[i][2], phi=phis[i]).plan(problems[i][1])), peers(False))

    # Replans after 5 new obstacles: the peers search the updated map from scratch. Per map
    # the mean over the events the peers are timed on, summed over the maps.
    for use_phi in (False, True):
        ours = 0.0
        per = {"scipy": 0.0, "heapq": 0.0} | ({"networkx": 0.0} if with_nx else {})
        maps = 0
        for blocked, s, g in problems:
            hist = record(blocked, s, g, 5, use_phi, 4, cfg.events)
            if not hist.events:
                continue
            times, costs = replay(hist, 4, cfg.replays)
            for ev, cost in zip(hist.events, costs):
                check(f"{name} D* Lite replan", grid.astar(ev.blocked, ev.here, g, phi=ev.phi).cost,
                      cost)
            timed_events = hist.events[: cfg.peer_events]
            m = len(timed_events)
            ours += statistics.mean(times[:m])
            for ev in timed_events:
                ref = grid.astar(ev.blocked, ev.here, g, phi=ev.phi).cost
                graph = csr_graph(ev.blocked, ev.phi)
                check(f"{name} scipy replan", ref, scipy_cost(graph, ev.blocked, ev.here, g))
                check(f"{name} heapq replan", ref, heapq_astar(ev.blocked, ev.here, g, ev.phi))
                per["scipy"] += timed(lambda: scipy_cost(graph, ev.blocked, ev.here, g),
                                      cfg.repeat) / m
                per["heapq"] += timed(lambda: heapq_astar(ev.blocked, ev.here, g, ev.phi),
                                      cfg.repeat) / m
                if with_nx:
                    nxg = nx_graph(ev.blocked, ev.phi)
                    check(f"{name} networkx replan", ref, nx_cost(nxg, ev.here, g))
                    per["networkx"] += timed(lambda: nx_cost(nxg, ev.here, g), cfg.repeat) / m
            maps += 1
        if maps:
            cost = "1+phi" if use_phi else "unit"
            add(f"D* Lite replan, k=5 ({cost})", ours, per,
                "peers: from scratch on the updated map")
    return rows


def peers_part(cfg: Settings, berlin: np.ndarray | None) -> list[dict]:
    rows = []
    maps = [b for b in paper_maps(cfg.paper_maps)
            if grid.astar(b, (0, 0), (14, 14)).found]
    problems = [(b, (0, 0), (14, 14)) for b in maps]
    rows += peer_rows(f"15x15 x{len(problems)}", problems, cfg, with_nx=True)
    for name, blocked in [("64x64", random_map(64))] + (
            [("Berlin_1_256", berlin)] if berlin is not None else []) + [
            ("512x512", random_map(512))]:
        s, g = far_endpoints(blocked)
        rows += peer_rows(name, [(blocked, s, g)], cfg, with_nx=True)
    return rows


# ----------------------------------------------------------------------- part 2: targets


def target_rows(name: str, blocks: list[np.ndarray], cfg: Settings) -> list[dict]:
    rows = []
    for connectivity in (4, 8):
        for use_phi in (False, True):
            first_d = first_a = 0.0
            expanded_d = expanded_a = 0
            replans = {}
            for blocked in blocks:
                s, g = far_endpoints(blocked)
                phi = grid.phi(blocked) if use_phi else None
                ref = grid.astar(blocked, s, g, phi=phi, connectivity=connectivity)
                first = DStarLite(blocked, g, phi=phi, connectivity=connectivity).plan(s)
                check(f"{name} first search", ref.cost, first.cost)
                expanded_a += ref.expanded
                expanded_d += first.expanded
                ta, td = timed_calls([
                    lambda: grid.astar(blocked, s, g, phi=phi, connectivity=connectivity),
                    lambda: DStarLite(blocked, g, phi=phi, connectivity=connectivity).plan(s)],
                    cfg.repeat)
                first_a += ta
                first_d += td
                for k in (1, 5, 20):
                    hist = record(blocked, s, g, k, use_phi, connectivity, cfg.events)
                    if not hist.events:
                        continue
                    times, costs = replay(hist, connectivity, cfg.replays)
                    astar_t = []
                    for ev, cost in zip(hist.events, costs):
                        ref = grid.astar(ev.blocked, ev.here, g, phi=ev.phi,
                                         connectivity=connectivity)
                        check(f"{name} replan k={k}", ref.cost, cost)
                        astar_t.append(timed(lambda: grid.astar(
                            ev.blocked, ev.here, g, phi=ev.phi, connectivity=connectivity),
                            cfg.repeat))
                    acc = replans.setdefault(k, [0.0, 0.0, 0])
                    acc[0] += statistics.median(times)
                    acc[1] += statistics.median(astar_t)
                    acc[2] += len(times)
            rows.append({
                "map": name, "maps": len(blocks), "connectivity": connectivity,
                "cost": "1+phi" if use_phi else "unit",
                "astar_s": first_a, "dstar_first_s": first_d,
                "first_ratio": first_d / first_a,
                "astar_expanded": expanded_a, "dstar_first_expanded": expanded_d,
                "replans": {k: {"dstar_s": v[0], "astar_s": v[1], "speedup": v[1] / v[0],
                                "events": v[2]} for k, v in sorted(replans.items())},
            })
    return rows


def targets_part(cfg: Settings, berlin: np.ndarray | None) -> list[dict]:
    rows = []
    for side in (64, 256, 512):
        seeds = cfg.small_seeds if side == 64 else cfg.seeds
        rows += target_rows(f"{side}x{side}", [random_map(side, seed)
                                               for seed in range(seeds)], cfg)
    if berlin is not None:
        rows += target_rows("Berlin_1_256", [berlin], cfg)
    return rows


def target_met(row: dict) -> dict:
    """Which targets a row meets (None: no target for that map)."""
    side = row["map"]
    out = {"first": row["first_ratio"] <= 1.5}
    need = 1.0 if side == "64x64" else 5.0 if side in ("256x256", "512x512") else None
    out["replan"] = None if need is None else all(
        r["speedup"] >= need for r in row["replans"].values())
    return out


# ----------------------------------------------------------------------- part 3: growth


def growth_part(cfg: Settings) -> dict:
    sizes = (32, 64, 128, 256, 512)
    astar_t, replan_t = [], []
    for side in sizes:
        blocked = random_map(side)
        s, g = far_endpoints(blocked)
        astar_t.append(timed(lambda: grid.astar(blocked, s, g), cfg.repeat))
        hist = record(blocked, s, g, 5, False, 4, cfg.events)
        times, costs = replay(hist, 4, cfg.replays)
        for ev, cost in zip(hist.events, costs):
            check(f"growth {side} replan", grid.astar(ev.blocked, ev.here, g).cost, cost)
        replan_t.append(statistics.median(times))
    cells = np.array([s * s for s in sizes], dtype=float)

    def slope(t):
        return float(np.polyfit(np.log(cells), np.log(np.array(t)), 1)[0])

    return {"sizes": list(sizes), "astar_s": astar_t, "dstar_replan_s": replan_t,
            "astar_exponent": slope(astar_t), "dstar_replan_exponent": slope(replan_t)}


# ----------------------------------------------------------------------- output


def ratio(peer: float | None, ours: float) -> str:
    return "-" if peer is None else f"{peer / ours:.1f}"


def markdown(report: dict) -> str:
    m = report["machine"]
    out = [f"Machine: {m['cpu']}, {m['cores']} cores; Python {m['python']}, numpy {m['numpy']}, "
           f"numba {m['numba']}, scipy {m['scipy']}, networkx {m['networkx']}"
           + (" (--quick)" if report["quick"] else "") + ".", ""]
    out += ["Peers, 4-connected (ratio: the peer's time over ours; scipy's graph build not "
            "in the ratio):", "",
            "| map | ours | time | scipy dijkstra (build) | ratio | networkx astar | ratio "
            "| heapq A* | ratio |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in report["peers"]:
        p = r["peers"]
        nx_t = p.get("networkx")
        build = f" ({fmt(p['scipy_build'])})" if "scipy_build" in p else ""
        out.append(f"| {r['map']} | {r['task']} | {fmt(r['ours_s'])} | {fmt(p['scipy'])}{build} "
                   f"| {ratio(p['scipy'], r['ours_s'])} | {'-' if nx_t is None else fmt(nx_t)} "
                   f"| {ratio(nx_t, r['ours_s'])} | {fmt(p['heapq'])} "
                   f"| {ratio(p['heapq'], r['ours_s'])} |")
    out += ["", "D* Lite against our A* (first: D* Lite's time over A*'s, target <= 1.5; "
            "replan: A*'s time from scratch over a D* Lite replan after k new obstacles, "
            "target >= 5 on 256 and 512, >= 1 on 64):", "",
            "| map | conn | cost | A* | D* Lite first | first ratio | expanded D*/A* "
            "| replan k=1 | k=5 | k=20 | targets |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in report["targets"]:
        met = target_met(r)
        rep = r["replans"]
        cells = [f"{fmt(rep[k]['dstar_s'])} ({rep[k]['speedup']:.1f}x)" if k in rep else "-"
                 for k in (1, 5, 20)]
        verdict = ("first " + ("met" if met["first"] else "**missed**")
                   + ("" if met["replan"] is None else
                      ", replans " + ("met" if met["replan"] else "**missed**")))
        maps = f" x{r['maps']}" if r["maps"] > 1 else ""
        out.append(f"| {r['map']}{maps} | {r['connectivity']} | {r['cost']} | {fmt(r['astar_s'])} "
                   f"| {fmt(r['dstar_first_s'])} | {r['first_ratio']:.2f} "
                   f"| {r['dstar_first_expanded'] / max(1, r['astar_expanded']):.2f} | "
                   + " | ".join(cells) + f" | {verdict} |")
    g = report["growth"]
    out += ["", "Growth (random maps, density 0.2, 4-connected, unit cost):", "",
            "| side | cells | A* | D* Lite replan, k=5 |", "|---|---|---|---|"]
    for side, a, d in zip(g["sizes"], g["astar_s"], g["dstar_replan_s"]):
        out.append(f"| {side} | {side * side:,} | {fmt(a)} | {fmt(d)} |")
    out.append(f"| fitted exponent (time ~ cells^e) | | {g['astar_exponent']:.2f} "
               f"| {g['dstar_replan_exponent']:.2f} |")
    if report["skipped"]:
        out += ["", report["skipped"]]
    return "\n".join(out)


def _span(values: list[float], digits: int = 2) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.{digits}f}" if lo == hi else f"{lo:.{digits}f}-{hi:.{digits}f}"


def summary(report: dict) -> str:
    """The paragraph under the tables, its figures taken from the report."""
    rows = report["targets"]
    scored = [r for r in rows if target_met(r)["replan"] is not None]
    firsts = [r["first_ratio"] for r in rows]
    first_missed = [r for r in rows if not target_met(r)["first"]]
    big = [v["speedup"] for r in scored if r["map"] != "64x64" for v in r["replans"].values()]
    small = [v["speedup"] for r in scored if r["map"] == "64x64" for v in r["replans"].values()]
    missed = [f"{r['map']} {r['connectivity']}-connected {r['cost']} k = {k} "
              f"({v['speedup']:.2f}x)"
              for r in scored for k, v in r["replans"].items()
              if v["speedup"] < (1.0 if r["map"] == "64x64" else 5.0)]
    g = report["growth"]
    out = [f"What the D\\* Lite rows show (figures from this run). Its first search costs "
           f"{_span(firsts)} times our A\\*'s"
           + ("" if not first_missed else ", above the 1.5 target on "
              + ", ".join(f"{r['map']} {r['connectivity']}-connected {r['cost']}"
                          for r in first_missed))
           + f". A replan after 1 to 20 new obstacles next to the agent costs "
           f"{_span(big, 1)} times less than A\\* from scratch on 256 x 256 and 512 x 512 "
           f"(target 5) and {_span(small, 1)} times less on 64 x 64 (target 1)"
           + ("; every target is met." if not missed and not first_missed else
              "; below target: " + "; ".join(missed) + "." if missed else "."),
           "Two choices make that (see \"Ties\" and \"Probe\" in `grid/dstar_lite.py`): ties "
           "between overconsistent vertices go towards the start and then nearest the "
           "start-goal line, so on 4-connected unit costs, where most routes tie, a search "
           "follows one route instead of a band (our A\\* breaks ties by h and insertion "
           "order only, so there it expands more than D\\* Lite); and a small Dijkstra "
           "forwards from the start bounds the keys of the vertices behind obstacles next to "
           "the start, which a search from the goal would otherwise have to expand (a replan "
           "that goes on probes again, further, and the raised keys are kept from one "
           "replan to the next while they hold). On 64 x 64 a replan takes tens of "
           "microseconds, a good part of them in the calls from Python, as does A\\* from "
           "scratch, so the ratios there are small. The "
           f"replan grows as cells^{g['dstar_replan_exponent']:.2f} against A\\*'s "
           f"cells^{g['astar_exponent']:.2f}."]
    return "\n\n".join(out)


def readme_block(report: dict) -> str:
    """The README block: the machine, the tables and the summary."""
    return markdown(report) + "\n\n" + summary(report)


def text(report: dict) -> str:
    return markdown(report).replace("|", " ").replace("---", "")


def _keyed_by_k(report: dict) -> dict:
    """A report read back from JSON (which keeps strings) with the replans keyed by k again."""
    for row in report["targets"]:
        row["replans"] = {int(k): v for k, v in row["replans"].items()}
    return report


def load_report(json_path: str | Path) -> dict:
    """Results saved with ``--save``."""
    return _keyed_by_k(json.loads(Path(json_path).read_text(encoding="utf-8")))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer maps, events and repeats")
    out = parser.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print the results as JSON")
    out.add_argument("--markdown", action="store_true", help="print the tables as Markdown")
    output_options(parser)
    args = parser.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, lambda r: readme_block(_keyed_by_k(r)),
                                  "bench_peers")
    cfg = Settings.make(args.quick)

    path = find_berlin()
    berlin, skipped = None, None
    if path is None:
        skipped = (f"Berlin_1_256: {DEFAULT_MAP} not found in the folders of SRAH_MAP_PATH; "
                   "its rows are skipped.")
    else:
        try:
            berlin = load_movingai_map(path)
        except MapError as exc:
            skipped = f"Berlin_1_256: {exc}; its rows are skipped."
    try:
        report = {"machine": machine(), "quick": cfg.quick, "skipped": skipped,
                  "peers": peers_part(cfg, berlin), "targets": targets_part(cfg, berlin),
                  "growth": growth_part(cfg)}
    except Mismatch as exc:
        print(f"bench_peers: path costs differ, aborting: {exc}", file=sys.stderr)
        return 1
    save_report(args.save, report)
    if args.json:
        print(json.dumps(report, indent=2))
    elif args.markdown:
        print(markdown(report))
    else:
        print(text(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
