"""The README's robot-scale block is the committed run of benchmarks/bench_robot_scale.py."""

from __future__ import annotations

import json

from conftest import bench_module, committed_run


def _bench():
    return bench_module("bench_robot_scale")


def test_readme_block_is_the_committed_run():
    bench = _bench()
    report, found = committed_run(bench)
    assert found == bench.readme_block(report).rstrip("\n"), (
        "the README's robot-scale block differs from benchmarks/results/robot_scale.json: run "
        "`python benchmarks/bench_robot_scale.py --readme benchmarks/results/robot_scale.json "
        "README.md`")


def test_the_committed_run_covers_both_maps_and_many_pairs():
    report = json.loads(_bench().RESULTS.read_text(encoding="utf-8"))
    assert {m["map"] for m in report["maps"]} == {"turtlebot3_world", "nav2_warehouse"}
    assert all(len(m["pairs"]) >= 20 for m in report["maps"])
