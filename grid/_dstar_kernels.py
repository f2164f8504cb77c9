"""Compiled D* Lite kernels behind :mod:`grid.dstar_lite`; the caller validates the arguments.

Vertices are flat indices ``row * W + col``. Costs, g, rhs and keys are int64 in the
planner's cost units (see "Exact keys" in :mod:`grid.dstar_lite`); ``INF`` stands for
infinity and every finite value stays below ``2**61``, so no sum overflows.

The queue is the indexed binary heap of :mod:`grid._heap` in arrays of one entry per vertex:
``hk1``, ``hsec``, ``hu`` hold the entries' first key, second key and vertex, ``pos[u]`` the
entry of u (-1 when u is not queued); the probe's Dijkstra uses its one-key heap. Entries
are ordered by (k1, sec, u). ``sec`` encodes the second key and
the kind of the vertex: ``m`` for an underconsistent vertex (g < rhs), ``SEC_OVER - m + t``
for an overconsistent one, with ``m = min(g, rhs)`` and ``t`` the distance tie-break of
"Ties" in :mod:`grid.dstar_lite` (below ``TB_CAP``, under one cost unit); so on equal k1
underconsistent vertices come first (smaller g first) and overconsistent ones after them,
larger g first, then nearer the start-goal line.

``state`` holds the scalars and the planner's constants: see the ``S_*`` indices. The
planner's per-vertex arrays are the rows of two blocks (``R_*`` of the int64 ``ib``, ``B_*``
of the int8 ``bb``), the probe's the rows of ``pb`` (``P_*``), and the entry points
(``*_blocks``) take those, so that a call from Python passes few arguments.
"""

from __future__ import annotations

import numba
import numpy as np

from grid import _heap as heap
from grid._kernels import DCOL, DROW, SQRT2


def _jit(**options):
    # Without NRT reference counting: these kernels allocate nothing and keep no array
    # past a call, and counting every array passed between the small helpers made a heap
    # operation about 8 times slower.
    return numba.njit(cache=True, _nrt=False, **options)


INF = np.int64(1 << 62)
SEC_OVER = np.int64(1 << 62)
TB_CAP = np.int64((1 << 20) - 1)  # below the smallest cost unit
# the move opposite to each of grid._kernels' DROW/DCOL moves
OPPOSITE = np.array([2, 3, 0, 1, 6, 7, 4, 5], dtype=np.int64)
SEC_MID = np.int64(1 << 61)  # below: underconsistent; above: overconsistent
UNREACHABLE = np.int64(1 << 60)  # the probe's bound for a cell the start cannot reach
PROBE_GROWTH = 4  # each later probe of a search settles this many times more cells
SCAN_MAX = 48  # a larger frontier is neither pruned nor scanned (see _h_probe)

# state slots
S_HEAP = 0  # entries in the heap
S_KM = 1  # the key modifier
S_START = 2  # the current start
S_LAST = 3  # the start of the previous plan, -1 before the first
S_GOAL = 4
S_KM_LIMIT = 5  # km above this: the queue is re-keyed with km = 0
S_TRIGGER = 6  # a search probes after expanding this many vertices; 0: never
S_BUDGET = 7  # cells the first probe of a search settles
S_UNIT = 8  # the cost of an orthogonal unit-cost move
S_UNIT_DIAG = 9  # of a diagonal one
S_H_DIAG = 10  # the octile heuristic's weight of the shorter axis
S_ROWS = 11
S_COLS = 12
S_DIAGONAL = 13  # 1: 8-connected
S_N_RAISED = 14  # vertices in the raised list (queued keys that may be the probe's)
S_REKEY_MAX = 15  # a queue of at most this many entries takes the probe's keys at once
S_LOOSE = 16  # 1: a cell was freed or a cost fell since the last plan
S_BUDGET_MAX = 17  # the most cells a later probe of the same search settles
S_PK = 18  # 13 slots: the probe's constants (see probe_bounds)
S_SIZE = 31

# rows of the int64 block ``ib`` (one entry per vertex each); ORTH and DIAG only with phi
# (PATH and ULIST adjacent: a path is written into both as (row, col) pairs; RAISED lists
# the vertices whose queued key may be above the plain one, see "Probe")
R_G, R_RHS, R_POS, R_HK1, R_HSEC, R_HU, R_PD, R_RAISED, R_PATH, R_ULIST, R_ORTH, R_DIAG = \
    range(12)
# rows of the int8 block ``bb`` (RAISED: 1 for the vertices on that list)
B_FREE, B_MARK, B_PS, B_RAISED = range(4)
# rows of the int64 probe block ``pb`` (8 times the largest probe's cells, plus 1, each)
P_TOUCHED, P_QD, P_QV = range(3)


