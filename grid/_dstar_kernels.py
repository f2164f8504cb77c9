"""Compiled D* Lite kernels behind :mod:`grid.dstar_lite`; the caller validates the arguments.

Vertices are flat indices ``row * W + col``. Costs, g, rhs and keys are int64 in the
planner's cost units (see "Exact keys" in :mod:`grid.dstar_lite`); ``INF`` stands for
infinity and every finite value stays below ``2**61``, so no sum overflows.

The queue is an indexed binary heap in arrays of one entry per vertex: ``hk1``, ``hsec``,
``hu`` hold the entries' first key, second key and vertex, ``pos[u]`` the entry of u (-1 when
u is not queued). Entries are ordered by (k1, sec, u). ``sec`` encodes the second key and
the kind of the vertex: ``m`` for an underconsistent vertex (g < rhs), ``SEC_OVER - m`` for
an overconsistent one, with ``m = min(g, rhs)``; so on equal k1 underconsistent vertices
come first (smaller g first) and overconsistent ones after them, larger g first.

``state`` holds the scalars: see the ``S_*`` indices.
"""

from __future__ import annotations

import numba
import numpy as np

from grid._kernels import DCOL, DROW, SQRT2

INF = np.int64(1 << 62)
SEC_OVER = np.int64(1 << 62)
SEC_MID = np.int64(1 << 61)  # below: underconsistent; above: overconsistent

# state slots
S_HEAP = 0  # entries in the heap
S_KM = 1  # the key modifier
S_START = 2  # the current start
S_LAST = 3  # the start of the previous plan, -1 before the first
S_GOAL = 4
S_KM_LIMIT = 5  # km above this: the queue is re-keyed with km = 0
S_SIZE = 6


@numba.njit(cache=True, inline="always")
def _h(ar, ac, br, bc, unit, h_diag, diagonal):
    dr = abs(ar - br)
    dc = abs(ac - bc)
    if diagonal:
        if dr >= dc:
            return unit * dr + h_diag * dc
        return unit * dc + h_diag * dr
    return unit * (dr + dc)


@numba.njit(cache=True, inline="always")
def _before(k1a, sa, ua, k1b, sb, ub):
    if k1a != k1b:
        return k1a < k1b
    if sa != sb:
        return sa < sb
    return ua < ub


@numba.njit(cache=True)
def _sift_up(i, hk1, hsec, hu, pos):
    k1 = hk1[i]
    s = hsec[i]
    u = hu[i]
    while i > 0:
        up = (i - 1) >> 1
        if not _before(k1, s, u, hk1[up], hsec[up], hu[up]):
            break
        hk1[i] = hk1[up]
        hsec[i] = hsec[up]
        hu[i] = hu[up]
        pos[hu[i]] = i
        i = up
    hk1[i] = k1
    hsec[i] = s
    hu[i] = u
    pos[u] = i


@numba.njit(cache=True)
def _sift_down(i, n, hk1, hsec, hu, pos):
    k1 = hk1[i]
    s = hsec[i]
    u = hu[i]
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        d = c + 1
        if d < n and _before(hk1[d], hsec[d], hu[d], hk1[c], hsec[c], hu[c]):
            c = d
        if not _before(hk1[c], hsec[c], hu[c], k1, s, u):
            break
        hk1[i] = hk1[c]
        hsec[i] = hsec[c]
        hu[i] = hu[c]
        pos[hu[i]] = i
        i = c
    hk1[i] = k1
    hsec[i] = s
    hu[i] = u
    pos[u] = i


@numba.njit(cache=True)
def _remove(u, hk1, hsec, hu, pos, state):
    i = pos[u]
    pos[u] = -1
    n = state[S_HEAP] - 1
    state[S_HEAP] = n
    if i == n:
        return
    hk1[i] = hk1[n]
    hsec[i] = hsec[n]
    hu[i] = hu[n]
    pos[hu[i]] = i
    if i > 0 and _before(hk1[i], hsec[i], hu[i], hk1[(i - 1) >> 1], hsec[(i - 1) >> 1],
                         hu[(i - 1) >> 1]):
        _sift_up(i, hk1, hsec, hu, pos)
    else:
        _sift_down(i, n, hk1, hsec, hu, pos)


