"""The README's engine block is the committed run of benchmarks/bench_engine.py, rendered."""

from __future__ import annotations

import json

import pytest
from conftest import bench_module, committed_run


@pytest.fixture(scope="module")
def bench():
    return bench_module("bench_engine")


def test_readme_block_is_the_committed_run(bench):
    report, found = committed_run(bench)
    assert found == bench.readme_block(report)


def test_committed_overheads_are_trial_minus_planning(bench):
    report = json.loads(bench.RESULTS.read_text(encoding="utf-8"))
    for r in report["engine"].values():
        for key in ("reference", "compiled"):
            e = r[key]
            assert e["overhead_cpu_us"] == pytest.approx(e["trial_cpu_us"] - e["plan_cpu_us"])
        assert r["speedup"] == pytest.approx(r["reference"]["trial_cpu_us"]
                                              / r["compiled"]["trial_cpu_us"])
