"""Export stored trials as OMPL benchmark logs, for ``ompl_benchmark_statistics`` and Planner Arena.

The log layout is the one OMPL's ``ompl::tools::Benchmark`` writes and its
``ompl_benchmark_statistics`` script parses: one experiment per file (here: one sweep point
of one scenario), one planner per label, one run per trial. Each run carries ``solved`` and
``time`` (planning seconds summed over the trial's plans), which Planner Arena's views need,
plus this project's metrics; ``distance`` is in the map's units, named by the experiment
property ``length_unit`` ("m" on a ROS map, "cells" otherwise).
"""

from __future__ import annotations

import datetime
import json
import math
import platform
from pathlib import Path
from typing import Any

from srah_ompl.base.files import write_replacing
from srah_ompl.base.names import file_name_part
from srah_ompl.base.units import unit_name
from srah_ompl.experiments.runner import frame_of
from srah_ompl.experiments.scenario import WorldSpec
from srah_ompl.experiments.store import ResultStore
from srah_ompl.sim.engine import FAILURE_REASONS

__all__ = ["write_benchmark_log", "export_ompl", "RUN_PROPERTIES"]

_FAILURES = ("none",) + FAILURE_REASONS

#: (log property name, SQL type, how to read it from a trial row)
RUN_PROPERTIES: tuple[tuple[str, str, Any], ...] = (
    ("solved", "BOOLEAN", lambda r: int(bool(r["success"]))),
    ("time", "REAL", lambda r: r["plan_time_ms"] / 1000.0),
    ("failure", "ENUM", lambda r: _FAILURES.index(r["failure"] or "none")),
    ("steps", "INTEGER", lambda r: r["steps"]),
    ("distance", "REAL", lambda r: r["distance"]),
    ("replans", "INTEGER", lambda r: r["replans"]),
    ("plans", "INTEGER", lambda r: r["plans"]),
    ("expanded", "INTEGER", lambda r: r["expanded"]),
    ("risk_exposure", "REAL", lambda r: r["risk_exposure"]),
    ("trial", "INTEGER", lambda r: r["trial"]),
    ("seed", "INTEGER", lambda r: r["seed"]),
)


def _value(v: Any) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "nan"
    return repr(v) if isinstance(v, float) else str(v)


def _length_unit(spec: dict[str, Any]) -> str:
    """The unit of the distances of a stored point: "m" on a ROS map, "cells" otherwise."""
    try:
        return unit_name(frame_of(WorldSpec(**spec["world"])))
    except (OSError, ValueError, TypeError, KeyError):
        return "cells"


def write_benchmark_log(store: ResultStore, scenario: str, point: int, path: str | Path) -> int:
    """Write one sweep point of a stored scenario as an OMPL benchmark log; return its runs."""
    points = {p: (params, spec) for p, params, spec in store.points(scenario)}
    params, spec = points[point]
    labels = store.labels(scenario, point)
    rows = {lb: list(store.trials(scenario, point, lb)) for lb in labels}
    runs = max((len(v) for v in rows.values()), default=0)
    unit = _length_unit(spec)
    lines = [
        "OMPL version 2.0.1",
        f"Experiment {scenario}-p{point}",
        f"{len(params) + 1} experiment properties",
        *(f"{k} {'REAL' if isinstance(v, (int, float)) and not isinstance(v, bool) else 'VARCHAR(128)'}"
          f" = {v}" for k, v in params.items()),
        f"length_unit VARCHAR(128) = {unit}",
        f"Running on {platform.node().split()[0] if platform.node() else 'localhost'}",
        f"Starting at {datetime.datetime.now():%Y-%m-%d %H:%M:%S}",
        "<<<|",
        json.dumps({"scenario": scenario, "params": params, "spec": spec}, sort_keys=True),
        "|>>>",
        f"{spec.get('seed', 0)} is the random seed",
        "0 seconds per run",
        "0 MB per run",
        f"{runs} runs per planner",
        f"{sum(r['plan_time_ms'] for v in rows.values() for r in v) / 1000.0!r} seconds spent to collect the data",
        "1 enum type",
        "failure|" + "|".join(_FAILURES),
        f"{len(labels)} planners",
    ]
    specs = store.planner_specs(scenario, point)
    for label in labels:
        pspec = specs[label]
        settings = [f"{k} = {v}" for k, v in sorted(pspec.items())]
        lines += [label, f"{len(settings)} common properties", *settings,
                  f"{len(RUN_PROPERTIES)} properties for each run",
                  *(f"{name} {kind}" for name, kind, _ in RUN_PROPERTIES),
                  f"{len(rows[label])} runs"]
        lines += ["".join(f"{_value(get(r))}; " for _, _, get in RUN_PROPERTIES) for r in rows[label]]
        lines.append(".")
    write_replacing(path, "\n".join(lines) + "\n")
    return sum(len(v) for v in rows.values())


def export_ompl(results_dir: str | Path, out: str | Path,
                scenario: str | None = None) -> list[Path]:
    """Write DIR/results.sqlite as OMPL benchmark logs.

    One point in the selection: ``out`` itself; several: ``<out stem>-<scenario>-p<point>.log``
    beside it, one per point. Raises ValueError when there is no database or no such scenario.
    """
    db = Path(results_dir) / "results.sqlite"
    if not db.is_file():
        raise ValueError(f"{results_dir}: no results.sqlite in this folder")
    out = Path(out)
    with ResultStore(db, readonly=True) as store:
        names = store.scenario_names()
        if scenario is not None and scenario not in names:
            raise ValueError(f"{db}: no scenario {scenario!r}; it holds {', '.join(names) or 'none'}")
        selected = [(s, p) for s in ([scenario] if scenario else names)
                    for p, _, _ in store.points(s)]
        if not selected:
            raise ValueError(f"{db}: holds no results")
        paths = [out] if len(selected) == 1 else [
            out.with_name(f"{out.stem}-{file_name_part(s)}-p{p}{out.suffix or '.log'}") for s, p in selected]
        for (s, p), path in zip(selected, paths):
            write_benchmark_log(store, s, p, path)
    return paths
