"""Wall time and peak memory of `srah reproduce` (full trial counts, grid planners).

Usage: python benchmarks/bench_reproduce.py [--out DIR] [--workers K]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="results folder (default: a fresh temporary folder)")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="srah-reproduce-")
    cmd = [sys.executable, "-m", "srah_ompl", "reproduce", "--out", out, "--quiet", "--force"]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - t0
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"srah reproduce: {wall:.1f} s wall, peak resident memory of one process {peak_mb:.0f} MB")
    print(f"report: {out}/REPRODUCTION.md")


if __name__ == "__main__":
    main()
