"""Every result of `srah reproduce` unchanged: fresh trial rows against the committed ones.

Two checks, both exact (timings left out, being the only column that may change):

- the first trials of every sweep point and planner of every scenario `srah reproduce` runs
  on grid maps (the paper's and `--ours`), and the first trials of further replication
  streams, against ``tests/data/reproduction_sample.json``: every column of every row;
- all 200 trials of ``paper-table1`` against its summary in ``docs/results.json``, the
  committed result of the full run: successes, mean steps over successes, mean replans.

A change that moves any path, cost, expansion count or event by one bit fails here. When
a change of results is intended, rewrite the sample (and rerun `srah reproduce`) with::

    PYTHONPATH=. python tests/test_reproduction_unchanged.py --write
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest

from srah_ompl.analysis.ours import OURS_SCENARIOS
from srah_ompl.analysis.paper import PAPER_SCENARIOS
from srah_ompl.experiments.runner import run_chunk
from srah_ompl.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "tests" / "data" / "reproduction_sample.json"
RESULTS = ROOT / "docs" / "results.json"
#: The scenarios of `srah reproduce` and `srah reproduce --ours` (the continuous ones run
#: OMPL planners under a time budget, whose rows are not reproducible bit for bit).
SCENARIOS = PAPER_SCENARIOS + OURS_SCENARIOS
#: Trials 0..TRIALS-1 of stream 0 per point and planner; trials 0..STREAM_TRIALS-1 of every
#: further stream of a replicated scenario.
TRIALS = 4
STREAM_TRIALS = 1
TIMING = ("plan_time_ms",)


def _key(row: dict) -> tuple:
    return row["scenario"], row["point"], row["label"], row["stream"], row["trial"]


def _comparable(row: dict) -> dict:
    """The row without its timings, as JSON stores it (tuples become lists)."""
    return json.loads(json.dumps({k: v for k, v in row.items() if k not in TIMING}))


def sample_rows(name: str) -> list[dict]:
    """Freshly computed rows of the sampled trials of scenario ``name``."""
    scenario = load_scenario(name)
    work = [(t, scenario.seed + t, 0) for t in range(min(TRIALS, scenario.trials))]
    work += [(t, scenario.seed + t, k) for k in range(1, scenario.replications)
             for t in range(STREAM_TRIALS)]
    rows = []
    for point in scenario.points:
        for entry in scenario.planners:
            rows.extend(_comparable(r) for r in run_chunk(scenario.name, point, entry, work))
    return rows


def _committed() -> dict[str, list[dict]]:
    return json.loads(SAMPLE.read_text())


def _changes(committed: list[dict], rows: list[dict]) -> list[tuple]:
    """(row key, column, committed value, fresh value) of every difference; a row missing
    on either side counts as one."""
    fresh = {_key(r): r for r in rows}
    missing = [(key, "row", None, None) for key in
               {_key(r) for r in committed} ^ set(fresh)]
    return missing + [(_key(r), col, r[col], fresh[_key(r)].get(col)) for r in committed
                      if _key(r) in fresh for col in r if fresh[_key(r)].get(col) != r[col]]


@pytest.mark.parametrize("name", SCENARIOS)
def test_sampled_trials_equal_the_committed_rows(name):
    changed = _changes(_committed()[name], sample_rows(name))
    assert not changed, f"{len(changed)} changed values, first: {changed[:3]}"


def test_a_change_of_one_bit_is_found():
    committed = _committed()["paper-table1"]
    moved = json.loads(json.dumps(committed))
    moved[3]["risk_integral"] = math.nextafter(moved[3]["risk_integral"], math.inf)
    moved[5]["path"][2][0] += 1.0
    del moved[7]
    assert not _changes(committed, committed)
    found = {(key[2], key[4], col) for key, col, *_ in _changes(moved, committed)}
    assert len(found) == 3


def test_sample_covers_every_point_planner_and_stream():
    committed = _committed()
    assert sorted(committed) == sorted(SCENARIOS)
    for name in SCENARIOS:
        s = load_scenario(name)
        keys = {(r["point"], r["label"], r["stream"]) for r in committed[name]}
        assert keys == {(p.index, e["label"], k) for p in s.points for e in s.planners
                        for k in range(s.replications)}


def test_table1_equals_its_committed_summary():
    summary = json.loads(RESULTS.read_text())["runs"]["paper-table1"]["planners"]
    scenario = load_scenario("paper-table1")
    work = [(t, scenario.seed + t) for t in range(scenario.trials)]
    for entry in scenario.planners:
        rows = run_chunk(scenario.name, scenario.points[0], entry, work)
        solved = [r for r in rows if r["success"]]
        want = summary[entry["label"]]
        assert len(rows) == want["n"]
        assert len(solved) == want["successes"]
        assert sum(r["steps"] for r in solved) / len(solved) == pytest.approx(
            want["steps_mean"], rel=1e-12)
        assert sum(r["replans"] for r in rows) / len(rows) == pytest.approx(
            want["replans_mean"], rel=1e-12)


def write_sample() -> None:
    """Rewrite the committed sample from the current code, one row a line."""
    doc = {name: sample_rows(name) for name in SCENARIOS}
    blocks = (f"{json.dumps(name)}: [\n" + ",\n".join(json.dumps(r, sort_keys=True) for r in rows)
              + "\n]" for name, rows in doc.items())
    SAMPLE.parent.mkdir(exist_ok=True)
    SAMPLE.write_text("{\n" + ",\n".join(blocks) + "\n}\n")
    print(f"wrote {SAMPLE}: {sum(map(len, doc.values()))} rows")


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    write_sample()