@_jit(inline="always")
def _h(ar, ac, br, bc, unit, h_diag, diagonal):
    dr = abs(ar - br)
    dc = abs(ac - bc)
    if diagonal:
        if dr >= dc:
            return unit * dr + h_diag * dc
        return unit * dc + h_diag * dr
    return unit * (dr + dc)


@_jit()
def _remove(u, hk1, hsec, hu, pos, state):
    n = state[S_HEAP] - 1
    state[S_HEAP] = n
    heap.remove(hk1, hsec, hu, pos, pos[u], n)


@_jit()
def _pop(hk1, hsec, hu, pos, state):
    """Remove the root (:func:`grid._heap.pop`)."""
    n = state[S_HEAP] - 1
    state[S_HEAP] = n
    heap.pop(hk1, hsec, hu, pos, n)


@_jit(inline="always")
def _set_key(u, k1, sec, hk1, hsec, hu, pos, state):
    """Queue u with key (k1, sec), or move it there if it is queued already."""
    i = pos[u]
    if i < 0:
        heap.push(hk1, hsec, hu, pos, state[S_HEAP], k1, sec, u)
        state[S_HEAP] += 1
        return
    if hk1[i] == k1 and hsec[i] == sec:
        return
    up = heap.before(k1, sec, u, hk1[i], hsec[i], u)
    hk1[i] = k1
    hsec[i] = sec
    if up:
        heap.sift_up(hk1, hsec, hu, pos, i)
    else:
        heap.sift_down(hk1, hsec, hu, pos, i, state[S_HEAP])


@_jit(inline="always")
def _key(gu, ru, hsu, km, ur, uc, sr, sc, gr, gc):
    # (k1, sec) of an inconsistent vertex; hsu = h(start, u), (sr, sc) the start.
    if gu < ru:
        return gu + hsu + km, gu
    off_line = abs((ur - sr) * (gc - sc) - (uc - sc) * (gr - sr))
    return ru + hsu + km, SEC_OVER - ru + min(off_line, TB_CAP)


@_jit(inline="always")
def _update_vertex(u, ur, uc, sr, sc, km, g, rhs, hk1, hsec, hu, pos, state, unit, h_diag,
                   diagonal, gr, gc):
    # (sr, sc): the start's cell; (ur, uc): u's.
    gu = g[u]
    ru = rhs[u]
    if gu != ru:
        k1, sec = _key(gu, ru, _h(ur, uc, sr, sc, unit, h_diag, diagonal), km, ur, uc, sr, sc,
                       gr, gc)
        _set_key(u, k1, sec, hk1, hsec, hu, pos, state)
    elif pos[u] >= 0:
        _remove(u, hk1, hsec, hu, pos, state)


@_jit(inline="always")
def _target(ur, uc, m, free, h_, w):
    """The free cell that move m leads to from (ur, uc), or -1: off the map, blocked, or a
    diagonal that cuts a blocked corner."""
    vr = ur + DROW[m]
    vc = uc + DCOL[m]
    if vr < 0 or vr >= h_ or vc < 0 or vc >= w:
        return -1
    v = vr * w + vc
    if not free[v] or (m >= 4 and not (free[vr * w + uc] and free[ur * w + vc])):
        return -1
    return v


@_jit(inline="always")
def _move_cost(v, m, orth, diag, unit, unit_diag):
    """The cost of move m into v."""
    if orth.shape[0] > 0:
        return diag[v] if m >= 4 else orth[v]
    return unit_diag if m >= 4 else unit


@_jit(inline="always")
def _best_from(ur, uc, free, g, orth, diag, unit, unit_diag, h_, w, diagonal):
    """(min over moves out of the free cell (ur, uc) of cost + g(target), that move, its
    target): the first minimum in the fixed neighbour order; (INF, -1, -1) without a
    move."""
    best = INF
    best_m = -1
    best_v = -1
    for m in range(8 if diagonal else 4):
        v = _target(ur, uc, m, free, h_, w)
        if v < 0:
            continue
        t = _move_cost(v, m, orth, diag, unit, unit_diag) + g[v]
        if t < best:
            best = t
            best_m = m
            best_v = v
    return best, best_m, best_v


