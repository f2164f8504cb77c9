"""Shut-in hazard: the probability that one step in a cell leaves the agent cut off from the goal.

The agent of the paper's protocol fails when, at a replan, no path from its cell to the goal
is left: persistent dynamic obstacles that appear in the 8-neighbourhood of its cell have
closed every way out. This module measures that hazard for every free cell ``s`` exactly,
for one step of the event process: each free cell of the ring of 8 cells around ``s`` (the
goal excepted) becomes blocked independently with probability ``q``; ``P(s)`` is the
probability that afterwards no 4-connected path of free cells joins ``s`` to the goal.

Computation (the argument is in docs/design.md, "The shut-in hazard in linear time")
    Every edge of the 4-connected grid that touches the 3 x 3 box of ``s`` is one of: ``s``
    to an orthogonal ring cell, a ring cell to the next one around the ring, or a ring cell
    to one of the 12 "outer" cells at distance 2. So ``s`` reaches the goal after a subset of
    the ring is blocked iff a fixpoint over at most 8 ring cells (bit masks) reaches a ring
    cell that is the goal or joins the goal outside the box, given which outer cells are
    joined outside the box. All ``2**n`` subsets of the ``n <= 8`` blockable ring cells are
    enumerated with their probability ``q**k (1 - q)**(n - k)`` (once per ring pattern: the
    values are kept). The outside connectivity comes from structures built in the same
    compiled call, once per map: the 8-connected obstacle components (when no component
    touches the loop of distance-2 cells twice with outer cells on both sides between, every
    outer cell lies in one outside component, and ``P`` is looked up by the ring's number
    in a table built at the first use of ``q``), the boundary walks of the faces of the free
    grid for the other cells (:mod:`grid.face_walks`, traced when first needed; outer cells
    are joined outside the box iff linked by the pieces of walks between visits to the box)
    and the breadth-first distances from the goal (the outer cell nearest the goal lies in
    the goal's component). O(H W) for the map, with
    O(1) work per cell. :func:`update_shut_in_risk` recomputes after a change only the
    cells whose hazard can change, with the goal's distances and the obstacle components
    kept from the last update and repaired locally.
    :func:`grid.shut_in_reference.shut_in_probability_reference`, one labelling per cell
    (O((H W)^2)), is the first implementation, kept as the test oracle: the two agree to the
    last bit.

Risk
    The risk raster used as ``phi`` (a move into ``s`` costs ``1 + risk(s)``) is
    ``scale * -log(1 - P(s))``: the sum of the risks along a path is ``scale`` times minus
    the log of the probability of passing every cell without being shut in (events at
    different steps being independent), so a shortest path under ``1 + risk`` trades one
    step against ``1 / scale`` nats of survival. Cells with no path to the goal at all have
    ``P = 1`` and get the risk of ``p_max``; the goal and blocked cells have risk 0.

Examples
--------
>>> import numpy as np
>>> b = np.zeros((3, 5), bool); b[0, 1:4] = True; b[2, 1:4] = True   # a corridor in row 1
>>> p = shut_in_probability(b, (1, 4), q=0.1)
>>> round(float(p[1, 2]), 6)       # only the next corridor cell (1, 3) can cut (1, 2) off
0.1
>>> round(float(p[1, 0]), 6)       # (1, 0) has the dead ends (0, 0), (2, 0) behind it
0.1
>>> float(p[1, 4])                 # the goal
0.0
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np
from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros

from grid._checks import _cells, _int, _map
from grid.clairvoyant import _goal_distance
from grid.face_walks import EDGE_DC, EDGE_DR, _exits, _trace_walk

__all__ = [
    "DEFAULT_P_MAX",
    "DEFAULT_Q",
    "DEFAULT_SCALE",
    "ShutInRisk",
    "shut_in_probability",
    "shut_in_risk",
    "update_shut_in_risk",
]

#: The blocking probability of each ring cell the model assumes for one step. Larger than
#: the paper's p_dyn = 0.06, because a cell beside a path is exposed over several
#: consecutive steps; chosen on simulated trials (success was flat for q in 0.15..0.3).
DEFAULT_Q = 0.2
#: Risk per nat of survival (a step is worth 1 / scale nats); flat for scale in 30..120.
DEFAULT_SCALE = 40.0
#: The probability at which the risk is capped (cells already cut off from the goal).
DEFAULT_P_MAX = 0.999

# The 8 ring cells in cyclic order; consecutive ones (cyclically) are 4-adjacent, the odd
# positions are the 4-neighbours of the centre.
_RING_DR = np.array([-1, -1, -1, 0, 1, 1, 1, 0], dtype=np.int64)
_RING_DC = np.array([-1, 0, 1, 1, 1, 0, -1, -1], dtype=np.int64)
_ORTH_MASK = 0b10101010
_D4R = np.array([1, 0, -1, 0], dtype=np.int64)
_D4C = np.array([0, 1, 0, -1], dtype=np.int64)


# The 12 cells at Chebyshev distance 2 that are 4-adjacent to a ring cell ("outer cells"):
# outer cell j is the neighbour of ring cell _OUT_RING[j] in direction _OUT_DIR[j]
# (grid.face_walks' directions); the 5 x 5 box's corners touch no ring cell.
_OUT_RING = np.array([k for k in range(8) for d in range(4)
                      if max(abs(_RING_DR[k] + EDGE_DR[d]), abs(_RING_DC[k] + EDGE_DC[d])) == 2],
                     dtype=np.int64)
_OUT_DIR = np.array([d for k in range(8) for d in range(4)
                     if max(abs(_RING_DR[k] + EDGE_DR[d]), abs(_RING_DC[k] + EDGE_DC[d])) == 2],
                    dtype=np.int64)
_POPCOUNT = np.array([bin(m).count("1") for m in range(256)], dtype=np.int64)
# Where the ring-memo key holds via[k] >> k (via is symmetric: its upper triangle, 36 bits,
# above the 24 bits of the free, blockable and goal-reaching masks).
_VIA_SHIFT = 24 + np.array([sum(8 - i for i in range(k)) for k in range(8)], dtype=np.int64)
# The offset of outer cell j from the centre.
_OUT_CELL_DR = _RING_DR[_OUT_RING] + EDGE_DR[_OUT_DIR]
_OUT_CELL_DC = _RING_DC[_OUT_RING] + EDGE_DC[_OUT_DIR]


def _left_square(r0: int, c0: int, d: int) -> int:
    """The 5 x 5 pattern bits of the 2 x 2 block to the left of the edge from the cell at
    offset (r0, c0) in direction d: when all four are free, the edge's face walk is that
    unit square."""
    left = (d + 3) & 3
    cells = [(r0, c0), (r0 + EDGE_DR[d], c0 + EDGE_DC[d])]
    cells += [(rr + EDGE_DR[left], cc + EDGE_DC[left]) for rr, cc in cells]
    assert all(max(abs(rr), abs(cc)) <= 2 for rr, cc in cells)
    return sum(1 << int((rr + 2) * 5 + 2 - cc) for rr, cc in cells)


# The left squares of the edge out of the box into outer cell j, and of the edge back.
_EXIT_SQUARE = np.array([_left_square(_RING_DR[_OUT_RING[j]], _RING_DC[_OUT_RING[j]],
                                      _OUT_DIR[j]) for j in range(12)], dtype=np.int64)
_ENTRY_SQUARE = np.array([_left_square(_OUT_CELL_DR[j], _OUT_CELL_DC[j], (_OUT_DIR[j] + 2) & 3)
                          for j in range(12)], dtype=np.int64)
# _OUT_OF[dr + 2, dc + 2]: the outer cell at offset (dr, dc) from the centre, -1 elsewhere.
_OUT_OF = np.full((5, 5), -1, dtype=np.int64)
for _j in range(12):
    _OUT_OF[_RING_DR[_OUT_RING[_j]] + EDGE_DR[_OUT_DIR[_j]] + 2,
            _RING_DC[_OUT_RING[_j]] + EDGE_DC[_OUT_DIR[_j]] + 2] = _j


def _runs_of(free, seeds):
    """The ring cells of ``free`` in runs (cyclically consecutive cells of ``free``) that
    hold a cell of ``seeds`` (ints, or int arrays elementwise)."""
    reach = free & seeds
    while True:
        nxt = reach | (((reach << 1) | (reach >> 7) | (reach >> 1) | (reach << 7)) & 0xFF & free)
        if np.array_equal(nxt, reach):
            return reach
        reach = nxt


# _RUNS_OF[free << 8 | seeds]: :func:`_runs_of` (64 kB).
_RUNS_OF = _runs_of(np.arange(1 << 16) >> 8, np.arange(1 << 16) & 0xFF).astype(np.uint8)


@numba.njit(cache=True)
def _ring_cut_probability(open_mask, blockable, goal_ring, via, q, orth_mask):
    """P(cut off) of a ring: sum over the blocked subsets of ``blockable`` of their probability
    when the fixpoint from the centre over free ring cells (cyclic neighbours and ``via``,
    the ring cells that share an outside component) meets no cell of ``goal_ring``."""
    nb = _POPCOUNT[blockable]
    weight = np.empty(9)
    for kb in range(nb + 1):
        weight[kb] = q ** kb * (1.0 - q) ** (nb - kb)
    # linked: the free ring cells that share an outside component with another free one,
    # the goal's cells excepted (once one is reached the centre escapes: what it leads to
    # does not matter); via_of[m]: the union of via[k] over k in m, for the subsets m of
    # linked (ascending)
    linked = 0
    for k in range(8):
        if (open_mask >> k) & 1 and via[k] & open_mask & ~(1 << k):
            linked |= 1 << k
    linked &= ~goal_ring
    via_of = np.empty(256, dtype=np.int64)
    via_of[0] = 0
    m = (0 - linked) & linked
    while m:
        low = m & -m
        via_of[m] = via_of[m ^ low] | via[trailing_zeros(low)]
        m = (m - linked) & linked
    p_cut = 0.0
    sub = blockable
    while True:
        free_now = open_mask & ~sub
        # the runs of free ring cells that hold an orthogonal one, then the runs that the
        # outside components of the cells reached so far lead to, a whole run per look-up
        base = free_now << 8
        reach = np.int64(_RUNS_OF[base | (free_now & orth_mask)])
        if (reach & goal_ring) == 0:
            while True:
                add = via_of[reach & linked] & free_now & ~reach
                if add == 0:
                    break
                reach |= _RUNS_OF[base | add]
            if (reach & goal_ring) == 0:
                p_cut += weight[_POPCOUNT[sub]]
        if sub == 0:
            break
        sub = (sub - 1) & blockable
    return min(p_cut, 1.0)


# The 16 cells at Chebyshev distance 2 in cyclic order (consecutive ones are 4-adjacent), and
# the loop slot of each outer cell.
_LOOP_DR = np.array([-2, -2, -2, -2, -2, -1, 0, 1, 2, 2, 2, 2, 2, 1, 0, -1], dtype=np.int64)
_LOOP_DC = np.array([-2, -1, 0, 1, 2, 2, 2, 2, 2, 1, 0, -1, -2, -2, -2, -2], dtype=np.int64)
_OUT_SLOT = np.array([[s for s in range(16) if _LOOP_DR[s] == _RING_DR[_OUT_RING[j]] + EDGE_DR[_OUT_DIR[j]]
                       and _LOOP_DC[s] == _RING_DC[_OUT_RING[j]] + EDGE_DC[_OUT_DIR[j]]][0]
                      for j in range(12)], dtype=np.int64)
# The tables the kernel reads, in one tuple.
# The bit of the cell at offset (dr, dc) in a 5 x 5 pattern: (dr + 2) * 5 + 2 - dc.
_RING_BIT = (_RING_DR + 2) * 5 + 2 - _RING_DC
_LOOP_BIT = (_LOOP_DR + 2) * 5 + 2 - _LOOP_DC
_TABLES = (_RING_DR, _RING_DC, _OUT_RING, _OUT_DIR, _OUT_OF, _OUT_SLOT, _LOOP_DR, _LOOP_DC,
           EDGE_DR, EDGE_DC, _RING_BIT, _LOOP_BIT)


def _row_table(cells) -> np.ndarray:
    """``table[i, row]``: the OR of ``bit`` over the ``(dr, dc, bit)`` of ``cells`` with
    ``dr = i - 2`` whose cell is free in ``row``, the 5 free bits of row ``i`` of a 5 x 5
    pattern (bit ``2 - dc``)."""
    table = np.zeros((5, 32), dtype=np.int64)
    for dr, dc, bit in cells:
        for row in range(32):
            if (row >> (2 - dc)) & 1:
                table[dr + 2, row] |= bit
    return table


# Per row of a 5 x 5 pattern: its free ring cells (bit k), the ring cells it gives a free
# outer cell (bit k), its free loop cells (bit t).
_ROW_RING = _row_table([(_RING_DR[k], _RING_DC[k], 1 << k) for k in range(8)])
_ROW_OUTER = _row_table([(_RING_DR[_OUT_RING[j]] + EDGE_DR[_OUT_DIR[j]],
                          _RING_DC[_OUT_RING[j]] + EDGE_DC[_OUT_DIR[j]], 1 << _OUT_RING[j])
                         for j in range(12)])
_ROW_LOOP = _row_table([(_LOOP_DR[t], _LOOP_DC[t], 1 << t) for t in range(16)])
# _TRIT[m]: sum of 3**k over the bits k of m. A ring with the free cells ``open`` of which
# ``joined`` (a subset) have a free outer cell is numbered _TRIT[open] + _TRIT[joined], below
# 3**8 (one ternary digit per ring cell: blocked, free, free and joined to the outside).
# Per row of a 5 x 5 pattern, its free outer cells (bit j); _OUTER_BY[open]: the outer cells
# of the free ring cells ``open`` (bit j); _RING_AT[dr + 1, dc + 1]: the bit of ring cell
# (dr, dc) (0 at the centre).
_ROW_OUTER_J = _row_table([(_RING_DR[_OUT_RING[j]] + EDGE_DR[_OUT_DIR[j]],
                            _RING_DC[_OUT_RING[j]] + EDGE_DC[_OUT_DIR[j]], 1 << j)
                           for j in range(12)])
_OUTER_BY = np.array([sum(1 << j for j in range(12) if (m >> _OUT_RING[j]) & 1)
                      for m in range(256)], dtype=np.int64)
_RING_AT = np.zeros((3, 3), dtype=np.int64)
_RING_AT[_RING_DR + 1, _RING_DC + 1] = 1 << np.arange(8)
# _HELD_BY[open]: the loop slots of the outer cells of the free ring cells ``open``.
_HELD_BY = np.array([sum({1 << int(_OUT_SLOT[j]) for j in range(12) if (m >> _OUT_RING[j]) & 1})
                     for m in range(256)], dtype=np.int64)
_TRIT = np.array([sum(3 ** k for k in range(8) if (m >> k) & 1) for m in range(256)],
                 dtype=np.int64)
_RINGS = 3 ** 8


# _ALONG_RING[free]: the ring cells of ``free`` joined to the centre along the ring (the
# runs of free cells that hold an orthogonal one).
_ALONG_RING = _runs_of(np.arange(256), np.arange(256) & _ORTH_MASK)


@numba.njit(cache=True)
def _subset_weights(q):
    """``weight[nb, kb]``: the probability that a given kb of nb free ring cells are blocked
    and the others not, q^kb (1 - q)^(nb - kb)."""
    weight = np.empty((9, 9))
    for nb in range(9):
        for kb in range(nb + 1):
            weight[nb, kb] = q ** kb * (1.0 - q) ** (nb - kb)
    return weight


@numba.njit(cache=True)
def _one_component_rings(q, rings):
    """Fill ``rings`` with P of every ring whose outer cells lie in one outside component and
    whose goal is outside the box, at ``rings[_TRIT[open] + _TRIT[joined] + reaches * 3**8]``
    (``open``: the free ring cells; ``joined``: those with a free outer cell; ``reaches``:
    whether that component holds the goal). The centre then escapes iff a run of free ring
    cells with an orthogonal cell holds a joined cell (or none, when it does not reach): the
    same cut subsets as :func:`_ring_cut_probability` finds, summed in the same order with
    the same weights, so the same values to the bit. 5**8 subsets in all."""
    weight = _subset_weights(q)
    for open_mask in range(256):
        nb = _POPCOUNT[open_mask]
        p_all = 0.0  # nothing joined to the goal: every subset cuts the centre off
        sub = open_mask
        while True:
            p_all += weight[nb, _POPCOUNT[sub]]
            if sub == 0:
                break
            sub = (sub - 1) & open_mask
        joined = open_mask
        while True:
            i = _TRIT[open_mask] + _TRIT[joined]
            rings[i] = min(p_all, 1.0)
            p = 0.0
            sub = open_mask
            while True:
                if _ALONG_RING[open_mask & ~sub] & joined == 0:
                    p += weight[nb, _POPCOUNT[sub]]
                if sub == 0:
                    break
                sub = (sub - 1) & open_mask
            rings[_RINGS + i] = min(p, 1.0)
            if joined == 0:
                break
            joined = (joined - 1) & open_mask


# A ring (goal outside the box) with the free cells ``open``, of which ``goal_ring`` share an
# outside component with the goal and ``linked`` share one other component, is numbered
# _LINK_WEIGHT[open] + _LINK_WEIGHT[goal_ring] + 2 * _LINK_WEIGHT[linked], below
# 4**4 * 5**4: one digit per ring cell (blocked, free, free in the goal's component, free in
# the other one, free in both: a corner cell, with two outer cells), in base 4 at the
# orthogonal cells and base 5 at the corners.
_LINK_RADIX = np.array([5 if k % 2 == 0 else 4 for k in range(8)], dtype=np.int64)
_LINK_PLACE = np.array([int(np.prod(_LINK_RADIX[:k])) for k in range(8)], dtype=np.int64)
_LINK_WEIGHT = np.array([sum(int(_LINK_PLACE[k]) for k in range(8) if (m >> k) & 1)
                         for m in range(256)], dtype=np.int64)
_LINKED_RINGS = int(np.prod(_LINK_RADIX))


@numba.njit(cache=True)
def _one_linked_rings(q, rings):
    """Fill ``rings`` with P of every ring whose goal is outside the box and whose free ring
    cells outside the goal's component share one other outside component (those with one
    free ring cell each aside), at ``rings[_LINK_WEIGHT[open] + _LINK_WEIGHT[goal_ring] +
    2 * _LINK_WEIGHT[linked]]`` (:data:`_LINK_WEIGHT`; ``linked``: that component's ring
    cells, which meet ``goal_ring`` only at corners). The centre escapes iff the runs of
    free ring cells with an orthogonal one, and when they hold a cell of ``linked`` outside
    ``goal_ring`` the runs of its free cells too, hold a cell of ``goal_ring``: the cut
    subsets that :func:`_ring_cut_probability` finds, summed in the same order with the same
    weights, so the same values to the bit. 7**4 * 9**4 subsets in all."""
    weight = _subset_weights(q)
    for open_mask in range(256):
        nb = _POPCOUNT[open_mask]
        goal_ring = open_mask
        while True:
            rest = open_mask & ~(goal_ring & _ORTH_MASK)
            linked = rest
            while True:
                seeds = linked & ~goal_ring
                p = 0.0
                sub = open_mask
                while True:
                    free_now = open_mask & ~sub
                    reach = _ALONG_RING[free_now]
                    if reach & goal_ring == 0 and reach & seeds:
                        reach |= _RUNS_OF[(free_now << 8) | (linked & free_now)]
                    if reach & goal_ring == 0:
                        p += weight[nb, _POPCOUNT[sub]]
                    if sub == 0:
                        break
                    sub = (sub - 1) & open_mask
                i = _LINK_WEIGHT[open_mask] + _LINK_WEIGHT[goal_ring] + 2 * _LINK_WEIGHT[linked]
                rings[i] = min(p, 1.0)
                if linked == 0:
                    break
                linked = (linked - 1) & rest
            if goal_ring == 0:
                break
            goal_ring = (goal_ring - 1) & open_mask


@numba.njit(cache=True, inline="always")
def _find(parent, j):
    while parent[j] != j:
        parent[j] = parent[parent[j]]
        j = parent[j]
    return j


@numba.njit(cache=True, inline="always")
def _union(parent, a, b):
    a = _find(parent, a)
    b = _find(parent, b)
    if a != b:
        parent[a] = b


@numba.njit(cache=True, inline="always")
def _free(blocked, r, c):
    h, w = blocked.shape
    return 0 <= r < h and 0 <= c < w and not blocked[r, c]


@numba.njit(cache=True, inline="always")
def _memo_slot(keys, key):
    """The slot of ``key`` (>= 0) in the open-addressing table ``keys`` (column 0), or of
    the empty slot where it would go."""
    mask = keys.shape[0] - 1
    x = key * -7046029254386353131  # a 64-bit mix (splitmix64's constants)
    x ^= x >> 31
    x *= -4658895280553007687
    x ^= x >> 29
    i = x & mask
    while keys[i, 0] >= 0 and keys[i, 0] != key:
        i = (i + 1) & mask
    return i


@numba.njit(cache=True)
def _trace(exits, w, e, walk, pos, length, n_walks):
    """Trace the face walk of directed edge ``e``, not yet traced (:mod:`grid.face_walks`):
    each walk is traced the first time one of its edges is asked for (O(H W) in all)."""
    f = n_walks[0]
    n_walks[0] += 1
    length[f] = _trace_walk(exits, w, e, f, walk, pos)
    return f


@numba.njit(cache=True, inline="always")
def _cell_probability(blocked, r, c, pat, gr, gc, q, walk, pos, length, n_walks, exits, depth,
                      keys, values, count, tables, orth_mask, present, ent_walk, ent_pos, parent,
                      root, comp_ring, via, one_known, rings, ring_of):
    """P(r, c) from its 5 x 5 pattern ``pat``, the face walks (outside connectivity, traced
    when first needed) and the goal's BFS depths; and whether its outer cells lie in one
    outside component. ``one_known``: they are known to (the walks are not consulted).
    ``rings``, ``ring_of``: the one-component rings (:func:`_one_component_rings`), which
    also answer the rings whose components other than the goal's hold one free ring cell
    each, and the one-linked rings (:func:`_one_linked_rings`)."""
    (ring_dr, ring_dc, out_ring, out_dir, out_of, out_slot, loop_dr, loop_dc, edge_dr, edge_dc,
     ring_bit, loop_bit) = tables
    w = blocked.shape[1]
    row0 = pat & 31
    row1 = (pat >> 5) & 31
    row2 = (pat >> 10) & 31
    row3 = (pat >> 15) & 31
    row4 = (pat >> 20) & 31
    open_mask = _ROW_RING[1, row1] | _ROW_RING[2, row2] | _ROW_RING[3, row3]
    free_loop = (_ROW_LOOP[0, row0] | _ROW_LOOP[1, row1] | _ROW_LOOP[2, row2]
                 | _ROW_LOOP[3, row3] | _ROW_LOOP[4, row4])
    goal_in_box = abs(gr - r) <= 1 and abs(gc - c) <= 1
    goal_ring = _RING_AT[gr - r + 1, gc - c + 1] & open_mask if goal_in_box else 0
    blockable = open_mask & ~goal_ring
    # The outer cells joined to D (the free cells of the box) by an edge, and the outside
    # connectivity among them: first along the loop of cells at distance 2 (each run of
    # free loop cells one set, its first cell the root) ...
    # (the slots of the present outer cells and their runs' first slots are set: no other
    # slot is read)
    blocked_loop = ~free_loop & 0xFFFF
    top = 63 - leading_zeros(blocked_loop) if blocked_loop else 0  # the last blocked slot
    m = 0
    one_class = True
    held = _OUTER_BY[open_mask] & (_ROW_OUTER_J[0, row0] | _ROW_OUTER_J[1, row1]
                                   | _ROW_OUTER_J[2, row2] | _ROW_OUTER_J[3, row3]
                                   | _ROW_OUTER_J[4, row4])
    while held:
        j = trailing_zeros(held)
        held &= held - 1
        present[m] = j
        t = out_slot[j]
        if blocked_loop == 0 or one_known:
            first = 0
        else:  # the slot after the last blocked slot before t (cyclically)
            below = blocked_loop & ((1 << t) - 1)
            first = (64 - leading_zeros(below) if below else top + 1) & 15
        parent[t] = first
        parent[first] = first
        if first != parent[out_slot[present[0]]]:
            one_class = False
        m += 1
    goal_slot = -1
    if not one_class:
        # ... then along the face walks: a walk that leaves D to outer cell j next enters D
        # from some outer cell i, and j and i are joined outside D. These links generate the
        # components of the outside (the argument is in docs/design.md).
        # A walk that is a unit square (the 2 x 2 block to the left of its edge free, seen in
        # the pattern) only joins cells adjacent on the loop: its edges are skipped.
        v = r * w + c
        for t in range(m):
            j = present[t]
            if pat & _ENTRY_SQUARE[j] == _ENTRY_SQUARE[j]:
                ent_walk[t] = -1
                continue
            e_in = (v + _OUT_CELL_DR[j] * w + _OUT_CELL_DC[j]) * 4 + ((out_dir[j] + 2) & 3)
            f = walk[e_in]
            if f < 0:
                f = _trace(exits, w, e_in, walk, pos, length, n_walks)
            ent_walk[t] = f
            ent_pos[t] = pos[e_in]
        for t in range(m):
            j = present[t]
            if pat & _EXIT_SQUARE[j] == _EXIT_SQUARE[j]:
                continue
            k = out_ring[j]
            e_out = (v + ring_dr[k] * w + ring_dc[k]) * 4 + out_dir[j]
            f = walk[e_out]
            if f < 0:
                f = _trace(exits, w, e_out, walk, pos, length, n_walks)
            n_f = length[f]
            if n_f == 4:
                continue  # a unit square: it joins cells adjacent on the loop, joined already
            p0 = pos[e_out]
            best = -1
            best_d = n_f
            for i in range(m):
                if ent_walk[i] == f:
                    dd = ent_pos[i] - p0
                    if dd < 0:
                        dd += n_f
                    if dd < best_d:
                        best_d = dd
                        best = i
            if best >= 0:
                _union(parent, out_slot[j], out_slot[present[best]])
        # the goal's component: the one of the outer cell nearest the goal (its shortest
        # path to the goal cannot pass D: it would leave D through an outer cell nearer still)
        if not goal_in_box:
            best_depth = -1
            for t in range(m):
                j = present[t]
                dj = depth[r + _OUT_CELL_DR[j], c + _OUT_CELL_DC[j]]
                if dj >= 0 and (best_depth < 0 or dj < best_depth):
                    best_depth = dj
                    goal_slot = out_slot[j]
    elif not goal_in_box and m > 0:
        # one component: it holds the goal iff D is connected to the goal at all
        j = present[0]
        k = out_ring[j]
        d = out_dir[j]
        if depth[r + ring_dr[k] + edge_dr[d], c + ring_dc[k] + edge_dc[d]] >= 0:
            goal_slot = out_slot[j]
    goal_root = _find(parent, goal_slot) if goal_slot >= 0 else -1
    # via[k]: the ring cells that share an outside component with ring cell k
    one_class = True
    for t in range(m):
        root[t] = _find(parent, out_slot[present[t]])
        comp_ring[root[t]] = 0
        one_class = one_class and root[t] == root[0]
    for t in range(m):
        j = present[t]
        comp_ring[root[t]] |= 1 << out_ring[j]
        if root[t] == goal_root:
            goal_ring |= 1 << out_ring[j]
    for k in range(8):
        via[k] = 0
    for t in range(m):
        via[out_ring[present[t]]] |= comp_ring[root[t]]
    if not goal_in_box:
        # no free ring cell outside the goal's component shares a component with another:
        # the centre escapes iff a run of free ring cells with an orthogonal one holds a
        # cell of the goal's component, as with one component whose joined cells are those
        # (the same cut subsets summed in the same order: the same value to the bit)
        linked = False
        for k in range(8):
            if (blockable >> k) & 1 and not (goal_ring >> k) & 1 and via[k] & ~(1 << k):
                linked = True
        if not linked:
            return rings[ring_of[_TRIT[open_mask] + _TRIT[goal_ring] + _RINGS]], one_class
        # one other component links free ring cells outside the goal's (the others hold
        # one each): _one_linked_rings has P (the same value to the bit)
        comp = 0
        one_linked = True
        for k in range(8):
            if (blockable >> k) & 1 and not (goal_ring >> k) & 1 and via[k] & ~(1 << k):
                if comp == 0:
                    comp = via[k]
                elif via[k] != comp:
                    one_linked = False
        if one_linked:
            i = (2 * _RINGS + _LINK_WEIGHT[open_mask] + _LINK_WEIGHT[goal_ring]
                 + 2 * _LINK_WEIGHT[comp])
            return rings[ring_of[i]], one_class
    # the key: the three masks, then via as the upper triangle of a symmetric relation
    key = open_mask | (blockable << 8) | (goal_ring << 16)
    for k in range(8):
        key |= (via[k] >> k) << _VIA_SHIFT[k]
    i = _memo_slot(keys, key)
    if keys[i, 0] >= 0:
        return values[i, 1], one_class
    p = _ring_cut_probability(open_mask, blockable, goal_ring, via, q, orth_mask)
    if 4 * count[0] < 3 * keys.shape[0]:
        keys[i, 0] = key
        values[i, 1] = p
        count[0] += 1
    return p, one_class


@numba.njit(cache=True)
def _obstacle_labels(blocked):
    """The 8-connected components of the blocked cells, the outside of the map one obstacle,
    as a union-find forest: ``label[(r + 2) * (W + 4) + c + 2]`` on a grid padded by two
    cells leads (:func:`_find`) to the component's root (the padding is the outside, root
    0), -1 on free cells. One union-find pass; the forest is left as it is (the readers
    find the roots, compressing paths on the way)."""
    h, w = blocked.shape
    w4 = w + 4
    label = np.zeros((h + 4) * w4, dtype=np.int64)
    for r in range(h):
        base = (r + 2) * w4 + 2
        for c in range(w):
            v = base + c
            if not blocked[r, c]:
                label[v] = -1
                continue
            label[v] = 0 if (r == 0 or c == 0 or r == h - 1 or c == w - 1) else v
            # the neighbours already seen: west, north-west, north, north-east
            if label[v - 1] >= 0:
                _join(label, v, v - 1)
            if label[v - w4 - 1] >= 0:
                _join(label, v, v - w4 - 1)
            if label[v - w4] >= 0:
                _join(label, v, v - w4)
            if label[v - w4 + 1] >= 0:
                _join(label, v, v - w4 + 1)
    return label


@numba.njit(cache=True, inline="always")
def _join(label, a, b):
    """Union of the sets of ``a`` and ``b``; the smaller root stays (the outside keeps 0)."""
    a = _find(label, a)
    b = _find(label, b)
    if a < b:
        label[b] = a
    elif b < a:
        label[a] = b


@numba.njit(cache=True, inline="always")
def _one_outside(label, v, loop_off, loop, held, runs):
    """Whether the obstacle components show that the outer cells with an edge to the box of
    centre ``v`` (of the padded grid; ``held``: their loop slots) lie in one outside
    component (False: not known). ``loop``: bit t set where loop cell t is blocked;
    ``label``: a union-find forest of the 8-connected obstacle components
    (:func:`_obstacle_labels`, joined further by :func:`_block`). Two outer cells lie in
    different components only if a closed curve of obstacles and the box separates them; it
    meets the loop in runs of blocked cells of one component, and the two cells lie on
    different arcs of the loop between two of those runs (docs/design.md). So True when no
    two runs with one label have held cells on both of their arcs: in particular when there
    is at most one run, or the runs carry distinct labels, or the held cells lie in one gap
    between runs."""
    if held & (held - 1) == 0:
        return True
    starts = loop & ~((loop << 1) | (loop >> 15)) & 0xFFFF  # a run begins at bit t
    if starts & (starts - 1) == 0:
        return True  # the free loop cells form one arc
    # gap i: the slots from the start of run i to the start of run i + 1 (cyclically)
    first = trailing_zeros(starts)
    n = 0
    gaps = 0
    s = starts
    while s:
        t = trailing_zeros(s)
        lab = label[v + loop_off[t]]
        if label[lab] != lab:  # (often a root already)
            lab = _find(label, v + loop_off[t])
        runs[n] = lab
        s &= s - 1
        end = trailing_zeros(s) if s else 16
        if held & ((1 << end) - (1 << t)):
            gaps |= 1 << n
        n += 1
    if held & ((1 << first) - 1):
        gaps |= 1 << (n - 1)
    if gaps & (gaps - 1) == 0:
        return True
    for i in range(n):
        for j in range(i + 1, n):
            if runs[i] == runs[j]:
                inside = (1 << j) - (1 << i)  # gaps i .. j - 1: one arc between runs i, j
                if gaps & inside and gaps & ~inside:
                    return False
    return True


@numba.njit(cache=True, inline="always")
def _pattern(blocked, r, c):
    """The free cells of the 5 x 5 box around (r, c): bit (dr + 2) * 5 + 2 - dc."""
    key = 0
    for dr in range(-2, 3):
        for dc in range(-2, 3):
            if _free(blocked, r + dr, c + dc):
                key |= 1 << ((dr + 2) * 5 + 2 - dc)
    return key


@numba.njit(cache=True)
def _field_kernel(blocked, gr, gc, q, keys, values, count, rings, ring_of, cells, out, depth,
                  label):
    """P of the cells ``cells`` (flat indices, or every cell when ``cells`` is empty), given
    the goal's BFS depths and the obstacle components ``label``; the face walks are built
    (where needed) in the same call.

    Where the outer cells of a box lie in one outside component and the goal is outside the
    box, P depends only on the free ring cells, those of them with a free outer cell and
    whether the cell reaches the goal: it is ``rings[ring_of[i]]`` for that ring's number i
    (:func:`_one_component_rings`). They do when the obstacle components show it
    (:func:`_one_outside`); the other cells consult the face walks."""
    h, w = blocked.shape
    tables = _TABLES  # compile-time constants: nothing to unbox per call
    orth_mask = _ORTH_MASK
    present = np.empty(12, dtype=np.int64)
    ent_walk = np.empty(12, dtype=np.int64)
    ent_pos = np.empty(12, dtype=np.int64)
    root = np.empty(12, dtype=np.int64)
    parent = np.empty(16, dtype=np.int64)
    comp_ring = np.empty(16, dtype=np.int64)
    via = np.empty(8, dtype=np.int64)
    seen = np.empty(8, dtype=np.int64)
    loop_dr = tables[6]
    loop_dc = tables[7]
    loop_off = np.empty(16, dtype=np.int64)
    for t in range(16):
        loop_off[t] = loop_dr[t] * (w + 4) + loop_dc[t]
    walk = np.empty(0, dtype=np.int64)  # the face walks, allocated when first consulted
    pos = walk
    length = walk
    exits = walk
    n_walks = np.zeros(1, dtype=np.int64)
    # window[r + 2, c]: the free cells of columns c - 2 .. c + 2 of row r, 5 bits
    listed = cells.shape[0] > 0
    window = np.zeros((h + 4, w) if not listed else (0, 0), dtype=np.int64)
    for r in range(h if not listed else 0):
        bits = 0
        for c in range(w + 2):
            bits = (bits << 1) & 31
            if c < w and not blocked[r, c]:
                bits |= 1
            if c >= 2:
                window[r + 2, c - 2] = bits
    n = cells.shape[0] if cells.shape[0] > 0 else h * w
    for t in range(n):
        v = cells[t] if cells.shape[0] > 0 else t
        r = v // w
        c = v % w
        if blocked[r, c] or (r == gr and c == gc):
            out[r, c] = 0.0
            continue
        if listed:
            key = _pattern(blocked, r, c)
        else:
            key = (window[r, c] | (window[r + 1, c] << 5) | (window[r + 2, c] << 10)
                   | (window[r + 3, c] << 15) | (window[r + 4, c] << 20))
        row0 = key & 31
        row1 = (key >> 5) & 31
        row2 = (key >> 10) & 31
        row3 = (key >> 15) & 31
        row4 = key >> 20
        free_loop = (_ROW_LOOP[0, row0] | _ROW_LOOP[1, row1] | _ROW_LOOP[2, row2]
                     | _ROW_LOOP[3, row3] | _ROW_LOOP[4, row4])
        open_mask = _ROW_RING[1, row1] | _ROW_RING[2, row2] | _ROW_RING[3, row3]
        one = _one_outside(label, (r + 2) * (w + 4) + c + 2, loop_off, ~free_loop & 0xFFFF,
                           free_loop & _HELD_BY[open_mask], seen)
        if one and (abs(gr - r) > 1 or abs(gc - c) > 1):
            # one outside component, the goal outside the box: P is a function of the free
            # ring cells, those with a free outer cell and whether the cell reaches the goal
            joined = open_mask & (_ROW_OUTER[0, row0] | _ROW_OUTER[1, row1]
                                  | _ROW_OUTER[2, row2] | _ROW_OUTER[3, row3]
                                  | _ROW_OUTER[4, row4])
            reaches = depth[r, c] >= 0
            i = _TRIT[open_mask] + _TRIT[joined] + (_RINGS if reaches else 0)
            out[r, c] = rings[ring_of[i]]
            continue
        if not one and walk.shape[0] == 0:
            walk = np.full(4 * h * w, -1, dtype=np.int64)
            pos = np.empty(4 * h * w, dtype=np.int64)
            length = np.empty(4 * h * w, dtype=np.int64)
            exits = _exits(blocked)
        p, _ = _cell_probability(blocked, r, c, key, gr, gc, q, walk, pos, length, n_walks,
                                 exits, depth, keys, values, count, tables, orth_mask, present,
                                 ent_walk, ent_pos, parent, root, comp_ring, via, one,
                                 rings, ring_of)
        out[r, c] = p


@numba.njit(cache=True)
def _joined_around(blocked, r, c):
    """Whether the free 4-neighbours of (r, c) all lie in one run of free cells around its
    ring, so that blocking (r, c) cuts no other cell off."""
    h, w = blocked.shape
    start = -1
    for k in range(8):
        rr = r + _RING_DR[k]
        cc = c + _RING_DC[k]
        if not (0 <= rr < h and 0 <= cc < w) or blocked[rr, cc]:
            start = k
    if start < 0:
        return True  # the whole ring is free
    runs = 0
    has_orth = False
    for t in range(1, 9):
        k = (start + t) % 8
        rr = r + _RING_DR[k]
        cc = c + _RING_DC[k]
        if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc]:
            has_orth = has_orth or (k & 1) == 1
        else:
            if has_orth:
                runs += 1
            has_orth = False
    return runs <= 1


@numba.njit(cache=True, inline="always")
def _put(mark, marked, n, r, c):
    """Mark (r, c) in ``mark`` and, if new, list it in ``marked``; the new count."""
    if not mark[r, c]:
        mark[r, c] = True
        marked[n] = r * mark.shape[1] + c
        n += 1
    return n


@numba.njit(cache=True, inline="always")
def _next_in_band(h, w, r, c, width):
    """The column after ``c`` in row ``r`` of the band of cells less than ``width`` cells
    from the map's edge (``w`` after the last)."""
    if r < width or r >= h - width or c >= w - width:
        return c + 1
    if c < width - 1:
        return c + 1
    return max(w - width, c + 1)


