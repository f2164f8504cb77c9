"""Running scenarios: determinism across runs and workers, resume, --force, stored rows."""

import concurrent.futures as cf
from pathlib import Path

import pytest
from conftest import run_isolated, small_scenario

from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.scenario import ScenarioError
from srah_ompl.experiments.store import ResultStore

TIMING = ("plan_time_ms",)


def outcomes(store, name="small"):
    return [{k: v for k, v in r.items() if k not in TIMING}
            for r in store.trials(name, with_paths=True)]


def run(tmp_path, sub, scenario, **kw):
    store = ResultStore(tmp_path / sub / "results.sqlite")
    run_scenario(scenario, store, **kw)
    return store


def test_two_runs_and_one_or_two_workers_give_identical_results(tmp_path, scenario):
    one = outcomes(run(tmp_path, "a", scenario, workers=1))
    again = outcomes(run(tmp_path, "b", scenario, workers=1))
    two = outcomes(run(tmp_path, "c", scenario, workers=2))
    assert len(one) == 12 * 3
    assert one == again == two


def test_any_executor_can_run_the_trials(tmp_path, scenario):
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        threaded = outcomes(run(tmp_path, "t", scenario, executor=pool))
    assert threaded == outcomes(run(tmp_path, "s", scenario, workers=1))


def test_interrupted_run_resumes_to_the_same_results(tmp_path):
    scenario = small_scenario(trials=60)
    store = ResultStore(tmp_path / "i" / "results.sqlite")

    def interrupt_after_first_task(n, total):
        if n:
            raise KeyboardInterrupt  # as if Ctrl-C arrived after one task was stored

    with pytest.raises(KeyboardInterrupt):
        run_scenario(scenario, store, workers=2, on_progress=interrupt_after_first_task)
    partial = len(outcomes(store))
    assert 0 < partial < 60 * 3
    added = run_scenario(scenario, store, workers=1)
    assert added == 60 * 3 - partial
    assert outcomes(store) == outcomes(run(tmp_path, "u", scenario, workers=1))


def test_rerun_computes_nothing_and_force_recomputes(tmp_path, scenario):
    store = run(tmp_path, "r", scenario, workers=1)
    assert run_scenario(scenario, store, workers=1) == 0
    assert run_scenario(scenario, store, workers=1, force=True) == 12 * 3
    more = scenario.with_trials(20)
    assert run_scenario(more, store, workers=1) == 8 * 3


def test_results_of_different_settings_under_one_name_are_refused(tmp_path, scenario):
    store = run(tmp_path, "x", scenario, workers=1)
    changed = small_scenario(dynamics={"p_dyn": 0.1})
    with pytest.raises(ScenarioError, match="different settings.*--force"):
        run_scenario(changed, store, workers=1)
    assert run_scenario(changed, store, workers=1, force=True) == 12 * 3


def test_continuous_scenario_is_identical_across_runs_and_worker_counts(tmp_path):
    scenario = small_scenario(trials=4, planners=[
        {"name": "srah"}, {"name": "rrtstar", "budget": 300}, {"name": "prmstar", "budget": 200}])
    one = outcomes(run(tmp_path, "a", scenario, workers=1))
    again = outcomes(run(tmp_path, "b", scenario, workers=1))
    two = outcomes(run(tmp_path, "c", scenario, workers=2))
    assert len(one) == 4 * 3 and one == again == two
    assert any(r["label"] == "rrtstar-risk" and r["success"] for r in one)


KILLED_RUN = """
import sys
from conftest import small_scenario
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.store import ResultStore

def report(n, total):
    if n:
        print("stored", flush=True)  # a task's rows are committed

with ResultStore(sys.argv[1]) as store:
    run_scenario(small_scenario(trials=150), store, workers=1, on_progress=report)
"""


