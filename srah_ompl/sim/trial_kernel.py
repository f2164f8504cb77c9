"""The trial loop of a grid agent compiled: events, the replan trigger, the move and metrics.

:func:`run_steps` is the loop of :mod:`srah_ompl.sim.engine` between two plans, in numba:
per time step the event phase (u(seed, t, cell) as :mod:`srah_ompl.sim.events` computes it,
transient obstacles freed, phi updated over the 3 x 3 around each changed cell), the check
of the next cell of the plan, one move and the metrics of the move. It returns whenever the
engine has to call the planner (a replan) or the trial is over, so the planner itself stays
behind its Python interface and its planning time is measured exactly as in the reference
loop. Every number is the reference loop's, operation for operation: a grid move between
adjacent cell centres spends half its length in each of its two cells (so its phi integral
is ``phi_a * (L / 2) + phi_b * (L / 2)``, as :func:`srah_ompl.base.raster.segment_cost`
sums it), its length is 0, 1 or sqrt 2, and its clearance is
:func:`srah_ompl.base.clearance.segment_clearance`'s kernel itself, capped at the smallest
clearance so far (not called for a row or column move once that is half a cell or less: the
kernel would return it unchanged).

State lives in two arrays owned by the caller: ``ist`` (int64, the ``I_*`` slots) and
``fst`` (float64, the ``F_*`` slots), with the fixed settings in the ``P_*`` slots of ``ist``
(among them the trial's seed, as the int64 of its 64 bits, and the neighbourhood's offsets)
and of ``fst`` (among them phi's table), so that a call passes few arrays: numba's dispatch
pays for every array argument, at every return from a replan.
:func:`settings` builds the fixed part once per dynamics; :func:`start_trial` starts a
trial from it. Buffers (events, change log, the executed points, replan steps) are filled
from the counts in ``ist``; :data:`GROW` asks the caller for larger ones. The transient
cells live in ``ist`` (at most one per neighbour).
"""

from __future__ import annotations

import numba
import numpy as np

from grid.phi import _region_kernel
from srah_ompl.base.clearance import _clearance

__all__ = ["run_steps", "start_trial", "settings", "cell_u_compiled", "DONE", "REPLAN",
           "BLOCKED", "JUMP", "GROW", "I_T", "I_STEPS", "I_ROW", "I_COL", "I_CURSOR",
           "I_REPLANS", "I_EVENTS", "I_CHANGES", "I_TRANSIENT", "P_GOAL_ROW", "P_GOAL_COL",
           "P_T_MAX", "P_PERSISTENT", "P_GOAL_EXEMPT", "P_BEFORE", "P_REPLANS", "P_SEED",
           "P_WIDTH", "P_OFFSETS", "I_TRANSIENT_CELLS", "I_SIZE", "F_DISTANCE",
           "F_RISK_INTEGRAL", "F_RISK_EXPOSURE", "F_MIN_CLEARANCE", "P_P_DYN", "P_SQRT2",
           "P_TABLE", "F_SIZE", "MAX_NEIGHBOURS"]

#: What :func:`run_steps` returns: the loop ended (goal or t_max), a replan is due, the next
#: cell is blocked for a planner that does not replan, the plan jumps further than one grid
#: move (the compiled loop does not model it: run the trial in the reference loop), or a
#: buffer is full (grow it and call again with ``resume=False``).
DONE, REPLAN, BLOCKED, JUMP, GROW = 0, 1, 2, 3, 4

