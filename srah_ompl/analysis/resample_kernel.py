"""The means of bootstrap resamples in one compiled pass, summed as ``numpy.mean`` sums.

``numpy.mean(sample[indices], axis=-1)`` gathers every resample's values into a new
array, then sums each row by pairwise summation (eight running sums over blocks of at
most 128 values, halves above that, the rest of a block added in order). :func:`row_means`
sums the same values in the same order without the gathered array, so its means are
numpy's bit for bit (:func:`agrees_with_numpy` checks this once per process, and the
caller falls back to numpy if a numpy version sums otherwise).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["row_means", "agrees_with_numpy"]

_BLOCK = 128  # numpy's PW_BLOCKSIZE


@numba.njit(cache=True)
def _pairwise_sum(x, flat, start, n):
    """Sum of x[flat[start:start + n]] in numpy's pairwise order."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += x[flat[start + i]]
        return res
    if n <= _BLOCK:
        r0 = x[flat[start]]
        r1 = x[flat[start + 1]]
        r2 = x[flat[start + 2]]
        r3 = x[flat[start + 3]]
        r4 = x[flat[start + 4]]
        r5 = x[flat[start + 5]]
        r6 = x[flat[start + 6]]
        r7 = x[flat[start + 7]]
        i = 8
        whole = n - n % 8
        while i < whole:
            j = start + i
            r0 += x[flat[j]]
            r1 += x[flat[j + 1]]
            r2 += x[flat[j + 2]]
            r3 += x[flat[j + 3]]
            r4 += x[flat[j + 4]]
            r5 += x[flat[j + 5]]
            r6 += x[flat[j + 6]]
            r7 += x[flat[j + 7]]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += x[flat[start + i]]
            i += 1
        return res
    half = n // 2
    half -= half % 8
    return _pairwise_sum(x, flat, start, half) + _pairwise_sum(x, flat, start + half, n - half)


@numba.njit(cache=True)
def _row_means(x, flat, rows, n):
    out = np.empty(rows)
    for r in range(rows):
        out[r] = (0.0 + _pairwise_sum(x, flat, r * n, n)) / n
    return out


def row_means(sample: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """``numpy.mean(sample[indices], axis=-1)`` for a float64 ``sample`` and a C-ordered
    (rows, n) integer ``indices`` with values in ``[0, len(sample))``."""
    rows, n = indices.shape
    return _row_means(np.ascontiguousarray(sample, dtype=np.float64),
                      np.ascontiguousarray(indices).reshape(-1), rows, n)


_AGREES: list[bool] = []


def agrees_with_numpy() -> bool:
    """Whether :func:`row_means` gives numpy's means bit for bit here, on rows of every
    length class of numpy's summation (checked once per process)."""
    if not _AGREES:
        rng = np.random.default_rng(20240601)
        ok = True
        for n in (1, 5, 8, 13, 128, 129, 300, 1031):
            sample = rng.normal(size=n) * 1e3
            indices = rng.integers(0, n, (16, n)).astype(np.min_scalar_type(n))
            ok = ok and np.array_equal(row_means(sample, indices),
                                       np.mean(sample[indices], axis=-1))
        _AGREES.append(bool(ok))
    return _AGREES[0]
