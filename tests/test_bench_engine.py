"""The README's engine block is the committed run of benchmarks/bench_engine.py, rendered."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from srah_ompl.analysis.readme import readme_block

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bench():
    folder = str(ROOT / "benchmarks")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    spec = importlib.util.spec_from_file_location("bench_engine",
                                                  ROOT / "benchmarks" / "bench_engine.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_block_is_the_committed_run(bench):
    report = json.loads(bench.RESULTS.read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    found = readme_block(readme, bench.BLOCK)
    assert found is not None, "README.md lacks the <!-- results:engine --> markers"
    assert found == bench.readme_block(report)


def test_committed_overheads_are_trial_minus_planning(bench):
    report = json.loads(bench.RESULTS.read_text(encoding="utf-8"))
    for r in report["engine"].values():
        for key in ("reference", "compiled"):
            e = r[key]
            assert e["overhead_cpu_us"] == pytest.approx(e["trial_cpu_us"] - e["plan_cpu_us"])
        assert r["speedup"] == pytest.approx(r["reference"]["trial_cpu_us"]
                                              / r["compiled"]["trial_cpu_us"])