@_jit()
def _rhs(u, free, g, orth, diag, unit, unit_diag, h_, w, diagonal):
    """rhs of u != goal: its best move's cost + g of the target; INF when u is blocked or
    has no move."""
    if not free[u]:
        return INF
    return _best_from(u // w, u % w, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)[0]


@_jit()
def rekey(g, rhs, hk1, hsec, hu, pos, state, w, unit, h_diag, diagonal):
    """Recompute every queued key for the current start with km = 0, then rebuild the heap."""
    state[S_KM] = 0
    n = state[S_HEAP]
    start = state[S_START]
    sr = start // w
    sc = start % w
    for i in range(n):
        u = hu[i]
        k1, sec = _key(g[u], rhs[u], _h(u // w, u % w, sr, sc, unit, h_diag, diagonal), 0,
                       u // w, u % w, sr, sc, state[S_GOAL] // w, state[S_GOAL] % w)
        hk1[i] = k1
        hsec[i] = sec
    for i in range(n // 2 - 1, -1, -1):
        heap.sift_down(hk1, hsec, hu, pos, i, n)


@_jit()
def compute(free, orth, diag, unit, unit_diag, h_diag, h_, w, diagonal,
            g, rhs, hk1, hsec, hu, pos, state, pd, ps, touched, qd, qv, fr, raised, braised,
            budget_max):
    """ComputeShortestPath: expand until the start's rhs and the path from it are settled.

    It stops when the start is not underconsistent and the top key is not below the
    start's ``(min(g, rhs) + km)``, or equals it on an overconsistent vertex (see "Ties" in
    :mod:`grid.dstar_lite`). Probes (see "Probe") settle ``state[S_BUDGET]`` cells, then
    ``PROBE_GROWTH`` times more each, up to ``budget_max``. Returns the vertices expanded.
    """
    use_phi = orth.shape[0] > 0
    ties = not use_phi and not diagonal
    n_moves = 8 if diagonal else 4
    start = state[S_START]
    str_ = start // w
    stc = start % w
    goal = state[S_GOAL]
    gr_ = goal // w
    gc_ = goal % w
    km = state[S_KM]
    trigger = state[S_TRIGGER]
    budget = state[S_BUDGET]
    expanded = 0
    probing = False
    n_touched = 0
    n_fr = 0
    pk = state[S_PK:S_PK + 13]
    while state[S_HEAP] > 0:
        gs = g[start]
        rs = rhs[start]
        ks1 = (gs if gs < rs else rs) + km
        k1 = hk1[0]
        sec = hsec[0]
        if not (k1 < ks1 or (k1 == ks1 and sec < SEC_MID) or rs > gs):
            break
        u = hu[0]
        gu = g[u]
        ru = rhs[u]
        ur = u // w
        uc = u % w
        hs = _h(ur, uc, str_, stc, unit, h_diag, diagonal)
        hsu = hs
        if probing:
            hsu = _probe_h(u, ur, uc, gu, ru, hs, km, ks1, ties, str_, stc, pd, ps, fr, n_fr,
                           pk, unit, h_diag, diagonal)
        n1, nsec = _key(gu, ru, hsu, km, ur, uc, str_, stc, gr_, gc_)
        if heap.before(k1, sec, u, n1, nsec, u):
            # An outdated lower bound (the start moved, or the probe knows better): queue
            # it with its key now.
            hk1[0] = n1
            hsec[0] = nsec
            heap.sift_down(hk1, hsec, hu, pos, 0, state[S_HEAP])
            if hsu != hs:
                _list_raised(u, raised, braised, state)
            continue
        _pop(hk1, hsec, hu, pos, state)
        expanded += 1
        if expanded == trigger:
            # A search that goes on probes again, further: each probe costs about as
            # much as the expansions before it.
            if probing:
                unprobe(n_touched, touched, pd, ps)
            n_touched, n_fr = probe(start, free, orth, diag, unit, unit_diag, h_diag, h_, w,
                                    diagonal, budget, pd, ps, touched, qd, qv, fr)
            probe_bounds(fr, n_fr, str_, stc, unit, h_diag, diagonal, pk)
            probing = True
            if budget < budget_max:
                budget = min(budget * PROBE_GROWTH, budget_max)
                trigger += budget
            if state[S_HEAP] <= state[S_REKEY_MAX]:
                # A small queue takes the probe's keys at once, in one heapify, rather
                # than one by one as its entries come to the top.
                gs = g[start]
                rs = rhs[start]
                probe_rekey(g, rhs, hk1, hsec, hu, pos, state, (gs if gs < rs else rs) + km,
                            ties, pd, ps, fr, n_fr, pk, w, unit, h_diag, diagonal, raised,
                            braised)
        if gu > ru:
            # Overconsistent: settle g, then offer the cheaper way to the predecessors.
            g[u] = ru
            if not free[u]:
                continue
            into_orth = (orth[u] if use_phi else unit) + ru
            into_diag = (diag[u] if use_phi else unit_diag) + ru
            for m in range(n_moves):
                # s, the cell that move m from it leads into u (the opposite move from u)
                s = _target(ur, uc, OPPOSITE[m], free, h_, w)
                if s < 0 or s == goal:
                    continue
                t = into_diag if m >= 4 else into_orth
                if t < rhs[s]:
                    rhs[s] = t
                    _update_vertex(s, ur - DROW[m], uc - DCOL[m], str_, stc, km, g, rhs, hk1,
                                   hsec, hu, pos, state, unit, h_diag, diagonal, gr_, gc_)
        else:
            # Underconsistent: raise g to inf, re-derive rhs of u and of the predecessors
            # whose best move went into u.
            g[u] = INF
            if u != goal:
                rhs[u] = _rhs(u, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
            _update_vertex(u, ur, uc, str_, stc, km, g, rhs, hk1, hsec, hu, pos, state, unit,
                           h_diag, diagonal, gr_, gc_)
            if gu >= INF:
                continue
            into_orth = (orth[u] if use_phi else unit) + gu
            into_diag = (diag[u] if use_phi else unit_diag) + gu
            for m in range(n_moves):
                s = _target(ur, uc, OPPOSITE[m], free, h_, w)
                if s < 0 or s == goal:
                    continue
                # rhs(s) <= the cost through u always; only an equality can change.
                if rhs[s] != (into_diag if m >= 4 else into_orth):
                    continue
                rhs[s] = _rhs(s, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
                _update_vertex(s, ur - DROW[m], uc - DCOL[m], str_, stc, km, g, rhs, hk1, hsec,
                               hu, pos, state, unit, h_diag, diagonal, gr_, gc_)
    if probing:
        unprobe(n_touched, touched, pd, ps)
    return expanded


@_jit()
def _walk(a, b, free, g, orth, diag, unit, unit_diag, h_, w, diagonal):
    """The cost of the walk from a to b along best moves on g (as a plan's path is
    followed), or -1 when it does not reach b within ``2 (|dr| + |dc|) + 8`` moves."""
    if not free[a]:
        return -1
    ar = a // w
    ac = a % w
    cost = 0
    for _ in range(2 * (abs(ar - b // w) + abs(ac - b % w)) + 8):
        best, m, v = _best_from(ar, ac, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
        if m < 0 or best >= INF:
            return -1
        cost += _move_cost(v, m, orth, diag, unit, unit_diag)
        if v == b:
            return cost
        ar += DROW[m]
        ac += DCOL[m]
    return -1


@_jit()
def plan(free, orth, diag, phi, unit, unit_diag, h_diag, h_, w, diagonal,
         g, rhs, hk1, hsec, hu, pos, state, s, path, pd, ps, touched, qd, qv, fr, raised,
         braised):
    """Move the start to s (km grows, or the queue is re-keyed: see "Probe" in
    :mod:`grid.dstar_lite`), search, and write the path into ``path``.

    Returns ``(expanded, k, cost)``: the path is the first k (row, col) pairs of ``path``
    (2 entries per vertex), start first (k = 0 when there is none); ``cost`` is the float
    sum of its true move costs.
    """
    last = state[S_LAST]
    moved = last >= 0 and s != last
    n_raised = state[S_N_RAISED]
    if moved or n_raised:
        dh = _h(last // w, last % w, s // w, s % w, unit, h_diag, diagonal) if moved else 0
        # Probe keys kept from earlier searches hold while nothing got cheaper, with km
        # grown by the cost of a walk from the last start (see "Probe"); otherwise they
        # are lowered to the plain keys.
        dk = dh
        if n_raised and moved and not state[S_LOOSE]:
            dk = _walk(last, s, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
        keep = n_raised == 0 or (not state[S_LOOSE] and dk >= 0)
        state[S_START] = s
        if state[S_KM] + (dk if keep else dh) > state[S_KM_LIMIT]:
            rekey(g, rhs, hk1, hsec, hu, pos, state, w, unit, h_diag, diagonal)
            for i in range(n_raised):
                braised[raised[i]] = 0
            state[S_N_RAISED] = 0
        elif keep:
            state[S_KM] += dk
        else:
            state[S_KM] += dh
            lower_raised(g, rhs, hk1, hsec, hu, pos, state, raised, braised, w, unit, h_diag,
                         diagonal)
    state[S_LOOSE] = 0
    state[S_LAST] = s
    state[S_START] = s
    # A first search probes once: on random maps further probes cost it more than they
    # save, while a replan whose repair spreads (costs that rose around the agent) gains.
    expanded = compute(free, orth, diag, unit, unit_diag, h_diag, h_, w, diagonal,
                       g, rhs, hk1, hsec, hu, pos, state, pd, ps, touched, qd, qv, fr, raised,
                       braised, state[S_BUDGET_MAX] if last >= 0 else state[S_BUDGET])
    if g[s] >= INF and rhs[s] >= INF:
        return expanded, 0, np.inf
    use_phi = phi.shape[0] > 0
    goal = state[S_GOAL]
    n = h_ * w
    sr = s // w
    sc = s % w
    path[0] = sr
    path[1] = sc
    k = 1
    cost = 0.0
    while s != goal:
        best, m, s = _best_from(sr, sc, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
        if m < 0 or best >= INF or k >= n:
            # No move, or a walk longer than the map (a loop): no path.
            return expanded, 0, np.inf
        length = SQRT2 if m >= 4 else 1.0
        cost += length * (1.0 + phi[s]) if use_phi else length
        sr += DROW[m]
        sc += DCOL[m]
        path[2 * k] = sr
        path[2 * k + 1] = sc
        k += 1
    return expanded, k, cost


@_jit()
def update(cells, blocked, phi_new, rad, free, orth, diag, phi, units_f, phi_max,
           unit, unit_diag, h_diag, h_, w, diagonal, g, rhs, hk1, hsec, hu, pos, state, mark,
           affected):
    """Apply map changes at ``cells`` ((k, 2) int64): their blocked state from
    ``blocked``, and phi from ``phi_new`` within ``rad`` of them (when the planner has phi).

    ``mark`` is a zeroed int8 array of one entry per vertex, left zeroed; ``affected`` one
    of int64 for scratch. Returns 0; ``1 + i`` when ``cells[i]`` is the first off the map;
    or ``-(1 + index)`` of the first cell (row * W + col) whose new phi is negative, NaN or
    above ``phi_max``. Nothing is changed in the last two cases.
    """
    use_phi = phi.shape[0] > 0
    k = cells.shape[0]
    for i in range(k):
        r = cells[i, 0]
        c = cells[i, 1]
        if r < 0 or r >= h_ or c < 0 or c >= w:
            return 1 + i
    if use_phi:
        # Check every phi value that will be read before changing anything.
        for i in range(k):
            r = cells[i, 0]
            c = cells[i, 1]
            for rr in range(max(r - rad, 0), min(r + rad + 1, h_)):
                for cc in range(max(c - rad, 0), min(c + rad + 1, w)):
                    p = phi_new[rr, cc]
                    if not (p >= 0.0 and p <= phi_max):
                        return -(1 + rr * w + cc)
    # Vertices whose outgoing edges may change, collected once each (so at most all).
    n_aff = 0
    goal = state[S_GOAL]
    for i in range(k):
        r = cells[i, 0]
        c = cells[i, 1]
        if not free[r * w + c] and not blocked[r, c]:
            state[S_LOOSE] = 1
        free[r * w + c] = not blocked[r, c]
        for rr in range(max(r - 1, 0), min(r + 2, h_)):
            for cc in range(max(c - 1, 0), min(c + 2, w)):
                if not diagonal and rr != r and cc != c:
                    continue  # 4-connected: no edge of a diagonal neighbour meets the cell
                v = rr * w + cc
                if mark[v] == 0:
                    mark[v] = 1
                    affected[n_aff] = v
                    n_aff += 1
    if use_phi:
        for i in range(k):
            r = cells[i, 0]
            c = cells[i, 1]
            for vr in range(max(r - rad, 0), min(r + rad + 1, h_)):
                for vc in range(max(c - rad, 0), min(c + rad + 1, w)):
                    v = vr * w + vc
                    p = phi_new[vr, vc]
                    if p == phi[v]:
                        continue
                    if p < phi[v]:
                        state[S_LOOSE] = 1
                    phi[v] = p
                    orth[v] = np.int64(np.ceil((1.0 + p) * units_f))
                    diag[v] = np.int64(np.ceil(SQRT2 * (1.0 + p) * units_f))
                    # Edges into v changed: their sources are v's neighbours.
                    for rr in range(max(vr - 1, 0), min(vr + 2, h_)):
                        for cc in range(max(vc - 1, 0), min(vc + 2, w)):
                            if not diagonal and rr != vr and cc != vc:
                                continue
                            s = rr * w + cc
                            if mark[s] == 0:
                                mark[s] = 1
                                affected[n_aff] = s
                                n_aff += 1
    start = state[S_START]
    str_ = start // w
    stc = start % w
    gr_ = goal // w
    gc_ = goal % w
    km = state[S_KM]
    for i in range(n_aff):
        u = affected[i]
        mark[u] = 0
        if u != goal:
            rhs[u] = _rhs(u, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
        _update_vertex(u, u // w, u % w, str_, stc, km, g, rhs, hk1, hsec, hu, pos, state, unit,
                       h_diag, diagonal, gr_, gc_)
    return 0


@_jit()
def init(blocked, phi_in, units_f, max_phi, free, g, rhs, pos, phi, orth, diag):
    """Fill a new planner's arrays: free cells, g = rhs = INF, nothing queued, and with
    phi (``phi_in`` non-empty) the copy of phi and the move costs into each cell.

    Returns -1, or the first cell (row * W + col) whose phi is negative, NaN or above
    ``max_phi``.
    """
    h_, w = blocked.shape
    use_phi = phi_in.shape[0] > 0
    for r in range(h_):
        for c in range(w):
            v = r * w + c
            free[v] = not blocked[r, c]
            g[v] = INF
            rhs[v] = INF
            pos[v] = -1
            if use_phi:
                p = phi_in[r, c]
                if not (p >= 0.0 and p <= max_phi):
                    return v
                phi[v] = p
                orth[v] = np.int64(np.ceil((1.0 + p) * units_f))
                diag[v] = np.int64(np.ceil(SQRT2 * (1.0 + p) * units_f))
    return -1


# ---------------------------------------------------------------- the probe (see "Probe")


@_jit()
def probe(start, free, orth, diag, unit, unit_diag, h_diag, h_, w, diagonal, budget,
          pd, ps, touched, qd, qv, fr):
    """Dijkstra forwards from the start until ``budget`` cells are settled (breadth-first
    where every move costs one unit).

    Leaves ``pd[v]`` the exact cost from the start of every settled v (``ps[v] = 1``) and
    writes the frontier into ``fr`` (rows: row, col, cost): the settled cells with a move
    into an unsettled free cell, without those another frontier cell dominates
    (``d(x') + h(x', x) <= d(x)``). Returns ``(cells touched, frontier size)``; the touched
    cells are listed in ``touched`` for :func:`unprobe`.
    """
    n_moves = 8 if diagonal else 4
    n_touched = 1
    touched[0] = start
    pd[start] = 0
    if not diagonal and orth.shape[0] == 0:
        n_touched = _bfs(start, free, unit, h_, w, budget, pd, ps, touched)
        return n_touched, _frontier(n_touched, free, h_, w, n_moves, unit, h_diag, diagonal,
                                    pd, ps, touched, fr)
    qd[0] = 0
    qv[0] = start
    nq = 1
    settled = 0
    while nq > 0 and settled < budget:
        d = qd[0]
        u = qv[0]
        nq -= 1
        if nq > 0:
            heap.pop_one(qd, qv, nq)
        if ps[u] or d > pd[u]:
            continue
        ps[u] = 1
        settled += 1
        ur = u // w
        uc = u % w
        for m in range(n_moves):
            v = _target(ur, uc, m, free, h_, w)
            if v < 0 or ps[v]:
                continue
            t = d + _move_cost(v, m, orth, diag, unit, unit_diag)
            if t < pd[v]:
                if pd[v] >= INF:
                    touched[n_touched] = v
                    n_touched += 1
                pd[v] = t
                heap.push_one(qd, qv, nq, t, v)
                nq += 1
    return n_touched, _frontier(n_touched, free, h_, w, n_moves, unit, h_diag, diagonal, pd, ps,
                                touched, fr)


@_jit()
def _bfs(start, free, unit, h_, w, budget, pd, ps, touched):
    """:func:`probe`'s Dijkstra where every move costs ``unit`` (4-connected, no phi): a
    breadth-first search, ``touched`` its queue. Returns the cells touched."""
    n_touched = 1
    head = 0
    while head < n_touched and head < budget:
        u = touched[head]
        head += 1
        ps[u] = 1
        d = pd[u] + unit
        ur = u // w
        uc = u % w
        for m in range(4):
            v = _target(ur, uc, m, free, h_, w)
            if v >= 0 and pd[v] >= INF:
                pd[v] = d
                touched[n_touched] = v
                n_touched += 1
    return n_touched


@_jit()
def _frontier(n_touched, free, h_, w, n_moves, unit, h_diag, diagonal, pd, ps, touched, fr):
    """Write :func:`probe`'s frontier into ``fr``; returns its size."""
    n_fr = 0
    for j in range(n_touched):
        x = touched[j]
        if not ps[x]:
            continue
        xr = x // w
        xc = x % w
        for m in range(n_moves):
            v = _target(xr, xc, m, free, h_, w)
            if v < 0 or ps[v]:
                continue
            fr[n_fr, 0] = xr
            fr[n_fr, 1] = xc
            fr[n_fr, 2] = pd[x]
            n_fr += 1
            break
    if n_fr > SCAN_MAX:
        return n_fr  # not scanned, so not pruned: the linear bounds do not need it
    kept = 0
    for i in range(n_fr):
        xr = fr[i, 0]
        xc = fr[i, 1]
        dx = fr[i, 2]
        dominated = False
        for j in range(n_fr):
            if j != i:
                b = fr[j, 2] + _h(fr[j, 0], fr[j, 1], xr, xc, unit, h_diag, diagonal)
                if b < dx or (b == dx and j < i):
                    dominated = True
                    break
        if not dominated:
            fr[kept, 0] = xr
            fr[kept, 1] = xc
            fr[kept, 2] = dx
            kept += 1
    return kept


@_jit()
def unprobe(n_touched, touched, pd, ps):
    for j in range(n_touched):
        v = touched[j]
        pd[v] = INF
        ps[v] = 0


@_jit()
def probe_bounds(fr, n_fr, sr0, sc0, unit, h_diag, diagonal, pk):
    """Into ``pk``: the frontier's bounding box (0-3), for each sign pair and axis order the
    constant of the linear lower bound of ``d(x) + h(x, u)`` (4-11, see :func:`_h_probe`)
    and the least excess ``d(x) - h(start, x)`` of a frontier cell (12)."""
    a = unit
    b = h_diag if diagonal else unit
    pk[0] = pk[2] = INF
    pk[1] = pk[3] = -INF
    for k in range(4, 12):
        pk[k] = INF
    pk[12] = 0
    for i in range(n_fr):
        xr = fr[i, 0]
        xc = fr[i, 1]
        d = fr[i, 2]
        pk[12] = max(pk[12], d - _h(xr, xc, sr0, sc0, unit, h_diag, diagonal))
        pk[0] = min(pk[0], xr)
        pk[1] = max(pk[1], xr)
        pk[2] = min(pk[2], xc)
        pk[3] = max(pk[3], xc)
        k = 4
        for sr in (1, -1):
            for sc in (1, -1):
                pk[k] = min(pk[k], d - a * sr * xr - b * sc * xc)
                pk[k + 1] = min(pk[k + 1], d - b * sr * xr - a * sc * xc)
                k += 2


@_jit(inline="always")
def _h_probe(u, ur, uc, sr, sc, pd, ps, fr, n_fr, pk, unit, h_diag, diagonal):
    """A lower bound on the cost from the start to u: exact for a settled cell, else at
    least h(start, u) and ``min over frontier cells x of d(x) + h(x, u)``.

    h(x, u) is ``a max(|dr|, |dc|) + b min(|dr|, |dc|)`` (a = b = unit 4-connected), at
    least ``a sr dr + b sc dc`` and ``b sr dr + a sc dc`` for any signs sr, sc; so the
    minimum is at least the largest of these linear bounds, whose constants
    :func:`probe_bounds` took over the frontier once, and equals it (4-connected) when u
    lies beyond the frontier's box on both axes. Elsewhere the frontier is scanned.
    """
    if ps[u]:
        return pd[u]
    hs = _h(ur, uc, sr, sc, unit, h_diag, diagonal)
    if n_fr == 0:
        return UNREACHABLE  # the start's whole region was settled, without u
    if ur >= pk[1]:
        qr = 1
    elif ur <= pk[0]:
        qr = -1
    else:
        qr = 0
    if uc >= pk[3]:
        qc = 1
    elif uc <= pk[2]:
        qc = -1
    else:
        qc = 0
    a = unit
    b = h_diag if diagonal else unit
    if qr != 0 and qc != 0:
        k = 4 + (0 if qr > 0 else 4) + (0 if qc > 0 else 2)
        best = a * qr * ur + b * qc * uc + pk[k]
        if diagonal:
            best = max(best, b * qr * ur + a * qc * uc + pk[k + 1])
    elif n_fr > SCAN_MAX:
        # Every linear bound holds everywhere; the best of them, without a scan.
        best = -INF
        k = 4
        for sr_ in (1, -1):
            for sc_ in (1, -1):
                best = max(best, a * sr_ * ur + b * sc_ * uc + pk[k])
                if diagonal:
                    best = max(best, b * sr_ * ur + a * sc_ * uc + pk[k + 1])
                k += 2
    else:
        best = INF
        for i in range(n_fr):
            best = min(best, fr[i, 2] + _h(fr[i, 0], fr[i, 1], ur, uc, unit, h_diag, diagonal))
    return max(best, hs)


@_jit(inline="always")
def _probe_h(u, ur, uc, gu, ru, hsu, km, ks1, ties, sr, sc, pd, ps, fr, n_fr, pk, unit,
             h_diag, diagonal):
    """The heuristic u is keyed with once the probe ran: the probe's bound where it puts
    u's key at or past the start's k1 ``ks1``, and on 4-connected unit costs (``ties``),
    where near-optimal routes tie and the order among them decides the work, where it
    raises u's key by a cell's cost at least; else the plain ``hsu``. Elsewhere a raise
    would cost a heap move for little, and with phi or diagonals the bound is only looked
    at for vertices whose key is within the frontier's largest excess of the start's."""
    mu = gu if gu < ru else ru
    if not (ties or ks1 - (mu + hsu + km) <= pk[12]):
        return hsu
    hp = _h_probe(u, ur, uc, sr, sc, pd, ps, fr, n_fr, pk, unit, h_diag, diagonal)
    if mu + hp + km >= ks1 or (ties and hp - hsu >= unit):
        return hp
    return hsu


@_jit(inline="always")
def _list_raised(u, raised, braised, state):
    if not braised[u]:
        braised[u] = 1
        raised[state[S_N_RAISED]] = u
        state[S_N_RAISED] += 1


@_jit()
def lower_raised(g, rhs, hk1, hsec, hu, pos, state, raised, braised, w, unit, h_diag,
                 diagonal):
    """Give every listed vertex still queued its plain key for the current start and km,
    and empty the list."""
    start = state[S_START]
    sr = start // w
    sc = start % w
    gr = state[S_GOAL] // w
    gc = state[S_GOAL] % w
    km = state[S_KM]
    for i in range(state[S_N_RAISED]):
        u = raised[i]
        braised[u] = 0
        if pos[u] >= 0:
            _update_vertex(u, u // w, u % w, sr, sc, km, g, rhs, hk1, hsec, hu, pos, state,
                           unit, h_diag, diagonal, gr, gc)
    state[S_N_RAISED] = 0


@_jit()
def probe_rekey(g, rhs, hk1, hsec, hu, pos, state, ks1, ties, pd, ps, fr, n_fr, pk, w, unit,
                h_diag, diagonal, raised, braised):
    """Key every queued vertex with :func:`_probe_h` (the start's k1 is ``ks1``), list
    those whose key rose, then rebuild the heap."""
    km = state[S_KM]
    n = state[S_HEAP]
    start = state[S_START]
    sr = start // w
    sc = start % w
    gr = state[S_GOAL] // w
    gc = state[S_GOAL] % w
    for i in range(n):
        u = hu[i]
        ur = u // w
        uc = u % w
        hs = _h(ur, uc, sr, sc, unit, h_diag, diagonal)
        hsu = _probe_h(u, ur, uc, g[u], rhs[u], hs, km, ks1, ties, sr, sc, pd, ps, fr, n_fr,
                       pk, unit, h_diag, diagonal)
        if hsu != hs:
            _list_raised(u, raised, braised, state)
        hk1[i], hsec[i] = _key(g[u], rhs[u], hsu, km, ur, uc, sr, sc, gr, gc)
    for i in range(n // 2 - 1, -1, -1):
        heap.sift_down(hk1, hsec, hu, pos, i, n)


# ---------------------------------------------------------------- entry points
# The planner's arrays travel in a few blocks and its constants in ``state``: a call from
# Python pays for every argument, which on small maps costs as much as a replan.


@_jit(inline="always")
def _costs(ib):
    if ib.shape[0] > R_ORTH:
        return ib[R_ORTH], ib[R_DIAG]
    return ib[R_G, :0], ib[R_G, :0]


@_jit()
def plan_blocks(ib, bb, phi, pb, fr, state, s):
    """:func:`plan` on the planner's blocks; ``(-1, 0, inf)`` when s is blocked."""
    if not bb[B_FREE, s]:
        return -1, 0, np.inf
    orth, diag = _costs(ib)
    return plan(bb[B_FREE], orth, diag, phi, state[S_UNIT], state[S_UNIT_DIAG],
                state[S_H_DIAG], state[S_ROWS], state[S_COLS], state[S_DIAGONAL] != 0,
                ib[R_G], ib[R_RHS], ib[R_HK1], ib[R_HSEC], ib[R_HU], ib[R_POS], state, s,
                ib[R_PATH:R_ULIST + 1].reshape(-1), ib[R_PD], bb[B_PS], pb[P_TOUCHED],
                pb[P_QD], pb[P_QV], fr, ib[R_RAISED], bb[B_RAISED])


@_jit()
def update_blocks(cells, blocked, phi_new, rad, ib, bb, phi, units_f, phi_max, state):
    """:func:`update` on the planner's blocks."""
    orth, diag = _costs(ib)
    return update(cells, blocked, phi_new, rad, bb[B_FREE], orth, diag, phi, units_f,
                  phi_max, state[S_UNIT], state[S_UNIT_DIAG], state[S_H_DIAG], state[S_ROWS],
                  state[S_COLS], state[S_DIAGONAL] != 0, ib[R_G], ib[R_RHS], ib[R_HK1],
                  ib[R_HSEC], ib[R_HU], ib[R_POS], state, bb[B_MARK], ib[R_ULIST])


@_jit()
def init_blocks(blocked, phi_in, units_f, max_phi, ib, bb, phi, goal):
    """:func:`init` on the planner's blocks, then the goal queued with the key
    (0, overconsistent) of rhs = 0."""
    orth, diag = _costs(ib)
    bad = init(blocked, phi_in, units_f, max_phi, bb[B_FREE], ib[R_G], ib[R_RHS], ib[R_POS],
               phi, orth, diag)
    if bad < 0:
        ib[R_RHS, goal] = 0
        ib[R_HK1, 0] = 0
        ib[R_HSEC, 0] = SEC_OVER
        ib[R_HU, 0] = goal
        ib[R_POS, goal] = 0
    return bad