@numba.njit(cache=True)
def _pop(hk1, hsec, hu, pos, state):
    """Remove the root. As in :func:`grid._kernels.best_first`, the hole moves down to a leaf
    along the smaller children, then the last entry sifts up from there: it usually belongs
    near the bottom, so this compares less than the textbook sift-down."""
    pos[hu[0]] = -1
    n = state[S_HEAP] - 1
    state[S_HEAP] = n
    if n == 0:
        return
    k1 = hk1[n]
    s = hsec[n]
    u = hu[n]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        d = c + 1
        if d < n:
            kc = hk1[c]
            kd = hk1[d]
            if kd < kc or (kd == kc and (hsec[d] < hsec[c]
                                         or (hsec[d] == hsec[c] and hu[d] < hu[c]))):
                c = d
        hk1[i] = hk1[c]
        hsec[i] = hsec[c]
        hu[i] = hu[c]
        pos[hu[i]] = i
        i = c
    while i > 0:
        up = (i - 1) >> 1
        if not _before(k1, s, u, hk1[up], hsec[up], hu[up]):
            break
        hk1[i] = hk1[up]
        hsec[i] = hsec[up]
        hu[i] = hu[up]
        pos[hu[i]] = i
        i = up
    hk1[i] = k1
    hsec[i] = s
    hu[i] = u
    pos[u] = i


@numba.njit(cache=True, inline="always")
def _set_key(u, k1, sec, hk1, hsec, hu, pos, state):
    """Queue u with key (k1, sec), or move it there if it is queued already."""
    i = pos[u]
    if i < 0:
        i = state[S_HEAP]
        state[S_HEAP] = i + 1
        hk1[i] = k1
        hsec[i] = sec
        hu[i] = u
        pos[u] = i
        _sift_up(i, hk1, hsec, hu, pos)
        return
    if hk1[i] == k1 and hsec[i] == sec:
        return
    up = _before(k1, sec, u, hk1[i], hsec[i], u)
    hk1[i] = k1
    hsec[i] = sec
    if up:
        _sift_up(i, hk1, hsec, hu, pos)
    else:
        _sift_down(i, state[S_HEAP], hk1, hsec, hu, pos)


@numba.njit(cache=True, inline="always")
def _key(gu, ru, hsu, km):
    # (k1, sec) of an inconsistent vertex; hsu = h(start, u).
    if gu < ru:
        return gu + hsu + km, gu
    return ru + hsu + km, SEC_OVER - ru


@numba.njit(cache=True, inline="always")
def _update_vertex(u, ur, uc, sr, sc, km, g, rhs, hk1, hsec, hu, pos, state, unit, h_diag,
                   diagonal):
    # (sr, sc): the start's cell; (ur, uc): u's.
    gu = g[u]
    ru = rhs[u]
    if gu != ru:
        k1, sec = _key(gu, ru, _h(ur, uc, sr, sc, unit, h_diag, diagonal), km)
        _set_key(u, k1, sec, hk1, hsec, hu, pos, state)
    elif pos[u] >= 0:
        _remove(u, hk1, hsec, hu, pos, state)


@numba.njit(cache=True)
def _best_move(u, free, g, orth, diag, unit, unit_diag, h_, w, diagonal):
    """(min over moves out of u of cost + g(target), that target or -1): the first minimum in
    the fixed neighbour order; INF when u is blocked or has no move."""
    best = INF
    best_v = -1
    if not free[u]:
        return best, best_v
    use_phi = orth.shape[0] > 0
    ur = u // w
    uc = u % w
    n_moves = 8 if diagonal else 4
    for m in range(n_moves):
        vr = ur + DROW[m]
        vc = uc + DCOL[m]
        if vr < 0 or vr >= h_ or vc < 0 or vc >= w:
            continue
        v = vr * w + vc
        if not free[v]:
            continue
        if m >= 4:
            if not (free[vr * w + uc] and free[ur * w + vc]):
                continue
            t = (diag[v] if use_phi else unit_diag) + g[v]
        else:
            t = (orth[v] if use_phi else unit) + g[v]
        if t < best:
            best = t
            best_v = v
    return best, best_v


