"""Running scenarios: determinism across runs and workers, resume, --force, stored rows."""

import concurrent.futures as cf

import pytest
from conftest import small_scenario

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
