"""Small-sample statistics for comparing planners: binomial intervals, paired tests, bootstrap.

The computations are scipy's (:func:`scipy.stats.binomtest` for the Wilson interval and the
exact McNemar test, the percentile intervals of :func:`scipy.stats.bootstrap`, whose
resamples are drawn here the same way but once per sample size); this module fixes the
conventions the reports rely on (edge cases, argument checks, seeding) and gives them the
names the rest of the package uses.
"""

from __future__ import annotations

import hashlib
import inspect
import math
import operator
import warnings
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats as _scipy_stats

from srah_ompl.analysis.resample_kernel import agrees_with_numpy, row_means

__all__ = [
    "wilson_interval",
    "mcnemar_exact",
    "paired_counts",
    "bootstrap_mean_ci",
    "resampled_means",
    "median_ci",
    "mean_std",
    "paired_difference_ci",
    "independent_difference_ci",
    "stratified_mcnemar",
    "stream_spread",
]

# Upper bound on bootstrap index-matrix elements held at once (8 MB of int64).
_BOOTSTRAP_CHUNK_ELEMENTS = 1_000_000

# scipy.stats.bootstrap takes the generator as ``rng`` from scipy 1.15 and as
# ``random_state`` before; both draw the same resamples from a numpy Generator. Its
# percentiles are those of scipy.stats.quantile from scipy 1.15; before, the interval is
# scipy.stats.bootstrap's own.
_BOOTSTRAP_RNG_KEYWORD = (
    "rng" if "rng" in inspect.signature(_scipy_stats.bootstrap).parameters else "random_state"
)
_HAS_QUANTILE = hasattr(_scipy_stats, "quantile")


def _as_count(value: object, name: str) -> int:
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {value!r}") from None


