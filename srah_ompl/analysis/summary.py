"""Per-planner summaries and paired comparisons of a scenario's stored trials."""

from __future__ import annotations

import copy
import itertools
import json
import os
from collections import Counter
from typing import Any

import numpy as np

from srah_ompl.analysis.paper import ASTAR_RISK
from srah_ompl.analysis.stats import (
    bootstrap_mean_ci,
    mcnemar_exact,
    mean_std,
    paired_counts,
    paired_difference_ci,
    stream_spread,
    wilson_interval,
)
from srah_ompl.base.units import unit_name
from srah_ompl.experiments.runner import frame_of
from srah_ompl.experiments.scenario import WorldSpec
from srah_ompl.experiments.store import ResultStore

__all__ = ["summarise_planner", "summarise_point", "summarise_scenario", "oriented_pair",
           "path_quality", "trial_key", "kept_summaries", "keep_summaries", "PAIRED_METRICS",
           "map_unit"]

#: Per-trial quantities compared on the trials that every compared planner solved.
PAIRED_METRICS = ("steps", "cost", "risk_exposure")


def trial_key(row: dict[str, Any]) -> tuple[int, int]:
    """A trial's identity within a sweep point: (replication stream, trial index)."""
    return (row.get("stream", 0), row["trial"])


def _metric(row: dict[str, Any], key: str) -> float:
    if key == "cost":  # J = integral of (1 + phi) ds along the executed path
        return row["distance"] + (row.get("risk_integral") or 0.0)
    return float(row[key])


def _clean(x: float) -> float | None:
    return None if x is None or not np.isfinite(x) else float(x)


