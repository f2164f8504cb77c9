"""The design sweep of the shut-in hazard, re-runnable: q, the scale and phi on the design seeds.

Run from the repository root::

    python benchmarks/bench_shut_in_design.py                    # all 20,000 paired trials
    python benchmarks/bench_shut_in_design.py --trials 100       # the first 100 maps only
    python benchmarks/bench_shut_in_design.py --trials 100 --save benchmarks/results/shut_in_design.json

It runs ``scenarios/shut-in-design.toml`` (maps 1,000,000 + i, event streams 0..4; resumable:
trials already in the results folder are kept) with ``srah run`` and prints, per planner, the
success rate and the paired difference against SRAH pooled over the streams (exact McNemar
p). The held-out evaluation (``scenarios/shut-in-heldout.toml``) uses none of these seeds.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from srah_ompl.analysis.summary import oriented_pair, summarise_scenario  # noqa: E402
from srah_ompl.experiments.store import ResultStore  # noqa: E402

SCENARIO = ROOT / "scenarios" / "shut-in-design.toml"
NAME = "shut-in-design"
BASE = "srah"


def summary(store: ResultStore, trials: int | None) -> dict:
    point = summarise_scenario(store, NAME, trials)[0]
    rows = []
    for label, s in point["planners"].items():
        row = {"label": label, "n": s["n"], "success_rate": s["success_rate"],
               "plan_time_ms_mean": s["plan_time_ms_mean"]}
        pair = oriented_pair(point, label, BASE) if label != BASE else None
        if pair:
            row.update({"diff_pp": 100 * pair["diff"], "a_only": pair["a_only"],
                        "b_only": pair["b_only"], "p_value": pair["p_value"]})
        rows.append(row)
    return {"scenario": NAME, "trials_per_stream": trials, "streams": point.get("streams", 1),
            "rows": rows}


def markdown(doc: dict) -> str:
    lines = [f"Design sweep (`scenarios/shut-in-design.toml`, maps 1,000,000 + i for the first "
             f"{doc['trials_per_stream']} maps, {doc['streams']} event streams):", "",
             "| planner | trials | success % | vs srah, pp | only it / only srah | p | "
             "plan ms / trial |", "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in doc["rows"]:
        vs = (f"{r['diff_pp'] + 0.0:+.2f} | {r['a_only']} / {r['b_only']} | {r['p_value']:.2g}"
              if "diff_pp" in r else "- | - | -")
        lines.append(f"| `{r['label']}` | {r['n']} | {100 * r['success_rate']:.2f} | {vs} "
                     f"| {r['plan_time_ms_mean']:.3f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=None,
                        help="maps per stream (default: the scenario's 4,000)")
    parser.add_argument("--out", default=str(ROOT / "results" / NAME),
                        help="results folder (default: results/shut-in-design)")
    parser.add_argument("--workers", default=None, help="processes (default: all cores)")
    parser.add_argument("--save", metavar="FILE", help="also write the summary as JSON to FILE")
    args = parser.parse_args(argv)
    if args.trials is not None and args.trials < 1:
        print(f"bench_shut_in_design: --trials must be >= 1, got {args.trials}", file=sys.stderr)
        return 2
    cmd = [sys.executable, "-m", "srah_ompl", "run", str(SCENARIO), "--out", args.out, "--quiet"]
    if args.trials is not None:
        cmd += ["--trials", str(args.trials)]
    if args.workers is not None:
        cmd += ["--workers", str(args.workers)]
    done = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL)
    if done.returncode != 0:
        return done.returncode
    doc = summary(ResultStore(Path(args.out) / "results.sqlite"), args.trials)
    if args.save:
        Path(args.save).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    print(markdown(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