#: The most cells an event phase tests (the 8-neighbourhood).
MAX_NEIGHBOURS = 8
# int64 state, then fixed settings: the seed's 64 bits, the neighbourhood's size and its
# offsets (row, col) pairs; then the transient cells (row, col) pairs
I_T, I_STEPS, I_ROW, I_COL, I_CURSOR, I_REPLANS, I_EVENTS, I_CHANGES, I_TRANSIENT = range(9)
P_GOAL_ROW, P_GOAL_COL, P_T_MAX, P_PERSISTENT, P_GOAL_EXEMPT, P_BEFORE, P_REPLANS = range(9, 16)
P_SEED, P_WIDTH, P_OFFSETS = 16, 17, 18
I_TRANSIENT_CELLS = P_OFFSETS + 2 * MAX_NEIGHBOURS
I_SIZE = I_TRANSIENT_CELLS + 2 * MAX_NEIGHBOURS
# float64 state, then fixed settings: p_dyn, the length of a diagonal move, phi's table
F_DISTANCE, F_RISK_INTEGRAL, F_RISK_EXPOSURE, F_MIN_CLEARANCE = range(4)
P_P_DYN, P_SQRT2, P_TABLE = 4, 5, 6
F_SIZE = P_TABLE + 9

_M1 = np.uint64(0x9E3779B97F4A7C15)
_M2 = np.uint64(0xBF58476D1CE4E5B9)
_M3 = np.uint64(0x94D049BB133111EB)
_S11, _S27, _S30, _S31 = np.uint64(11), np.uint64(27), np.uint64(30), np.uint64(31)
_TWO_POW_53 = float(1 << 53)


@numba.njit(cache=True, nogil=True)
def _mix(z):
    """The SplitMix64 finaliser of :mod:`srah_ompl.sim.events` on uint64 (wrapping)."""
    z = z + _M1
    z = (z ^ (z >> _S30)) * _M2
    z = (z ^ (z >> _S27)) * _M3
    return z ^ (z >> _S31)


@numba.njit(cache=True, nogil=True)
def _step_key(seed, t):
    return _mix(_mix(seed) ^ np.uint64(t))


@numba.njit(cache=True, nogil=True)
def _cell_u(key, row, col):
    return np.float64(_mix(_mix(key ^ np.uint64(row)) ^ np.uint64(col)) >> _S11) / _TWO_POW_53


@numba.njit(cache=True, nogil=True)
def cell_u_compiled(seed, t, row, col):
    """u(seed, t, row, col) of :func:`srah_ompl.sim.events.event_u`, for a uint64 seed
    (the trial seed modulo 2**64) and t, row, col >= 0."""
    return _cell_u(_step_key(seed, t), row, col)


def settings(p_dyn: float, offsets, persistent: bool, goal_exempt: bool, before: bool,
             table: np.ndarray, sqrt2: float) -> tuple[np.ndarray, np.ndarray]:
    """The fixed settings of a dynamics as (``ist``, ``fst``) templates for
    :func:`start_trial`: ``offsets`` the neighbourhood's (row, col) offsets, ``table``
    phi's table by blocked-neighbour count, ``sqrt2`` the length of a diagonal move."""
    if len(offsets) > MAX_NEIGHBOURS or len(table) != 9:
        raise ValueError(f"at most {MAX_NEIGHBOURS} offsets and a table of 9 values")
    ist = np.zeros(I_SIZE, dtype=np.int64)
    ist[P_PERSISTENT], ist[P_GOAL_EXEMPT], ist[P_BEFORE] = persistent, goal_exempt, before
    ist[P_WIDTH] = len(offsets)
    ist[P_OFFSETS:P_OFFSETS + 2 * len(offsets)] = np.asarray(offsets, dtype=np.int64).ravel()
    fst = np.zeros(F_SIZE, dtype=np.float64)
    fst[P_P_DYN], fst[P_SQRT2] = p_dyn, sqrt2
    fst[P_TABLE:P_TABLE + 9] = table
    ist.flags.writeable = fst.flags.writeable = False  # templates: a trial runs on copies
    return ist, fst