@numba.njit(cache=True)
def _affected_cells(blocked, rc, gr, gc, mark, depth, marked):
    """Mark every cell whose P can differ between two maps that differ at most at ``rc``:
    the cells within Chebyshev distance 2 of a cell of ``rc``; the cells whose loop of
    distance-2 cells meets, in two different runs of blocked cells, the 8-connected obstacle
    components (of the map with every cell of ``rc`` blocked, the outside of the map counted
    as one obstacle) that hold a cell of ``rc``; and the cells that reach the goal with every
    cell of ``rc`` free but not with every one blocked (found by a flood from the goal's
    component, with every one blocked, through the cells of ``rc``). ``depth``: the goal's
    BFS on ``blocked``. The marked cells are also listed (flat indices) in ``marked``, in
    no particular order; returns their number. The work is proportional to the components
    and cells visited (and the map's border band when a component touches the border)."""
    h, w = blocked.shape
    with_all = blocked.copy()
    all_blocked = True
    for k in range(rc.shape[0]):
        all_blocked = all_blocked and blocked[rc[k, 0], rc[k, 1]]
        with_all[rc[k, 0], rc[k, 1]] = True
    # the obstacle components of the changed cells, by 8-connected flood fill (``comp``
    # lists the cells seen)
    seen = np.zeros((h, w), dtype=np.bool_)
    stack = np.empty(h * w, dtype=np.int64)
    comp = np.empty(2 * h * w, dtype=np.int64)  # the components, then the band
    n_comp = 0
    top = 0
    for k in range(rc.shape[0]):
        if not seen[rc[k, 0], rc[k, 1]]:
            seen[rc[k, 0], rc[k, 1]] = True
            stack[top] = rc[k, 0] * w + rc[k, 1]
            top += 1
    frame = False
    while top > 0:
        top -= 1
        v = stack[top]
        comp[n_comp] = v
        n_comp += 1
        r = v // w
        c = v % w
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr = r + dr
                cc = c + dc
                if rr < 0 or rr >= h or cc < 0 or cc >= w:
                    if not frame:  # the outside: every obstacle on the border joins
                        frame = True
                        for i in range(h):
                            j = 0
                            while j < w:
                                if with_all[i, j] and not seen[i, j]:
                                    seen[i, j] = True
                                    stack[top] = i * w + j
                                    top += 1
                                j = _next_in_band(h, w, i, j, 1)
                    continue
                if with_all[rr, cc] and not seen[rr, cc]:
                    seen[rr, cc] = True
                    stack[top] = rr * w + cc
                    top += 1
    # the cells within distance 2 of a changed cell (their 5 x 5 pattern changes), and those
    # farther whose loop meets those components in two runs of blocked cells: only an
    # obstacle curve through two such runs and a changed cell can join or split outer cells
    n = 0
    for k in range(rc.shape[0]):
        for rr in range(max(rc[k, 0] - 2, 0), min(rc[k, 0] + 3, h)):
            for cc in range(max(rc[k, 1] - 2, 0), min(rc[k, 1] + 3, w)):
                n = _put(mark, marked, n, rr, cc)
    # the candidates: within distance 2 of a component cell (or of the outside)
    close = np.zeros((h, w), dtype=np.bool_)
    cand = stack  # (the flood is done: its stack holds the candidates now)
    n_cand = 0
    if frame:  # the band of cells within distance 1 of the outside, after the component
        for r0 in range(h):
            c0 = 0
            while c0 < w:
                comp[n_comp] = r0 * w + c0
                n_comp += 1
                c0 = _next_in_band(h, w, r0, c0, 2)
    for i in range(n_comp):
        r0 = comp[i] // w
        c0 = comp[i] % w
        for rr in range(max(r0 - 2, 0), min(r0 + 3, h)):
            for cc in range(max(c0 - 2, 0), min(c0 + 3, w)):
                if not close[rr, cc]:
                    close[rr, cc] = True
                    cand[n_cand] = rr * w + cc
                    n_cand += 1
    for i in range(n_cand):
        r = cand[i] // w
        c = cand[i] % w
        if not mark[r, c] and not with_all[r, c]:
            loop = 0
            held = 0
            for t in range(16):
                rr = r + _LOOP_DR[t]
                cc = c + _LOOP_DC[t]
                if not (0 <= rr < h and 0 <= cc < w):
                    loop |= 1 << t
                    if frame:
                        held |= 1 << t
                elif with_all[rr, cc]:
                    loop |= 1 << t
                    if seen[rr, cc]:
                        held |= 1 << t
            starts = loop & ~((loop << 1) | (loop >> 15)) & held
            if starts & (starts - 1):
                n = _put(mark, marked, n, r, c)
    # the cells whose connection to the goal can change: none but the changed cells when
    # each changed cell, far from the others, joins its free 4-neighbours around itself
    local = True
    for k in range(rc.shape[0]):
        for k2 in range(k):
            if abs(rc[k, 0] - rc[k2, 0]) <= 1 and abs(rc[k, 1] - rc[k2, 1]) <= 1:
                local = False
        if local and not _joined_around(with_all, rc[k, 0], rc[k, 1]):
            local = False
    if local:
        return n
    # those cells: the ones that the goal's component (with every changed cell blocked)
    # reaches through the changed cells once they are free, found by a flood from it over
    # the cells it does not hold
    if all_blocked and not with_all[gr, gc]:
        far = depth  # the map is the one with every changed cell blocked
    else:
        far = np.full((h, w), -1, dtype=np.int64)
        if not with_all[gr, gc]:
            _goal_distance(with_all, gr, gc, far)
    without = blocked.copy()
    for k in range(rc.shape[0]):
        without[rc[k, 0], rc[k, 1]] = False
    reached = seen  # (reused: cleared)
    reached[:, :] = False
    top = 0
    for k in range(rc.shape[0]):
        r = rc[k, 0]
        c = rc[k, 1]
        live = r == gr and c == gc
        for d in range(4):
            rr = r + _D4R[d]
            cc = c + _D4C[d]
            if 0 <= rr < h and 0 <= cc < w and far[rr, cc] >= 0:
                live = True
        if live and not reached[r, c]:
            reached[r, c] = True
            stack[top] = r * w + c
            top += 1
    while top > 0:
        top -= 1
        v = stack[top]
        r = v // w
        c = v % w
        n = _put(mark, marked, n, r, c)
        for d in range(4):
            rr = r + _D4R[d]
            cc = c + _D4C[d]
            if 0 <= rr < h and 0 <= cc < w and not without[rr, cc] and far[rr, cc] < 0 \
                    and not reached[rr, cc]:
                reached[rr, cc] = True
                stack[top] = rr * w + cc
                top += 1
    return n


