"""Tests for srah_ompl.analysis.stats.

The module computes with scipy; the oracle here is statsmodels, an independent
implementation of the Wilson interval and the exact McNemar test.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from statsmodels.stats.contingency_tables import mcnemar as statsmodels_mcnemar
from statsmodels.stats.proportion import proportion_confint

from srah_ompl.analysis import stats
from srah_ompl.analysis.stats import (
    bootstrap_mean_ci,
    mcnemar_exact,
    mean_std,
    paired_counts,
    wilson_interval,
)

CONFIDENCES = [0.5, 0.8, 0.9, 0.95, 0.99, 0.999]


def test_doctests_run() -> None:
    result = doctest.testmod(stats)
    assert result.attempted > 0
    assert result.failed == 0


# --- Wilson interval -------------------------------------------------------------------


@st.composite
def counts(draw: st.DrawFn, max_n: int = 1_000_000) -> tuple[int, int]:
    n = draw(st.integers(min_value=1, max_value=max_n))
    k = draw(st.integers(min_value=0, max_value=n))
    return k, n


@settings(max_examples=300, deadline=None)
@given(
    counts(),
    st.one_of(st.sampled_from(CONFIDENCES), st.floats(min_value=0.01, max_value=0.9999)),
)
def test_wilson_matches_statsmodels(kn: tuple[int, int], confidence: float) -> None:
    k, n = kn
    ref_low, ref_high = proportion_confint(k, n, alpha=1.0 - confidence, method="wilson")
    low, high = wilson_interval(k, n, confidence)
    assert low == pytest.approx(ref_low, abs=1e-9)
    assert high == pytest.approx(ref_high, abs=1e-9)


@pytest.mark.parametrize("confidence", CONFIDENCES)
@pytest.mark.parametrize("k,n", [(0, 1), (1, 1), (0, 10), (10, 10), (3, 7), (50, 100), (1, 5000)])
def test_wilson_matches_statsmodels_fixed_cases(k: int, n: int, confidence: float) -> None:
    ref_low, ref_high = proportion_confint(k, n, alpha=1.0 - confidence, method="wilson")
    low, high = wilson_interval(k, n, confidence)
    assert low == pytest.approx(ref_low, abs=1e-9)
    assert high == pytest.approx(ref_high, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(counts(max_n=10_000), st.sampled_from(CONFIDENCES))
def test_wilson_properties(kn: tuple[int, int], confidence: float) -> None:
    k, n = kn
    low, high = wilson_interval(k, n, confidence)
    assert 0.0 <= low <= k / n <= high <= 1.0
    mirror_low, mirror_high = wilson_interval(n - k, n, confidence)
    assert low == pytest.approx(1.0 - mirror_high, abs=1e-12)
    assert high == pytest.approx(1.0 - mirror_low, abs=1e-12)
    wider_low, wider_high = wilson_interval(k, n, 0.5 + 0.5 * confidence)
    assert wider_low <= low + 1e-15 and high <= wider_high + 1e-15


def test_wilson_edges() -> None:
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert wilson_interval(0, 0, confidence=0.5) == (0.0, 1.0)
    assert wilson_interval(0, 25)[0] == 0.0
    assert wilson_interval(25, 25)[1] == 1.0
    assert wilson_interval(np.int64(3), np.int64(9)) == wilson_interval(3, 9)


@pytest.mark.parametrize(
    "args,name",
    [
        ((-1, 10), "successes"),
        ((11, 10), "successes"),
        ((1, 0), "successes"),
        ((0, -1), "n"),
        ((1, 10, 0.0), "confidence"),
        ((1, 10, 1.0), "confidence"),
        ((1, 10, 1.5), "confidence"),
        ((1, 10, math.nan), "confidence"),
    ],
)
def test_wilson_rejects_invalid(args: tuple, name: str) -> None:
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        wilson_interval(*args)


def test_wilson_rejects_non_integer_counts() -> None:
    with pytest.raises(TypeError, match="successes"):
        wilson_interval(2.5, 10)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="^n "):
        wilson_interval(2, 10.0)  # type: ignore[arg-type]


# --- McNemar ---------------------------------------------------------------------------


def _statsmodels_mcnemar(a_only: int, b_only: int) -> float:
    # The table's diagonal (both / neither succeeded) does not enter the exact test.
    return float(statsmodels_mcnemar([[0, a_only], [b_only, 0]], exact=True).pvalue)


def test_mcnemar_small_grid_matches_statsmodels() -> None:
    for a_only in range(41):
        for b_only in range(41):
            expected = _statsmodels_mcnemar(a_only, b_only)
            assert math.isclose(mcnemar_exact(a_only, b_only), expected, rel_tol=1e-9)


@settings(max_examples=300, deadline=None)
@given(st.integers(min_value=0, max_value=3000), st.integers(min_value=0, max_value=3000))
def test_mcnemar_matches_statsmodels(a_only: int, b_only: int) -> None:
    p = mcnemar_exact(a_only, b_only)
    assert math.isclose(p, _statsmodels_mcnemar(a_only, b_only), rel_tol=1e-9, abs_tol=1e-250)  # both underflow to 0 there
    assert p == mcnemar_exact(b_only, a_only)
    assert 0.0 <= p <= 1.0


@settings(max_examples=100, deadline=None)
@given(st.integers(min_value=1000, max_value=3000), st.integers(min_value=-80, max_value=80))
def test_mcnemar_near_balance_matches_statsmodels(n: int, offset: int) -> None:
    # Balanced tables give p-values of order one, where the plain grid above rarely lands.
    a_only = n // 2 + offset
    b_only = n - a_only
    assert math.isclose(mcnemar_exact(a_only, b_only), _statsmodels_mcnemar(a_only, b_only),
                        rel_tol=1e-9)


@pytest.mark.parametrize(
    "a_only,b_only,rel",
    [
        (24_800, 25_200, 1e-9),
        (24_990, 25_010, 1e-9),
        (30_000, 30_250, 1e-9),
        (99_800, 100_200, 1e-9),
        (99_999, 100_001, 1e-9),
    ],
)
def test_mcnemar_large_tables(a_only: int, b_only: int, rel: float) -> None:
    assert math.isclose(mcnemar_exact(a_only, b_only), _statsmodels_mcnemar(a_only, b_only),
                        rel_tol=rel)


def test_mcnemar_known_values() -> None:
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(7, 7) == 1.0
    assert mcnemar_exact(0, 1) == 1.0
    assert mcnemar_exact(0, 10) == 2.0 / 1024
    assert mcnemar_exact(1, 9) == 22.0 / 1024
    assert mcnemar_exact(np.int64(2), np.int64(8)) == mcnemar_exact(2, 8)


@pytest.mark.parametrize("args,name", [((-1, 3), "a_only"), ((3, -1), "b_only")])
def test_mcnemar_rejects_negative(args: tuple[int, int], name: str) -> None:
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        mcnemar_exact(*args)


def test_mcnemar_rejects_non_integer() -> None:
    with pytest.raises(TypeError, match="b_only"):
        mcnemar_exact(1, 2.0)  # type: ignore[arg-type]


# --- paired counts ---------------------------------------------------------------------


@given(st.lists(st.tuples(st.booleans(), st.booleans()), max_size=60))
def test_paired_counts_tabulates(pairs: list[tuple[bool, bool]]) -> None:
    a = [x for x, _ in pairs]
    b = [y for _, y in pairs]
    result = paired_counts(a, b)
    assert list(result) == ["both", "a_only", "b_only", "neither"]
    assert result["both"] == sum(x and y for x, y in pairs)
    assert result["a_only"] == sum(x and not y for x, y in pairs)
    assert result["b_only"] == sum(y and not x for x, y in pairs)
    assert result["neither"] == sum(not x and not y for x, y in pairs)
    assert all(type(v) is int for v in result.values())
    assert paired_counts(np.array(a, dtype=bool), np.array(b, dtype=bool)) == result


def test_paired_counts_rejects_unequal_lengths() -> None:
    with pytest.raises(ValueError, match=r"\ba and b\b"):
        paired_counts([True, False], [True])


def test_paired_counts_rejects_nested_input() -> None:
    with pytest.raises(ValueError, match=r"^b\b"):
        paired_counts([True, False], [[True], [False]])  # type: ignore[list-item]


# --- bootstrap -------------------------------------------------------------------------


def test_bootstrap_is_deterministic_per_seed() -> None:
    values = np.random.default_rng(123).normal(size=300)
    first = bootstrap_mean_ci(values, seed=5)
    assert bootstrap_mean_ci(values, seed=5) == first
    assert bootstrap_mean_ci(list(values), seed=5) == first
    assert bootstrap_mean_ci(values, seed=6) != first


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("kind", ["normal", "exponential", "bernoulli"])
def test_bootstrap_contains_the_mean(seed: int, kind: str) -> None:
    rng = np.random.default_rng(1000 + seed)
    values = {
        "normal": lambda: rng.normal(2.0, 3.0, size=80),
        "exponential": lambda: rng.exponential(1.5, size=80),
        "bernoulli": lambda: (rng.random(80) < 0.3).astype(float),
    }[kind]()
    low, high = bootstrap_mean_ci(values, seed=seed)
    assert values.min() <= low < values.mean() < high <= values.max()


def test_bootstrap_width_shrinks_like_inverse_sqrt_n() -> None:
    rng = np.random.default_rng(7)
    low_s, high_s = bootstrap_mean_ci(rng.normal(size=100), seed=1)
    low_l, high_l = bootstrap_mean_ci(rng.normal(size=10_000), seed=1)
    ratio = (high_s - low_s) / (high_l - low_l)
    assert 5.0 <= ratio <= 20.0


def test_bootstrap_width_grows_with_confidence() -> None:
    values = np.random.default_rng(8).normal(size=200)
    widths = [np.subtract(*bootstrap_mean_ci(values, confidence=c, seed=2)[::-1])
              for c in (0.5, 0.9, 0.99)]
    assert widths[0] < widths[1] < widths[2]


def test_bootstrap_coverage_is_near_nominal() -> None:
    rng = np.random.default_rng(2024)
    true_mean = 3.0
    covered = 0
    trials = 200
    for trial in range(trials):
        sample = rng.normal(true_mean, 2.0, size=50)
        low, high = bootstrap_mean_ci(sample, confidence=0.95, seed=trial)
        covered += low <= true_mean <= high
    assert 0.85 <= covered / trials <= 0.99


def test_bootstrap_edges() -> None:
    low, high = bootstrap_mean_ci([])
    assert math.isnan(low) and math.isnan(high)
    assert bootstrap_mean_ci([2.5]) == (2.5, 2.5)
    assert bootstrap_mean_ci(np.array([4.0])) == (4.0, 4.0)
    low, high = bootstrap_mean_ci([1.25] * 40)
    assert low == pytest.approx(1.25) and high == pytest.approx(1.25)
    low, high = bootstrap_mean_ci([0.0, 1.0], resamples=1)
    assert low == high


@pytest.mark.parametrize(
    "values,kwargs,name",
    [
        ([1.0, 2.0], {"confidence": 0.0}, "confidence"),
        ([1.0, 2.0], {"confidence": 1.0}, "confidence"),
        ([1.0, 2.0], {"resamples": 0}, "resamples"),
        ([[1.0, 2.0], [3.0, 4.0]], {}, "values"),
        ([1.0, math.nan], {}, "values"),
        ([1.0, math.inf], {}, "values"),
    ],
)
def test_bootstrap_rejects_invalid(values: list, kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        bootstrap_mean_ci(values, **kwargs)


def _scipy_bootstrap(values, confidence=0.95, resamples=2000, seed=0):
    """scipy.stats.bootstrap's percentile interval and resampled means (the oracle)."""
    import warnings

    from scipy.stats import bootstrap

    sample = np.asarray(values, dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = bootstrap((sample,), np.mean, n_resamples=resamples,
                        batch=max(1, 1_000_000 // len(sample)), vectorized=True,
                        confidence_level=confidence, method="percentile",
                        rng=np.random.default_rng(seed))
    ci = res.confidence_interval
    return (float(ci.low), float(ci.high)), res.bootstrap_distribution


@pytest.mark.parametrize("n,kind,confidence,resamples,seed", [
    (2, "normal", 0.95, 2000, 0), (7, "integers", 0.9, 7, 3), (129, "exponential", 0.5, 999, 0),
    (501, "bernoulli", 0.95, 2000, 12345), (1999, "normal", 0.99, 2000, 0),
    (2000, "integers", 0.95, 3001, 1), (2000, "normal", 0.95, 2000, 1),
])
def test_bootstrap_is_scipys_bit_for_bit(n, kind, confidence, resamples, seed) -> None:
    rng = np.random.default_rng(n)
    values = {"normal": lambda: rng.normal(5.0, 100.0, n),
              "integers": lambda: rng.integers(0, 300, n).astype(float),
              "exponential": lambda: rng.exponential(2.0, n),
              "bernoulli": lambda: (rng.random(n) < 0.3).astype(float)}[kind]()
    expected, distribution = _scipy_bootstrap(values, confidence, resamples, seed)
    means = stats.resampled_means(values, resamples, seed)
    assert means.tobytes() == distribution.tobytes()
    assert bootstrap_mean_ci(values, confidence=confidence, resamples=resamples,
                             seed=seed) == expected
    # the kept indices serve another sample of the same size
    other = values[::-1] * 0.5 + 1.0
    assert bootstrap_mean_ci(other, confidence=confidence, resamples=resamples,
                             seed=seed) == _scipy_bootstrap(other, confidence, resamples, seed)[0]


def test_bootstrap_of_a_sample_too_large_to_keep_its_indices(monkeypatch) -> None:
    monkeypatch.setattr(stats, "_INDICES_KEPT_BYTES", 1000)
    values = np.random.default_rng(9).normal(size=1500)
    assert stats._kept_indices(1500, 2000, 0) is None
    assert bootstrap_mean_ci(values, seed=4) == _scipy_bootstrap(values, seed=4)[0]


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 700), st.integers(1, 40), st.integers(0, 2**32 - 1))
def test_row_means_are_numpys_means(n: int, rows: int, seed: int) -> None:
    from srah_ompl.analysis.resample_kernel import agrees_with_numpy, row_means

    rng = np.random.default_rng(seed)
    sample = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
    indices = rng.integers(0, n, (rows, n))
    expected = np.mean(sample[indices], axis=-1)
    assert agrees_with_numpy()
    assert row_means(sample, indices).tobytes() == expected.tobytes()
    assert row_means(sample, indices.astype(np.uint16)).tobytes() == expected.tobytes()


