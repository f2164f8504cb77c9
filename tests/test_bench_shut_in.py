"""The README's shut-in benchmark block is the committed run, rendered."""

from __future__ import annotations

import json

import pytest

from conftest import bench_module, committed_run


@pytest.fixture(scope="module")
def bench():
    return bench_module("bench_shut_in")


def test_readme_block_is_the_committed_run(bench):
    report, found = committed_run(bench)
    assert found == bench.markdown(report).rstrip("\n"), (
        "the README's shut-in benchmark differs from benchmarks/results/shut_in.json: run "
        "`python benchmarks/bench_shut_in.py --readme benchmarks/results/shut_in.json README.md`")


def test_the_committed_run_is_a_full_one(bench):
    report = json.loads(bench.RESULTS.read_text(encoding="utf-8"))
    assert report["quick"] is False
    assert [r["map"] for r in report["plans"]] == ["15x15", "64x64"]
    assert report["growth"]["sizes"] == [64, 128, 256, 512]
