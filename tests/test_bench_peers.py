"""The README's peer-benchmark block is the committed run, rendered; the summary's figures come
from the report."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from conftest import bench_module
from srah_ompl.analysis.readme import readme_block

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bench():
    return bench_module("bench_peers")


@pytest.fixture(scope="module")
def report(bench):
    return bench.load_report(bench.RESULTS)


def test_readme_block_is_the_committed_run(bench, report):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    found = readme_block(readme, bench.BLOCK)
    assert found is not None, "README.md lacks the <!-- results:peers --> markers"
    assert found == bench.readme_block(report).rstrip("\n"), (
        "the README's peer benchmark differs from benchmarks/results/peers.json: run "
        "`python benchmarks/bench_peers.py --readme benchmarks/results/peers.json README.md`")


def test_the_committed_run_is_a_full_one_that_checked_every_cost(report):
    assert report["quick"] is False
    assert {r["map"] for r in report["targets"]} >= {"64x64", "256x256", "512x512"}
    assert all(set(r["replans"]) == {1, 5, 20} for r in report["targets"])
    assert len(report["growth"]["sizes"]) == 5


def test_every_replan_cell_is_filled(bench, report):
    """Each target row shows its three replans (saved JSON keys k as strings)."""
    table = bench.markdown(report).split("D* Lite against our A*")[1].split("Growth")[0]
    rows = [line for line in table.splitlines()
            if line.startswith("| ") and not line.startswith("| map ")]
    assert len(rows) == len(report["targets"])
    assert all(line.count("x) |") == 3 for line in rows)


def _row(side, first, speedups):
    return {"map": side, "maps": 3, "connectivity": 4, "cost": "unit", "astar_s": 1.0,
            "dstar_first_s": first, "first_ratio": first, "astar_expanded": 10,
            "dstar_first_expanded": 5,
            "replans": {k: {"dstar_s": 1.0, "astar_s": s, "speedup": s, "events": 3}
                        for k, s in zip((1, 5, 20), speedups)}}


def test_summary_takes_its_figures_from_the_report(bench, report):
    rep = copy.deepcopy(report)
    rep["targets"] = [_row("64x64", 1.2, (3.0, 0.5, 2.0)), _row("512x512", 1.7, (8.0, 6.0, 40.0))]
    rep["growth"] = dict(rep["growth"], astar_exponent=1.01, dstar_replan_exponent=0.5)
    text = bench.summary(rep)
    assert "costs 1.20-1.70 times our A" in text
    assert "above the 1.5 target on 512x512 4-connected unit" in text
    assert "6.0-40.0 times less than A" in text and "0.5-3.0 times less on 64 x 64" in text
    assert "below target: 64x64 4-connected unit k = 5 (0.50x)." in text
    assert "cells^0.50 against A\\*'s cells^1.01" in text
    rep["targets"] = [_row("64x64", 1.2, (3.0, 1.5, 2.0)), _row("512x512", 1.4, (8.0, 6.0, 9.0))]
    assert "every target is met." in bench.summary(rep)


def test_readme_option_needs_the_markers(bench, report, tmp_path):
    saved = tmp_path / "peers.json"
    saved.write_text(json.dumps(report), encoding="utf-8")
    readme = tmp_path / "README.md"
    readme.write_text("no markers\n", encoding="utf-8")
    assert bench.main(["--readme", str(saved), str(readme)]) == 2
    readme.write_text("a\n<!-- results:peers -->\nold\n<!-- /results:peers -->\nb\n",
                      encoding="utf-8")
    assert bench.main(["--readme", str(saved), str(readme)]) == 0
    assert readme_block(readme.read_text(encoding="utf-8"), "peers") == \
        bench.readme_block(report).rstrip("\n")