@numba.njit(cache=True, nogil=True)
def _events(blocked, phi, t, r0, c0, ist, fst, events, changes):
    """One event phase around cell (r0, c0) at time t: the reference engine's apply_events."""
    h, w = blocked.shape
    first = ist[I_CHANGES]
    n = first
    for k in range(ist[I_TRANSIENT]):
        r, c = ist[I_TRANSIENT_CELLS + 2 * k], ist[I_TRANSIENT_CELLS + 2 * k + 1]
        blocked[r, c] = False
        changes[n, 0], changes[n, 1] = r, c
        n += 1
    ist[I_TRANSIENT] = 0
    p_dyn = fst[P_P_DYN]
    if p_dyn > 0.0:
        key = _step_key(np.uint64(ist[P_SEED]), t)
        gr, gc = ist[P_GOAL_ROW], ist[P_GOAL_COL]
        for k in range(ist[P_WIDTH]):
            r = r0 + ist[P_OFFSETS + 2 * k]
            c = c0 + ist[P_OFFSETS + 2 * k + 1]
            if not (0 <= r < h and 0 <= c < w) or blocked[r, c]:
                continue
            if ist[P_GOAL_EXEMPT] and r == gr and c == gc:
                continue
            if _cell_u(key, r, c) < p_dyn:  # each neighbour is tested once: set it at once
                blocked[r, c] = True
                changes[n, 0], changes[n, 1] = r, c
                n += 1
                e = ist[I_EVENTS]
                events[e, 0], events[e, 1], events[e, 2] = t, r, c
                ist[I_EVENTS] = e + 1
                if not ist[P_PERSISTENT]:
                    m = ist[I_TRANSIENT]
                    ist[I_TRANSIENT_CELLS + 2 * m] = r
                    ist[I_TRANSIENT_CELLS + 2 * m + 1] = c
                    ist[I_TRANSIENT] = m + 1
    ist[I_CHANGES] = n
    table = fst[P_TABLE:P_TABLE + 9]
    for k in range(first, n):
        r, c = changes[k, 0], changes[k, 1]
        _region_kernel(phi, blocked, r - 1, r + 2, c - 1, c + 2, table, False, 1)


@numba.njit(cache=True, nogil=True)
def _full_phi(phi, blocked, table):
    """phi over the whole map, as ``grid.phi._region_kernel`` gives it (the paper's: counting
    the blocked neighbours on the map), from the blocked cells: each adds one to the count
    of the 3 x 3 around it (counted in ``phi`` itself, small integers held exactly), the
    free cells then take the table's value of their count, the blocked ones 0. The same
    numbers, with far fewer reads on a map mostly free."""
    h, w = blocked.shape
    phi[:, :] = 0.0
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                for rr in range(max(r - 1, 0), min(r + 2, h)):
                    for cc in range(max(c - 1, 0), min(c + 2, w)):
                        phi[rr, cc] += 1.0
    for r in range(h):
        for c in range(w):
            phi[r, c] = 0.0 if blocked[r, c] else table[int(phi[r, c])]


@numba.njit(cache=True, nogil=True)
def start_trial(blocked, phi, ist, fst, x, y, goal_row, goal_col, t_max, replans, seed, cap):
    """A trial's start in one call, into ``ist`` / ``fst`` (copies of :func:`settings`'s
    templates): phi over the whole map into ``phi``; the start cell of the point (x, y), as
    :func:`srah_ompl.base.geometry.cell_of` gives it, its phi (the first risk exposure) and
    the start point's clearance capped at ``cap`` (the first minimum clearance, as
    :func:`run_steps` then caps it); the goal cell, ``t_max``, whether the planner replans
    and ``seed`` (the int64 of the trial seed's 64 bits)."""
    assert ist.shape[0] == I_SIZE and fst.shape[0] == F_SIZE  # the slots below exist
    h, w = blocked.shape
    _full_phi(phi, blocked, fst[P_TABLE:P_TABLE + 9])
    row, col = min(int(y), h - 1), min(int(x), w - 1)
    ist[I_ROW], ist[I_COL] = row, col
    ist[P_GOAL_ROW], ist[P_GOAL_COL] = goal_row, goal_col
    ist[P_T_MAX], ist[P_REPLANS], ist[P_SEED] = t_max, replans, seed
    fst[F_RISK_EXPOSURE] = phi[row, col]
    fst[F_MIN_CLEARANCE] = _clearance(blocked, x, y, x, y, cap)


