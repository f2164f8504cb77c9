"""The SRAH risk cost phi (Eq. 1 of the paper): a penalty on free cells by blocked-neighbour count."""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence

import numba
import numpy as np

from grid._checks import _cells, _int, _map, _of_kinds, _phi_out

__all__ = ["phi", "risk_table", "update_phi", "PAPER_THRESHOLDS", "PAPER_VALUES"]

#: A(s) >= 3 -> 2.0 (bottleneck), A(s) = 2 -> 0.8 (moderate risk), else 0 (open corridor).
PAPER_THRESHOLDS: tuple[int, ...] = (2, 3)
PAPER_VALUES: tuple[float, ...] = (0.8, 2.0)


def risk_table(
    thresholds: Sequence[int] = PAPER_THRESHOLDS, values: Sequence[float] = PAPER_VALUES
) -> np.ndarray:
    """Return phi as a function of the blocked-neighbour count A, a float array of length 9.

    ``table[a]`` is ``values[i]`` for the largest ``i`` with ``thresholds[i] <= a``, 0 below
    the first threshold.

    Raises
    ------
    ValueError
        If the lengths differ, thresholds are not strictly increasing in [0, 8], or a value
        is negative.

    Examples
    --------
    >>> risk_table().tolist()
    [0.0, 0.0, 0.8, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0]
    """
    thresholds, values = _thresholds_values(thresholds, values)
    if len(thresholds) != len(values):
        raise ValueError(
            f"phi thresholds and values differ in length ({len(thresholds)} vs {len(values)})"
        )
    if any(b <= a for a, b in zip(thresholds, thresholds[1:])):
        raise ValueError(f"phi thresholds must be strictly increasing, got {list(thresholds)}")
    if any(not 0 <= t <= 8 for t in thresholds):
        raise ValueError(f"phi thresholds must lie in [0, 8], got {list(thresholds)}")
    if any(v < 0 for v in values):
        raise ValueError(f"phi values must be >= 0, got {list(values)}")
    table = np.zeros(9)
    for t, v in zip(thresholds, values):
        table[t:] = v
    return table


def _thresholds_values(thresholds, values) -> tuple[list[int], list[float]]:
    try:
        thresholds = list(thresholds)
        values = list(values)
    except TypeError:
        raise TypeError(
            f"risk_table: thresholds and values must be sequences, got "
            f"{type(thresholds).__name__} and {type(values).__name__}"
        ) from None
    thresholds = [_int(t, "risk_table", "each threshold") for t in thresholds]
    for v in values:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"risk_table: each value must be a real number, got {v!r}")
        if not math.isfinite(v):
            raise ValueError(f"risk_table: phi values must be finite, got {list(values)}")
    return thresholds, [float(v) for v in values]


@numba.njit(cache=True)
def _region_kernel(phi_arr, blocked, r0, r1, c0, c1, table, outside_blocked, step):
    """phi on rows [r0, r1) and columns [c0, c1), clipped to the map, counting the
    neighbours ``step`` cells away (1: the paper's; :mod:`grid.phi_lattice`)."""
    h, w = blocked.shape
    for r in range(max(r0, 0), min(r1, h)):
        for c in range(max(c0, 0), min(c1, w)):
            if blocked[r, c]:
                phi_arr[r, c] = 0.0
                continue
            a = 0
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    if dr == 0 and dc == 0:
                        continue
                    rr = r + dr * step
                    cc = c + dc * step
                    if 0 <= rr < h and 0 <= cc < w:
                        a += blocked[rr, cc]
                    elif outside_blocked:
                        a += 1
            phi_arr[r, c] = table[a]


@numba.njit(cache=True)
def _update_kernel(phi_arr, blocked, rc, table, outside_blocked):
    for k in range(rc.shape[0]):
        r = rc[k, 0]
        c = rc[k, 1]
        _region_kernel(phi_arr, blocked, r - 1, r + 2, c - 1, c + 2, table, outside_blocked, 1)


_PAPER_TABLE = risk_table()
_PAPER_TABLE.setflags(write=False)


def _table(table: np.ndarray | None, fn: str) -> np.ndarray:
    """The risk table: 9 finite values >= 0 (O(1): the table has 9 entries)."""
    if table is None:
        return _PAPER_TABLE
    if not (isinstance(table, np.ndarray) and table.dtype == np.float64):
        table = _of_kinds(table, fn, "table", "biuf", "an array of 9 numbers").astype(np.float64)
    if table.shape != (9,):
        raise ValueError(f"{fn}: table must have shape (9,) (phi by blocked-neighbour count "
                         f"0..8), got shape {table.shape}")
    if not _valid_table(table.tobytes()):  # the same table comes at every step: checked once
        raise ValueError(f"{fn}: table values must be finite and >= 0, got {table.tolist()}")
    return table


@functools.lru_cache(maxsize=64)
def _valid_table(key: bytes) -> bool:
    """Whether the 9 float64 values of ``key`` are finite and >= 0."""
    return all(0.0 <= v < math.inf for v in np.frombuffer(key, dtype=np.float64).tolist())


def phi(
    blocked: np.ndarray,
    *,
    table: np.ndarray | None = None,
    outside_blocked: bool = False,
) -> np.ndarray:
    """Return phi for every cell of a map, 0 on blocked cells.

    Parameters
    ----------
    blocked : (H, W) bool array
        True where the cell is blocked.
    table : float array of length 9, optional
        phi by blocked-neighbour count, from :func:`risk_table`; the paper's by default.
    outside_blocked : bool
        Whether cells outside the map count as blocked neighbours (the paper: no).

    Returns
    -------
    (H, W) float64 array

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((3, 3), bool); b[0, :] = True
    >>> phi(b)[1].tolist()
    [0.8, 2.0, 0.8]
    """
    blocked = _map(blocked, "phi")
    table = _table(table, "phi")
    h, w = blocked.shape
    out = np.empty((h, w), dtype=np.float64)
    _region_kernel(out, blocked, 0, h, 0, w, table, bool(outside_blocked), 1)
    return out


def update_phi(
    phi_arr: np.ndarray,
    blocked: np.ndarray,
    cells: Iterable[tuple[int, int]],
    *,
    table: np.ndarray | None = None,
    outside_blocked: bool = False,
) -> np.ndarray:
    """Update ``phi_arr`` in place after ``cells`` changed state (blocked or freed).

    Only the 3 x 3 neighbourhood of each changed cell is recomputed, which is exactly the set
    of cells whose phi can change; the result equals ``phi(blocked)``. Returns ``phi_arr``.
    """
    blocked = _map(blocked, "update_phi")
    _phi_out(phi_arr, blocked, "update_phi")
    table = _table(table, "update_phi")
    rc = _cells(cells, blocked.shape, "update_phi")
    if rc is not None:
        _update_kernel(phi_arr, blocked, rc, table, bool(outside_blocked))
    return phi_arr
