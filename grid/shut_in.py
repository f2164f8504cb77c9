"""Shut-in hazard: the probability that one step in a cell leaves the agent cut off from the goal.

The agent of the paper's protocol fails when, at a replan, no path from its cell to the goal
is left: persistent dynamic obstacles that appear in the 8-neighbourhood of its cell have
closed every way out. This module measures that hazard for every free cell ``s`` exactly,
for one step of the event process: each free cell of the ring of 8 cells around ``s`` (the
goal excepted) becomes blocked independently with probability ``q``; ``P(s)`` is the
probability that afterwards no 4-connected path of free cells joins ``s`` to the goal.

Computation
    For each free cell ``s`` the free cells outside its 3 x 3 box are split into
    4-connected components once. Every edge of the 4-connected grid that touches the box is
    then one of: ``s`` to an orthogonal ring cell, a ring cell to the next one around the ring,
    or a ring cell to an outside component. So ``s`` reaches the goal after a subset of the
    ring is blocked iff a fixpoint over at most 8 ring cells (bit masks) reaches a ring cell
    that is the goal or touches the goal's component. All ``2**n`` subsets of the ``n <= 8``
    blockable ring cells are enumerated with their probability ``q**k (1 - q)**(n - k)``.
    Cost: O(H W) per cell for the components, O(H W (H W + 2**8)) for the map; the raster
    depends on the whole map, so a change anywhere can change it and :meth:`ShutInRisk.update`
    recomputes it in full.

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

import numba
import numpy as np

from grid._checks import _int, _map

__all__ = [
    "DEFAULT_P_MAX",
    "DEFAULT_Q",
    "DEFAULT_SCALE",
    "ShutInRisk",
    "shut_in_probability",
    "shut_in_risk",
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


def _check(blocked: np.ndarray, goal) -> tuple[np.ndarray, int, int]:
    # The goal may be blocked (by a dynamic obstacle when it is not exempt): only its place
    # in the map is checked.
    blocked = _map(blocked, "shut_in")
    try:
        gr, gc = (_int(v, "shut_in", "goal") for v in goal)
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
    _shut_in_kernel(blocked, gr, gc, float(q), _RING_DR, _RING_DC, _D4R, _D4C, _ORTH_MASK, out)
    return out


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
    if scale < 0 or not math.isfinite(scale):
        raise ValueError(f"scale must be finite and >= 0, got {scale}")
    if not 0.0 <= p_max < 1.0:
        raise ValueError(f"p_max must be in [0, 1), got {p_max}")
    p = shut_in_probability(blocked, goal, q)
    return scale * -np.log1p(-np.minimum(p, p_max))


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
        """Update ``risk`` in place after ``cells`` changed (a full recompute); returns it."""
        if len(list(cells)):
            risk[...] = self.full(blocked)
        return risk
