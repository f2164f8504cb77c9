"""benchmarks/timing.py, the benchmarks' one timing helper: warm-up, rounds, alternation."""

from __future__ import annotations


from conftest import bench_module

timing = bench_module("timing")


def test_one_untimed_warm_up_round_then_alternated_timed_rounds():
    order = []
    out = timing.samples([lambda: order.append("a"), lambda: order.append("b")], repeat=3)
    assert order == ["a", "b"] * 4  # warm-up + 3 rounds, the calls alternating
    assert [len(times) for times in out] == [3, 3] and all(t >= 0 for ts in out for t in ts)


def test_a_spent_budget_leaves_one_round_and_medians_are_per_call():
    order = []
    (median,) = timing.medians([lambda: order.append("a")], repeat=50, budget=0.0)
    assert order == ["a", "a"] and median >= 0
    assert timing.median_s(lambda: None, repeat=5) >= 0


def test_fmt_names_the_unit_that_suits_the_seconds():
    assert [timing.fmt(s) for s in (12.34e-6, 4.567e-3, 7.891, 0.999e-3)] == [
        "12.3 us", "4.57 ms", "7.89 s", "999.0 us"]