@numba.njit(cache=True)
def _affected_kernel(blocked, rc, gr, gc, mark):
    """:func:`_affected_cells`, with the goal's BFS on ``blocked`` computed here."""
    depth = np.empty(blocked.shape, dtype=np.int64)
    _goal_distance(blocked, gr, gc, depth)
    return _affected_cells(blocked, rc, gr, gc, mark, depth,
                           np.empty(blocked.size, dtype=np.int64))


def update_shut_in_risk(
    risk: np.ndarray,
    blocked: np.ndarray,
    cells,
    goal,
    q: float = DEFAULT_Q,
    scale: float = DEFAULT_SCALE,
    p_max: float = DEFAULT_P_MAX,
) -> np.ndarray:
    """Update ``risk`` (from :func:`shut_in_risk`) in place after ``cells`` changed state.

    Only the cells whose hazard can change are recomputed (see :func:`_affected_kernel` and
    docs/design.md): those within distance 2 of a changed cell, those whose loop of
    distance-2 cells meets an obstacle component that a changed cell joins or splits in two
    runs of blocked cells, and those whose connection to the goal can change. The goal's
    distances and the obstacle components of the last update's map (with this shape and
    goal) are kept in the process and repaired around the changed cells (rebuilt when the map
    differs from the kept one elsewhere, and the components when a cell was freed), the face
    walks traced only where a recomputed cell needs them. The result equals
    ``shut_in_risk(blocked, goal, q, scale, p_max)`` to the last bit. Returns ``risk``.

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((6, 6), bool)
    >>> risk = shut_in_risk(b, (5, 5))
    >>> b[2, 1:5] = True
    >>> risk = update_shut_in_risk(risk, b, [(2, c) for c in range(1, 5)], (5, 5))
    >>> np.array_equal(risk, shut_in_risk(b, (5, 5)))
    True
    """
    blocked, gr, gc = _check(blocked, goal)
    _check_risk_parameters(q, scale, p_max)
    if not (isinstance(risk, np.ndarray) and risk.dtype == np.float64 and risk.shape == blocked.shape):
        raise ValueError(f"update_shut_in_risk: risk must be a float64 array of shape "
                         f"{blocked.shape}, got {getattr(risk, 'dtype', type(risk).__name__)} "
                         f"{getattr(risk, 'shape', '')}")
    rc = _cells(cells, blocked.shape, "update_shut_in_risk")
    if rc is None:
        return risk
    if blocked[gr, gc] or ((rc[:, 0] == gr) & (rc[:, 1] == gc)).any():
        # The goal itself changed: every cell's connection to it is new.
        with _KEPT_LOCK:
            _KEPT.pop((*blocked.shape, gr, gc), None)
        risk[...] = shut_in_risk(blocked, goal, q, scale, p_max)
        return risk
    with _KEPT_LOCK:  # the kept maps are repaired in place: one update at a time
        todo, p = _update_kernel(*_kept(blocked, gr, gc), blocked, rc, gr, gc, float(q),
                                 *_memo(float(q)))
    risk.reshape(-1)[todo] = scale * -np.log1p(-np.minimum(p, p_max))
    return risk