@numba.njit(cache=True, nogil=True)
def run_steps(blocked, phi, cells, ist, fst, events, changes, path, replan_steps, resume):
    """Run time steps of a trial from the state in ``ist`` / ``fst`` along ``cells``.

    ``resume`` is True right after a (re)plan made at the top of a step: that step goes
    straight to its move along the new ``cells`` (from their first), as in the reference
    loop. Returns one of DONE, REPLAN, BLOCKED, JUMP, GROW; on REPLAN the replan is already
    counted and its step recorded. ``path`` (float64) receives the point entered at each
    step, (x, y) = (col + 0.5, row + 0.5) in cells, so that the executed path leaves in one
    ``tolist``.
    """
    assert ist.shape[0] == I_SIZE and fst.shape[0] == F_SIZE  # the slots below exist
    n_cells = cells.shape[0]
    gr, gc = ist[P_GOAL_ROW], ist[P_GOAL_COL]
    t_max = ist[P_T_MAX]
    width = ist[P_WIDTH]
    sqrt2 = fst[P_SQRT2]
    if resume:
        ist[I_CURSOR] = 0
    while not (ist[I_ROW] == gr and ist[I_COL] == gc) and ist[I_STEPS] < t_max:
        i = ist[I_CURSOR]
        if not resume:
            if (ist[I_EVENTS] + width > events.shape[0]
                    or ist[I_CHANGES] + 2 * width > changes.shape[0]
                    or ist[I_STEPS] + 1 >= path.shape[0]):
                return GROW
            if ist[P_BEFORE]:
                _events(blocked, phi, ist[I_T], ist[I_ROW], ist[I_COL], ist, fst, events,
                        changes)
            if i + 1 < n_cells and blocked[cells[i + 1, 0], cells[i + 1, 1]]:
                if not ist[P_REPLANS]:
                    return BLOCKED
                replan_steps[ist[I_REPLANS]] = ist[I_STEPS]
                ist[I_REPLANS] += 1
                return REPLAN
        resume = False
        j = min(i + 1, n_cells - 1)
        r0, c0 = cells[i, 0], cells[i, 1]
        r1, c1 = cells[j, 0], cells[j, 1]
        dr, dc = abs(r1 - r0), abs(c1 - c0)
        if dr > 1 or dc > 1:
            return JUMP
        length = sqrt2 if dr + dc == 2 else float(dr + dc)
        ist[I_CURSOR] = j
        ist[I_STEPS] += 1
        x0, y0, x1, y1 = c0 + 0.5, r0 + 0.5, c1 + 0.5, r1 + 0.5
        fst[F_DISTANCE] += length
        half = 0.5 * length
        fst[F_RISK_INTEGRAL] += phi[r0, c0] * half + phi[r1, c1] * half
        # min(m, clearance capped at CLEARANCE_CAP) is the clearance capped at m <= the cap:
        # a cell outside the smaller search box is at least m away. The same minimum of the
        # same numbers, over far fewer cells once m is small. A move along a row or a column
        # (or none) between two free cells is 0.5 or more from every other square, and each
        # such distance is computed exactly (halves and their squares): once m <= 0.5 the
        # minimum is m itself.
        m = fst[F_MIN_CLEARANCE]
        if not (dr + dc <= 1 and m <= 0.5 and not blocked[r0, c0] and not blocked[r1, c1]):
            fst[F_MIN_CLEARANCE] = _clearance(blocked, x0, y0, x1, y1, m)
        path[ist[I_STEPS], 0], path[ist[I_STEPS], 1] = x1, y1
        fst[F_RISK_EXPOSURE] += phi[r1, c1]
        ist[I_ROW], ist[I_COL] = r1, c1
        if not ist[P_BEFORE] and not (r1 == gr and c1 == gc):
            _events(blocked, phi, ist[I_T], r1, c1, ist, fst, events, changes)
        ist[I_T] += 1
    return DONE