@numba.njit(cache=True)
def rekey(g, rhs, hk1, hsec, hu, pos, state, w, unit, h_diag, diagonal):
    """Recompute every queued key for the current start with km = 0, then rebuild the heap."""
    state[S_KM] = 0
    n = state[S_HEAP]
    start = state[S_START]
    sr = start // w
    sc = start % w
    for i in range(n):
        u = hu[i]
        k1, sec = _key(g[u], rhs[u], _h(u // w, u % w, sr, sc, unit, h_diag, diagonal), 0)
        hk1[i] = k1
        hsec[i] = sec
    for i in range(n // 2 - 1, -1, -1):
        _sift_down(i, n, hk1, hsec, hu, pos)


@numba.njit(cache=True)
def compute(free, orth, diag, unit, unit_diag, h_diag, h_, w, diagonal,
            g, rhs, hk1, hsec, hu, pos, state):
    """ComputeShortestPath: expand until the start's rhs and the path from it are settled.

    It stops when the start is not underconsistent and the top key is not below the
    start's ``(min(g, rhs) + km)``, or equals it on an overconsistent vertex (see "Ties" in
    :mod:`grid.dstar_lite`). Returns the vertices expanded.
    """
    use_phi = orth.shape[0] > 0
    n_moves = 8 if diagonal else 4
    start = state[S_START]
    str_ = start // w
    stc = start % w
    goal = state[S_GOAL]
    km = state[S_KM]
    expanded = 0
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
        n1, nsec = _key(gu, ru, _h(ur, uc, str_, stc, unit, h_diag, diagonal), km)
        if _before(k1, sec, u, n1, nsec, u):
            # An outdated lower bound (the start moved): queue it with its key now.
            hk1[0] = n1
            hsec[0] = nsec
            _sift_down(0, state[S_HEAP], hk1, hsec, hu, pos)
            continue
        _pop(hk1, hsec, hu, pos, state)
        expanded += 1
        if gu > ru:
            # Overconsistent: settle g, then offer the cheaper way to the predecessors.
            g[u] = ru
            if not free[u]:
                continue
            into_orth = (orth[u] if use_phi else unit) + ru
            into_diag = (diag[u] if use_phi else unit_diag) + ru
            for m in range(n_moves):
                sr = ur - DROW[m]
                sc = uc - DCOL[m]
                if sr < 0 or sr >= h_ or sc < 0 or sc >= w:
                    continue
                s = sr * w + sc
                if s == goal or not free[s]:
                    continue
                if m >= 4:
                    if not (free[ur * w + sc] and free[sr * w + uc]):
                        continue
                    t = into_diag
                else:
                    t = into_orth
                if t < rhs[s]:
                    rhs[s] = t
                    _update_vertex(s, sr, sc, str_, stc, km, g, rhs, hk1, hsec, hu, pos, state,
                                   unit, h_diag, diagonal)
        else:
            # Underconsistent: raise g to inf, re-derive rhs of u and of the predecessors
            # whose best move went into u.
            g[u] = INF
            if u != goal:
                rhs[u] = _best_move(u, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)[0]
            _update_vertex(u, ur, uc, str_, stc, km, g, rhs, hk1, hsec, hu, pos, state, unit,
                           h_diag, diagonal)
            if gu >= INF:
                continue
            into_orth = (orth[u] if use_phi else unit) + gu
            into_diag = (diag[u] if use_phi else unit_diag) + gu
            for m in range(n_moves):
                sr = ur - DROW[m]
                sc = uc - DCOL[m]
                if sr < 0 or sr >= h_ or sc < 0 or sc >= w:
                    continue
                s = sr * w + sc
                if s == goal:
                    continue
                # rhs(s) <= the cost through u always; only an equality can change.
                if rhs[s] != (into_diag if m >= 4 else into_orth):
                    continue
                rhs[s] = _best_move(s, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)[0]
                _update_vertex(s, sr, sc, str_, stc, km, g, rhs, hk1, hsec, hu, pos, state,
                               unit, h_diag, diagonal)
    return expanded


@numba.njit(cache=True)
def plan(free, orth, diag, phi, unit, unit_diag, h_diag, h_, w, diagonal,
         g, rhs, hk1, hsec, hu, pos, state, s, path):
    """Move the start to s (km grows), search, and write the path into ``path``.

    Returns ``(expanded, cells, cost)``: ``cells`` is the (k, 2) int64 path of (row, col),
    start first, empty when there is none; ``cost`` is the float sum of its true move costs.
    """
    last = state[S_LAST]
    if last >= 0 and s != last:
        dh = _h(last // w, last % w, s // w, s % w, unit, h_diag, diagonal)
        state[S_START] = s
        if state[S_KM] + dh > state[S_KM_LIMIT]:
            rekey(g, rhs, hk1, hsec, hu, pos, state, w, unit, h_diag, diagonal)
        else:
            state[S_KM] += dh
    state[S_LAST] = s
    state[S_START] = s
    expanded = compute(free, orth, diag, unit, unit_diag, h_diag, h_, w, diagonal,
                       g, rhs, hk1, hsec, hu, pos, state)
    if g[s] >= INF and rhs[s] >= INF:
        return expanded, np.empty((0, 2), dtype=np.int64), np.inf
    use_phi = phi.shape[0] > 0
    goal = state[S_GOAL]
    n = path.shape[0]
    k = 1
    path[0] = s
    cost = 0.0
    while s != goal:
        best, v = _best_move(s, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)
        if v < 0 or best >= INF or k >= n:
            # No move, or a walk longer than the map (a loop): no path.
            return expanded, np.empty((0, 2), dtype=np.int64), np.inf
        length = SQRT2 if (v // w != s // w and v % w != s % w) else 1.0
        cost += length * (1.0 + phi[v]) if use_phi else length
        s = v
        path[k] = s
        k += 1
    cells = np.empty((k, 2), dtype=np.int64)
    for i in range(k):
        cells[i, 0] = path[i] // w
        cells[i, 1] = path[i] % w
    return expanded, cells, cost


@numba.njit(cache=True)
def update(cells, blocked, phi_new, rad, free, orth, diag, phi, units_f, phi_max,
           unit, unit_diag, h_diag, h_, w, diagonal, g, rhs, hk1, hsec, hu, pos, state, mark):
    """Apply map changes at ``cells`` ((k, 2) int64, on the map): their blocked state from
    ``blocked``, and phi from ``phi_new`` within ``rad`` of them (when the planner has phi).

    ``mark`` is a zeroed int8 array of one entry per vertex, left zeroed. Returns 0, or
    ``-(1 + index)`` of the first cell (row * W + col) whose new phi is negative, NaN or
    above ``phi_max``; then nothing is changed.
    """
    use_phi = phi.shape[0] > 0
    k = cells.shape[0]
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
    room = k * 9 + (k * (2 * rad + 1) ** 2 * 9 if use_phi else 0)
    affected = np.empty(min(room, h_ * w), np.int64)
    goal = state[S_GOAL]
    for i in range(k):
        r = cells[i, 0]
        c = cells[i, 1]
        free[r * w + c] = not blocked[r, c]
        for rr in range(max(r - 1, 0), min(r + 2, h_)):
            for cc in range(max(c - 1, 0), min(c + 2, w)):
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
                    phi[v] = p
                    orth[v] = np.int64(np.ceil((1.0 + p) * units_f))
                    diag[v] = np.int64(np.ceil(SQRT2 * (1.0 + p) * units_f))
                    # Edges into v changed: their sources are v's neighbours.
                    for rr in range(max(vr - 1, 0), min(vr + 2, h_)):
                        for cc in range(max(vc - 1, 0), min(vc + 2, w)):
                            s = rr * w + cc
                            if mark[s] == 0:
                                mark[s] = 1
                                affected[n_aff] = s
                                n_aff += 1
    start = state[S_START]
    str_ = start // w
    stc = start % w
    km = state[S_KM]
    for i in range(n_aff):
        u = affected[i]
        mark[u] = 0
        if u != goal:
            rhs[u] = _best_move(u, free, g, orth, diag, unit, unit_diag, h_, w, diagonal)[0]
        _update_vertex(u, u // w, u % w, str_, stc, km, g, rhs, hk1, hsec, hu, pos, state, unit,
                       h_diag, diagonal)
    return 0


@numba.njit(cache=True)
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