def test_a_run_killed_mid_way_resumes_to_the_same_results(tmp_path):
    import os
    import selectors
    import signal
    import subprocess
    import sys
    from pathlib import Path

    db = tmp_path / "k" / "results.sqlite"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(__file__).parent), str(Path(__file__).parents[1]), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-c", KILLED_RUN, str(db)], stdout=subprocess.PIPE,
                            text=True, env=env)
    try:
        with selectors.DefaultSelector() as sel:
            sel.register(proc.stdout, selectors.EVENT_READ)
            assert sel.select(timeout=120), "the run stored nothing within the timeout"
        assert proc.stdout.readline().strip() == "stored"
    finally:
        proc.send_signal(signal.SIGKILL)  # no chance to clean up
        proc.wait(timeout=60)
    store = ResultStore(db)
    partial = len(outcomes(store))
    scenario = small_scenario(trials=150)
    assert 0 < partial < 150 * 3
    assert run_scenario(scenario, store, workers=1) == 150 * 3 - partial
    assert outcomes(store) == outcomes(run(tmp_path, "u", scenario, workers=1))


# -- the local process pool's faults and the folder lock -----------------------------------

#: Long enough (tens of seconds of trials) that the run is still going when it is killed.
LONG_TRIALS = 60_000
LONG_RUN = f"""
name = "long"
trials = {LONG_TRIALS}
[world]
size = 15
density = 0.2
[dynamics]
p_dyn = 0.06
[[planners]]
name = "bfs"
[[planners]]
name = "srah"
"""


def _srah_env():
    import os
    from pathlib import Path

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1])}
    env.pop("SRAH_SCHEDULER", None)
    return env


def _srah(*args, timeout=120):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "srah_ompl", *args], capture_output=True,
                          text=True, timeout=timeout, env=_srah_env())


