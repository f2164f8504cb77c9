"""Wall time, CPU time and peak memory of `srah reproduce` (full trial counts, grid planners).

Usage::

    python benchmarks/bench_reproduce.py [--repeat N] [--workers K] [--save FILE]
    python benchmarks/bench_reproduce.py --out DIR --reuse
    python benchmarks/bench_reproduce.py --readme benchmarks/results/reproduce.json README.md

Each of the ``--repeat`` runs (default 3) is the whole command from an empty folder; then the
last run's folder is run again, its stored trials kept, which times the figures and the report
alone. With ``--reuse`` and a DIR that holds a full run, only that second kind is timed. CPU
time is the command's and its workers' (user + system); the load average is read before each
run, since the machine is shared and an absolute time is only a rough guide. The README's
``reproduce`` block is the committed run (``benchmarks/results/reproduce.json``), rendered by
``--readme``; a test checks that the two agree.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import describe  # noqa: E402
from readme_block import output_options, save_report, write_readme_block  # noqa: E402

BLOCK = "reproduce"  # the README block (between <!-- results:reproduce --> markers)
RESULTS = Path(__file__).resolve().parent / "results" / "reproduce.json"
TARGET_S = 60.0  # the whole command, on 2 cores


def timed(out: str, workers: int | None, fresh: bool) -> dict:
    """One `srah reproduce --out OUT` (``fresh``: from an empty folder, else on its stored
    trials): wall and CPU seconds, the peak memory of one process, the load before it."""
    cmd = [sys.executable, "-m", "srah_ompl", "reproduce", "--out", out, "--quiet"]
    cmd += ["--force"] if fresh else []
    cmd += ["--workers", str(workers)] if workers else []
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "peak_mb": after.ru_maxrss / 1024, "load": load}


def readme_block(report: dict) -> str:
    """The README block: the whole command's runs and the figures and report alone."""
    runs, again = report["runs"], report["reuse"]
    wall = statistics.median(r["wall_s"] for r in runs)
    verdict = "met" if wall <= report["target_s"] else "not met"
    each = ", ".join(f"{r['wall_s']:.1f} s wall / {r['cpu_s']:.1f} s CPU (load {r['load']:.1f})"
                     for r in runs)
    return (f"Measured on {report['machine']} by `python benchmarks/bench_reproduce.py "
            f"--repeat {len(runs)}`: `srah reproduce` from an empty folder took {each}; median "
            f"{wall:.1f} s wall (target <= {report['target_s']:g} s on 2 cores: {verdict}), "
            f"peak memory of one process {max(r['peak_mb'] for r in runs):.0f} MB. The figures "
            f"and the report alone, on the stored trials: {again['wall_s']:.1f} s wall / "
            f"{again['cpu_s']:.1f} s CPU (load {again['load']:.1f}). The load average, read "
            "before each run, counts other work on the shared machine.")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="results folder (default: fresh temporary folders)")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--repeat", type=int, default=3, help="whole runs (default 3)")
    parser.add_argument("--reuse", action="store_true",
                        help="keep the trials stored in --out DIR: time the figures and report")
    output_options(parser)
    args = parser.parse_args(argv)
    if args.readme:
        return write_readme_block(*args.readme, BLOCK, readme_block, "bench_reproduce")
    if args.reuse and not args.out:
        parser.error("--reuse needs --out DIR, a folder that holds a run")
    print(f"machine: {describe()}", file=sys.stderr)
    if args.reuse:
        print(timed(args.out, args.workers, fresh=False))
        return 0
    runs = []
    for _ in range(max(1, args.repeat)):
        out = args.out or tempfile.mkdtemp(prefix="srah-reproduce-")
        runs.append(timed(out, args.workers, fresh=True))
        print(runs[-1], file=sys.stderr)
    report = {"machine": describe(), "target_s": TARGET_S, "runs": runs,
              "reuse": timed(out, args.workers, fresh=False)}
    save_report(args.save, report)
    print(readme_block(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