def _check_confidence(confidence: float) -> float:
    confidence = float(confidence)
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie strictly between 0 and 1, got {confidence!r}")
    return confidence


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Return the two-sided Wilson score interval for a binomial success probability.

    The interval is ``scipy.stats.binomtest(successes, n).proportion_ci(method="wilson")``,
    with the exact ends below fixed.

    Parameters
    ----------
    successes : int
        Number of successes, ``0 <= successes <= n``.
    n : int
        Number of trials, ``n >= 0``.
    confidence : float, optional
        Confidence level, strictly between 0 and 1 (default 0.95).

    Returns
    -------
    tuple of float
        ``(low, high)`` within ``[0, 1]``; ``low`` is exactly 0 when ``successes == 0`` and
        ``high`` is exactly 1 when ``successes == n``. With no trials the interval is
        ``(0.0, 1.0)``.

    Raises
    ------
    TypeError
        If ``successes`` or ``n`` is not an integer.
    ValueError
        If ``n < 0``, ``successes`` lies outside ``[0, n]`` or ``confidence`` outside (0, 1).

    Examples
    --------
    >>> low, high = wilson_interval(8, 10)
    >>> round(low, 4), round(high, 4)
    (0.4902, 0.9433)
    >>> wilson_interval(0, 0)
    (0.0, 1.0)
    >>> wilson_interval(0, 20, confidence=0.9)[0]
    0.0
    """
    successes = _as_count(successes, "successes")
    n = _as_count(n, "n")
    confidence = _check_confidence(confidence)
    if n < 0:
        raise ValueError(f"n must be non-negative, got {n}")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must lie in [0, n] = [0, {n}], got {successes}")
    if n == 0:
        return 0.0, 1.0

    ci = _scipy_stats.binomtest(successes, n).proportion_ci(
        confidence_level=confidence, method="wilson"
    )
    low = 0.0 if successes == 0 else max(0.0, float(ci.low))
    high = 1.0 if successes == n else min(1.0, float(ci.high))
    return low, high


def mcnemar_exact(a_only: int, b_only: int) -> float:
    """Return the two-sided exact McNemar p-value for paired binary outcomes.

    Under the null hypothesis each discordant pair favours either method with probability
    1/2, so the p-value is ``min(1, 2 * P(X <= min(a_only, b_only)))`` with
    ``X ~ Binomial(a_only + b_only, 1/2)``.

    Parameters
    ----------
    a_only : int
        Pairs where only method A succeeded, ``>= 0``.
    b_only : int
        Pairs where only method B succeeded, ``>= 0``.

    Returns
    -------
    float
        The p-value in ``[0, 1]``; 1.0 when there are no discordant pairs. Computed by
        :func:`scipy.stats.binomtest` (two-sided, ``p = 0.5``).

    Raises
    ------
    TypeError
        If either count is not an integer.
    ValueError
        If either count is negative.

    Examples
    --------
    >>> mcnemar_exact(0, 0)
    1.0
    >>> mcnemar_exact(1, 9)
    0.021484375
    >>> mcnemar_exact(9, 1) == mcnemar_exact(1, 9)
    True
    """
    a_only = _as_count(a_only, "a_only")
    b_only = _as_count(b_only, "b_only")
    if a_only < 0:
        raise ValueError(f"a_only must be non-negative, got {a_only}")
    if b_only < 0:
        raise ValueError(f"b_only must be non-negative, got {b_only}")
    n = a_only + b_only
    m = min(a_only, b_only)
    if 2 * m == n:
        # Covers n == 0 and ties, where the doubled tail is at least 1.
        return 1.0
    return min(1.0, float(_scipy_stats.binomtest(m, n, 0.5).pvalue))


def _as_flag_vector(values: Sequence[bool], name: str) -> np.ndarray:
    array = np.asarray(values)
    if array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {array.shape}")
    return array.astype(bool)


def paired_counts(a: Sequence[bool], b: Sequence[bool]) -> dict[str, int]:
    """Tabulate paired success flags of two methods run on the same trials.

    Parameters
    ----------
    a : sequence of bool
        Success flag of method A per trial.
    b : sequence of bool
        Success flag of method B on the same trials, in the same order.

    Returns
    -------
    dict
        ``{"both": ..., "a_only": ..., "b_only": ..., "neither": ...}`` as ints summing to
        ``len(a)``.

    Raises
    ------
    ValueError
        If ``a`` and ``b`` differ in length or are not one-dimensional.

    Examples
    --------
    >>> paired_counts([True, True, False, False], [True, False, True, False])
    {'both': 1, 'a_only': 1, 'b_only': 1, 'neither': 1}
    >>> c = paired_counts([True] * 5 + [False], [True] * 2 + [False] * 4)
    >>> mcnemar_exact(c["a_only"], c["b_only"])
    0.25
    """
    flags_a = _as_flag_vector(a, "a")
    flags_b = _as_flag_vector(b, "b")
    if flags_a.shape != flags_b.shape:
        raise ValueError(
            f"a and b must have equal lengths, got {flags_a.shape[0]} and {flags_b.shape[0]}"
        )
    both = int(np.count_nonzero(flags_a & flags_b))
    a_only = int(np.count_nonzero(flags_a & ~flags_b))
    b_only = int(np.count_nonzero(~flags_a & flags_b))
    neither = int(flags_a.shape[0]) - both - a_only - b_only
    return {"both": both, "a_only": a_only, "b_only": b_only, "neither": neither}


def _as_finite_vector(values: ArrayLike) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"values must be one-dimensional, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError("values must be finite (no NaN or infinity)")
    return array


def bootstrap_mean_ci(
    values: ArrayLike,
    *,
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int | None = 0,
) -> tuple[float, float]:
    """Return a percentile bootstrap confidence interval for the mean.

    The interval of :func:`scipy.stats.bootstrap` with ``method="percentile"``, bit for bit:
    the same resamples of ``len(values)`` values with replacement
    (:func:`resampled_means`), the same quantiles of their means. The result depends only
    on the data, ``confidence``, ``resamples`` and ``seed``; for an integer seed it is kept
    and the resample indices are kept for the next sample of the same size.

    Parameters
    ----------
    values : array_like
        One-dimensional finite sample.
    confidence : float, optional
        Confidence level, strictly between 0 and 1 (default 0.95).
    resamples : int, optional
        Number of bootstrap resamples, ``>= 1`` (default 2000).
    seed : int or None, optional
        Seed for ``numpy.random.default_rng``; None draws fresh entropy (default 0).

    Returns
    -------
    tuple of float
        ``(low, high)``, the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2`` quantiles
        of the resampled means; ``(nan, nan)`` for an empty sample and ``(v, v)`` for a
        single value ``v``.

    Raises
    ------
    TypeError
        If ``resamples`` is not an integer.
    ValueError
        If ``values`` is not one-dimensional or not finite, ``confidence`` lies outside
        (0, 1) or ``resamples < 1``.

    Examples
    --------
    >>> low, high = bootstrap_mean_ci([1.0, 2.0, 3.0, 4.0, 5.0], seed=1)
    >>> bool(low < 3.0 < high)
    True
    >>> bootstrap_mean_ci([1.0, 2.0, 3.0], seed=7) == bootstrap_mean_ci([1.0, 2.0, 3.0], seed=7)
    True
    >>> bootstrap_mean_ci([4.5])
    (4.5, 4.5)
    """
    sample = _as_finite_vector(values)
    confidence = _check_confidence(confidence)
    resamples = _as_count(resamples, "resamples")
    if resamples < 1:
        raise ValueError(f"resamples must be at least 1, got {resamples}")
    n = sample.shape[0]
    if n == 0:
        return math.nan, math.nan
    if n == 1:
        v = float(sample[0])
        return v, v

    if not _HAS_QUANTILE:
        return _scipy_bootstrap_ci(sample, confidence, resamples, seed)
    key = (n, hashlib.blake2b(sample.tobytes(), digest_size=20).digest(), confidence,
           resamples, seed)
    if isinstance(seed, int) and key in _INTERVALS:
        return _INTERVALS[key]
    means = resampled_means(sample, resamples, seed)
    alpha = np.asarray((1 - confidence) / 2, dtype=means.dtype)
    ci = _scipy_stats.quantile(means, np.stack((alpha, 1 - alpha), axis=-1), axis=-1)
    interval = float(ci[..., 0]), float(ci[..., 1])
    if isinstance(seed, int):
        if len(_INTERVALS) >= _INTERVALS_KEPT:
            _INTERVALS.clear()
        _INTERVALS[key] = interval
    return interval


def _scipy_bootstrap_ci(sample: np.ndarray, confidence: float, resamples: int,
                        seed: int | None) -> tuple[float, float]:
    """The percentile interval of :func:`scipy.stats.bootstrap` itself."""
    with warnings.catch_warnings():
        # scipy also computes the resampled means' standard deviation, which warns for a
        # single resample; the percentile interval itself is well defined then.
        warnings.simplefilter("ignore", RuntimeWarning)
        result = _scipy_stats.bootstrap(
            (sample,), np.mean, n_resamples=resamples,
            batch=max(1, _BOOTSTRAP_CHUNK_ELEMENTS // sample.shape[0]), vectorized=True,
            confidence_level=confidence, method="percentile",
            **{_BOOTSTRAP_RNG_KEYWORD: np.random.default_rng(seed)},
        )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def resampled_means(sample: np.ndarray, resamples: int, seed: int | None) -> np.ndarray:
    """The means of ``resamples`` bootstrap resamples of ``sample``, those that
    :func:`scipy.stats.bootstrap` draws from ``numpy.random.default_rng(seed)`` (its
    batches of ``integers(0, n, (rows, n))`` indices, one after the other), each the
    ``numpy.mean`` of its values: its ``bootstrap_distribution``, bit for bit. The indices
    depend only on ``n``, ``resamples`` and ``seed``, so for an integer seed they are kept
    for the next sample of the same size (within :data:`_INDICES_KEPT_BYTES`)."""
    n = sample.shape[0]
    kept = _kept_indices(n, resamples, seed)
    batches = [kept] if kept is not None else _index_batches(n, resamples, seed)
    return np.concatenate([_means(sample, indices) for indices in batches])


def _means(sample: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """``numpy.mean(sample[indices], axis=-1)``, by :func:`row_means` where it is numpy's."""
    if agrees_with_numpy():  # the same means, without gathering the resamples
        return row_means(sample, indices)
    rows = max(1, _BOOTSTRAP_CHUNK_ELEMENTS // indices.shape[1])
    return np.concatenate([np.mean(sample[indices[k:k + rows]], axis=-1)
                           for k in range(0, indices.shape[0], rows)])


def _index_batches(n: int, resamples: int, seed: int | None):
    """scipy's batches of bootstrap indices drawn from ``default_rng(seed)``, in order."""
    rng = np.random.default_rng(seed)
    rows = max(1, _BOOTSTRAP_CHUNK_ELEMENTS // n)
    for k in range(0, resamples, rows):
        yield rng.integers(0, n, (min(rows, resamples - k), n))


def _kept_indices(n: int, resamples: int, seed: int | None) -> np.ndarray | None:
    """The (resamples, n) indices of :func:`_index_batches` in the smallest unsigned type
    that holds them, kept (least recently used out first); None for a seed that is not an
    integer or a matrix too large to keep."""
    key = (n, resamples, seed)
    if key in _INDICES:
        _INDICES.move_to_end(key)
        return _INDICES[key]
    dtype = np.min_scalar_type(max(n - 1, 0))
    if not isinstance(seed, int) or resamples * n * dtype.itemsize > _INDICES_KEPT_BYTES:
        return None
    indices = np.empty((resamples, n), dtype=dtype)
    k = 0
    for batch in _index_batches(n, resamples, seed):
        indices[k:k + batch.shape[0]] = batch
        k += batch.shape[0]
    indices.flags.writeable = False  # shared by every sample of this size
    _INDICES[key] = indices
    while sum(a.nbytes for a in _INDICES.values()) > _INDICES_KEPT_BYTES:
        _INDICES.popitem(last=False)
    return indices


#: Bootstrap index matrices kept for the next sample of the same size, and their bound.
_INDICES: OrderedDict[tuple[int, int, int | None], np.ndarray] = OrderedDict()
_INDICES_KEPT_BYTES = 128 * 2**20
#: Intervals already computed, by the sample's size and digest and the arguments (the
#: figures and the report ask for some of the same ones), and how many are kept.
_INTERVALS: dict[tuple, tuple[float, float]] = {}
_INTERVALS_KEPT = 4096


def median_ci(values: ArrayLike, confidence: float = 0.95) -> tuple[float, float, float]:
    """Return the sample median with a distribution-free confidence interval for it.

    The interval runs between two order statistics, x_(l) and x_(n + 1 - l) (1-based, in
    ascending order), with ``l`` the largest index whose binomial(n, 1/2) tail
    P(B <= l - 1) is at most (1 - confidence) / 2: it holds the population median with
    probability at least ``confidence`` whatever the distribution (no resampling, no seed).
    Too few values for that (n < 6 at 95%) give the whole sample's range.

    Returns
    -------
    tuple of float
        ``(median, low, high)``; ``(nan, nan, nan)`` for an empty sample.

    Raises
    ------
    ValueError
        If ``values`` is not one-dimensional or not finite, or ``confidence`` lies outside
        (0, 1).

    Examples
    --------
    >>> median_ci(range(1, 101))
    (50.5, 40.0, 61.0)
    >>> median_ci([3.0, 1.0, 2.0])
    (2.0, 1.0, 3.0)
    """
    sample = np.sort(_as_finite_vector(values))
    confidence = _check_confidence(confidence)
    n = sample.shape[0]
    if n == 0:
        return math.nan, math.nan, math.nan
    tail = (1.0 - confidence) / 2.0
    # l - 1 = the largest k with P(B <= k) <= tail; l = 0 when even P(B = 0) exceeds it
    k = int(_scipy_stats.binom.ppf(tail, n, 0.5))
    if _scipy_stats.binom.cdf(k, n, 0.5) > tail:
        k -= 1
    low_i = max(k, 0)  # 0-based index of x_(l), l = k + 1
    high_i = n - 1 - low_i
    return float(np.median(sample)), float(sample[low_i]), float(sample[high_i])


def mean_std(values: ArrayLike) -> tuple[float, float]:
    """Return the mean and the sample standard deviation (``ddof=1``).

    Parameters
    ----------
    values : array_like
        One-dimensional finite sample.

    Returns
    -------
    tuple of float
        ``(mean, std)``; ``std`` is 0.0 for a single value and both are nan when empty.

    Raises
    ------
    ValueError
        If ``values`` is not one-dimensional or not finite.

    Examples
    --------
    >>> mean_std([2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0])
    (5.0, 2.138089935299395)
    >>> mean_std([3.0])
    (3.0, 0.0)
    >>> mean_std([])
    (nan, nan)
    """
    sample = _as_finite_vector(values)
    if sample.shape[0] == 0:
        return math.nan, math.nan
    mean = float(np.mean(sample))
    if sample.shape[0] == 1:
        return mean, 0.0
    return mean, float(np.std(sample, ddof=1))


def paired_difference_ci(
    both: int, a_only: int, b_only: int, neither: int, confidence: float = 0.95
) -> tuple[float, float, float]:
    """Return the difference of two paired success rates with Newcombe's hybrid score interval.

    For ``n`` paired trials, the difference is ``p_a - p_b = (a_only - b_only) / n``. The
    interval is method 10 of R. G. Newcombe, "Improved confidence intervals for the
    difference between binomial proportions based on paired data", Statistics in Medicine
    17 (1998) 2635-2650: Wilson intervals ``(l_a, u_a)`` and ``(l_b, u_b)`` of the two
    marginal rates, combined with the correlation ``phi`` of the paired outcomes,

    ``low  = d - sqrt((p_a - l_a)^2 - 2 phi (p_a - l_a)(u_b - p_b) + (u_b - p_b)^2)``,
    ``high = d + sqrt((u_a - p_a)^2 - 2 phi (u_a - p_a)(p_b - l_b) + (p_b - l_b)^2)``,

    with ``phi = (both * neither - a_only * b_only) / sqrt((both + a_only)(b_only + neither)
    (both + b_only)(a_only + neither))``, taken as 0 when a margin is empty (no continuity
    correction).

    Parameters
    ----------
    both, a_only, b_only, neither : int
        The paired table: trials where both, only A, only B, neither succeeded.
    confidence : float, optional
        Confidence level, strictly between 0 and 1 (default 0.95).

    Returns
    -------
    tuple of float
        ``(difference, low, high)``, within ``[-1, 1]``; ``(nan, -1.0, 1.0)`` without trials.

    Examples
    --------
    >>> d, lo, hi = paired_difference_ci(36, 12, 2, 0)
    >>> round(d, 4), round(lo, 4), round(hi, 4)
    (0.2, 0.0569, 0.3404)
    >>> paired_difference_ci(5, 0, 0, 5)[0]
    0.0
    """
    cells = [_as_count(v, name) for v, name in ((both, "both"), (a_only, "a_only"),
                                                  (b_only, "b_only"), (neither, "neither"))]
    if min(cells) < 0:
        raise ValueError(f"paired counts must be non-negative, got {cells}")
    confidence = _check_confidence(confidence)
    e, f, g, h = cells
    n = e + f + g + h
    if n == 0:
        return math.nan, -1.0, 1.0
    pa, pb = (e + f) / n, (e + g) / n
    la, ua = wilson_interval(e + f, n, confidence)
    lb, ub = wilson_interval(e + g, n, confidence)
    denom = (e + f) * (g + h) * (e + g) * (f + h)
    phi = 0.0 if denom == 0 else (e * h - f * g) / math.sqrt(denom)
    d = (f - g) / n
    dl = (pa - la) ** 2 - 2.0 * phi * (pa - la) * (ub - pb) + (ub - pb) ** 2
    du = (ua - pa) ** 2 - 2.0 * phi * (ua - pa) * (pb - lb) + (pb - lb) ** 2
    low = max(-1.0, d - math.sqrt(max(dl, 0.0)))
    high = min(1.0, d + math.sqrt(max(du, 0.0)))
    return d, low, high


def stratified_mcnemar(strata: Sequence[tuple[int, int]]) -> float:
    """Return the two-sided exact p-value of paired outcomes pooled over strata.

    Each stratum (a replication stream, a map...) gives its discordant counts
    ``(a_only, b_only)``. Conditionally on the discordant totals, under the null that in
    every stratum a discordant pair favours either method with probability 1/2 (a common
    odds ratio of 1, as in the Mantel-Haenszel test), the number favouring A is
    Binomial(sum of discordant pairs, 1/2): the exact McNemar test on the summed counts.
    This is the exact counterpart of the Cochran-Mantel-Haenszel test for matched pairs.

    Examples
    --------
    >>> stratified_mcnemar([(1, 9)]) == mcnemar_exact(1, 9)
    True
    >>> stratified_mcnemar([(3, 1), (4, 2)]) == mcnemar_exact(7, 3)
    True
    """
    a = sum(_as_count(x, "a_only") for x, _ in strata)
    b = sum(_as_count(y, "b_only") for _, y in strata)
    return mcnemar_exact(a, b)


def stream_spread(per_stream: Sequence[dict], alpha: float = 0.05) -> dict:
    """Return how a paired effect varies across replication streams.

    ``per_stream`` holds one paired table per stream, as dicts with ``n``, ``a_only`` and
    ``b_only`` (and optionally ``p_value``; the exact McNemar p is computed otherwise). The
    result has the streams' differences ``(a_only - b_only) / n`` (``diffs``), their
    ``mean``, sample ``sd`` (ddof 1; 0 for one stream), ``min`` and ``max``, the number of
    streams whose difference has the sign of the pooled one (``agree``; a zero difference
    agrees with nothing), the number with p < ``alpha`` in that direction
    (``significant``), and ``streams``.

    Examples
    --------
    >>> s = stream_spread([{"n": 10, "a_only": 3, "b_only": 1}, {"n": 10, "a_only": 1, "b_only": 2}])
    >>> s["streams"], s["diffs"], s["agree"], round(s["mean"], 3)
    (2, [0.2, -0.1], 1, 0.05)
    """
    diffs, pvals = [], []
    for t in per_stream:
        n = _as_count(t["n"], "n")
        diffs.append((t["a_only"] - t["b_only"]) / n if n else math.nan)
        p = t.get("p_value")
        pvals.append(mcnemar_exact(t["a_only"], t["b_only"]) if p is None else p)
    total_a = sum(t["a_only"] for t in per_stream)
    total_b = sum(t["b_only"] for t in per_stream)
    sign = (total_a > total_b) - (total_a < total_b)
    finite = [d for d in diffs if not math.isnan(d)]
    mean, sd = mean_std(finite) if finite else (math.nan, math.nan)
    agree = sum(1 for d in finite if sign != 0 and d * sign > 0)
    significant = sum(1 for d, p in zip(diffs, pvals) if sign != 0 and d * sign > 0 and p < alpha)
    return {"streams": len(per_stream), "diffs": diffs, "p_values": pvals, "mean": mean,
            "sd": sd, "min": min(finite) if finite else math.nan,
            "max": max(finite) if finite else math.nan, "agree": agree,
            "significant": significant, "sign": sign}


def independent_difference_ci(
    k1: int, n1: int, k2: int, n2: int, confidence: float = 0.95
) -> tuple[float, float, float]:
    """Return ``k1/n1 - k2/n2`` of two independent samples with Newcombe's square-and-add
    Wilson interval (method 10 of Newcombe, Statistics in Medicine 17 (1998) 873-890).

    Used to ask whether a rate the paper measured on its own trials is compatible with ours,
    both being samples.

    Examples
    --------
    >>> d, lo, hi = independent_difference_ci(56, 70, 48, 80)
    >>> round(d, 4), round(lo, 4), round(hi, 4)
    (0.2, 0.0524, 0.3339)
    """
    d = k1 / n1 - k2 / n2
    l1, u1 = wilson_interval(k1, n1, confidence)
    l2, u2 = wilson_interval(k2, n2, confidence)
    p1, p2 = k1 / n1, k2 / n2
    low = d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)
    high = d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)
    return d, max(-1.0, low), min(1.0, high)