def _start_run(tmp_path, *args):
    """`srah run` of a long scenario into tmp_path/o, in the background."""
    import subprocess
    import sys

    path = tmp_path / "long.toml"
    path.write_text(LONG_RUN, encoding="utf-8")
    return subprocess.Popen(
        [sys.executable, "-m", "srah_ompl", "run", str(path), "--out", str(tmp_path / "o"),
         "--quiet", *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        env=_srah_env())


def _stored(db) -> int:
    import sqlite3

    if not Path(db).is_file():
        return 0
    # Read-write: after a SIGKILL mid-commit the file has a hot journal, which only a
    # connection that may write can roll back (a read-only one fails and would count 0).
    try:
        with sqlite3.connect(db, timeout=5) as con:
            return con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
    except sqlite3.Error:  # created, but no table yet
        return 0


def _wait_for_rows(proc, db, timeout=90):
    import time

    deadline = time.monotonic() + timeout
    while _stored(db) == 0:
        assert proc.poll() is None, f"the run ended early: {proc.stderr.read()}"
        assert time.monotonic() < deadline, "the run stored nothing within the timeout"
        time.sleep(0.05)


def _children(pid: int) -> set[int]:
    from pathlib import Path

    out = set()
    for f in Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            out.update(int(c) for c in f.read_text().split())
        except OSError:  # the thread ended
            pass
    return out


def _alive(pid: int) -> bool:
    """Running, not a zombie waiting to be reaped."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            return f.read().rpartition(b")")[2].split()[0] != b"Z"
    except FileNotFoundError:
        return False


def _wait_until_gone(pids, timeout=15):
    import time

    deadline = time.monotonic() + timeout
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return {p for p in pids if _alive(p)}


linux_only = pytest.mark.skipif(not __import__("os").path.isdir("/proc/self/task"),
                                reason="reads worker pids from /proc")


@linux_only
def test_sigkill_ends_the_workers_a_second_run_is_refused_and_the_stale_lock_taken_over(
        tmp_path):
    import signal

    db = tmp_path / "o" / "results.sqlite"
    proc = _start_run(tmp_path, "--workers", "2")
    try:
        _wait_for_rows(proc, db)
        workers = _children(proc.pid)
        assert len(workers) == 2

        second = _srah("run", str(tmp_path / "long.toml"), "--out", str(tmp_path / "o"),
                       "--force", "--quiet")  # even --force may not touch a folder in use
        assert second.returncode == 2
        assert f"is being written by another run (pid {proc.pid} on host" in second.stderr

        proc.send_signal(signal.SIGKILL)  # no chance to clean up
        proc.wait(timeout=30)
        assert _wait_until_gone(workers) == set()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    partial = _stored(db)
    assert 0 < partial < LONG_TRIALS * 2
    assert (tmp_path / "o" / ".lock").exists()  # left by the killed run: stale, taken over
    again = _srah("run", str(tmp_path / "long.toml"), "--out", str(tmp_path / "o"), "--quiet",
                  "--trials", "50", "--workers", "2")
    assert again.returncode == 0, again.stderr
    assert not (tmp_path / "o" / ".lock").exists()


@linux_only
def test_sigterm_is_handled_as_ctrl_c(tmp_path):
    import signal

    db = tmp_path / "o" / "results.sqlite"
    proc = _start_run(tmp_path, "--workers", "2")
    try:
        _wait_for_rows(proc, db)
        workers = _children(proc.pid)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    assert proc.returncode == 143
    assert "srah: interrupted; finished trials are saved" in err
    assert "Traceback" not in err
    assert _wait_until_gone(workers) == set()
    assert 0 < _stored(db) < LONG_TRIALS * 2
    assert not (tmp_path / "o" / ".lock").exists()


def test_a_worker_ends_quietly_on_sigterm_under_the_clis_handler():
    """A worker forked while the CLI's SIGTERM handler is installed dies on SIGTERM (as the
    executor ends the others after one died) instead of raising that handler's exception
    and printing a traceback."""
    out = run_isolated("""
        import os, signal
        from concurrent.futures.process import BrokenProcessPool
        from srah_ompl import cli
        from srah_ompl.experiments.pool import WorkerPool

        def task():
            os.kill(os.getpid(), signal.SIGTERM)
            return "survived"

        with cli._sigterm_as_interrupt():
            with WorkerPool(1) as pool:
                try:
                    print(pool.submit(task).result())
                except BrokenProcessPool:
                    print("died")
    """)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "died"
    assert "Traceback" not in out.stderr


@linux_only
def test_stopping_a_worker_half_way_through_sending_a_result_does_not_hang_the_pool():
    """A worker killed by stop() while its result is half sent leaves a partial message in
    the result pipe; the executor's reader must see the pipe end instead of waiting for the
    rest of it for ever. The worker freezes itself (SIGSTOP) after half the body, so the kill
    lands mid-message every time."""
    out = run_isolated("""
        import multiprocessing as mp, os, signal
        from multiprocessing import connection
        from srah_ompl.experiments.pool import WorkerPool

        sending = mp.get_context().Event()

        def big_result():
            # In the worker: the result's body goes out half, then the worker freezes.
            send = connection.Connection._send

            def half_then_freeze(self, buf, *args):
                if len(buf) > 1 << 20:
                    send(self, memoryview(buf)[:len(buf) // 2], *args)
                    sending.set()
                    os.kill(os.getpid(), signal.SIGSTOP)
                send(self, buf, *args)

            connection.Connection._send = half_then_freeze
            return b"x" * (64 << 20)

        pool = WorkerPool(1)
        future = pool.submit(big_result)
        assert sending.wait(30), "the worker never started sending"
        pool.stop()
        pool.shutdown()
        print(type(future.exception(timeout=5)).__name__)
    """, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "BrokenProcessPool"


def test_a_lock_held_elsewhere_is_refused_and_a_dead_holders_lock_is_taken_over(
        tmp_path, monkeypatch):
    import json
    import os
    import socket
    import subprocess
    import sys

    from srah_ompl.experiments import lock
    from srah_ompl.experiments.lock import FolderBusy, FolderLock

    with FolderLock(tmp_path / "a"):
        with pytest.raises(FolderBusy, match=f"pid {os.getpid()} on host"):
            FolderLock(tmp_path / "a").acquire()
    with FolderLock(tmp_path / "a"):  # released on exit
        pass

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, timeout=60)
    dead_pid = int(dead.stdout)
    for use_flock in (True, False):  # where flock is unavailable, the pid in the file decides
        if not use_flock:
            monkeypatch.setattr(lock, "fcntl", None)
        folder = tmp_path / f"stale-{use_flock}"
        folder.mkdir()
        (folder / ".lock").write_text(json.dumps(
            {"pid": dead_pid, "host": socket.gethostname(), "since": 0}))
        with FolderLock(folder) as held:
            assert held.holder()["pid"] == os.getpid()

    live = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"],
                            stdin=subprocess.PIPE)
    try:
        (tmp_path / "live").mkdir()
        (tmp_path / "live" / ".lock").write_text(json.dumps(
            {"pid": live.pid, "host": socket.gethostname(), "since": 0}))
        with pytest.raises(FolderBusy, match=f"pid {live.pid} on host"):
            FolderLock(tmp_path / "live").acquire()
    finally:
        live.communicate(timeout=30)


@linux_only
def test_no_more_worker_processes_than_tasks(tmp_path):
    import os

    scenario = small_scenario(trials=10, planners=[{"name": "bfs"}, {"name": "srah"}])  # 2 tasks
    before = _children(os.getpid())
    seen: set[int] = set()

    def count_workers(n, total):
        seen.update(_children(os.getpid()) - before)

    run(tmp_path, "w", scenario, workers=8, on_progress=count_workers)
    assert 1 <= len(seen) <= 2


def test_cluster_flags_without_dask_give_one_line():
    from conftest import run_isolated

    done = run_isolated("""
        import sys
        sys.modules["distributed"] = None  # as if Dask were not installed
        from srah_ompl.cli import main
        sys.exit(main(["run", "paper-table1", "--cluster", "local:2"]))
    """)
    assert done.returncode == 2
    assert done.stderr == 'srah: error: --cluster needs Dask: pip install "srah-ompl[cluster]"\n'


def test_rows_waiting_for_their_commit_are_kept_when_a_run_is_interrupted(tmp_path, monkeypatch):
    from srah_ompl.experiments import runner

    monkeypatch.setattr(runner, "COMMIT_INTERVAL_S", 1e9)  # only the first task commits at once
    calls = []
    real = runner.run_chunk

    def interrupted_third_task(*args):
        calls.append(1)
        if len(calls) == 4:  # the warm-up runs one chunk per planner first
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(runner, "run_chunk", interrupted_third_task)
    store = ResultStore(tmp_path / "w" / "results.sqlite")
    scenario = small_scenario(trials=3 * runner.CHUNK, planners=[{"name": "bfs"}])
    with pytest.raises(KeyboardInterrupt):
        run_scenario(scenario, store, workers=1)
    assert len(outcomes(store)) == 2 * runner.CHUNK


def test_a_block_runs_each_planner_on_its_trials_as_run_chunk_does_with_json_rows():
    import json

    from srah_ompl.experiments import runner

    scenario = small_scenario(trials=2 * runner.CHUNK + 3,
                              planners=[{"name": "bfs"}, {"name": "srah"},
                                        {"name": "rrtstar", "budget": 50}])
    tasks = runner._pending(scenario, _EmptyStore())
    blocks = runner._blocks(tasks)
    grid = [b for b in blocks if b[1][0]["name"] != "rrtstar"]
    assert [len(w) for _, _, w in grid] == [runner.CHUNK, runner.CHUNK, 3]
    assert all([e["name"] for e in entries] == ["bfs", "srah"] for _, entries, _ in grid)
    assert sum(len(w) for p, e, w in blocks if e[0]["name"] == "rrtstar") == len(
        scenario.points) * (2 * runner.CHUNK + 3)
    point, entries, work = grid[-1]
    rows = runner.run_block(scenario.name, point, entries, work)
    expected = [r for e in entries for r in runner.run_chunk(scenario.name, point, e, work)]
    assert len(rows) == len(expected) == 6
    for got, want in zip(rows, expected):
        for c in ("path", "events", "replan_steps"):
            assert json.loads(got[c]) == want[c]
        assert {k: v for k, v in got.items() if k not in (*TIMING, "path", "events",
                                                         "replan_steps")} == \
            {k: v for k, v in want.items() if k not in (*TIMING, "path", "events",
                                                       "replan_steps")}


class _EmptyStore:
    def done(self, name):
        return set()


def test_worlds_of_random_maps_are_shared_read_only_and_equal_to_fresh_ones():
    from srah_ompl.experiments.runner import world_for
    from srah_ompl.worlds.world import random_world

    spec = small_scenario().points[0].world
    a, b = world_for(spec, 11), world_for(spec, 11)
    assert a is b and not a.blocked.flags.writeable
    assert (a.blocked == random_world(10, 0.2, 11).blocked).all()
