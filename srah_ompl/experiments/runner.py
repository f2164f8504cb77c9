"""Running a scenario: trials on a process pool, any concurrent.futures executor or a Dask
cluster; results stored as they come."""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import fields, replace
from functools import lru_cache, partial
from typing import Any

from srah_ompl.base.geometry import UNIT_FRAME, MapFrame
from srah_ompl.planners.registry import is_continuous, make_planner
from srah_ompl.base.units import entry_in_cells
from srah_ompl.experiments import cluster
from srah_ompl.experiments.pool import WorkerPool
from srah_ompl.experiments.signals import POLL_S, deferred_interrupts
from srah_ompl.experiments.scenario import (
    Scenario,
    ScenarioError,
    ScenarioPoint,
    WorldSpec,
    canonical,
)
from srah_ompl.experiments.store import ResultStore
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import TrialResult, run_trial
from srah_ompl.sim.events import stream_seed
from srah_ompl.worlds.map_world import cached_map, map_world
from srah_ompl.worlds.world import World, random_world

__all__ = ["run_scenario", "run_chunk", "run_block", "world_for", "trial_seeds", "CHUNK",
           "TrialsFailed"]

#: Trials per task (one planner each): large enough to amortise inter-process traffic,
#: small enough to lose little on an interrupt. OMPL planners take far longer per trial.
CHUNK = 25
CHUNK_CONTINUOUS = 4

#: Rows of finished tasks are committed together at most this often (and always at the end
#: of a run, however it ends): a commit costs a few to tens of milliseconds of disk syncs,
#: which on a busy disk took more time than the grid trials themselves.
COMMIT_INTERVAL_S = 1.0

_RESULT_FIELDS = [f.name for f in fields(TrialResult)]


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
    """The world of the trial with ``seed`` under a scenario's world spec.

    Random maps come from a small cache of recent worlds (their ``blocked`` read-only), so
    that the planners of one trial, run one after the other, share its map."""
    if w.map is None:
        try:
            return _random_world(w, seed)
        except TypeError:  # an unhashable spec (lists read back from JSON): not cached
            pass
    return _world(w, seed)


@lru_cache(maxsize=512)
def _random_world(w: WorldSpec, seed: int) -> World:
    world = _world(w, seed)
    world.blocked.flags.writeable = False  # shared by every planner of the trial
    return world


def _world(w: WorldSpec, seed: int) -> World:
    if w.map is not None:
        world = map_world(w.map, seed, start=w.start, goal=w.goal, goal_radius=w.goal_radius,
                          unknown_free=w.unknown_free, robot_radius=w.robot_radius)
    else:
        world = random_world(w.size, w.density, seed, obstacles=w.obstacles, start=w.start,
                             goal=w.goal, goal_radius=w.goal_radius)
    if w.start_yaw is None and w.goal_yaw is None and w.goal_yaw_tolerance is None:
        return world
    tol = 0.1 if w.goal_yaw_tolerance is None else w.goal_yaw_tolerance
    return replace(world, start_yaw=w.start_yaw, goal_yaw=w.goal_yaw, goal_yaw_tolerance=tol)


def frame_of(w: WorldSpec) -> MapFrame:
    """The map frame of a scenario's world (the unit frame for random maps)."""
    if w.map is None:
        return UNIT_FRAME
    return cached_map(w.map, unknown_free=w.unknown_free).frame


def run_chunk(
    scenario: str, point: ScenarioPoint, entry: dict[str, Any], work: list[tuple[int, ...]],
) -> list[dict[str, Any]]:
    """Run one planner on trials of one sweep point; return the rows.

    ``work`` holds ``(trial, seed)`` (stream 0) or ``(trial, seed, stream)`` items, ``seed``
    being the trial's seed (base seed + trial index); :func:`trial_seeds` gives the map and
    event seeds. Every planner of a trial sees the same world and the same event field, so a
    row depends only on (point, planner entry, seed, stream): the same whatever process runs
    it. The entry's lengths are in map units (:func:`srah_ompl.base.units.entry_in_cells`).
    """
    frame = frame_of(point.world)
    planner = make_planner(entry_in_cells(entry, frame))
    dynamics = point.dynamics.in_cells(frame.resolution)
    rows = []
    for item in work:
        trial, seed = item[0], item[1]
        stream = item[2] if len(item) > 2 else 0
        map_seed, event_seed = trial_seeds(seed, stream, point.independent_maps)
        result = run_trial(world_for(point.world, map_seed), dynamics, planner, event_seed,
                           point.t_max)
        rows.append({"scenario": scenario, "point": point.index, "label": entry["label"],
                     "planner": entry["name"], "trial": trial, "stream": stream, "seed": seed,
                     **_result_columns(result)})
    return rows


