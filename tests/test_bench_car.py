"""The README's car block is the committed run of benchmarks/bench_car.py, rendered."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from conftest import bench_module, committed_run


@pytest.fixture(scope="module")
def bench():
    return bench_module("bench_car")


def test_readme_block_is_the_committed_run(bench):
    report, found = committed_run(bench)
    assert found == bench.readme_block(report)


def test_committed_ratios_are_medians_over_the_queries_both_solved(bench):
    report = json.loads(Path(bench.RESULTS).read_text(encoding="utf-8"))
    base = report["planners"][report["base"]]
    for r in report["planners"].values():
        pairs = [(j, b, t, bt) for j, b, t, bt in zip(r["J"], base["J"], r["ms"], base["ms"])
                 if j is not None and b is not None]
        if not pairs:
            assert math.isnan(r["J_ratio"])
            continue
        assert r["J_ratio"] == pytest.approx(float(sorted_median([j / b for j, b, _, _ in pairs])))
        assert r["time_ratio"] == pytest.approx(float(sorted_median([t / bt for _, _, t, bt in pairs])))


def test_simplify_never_raises_j_in_the_committed_run(bench):
    report = json.loads(Path(bench.RESULTS).read_text(encoding="utf-8"))
    for motion in ("dubins", "reeds-shepp"):
        raw = report["planners"][f"hybrid-astar-{motion}"]["J"]
        simple = report["planners"][f"hybrid-astar-{motion}-simplified"]["J"]
        assert all(s <= r + 1e-9 for r, s in zip(raw, simple) if r is not None)


def sorted_median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2
