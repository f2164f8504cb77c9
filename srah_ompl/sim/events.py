"""The event field u(seed, t, row, col): common random numbers for dynamic obstacles.

u is a pure, counter-based function (SplitMix64 finalisers chained over the four integers,
the mixing constants of Steele, Lea and Flood, "Fast splittable pseudorandom number
generators", OOPSLA 2014). It is computed on demand, so no H x W x T array is ever stored, and
two agents that stand in the same cell at the same time of the same trial draw the same
numbers whatever planner moves them.
"""

from __future__ import annotations

__all__ = ["event_u", "step_key", "cell_u", "stream_seed"]

_MASK = (1 << 64) - 1
_TWO_POW_53 = float(1 << 53)


def _mix(z: int) -> int:
    z = (z + 0x9E3779B97F4A7C15) & _MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def step_key(seed: int, t: int) -> int:
    """The part of the hash shared by every cell at time ``t`` of the trial ``seed``."""
    return _mix(_mix(seed & _MASK) ^ (t & _MASK))


def cell_u(key: int, row: int, col: int) -> float:
    """u for one cell, given the :func:`step_key` of its time step; in [0, 1)."""
    return (_mix(_mix(key ^ (row & _MASK)) ^ (col & _MASK)) >> 11) / _TWO_POW_53


def event_u(seed: int, t: int, row: int, col: int) -> float:
    """Return u(seed, t, row, col) in [0, 1), uniform and independent across arguments.

    Examples
    --------
    >>> event_u(3, 10, 4, 5) == event_u(3, 10, 4, 5)
    True
    >>> 0.0 <= event_u(0, 0, 0, 0) < 1.0
    True
    """
    return cell_u(step_key(seed, t), row, col)


def stream_seed(seed: int, stream: int) -> int:
    """Event seed of replication stream `stream` of trial seed `seed`; stream 0 is `seed` itself.

    Streams k >= 1 are independent draws of the event field for the same trial: the seed is
    hashed with a stream constant and halved to 63 bits, so it is a valid numpy seed too (a
    scenario with ``independent_maps = true`` draws stream k's map from it as well).

    Examples
    --------
    >>> stream_seed(7, 0)
    7
    >>> stream_seed(7, 1) == stream_seed(7, 1) != stream_seed(7, 2)
    True
    >>> 0 <= stream_seed(0, 3) < 2 ** 63
    True
    """
    if stream == 0:
        return seed
    return _mix(_mix(seed & _MASK) ^ _mix(0x5EED0000 + stream)) >> 1
