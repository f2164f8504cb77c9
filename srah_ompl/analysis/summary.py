"""Per-planner summaries and paired comparisons of a scenario's stored trials."""

from __future__ import annotations

import itertools
from collections import Counter
from typing import Any

import numpy as np

from srah_ompl.analysis.stats import (
    bootstrap_mean_ci,
    mcnemar_exact,
    mean_std,
    paired_counts,
    wilson_interval,
)
from srah_ompl.experiments.store import ResultStore

__all__ = ["summarise_planner", "summarise_point", "summarise_scenario", "oriented_pair",
           "path_quality"]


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
    # J = integral of (1 + phi) ds along the executed path, over successful trials
    out["cost_mean"] = (None if out["distance_mean"] is None or out["risk_integral_mean"] is None
                        else out["distance_mean"] + out["risk_integral_mean"])
    return out


def _paired(by_label: dict[str, list[dict[str, Any]]]) -> list[dict[str, Any]]:
    out = []
    for a, b in itertools.combinations(by_label, 2):
        ra = {r["trial"]: r["success"] for r in by_label[a]}
        rb = {r["trial"]: r["success"] for r in by_label[b]}
        common = sorted(set(ra) & set(rb))
        counts = paired_counts([bool(ra[t]) for t in common], [bool(rb[t]) for t in common])
        out.append({"a": a, "b": b, "n": len(common), "both": counts["both"],
                    "a_only": counts["a_only"], "b_only": counts["b_only"],
                    "neither": counts["neither"],
                    "p_value": mcnemar_exact(counts["a_only"], counts["b_only"])})
    return out


def oriented_pair(summary: dict[str, Any], a: str, b: str) -> dict[str, Any] | None:
    """The paired comparison of ``a`` with ``b`` in a point summary, oriented a-then-b."""
    for p in summary["paired"]:
        if (p["a"], p["b"]) == (a, b):
            return p
        if (p["a"], p["b"]) == (b, a):
            return {**p, "a": a, "b": b, "a_only": p["b_only"], "b_only": p["a_only"]}
    return None


def summarise_point(store: ResultStore, scenario: str, point: int,
                    params: dict[str, Any], trials: int | None = None) -> dict[str, Any]:
    """Summary of one sweep point: per-planner statistics and every pairwise McNemar test.

    ``trials`` limits the summary to trial indices below it (as run with ``--trials``).
    """
    by_label: dict[str, list[dict[str, Any]]] = {lb: [] for lb in store.labels(scenario, point)}
    for row in store.trials(scenario, point):
        if trials is None or row["trial"] < trials:
            by_label.setdefault(row["label"], []).append(row)
    by_label = {k: v for k, v in by_label.items() if v}
    return {
        "scenario": scenario, "params": params,
        "planners": {lb: summarise_planner(rows) for lb, rows in by_label.items()},
        "paired": _paired(by_label),
    }


def summarise_scenario(store: ResultStore, scenario: str,
                       trials: int | None = None) -> list[dict[str, Any]]:
    """Summaries of every point of a stored scenario, in sweep order."""
    return [summarise_point(store, scenario, p, params, trials)
            for p, params, _ in store.points(scenario)]


def path_quality(store: ResultStore, scenario: str, point: int = 0,
                 reference: str = "astar-risk") -> dict[str, dict[str, Any]]:
    """Each planner's executed path against ``reference`` on the trials both solved.

    Per label: ``n`` (trials both solved), ``cost_ratio`` (J / J of the reference, J the
    integral of 1 + phi along the path) and ``length_ratio`` as mean with bootstrap 95%
    interval, and the mean risk integral of both. Meant for static scenarios, where the
    executed path is the planned one.
    """
    rows: dict[str, dict[int, dict[str, Any]]] = {}
    for row in store.trials(scenario, point):
        if row["success"]:
            rows.setdefault(row["label"], {})[row["trial"]] = row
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
