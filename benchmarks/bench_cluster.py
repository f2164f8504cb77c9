"""Trial throughput on a Dask LocalCluster against the local process pool, as ratios.

Usage: python benchmarks/bench_cluster.py [--scenario NAME] [--trials N] [--repeat R]

One run measures, on the same scenario (default paper-table1-2000, grid planners):
  * 1 worker (in this process), a process pool of 2 workers, a LocalCluster of 2 workers;
  * cluster / pool throughput with 2 workers each (target >= 0.9: Dask costs little);
  * pool of 2 / 1 worker (target >= 1.6: the trials scale).
Each time runs from the first task submitted to the last result committed: the cluster's
start and the workers' warm-up are reported apart, not counted. With --repeat, the best of
R runs of each. The rows of the three runs are checked to be identical (but for times).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from srah_ompl.experiments.cluster import open_client
from srah_ompl.experiments.runner import _warm_up, run_scenario
from machine import describe  # noqa: E402
from srah_ompl.experiments.scenario import load_scenario
from srah_ompl.experiments.store import ResultStore


def timed_run(scenario, folder: Path, **where) -> tuple[float, float, list]:
    """(seconds from the first task submitted to the last result, seconds of preparation
    before it, rows) of one run into a fresh database."""
    marks: dict[str, float] = {}

    def progress(n: int, total: int) -> None:
        marks["first" if not n and "first" not in marks else "last"] = time.perf_counter()

    store = ResultStore(folder / "results.sqlite")
    t0 = time.perf_counter()
    run_scenario(scenario, store, on_progress=progress, **where)
    rows = [{k: v for k, v in r.items() if k != "plan_time_ms"}
            for r in store.trials(scenario.name, with_paths=True)]
    store.close()
    return marks["last"] - marks["first"], marks["first"] - t0, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-table1-2000")
    parser.add_argument("--trials", type=int, help="override the scenario's trial count")
    parser.add_argument("--repeat", type=int, default=1, help="best of R runs (default 1)")
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    if args.trials:
        scenario = scenario.with_trials(args.trials)
    n_trials = scenario.trials * len(scenario.points) * len(scenario.planners)
    print(f"machine: {describe()}")
    print(f"scenario: {scenario.name}, {n_trials} trials ({len(scenario.planners)} planners)")
    _warm_up(scenario)  # compile (or load) the kernels once, outside every measurement
    tmp = Path(tempfile.mkdtemp(prefix="srah-bench-cluster-"))
    best: dict[str, tuple[float, float, list]] = {}

    def keep(name: str, result: tuple[float, float, list]) -> None:
        if name not in best or result[0] < best[name][0]:
            best[name] = result

    t0 = time.perf_counter()
    with open_client(local_workers=2) as client:
        cluster_start = time.perf_counter() - t0
        for r in range(args.repeat):
            keep("1 worker", timed_run(scenario, tmp / f"one-{r}", workers=1))
            keep("pool, 2 workers", timed_run(scenario, tmp / f"pool-{r}", workers=2))
            keep("cluster, 2 workers", timed_run(scenario, tmp / f"dask-{r}", client=client))
    rows = [result[2] for result in best.values()]
    assert rows[0] == rows[1] == rows[2], "the three runs stored different rows"

    print(f"LocalCluster start: {cluster_start:.2f} s (not counted)")
    for name, (seconds, prep, _) in best.items():
        print(f"{name:<20} {seconds:7.2f} s  {n_trials / seconds:8.0f} trials/s"
              f"  (preparation before the first task {prep:.2f} s, not counted)")
    one, pool, dask = (best[k][0] for k in ("1 worker", "pool, 2 workers", "cluster, 2 workers"))
    print(f"cluster / pool throughput, 2 workers each: {pool / dask:.2f}  (target >= 0.9)")
    print(f"pool of 2 / 1 worker throughput:          {one / pool:.2f}  (target >= 1.6)")


if __name__ == "__main__":
    main()
