"""OMPL benchmark logs: OMPL's own ompl_benchmark_statistics reads back what we stored."""

import sqlite3
import subprocess
import sys

import pytest
from conftest import small_scenario

from srah_ompl.cli import main
from srah_ompl.experiments.ompl_log import export_ompl
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.store import ResultStore

STATISTICS = [sys.executable, "-c", "from ompl.ompl_benchmark_statistics import main; main()"]


def test_export_round_trips_through_ompl_benchmark_statistics(tmp_path):
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(small_scenario(), store, workers=1)
        ours = {lb: list(store.trials("small", 0, lb)) for lb in store.labels("small", 0)}
    (log,) = export_ompl(tmp_path, tmp_path / "out.log")
    db = tmp_path / "out.db"
    subprocess.run([*STATISTICS, str(log), "-d", str(db)], check=True, capture_output=True,
                   timeout=120)
    con = sqlite3.connect(db)
    got = {}
    for name, solved, time, failure, steps, trial in con.execute(
            "SELECT plannerConfigs.name, solved, time, failure, steps, trial FROM runs "
            "JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid ORDER BY runs.id"):
        got.setdefault(name, []).append((solved, time, failure, steps, trial))
    enums = dict(con.execute("SELECT value, description FROM enums WHERE name='failure'"))
    assert set(got) == set(ours)
    for label, rows in ours.items():
        assert [(bool(s), t, enums[f] if f else "none", st, tr) for s, t, f, st, tr in got[label]] == [
            (bool(r["success"]), pytest.approx(r["plan_time_ms"] / 1000), r["failure"] or "none",
             r["steps"], r["trial"]) for r in rows]
    best = dict(con.execute("SELECT plannerid, avg_solved FROM bestPlannerConfigs"))
    assert len(best) == len(ours)


def test_a_sweep_exports_one_log_per_point(tmp_path, capsys):
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(small_scenario(trials=3, dynamics={"p_dyn": [0.0, 0.1]}), store, workers=1)
    assert main(["export-ompl", str(tmp_path), str(tmp_path / "b.log")]) == 0
    assert sorted(p.name for p in tmp_path.glob("b-*.log")) == ["b-small-p0.log", "b-small-p1.log"]
    assert main(["export-ompl", str(tmp_path), str(tmp_path / "c.log"), "--scenario", "nope"]) == 2
    assert "no scenario 'nope'" in capsys.readouterr().err
