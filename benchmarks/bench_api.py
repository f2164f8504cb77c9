"""What one `srah_ompl.plan` call costs around the planner's own work, on the paper's maps.

    python benchmarks/bench_api.py [--maps 200] [--planner srah]

For each of the paper's 15 x 15 maps (seeds 0..N-1, rho 0.2) the whole `plan` call is timed
with `time.perf_counter` and set beside the planning time it reports (`plan_time_ms`, the
planner's own call, phi included). The ratio of the medians is the API's overhead: the
World, the planner built from the registry, the path measured in the map frame (target:
at most 2). A first untimed call loads the compiled kernels.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from machine import describe  # noqa: E402
from srah_ompl import plan, random_world  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", type=int, default=200)
    ap.add_argument("--planner", default="srah")
    args = ap.parse_args()
    worlds = [random_world(15, 0.2, seed) for seed in range(args.maps)]
    plan(worlds[0], planner=args.planner)
    total, own = [], []
    for w in worlds:
        t0 = time.perf_counter()
        r = plan(w, planner=args.planner)
        total.append((time.perf_counter() - t0) * 1e3)
        own.append(r.plan_time_ms)
    print(f"machine: {describe()}")
    print(f"{args.planner} on {args.maps} paper maps: plan() {statistics.median(total) * 1e3:.1f} us, "
          f"the planner's own {statistics.median(own) * 1e3:.1f} us (medians); "
          f"ratio {statistics.median(total) / statistics.median(own):.2f} (target <= 2)")


if __name__ == "__main__":
    main()