# --- mean and standard deviation -------------------------------------------------------


@given(st.lists(st.floats(min_value=-1e6, max_value=1e6), min_size=2, max_size=50))
def test_mean_std_matches_numpy(values: list[float]) -> None:
    mean, std = mean_std(values)
    assert mean == pytest.approx(np.mean(values), rel=1e-12, abs=1e-9)
    assert std == pytest.approx(np.std(values, ddof=1), rel=1e-12, abs=1e-9)


def test_mean_std_edges() -> None:
    assert mean_std([3.5]) == (3.5, 0.0)
    mean, std = mean_std([])
    assert math.isnan(mean) and math.isnan(std)
    assert all(type(v) is float for v in mean_std(np.arange(5)))


@pytest.mark.parametrize("values", [[[1.0], [2.0]], [1.0, math.nan]])
def test_mean_std_rejects_invalid(values: list) -> None:
    with pytest.raises(ValueError, match=r"^values\b"):
        mean_std(values)


def _median_ci_by_counting(values, confidence=0.95):
    """The order-statistic interval of the median from exact binomial sums (integers)."""
    xs = sorted(values)
    n = len(xs)
    tail = (1 - confidence) / 2
    below = 0  # sum of C(n, i) for i <= k
    k = -1
    for i in range(n + 1):
        below += math.comb(n, i)
        if below > tail * 2**n:
            break
        k = i
    i = max(k, 0)
    return float(np.median(xs)), float(xs[i]), float(xs[n - 1 - i])


