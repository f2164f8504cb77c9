"""Trials on a Dask cluster: the same rows as one local worker, through worker deaths, a
task that kills every worker, and the scheduler going away. Every cluster is a LocalCluster
on 127.0.0.1; every test is bounded by a watchdog that ends the run with a traceback."""

from __future__ import annotations

import faulthandler
import os
import signal
import subprocess
import sys
import threading

import pytest
from conftest import ROOT, small_scenario

distributed = pytest.importorskip("distributed")
import dask  # noqa: E402  (after the skip: only with Dask installed)

from srah_ompl.experiments import runner  # noqa: E402
from srah_ompl.experiments.cluster import ClusterError  # noqa: E402
from srah_ompl.experiments.runner import TrialsFailed, run_scenario  # noqa: E402
from srah_ompl.experiments.scenario import load_scenario  # noqa: E402
from srah_ompl.experiments.store import ResultStore  # noqa: E402

TIMING = ("plan_time_ms",)
TEST_TIMEOUT = 150  # seconds: a hung cluster fails the run instead of stopping it


def local_cluster(n_workers=2, **config):
    with dask.config.set(config):
        return distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                        host="127.0.0.1", dashboard_address="127.0.0.1:0")


@pytest.fixture(autouse=True)
def watchdog():
    faulthandler.dump_traceback_later(TEST_TIMEOUT, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


@pytest.fixture(scope="module")
def shared():
    # A worker may die once with a task and the task still runs; the second death fails it.
    cluster = local_cluster(**{"distributed.scheduler.allowed-failures": 1})
    client = distributed.Client(cluster)
    yield client
    client.close(timeout=20)
    cluster.close(timeout=20)


@pytest.fixture
def client(shared):
    shared.wait_for_workers(2, timeout=60)  # workers killed by an earlier test restart
    return shared


def outcomes(store, name="small"):
    return [{k: v for k, v in r.items() if k not in TIMING}
            for r in store.trials(name, with_paths=True)]


def run(tmp_path, sub, scenario, **kw):
    store = ResultStore(tmp_path / sub / "results.sqlite")
    run_scenario(scenario, store, **kw)
    return store


def grid_scenario(trials=40):
    return small_scenario(trials=trials, world={"size": 15, "density": 0.2},
                          planners=[{"name": "bfs"}, {"name": "srah"}, {"name": "greedy-walk"}])


def test_grid_scenario_on_a_cluster_equals_one_local_worker(tmp_path, client):
    scenario = grid_scenario()
    store = ResultStore(tmp_path / "c" / "results.sqlite")
    assert run_scenario(scenario, store, client=client) == 40 * 3
    assert outcomes(store) == outcomes(run(tmp_path, "one", scenario, workers=1))
    assert run_scenario(scenario, store, client=client) == 0  # a rerun has nothing to do


def test_continuous_scenario_on_a_cluster_equals_one_local_worker(tmp_path, client):
    scenario = small_scenario(trials=4, planners=[{"name": "rrtstar", "budget": 200},
                                                  {"name": "srah"}])
    on_cluster = outcomes(run(tmp_path, "c", scenario, client=client))
    assert len(on_cluster) == 4 * 2
    assert on_cluster == outcomes(run(tmp_path, "one", scenario, workers=1))


def test_a_worker_killed_mid_run_loses_nothing(tmp_path, client, monkeypatch):
    monkeypatch.setattr(runner, "CHUNK", 5)  # many tasks, so that some are in flight
    scenario = grid_scenario(trials=80)
    state = {"killed": None, "after": 0}

    def kill_a_worker_after_the_first_task(n, total):
        if not n:
            return
        if state["killed"] is None:
            pid = sorted(client.run(os.getpid).values())[0]
            os.kill(pid, signal.SIGKILL)
            state["killed"] = pid
        else:
            state["after"] += n

    store = ResultStore(tmp_path / "c" / "results.sqlite")
    assert run_scenario(scenario, store, client=client,
                        on_progress=kill_a_worker_after_the_first_task) == 80 * 3
    assert state["killed"] and state["after"] > 0  # the kill came while tasks remained
    assert outcomes(store) == outcomes(run(tmp_path, "one", scenario, workers=1))


def test_a_task_that_kills_every_worker_is_reported_once_and_the_rest_stored(
        tmp_path, client, monkeypatch):
    original = runner.run_chunk

    def crash_on_srah_trial_0(scenario, point, entry, work):
        if entry["label"] == "srah" and work[0][0] == 0:
            os._exit(1)  # as a segfault in native code would
        return original(scenario, point, entry, work)

    monkeypatch.setattr(runner, "run_chunk", crash_on_srah_trial_0)
    scenario = grid_scenario(trials=30)
    store = ResultStore(tmp_path / "c" / "results.sqlite")
    with pytest.raises(TrialsFailed) as info:  # tasks queued behind it on a worker it kills
        run_scenario(scenario, store, client=client)  # may fail with it: those run again
    (where, why), = info.value.failures
    assert where == "srah, point 0, trials 0-24 (25 trials)" and "KilledWorker" in why
    assert str(info.value).count("srah, point 0") == 1
    stored = outcomes(store)
    assert len(stored) == 30 * 3 - 25
    assert not any(r["label"] == "srah" and r["trial"] < 25 for r in stored)

    monkeypatch.setattr(runner, "run_chunk", original)
    client.wait_for_workers(2, timeout=60)
    assert run_scenario(scenario, store, client=client) == 25  # only the failed task's trials
    assert outcomes(store) == outcomes(run(tmp_path, "one", scenario, workers=1))


def test_the_scheduler_going_away_ends_the_run_and_a_rerun_completes(tmp_path, client,
                                                                      monkeypatch):
    monkeypatch.setattr(runner, "CHUNK", 5)
    scenario = grid_scenario(trials=80)
    doomed = local_cluster(n_workers=1)
    closer = threading.Thread(target=doomed.close, kwargs={"timeout": 20})

    def close_the_cluster_after_the_first_task(n, total):
        if n and not closer.is_alive() and closer.ident is None:
            closer.start()

    store = ResultStore(tmp_path / "c" / "results.sqlite")
    try:
        with distributed.Client(doomed) as gone:
            with pytest.raises(ClusterError, match="lost the Dask scheduler.*run the same command"):
                run_scenario(scenario, store, client=gone,
                             on_progress=close_the_cluster_after_the_first_task)
    finally:
        if closer.ident is not None:
            closer.join(timeout=30)
        doomed.close(timeout=20)
    partial = len(outcomes(store))
    assert 0 < partial < 80 * 3
    assert run_scenario(scenario, store, client=client) == 80 * 3 - partial
    assert outcomes(store) == outcomes(run(tmp_path, "one", scenario, workers=1))


TINY = """
name = "tiny"
trials = 30
[world]
size = 12
density = 0.2
[dynamics]
p_dyn = 0.06
[[planners]]
name = "bfs"
[[planners]]
name = "srah"
"""


def test_srah_run_with_a_local_cluster_writes_the_same_results(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("SRAH_SCHEDULER", None)
    done = subprocess.run(
        [sys.executable, "-m", "srah_ompl", "run", str(path), "--out", str(tmp_path / "c"),
         "--quiet", "--cluster", "local:2"], capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr
    stored = outcomes(ResultStore(tmp_path / "c" / "results.sqlite"), "tiny")
    assert len(stored) == 30 * 2
    assert stored == outcomes(run(tmp_path, "one", load_scenario(str(path)), workers=1), "tiny")
    assert not (tmp_path / "c" / ".lock").exists()


def test_a_scheduler_without_workers_times_out_in_one_line(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY, encoding="utf-8")
    empty = local_cluster(n_workers=0)
    try:
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        env.pop("SRAH_SCHEDULER", None)
        done = subprocess.run(
            [sys.executable, "-m", "srah_ompl", "run", str(path), "--out", str(tmp_path / "c"),
             "--quiet", "--scheduler", empty.scheduler_address, "--worker-timeout", "1"],
            capture_output=True, text=True, timeout=120, env=env)
    finally:
        empty.close(timeout=20)
    assert done.returncode == 1, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert "no Dask worker joined" in done.stderr and "--worker-timeout" in done.stderr


def test_a_lost_scheduler_is_reported_once_without_client_logs(tmp_path, monkeypatch):
    import logging

    from srah_ompl.experiments import cluster

    records = []

    class Keep(logging.Handler):  # the Dask loggers do not propagate: listen on each
        def emit(self, record):
            records.append(record)

    keep = Keep(level=logging.ERROR)
    for name in cluster._CLIENT_LOGGERS:
        logging.getLogger(name).addHandler(keep)

    monkeypatch.setattr(runner, "CHUNK", 5)
    doomed = local_cluster(n_workers=1)
    closer = threading.Thread(target=doomed.close, kwargs={"timeout": 20})

    def close_the_cluster_after_the_first_task(n, total):
        if n and closer.ident is None:
            closer.start()

    store = ResultStore(tmp_path / "c" / "results.sqlite")
    try:
        with pytest.raises(ClusterError, match="lost the Dask scheduler"):
            with cluster.open_client(doomed.scheduler_address, worker_timeout=30) as gone:
                run_scenario(grid_scenario(trials=80), store, client=gone,
                             on_progress=close_the_cluster_after_the_first_task)
    finally:
        if closer.ident is not None:
            closer.join(timeout=30)
        doomed.close(timeout=20)
        for name in cluster._CLIENT_LOGGERS:
            logging.getLogger(name).removeHandler(keep)
    assert not records, [r.getMessage()[:200] for r in records]
