"""The README's D* Lite block is the committed run of benchmarks/bench_dstar_trials.py,
rendered; the crossing of the ratio through 1 is interpolated as documented."""

from __future__ import annotations

import json
import math

import pytest
from conftest import bench_module, committed_run


@pytest.fixture(scope="module")
def bench():
    return bench_module("bench_dstar_trials")


def test_readme_block_is_the_committed_run(bench):
    report, found = committed_run(bench)
    assert found == bench.readme_block(report)


def test_committed_ratios_are_the_committed_totals(bench):
    report = json.loads(bench.RESULTS.read_text(encoding="utf-8"))
    for row in report["rows"]:
        t = row["per_trial"]
        assert row["ratio"] == pytest.approx(t["dstar-lite"]["plan_ms"] / t["astar"]["plan_ms"])


def test_crossings_interpolate_where_the_ratio_passes_one(bench):
    assert bench.crossings([0.0, 0.1, 0.2], [2.0, 1.5, 0.5]) == [[pytest.approx(0.15), "pays"]]
    assert bench.crossings([0.0, 0.1], [0.5, 1.5]) == [[pytest.approx(0.05), "stops"]]
    assert bench.crossings([1.0, 2.0], [3.0, 2.0]) == []
    (x, d), = bench.crossings([16, 64], [2.0, 0.0], log=True)
    assert x == pytest.approx(math.sqrt(16 * 64)) and d == "pays"
