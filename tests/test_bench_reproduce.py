"""The README's reproduce block is the committed run of benchmarks/bench_reproduce.py."""

from __future__ import annotations

import statistics

import pytest
from conftest import bench_module, committed_run


@pytest.fixture(scope="module")
def bench():
    return bench_module("bench_reproduce")


def test_readme_block_is_the_committed_run(bench):
    report, found = committed_run(bench)
    assert found == bench.readme_block(report), (
        "stale: python benchmarks/bench_reproduce.py --readme benchmarks/results/reproduce.json "
        "README.md")


def test_the_verdict_is_the_median_run_against_the_target(bench):
    runs = [{"wall_s": w, "cpu_s": 2 * w, "peak_mb": 500.0, "load": 1.0} for w in (70, 50, 55)]
    again = {"wall_s": 10.0, "cpu_s": 20.0, "peak_mb": 500.0, "load": 1.0}
    report = {"machine": "m", "target_s": 60.0, "runs": runs, "reuse": again}
    assert statistics.median(r["wall_s"] for r in runs) == 55
    assert "median 55.0 s wall (target <= 60 s on 2 cores: met)" in bench.readme_block(report)
    runs[1]["wall_s"] = 65.0
    assert "median 65.0 s wall (target <= 60 s on 2 cores: not met)" in bench.readme_block(report)
