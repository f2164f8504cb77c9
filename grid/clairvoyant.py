"""Clairvoyant search: does any trajectory reach the goal, knowing every future event?

The protocol's dynamic obstacles are a pure function of where the agent stands when: at
time step t, with the agent in cell s, every cell ``c`` of ``hits(t, s)`` becomes blocked for
good (the cells of the 8-neighbourhood of s with u(seed, t, c) < p_dyn, the goal excepted),
and then the agent moves to a free 4-neighbour (waiting in place is not a move); it succeeds
when it stands on the goal after at most ``t_max`` moves. Because a blocked cell stays
blocked, the map at time t is the static map plus the union of ``hits(t', s_t')`` over the
trajectory so far, whichever of those cells were free when they were hit. So the simulation
is deterministic given the trajectory, and the question "could any planner have succeeded"
is a search over states (cell, t, set of dynamic obstacles so far).

The search is best-first on ``t + d``, with ``d`` the distance to the goal on the current
map (a lower bound on the moves still needed, since obstacles only accumulate), preferring
deeper states on ties; a state is pruned when the goal is unreachable on its map or
``t + d > t_max``; states are memoised. It ends with a witness trajectory (``"solved"``),
with the state space exhausted (``"impossible"``), or with the expansion budget spent
(``"unknown"``). ``hits`` is given by the caller, so this module needs no event generator.

Examples
--------
>>> import numpy as np
>>> free = np.zeros((3, 3), bool)
>>> r = clairvoyant_search(free, (0, 0), (2, 2), lambda t, s: [], t_max=10)
>>> r.status, len(r.trajectory) - 1
('solved', 4)
>>> # every cell next to the start is blocked at t = 0: nobody escapes
>>> r = clairvoyant_search(free, (0, 0), (2, 2), lambda t, s: [(0, 1), (1, 0), (1, 1)] if t == 0 else [])
>>> r.status
'impossible'
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numba
import numpy as np

__all__ = ["ClairvoyantResult", "clairvoyant_search", "simulate_trajectory"]

Cell = tuple[int, int]

_D4 = ((1, 0), (0, 1), (-1, 0), (0, -1))


@dataclass
class ClairvoyantResult:
    """The outcome of :func:`clairvoyant_search`.

    Attributes
    ----------
    status : {"solved", "impossible", "unknown"}
    trajectory : list of (row, col)
        For "solved", the cells occupied at t = 0, 1, ..., ending on the goal; else empty.
    expanded : int
        States expanded.
    """

    status: str
    trajectory: list[Cell] = field(default_factory=list)
    expanded: int = 0


@numba.njit(cache=True)
def _goal_distance(blocked, gr, gc, out):
    """Breadth-first 4-connected distance of every cell to (gr, gc); -1 where unreachable."""
    h, w = blocked.shape
    out[:, :] = -1
    rows = np.empty(h * w, dtype=np.int32)  # the queue, as rows and columns: no divisions
    cols = np.empty(h * w, dtype=np.int32)
    out[gr, gc] = 0
    rows[0] = gr
    cols[0] = gc
    head, tail = 0, 1
    while head < tail:
        r = rows[head]
        c = cols[head]
        head += 1
        d = out[r, c] + 1
        if r + 1 < h and not blocked[r + 1, c] and out[r + 1, c] < 0:
            out[r + 1, c] = d
            rows[tail] = r + 1
            cols[tail] = c
            tail += 1
        if c + 1 < w and not blocked[r, c + 1] and out[r, c + 1] < 0:
            out[r, c + 1] = d
            rows[tail] = r
            cols[tail] = c + 1
            tail += 1
        if r > 0 and not blocked[r - 1, c] and out[r - 1, c] < 0:
            out[r - 1, c] = d
            rows[tail] = r - 1
            cols[tail] = c
            tail += 1
        if c > 0 and not blocked[r, c - 1] and out[r, c - 1] < 0:
            out[r, c - 1] = d
            rows[tail] = r
            cols[tail] = c - 1
            tail += 1


def clairvoyant_search(
    blocked: np.ndarray,
    start: Cell,
    goal: Cell,
    hits: Callable[[int, Cell], Iterable[Cell]],
    t_max: int = 300,
    budget: int = 50_000,
) -> ClairvoyantResult:
    """Search for a trajectory that reaches ``goal`` within ``t_max`` moves, events known.

    Parameters
    ----------
    blocked : (H, W) bool array
        The static map (True = blocked); start and goal free.
    start, goal : (row, col)
    hits : callable (t, cell) -> iterable of (row, col)
        The cells that become blocked at time ``t`` when the agent stands in ``cell``
        (before its move), the goal never among them.
    t_max : int
        The most moves allowed.
    budget : int
        The most states expanded before giving up with "unknown".

    Returns
    -------
    ClairvoyantResult

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((1, 3), bool)          # a corridor: (0, 1) hit at t = 0 ends it
    >>> clairvoyant_search(b, (0, 0), (0, 2), lambda t, s: [(0, 1)] if t == 0 else []).status
    'impossible'
    """
    static = np.ascontiguousarray(blocked, dtype=np.bool_)
    h, w = static.shape
    gr, gc = goal
    dist = np.empty((h, w), dtype=np.int64)
    _goal_distance(static, gr, gc, dist)
    if start == goal:
        return ClairvoyantResult("solved", [start], 0)
    if dist[start] < 0 or dist[start] > t_max:
        return ClairvoyantResult("impossible", [], 0)
    root = (start, 0, frozenset())
    parent: dict = {root: None}
    counter = 0
    heap = [(int(dist[start]), 0, counter, root)]
    expanded = 0
    dist_cache: dict[frozenset, np.ndarray] = {}
    while heap:
        if expanded >= budget:
            return ClairvoyantResult("unknown", [], expanded)
        _, _, _, state = heapq.heappop(heap)
        cell, t, dyn = state
        expanded += 1
        new = [c for c in hits(t, cell) if not static[c] and c not in dyn]
        dyn2 = dyn.union(new) if new else dyn
        d2 = dist_cache.get(dyn2)
        if d2 is None:
            cur = static.copy()
            for c in dyn2:
                cur[c] = True
            d2 = np.empty((h, w), dtype=np.int64)
            _goal_distance(cur, gr, gc, d2)
            dist_cache[dyn2] = d2
        r, c = cell
        for dr, dc in _D4:
            nxt = (r + dr, c + dc)
            if not (0 <= nxt[0] < h and 0 <= nxt[1] < w):
                continue
            dn = int(d2[nxt])
            if dn < 0 or t + 1 + dn > t_max:
                continue  # blocked (d = -1), cut off, or too far
            child = (nxt, t + 1, dyn2)
            if child in parent:
                continue
            parent[child] = state
            if nxt == goal:
                path = []
                s = child
                while s is not None:
                    path.append(s[0])
                    s = parent[s]
                return ClairvoyantResult("solved", path[::-1], expanded)
            counter += 1
            heapq.heappush(heap, (t + 1 + dn, -(t + 1), counter, child))
    return ClairvoyantResult("impossible", [], expanded)


def simulate_trajectory(
    blocked: np.ndarray,
    trajectory: list[Cell],
    goal: Cell,
    hits: Callable[[int, Cell], Iterable[Cell]],
) -> bool:
    """Whether ``trajectory`` (cells at t = 0, 1, ...) is feasible: every move goes to a free
    4-neighbour after that step's events, and it ends on the goal.

    Examples
    --------
    >>> import numpy as np
    >>> simulate_trajectory(np.zeros((1, 3), bool), [(0, 0), (0, 1), (0, 2)], (0, 2),
    ...                     lambda t, s: [])
    True
    """
    cur = np.array(blocked, dtype=bool, copy=True)
    for t, (a, b) in enumerate(itertools.pairwise(trajectory)):
        for c in hits(t, a):
            cur[c] = True
        if abs(a[0] - b[0]) + abs(a[1] - b[1]) != 1 or cur[b]:
            return False
    return bool(trajectory) and trajectory[-1] == goal
