"""The paired difference interval (Newcombe's method 10), the pooled test and the stream spread,
each against an independent computation."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from statsmodels.stats.proportion import confint_proportions_2indep, proportion_confint

from srah_ompl.analysis.stats import (
    independent_difference_ci,
    mcnemar_exact,
    paired_difference_ci,
    stratified_mcnemar,
    stream_spread,
)

TABLES = [(36, 12, 2, 0), (263, 15, 3, 19), (1000, 216, 156, 628), (5, 0, 0, 5),
          (0, 3, 0, 7), (10, 0, 0, 0), (0, 0, 0, 10), (100, 40, 10, 0), (7, 1, 9, 3)]


def newcombe_via_statsmodels(e, f, g, h):
    """Method 10 from its published formula, with statsmodels' Wilson intervals."""
    n = e + f + g + h
    p1, p2 = (e + f) / n, (e + g) / n
    l1, u1 = proportion_confint(e + f, n, alpha=0.05, method="wilson")
    l2, u2 = proportion_confint(e + g, n, alpha=0.05, method="wilson")
    a = (e + f) * (g + h) * (e + g) * (f + h)
    phi = (e * h - f * g) / math.sqrt(a) if a else 0.0
    d = p1 - p2
    lo = d - math.sqrt(max(0.0, (p1 - l1) ** 2 - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) ** 2))
    hi = d + math.sqrt(max(0.0, (u1 - p1) ** 2 - 2 * phi * (u1 - p1) * (p2 - l2) + (p2 - l2) ** 2))
    return d, max(-1.0, lo), min(1.0, hi)


@pytest.mark.parametrize("table", TABLES)
def test_matches_the_formula_with_statsmodels_wilson_limits(table):
    ours = paired_difference_ci(*table)
    ref = newcombe_via_statsmodels(*table)
    assert ours == pytest.approx(ref, abs=1e-9)
    d, lo, hi = ours
    assert -1.0 <= lo <= d <= hi <= 1.0


def tango_by_brute_force(e, f, g, h, z=1.959963984540054, step=1e-4, window=(-1.0, 1.0)):
    """Tango's score interval, inverted on a grid of differences in ``window`` with the
    restricted maximum likelihood found numerically (no closed form)."""
    n = e + f + g + h
    inside = []
    for d0 in np.arange(max(-1.0, window[0]) + step, min(1.0, window[1]), step):
        lo, hi = max(0.0, -d0), (1 - d0) / 2
        if hi - lo < 1e-12:
            continue

        def nll(p21):
            p12 = p21 + d0
            rest = 1 - p12 - p21
            return -sum(k * math.log(max(p, 1e-300)) for k, p in ((f, p12), (g, p21), (e + h, rest)))

        p21 = minimize_scalar(nll, bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-12}).x
        var = n * (2 * p21 + d0 - d0 * d0)
        if var <= 0:
            continue
        if abs(f - g - n * d0) / math.sqrt(var) <= z:
            inside.append(d0)
    return min(inside), max(inside)


@pytest.mark.parametrize("table", [(1000, 216, 156, 628), (9000, 1850, 1490, 7660)])
def test_agrees_with_tangos_score_interval_on_large_tables(table):
    """The two intervals differ in small samples but converge; on our table sizes they agree
    to a few hundredths of a percentage point."""
    _, lo, hi = paired_difference_ci(*table)
    t_lo, t_hi = tango_by_brute_force(*table, step=2e-5, window=(lo - 0.01, hi + 0.01))
    assert lo - 0.01 + 2e-5 < t_lo and t_hi < hi + 0.01 - 2e-5  # the window held it
    assert lo == pytest.approx(t_lo, abs=5e-4)
    assert hi == pytest.approx(t_hi, abs=5e-4)


def test_coverage_is_near_nominal():
    rng = np.random.default_rng(1)
    probs = [0.45, 0.12, 0.08, 0.35]  # both, a only, b only, neither
    true = probs[1] - probs[2]
    covered = 0
    sims = 2000
    for counts in rng.multinomial(200, probs, size=sims):
        _, lo, hi = paired_difference_ci(*map(int, counts))
        covered += lo <= true <= hi
    assert 0.93 <= covered / sims <= 0.97


def test_stratified_test_sums_discordant_pairs():
    strata = [(20, 12), (18, 15), (25, 11)]
    assert stratified_mcnemar(strata) == mcnemar_exact(63, 38)


def test_stream_spread_by_hand():
    per = [{"n": 100, "a_only": 12, "b_only": 4}, {"n": 100, "a_only": 5, "b_only": 6},
           {"n": 100, "a_only": 30, "b_only": 10}]
    s = stream_spread(per)
    diffs = [0.08, -0.01, 0.20]
    assert s["diffs"] == pytest.approx(diffs)
    assert s["mean"] == pytest.approx(np.mean(diffs))
    assert s["sd"] == pytest.approx(np.std(diffs, ddof=1))
    assert (s["min"], s["max"]) == pytest.approx((-0.01, 0.20))
    assert s["agree"] == 2
    assert s["significant"] == sum(mcnemar_exact(t["a_only"], t["b_only"]) < 0.05
                                   for t in per if t["a_only"] > t["b_only"])
    assert s["sign"] == 1


@pytest.mark.parametrize("k1, n1, k2, n2", [(56, 70, 48, 80), (11880, 20000, 124, 200),
                                            (1420, 20000, 8, 200), (0, 10, 0, 20), (9, 10, 1, 10)])
def test_independent_difference_matches_statsmodels(k1, n1, k2, n2):
    d, lo, hi = independent_difference_ci(k1, n1, k2, n2)
    ref = confint_proportions_2indep(k1, n1, k2, n2, method="newcomb", compare="diff")
    assert d == pytest.approx(k1 / n1 - k2 / n2)
    assert (lo, hi) == pytest.approx(ref, abs=1e-9)