def summarise_planner(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The summary of one planner's trials (the keys of ``srah run --json``, plus intervals)."""
    n = len(rows)
    wins = [r for r in rows if r["success"]]
    k = len(wins)
    lo, hi = wilson_interval(k, n)
    steps = [r["steps"] for r in wins]
    times = [r["plan_time_ms"] for r in rows]
    replans = [r["replans"] for r in rows]
    s_mean, s_std = mean_std(steps)
    t_mean, t_std = mean_std(times)
    out = {
        "n": n, "successes": k, "success_rate": k / n if n else None,
        "ci_low": lo, "ci_high": hi,
        "steps_mean": _clean(s_mean), "steps_std": _clean(s_std),
        "plan_time_ms_mean": _clean(t_mean), "plan_time_ms_std": _clean(t_std),
        "replans_mean": _clean(float(np.mean(replans))) if n else None,
        "failures": dict(sorted(Counter(r["failure"] for r in rows if r["failure"]).items())),
    }
    for key, values in (("steps", steps), ("plan_time_ms", times), ("replans", replans)):
        a, b = bootstrap_mean_ci(values)
        out[f"{key}_ci"] = [_clean(a), _clean(b)]
    out["plan_time_ms_median"] = _clean(float(np.median(times))) if n else None
    for key in ("risk_exposure", "distance", "risk_integral", "min_clearance"):
        vals = [r[key] for r in wins if r.get(key) is not None]
        out[f"{key}_mean"] = _clean(float(np.mean(vals))) if vals else None
    # J = integral of (1 + phi) ds along the executed path, over this planner's own successes
    # (a selection: compare planners on common_solved or a pair's both_solved instead)
    out["cost_mean"] = (None if out["distance_mean"] is None or out["risk_integral_mean"] is None
                        else out["distance_mean"] + out["risk_integral_mean"])
    return out


def _both_solved(ra: dict, rb: dict) -> dict[str, Any]:
    """Means of a and b and of their paired difference over the trials both solved."""
    keys = sorted(k for k in set(ra) & set(rb) if ra[k]["success"] and rb[k]["success"])
    out: dict[str, Any] = {"n": len(keys)}
    for m in PAIRED_METRICS:
        va = [_metric(ra[k], m) for k in keys]
        vb = [_metric(rb[k], m) for k in keys]
        d = [x - y for x, y in zip(va, vb)]
        lo, hi = bootstrap_mean_ci(d) if d else (None, None)
        out[m] = {"a": _clean(float(np.mean(va))) if va else None,
                  "b": _clean(float(np.mean(vb))) if vb else None,
                  "diff": _clean(float(np.mean(d))) if d else None,
                  "diff_ci": [_clean(lo), _clean(hi)]}
    return out


def _pair_table(ra: dict, rb: dict, keys) -> dict[str, Any]:
    counts = paired_counts([bool(ra[k]["success"]) for k in keys],
                           [bool(rb[k]["success"]) for k in keys])
    d, lo, hi = paired_difference_ci(counts["both"], counts["a_only"], counts["b_only"],
                                     counts["neither"])
    return {"n": len(keys), **counts, "p_value": mcnemar_exact(counts["a_only"], counts["b_only"]),
            "diff": _clean(d), "diff_ci": [lo, hi]}


def _paired(by_label: dict[str, list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """Every pair of labels on the trials both ran, keyed by (stream, trial).

    Pooled over replication streams: the exact McNemar test on the summed discordant pairs
    (:func:`~srah_ompl.analysis.stats.stratified_mcnemar`) and Newcombe's interval of the
    pooled paired difference; with several streams also each stream's table and the spread
    of the difference over streams.
    """
    out = []
    keyed = {label: {trial_key(r): r for r in rows} for label, rows in by_label.items()}
    for a, b in itertools.combinations(by_label, 2):
        ra, rb = keyed[a], keyed[b]
        common = sorted(ra.keys() & rb.keys())
        entry = {"a": a, "b": b, **_pair_table(ra, rb, common)}
        by_stream = {st: list(ks) for st, ks in itertools.groupby(common, key=lambda k: k[0])}
        entry["streams"] = len(by_stream)
        if len(by_stream) > 1:
            per = [{"stream": st, **_pair_table(ra, rb, ks)} for st, ks in by_stream.items()]
            spread = stream_spread(per)
            entry["per_stream"] = per
            entry["spread"] = {k: (_clean(v) if isinstance(v, float) else v)
                               for k, v in spread.items() if k not in ("diffs", "p_values")}
        entry["both_solved"] = _both_solved(ra, rb)
        out.append(entry)
    return out


def _neg(ci):
    return [None if ci[1] is None else -ci[1], None if ci[0] is None else -ci[0]]


def _flip_table(t: dict[str, Any]) -> dict[str, Any]:
    return {**t, "a_only": t["b_only"], "b_only": t["a_only"],
            "diff": None if t["diff"] is None else -t["diff"], "diff_ci": _neg(t["diff_ci"])}


def oriented_pair(summary: dict[str, Any], a: str, b: str) -> dict[str, Any] | None:
    """The paired comparison of ``a`` with ``b`` in a point summary, oriented a-then-b."""
    for p in summary["paired"]:
        if (p["a"], p["b"]) == (a, b):
            return p
        if (p["a"], p["b"]) == (b, a):
            out = {**_flip_table(p), "a": a, "b": b}
            if "per_stream" in p:
                out["per_stream"] = [_flip_table(t) for t in p["per_stream"]]
                sp = dict(p["spread"])
                for k in ("mean", "min", "max"):
                    sp[k] = None if sp[k] is None else -sp[k]
                sp["min"], sp["max"] = sp["max"], sp["min"]
                sp["sign"] = -sp["sign"]
                out["spread"] = sp
            if "both_solved" in p:
                bs = {"n": p["both_solved"]["n"]}
                for m in PAIRED_METRICS:
                    v = p["both_solved"][m]
                    bs[m] = {"a": v["b"], "b": v["a"],
                             "diff": None if v["diff"] is None else -v["diff"],
                             "diff_ci": _neg(v["diff_ci"])}
                out["both_solved"] = bs
            return out
    return None


def common_solved(by_label: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """Per-planner means of steps, path cost J and risk exposure over the trials that every
    planner of ``by_label`` solved (so each mean is over the same trials), and their number."""
    solved = [{trial_key(r): r for r in rows if r["success"]} for rows in by_label.values()]
    keys = sorted(set.intersection(*(set(s) for s in solved))) if solved else []
    out: dict[str, Any] = {"n": len(keys), "labels": list(by_label), "means": {}}
    for label, rows in zip(by_label, solved):
        out["means"][label] = {
            m: (_clean(float(np.mean([_metric(rows[k], m) for k in keys]))) if keys else None)
            for m in PAIRED_METRICS}
    return out


def summarise_point(store: ResultStore, scenario: str, point: int,
                    params: dict[str, Any], trials: int | None = None) -> dict[str, Any]:
    """Summary of one sweep point: per-planner statistics and every pairwise McNemar test.

    ``trials`` limits the summary to trial indices below it (as run with ``--trials``).
    Summaries of a database opened read-only are kept (a copy is returned) for as long as
    the file is unchanged, so that the figures and the report compute each one once.
    """
    key = _memo_key(store, scenario, point, params, trials)
    if key is not None and key in _MEMO:
        return copy.deepcopy(_MEMO[key])
    out = _summarise_point(store, scenario, point, params, trials)
    if key is not None:
        if len(_MEMO) >= 256:
            _MEMO.clear()
        _MEMO[key] = copy.deepcopy(out)
    return out


_MEMO: dict[tuple, dict[str, Any]] = {}


def kept_summaries() -> dict[tuple, dict[str, Any]]:
    """The point summaries kept by :func:`summarise_point` in this process (to hand to
    another process working on the same read-only database)."""
    return dict(_MEMO)


def keep_summaries(kept: dict[tuple, dict[str, Any]]) -> None:
    """Keep summaries that :func:`kept_summaries` gave in another process."""
    _MEMO.update(kept)


def _memo_key(store: ResultStore, scenario: str, point: int, params: dict[str, Any],
              trials: int | None) -> tuple | None:
    """What identifies a point summary of a read-only database: the file (path, size and
    modification time) and the arguments; None when it cannot be kept."""
    if not store.readonly:
        return None
    try:
        st = os.stat(store.path)
        return (str(store.path.resolve()), st.st_size, st.st_mtime_ns, scenario, point,
                json.dumps(params, sort_keys=True, default=repr), trials)
    except (OSError, TypeError, ValueError):
        return None


def _summarise_point(store: ResultStore, scenario: str, point: int,
                     params: dict[str, Any], trials: int | None) -> dict[str, Any]:
    by_label: dict[str, list[dict[str, Any]]] = {lb: [] for lb in store.labels(scenario, point)}
    for row in store.trials(scenario, point):
        if trials is None or row["trial"] < trials:
            by_label.setdefault(row["label"], []).append(row)
    by_label = {k: v for k, v in by_label.items() if v}
    streams = sorted({r.get("stream", 0) for rows in by_label.values() for r in rows})
    return {
        "scenario": scenario, "params": params, "streams": len(streams),
        "planners": {lb: summarise_planner(rows) for lb, rows in by_label.items()},
        "paired": _paired(by_label),
        "common_solved": common_solved(by_label),
    }


def summarise_scenario(store: ResultStore, scenario: str,
                       trials: int | None = None) -> list[dict[str, Any]]:
    """Summaries of every point of a stored scenario, in sweep order."""
    return [summarise_point(store, scenario, p, params, trials)
            for p, params, _ in store.points(scenario)]


def path_quality(store: ResultStore, scenario: str, point: int = 0,
                 reference: str = ASTAR_RISK) -> dict[str, dict[str, Any]]:
    """Each planner's executed path against ``reference`` on the trials both solved.

    Per label: ``n`` (trials both solved), ``cost_ratio`` (J / J of the reference, J the
    integral of 1 + phi along the path) and ``length_ratio`` as mean with bootstrap 95%
    interval, and the mean risk integral of both. Meant for static scenarios, where the
    executed path is the planned one.
    """
    rows: dict[str, dict[tuple[int, int], dict[str, Any]]] = {}
    for row in store.trials(scenario, point):
        if row["success"]:
            rows.setdefault(row["label"], {})[trial_key(row)] = row
    ref = rows.get(reference, {})
    out = {}
    for label in store.labels(scenario, point):
        mine = rows.get(label, {})
        common = sorted(set(mine) & set(ref))
        if not common:
            continue
        cost = [(mine[t]["distance"] + mine[t]["risk_integral"]) /
                (ref[t]["distance"] + ref[t]["risk_integral"]) for t in common]
        length = [mine[t]["distance"] / ref[t]["distance"] for t in common]
        out[label] = {
            "n": len(common),
            "cost_ratio": float(np.mean(cost)), "cost_ratio_ci": list(bootstrap_mean_ci(cost)),
            "length_ratio": float(np.mean(length)),
            "length_ratio_ci": list(bootstrap_mean_ci(length)),
            "risk": float(np.mean([mine[t]["risk_integral"] for t in common])),
            "reference_risk": float(np.mean([ref[t]["risk_integral"] for t in common])),
            "clearance": float(np.mean([mine[t]["min_clearance"] for t in common])),
        }
    return out


def map_unit(store: ResultStore, name: str, params: dict[str, Any]) -> str:
    """The length unit of a sweep point's map ("m" for a ROS map, "cells" otherwise)."""
    spec = next(sp for _, pr, sp in store.points(name) if pr == params)
    try:
        return unit_name(frame_of(WorldSpec(**spec["world"])))
    except (OSError, ValueError, TypeError):
        return "cells"
