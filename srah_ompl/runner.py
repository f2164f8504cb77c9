"""Running a scenario: trials on any concurrent.futures executor, results stored as they come."""

from __future__ import annotations

import concurrent.futures as cf
import os
from collections.abc import Callable
from dataclasses import asdict
from typing import Any

from srah_ompl.engine import run_trial
from srah_ompl.planners import make_planner
from srah_ompl.scenario import Scenario, ScenarioError, ScenarioPoint, canonical
from srah_ompl.store import ResultStore
from srah_ompl.world import random_world

__all__ = ["run_scenario", "run_chunk", "CHUNK"]

#: Trials per task: large enough to amortise inter-process traffic, small enough to lose
#: little on an interrupt.
CHUNK = 25


def _world_for(point: ScenarioPoint, seed: int):
    w = point.world
    if w.map is not None:
        from srah_ompl.map_world import map_world

        return map_world(w.map, seed, start=w.start, goal=w.goal, unknown_free=w.unknown_free)
    return random_world(w.size, w.density, seed, obstacles=w.obstacles, start=w.start, goal=w.goal)


def run_chunk(
    scenario: str, point: ScenarioPoint, entries: list[dict[str, Any]],
    work: list[tuple[int, int, list[str]]],
) -> list[dict[str, Any]]:
    """Run trials ``(trial, seed, labels)`` of one sweep point; return their result rows.

    Every planner of a trial sees the same world and the same event field, so a row depends
    only on (point, planner entry, seed): the same whatever process runs it.
    """
    planners = {e["label"]: (e, make_planner(e)) for e in entries}
    rows = []
    for trial, seed, labels in work:
        world = _world_for(point, seed)
        for label in labels:
            entry, planner = planners[label]
            result = run_trial(world, point.dynamics, planner, seed, point.t_max)
            rows.append({"scenario": scenario, "point": point.index, "label": label,
                         "planner": entry["name"], "trial": trial, "seed": seed,
                         **asdict(result)})
    return rows


def _pending(scenario: Scenario, store: ResultStore) -> list[tuple[ScenarioPoint, list]]:
    done = store.done(scenario.name)
    labels = [e["label"] for e in scenario.planners]
    out = []
    for point in scenario.points:
        work = []
        for trial in range(scenario.trials):
            todo = [lb for lb in labels if (point.index, lb, trial) not in done]
            if todo:
                work.append((trial, scenario.seed + trial, todo))
        out.extend((point, work[i:i + CHUNK]) for i in range(0, len(work), CHUNK))
    return out


def _warm_up(scenario: Scenario) -> None:
    """Compile the search kernels once in this process, before any worker is forked."""
    point = scenario.points[0]
    run_chunk(scenario.name, point, scenario.planners, [(0, scenario.seed, [e["label"] for e in scenario.planners])])


def run_scenario(
    scenario: Scenario,
    store: ResultStore,
    *,
    workers: int | None = None,
    executor: cf.Executor | None = None,
    force: bool = False,
    on_progress: Callable[[int, int], None] | None = None,
) -> int:
    """Run every trial of ``scenario`` not yet in ``store``; return how many rows were added.

    Trials go to ``executor`` (any :class:`concurrent.futures.Executor`), or to a process
    pool of ``workers`` processes (default: all cores; 1 runs in this process). Rows are
    committed as each task finishes, so an interrupted run loses at most the tasks in
    flight, and the next run resumes from there. Raises ScenarioError when the store holds
    results of a different scenario under the same name (unless ``force``).
    """
    if force:
        store.delete_scenario(scenario.name)
    conflicts = store.register(
        scenario,
        [(p.index, canonical(p.params), canonical(p.spec(scenario.seed))) for p in scenario.points],
        [(e["label"], canonical(e)) for e in scenario.planners],
    )
    if conflicts:
        raise ScenarioError(
            f"{store.path}: holds results of scenario {scenario.name!r} with different "
            f"settings ({', '.join(conflicts[:3])}{'...' if len(conflicts) > 3 else ''}); "
            "rerun with --force to replace them, or use another --out"
        )
    tasks = _pending(scenario, store)
    total = sum(len(labels) for _, work in tasks for _, _, labels in work)
    if on_progress:
        on_progress(0, total)
    if not tasks:
        return 0
    _warm_up(scenario)
    workers = workers or os.cpu_count() or 1
    own = executor is None and workers > 1
    if own:
        executor = cf.ProcessPoolExecutor(max_workers=workers)
    added = 0
    try:
        if executor is None:
            for point, work in tasks:
                rows = run_chunk(scenario.name, point, scenario.planners, work)
                store.add_trials(rows)
                added += len(rows)
                if on_progress:
                    on_progress(len(rows), total)
        else:
            futures = [executor.submit(run_chunk, scenario.name, point, scenario.planners, work)
                       for point, work in tasks]
            try:
                for future in cf.as_completed(futures):
                    rows = future.result()
                    store.add_trials(rows)
                    added += len(rows)
                    if on_progress:
                        on_progress(len(rows), total)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return added
