"""Wall time, CPU time and peak memory of `srah reproduce` (full trial counts, grid planners).

Usage: python benchmarks/bench_reproduce.py [--out DIR] [--workers K] [--reuse]

With ``--reuse`` and a DIR that holds a full run, the stored trials are kept (no
``--force``), so what is timed is the figures and the report alone.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import describe  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="results folder (default: a fresh temporary folder)")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--reuse", action="store_true",
                        help="keep the trials stored in --out DIR: time the figures and report")
    args = parser.parse_args()
    if args.reuse and not args.out:
        parser.error("--reuse needs --out DIR, a folder that holds a run")
    out = args.out or tempfile.mkdtemp(prefix="srah-reproduce-")
    cmd = [sys.executable, "-m", "srah_ompl", "reproduce", "--out", out, "--quiet"]
    cmd += [] if args.reuse else ["--force"]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    print(f"machine: {describe()}")
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - t0
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = usage.ru_utime + usage.ru_stime  # the command and its workers
    peak_mb = usage.ru_maxrss / 1024
    print(f"srah reproduce: {wall:.1f} s wall, {cpu:.1f} s CPU (all processes), peak "
          f"resident memory of one process {peak_mb:.0f} MB")
    print(f"machine after the run: {describe()}")
    print(f"report: {out}/REPRODUCTION.md")


if __name__ == "__main__":
    main()
