"""The results database: a file that is not one, another schema, or a lock held by another
program gives one line naming the file (never a traceback), and a reader never aborts a run."""

from __future__ import annotations

import sqlite3
import threading

import pytest

from srah_ompl.cli import main
from srah_ompl.experiments import store as store_module
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.store import ResultStore, StoreError
from tests.conftest import small_scenario

COMMANDS = (["report", "{d}"], ["figures", "{d}", "--no-gif"],
            ["show-trial", "{d}", "--planner", "bfs", "--trial", "0"],
            ["export-ompl", "{d}", "{d}/x.log"], ["run", "{scen}", "--out", "{d}", "--quiet"])


def _scenario_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('name = "s"\ntrials = 1\n[world]\nsize = 5\n[[planners]]\nname = "bfs"\n')
    return path


def _bad_databases(tmp_path):
    good = tmp_path / "good"
    with ResultStore(good / "results.sqlite") as store:
        run_scenario(small_scenario(trials=2), store, workers=1)
    data = (good / "results.sqlite").read_bytes()
    cases = {"garbage": b"this is not sqlite\n" * 10, "truncated": data[:len(data) // 3],
             "empty-header": data[:100]}
    for name, content in cases.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "results.sqlite").write_bytes(content)
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    db = sqlite3.connect(foreign / "results.sqlite")
    db.execute("CREATE TABLE trials (a, b)")
    db.commit()
    db.close()
    other = tmp_path / "other"
    other.mkdir()
    db = sqlite3.connect(other / "results.sqlite")
    db.execute("CREATE TABLE photos (id, jpeg)")
    db.commit()
    db.close()
    folder = tmp_path / "folder"
    (folder / "results.sqlite").mkdir(parents=True)
    return ["garbage", "truncated", "empty-header", "foreign", "other", "folder"]


def test_a_bad_results_database_gives_one_line_naming_it(tmp_path, capsys):
    scen = _scenario_file(tmp_path)
    for name in _bad_databases(tmp_path):
        d = tmp_path / name
        for command in COMMANDS:
            argv = [a.format(d=d, scen=scen) for a in command]
            assert main(argv) == 2, argv
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and "Traceback" not in err, (argv, err)
            assert str(d) in err, (argv, err)


def test_a_foreign_database_is_not_written_to(tmp_path):
    _bad_databases(tmp_path)
    path = tmp_path / "other" / "results.sqlite"
    with pytest.raises(StoreError, match="not a results database"):
        ResultStore(path)
    tables = sqlite3.connect(path).execute("SELECT name FROM sqlite_master").fetchall()
    assert tables == [("photos",)]


def test_invalid_json_in_a_trial_names_the_file_and_row(tmp_path):
    path = tmp_path / "results.sqlite"
    with ResultStore(path) as store:
        run_scenario(small_scenario(trials=1), store, workers=1)
    db = sqlite3.connect(path)
    db.execute("UPDATE trials SET events = '[1,' WHERE label = 'srah'")
    db.commit()
    db.close()
    with ResultStore(path) as store, pytest.raises(StoreError) as err:
        list(store.trials("small", with_paths=True))
    assert str(path) in str(err.value) and "label 'srah', stream 0, trial 0" in str(err.value)
    assert "column events" in str(err.value)


def _hold_read_lock(path):
    reader = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
    reader.execute("BEGIN")
    reader.execute("SELECT count(*) FROM trials").fetchall()  # a SHARED lock until COMMIT
    return reader


def test_a_run_waits_for_a_reader_and_retries_instead_of_aborting(tmp_path, monkeypatch):
    # A busy timeout far shorter than the reader's transaction: the first commit fails with
    # "database is locked"; the retry (whose pause releases the reader) then succeeds.
    path = tmp_path / "results.sqlite"
    scenario = small_scenario(trials=2)
    ResultStore(path).close()
    reader = _hold_read_lock(path)
    pauses = []
    real_sleep = store_module.time.sleep

    def pause(seconds):
        pauses.append(seconds)
        if len(pauses) == 2:
            reader.execute("COMMIT")
        real_sleep(0.01)

    monkeypatch.setattr(store_module.time, "sleep", pause)
    with ResultStore(path, timeout=0.05) as store:
        added = run_scenario(scenario, store, workers=1)
    reader.close()
    assert added == 2 * len(scenario.planners)
    assert len(pauses) >= 2 and pauses[1] == 2 * pauses[0]  # backed off
    with ResultStore(path) as store:
        assert len(store.done("small")) == added


def test_the_busy_timeout_outlasts_a_short_read_transaction(tmp_path):
    path = tmp_path / "results.sqlite"
    ResultStore(path).close()
    reader = _hold_read_lock(path)
    release = threading.Timer(0.3, lambda: reader.execute("COMMIT"))
    release.start()
    try:
        with ResultStore(path) as store:  # the default timeout: 30 s
            store.set_meta("k", "v")
            assert store.get_meta("k") == "v"
    finally:
        release.join()
        reader.close()


def test_a_lock_held_too_long_gives_one_line(tmp_path, monkeypatch, capsys):
    path = tmp_path / "results.sqlite"
    ResultStore(path).close()
    reader = _hold_read_lock(path)
    monkeypatch.setattr(store_module, "RETRY_PAUSE_S", 0.001)
    try:
        with ResultStore(path, timeout=0.01) as store, pytest.raises(StoreError) as err:
            store.set_meta("k", "v")
    finally:
        reader.close()
    assert str(path) in str(err.value) and "locked" in str(err.value)
    assert "\n" not in str(err.value)