def _result_columns(result: TrialResult) -> dict[str, Any]:
    """A trial result's fields by name, in their order: its own attribute dict (a
    TrialResult holds its fields alone), read in one step rather than field by field."""
    columns = vars(result)
    if len(columns) != len(_RESULT_FIELDS):  # an attribute of its own was added: fields only
        return {name: getattr(result, name) for name in _RESULT_FIELDS}
    return columns


def run_block(
    scenario: str, point: ScenarioPoint, entries: list[dict[str, Any]],
    work: list[tuple[int, ...]],
) -> list[dict[str, Any]]:
    """:func:`run_chunk` of every planner entry in turn on the same trials (so that each
    trial's map is drawn once), with the rows' list columns already as the JSON text the
    store keeps (encoded here, in the worker, not by the process that stores them)."""
    rows = [row for entry in entries for row in run_chunk(scenario, point, entry, work)]
    for row in rows:
        for c in _JSON_FIELDS:
            row[c] = json.dumps(row[c])
    return rows


_JSON_FIELDS = ("path", "events", "replan_steps")


def _blocks(tasks: list) -> list[tuple[ScenarioPoint, list[dict], list]]:
    """Tasks (point, entry, work) as blocks (point, entries, work): the grid planners' tasks
    of one point on the same trials together, in the order of their first task;
    continuous planners' tasks alone (each of their trials takes long already)."""
    out: list[tuple[ScenarioPoint, list[dict], list]] = []
    where: dict[tuple, int] = {}
    for point, entry, work in tasks:
        key = (point.index, tuple(work))
        if is_continuous(entry["name"]) or key not in where:
            if not is_continuous(entry["name"]):
                where[key] = len(out)
            out.append((point, [entry], work))
        else:
            out[where[key]][1].append(entry)
    return out


