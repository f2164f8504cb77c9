"""The shut-in hazard by one connectivity labelling per cell: the reference for the fast one.

The first implementation of :func:`grid.shut_in.shut_in_probability`, kept as its test oracle:
for each free cell ``s`` the free cells outside its 3 x 3 box are split into 4-connected
components from scratch, and the ring's subsets are enumerated over those components. The
same values (to the last bit: the same ring patterns give the same sums), at O(H W) per cell,
O((H W)^2) for a map.

Examples
--------
>>> import numpy as np
>>> from grid.shut_in import shut_in_probability
>>> b = np.random.default_rng(3).random((9, 9)) < 0.3; b[8, 8] = False
>>> np.array_equal(shut_in_probability_reference(b, (8, 8)), shut_in_probability(b, (8, 8)))
True
"""

from __future__ import annotations

import numba
import numpy as np

from grid.shut_in import _D4C, _D4R, _ORTH_MASK, _RING_DC, _RING_DR, DEFAULT_Q, _check

__all__ = ["shut_in_probability_reference"]


@numba.njit(cache=True)
def _shut_in_kernel(blocked, gr, gc, q, ring_dr, ring_dc, d4r, d4c, orth_mask, out):
    h, w = blocked.shape
    label = np.empty((h, w), dtype=np.int64)
    stack = np.empty(h * w, dtype=np.int64)
    ring_r = np.empty(8, dtype=np.int64)
    ring_c = np.empty(8, dtype=np.int64)
    lab_of_ring = np.empty((8, 4), dtype=np.int64)
    n_lab_ring = np.empty(8, dtype=np.int64)
    via = np.empty(8, dtype=np.int64)
    for r in range(h):
        for c in range(w):
            if blocked[r, c] or (r == gr and c == gc):
                out[r, c] = 0.0
                continue
            # components of the free cells outside the 3 x 3 box of (r, c)
            for i in range(h):
                for j in range(w):
                    label[i, j] = -1
            nlab = 0
            for i in range(h):
                for j in range(w):
                    if blocked[i, j] or label[i, j] >= 0:
                        continue
                    if abs(i - r) <= 1 and abs(j - c) <= 1:
                        continue
                    label[i, j] = nlab
                    top = 0
                    stack[top] = i * w + j
                    top += 1
                    while top > 0:
                        top -= 1
                        v = stack[top]
                        vi = v // w
                        vj = v % w
                        for k in range(4):
                            ni = vi + d4r[k]
                            nj = vj + d4c[k]
                            if ni < 0 or ni >= h or nj < 0 or nj >= w:
                                continue
                            if blocked[ni, nj] or label[ni, nj] >= 0:
                                continue
                            if abs(ni - r) <= 1 and abs(nj - c) <= 1:
                                continue
                            label[ni, nj] = nlab
                            stack[top] = ni * w + nj
                            top += 1
                    nlab += 1
            goal_lab = -1
            if abs(gr - r) > 1 or abs(gc - c) > 1:
                goal_lab = label[gr, gc]
            # the ring: free cells, blockable ones, goal-reaching ones, outside components
            open_mask = 0
            blockable = 0
            goal_ring = 0
            for k in range(8):
                rr = r + ring_dr[k]
                cc = c + ring_dc[k]
                ring_r[k] = rr
                ring_c[k] = cc
                n_lab_ring[k] = 0
                if rr < 0 or rr >= h or cc < 0 or cc >= w or blocked[rr, cc]:
                    continue
                open_mask |= 1 << k
                if rr == gr and cc == gc:
                    goal_ring |= 1 << k
                else:
                    blockable |= 1 << k
                for d in range(4):
                    ni = rr + d4r[d]
                    nj = cc + d4c[d]
                    if ni < 0 or ni >= h or nj < 0 or nj >= w or blocked[ni, nj]:
                        continue
                    if abs(ni - r) <= 1 and abs(nj - c) <= 1:
                        continue
                    lb = label[ni, nj]
                    lab_of_ring[k, n_lab_ring[k]] = lb
                    n_lab_ring[k] += 1
                    if lb == goal_lab:
                        goal_ring |= 1 << k
            # via[k]: ring cells that share an outside component with ring cell k
            for k in range(8):
                m = 0
                for k2 in range(8):
                    shared = False
                    for a in range(n_lab_ring[k]):
                        for b in range(n_lab_ring[k2]):
                            if lab_of_ring[k, a] == lab_of_ring[k2, b]:
                                shared = True
                    if shared:
                        m |= 1 << k2
                via[k] = m
            # enumerate the blocked subsets of the blockable ring cells
            nb = 0
            for k in range(8):
                if (blockable >> k) & 1:
                    nb += 1
            p_cut = 0.0
            sub = blockable
            while True:
                free_now = open_mask & ~sub
                reach = free_now & orth_mask
                while True:
                    nxt = reach | ((((reach << 1) | (reach >> 7)) & 0xFF) & free_now)
                    nxt |= (((reach >> 1) | (reach << 7)) & 0xFF) & free_now
                    for k in range(8):
                        if (reach >> k) & 1:
                            nxt |= via[k] & free_now
                    if nxt == reach:
                        break
                    reach = nxt
                if (reach & goal_ring) == 0:
                    kb = 0
                    for k in range(8):
                        if (sub >> k) & 1:
                            kb += 1
                    p_cut += q ** kb * (1.0 - q) ** (nb - kb)
                if sub == 0:
                    break
                sub = (sub - 1) & blockable
            out[r, c] = min(p_cut, 1.0)



def shut_in_probability_reference(blocked: np.ndarray, goal, q: float = DEFAULT_Q) -> np.ndarray:
    """:func:`grid.shut_in.shut_in_probability` computed cell by cell (O((H W)^2)).

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    goal : (row, col)
        The goal cell, never blocked by an event.
    q : float
        The probability, in [0, 1], that one free ring cell becomes blocked in the step.

    Returns
    -------
    (H, W) float64 array

    Examples
    --------
    >>> import numpy as np
    >>> float(shut_in_probability_reference(np.zeros((5, 5), bool), (4, 4), q=0.5)[0, 0])
    0.25
    """
    if not 0.0 <= q <= 1.0:
        raise ValueError(f"q must be in [0, 1], got {q}")
    blocked, gr, gc = _check(blocked, goal)
    out = np.zeros(blocked.shape, dtype=np.float64)
    if blocked[gr, gc]:
        out[~blocked] = 1.0
        return out
    _shut_in_kernel(blocked, gr, gc, float(q), _RING_DR, _RING_DC, _D4R, _D4C, _ORTH_MASK, out)
    return out