@numba.njit(cache=True)
def _block(label, h, w, r, c):
    """Add the newly blocked cell (r, c) to the obstacle forest ``label``
    (:func:`_obstacle_labels`): it joins its blocked 8-neighbours (and the outside, on the
    border)."""
    w4 = w + 4
    v = (r + 2) * w4 + c + 2
    label[v] = 0 if (r == 0 or c == 0 or r == h - 1 or c == w - 1) else v
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            u = v + dr * w4 + dc
            if (dr != 0 or dc != 0) and label[u] >= 0:
                _join(label, v, u)


@numba.njit(cache=True, inline="always")
def _push_farther(blocked, depth, r, c, d, stack, top):
    """Push the free 4-neighbours of (r, c) at distance ``d + 1`` (those it may have
    supported); the new top."""
    w = blocked.shape[1]
    for i in range(4):
        rr = r + _D4R[i]
        cc = c + _D4C[i]
        if _free(blocked, rr, cc) and depth[rr, cc] == d + 1:
            stack[top] = rr * w + cc
            top += 1
    return top


@numba.njit(cache=True)
def _repair_depth(blocked, depth, changed, n_changed, gr, gc):
    """Repair ``depth``, the goal's BFS distances (-1 where unreachable) on the map before
    the cells ``changed[:n_changed]`` (flat indices, the goal not among them) changed state,
    into those on ``blocked``. First every cell whose distance is no longer supported (no
    free 4-neighbour one step nearer, supported itself) is made unknown, from the newly
    blocked cells upwards; then the unknown and newly freed cells get a distance from their
    neighbours and decreases spread by label correction, until every edge satisfies
    ``depth[u] <= depth[v] + 1``: the distances of ``blocked`` (docs/design.md)."""
    h, w = blocked.shape
    unknown = np.empty(h * w, dtype=np.int64)
    n_unknown = 0
    stack = np.empty(4 * h * w + 4, dtype=np.int64)
    top = 0
    for k in range(n_changed):
        v = changed[k]
        r = v // w
        c = v % w
        if blocked[r, c]:
            d = depth[r, c]
            depth[r, c] = -1
            if d >= 0:
                top = _push_farther(blocked, depth, r, c, d, stack, top)
        else:
            depth[r, c] = -2
            unknown[n_unknown] = v
            n_unknown += 1
    while top > 0:
        top -= 1
        v = stack[top]
        r = v // w
        c = v % w
        d = depth[r, c]
        if d <= 0:
            continue  # unknown already, or the goal
        supported = False
        for i in range(4):
            rr = r + _D4R[i]
            cc = c + _D4C[i]
            if _free(blocked, rr, cc) and depth[rr, cc] == d - 1:
                supported = True
                break
        if not supported:
            depth[r, c] = -2
            unknown[n_unknown] = v
            n_unknown += 1
            top = _push_farther(blocked, depth, r, c, d, stack, top)
    # the unknown cells next to a known one, nearest first, then label correction (FIFO)
    seed = np.empty(n_unknown, dtype=np.int64)
    best = np.empty(n_unknown, dtype=np.int64)
    n_seed = 0
    for k in range(n_unknown):
        r = unknown[k] // w
        c = unknown[k] % w
        b = -1
        for i in range(4):
            rr = r + _D4R[i]
            cc = c + _D4C[i]
            if _free(blocked, rr, cc) and depth[rr, cc] >= 0 and (b < 0 or depth[rr, cc] + 1 < b):
                b = depth[rr, cc] + 1
        if b > 0:
            seed[n_seed] = unknown[k]
            best[n_seed] = b
            n_seed += 1
    order = np.argsort(best[:n_seed], kind="mergesort")
    queue = np.empty(h * w, dtype=np.int64)
    queued = np.zeros(h * w, dtype=np.bool_)
    head = 0
    size = 0
    for k in range(n_seed):
        v = seed[order[k]]
        depth[v // w, v % w] = best[order[k]]
        if not queued[v]:
            queued[v] = True
            queue[(head + size) % (h * w)] = v
            size += 1
    while size > 0:
        v = queue[head]
        head = (head + 1) % (h * w)
        size -= 1
        queued[v] = False
        r = v // w
        c = v % w
        d = depth[r, c] + 1
        for i in range(4):
            rr = r + _D4R[i]
            cc = c + _D4C[i]
            if _free(blocked, rr, cc) and (depth[rr, cc] < 0 or depth[rr, cc] > d):
                depth[rr, cc] = d
                u = rr * w + cc
                if not queued[u]:
                    queued[u] = True
                    queue[(head + size) % (h * w)] = u
                    size += 1
    for k in range(n_unknown):
        if depth[unknown[k] // w, unknown[k] % w] == -2:
            depth[unknown[k] // w, unknown[k] % w] = -1


@numba.njit(cache=True)
def _base_kernel(blocked, gr, gc):
    """The goal's BFS distances and the obstacle forest of ``blocked``."""
    depth = np.empty(blocked.shape, dtype=np.int64)
    _goal_distance(blocked, gr, gc, depth)
    return depth, _obstacle_labels(blocked)


@numba.njit(cache=True)
def _update_kernel(old, depth, label, blocked, rc, gr, gc, q, keys, values, count, rings,
                   ring_of):
    """Bring the kept map ``old``, its goal distances ``depth`` and obstacle forest
    ``label`` to ``blocked`` (repaired where ``old`` differs only at ``rc``, else rebuilt),
    then find the cells to recompute (:func:`_affected_cells`, flat indices) and their P."""
    h, w = blocked.shape
    listed = np.zeros((h, w), dtype=np.bool_)
    for k in range(rc.shape[0]):
        listed[rc[k, 0], rc[k, 1]] = True
    consistent = True
    for r in range(h):
        for c in range(w):
            if old[r, c] != blocked[r, c] and not listed[r, c]:
                consistent = False
    if consistent:
        changed = np.empty(rc.shape[0], dtype=np.int64)
        n_changed = 0
        freed = False
        for k in range(rc.shape[0]):
            r = rc[k, 0]
            c = rc[k, 1]
            if listed[r, c] and old[r, c] != blocked[r, c]:
                changed[n_changed] = r * w + c
                n_changed += 1
                freed = freed or not blocked[r, c]
            listed[r, c] = False  # (each cell once)
        if freed:  # a component may split: labelled afresh
            label[:] = _obstacle_labels(blocked)
        else:
            for k in range(n_changed):
                _block(label, h, w, changed[k] // w, changed[k] % w)
        _repair_depth(blocked, depth, changed, n_changed, gr, gc)
    else:
        _goal_distance(blocked, gr, gc, depth)
        label[:] = _obstacle_labels(blocked)
    old[:, :] = blocked
    mark = np.zeros((h, w), dtype=np.bool_)
    marked = np.empty(h * w, dtype=np.int64)
    n = _affected_cells(blocked, rc, gr, gc, mark, depth, marked)
    todo = marked[:n].copy()
    p = np.empty((h, w), dtype=np.float64)
    if n > 0:  # (an empty list would mean every cell)
        _field_kernel(blocked, gr, gc, q, keys, values, count, rings, ring_of, todo, p, depth,
                      label)
    out = np.empty(n, dtype=np.float64)
    for k in range(n):
        out[k] = p[todo[k] // w, todo[k] % w]
    return todo, out


# The maps of the last updates, per (H, W, goal row, goal col): [map, goal distances,
# obstacle forest], kept so that the next update repairs them instead of rebuilding them
# (built by the first update; the full field keeps nothing, so that a plan pays nothing for
# them); the oldest are dropped beyond _KEPT_CELLS cells in all (the last one always stays).
_KEPT: dict[tuple[int, int, int, int], list[np.ndarray]] = {}
_KEPT_CELLS = 1 << 21
_KEPT_LOCK = threading.Lock()


def _kept(blocked: np.ndarray, gr: int, gc: int) -> list[np.ndarray]:
    """The kept [map, goal distances, obstacle forest] for this shape and goal (built from
    ``blocked`` if there are none), made the most recent."""
    key = (*blocked.shape, gr, gc)
    kept = _KEPT.pop(key, None)
    if kept is None:
        kept = [blocked.copy(), *_base_kernel(blocked, gr, gc)]
    _KEPT[key] = kept
    total = sum(k[0] * k[1] for k in _KEPT)
    while total > _KEPT_CELLS and len(_KEPT) > 1:
        oldest = next(iter(_KEPT))
        total -= oldest[0] * oldest[1]
        del _KEPT[oldest]
    return kept


def _check(blocked: np.ndarray, goal) -> tuple[np.ndarray, int, int]:
    # The goal may be blocked (by a dynamic obstacle when it is not exempt): only its place
    # in the map is checked.
    blocked = _map(blocked, "shut_in")
    try:
        gr, gc = goal
        gr, gc = _int(gr, "shut_in", "goal"), _int(gc, "shut_in", "goal")
    except (TypeError, ValueError):
        raise ValueError(f"shut_in: goal must be a (row, col) pair of ints, got {goal!r}") from None
    h, w = blocked.shape
    if not (0 <= gr < h and 0 <= gc < w):
        raise ValueError(f"goal {goal} is outside the {h}x{w} map")
    return blocked, gr, gc


def shut_in_probability(blocked: np.ndarray, goal, q: float = DEFAULT_Q) -> np.ndarray:
    """Return, for every free cell, the probability of being cut off from ``goal`` in one step.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    goal : (row, col)
        The goal cell; it is never blocked by an event (the protocol's goal exemption).
    q : float
        The probability, in [0, 1], that one free ring cell becomes blocked in the step.

    Returns
    -------
    (H, W) float64 array
        ``P(s)`` in [0, 1] on free cells other than the goal (1 where ``s`` has no path to
        the goal at all), 0 on blocked cells and on the goal.

    Examples
    --------
    >>> import numpy as np
    >>> p = shut_in_probability(np.zeros((5, 5), bool), (4, 4), q=0.5)
    >>> float(p[0, 0])                 # the corner: both of its two exits blocked
    0.25
    >>> bool(p[2, 2] < p[0, 2] < p[0, 0])   # open middle < edge < corner
    True
    """
    if not 0.0 <= q <= 1.0:
        raise ValueError(f"q must be in [0, 1], got {q}")
    blocked, gr, gc = _check(blocked, goal)
    out = np.zeros(blocked.shape, dtype=np.float64)
    if blocked[gr, gc]:
        out[~blocked] = 1.0
        return out
    _evaluate(blocked, gr, gc, float(q), _NO_CELLS, out)
    return out


_NO_CELLS = np.zeros(0, dtype=np.int64)
# P of a ring depends only on its pattern (free, blockable and goal-reaching cells, shared
# outside components) and q: kept per q across maps. The rings of the cells with one outside
# component and the goal outside the box (most cells; also those whose components other than
# the goal's touch the ring at one cell each) in a table indexed directly by the
# ring's number (_TRIT; 2 x 3**8 rings, computed at the first use of q in about a millisecond:
# :func:`_one_component_rings`), and those where one other component links ring cells
# outside the goal's (4**4 x 5**4 rings, :func:`_one_linked_rings`, about 50 ms), after them
# in the same table (2 bytes per ring indexing their few hundred distinct values); the
# others in an open-addressing table that
# stops taking entries when three quarters full and is doubled between calls when half full
# (small tables stay in the cache).
_MEMO_SLOTS = 1 << 12
_MEMOS: dict[float, list[np.ndarray]] = {}


@numba.njit(cache=True)
def _grow(keys, values, new_keys, new_values):
    for i in range(keys.shape[0]):
        if keys[i, 0] >= 0:
            j = _memo_slot(new_keys, keys[i, 0])
            new_keys[j, 0] = keys[i, 0]
            new_values[j, 1] = values[i, 1]


def _tables(slots: int) -> list[np.ndarray]:
    # [keys, values, count]: a slot's key and its value share one row of 16 bytes (values
    # is a view of keys; the value in column 1), so a probe reads one cache line
    keys = np.full((slots, 2), -1, dtype=np.int64)
    return [keys, keys.view(np.float64), np.zeros(1, dtype=np.int64)]


def _memo(q: float) -> list[np.ndarray]:
    """The kept ring values for ``q``: [keys, values, count, rings, ring_of] (the values of
    the one-component and one-linked rings, and the index into them of each ring's number:
    a few hundred distinct values, 2 bytes a ring)."""
    memo = _MEMOS.get(q)
    if memo is None:
        rings = np.empty(2 * _RINGS + _LINKED_RINGS)
        _one_component_rings(q, rings)
        _one_linked_rings(q, rings[2 * _RINGS:])
        rings, ring_of = np.unique(rings, return_inverse=True)
        index = np.uint8 if rings.shape[0] <= 1 << 8 else np.uint16
        memo = _MEMOS[q] = [*_tables(_MEMO_SLOTS), rings, ring_of.astype(index)]
        _grow(*_tables(1)[:2], *_tables(2)[:2])  # loaded now, not in the call that first grows
    slots = len(memo[0])
    if 2 * memo[2].item() >= slots:
        bigger = _tables(2 * slots)
        _grow(memo[0], memo[1], bigger[0], bigger[1])
        bigger[2][0] = memo[2][0]
        memo = _MEMOS[q] = [*bigger, *memo[3:]]
    return memo


def _evaluate(blocked, gr, gc, q, cells, out) -> None:
    _probability_kernel(blocked, gr, gc, q, *_memo(q), cells, out)


@numba.njit(cache=True)
def _probability_kernel(blocked, gr, gc, q, keys, values, count, rings, ring_of, cells, out):
    """:func:`_field_kernel` with the goal's BFS and the obstacle forest computed in the
    same call."""
    depth, label = _base_kernel(blocked, gr, gc)
    _field_kernel(blocked, gr, gc, q, keys, values, count, rings, ring_of, cells, out, depth,
                  label)


@numba.njit(cache=True)
def _risk_kernel(blocked, gr, gc, q, keys, values, count, rings, ring_of, p_max, out):
    """:func:`_probability_kernel` over the whole map, then ``-min(P, p_max)`` in ``out``
    (the argument of the risk's ``log1p``, which numpy applies: its ``log1p`` may differ
    from the C library's in the last bit)."""
    depth, label = _base_kernel(blocked, gr, gc)
    _field_kernel(blocked, gr, gc, q, keys, values, count, rings, ring_of,
                  np.empty(0, dtype=np.int64), out, depth, label)
    h, w = blocked.shape
    for r in range(h):
        for c in range(w):
            out[r, c] = -min(out[r, c], p_max)


def _check_risk_parameters(q: float, scale: float, p_max: float) -> None:
    if not 0.0 <= q <= 1.0:
        raise ValueError(f"q must be in [0, 1], got {q}")
    if scale < 0 or not math.isfinite(scale):
        raise ValueError(f"scale must be finite and >= 0, got {scale}")
    if not 0.0 <= p_max < 1.0:
        raise ValueError(f"p_max must be in [0, 1), got {p_max}")


def shut_in_risk(
    blocked: np.ndarray,
    goal,
    q: float = DEFAULT_Q,
    scale: float = DEFAULT_SCALE,
    p_max: float = DEFAULT_P_MAX,
) -> np.ndarray:
    """Return the shut-in risk raster ``scale * -log(1 - min(P, p_max))`` (>= 0, 0 on blocked).

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    goal : (row, col)
        The goal cell.
    q : float
        One step's blocking probability of a ring cell (see :func:`shut_in_probability`).
    scale : float
        Risk per nat of survival, >= 0.
    p_max : float
        Cap on P in [0, 1), which keeps the risk finite where P = 1.

    Returns
    -------
    (H, W) float64 array

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((3, 5), bool); b[0, 1:4] = True; b[2, 1:4] = True
    >>> r = shut_in_risk(b, (1, 4), q=0.1, scale=1.0)
    >>> round(float(r[1, 2]), 6) == round(-math.log(0.9), 6)
    True
    """
    _check_risk_parameters(q, scale, p_max)
    blocked, gr, gc = _check(blocked, goal)
    if blocked[gr, gc]:
        p = shut_in_probability(blocked, (gr, gc), q)
        return scale * -np.log1p(-np.minimum(p, p_max))
    q = float(q)
    out = np.empty(blocked.shape)
    _risk_kernel(blocked, gr, gc, q, *_memo(q), float(p_max), out)
    np.log1p(out, out)  # scale * -log1p(x) == log1p(x) * -scale, bit for bit
    np.multiply(out, -float(scale), out)
    return out


class ShutInRisk:
    """The shut-in risk as a risk model: ``full(blocked)`` and ``update(risk, blocked, cells)``.

    Parameters
    ----------
    goal : (row, col)
        The goal cell of the trial (the hazard is about being cut off from it).
    q, scale, p_max
        As in :func:`shut_in_risk`.

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((4, 4), bool)
    >>> m = ShutInRisk((3, 3))
    >>> risk = m.full(b)
    >>> b[1, 1] = True
    >>> np.array_equal(m.update(risk, b, [(1, 1)]), m.full(b))
    True
    """

    def __init__(self, goal, q: float = DEFAULT_Q, scale: float = DEFAULT_SCALE,
                 p_max: float = DEFAULT_P_MAX) -> None:
        self.goal = (int(goal[0]), int(goal[1]))
        self.q = float(q)
        self.scale = float(scale)
        self.p_max = float(p_max)
        self._shape: tuple[int, int] | None = None

    @property
    def radius(self) -> int:
        """How far (Chebyshev, in cells) one cell's change can change the risk: the whole map."""
        return max(self._shape) if self._shape else 1 << 30

    def full(self, blocked: np.ndarray) -> np.ndarray:
        """The risk of every cell of ``blocked`` (float64, 0 on blocked cells and the goal)."""
        self._shape = tuple(np.shape(blocked))
        return shut_in_risk(blocked, self.goal, self.q, self.scale, self.p_max)

    def update(self, risk: np.ndarray, blocked: np.ndarray, cells) -> np.ndarray:
        """Update ``risk`` in place after ``cells`` changed (:func:`update_shut_in_risk`)."""
        return update_shut_in_risk(risk, blocked, cells, self.goal, self.q, self.scale,
                                   self.p_max)
