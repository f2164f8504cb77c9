"""Reference grid planners: BFS, Dijkstra, (weighted) A*, greedy best-first and a greedy walk.

Moves
    4-connected (the default) moves go to the neighbours (+1, 0), (0, +1), (-1, 0), (0, -1)
    in (drow, dcol), in that order. ``connectivity=8`` adds the diagonals (+1, +1), (-1, +1),
    (-1, -1), (+1, -1) after them, of length sqrt(2); a diagonal move needs both orthogonal
    cells it passes free (no corner cutting).

Costs
    A move costs its length times ``1 + phi[target]``, or just its length when ``phi`` is
    None. A :class:`Plan`'s ``cost`` is always the true cost of its path (the sum of its move
    costs), never a priority value.

Heuristic
    Manhattan distance for 4-connected search, octile distance for 8-connected search. Both
    are consistent lower bounds on the cost because every move costs at least its length
    (``phi >= 0``).

Tie-breaking
    The open list is a binary heap ordered by the priority f, then by the smaller heuristic
    value h (for A* the larger g), then by insertion order (first in, first out). Neighbours
    are generated in the fixed order above, so every planner is deterministic.

Expansion count
    ``Plan.expanded`` counts the nodes taken off the open list and expanded, including the
    goal when it is reached (so a search with ``start == goal`` reports 1); outdated heap
    entries of already closed nodes are skipped and not counted. :func:`bfs` counts dequeued
    nodes the same way, :func:`greedy_walk` counts its moves.

No re-expansions
    A closed node is never reopened. For ``weight <= 1`` the scaled heuristic stays
    consistent, so the result is optimal anyway; for ``weight > 1`` skipping re-expansions
    still keeps the cost within ``weight`` times the optimum (as in ARA*) and expands fewer
    nodes.

Absence of a path is an ordinary result (``Plan.found`` is False); invalid arguments (a
start or goal blocked or off the map, a non-2-D map, an unknown connectivity) raise
ValueError.

Examples
--------
>>> import numpy as np
>>> blocked = np.zeros((3, 4), bool); blocked[1, :3] = True
>>> plan = astar(blocked, (0, 0), (2, 0))
>>> plan.cells.tolist()
[[0, 0], [0, 1], [0, 2], [0, 3], [1, 3], [2, 3], [2, 2], [2, 1], [2, 0]]
>>> plan.cost, plan.found
(8.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from grid import _kernels
from grid._checks import _NO_PHI, _cell, _diagonal, _int, _map, _number, _phi

__all__ = ["Plan", "bfs", "astar", "dijkstra", "greedy_best_first", "greedy_walk"]

Cell = tuple[int, int]

# eq=False: the generated __eq__/__hash__ would compare and hash the cells array, which
# numpy does not support; plans compare by identity.
@dataclass(frozen=True, eq=False)
class Plan:
    """The result of a grid planner.

    Attributes
    ----------
    cells : (k, 2) int64 array or None
        The path as (row, col) cells, start first and goal last (read-only); None when no
        path was found.
    cost : float
        The path's cost, the sum of its move costs; ``math.inf`` without a path, 0.0 when
        start equals goal.
    expanded : int
        Nodes expanded (taken off the open list), or moves made for :func:`greedy_walk`.

    Examples
    --------
    >>> Plan(None, math.inf, 3).found
    False
    """

    cells: np.ndarray | None
    cost: float
    expanded: int

    @property
    def found(self) -> bool:
        """Whether a path was found."""
        return self.cells is not None

    def __repr__(self) -> str:
        n = "None" if self.cells is None else f"<{len(self.cells)} cells>"
        return f"Plan(cells={n}, cost={self.cost!r}, expanded={self.expanded})"


# Search buffers are reused between calls for maps of up to this many cells (56 bytes per
# cell); larger maps get fresh buffers per call so that one huge map does not pin its
# memory. The kernels hold the GIL, so two threads never use the shared buffers at once.
_REUSE_CELLS = 1 << 20
_shared = _kernels.buffers(0, 0)
_shared_cells = 0
_shared_entries = 0


def _buffers(cells: int, entries: int) -> tuple[np.ndarray, np.ndarray]:
    global _shared, _shared_cells, _shared_entries
    if cells <= _shared_cells and entries <= _shared_entries:
        return _shared
    if cells > _REUSE_CELLS:
        return _kernels.buffers(cells, entries)
    _shared_cells = max(cells, _shared_cells)
    _shared_entries = max(entries, _shared_entries)
    _shared = _kernels.buffers(_shared_cells, _shared_entries)
    return _shared


def _best_first(
    blocked: np.ndarray,
    sr: int,
    sc: int,
    gr: int,
    gc: int,
    phi: np.ndarray,
    g_weight: float,
    h_weight: float,
    diagonal: bool,
) -> Plan:
    # Each edge is relaxed at most once, so at most 1 + moves * cells entries are ever pushed;
    # room for one per cell is almost always enough.
    cells = blocked.size
    entries = cells
    bound = 1 + (8 if diagonal else 4) * cells
    while True:
        fbuf, ibuf = _buffers(cells, entries)
        result = _kernels.best_first(
            blocked, sr, sc, gr, gc, phi, g_weight, h_weight, diagonal, fbuf, ibuf
        )
        if result[0] != 2:
            return _plan(result)
        entries = min(2 * entries, bound)


def _plan(result: tuple) -> Plan:
    status, cells, cost, expanded = result
    if status < 0:
        raise ValueError("phi must be >= 0 on every cell the search reaches")
    if status == 0:
        return Plan(None, math.inf, int(expanded))
    cells.flags.writeable = False
    return Plan(cells, float(cost), int(expanded))


def bfs(blocked: np.ndarray, start: Cell, goal: Cell, *, connectivity: int = 4) -> Plan:
    """Breadth-first search: a path with the fewest moves.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    start, goal : (row, col)
        Free cells of the map.
    connectivity : {4, 8}
        4- or 8-connected moves (see the module docstring).

    Returns
    -------
    Plan
        ``cost`` is the number of moves for 4-connected search; for 8-connected search it is
        the summed move length (diagonals sqrt(2)) of the path found, which has the fewest
        moves but need not be the shortest.

    Raises
    ------
    ValueError
        If start or goal is off the map or blocked, blocked is not 2-D, or connectivity is
        not 4 or 8.

    Examples
    --------
    >>> import numpy as np
    >>> bfs(np.zeros((3, 3), bool), (0, 0), (2, 2)).cost
    4.0
    >>> bfs(np.zeros((3, 3), bool), (0, 0), (2, 2), connectivity=8).cells.tolist()
    [[0, 0], [1, 1], [2, 2]]
    """
    blocked = _map(blocked, "bfs")
    diagonal = _diagonal(connectivity, "bfs")
    sr, sc = _cell(blocked, start, "start", "bfs")
    gr, gc = _cell(blocked, goal, "goal", "bfs")
    fbuf, ibuf = _buffers(blocked.size, blocked.size)
    return _plan(_kernels.breadth_first(blocked, sr, sc, gr, gc, diagonal, fbuf, ibuf))


def astar(
    blocked: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    weight: float = 1.0,
    phi: np.ndarray | None = None,
    connectivity: int = 4,
) -> Plan:
    """Weighted A*, priority ``f = g + weight * h``.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    start, goal : (row, col)
        Free cells of the map.
    weight : float
        The heuristic weight, finite and >= 0. ``weight <= 1`` gives an optimal path
        (``weight == 0`` is Dijkstra's algorithm); ``weight > 1`` a path costing at most
        ``weight`` times the optimum, usually with fewer expansions.
    phi : (H, W) float array, optional
        Risk cost per cell, >= 0 (e.g. from :func:`grid.phi`); a move into cell t costs
        ``length * (1 + phi[t])``. None means every move costs its length.
    connectivity : {4, 8}
        4- or 8-connected moves (see the module docstring).

    Returns
    -------
    Plan
        ``cost`` is the true path cost (sum of move costs), not the priority f.

    Raises
    ------
    ValueError
        If start or goal is off the map or blocked, blocked is not 2-D, connectivity is not
        4 or 8, weight is negative or not finite, phi's shape differs from the map's, or the
        search meets a negative or NaN phi.

    Examples
    --------
    >>> import numpy as np
    >>> from grid.phi import phi as risk
    >>> blocked = np.zeros((5, 5), bool); blocked[1, 2] = blocked[3, 2] = True
    >>> plan = astar(blocked, (2, 0), (2, 4), weight=1.2, phi=risk(blocked))
    >>> plan.cells.tolist()  # through the gap: 4 moves, 3 of them into cells with phi 0.8
    [[2, 0], [2, 1], [2, 2], [2, 3], [2, 4]]
    >>> round(plan.cost, 6)
    6.4
    """
    blocked = _map(blocked, "astar")
    diagonal = _diagonal(connectivity, "astar")
    sr, sc = _cell(blocked, start, "start", "astar")
    gr, gc = _cell(blocked, goal, "goal", "astar")
    weight = _number(weight, "astar", "weight")
    return _best_first(blocked, sr, sc, gr, gc, _phi(phi, blocked, "astar"), 1.0, weight, diagonal)


def dijkstra(
    blocked: np.ndarray,
    start: Cell,
    goal: Cell,
    *,
    phi: np.ndarray | None = None,
    connectivity: int = 4,
) -> Plan:
    """Dijkstra's algorithm (A* with h = 0): a cheapest path.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    start, goal : (row, col)
        Free cells of the map.
    phi : (H, W) float array, optional
        Risk cost per cell, >= 0, as for :func:`astar`.
    connectivity : {4, 8}
        4- or 8-connected moves (see the module docstring).

    Returns
    -------
    Plan

    Raises
    ------
    ValueError
        As for :func:`astar`.

    Examples
    --------
    >>> import numpy as np
    >>> dijkstra(np.zeros((4, 4), bool), (0, 0), (3, 3), connectivity=8).cost == 3 * 2 ** 0.5
    True
    """
    blocked = _map(blocked, "dijkstra")
    diagonal = _diagonal(connectivity, "dijkstra")
    sr, sc = _cell(blocked, start, "start", "dijkstra")
    gr, gc = _cell(blocked, goal, "goal", "dijkstra")
    return _best_first(blocked, sr, sc, gr, gc, _phi(phi, blocked, "dijkstra"), 1.0, 0.0, diagonal)


def greedy_best_first(
    blocked: np.ndarray, start: Cell, goal: Cell, *, connectivity: int = 4
) -> Plan:
    """Greedy best-first search ordered by the distance to the goal alone.

    The distance is Manhattan (4-connected) or octile (8-connected). A closed set makes the
    search complete on a finite map: it finds a path exactly when one exists, though not
    necessarily a short one. A node keeps the shortest way to it found while it is open.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    start, goal : (row, col)
        Free cells of the map.
    connectivity : {4, 8}
        4- or 8-connected moves (see the module docstring).

    Returns
    -------
    Plan
        ``cost`` is the path length (the number of moves for 4-connected search).

    Raises
    ------
    ValueError
        If start or goal is off the map or blocked, blocked is not 2-D, or connectivity is
        not 4 or 8.

    Examples
    --------
    >>> import numpy as np
    >>> greedy_best_first(np.zeros((3, 3), bool), (0, 0), (2, 2)).cells.tolist()
    [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]]
    """
    blocked = _map(blocked, "greedy_best_first")
    diagonal = _diagonal(connectivity, "greedy_best_first")
    sr, sc = _cell(blocked, start, "start", "greedy_best_first")
    gr, gc = _cell(blocked, goal, "goal", "greedy_best_first")
    return _best_first(blocked, sr, sc, gr, gc, _NO_PHI, 0.0, 1.0, diagonal)


def greedy_walk(
    blocked: np.ndarray, start: Cell, goal: Cell, *, max_steps: int | None = None
) -> Plan:
    """Walk greedily towards the goal without planning ahead.

    From start, repeatedly step to the free, not yet visited 4-neighbour with the smallest
    Manhattan distance to the goal, ties broken by the fixed neighbour order (+1, 0),
    (0, +1), (-1, 0), (0, -1). The walk succeeds on reaching the goal and fails when no such
    neighbour exists (a dead end) or after ``max_steps`` moves without reaching it.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    start, goal : (row, col)
        Free cells of the map.
    max_steps : int, optional
        The most moves allowed, >= 0; no limit by default (a walk never revisits a cell, so
        it ends after at most H * W - 1 moves).

    Returns
    -------
    Plan
        The walked cells, ``cost`` and ``expanded`` both the number of moves; on failure
        ``cells`` is None, ``cost`` is inf and ``expanded`` the moves made.

    Raises
    ------
    ValueError
        If start or goal is off the map or blocked, blocked is not 2-D, or max_steps is
        negative.

    Examples
    --------
    >>> import numpy as np
    >>> blocked = np.zeros((3, 3), bool); blocked[1, 1] = True
    >>> greedy_walk(blocked, (0, 0), (2, 2)).cells.tolist()
    [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]]
    >>> greedy_walk(blocked, (0, 0), (2, 2), max_steps=3).found
    False
    """
    blocked = _map(blocked, "greedy_walk")
    sr, sc = _cell(blocked, start, "start", "greedy_walk")
    gr, gc = _cell(blocked, goal, "goal", "greedy_walk")
    if max_steps is None:
        limit = -1
    else:
        limit = _int(max_steps, "greedy_walk", "max_steps")
        if limit < 0:
            raise ValueError(f"greedy_walk: max_steps must be >= 0, got {max_steps!r}")
        # A walk never revisits a cell: a larger limit changes nothing (and must fit int64).
        limit = min(limit, blocked.size)
    return _plan(_kernels.walk(blocked, sr, sc, gr, gc, limit))
