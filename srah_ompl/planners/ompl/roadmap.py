"""PRM* with the risk objective: OMPL grows the roadmap, this module answers the queries.

``PRMstar.solve()`` deadlocks in OMPL 2.0.1's Python bindings when the optimisation objective
is a Python subclass (PRM checks for solutions in a second C++ thread that needs the GIL while
holding the roadmap lock). So ``solve()`` is never called. Instead:

1. ``og.PRMstar`` grows the roadmap in the calling thread with ``growRoadmapPtc`` under a
   counting termination condition (deterministic after ``seed_ompl``; the time-based
   ``growRoadmap(seconds)`` is not). Milestones and edges are validated by OMPL with the
   project's exact validity checker and motion validator. PRM*'s roadmap does not depend on
   the objective (k-nearest connections by distance, k = e (1 + 1/d) log n), so it is grown
   with OMPL's C++ path-length objective: no Python objective is ever inside PRM.
2. The roadmap is read through ``ob.PlannerData`` into our own graph; each edge gets its
   exact cost under the chosen objective (:mod:`srah_ompl.planners.ompl.objective`).
3. A query connects the start and the goal to their k nearest roadmap vertices (and to each
   other), every connection checked with the exact motion validator, and is answered by
   Dijkstra's algorithm (``heapq``).
4. Across the replans of a trial the roadmap is kept: when cells change, every edge whose
   bounding box touches a changed cell is re-validated exactly, so edges through newly
   blocked cells drop out (and come back if a cell is freed); the rest is reused. If a query
   finds no path, the roadmap is grown once more by the same budget and the query repeated.
   :class:`Roadmap` with a fresh instance per plan gives the rebuild-every-time mode.

Every growth is bounded by its iteration count and by a wall-clock guard.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from srah_ompl.base.budget import Budget
from srah_ompl.base.raster import motion_cost_compiled
from srah_ompl.base.risk import RiskField
from srah_ompl.planners.ompl.objective import length_objective
from srah_ompl.planners.ompl.query import PlanOutcome, path_cost, seed_ompl, termination
from srah_ompl.planners.ompl.space import RasterSpace

__all__ = ["Roadmap"]


class Roadmap:
    """A PRM* roadmap over one map, kept in sync with map changes and queried by Dijkstra.

    Parameters
    ----------
    space : RasterSpace
        The geometry (validity) of the map; the roadmap reads its current raster.
    field : RiskField
        Costs for the risk objective.
    objective : "risk" or "length"
    seed : int
        OMPL seed, set before the PRM* planner is constructed.
    hang_guard_s : float
        Wall-clock cap on each growth.
    """

    def __init__(self, space: RasterSpace, field: RiskField, objective: str, seed: int,
                 *, hang_guard_s: float = 60.0) -> None:
        if objective not in ("risk", "length"):
            raise ValueError(f"unknown objective {objective!r}")
        self.space = space
        self.field = field
        self.objective = objective
        self.seed = int(seed)
        self.hang_guard_s = float(hang_guard_s)
        self.growths = 0
        self._planner = None
        self._pdef = None
        self.xy = np.zeros((0, 2))
        self.edges = np.zeros((0, 2), dtype=np.int64)
        self.edge_cost = np.zeros(0)
        self.edge_ok = np.zeros(0, dtype=bool)
        self._bbox = np.zeros((0, 4))
        self._adj: list[list[tuple[int, int]]] = []

    # -- growth and import -------------------------------------------------------------------

    def grow(self, budget: Budget) -> None:
        """Grow the OMPL roadmap by ``budget`` and re-import it."""
        if self._planner is None:
            seed_ompl(self.seed)
            self._planner = og.PRMstar(self.space.si)
            self._pdef = ob.ProblemDefinition(self.space.si)
            self._pdef.setOptimizationObjective(length_objective(self.space.si))
            self._planner.setProblemDefinition(self._pdef)
            self._planner.setup()
        term = termination(budget, self.hang_guard_s)
        self._planner.growRoadmapPtc(term.ptc())
        self.growths += 1
        self._import()

    def _import(self) -> None:
        pd = ob.PlannerData(self.space.si)
        self._planner.getPlannerData(pd)
        n = pd.numVertices()
        xy = np.empty((n, 2))
        pairs = []
        for i in range(n):
            st = pd.getVertex(i).getState()
            xy[i, 0] = st[0]
            xy[i, 1] = st[1]
            pairs.extend((i, j) for j in pd.getEdges(i) if i < j)
        self.xy = xy
        self.edges = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        a, b = xy[self.edges[:, 0]], xy[self.edges[:, 1]]
        self._bbox = np.column_stack([np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0]),
                                      np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])])
        self.edge_cost = self._costs(a, b)
        # Edges were validated by OMPL, but possibly on an older map: check them all again.
        self.edge_ok = self.space.segments_valid(a, b)
        adj: list[list[tuple[int, int]]] = [[] for _ in range(n)]
        for e, (i, j) in enumerate(pairs):
            adj[i].append((j, e))
            adj[j].append((i, e))
        self._adj = adj

    def _valid(self, p, q) -> bool:
        return self.space.segment_valid((float(p[0]), float(p[1])), (float(q[0]), float(q[1])))

    def _costs(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        if self.objective == "risk":
            return self.field.segment_costs(a, b)
        return np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])

    def _cost(self, p, q) -> float:
        x0, y0, x1, y1 = float(p[0]), float(p[1]), float(q[0]), float(q[1])
        if self.objective == "risk":
            return float(motion_cost_compiled(x0, y0, x1, y1, self.field.cost, self.field.width,
                                              self.field.height))
        return math.hypot(x1 - x0, y1 - y0)

    @property
    def vertex_count(self) -> int:
        return len(self.xy)

    @property
    def edge_count(self) -> int:
        return int(self.edge_ok.sum())

    # -- map changes -------------------------------------------------------------------------

    def apply_changes(self, cells: Iterable[tuple[int, int]]) -> int:
        """Re-validate the edges near changed cells (after the space and field were updated).

        Edge costs are recomputed too (phi changes around a changed cell). Returns the number
        of edges re-checked.
        """
        cells = [(int(r), int(c)) for r, c in cells]
        if not cells or len(self.edges) == 0:
            return 0
        k = self.space.scale
        touched = np.zeros(len(self.edges), dtype=bool)
        # With a robot radius, a map cell changes validity up to radius + 1 fine cell away;
        # phi changes in the 3 x 3 neighbourhood.
        pad = 1.0 + self.space.robot_radius + 1.0 / k
        x0, x1, y0, y1 = self._bbox.T
        for r, c in cells:
            touched |= (x1 >= c - pad) & (x0 <= c + 1 + pad) & (y1 >= r - pad) & (y0 <= r + 1 + pad)
        idx = np.nonzero(touched)[0]
        a, b = self.xy[self.edges[idx, 0]], self.xy[self.edges[idx, 1]]
        self.edge_ok[idx] = self.space.segments_valid(a, b)
        self.edge_cost[idx] = self._costs(a, b)
        return len(idx)

    # -- queries -----------------------------------------------------------------------------

    def _k(self) -> int:
        n = max(len(self.xy), 1)
        return int(math.ceil(math.e * (1.0 + 1.0 / 2.0) * math.log(n + 1)))

    def _connections(self, p: tuple[float, float]) -> list[tuple[int, float]]:
        """Valid (vertex, cost) connections from the point p to its k nearest vertices."""
        if len(self.xy) == 0:
            return []
        d = np.hypot(self.xy[:, 0] - p[0], self.xy[:, 1] - p[1])
        k = min(self._k(), len(d))
        near = np.argpartition(d, k - 1)[:k] if k < len(d) else np.arange(len(d))
        near = near[np.lexsort((near, d[near]))]
        out = []
        for v in near.tolist():
            q = self.xy[v]
            if self._valid(p, q):
                out.append((v, self._cost(p, q)))
        return out

    def query(self, start_xy, goal_xy) -> tuple[np.ndarray | None, float]:
        """Cheapest roadmap path from ``start_xy`` to ``goal_xy``: (points or None, cost)."""
        s = (float(start_xy[0]), float(start_xy[1]))
        g = (float(goal_xy[0]), float(goal_xy[1]))
        if not (self.space.point_valid(*s) and self.space.point_valid(*g)):
            return None, math.inf
        n = len(self.xy)
        S, G = n, n + 1  # virtual vertices for the start and the goal
        start_links = self._connections(s)
        goal_links = {v: c for v, c in self._connections(g)}
        best_direct = self._cost(s, g) if self._valid(s, g) else math.inf
        dist = {S: 0.0}
        prev: dict[int, int] = {}
        heap = [(0.0, S)]
        done = set()
        edge_ok, edge_cost, adj = self.edge_ok, self.edge_cost, self._adj
        while heap:
            d, u = heapq.heappop(heap)
            if u in done:
                continue
            done.add(u)
            if u == G:
                break
            if u == S:
                nbrs = [(v, c) for v, c in start_links]
                if best_direct < math.inf:
                    nbrs.append((G, best_direct))
            else:
                nbrs = [(v, edge_cost[e]) for v, e in adj[u] if edge_ok[e]]
                if u in goal_links:
                    nbrs.append((G, goal_links[u]))
            for v, c in nbrs:
                nd = d + c
                if nd < dist.get(v, math.inf):
                    dist[v] = nd
                    prev[v] = u
                    heapq.heappush(heap, (nd, v))
        if G not in done:
            return None, math.inf
        chain = [G]
        while chain[-1] != S:
            chain.append(prev[chain[-1]])
        chain.reverse()
        pts = [s] + [(float(self.xy[v, 0]), float(self.xy[v, 1])) for v in chain[1:-1]] + [g]
        return np.array(pts), float(dist[G])

    def plan(self, start_xy, goal_xy, budget: Budget) -> PlanOutcome:
        """Grow the roadmap if it is new (or the query fails once), then query it."""
        grown = 0
        if self._planner is None:
            self.grow(budget)
            grown = 1
        pts, _ = self.query(start_xy, goal_xy)
        if pts is None and grown == 0:
            self.grow(budget)
            pts, _ = self.query(start_xy, goal_xy)
        if pts is None or not self.space.path_valid(pts):
            return PlanOutcome(None, math.inf, self.vertex_count)
        return PlanOutcome(pts, path_cost(pts, self.objective, self.field), self.vertex_count)