@given(st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=300),
       st.sampled_from([0.8, 0.9, 0.95, 0.99]))
@settings(max_examples=150, deadline=None)
def test_median_ci_matches_the_binomial_order_statistics(values, confidence):
    assert stats.median_ci(values, confidence) == _median_ci_by_counting(values, confidence)


def test_median_ci_covers_the_median_at_least_as_often_as_it_says():
    rng = np.random.default_rng(3)
    hits = sum(lo <= math.log(2) <= hi for lo, hi in
               (stats.median_ci(rng.exponential(size=41))[1:] for _ in range(4000)))
    assert hits / 4000 >= 0.96  # exact coverage 1 - 2 P(B <= 13) = 0.9725; sd of 4,000: 0.0026


def test_median_ci_edges():
    assert all(math.isnan(v) for v in stats.median_ci([]))
    assert stats.median_ci([2.0]) == (2.0, 2.0, 2.0)
    with pytest.raises(ValueError, match="finite"):
        stats.median_ci([1.0, math.nan])


def test_bootstrap_without_scipy_quantile_is_scipys_own(monkeypatch) -> None:
    values = np.random.default_rng(11).exponential(3.0, 333)
    expected = _scipy_bootstrap(values, 0.9, 500, 2)[0]
    monkeypatch.setattr(stats, "_HAS_QUANTILE", False)  # scipy before 1.15
    assert bootstrap_mean_ci(values, confidence=0.9, resamples=500, seed=2) == expected
