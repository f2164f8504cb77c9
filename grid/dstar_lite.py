"""D* Lite: incremental replanning towards a fixed goal as the map changes and the agent moves.

The optimised version of S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (their Figure 4,
with the key modifier km). The search runs backwards from the goal, so ``g(s)`` estimates the
cost from ``s`` to the goal and the start may move between plans: the priority of a vertex
is the key ``[min(g, rhs) + h(start, s) + km, min(g, rhs)]``, and ``km`` grows by the
heuristic distance the start has moved, which keeps the keys in the queue lower bounds
without reordering it.

Moves and costs are those of :mod:`grid.search` with heuristic weight 1: 4-connected moves,
or 8-connected with diagonals of length sqrt(2) and no corner cutting; a move into cell t
costs ``length * (1 + phi[t])``, or just its length without phi. The heuristic is the
Manhattan (4-connected) or octile (8-connected) distance, consistent because every move
costs at least its length. So a D* Lite plan costs what ``grid.dijkstra`` finds on the
current map (the path may differ between equally cheap ones; see "Exact keys" for the last
digits).

Changes
    :meth:`DStarLite.update` takes the cells whose blocked state changed and the new map and
    phi. An edge's cost depends on its two end cells, on the two cells a diagonal passes
    and on phi of its target, so the vertices whose outgoing edges can change are the
    changed cells and their 8 neighbours, and the neighbours of every cell whose phi
    changed. phi is compared before and after around the changed cells only (within
    ``phi_radius``, 1 for :func:`grid.phi`, whose value depends on the 3 x 3 neighbourhood).
    For each affected vertex ``rhs`` is recomputed from its successors, the simple and
    exact form of the paper's edge-by-edge update.

Exact keys
    D* Lite's correctness rests on comparing keys exactly: on a grid many keys tie, and
    ties are broken by the second key component. In floating point two equal sums of move
    costs added in different orders can differ in the last bit, which reorders a tie and
    can end the search with a wrong cost. So the search runs on integer costs in units of
    2^-40: each move costs ``ceil(2^40 * length * (1 + phi[t]))``, and the heuristic is
    ``2^40 * max(dr, dc) + floor(2^40 (sqrt 2 - 1)) * min(dr, dc)`` (8-connected; a norm,
    so it obeys the triangle inequality that km needs, and consistent with the rounded-up
    costs) or ``2^40 (dr + dc)``. Python integers add exactly. A plan's ``cost`` is the
    float sum of its true move costs; the path is optimal for the rounded costs, so its
    true cost is within ``2^-40`` per move of the optimum.

Pure Python with ``heapq``; outdated heap entries are skipped when they surface.

Examples
--------
>>> import numpy as np
>>> blocked = np.zeros((5, 5), bool)
>>> d = DStarLite(blocked, goal=(4, 4))
>>> d.plan((0, 0)).cost
8.0
>>> blocked[1, :4] = True  # a wall appears: only the affected part is searched again
>>> d.update([(1, c) for c in range(4)], blocked)
>>> plan = d.plan((0, 0))
>>> plan.cost, plan.cells[:6].tolist()
(8.0, [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4], [1, 4]])
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable

import numpy as np

from grid.search import Plan

__all__ = ["DStarLite"]

Cell = tuple[int, int]
INF = math.inf
SQRT2 = math.sqrt(2.0)
# The fixed neighbour order of grid.search: 4 orthogonal moves, then the diagonals.
_MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))

#: Integer cost units per unit of cost (see "Exact keys").
UNITS = 1 << 40
_UNIT = UNITS
_UNIT_DIAG = math.ceil(SQRT2 * UNITS)
_H_DIAG = math.floor((SQRT2 - 1.0) * UNITS)  # the octile heuristic's extra per diagonal
assert _UNIT + _H_DIAG <= _UNIT_DIAG


def _units(cost: float) -> int:
    """A move cost in integer units, rounded up."""
    return math.ceil(cost * UNITS)


class DStarLite:
    """An incremental D* Lite planner for one goal on one map that changes over time.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked; copied.
    goal : (row, col)
        The goal cell, free.
    phi : (H, W) float array, optional
        Risk per cell, >= 0; a move into t costs ``length * (1 + phi[t])``. None: unit
        cost per length. Copied.
    connectivity : {4, 8}
        As for :func:`grid.astar`.

    Raises
    ------
    ValueError
        If the goal is off the map or blocked, phi has another shape or a negative or NaN
        value, or connectivity is not 4 or 8.

    Attributes
    ----------
    expanded_total : int
        Vertices expanded over the planner's life.
    """

    def __init__(
        self,
        blocked: np.ndarray,
        goal: Cell,
        phi: np.ndarray | None = None,
        connectivity: int = 4,
    ) -> None:
        blocked = np.asarray(blocked, dtype=bool)
        if blocked.ndim != 2:
            raise ValueError(f"blocked must be a 2-D array, got shape {blocked.shape}")
        if connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")
        self._h, self._w = blocked.shape
        self._diagonal = connectivity == 8
        self.connectivity = connectivity
        gr, gc = self._check_cell(goal, "goal")
        if blocked[gr, gc]:
            raise ValueError(f"goal {(gr, gc)} is blocked")
        self.goal = (gr, gc)
        self._goal = gr * self._w + gc
        self._free = (~blocked).ravel().tolist()
        n = self._h * self._w
        if phi is None:
            self._phi = None
            self._orth = [_UNIT] * n
            self._diag = [_UNIT_DIAG] * n
        else:
            phi = self._check_phi(phi)
            self._phi = phi.ravel().tolist()
            self._orth = [_units(1.0 + p) for p in self._phi]
            self._diag = [_units(SQRT2 * (1.0 + p)) for p in self._phi]
        self._g: list = [INF] * n  # ints once finite
        self._rhs: list = [INF] * n
        self._k1: list = [INF] * n  # the key of a vertex while it is in the queue
        self._k2: list = [INF] * n
        self._inq = [False] * n
        self._heap: list[tuple[int, int, int]] = []
        self._km = 0
        self._last: int | None = None  # the start of the previous plan
        self._start = self._goal
        self.expanded_total = 0
        moves = _MOVES if self._diagonal else _MOVES[:4]
        self._moves = [(dr, dc, bool(dr and dc)) for dr, dc in moves]
        self._rhs[self._goal] = 0
        self._push(self._goal, 0, 0)

    # ------------------------------------------------------------------ validation

    def _check_cell(self, cell: Cell, name: str) -> tuple[int, int]:
        try:
            r, c = (int(v) for v in cell)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a (row, col) pair of ints, got {cell!r}") from None
        if not (0 <= r < self._h and 0 <= c < self._w):
            raise ValueError(f"{name} {(r, c)} is outside the {self._h} x {self._w} map")
        return r, c

    def _check_phi(self, phi) -> np.ndarray:
        phi = np.asarray(phi, dtype=np.float64)
        if phi.shape != (self._h, self._w):
            raise ValueError(f"phi has shape {phi.shape}, the map {(self._h, self._w)}")
        if not np.all(phi >= 0.0):
            raise ValueError("phi must be >= 0 everywhere")
        return phi

    # ------------------------------------------------------------------ graph

    def _h_cost(self, a: int, b: int) -> int:
        w = self._w
        dr = abs(a // w - b // w)
        dc = abs(a % w - b % w)
        if self._diagonal:
            return _UNIT * dr + _H_DIAG * dc if dr >= dc else _UNIT * dc + _H_DIAG * dr
        return _UNIT * (dr + dc)

    def _lookahead(self, u: int) -> float:
        """rhs(u): the cheapest move out of u plus the successor's g (inf when u is blocked)."""
        return self._best_move(u)[0]

    def _best_move(self, u: int) -> tuple:
        """(min over moves of cost + g(target), that target or -1); the first minimum in the
        fixed neighbour order. A move needs both cells free and, diagonally, both cells it
        passes (no corner cutting)."""
        w = self._w
        h = self._h
        free = self._free
        g = self._g
        orth = self._orth
        diag = self._diag
        best = INF
        best_v = -1
        if not free[u]:
            return best, best_v
        ur, uc = divmod(u, w)
        for dr, dc, is_diag in self._moves:
            vr = ur + dr
            vc = uc + dc
            if vr < 0 or vr >= h or vc < 0 or vc >= w:
                continue
            v = u + dr * w + dc
            if not free[v]:
                continue
            if is_diag:
                if not (free[u + dr * w] and free[u + dc]):
                    continue
                t = diag[v] + g[v]
            else:
                t = orth[v] + g[v]
            if t < best:
                best = t
                best_v = v
        return best, best_v

    # ------------------------------------------------------------------ queue

    def _push(self, u: int, k1: float, k2: float) -> None:
        self._k1[u] = k1
        self._k2[u] = k2
        self._inq[u] = True
        heapq.heappush(self._heap, (k1, k2, u))

    def _top(self) -> tuple[float, float, int] | None:
        heap = self._heap
        while heap:
            k1, k2, u = heap[0]
            if self._inq[u] and self._k1[u] == k1 and self._k2[u] == k2:
                return heap[0]
            heapq.heappop(heap)
        return None

    def _update_vertex(self, u: int) -> None:
        g = self._g[u]
        rhs = self._rhs[u]
        if g != rhs:
            m = g if g < rhs else rhs
            k1 = m + self._h_cost(self._start, u) + self._km
            if not (self._inq[u] and self._k1[u] == k1 and self._k2[u] == m):
                self._push(u, k1, m)
        elif self._inq[u]:
            self._inq[u] = False

    def _compute(self) -> int:
        """ComputeShortestPath: expand until the start is consistent and no key is smaller."""
        g = self._g
        rhs = self._rhs
        w = self._w
        h = self._h
        start = self._start
        goal = self._goal
        km = self._km
        moves = self._moves
        free = self._free
        orth = self._orth
        diag = self._diag
        expanded = 0
        while True:
            top = self._top()
            gs = g[start]
            rs = rhs[start]
            ms = gs if gs < rs else rs
            ks1 = ms + km  # h(start, start) = 0
            if top is None:
                break
            k1, k2, u = top
            if not ((k1 < ks1 or (k1 == ks1 and k2 < ms)) or rs > gs):
                break
            gu = g[u]
            ru = rhs[u]
            m = gu if gu < ru else ru
            n1 = m + self._h_cost(start, u) + km
            if (k1, k2) < (n1, m):
                heapq.heappop(self._heap)
                self._push(u, n1, m)
                continue
            heapq.heappop(self._heap)
            self._inq[u] = False
            expanded += 1
            ur, uc = divmod(u, w)
            if gu > ru:
                # Overconsistent: settle g, then offer the cheaper way to the predecessors.
                g[u] = ru
                if not free[u]:
                    continue
                into_orth = orth[u] + ru
                into_diag = diag[u] + ru
                for dr, dc, is_diag in moves:
                    sr = ur - dr
                    sc = uc - dc
                    if sr < 0 or sr >= h or sc < 0 or sc >= w:
                        continue
                    s = u - dr * w - dc
                    if s == goal or not free[s]:
                        continue
                    if is_diag:
                        if not (free[s + dr * w] and free[s + dc]):
                            continue
                        t = into_diag
                    else:
                        t = into_orth
                    if t < rhs[s]:
                        rhs[s] = t
                        self._update_vertex(s)
            else:
                # Underconsistent: raise g to inf, re-derive rhs of u and its predecessors.
                g[u] = INF
                if u != goal:
                    rhs[u] = self._lookahead(u)
                self._update_vertex(u)
                for dr, dc, _ in moves:
                    sr = ur - dr
                    sc = uc - dc
                    if sr < 0 or sr >= h or sc < 0 or sc >= w:
                        continue
                    s = sr * w + sc
                    if s != goal:
                        rhs[s] = self._lookahead(s)
                    self._update_vertex(s)
        self.expanded_total += expanded
        return expanded

    # ------------------------------------------------------------------ public

    def plan(self, start: Cell) -> Plan:
        """A cheapest path from ``start`` to the goal on the current map.

        The start may differ from the previous call's (the agent moved); ``km`` grows by
        the heuristic distance between the two.

        Returns
        -------
        Plan
            ``cost`` is the path's true cost (the sum of its move costs), ``expanded`` the
            vertices expanded by this call.

        Raises
        ------
        ValueError
            If start is off the map or blocked.
        """
        sr, sc = self._check_cell(start, "start")
        s = sr * self._w + sc
        if not self._free[s]:
            raise ValueError(f"start {(sr, sc)} is blocked")
        if self._last is not None and s != self._last:
            self._km += self._h_cost(self._last, s)
        self._last = s
        self._start = s
        expanded = self._compute()
        if self._g[s] == INF and self._rhs[s] == INF:
            return Plan(None, INF, expanded)
        cells, cost = self._extract(s)
        if cells is None:
            return Plan(None, INF, expanded)
        return Plan(cells, cost, expanded)

    def _extract(self, s: int) -> tuple[np.ndarray | None, float]:
        w = self._w
        phi = self._phi
        path = [s]
        cost = 0.0
        seen = {s}
        goal = self._goal
        while s != goal:
            best, v = self._best_move(s)
            if v < 0 or best == INF or v in seen:
                return None, INF
            length = SQRT2 if (v // w != s // w and v % w != s % w) else 1.0
            cost += length if phi is None else length * (1.0 + phi[v])
            s = v
            seen.add(s)
            path.append(s)
        flat = np.array(path, dtype=np.int64)
        cells = np.stack((flat // w, flat % w), axis=1)
        cells.flags.writeable = False
        return cells, cost

    def update(
        self,
        changed_cells: Iterable[Cell],
        blocked: np.ndarray,
        phi: np.ndarray | None = None,
        *,
        phi_radius: int = 1,
    ) -> None:
        """Apply map changes: cells whose blocked state changed, and the new phi.

        Parameters
        ----------
        changed_cells : iterable of (row, col)
            Cells that became blocked or free since the last update (repeats are fine).
        blocked : (H, W) bool array
            The current map (read at the changed cells only).
        phi : (H, W) float array, optional
            The current phi, required when the planner was built with phi. Only cells within
            ``phi_radius`` of a changed cell are compared with the old values; elsewhere phi
            must be unchanged.
        phi_radius : int
            How far a change of one cell can change phi (1 for :func:`grid.phi`).

        Raises
        ------
        ValueError
            If phi is missing but needed, has the wrong shape, or a changed cell is off the
            map.
        """
        w = self._w
        h = self._h
        blocked = np.asarray(blocked, dtype=bool)
        if blocked.shape != (h, w):
            raise ValueError(f"blocked has shape {blocked.shape}, the map {(h, w)}")
        cells = [self._check_cell(c, "changed cell") for c in changed_cells]
        if not cells:
            return
        if self._phi is not None and phi is None:
            raise ValueError("this planner uses phi: pass the updated phi to update()")
        affected: set[int] = set()
        for r, c in cells:
            self._free[r * w + c] = not bool(blocked[r, c])
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < h and 0 <= cc < w:
                        affected.add(rr * w + cc)
        if self._phi is not None:
            phi = np.asarray(phi, dtype=np.float64)
            if phi.shape != (h, w):
                raise ValueError(f"phi has shape {phi.shape}, the map {(h, w)}")
            old = self._phi
            rad = int(phi_radius)
            window: set[int] = set()
            for r, c in cells:
                for rr in range(max(r - rad, 0), min(r + rad + 1, h)):
                    for cc in range(max(c - rad, 0), min(c + rad + 1, w)):
                        window.add(rr * w + cc)
            for v in window:
                vr, vc = divmod(v, w)
                new = float(phi[vr, vc])
                if new != old[v]:
                    if not new >= 0.0:
                        raise ValueError(f"phi must be >= 0, got {new!r} at {(vr, vc)}")
                    old[v] = new
                    self._orth[v] = _units(1.0 + new)
                    self._diag[v] = _units(SQRT2 * (1.0 + new))
                    # Edges into v changed: their sources are v's neighbours.
                    for dr, dc in _MOVES:
                        rr, cc = vr - dr, vc - dc
                        if 0 <= rr < h and 0 <= cc < w:
                            affected.add(rr * w + cc)
        goal = self._goal
        for u in sorted(affected):
            if u != goal:
                self._rhs[u] = self._lookahead(u)
            self._update_vertex(u)

    def cost_to_goal(self, cell: Cell) -> float:
        """The current g value of a cell in cost units (exact for cells on the last plan's
        path, up to the rounding of "Exact keys")."""
        r, c = self._check_cell(cell, "cell")
        return self._g[r * self._w + c] / UNITS
