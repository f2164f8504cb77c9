"""Replication streams: independent event draws per trial, stream 0 unchanged, the store's key."""

import sqlite3

import numpy as np
import pytest
from conftest import small_scenario

from srah_ompl.experiments.runner import run_scenario, trial_seeds
from srah_ompl.experiments.scenario import ScenarioError
from srah_ompl.experiments.store import ResultStore
from srah_ompl.planners.grid_planner import GridPlanner
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import run_trial
from srah_ompl.sim.events import _MASK, _mix, event_u, stream_seed
from srah_ompl.worlds.world import random_world

TIMING = ("plan_time_ms",)


def outcomes(store, name="small", **kw):
    return [{k: v for k, v in r.items() if k not in TIMING}
            for r in store.trials(name, with_paths=True, **kw)]


def test_stream_seed_is_the_published_rule():
    assert stream_seed(11, 0) == 11
    for seed, k in ((0, 1), (5, 3), (2 ** 40 + 7, 16)):
        assert stream_seed(seed, k) == _mix(_mix(seed & _MASK) ^ _mix(0x5EED0000 + k)) >> 1
    seeds = {stream_seed(s, k) for s in range(50) for k in range(1, 20)}
    assert len(seeds) == 50 * 19  # no collisions among streams and trials
    assert all(0 <= x < 2 ** 63 for x in seeds)


def test_streams_give_independent_event_fields():
    u0 = np.array([event_u(stream_seed(4, 0), t, 3, 3) for t in range(2000)])
    u1 = np.array([event_u(stream_seed(4, 1), t, 3, 3) for t in range(2000)])
    assert abs(np.corrcoef(u0, u1)[0, 1]) < 0.1
    assert abs(u1.mean() - 0.5) < 0.03


def test_scenario_keys_are_parsed_and_checked():
    sc = small_scenario(replications=3, independent_maps=True)
    assert (sc.replications, sc.independent_maps) == (3, True)
    assert sc.points[0].spec(3)["independent_maps"] is True
    plain = small_scenario()
    assert (plain.replications, plain.independent_maps) == (1, False)
    assert "independent_maps" not in plain.points[0].spec(3)  # old specs unchanged
    assert sc.with_trials(5).replications == 3
    for bad in ({"replications": 0}, {"replications": 1.5}, {"independent_maps": 1}):
        with pytest.raises(ScenarioError, match=next(iter(bad))):
            small_scenario(**bad)


def test_stream_zero_is_the_unreplicated_run(tmp_path):
    one = ResultStore(tmp_path / "one.sqlite")
    run_scenario(small_scenario(), one, workers=1)
    rep = ResultStore(tmp_path / "rep.sqlite")
    run_scenario(small_scenario(replications=3), rep, workers=1)
    assert outcomes(rep, stream=0) == outcomes(one)
    assert rep.streams("small") == [0, 1, 2]
    assert len(list(rep.trials("small"))) == 3 * 12 * 3
    # independent maps change only the streams k >= 1
    ind = ResultStore(tmp_path / "ind.sqlite")
    run_scenario(small_scenario(replications=2, independent_maps=True), ind, workers=1)
    assert outcomes(ind, stream=0) == outcomes(one)
    assert outcomes(ind, stream=1) != outcomes(rep, stream=1)


def test_a_stream_row_is_the_trial_run_with_the_stream_seeds(tmp_path):
    store = ResultStore(tmp_path / "r.sqlite")
    sc = small_scenario(replications=2, independent_maps=True)
    run_scenario(sc, store, workers=1)
    row = next(r for r in store.trials("small", label="srah", stream=1) if r["trial"] == 4)
    assert row["seed"] == 3 + 4
    map_seed, event_seed = trial_seeds(7, 1, True)
    world = random_world(10, 0.2, map_seed)
    res = run_trial(world, Dynamics(p_dyn=0.06), GridPlanner("srah"), event_seed, 300)
    assert (res.success, res.steps, res.replans) == (bool(row["success"]), row["steps"], row["replans"])


def test_more_replications_resume_and_fewer_compute_nothing(tmp_path):
    store = ResultStore(tmp_path / "r.sqlite")
    assert run_scenario(small_scenario(replications=2), store, workers=1) == 2 * 12 * 3
    assert run_scenario(small_scenario(replications=3), store, workers=1) == 12 * 3
    assert run_scenario(small_scenario(replications=3), store, workers=1) == 0


def test_independent_maps_cannot_mix_with_shared_map_results(tmp_path):
    store = ResultStore(tmp_path / "r.sqlite")
    run_scenario(small_scenario(replications=2), store, workers=1)
    with pytest.raises(ScenarioError, match="different settings"):
        run_scenario(small_scenario(replications=2, independent_maps=True), store, workers=1)


def test_a_database_without_streams_is_migrated(tmp_path):
    path = tmp_path / "old.sqlite"
    store = ResultStore(tmp_path / "new.sqlite")
    run_scenario(small_scenario(), store, workers=1)
    before = outcomes(store)
    store.close()
    # rebuild the pre-stream layout: the same table without the column and key
    db = sqlite3.connect(tmp_path / "new.sqlite")
    db.execute(f"ATTACH '{path}' AS old")
    for (sql,) in db.execute("SELECT sql FROM sqlite_master WHERE type='table'").fetchall():
        if "CREATE TABLE trials" in sql or "trials (" in sql.split("\n")[0]:
            sql = (sql.replace("    stream   INTEGER NOT NULL DEFAULT 0,", "")
                      .replace("label, stream, trial)", "label, trial)"))
        db.execute(sql.replace("CREATE TABLE ", "CREATE TABLE old.", 1))
    for table in ("meta", "scenarios", "points", "planners"):
        db.execute(f"INSERT INTO old.{table} SELECT * FROM {table}")
    cols = [r[1] for r in db.execute("PRAGMA old.table_info(trials)")]
    assert "stream" not in cols
    db.execute(f"INSERT INTO old.trials SELECT {', '.join(cols)} FROM trials")
    db.commit()
    db.close()
    old = ResultStore(path)
    assert outcomes(old) == before
    assert all(r["stream"] == 0 for r in old.trials("small"))
    # and it resumes: nothing to compute for stream 0, new streams are added
    assert run_scenario(small_scenario(), old, workers=1) == 0
    assert run_scenario(small_scenario(replications=2), old, workers=1) == 12 * 3


def test_run_json_and_text_show_the_paired_difference_and_the_spread(tmp_path, capsys):
    import json

    from srah_ompl.cli import main

    path = tmp_path / "s.toml"
    path.write_text('name = "rep"\ntrials = 15\nreplications = 3\n[world]\nsize = 10\n'
                    '[dynamics]\np_dyn = 0.06\n[[planners]]\nname = "bfs"\n'
                    '[[planners]]\nname = "srah"\n', encoding="utf-8")
    out = tmp_path / "o"
    assert main(["run", str(path), "--out", str(out), "--json", "--workers", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (pair,) = doc["paired"]
    assert pair["n"] == 45 and pair["streams"] == 3 and len(pair["per_stream"]) == 3
    assert pair["diff_ci"][0] <= pair["diff"] <= pair["diff_ci"][1]
    assert pair["spread"]["streams"] == 3
    assert doc["common_solved"]["n"] == pair["both_solved"]["n"]
    assert main(["run", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "(Newcombe 95%)" in text and "pooled over 3 streams" in text and "agree in sign" in text