def _pending(scenario: Scenario, store: ResultStore) -> list[tuple[ScenarioPoint, dict, list]]:
    """Tasks (point, planner entry, [(trial, seed, stream)]) for every trial not yet stored,
    over every replication stream of the scenario."""
    done = store.done(scenario.name)
    out = []
    for point in scenario.points:
        for entry in scenario.planners:
            work = [(t, scenario.seed + t, k) for k in range(scenario.replications)
                    for t in range(scenario.trials_of(entry["label"]))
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


class TrialsFailed(RuntimeError):
    """Tasks that failed on a cluster, after their retries; the other trials are stored."""

    def __init__(self, failures: list[tuple[str, str]]) -> None:
        self.failures = failures  # (which trials, why)
        lines = "\n".join(f"  {where}: {why}" for where, why in failures)
        super().__init__(
            f"{len(failures)} task{'s' * (len(failures) != 1)} failed; the other trials are "
            f"stored, these are not:\n{lines}\nRun the same command again to retry them")


def _describe_task(point: ScenarioPoint, entry: dict, work: list) -> str:
    where = f"{entry['label']}, point {point.index}"
    if point.params:
        where += " (" + ", ".join(f"{k}={v}" for k, v in point.params.items()) + ")"
    first, last = work[0][0], work[-1][0]
    return where + (f", trial {first}" if len(work) == 1 else
                    f", trials {first}-{last} ({len(work)} trials)")


#: Grid trials per task on a cluster. A grid trial takes about 0.1-3 ms and a Dask task
#: costs milliseconds of scheduling and transfer: on 2 local workers, tasks of CHUNK trials
#: ran 10-35% slower than the process pool, tasks of 200 within its noise. A task of 200
#: is still under a second of work to lose with a worker, and a few percent of a sweep's bar.
CLUSTER_CHUNK = 200


def _coarsen(tasks: list, size: int) -> list:
    """Merge consecutive grid tasks of one point and planner into tasks of up to ``size``
    trials; continuous tasks are left alone (each of their trials takes long already)."""
    out: list = []
    for point, entry, work in tasks:
        if (out and not is_continuous(entry["name"]) and out[-1][0].index == point.index
                and out[-1][1]["label"] == entry["label"]
                and len(out[-1][2]) + len(work) <= size):
            out[-1] = (point, entry, out[-1][2] + list(work))
        else:
            out.append((point, entry, list(work)))
    return out


def _cluster_chunk(tasks: list, workers: int) -> int:
    """CLUSTER_CHUNK, or fewer trials when that would leave the workers under 4 tasks each."""
    grid_trials = sum(len(w) for _, e, w in tasks if not is_continuous(e["name"]))
    return max(CHUNK, min(CLUSTER_CHUNK, grid_trials // (4 * workers)))


def _run_on_cluster(client: Any, scenario: Scenario, tasks: list, commit, started) -> None:
    cluster.warm_workers(client, partial(_warm_up, scenario))
    tasks = _coarsen(tasks, _cluster_chunk(tasks, cluster.worker_count(client)))
    started()
    failures = cluster.run_tasks(
        client, run_chunk, [(scenario.name, point, entry, work) for point, entry, work in tasks],
        lambda i, rows: commit(rows))
    if failures:
        raise TrialsFailed([(_describe_task(*tasks[i]), cluster.describe_failure(exc))
                            for i, exc in sorted(failures)])


def _run_on_executor(executor: Any, scenario: Scenario, tasks: list, commit, stop) -> None:
    futures = [executor.submit(run_block, scenario.name, point, entries, work)
               for point, entries, work in _blocks(tasks)]
    order = {f: i for i, f in enumerate(futures)}
    try:
        with deferred_interrupts() as check:  # Ctrl-C and SIGTERM between commits only
            pending = set(futures)
            while pending:
                done, pending = cf.wait(pending, timeout=POLL_S,
                                        return_when=cf.FIRST_COMPLETED)
                for future in sorted(done, key=order.__getitem__):
                    commit(future.result())
                check()
    except BaseException:
        if stop is not None:
            # Our pool: its workers are killed and its own shutdown cancels what is left, in
            # the executor's thread. A future cancelled here instead may still be in the
            # executor's list when it sees the workers gone, and Python 3.11's executor then
            # fails in that thread setting the cancelled future's exception (a traceback).
            stop()
        else:
            for f in futures:
                f.cancel()
        raise


def run_scenario(
    scenario: Scenario,
    store: ResultStore,
    *,
    workers: int | None = None,
    executor: cf.Executor | None = None,
    client: Any = None,
    force: bool = False,
    on_progress: Callable[[int, int], None] | None = None,
) -> int:
    """Run every trial of ``scenario`` not yet in ``store``; return how many rows were added.

    Trials go to ``client`` (a ``distributed.Client``: the cluster's workers), to
    ``executor`` (any :class:`concurrent.futures.Executor`), or to a process pool of
    ``workers`` processes (default: all cores; never more than there are tasks; 1 runs in
    this process). The pool's workers end when this process ends, however it ends. Rows
    are committed here as tasks finish (those of the first task at once, then together at
    most every :data:`COMMIT_INTERVAL_S`, and what is left when the run ends, however it
    ends), so an interrupted run loses at most the tasks in flight, and the next run resumes
    from there. ``on_progress(n, total)`` is called with 0 when the trials start, then with
    the row count of each commit.

    Raises ScenarioError when the store holds results of a different scenario under the same
    name (unless ``force``); on a cluster, TrialsFailed after the run when tasks failed there
    (the other rows are stored) and ClusterError when the scheduler is lost.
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
    added = 0

    def started() -> None:
        if on_progress:
            on_progress(0, total)

    pending: list[dict[str, Any]] = []
    last_commit = -math.inf

    def flush() -> None:
        nonlocal added, last_commit
        if pending:
            rows = list(pending)
            store.add_trials(rows)
            pending.clear()
            added += len(rows)
            if on_progress:
                on_progress(len(rows), total)
        last_commit = time.monotonic()

    def commit(rows: list[dict[str, Any]]) -> None:
        pending.extend(rows)
        if time.monotonic() - last_commit >= COMMIT_INTERVAL_S:
            flush()

    if not tasks:
        started()
        return 0
    try:
        _run_tasks(scenario, tasks, workers, executor, client, commit, started)
    except BaseException:
        try:
            flush()  # what finished before the interrupt or the failure is kept
        except Exception:  # noqa: BLE001 - the first error is the one to report
            pass
        raise
    flush()
    return added


def _run_tasks(scenario: Scenario, tasks: list, workers: int | None, executor: Any,
               client: Any, commit: Callable, started: Callable) -> None:
    """Run ``tasks`` where :func:`run_scenario` was told to, passing their rows to ``commit``."""
    if client is not None:
        _run_on_cluster(client, scenario, tasks, commit, started)
        return
    _warm_up(scenario)  # before the pool forks, so that every worker starts warm
    if executor is not None:
        started()
        _run_on_executor(executor, scenario, tasks, commit, None)
        return
    workers = min(workers or os.cpu_count() or 1, len(tasks))
    started()
    if workers == 1:
        for point, entries, work in _blocks(tasks):
            commit(run_block(scenario.name, point, entries, work))
        return
    with WorkerPool(workers) as pool:
        _run_on_executor(pool, scenario, tasks, commit, pool.stop)
