"""Running a scenario: trials on any concurrent.futures executor, results stored as they come."""

from __future__ import annotations

import concurrent.futures as cf
import os
import signal
from collections.abc import Callable
from dataclasses import asdict, replace
from typing import Any

from srah_ompl.base.registry import is_continuous, make_planner
from srah_ompl.experiments.scenario import (
    Scenario,
    ScenarioError,
    ScenarioPoint,
    WorldSpec,
    canonical,
)
from srah_ompl.experiments.store import ResultStore
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import run_trial
from srah_ompl.sim.events import stream_seed
from srah_ompl.worlds.map_world import map_world
from srah_ompl.worlds.world import World, random_world

__all__ = ["run_scenario", "run_chunk", "world_for", "trial_seeds", "CHUNK"]

#: Trials per task (one planner each): large enough to amortise inter-process traffic,
#: small enough to lose little on an interrupt. OMPL planners take far longer per trial.
CHUNK = 25
CHUNK_CONTINUOUS = 4


def trial_seeds(seed: int, stream: int = 0, independent_maps: bool = False) -> tuple[int, int]:
    """(map seed, event seed) of the trial with seed ``seed`` in replication stream ``stream``.

    The events of stream k come from ``stream_seed(seed, k)``; the map from ``seed`` (every
    stream on the same maps) or, with ``independent_maps``, from the stream seed too. Stream
    0 is the unreplicated trial: both seeds are ``seed``.

    >>> trial_seeds(5)
    (5, 5)
    >>> trial_seeds(5, 2)[0], trial_seeds(5, 2)[1] == stream_seed(5, 2)
    (5, True)
    >>> trial_seeds(5, 2, independent_maps=True) == (stream_seed(5, 2),) * 2
    True
    """
    events = stream_seed(seed, stream)
    return (events if independent_maps else seed), events


def world_for(w: WorldSpec, seed: int) -> World:
    """The world of the trial with ``seed`` under a scenario's world spec."""
    if w.map is not None:
        return map_world(w.map, seed, start=w.start, goal=w.goal, goal_radius=w.goal_radius,
                         unknown_free=w.unknown_free)
    return random_world(w.size, w.density, seed, obstacles=w.obstacles, start=w.start,
                        goal=w.goal, goal_radius=w.goal_radius)


def run_chunk(
    scenario: str, point: ScenarioPoint, entry: dict[str, Any], work: list[tuple[int, ...]],
) -> list[dict[str, Any]]:
    """Run one planner on trials of one sweep point; return the rows.

    ``work`` holds ``(trial, seed)`` (stream 0) or ``(trial, seed, stream)`` items, ``seed``
    being the trial's seed (base seed + trial index); :func:`trial_seeds` gives the map and
    event seeds. Every planner of a trial sees the same world and the same event field, so a
    row depends only on (point, planner entry, seed, stream): the same whatever process runs
    it.
    """
    planner = make_planner(entry)
    rows = []
    for item in work:
        trial, seed = item[0], item[1]
        stream = item[2] if len(item) > 2 else 0
        map_seed, event_seed = trial_seeds(seed, stream, point.independent_maps)
        result = run_trial(world_for(point.world, map_seed), point.dynamics, planner, event_seed,
                           point.t_max)
        rows.append({"scenario": scenario, "point": point.index, "label": entry["label"],
                     "planner": entry["name"], "trial": trial, "stream": stream, "seed": seed,
                     **asdict(result)})
    return rows


def _pending(scenario: Scenario, store: ResultStore) -> list[tuple[ScenarioPoint, dict, list]]:
    """Tasks (point, planner entry, [(trial, seed, stream)]) for every trial not yet stored,
    over every replication stream of the scenario."""
    done = store.done(scenario.name)
    out = []
    for point in scenario.points:
        for entry in scenario.planners:
            work = [(t, scenario.seed + t, k) for k in range(scenario.replications)
                    for t in range(scenario.trials)
                    if (point.index, entry["label"], k, t) not in done]
            size = CHUNK_CONTINUOUS if is_continuous(entry["name"]) else CHUNK
            out.extend((point, entry, work[i:i + size]) for i in range(0, len(work), size))
    return out


def _warm_up(scenario: Scenario) -> None:
    """Compile the search kernels once in this process, before any worker is forked."""
    tiny = replace(scenario.points[0], world=WorldSpec(size=4, density=0.0),
                   dynamics=Dynamics(p_dyn=0.5), t_max=8)
    for entry in scenario.planners:
        run_chunk(scenario.name, tiny, entry, [(0, 0)])


def _ignore_interrupts() -> None:
    """Worker initialiser: Ctrl-C goes to the main process, which stops the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_workers(executor: cf.Executor) -> None:
    # ProcessPoolExecutor has no public way to stop tasks that are running.
    for process in list((getattr(executor, "_processes", None) or {}).values()):
        process.terminate()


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
    total = sum(len(work) for _, _, work in tasks)
    if on_progress:
        on_progress(0, total)
    if not tasks:
        return 0
    _warm_up(scenario)
    workers = workers or os.cpu_count() or 1
    own = executor is None and workers > 1
    if own:
        executor = cf.ProcessPoolExecutor(max_workers=workers, initializer=_ignore_interrupts)
    added = 0
    try:
        if executor is None:
            for point, entry, work in tasks:
                rows = run_chunk(scenario.name, point, entry, work)
                store.add_trials(rows)
                added += len(rows)
                if on_progress:
                    on_progress(len(rows), total)
        else:
            futures = [executor.submit(run_chunk, scenario.name, point, entry, work)
                       for point, entry, work in tasks]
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
                if own:
                    _stop_workers(executor)
                raise
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return added
