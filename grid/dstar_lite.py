"""D* Lite: incremental replanning towards a fixed goal as the map changes and the agent moves.

The optimised version of S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (their Figure 4,
with the key modifier km). The search runs backwards from the goal, so ``g(s)`` estimates the
cost from ``s`` to the goal and the start may move between plans: the priority of a vertex
is the key ``[min(g, rhs) + h(start, s) + km, min(g, rhs)]``, and ``km`` grows by the
heuristic distance the start has moved (or by the cost of the walk, see "Probe"), which
keeps the keys in the queue lower bounds without reordering it.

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
    changed cells and their 8 neighbours (4 when 4-connected), and the neighbours of every
    cell whose phi changed. phi is compared before and after around the changed cells only (within
    ``phi_radius``, 1 for :func:`grid.phi`, whose value depends on the 3 x 3 neighbourhood).
    For each affected vertex ``rhs`` is recomputed from its successors, the simple and
    exact form of the paper's edge-by-edge update.

Exact keys
    D* Lite's correctness rests on comparing keys exactly: on a grid many keys tie, and
    ties are broken by the second key component. In floating point two equal sums of move
    costs added in different orders can differ in the last bit, which reorders a tie and
    can end the search with a wrong cost. So the search runs on int64 costs in units of
    ``2^-b`` (``units = 2^b``): each move costs ``ceil(units * length * (1 + phi[t]))``, and
    the heuristic is ``units * max(dr, dc) + floor(units (sqrt 2 - 1)) * min(dr, dc)``
    (8-connected; a norm, so it obeys the triangle inequality that km needs, and consistent
    with the rounded-up costs) or ``units (dr + dc)``. A plan's ``cost`` is the float sum of
    its true move costs; the path is optimal for the rounded costs, so its true cost is
    within ``2^-b`` per move of the optimum.

    No sum may overflow int64. A finite g is the cost of a path without repeated cells, so
    at most ``H W`` moves of at most ``ceil(units * L * (1 + max_phi))`` each (L = sqrt 2
    8-connected, 1 4-connected), and a heuristic value is at most ``(H + W) units``. The
    planner takes the largest ``b <= 40`` with ``H W ceil(units L (1 + max_phi)) +
    (H + W) units <= 2^60`` (:func:`unit_bits`); km is kept <= 2^60 by re-keying the queue
    with km = 0 when the start's moves would push it higher (rare: km grows by the distance
    moved). Keys then stay below 2^61 and infinity is 2^62, so every sum stays below 2^63.
    With the default ``max_phi = 15`` (:func:`grid.phi` and the inflation risk stay <= 2):
    b = 40 up to 64 x 64 8-connected, 39 for 256 x 256, 37 for 512 x 512, 31 for
    4096 x 4096; maps that would need b < 20 (about 2^35 cells) are refused. phi outside
    [0, max_phi] (or NaN) raises ValueError, in the constructor and in :meth:`update`.

Ties
    The queue is ordered by k1, then underconsistent vertices (g < rhs) before
    overconsistent ones; underconsistent ones by the smaller second key, as in the paper,
    but overconsistent ones by the *larger* (towards the start, like A*'s tie-break on the
    smaller h), then by the distance from the line through the start and the goal (the
    magnitude of the cross product, capped below one cost unit so it never outweighs the
    second key), then by vertex index. A search stops when the start is not
    underconsistent and the top key is not below the start's k1, or equals it on an
    overconsistent vertex. The paper's order would expand every vertex whose k1 ties the
    start's before stopping, which on 4-connected unit-cost maps, where almost all
    vertices on near-optimal routes tie, is up to 7 times more than A*; with the line as
    the last tie-break, a search on an open 4-connected map expands the cells of one path
    and nothing else. The result is exact for any order among overconsistent ties: if
    rhs(start) were above the optimum, an overconsistent vertex on an optimal path would be
    queued with k1 strictly below the start's; if it were below, following the best moves
    from the start through vertices whose g is not above their rhs leads to an
    underconsistent vertex whose k1 is at most the start's, and underconsistent vertices
    on a tie come first. The same argument, applied along the path, shows that the path
    followed from the start (best moves on g) is optimal. Both steps use only that the
    heuristic is a lower bound (admissible), which the probe below relies on.

Probe
    A search from the goal pays where the start's side is the hard one: when obstacles
    near the start (new ones next to the agent, or a pocket it starts in) lengthen every
    route, the heuristic ``h(start, u)`` still promises the old length for every vertex
    on the goal's side, and the search must expand all of them (on 4-connected unit
    costs, where every route of the old length ties, a band along the whole route) before
    it may stop; an A* from the start meets the obstacles at once. So after
    ``probe_after`` expansions (``PROBE_AFTER``, 16; 0: never) a search runs a Dijkstra
    forwards from the start (breadth-first on 4-connected unit costs) until
    ``probe_cells`` cells (``PROBE_CELLS``, 64) are settled. Every path from the start to
    an unsettled cell u leaves the settled set through a frontier cell x (settled, with a
    move to an unsettled cell), so ``d(x) + h(x, u)``, minimised over the frontier, is a
    lower bound on the cost from the start to u at least as large as ``h(start, u)``; for
    a settled cell the exact ``d(u)`` is used. The minimum is taken in O(1) for cells
    beyond the frontier's bounding box on both axes, from linear lower bounds whose
    constants are computed once per probe (``_dstar_kernels.probe_bounds``; exact
    4-connected), and by scanning the frontier elsewhere (or, for a frontier of more than
    ``_dstar_kernels.SCAN_MAX`` cells, from the best linear bound, valid everywhere). A
    vertex takes the bound where it puts its key at or past the start's, or (4-connected
    unit costs, where the order among ties decides the work) raises its key by a cell's
    cost; with phi the bound is looked at only for vertices whose key is within the
    frontier's largest excess over h of the start's key, so that it costs little where it
    cannot help. A replan that goes on probes again, each time 4 times further (up to
    ``PROBE_MAX_CELLS``, 4096, or the map), after as many more expansions as the new probe
    settles, so that probing costs about what the expansions between probes cost: where
    costs rose around the agent (phi near new obstacles), 64 cells are too few to refute
    the old routes, and on Berlin_1_256 with 1 + phi a replan expanded up to 8 times more
    vertices than A* from scratch. A first search probes once (on random maps more probes
    cost it more than they saved).

    A queue of at most ``REKEY_MAX`` (1024) vertices takes a probe's bounds at once, in
    one heapify; on a larger queue they are applied lazily, a popped vertex queued again
    with its new key instead of expanded. The bounds hold for this start and map; the
    vertices whose queued key rose are listed, and the keys are kept after the search
    while they stay lower bounds, which spares the next searches from deferring the same
    vertices again: while no cell is freed and no cost falls, distances only grow, and if
    the new start s' is reached from the old one s by following best moves on g (as the
    agent follows its plan) within ``2 (|dr| + |dc|) + 8`` moves, a bound b(u) on the cost
    from s gives ``cost(s', u) >= b(u) - cost(s, s')`` by the triangle inequality, so km
    grows by the cost of that walk instead of ``h(s, s')`` (which it is at least, so plain
    keys stay lower bounds too). Otherwise the next plan lowers the listed keys to the
    plain ones. On random 512 x 512 maps the probe turns a replan after obstacles next to
    the agent from several times the work of A* from scratch into a small fraction of it,
    and on 64 x 64 maps (where the fixed costs of a call count) keeping the keys makes
    such replans cheaper than A* (measured by ``benchmarks/bench_peers.py``).

Compiled with numba (:mod:`grid._dstar_kernels`): the indexed binary heap of :mod:`grid._heap`
in arrays, one entry per vertex, so memory is fixed: 84 bytes per cell (108 with phi), and for the probes
384 bytes per cell the largest one may settle (1.6 MB from 4,096 cells up). The kernels
allocate nothing and run without numba's reference counting (it made each heap
operation about 8 times slower); the planner's arrays travel in two blocks and its
constants in one state array, so that a call from Python passes seven arguments.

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

import math
import operator
import weakref
from array import array
from collections.abc import Iterable

import numpy as np

from grid import _dstar_kernels as _k
from grid._checks import _count, _diagonal, _field, _map, _number, _on_map
from grid.search import Plan

__all__ = ["MIN_UNIT_BITS", "PHI_MAX", "PROBE_AFTER", "PROBE_CELLS", "PROBE_MAX_CELLS",
           "REKEY_MAX", "UNITS", "DStarLite", "unit_bits"]

Cell = tuple[int, int]
INF = math.inf
SQRT2 = math.sqrt(2.0)

#: Integer cost units per unit of cost on maps small enough (see "Exact keys").
UNITS = 1 << 40
#: The default bound on phi (see "Exact keys"); larger values need ``max_phi``.
PHI_MAX = 15.0
#: Maps whose bound would need units coarser than 2^-MIN_UNIT_BITS are refused.
MIN_UNIT_BITS = 20
#: Every finite g plus every heuristic value stays at most this (see "Exact keys").
G_LIMIT = 1 << 60
#: A search probes forwards from the start after expanding this many vertices (see "Probe").
PROBE_AFTER = 16
#: Cells the first probe of a search settles (see "Probe").
PROBE_CELLS = 64
#: Later probes of a search settle up to this many cells (see "Probe").
PROBE_MAX_CELLS = 4096
#: A queue of at most this many vertices takes a probe's bounds at once (see "Probe").
REKEY_MAX = 1024
_NO_PHI = np.zeros(0, dtype=np.float64)
_NO_PHI_2D = np.zeros((0, 0), dtype=np.float64)
_NO_PROBE = np.zeros((3, 0), dtype=np.int64)
_NO_FRONTIER = np.zeros((0, 3), dtype=np.int64)


# The arrays of a planner that is garbage collected are kept for the next one of the same
# shape (up to this many cells): on large maps, first-touch page faults on fresh arrays cost
# as much as a search (as for grid.search's shared buffers). One spare array per name.
_REUSE_CELLS = 1 << 20
_pool: dict[str, np.ndarray] = {}


def _take(name: str, shape: tuple[int, int], dtype) -> np.ndarray | None:
    """The pooled array of this name, if it has this shape and dtype."""
    arr = _pool.pop(name, None)
    if arr is not None and arr.shape == shape and arr.dtype == dtype:
        return arr
    return None


def _give(bufs: dict[str, np.ndarray]) -> None:
    for name, arr in bufs.items():
        if 0 < arr.shape[-1] <= _REUSE_CELLS:
            _pool[name] = arr


def unit_bits(height: int, width: int, max_phi: float, diagonal: bool) -> int:
    """The largest b <= 40 such that integer costs in units of 2^-b keep every g plus the
    heuristic at most ``G_LIMIT``: ``H W ceil(2^b L (1 + max_phi)) + (H + W) 2^b <= 2^60``,
    with L the longest move (sqrt 2 or 1). -1 when even b = 0 does not fit."""
    length = SQRT2 if diagonal else 1.0
    cells = height * width
    for bits in range(40, -1, -1):
        unit = 1 << bits
        if cells * math.ceil(length * (1.0 + max_phi) * unit) + (height + width) * unit <= G_LIMIT:
            return bits
    return -1


class DStarLite:
    """An incremental D* Lite planner for one goal on one map that changes over time.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked; copied. Integer arrays are read as ``!= 0``.
    goal : (row, col)
        The goal cell, free.
    phi : (H, W) float array, optional
        Risk per cell, finite, >= 0 and <= ``max_phi``; a move into t costs
        ``length * (1 + phi[t])``. None: unit cost per length. Copied.
    connectivity : {4, 8}
        As for :func:`grid.astar`.
    max_phi : float
        The largest phi this planner accepts, now and in :meth:`update` (it sets the cost
        unit, see "Exact keys"); ``PHI_MAX`` (15) by default.
    probe_after : int
        A search probes forwards from the start after expanding this many vertices (see
        "Probe"); 0: never. ``PROBE_AFTER`` (16) by default. Plans cost the same either
        way; only the work differs.
    probe_cells : int
        Cells the first probe of a search settles, >= 1; ``PROBE_CELLS`` (64) by default.
        Later probes of a replan settle up to ``max(probe_cells, min(PROBE_MAX_CELLS,
        cells))``.

    Raises
    ------
    ValueError
        If the goal is off the map or blocked, phi has another shape or a negative, NaN,
        infinite or too large value, connectivity is not 4 or 8, the map is empty, the
        map is too large for exact integer keys (see "Exact keys"), probe_after is
        negative or probe_cells below 1.
    TypeError
        If blocked is not a boolean or integer array, phi not a real array, or
        probe_after or probe_cells not an int.

    Attributes
    ----------
    expanded_total : int
        Vertices expanded over the planner's life.
    units : int
        Integer cost units per unit of cost, a power of 2 (``UNITS`` on maps up to about
        1,000,000 cells).
    """

    def __init__(
        self,
        blocked: np.ndarray,
        goal: Cell,
        phi: np.ndarray | None = None,
        connectivity: int = 4,
        *,
        max_phi: float = PHI_MAX,
        probe_after: int = PROBE_AFTER,
        probe_cells: int = PROBE_CELLS,
    ) -> None:
        blocked = _map(blocked, "", "blocked", kinds="biu")
        self._diagonal = _diagonal(connectivity)
        self.connectivity = connectivity
        self._h, self._w = blocked.shape
        if blocked.size == 0:
            raise ValueError(f"blocked must not be empty, got shape {blocked.shape}")
        self._max_phi = max_phi = _number(max_phi, "", "max_phi")
        probe_after = _count(probe_after, "", "probe_after", 0)
        probe_cells = min(_count(probe_cells, "", "probe_cells", 1), self._h * self._w)
        self._set_units()
        gr, gc = self._check_cell(goal, "goal")
        if blocked[gr, gc]:
            raise ValueError(f"goal {(gr, gc)} is blocked")
        self.goal = (gr, gc)
        phi_in = _NO_PHI_2D if phi is None else _field(phi, (self._h, self._w))
        if not blocked.flags.c_contiguous:
            blocked = np.ascontiguousarray(blocked)
        budget_max = max(probe_cells, min(PROBE_MAX_CELLS, self._h * self._w))
        self._take_buffers(phi is not None, 8 * budget_max + 1 if probe_after else 0)
        goal_v = gr * self._w + gc
        bad = _k.init_blocks(blocked, phi_in, float(self.units), max_phi, self._ib, self._bb,
                             self._phi, goal_v)
        if bad >= 0:
            r, c = divmod(bad, self._w)
            raise ValueError(f"phi must be finite, >= 0 and <= max_phi = {max_phi:g} "
                             f"everywhere, got {phi_in[r, c]!r} at {(r, c)}")
        self._state = self._initial_state(goal_v, probe_after, probe_cells, budget_max)
        self.expanded_total = 0

    def _set_units(self) -> None:
        """The integer cost unit: 2^-b with the largest b that keeps every key exact."""
        bits = unit_bits(self._h, self._w, self._max_phi, self._diagonal)
        if bits < MIN_UNIT_BITS:
            raise ValueError(
                f"blocked: a {self._h} x {self._w} map with phi up to {self._max_phi:g} is too "
                f"large for exact integer keys (costs would need units coarser than "
                f"2^-{MIN_UNIT_BITS}); lower max_phi or split the map")
        self.units = 1 << bits
        self._units_f = float(self.units)
        self._unit = self.units
        self._unit_diag = math.ceil(SQRT2 * self.units)
        self._h_diag = math.floor((SQRT2 - 1.0) * self.units)
        assert self._unit + self._h_diag <= self._unit_diag

    def _take_buffers(self, with_phi: bool, probe_room: int) -> None:
        """The kernels' arrays, pooled ones where they fit (given back when this planner
        goes); ``probe_room`` 0: no probe."""
        n = self._h * self._w
        rows = _k.R_DIAG + 1 if with_phi else _k.R_ULIST + 1
        # The kernels leave the probe's costs at INF and the marks at 0 (B_MARK, B_PS),
        # so pooled blocks need no clearing but for the raised list's marks.
        ib = _take(f"ib{rows}", (rows, n), np.int64)
        if ib is None:
            ib = np.empty((rows, n), dtype=np.int64)
            ib[_k.R_PD].fill(_k.INF)
        bb = _take("bb", (4, n), np.int8)
        if bb is None:
            bb = np.zeros((4, n), dtype=np.int8)
        else:
            bb[_k.B_RAISED].fill(0)
        self._ib, self._bb = ib, bb
        self._pairs = ib[_k.R_PATH:_k.R_ULIST + 1].reshape(n, 2)  # a plan's cells
        bufs = {f"ib{rows}": ib, "bb": bb}
        self._phi, self._pb, self._fr = _NO_PHI, _NO_PROBE, _NO_FRONTIER
        for name, shape, dtype, attr, wanted in (
                ("phi", (n,), np.float64, "_phi", with_phi),
                ("pb", (3, probe_room), np.int64, "_pb", probe_room > 0),
                ("fr", (probe_room, 3), np.int64, "_fr", probe_room > 0)):
            if wanted:
                arr = _take(name, shape, dtype)
                bufs[name] = arr if arr is not None else np.empty(shape, dtype=dtype)
                setattr(self, attr, bufs[name])
        weakref.finalize(self, _give, bufs)

    def _initial_state(self, goal_v: int, probe_after: int, probe_cells: int,
                       budget_max: int) -> np.ndarray:
        """The kernels' scalar state before the first search (the goal on the heap)."""
        state = np.zeros(_k.S_SIZE, dtype=np.int64)
        state[_k.S_HEAP] = 1  # the goal
        state[_k.S_START] = goal_v
        state[_k.S_LAST] = -1
        state[_k.S_GOAL] = goal_v
        state[_k.S_KM_LIMIT] = G_LIMIT
        state[_k.S_REKEY_MAX] = REKEY_MAX
        state[_k.S_TRIGGER] = probe_after
        state[_k.S_BUDGET] = probe_cells
        state[_k.S_BUDGET_MAX] = budget_max
        state[_k.S_UNIT] = self._unit
        state[_k.S_UNIT_DIAG] = self._unit_diag
        state[_k.S_H_DIAG] = self._h_diag
        state[_k.S_ROWS] = self._h
        state[_k.S_COLS] = self._w
        state[_k.S_DIAGONAL] = self._diagonal
        return state

    # ------------------------------------------------------------------ validation

    def _check_cell(self, cell: Cell, name: str) -> tuple[int, int]:
        return _on_map(cell, (self._h, self._w), name)

    def _check_cells(self, cells, name: str) -> np.ndarray:
        """Changed cells as a (k, 2) int64 array; on the map, except for a short list of pairs
        of ints, whose bounds the update kernel checks."""
        if isinstance(cells, (list, tuple)) and len(cells) <= 64:
            # A few cells (the usual case): pairs of ints straight into a buffer, which
            # refuses anything else (then the checks below); the kernel checks the bounds.
            flat = array("q")
            try:
                for r, c in cells:
                    flat.append(r)
                    flat.append(c)
            except (TypeError, ValueError, OverflowError):
                pass
            else:
                return np.frombuffer(flat, dtype=np.int64).reshape(-1, 2)
            cells = [self._check_cell(cell, name) for cell in cells]
            return np.array(cells, dtype=np.int64).reshape(-1, 2)
        if not isinstance(cells, np.ndarray):
            cells = list(cells)
            if not cells:
                return np.zeros((0, 2), dtype=np.int64)
        try:
            arr = np.asarray(cells)
        except ValueError:
            raise ValueError(f"{name} must be (row, col) pairs of ints") from None
        if arr.size == 0:
            return np.zeros((0, 2), dtype=np.int64)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ValueError(f"{name} must be (row, col) pairs, got an array of shape {arr.shape}")
        if arr.dtype.kind == "f":
            if not np.all(np.isfinite(arr) & (arr == np.round(arr))):
                raise ValueError(f"{name} must be (row, col) pairs of ints")
        elif arr.dtype.kind not in "iu":
            raise ValueError(f"{name} must be (row, col) pairs of ints, got dtype {arr.dtype}")
        rows = arr[:, 0]
        cols = arr[:, 1]
        off = (rows < 0) | (rows >= self._h) | (cols < 0) | (cols >= self._w)
        if off.any():
            r, c = (int(v) for v in arr[int(np.argmax(off))])
            raise ValueError(f"{name} {(r, c)} is outside the {self._h} x {self._w} map")
        return np.ascontiguousarray(arr, dtype=np.int64)

    # ------------------------------------------------------------------ public

    def plan(self, start: Cell) -> Plan:
        """A cheapest path from ``start`` to the goal on the current map.

        The start may differ from the previous call's (the agent moved); ``km`` grows by
        the heuristic distance between the two (or the cost of the walk, see "Probe").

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
        if (type(start) is tuple and len(start) == 2 and type(start[0]) is int
                and type(start[1]) is int and 0 <= start[0] < self._h and 0 <= start[1] < self._w):
            sr, sc = start  # the usual case, checked without _check_cell's conversions
        else:
            sr, sc = self._check_cell(start, "start")
        expanded, k, cost = _k.plan_blocks(self._ib, self._bb, self._phi, self._pb, self._fr,
                                           self._state, sr * self._w + sc)
        if expanded < 0:
            raise ValueError(f"start {(sr, sc)} is blocked")
        self.expanded_total += expanded
        if k == 0:
            return Plan(None, INF, expanded)
        cells = self._pairs[:k].copy()
        cells.setflags(write=False)
        return Plan(cells, float(cost), expanded)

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
        changed_cells : iterable of (row, col), or a (k, 2) int array
            Cells that became blocked or free since the last update (repeats are fine).
        blocked : (H, W) bool array
            The current map (read at the changed cells only).
        phi : (H, W) float array, optional
            The current phi, required when the planner was built with phi (ignored
            otherwise). Only cells within ``phi_radius`` of a changed cell are compared with
            the old values; elsewhere phi must be unchanged.
        phi_radius : int
            How far a change of one cell can change phi (1 for :func:`grid.phi`), >= 0.

        Raises
        ------
        ValueError
            If phi is missing but needed, has the wrong shape, or a negative, NaN, infinite
            or too large value near a changed cell; if blocked has the wrong shape, a
            changed cell is off the map or not a pair of ints, or phi_radius is negative.
            Nothing is changed then.
        TypeError
            If blocked or phi has a non-numeric dtype, or phi_radius is not an int.
        """
        h, w = self._h, self._w
        blocked = _map(blocked, "", "blocked", kinds="biu")
        if blocked.shape != (h, w):
            raise ValueError(f"blocked has shape {blocked.shape}, the map {(h, w)}")
        cells = self._check_cells(changed_cells, "changed cell")
        try:
            rad = phi_radius if type(phi_radius) is int else operator.index(phi_radius)
        except TypeError:
            raise TypeError(f"phi_radius must be an int, got {phi_radius!r}") from None
        if rad < 0:
            raise ValueError(f"phi_radius must be >= 0, got {phi_radius!r}")
        rad = min(rad, max(h, w))
        if len(cells) == 0:
            return
        if self._phi.size:
            if phi is None:
                raise ValueError("this planner uses phi: pass the updated phi to update()")
            phi = _field(phi, (h, w))
        else:
            phi = _NO_PHI_2D
        if not blocked.flags.c_contiguous:
            blocked = np.ascontiguousarray(blocked)
        status = _k.update_blocks(cells, blocked, phi, rad, self._ib, self._bb, self._phi,
                                  self._units_f, self._max_phi, self._state)
        if status > 0:
            r, c = (int(v) for v in cells[status - 1])
            raise ValueError(f"changed cell {(r, c)} is outside the {h} x {w} map")
        if status < 0:
            r, c = divmod(-status - 1, w)
            raise ValueError(f"phi must be finite, >= 0 and <= max_phi = {self._max_phi:g}, "
                             f"got {phi[r, c]!r} at {(r, c)}")

    def cost_to_goal(self, cell: Cell) -> float:
        """The cell's current estimate of its cost to the goal, ``min(g, rhs)``, in cost
        units: exact for the cells of the last plan's path, the start included (up to the
        rounding of "Exact keys"); inf when unknown or unreachable."""
        r, c = self._check_cell(cell, "cell")
        v = r * self._w + c
        g = int(min(self._ib[_k.R_G, v], self._ib[_k.R_RHS, v]))
        return INF if g >= _k.INF else g / self.units
