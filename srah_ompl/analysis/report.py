"""REPRODUCTION.md: the paper's figures beside ours, and a verdict on each of its claims."""

from __future__ import annotations

import datetime
import os
import platform
from pathlib import Path
from typing import Any

import numpy as np

from srah_ompl.analysis.paper import TABLE1, TABLE1_NAMES, TABLE1_SETUP
from srah_ompl.analysis.stats import bootstrap_mean_ci
from srah_ompl.analysis.summary import oriented_pair, path_quality, summarise_scenario
from srah_ompl.analysis.tables import format_params, planner_table
from srah_ompl.experiments.store import ResultStore

__all__ = ["write_report", "render_report", "claims", "machine_description"]

REPRODUCED, NOT_REPRODUCED, CANNOT_HOLD = "reproduced", "not reproduced", "cannot hold"
ALPHA = 0.05


def machine_description() -> str:
    """CPU model, core count and Python version of this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}"


def _ci(s: dict[str, Any]) -> str:
    return f"{_pct(s['success_rate'])} [{_pct(s['ci_low'])}, {_pct(s['ci_high'])}]"


def _paired_diff_ci(store: ResultStore, scenario: str, key: str, a: str, b: str):
    """Mean of (a - b) over trials both ran, with a bootstrap 95% interval."""
    ra = {r["trial"]: r[key] for r in store.trials(scenario, 0, a)}
    rb = {r["trial"]: r[key] for r in store.trials(scenario, 0, b)}
    d = [ra[t] - rb[t] for t in sorted(set(ra) & set(rb))]
    if not d:
        return None, (None, None)
    return float(np.mean(d)), bootstrap_mean_ci(d)


def _table1(summaries: dict[str, list], labels_of_paper: dict[str, list[str]]) -> str:
    runs = [name for name in ("paper-table1", "paper-table1-2000") if name in summaries]
    head = "| planner | paper success % | " + " | ".join(
        f"ours, {summaries[r][0]['planners'][next(iter(summaries[r][0]['planners']))]['n']} trials: success % [95% CI]"
        for r in runs) + " | paper steps | ours steps | paper plan ms | ours plan ms (mean +- std; median) | paper replans | ours replans [95% CI] |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    main = runs[-1] if runs else None
    for key, labels in labels_of_paper.items():
        paper = TABLE1[key]
        for label in labels:
            cells = [f"{TABLE1_NAMES[key]} as `{label}`", f"{paper['success']:.1f}"]
            for r in runs:
                s = summaries[r][0]["planners"].get(label)
                cells.append(_ci(s) if s else "-")
            s = summaries[main][0]["planners"].get(label) if main else None
            if s is None:
                continue
            cells += [
                f"{paper['steps_mean']:.1f} +- {paper['steps_std']:.1f}",
                "-" if s["steps_mean"] is None else f"{s['steps_mean']:.1f} +- {s['steps_std']:.1f}",
                f"{paper['time_mean']:.2f} +- {paper['time_std']:.2f}",
                f"{s['plan_time_ms_mean']:.4f} +- {s['plan_time_ms_std']:.4f}; {s['plan_time_ms_median']:.4f}",
                f"{paper['replans']:.2f}",
                f"{s['replans_mean']:.2f} [{s['replans_ci'][0]:.2f}, {s['replans_ci'][1]:.2f}]",
            ]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def claims(store: ResultStore, summaries: dict[str, list]) -> list[dict[str, str]]:
    """Each claim of the paper with a verdict and its evidence."""
    out: list[dict[str, str]] = []
    main_name = "paper-table1-2000" if "paper-table1-2000" in summaries else "paper-table1"
    if main_name in summaries:
        main = summaries[main_name][0]
        pl = main["planners"]
        n = next(iter(pl.values()))["n"]
        for key, label in (("srah", "srah"), ("bfs", "bfs"), ("greedy", "greedy"),
                           ("greedy", "greedy-walk")):
            if label not in pl:
                continue
            s, claimed = pl[label], TABLE1[key]["success"] / 100
            ok = s["ci_low"] <= claimed <= s["ci_high"]
            out.append({
                "claim": f"{TABLE1_NAMES[key]} succeeds in {100 * claimed:.1f}% of trials (Table 1)"
                         + ("" if key == label else f", read as `{label}`"),
                "verdict": REPRODUCED if ok else NOT_REPRODUCED,
                "evidence": f"`{label}`: {_ci(s)}% over {n} trials (95% Wilson); the paper's "
                            f"value is {'inside' if ok else 'outside'} the interval",
            })
        pair = oriented_pair(main, "srah", "bfs")
        if pair:
            gap = pl["srah"]["success_rate"] - pl["bfs"]["success_rate"]
            better = pair["a_only"] > pair["b_only"] and pair["p_value"] < ALPHA
            out.append({
                "claim": "SRAH outperforms BFS + replan (62.0% vs 56.5%, +5.5 pp, 9.7% relative)",
                "verdict": REPRODUCED if better else NOT_REPRODUCED,
                "evidence": f"gap {100 * gap:+.1f} pp over {pair['n']} paired trials; only SRAH "
                            f"succeeded in {pair['a_only']}, only BFS in {pair['b_only']}; "
                            f"exact McNemar p = {pair['p_value']:.3g}",
            })
            mean, (lo, hi) = _paired_diff_ci(store, main_name, "success", "srah", "bfs")
            if mean is not None:
                out.append({
                    "claim": "SRAH's gain over BFS is 5.5 percentage points",
                    "verdict": REPRODUCED if lo <= 0.055 <= hi else NOT_REPRODUCED,
                    "evidence": f"paired gain {100 * mean:+.1f} pp [{100 * lo:+.1f}, "
                                f"{100 * hi:+.1f}] (bootstrap 95% over trials)",
                })
            mean, (lo, hi) = _paired_diff_ci(store, main_name, "replans", "srah", "bfs")
            if mean is not None:
                up = lo > 0
                out.append({
                    "claim": "SRAH replans more often than BFS (1.80 vs 1.66 per trial)",
                    "verdict": REPRODUCED if up else NOT_REPRODUCED,
                    "evidence": f"SRAH {pl['srah']['replans_mean']:.2f}, BFS "
                                f"{pl['bfs']['replans_mean']:.2f}; paired difference "
                                f"{mean:+.2f} [{lo:+.2f}, {hi:+.2f}] (bootstrap 95%)",
                })
            s_s, s_b = pl["srah"], pl["bfs"]
            if s_s["steps_mean"] is not None and s_b["steps_mean"] is not None:
                ok = abs(s_s["steps_mean"] - s_b["steps_mean"]) <= 2.0
                out.append({
                    "claim": "SRAH and BFS take similar numbers of steps (32.3 vs 31.9, "
                             "successful trials)",
                    "verdict": REPRODUCED if ok else NOT_REPRODUCED,
                    "evidence": f"SRAH {s_s['steps_mean']:.1f} [{s_s['steps_ci'][0]:.1f}, "
                                f"{s_s['steps_ci'][1]:.1f}], BFS {s_b['steps_mean']:.1f} "
                                f"[{s_b['steps_ci'][0]:.1f}, {s_b['steps_ci'][1]:.1f}] "
                                "(bootstrap 95%); 'similar' read as within 2 steps",
                })
            ratio = s_s["plan_time_ms_mean"] / max(s_b["plan_time_ms_mean"], 1e-12)
            out.append({
                "claim": "SRAH plans about 3x slower than BFS (2.61 vs 0.84 ms per trial)",
                "verdict": REPRODUCED if 2.0 <= ratio <= 4.5 else NOT_REPRODUCED,
                "evidence": f"here SRAH {s_s['plan_time_ms_mean']:.4f} ms, BFS "
                            f"{s_b['plan_time_ms_mean']:.4f} ms per trial (ratio {ratio:.2f}); "
                            "the ratio depends on the implementation, not on the method",
            })
    if "paper-density" in summaries:
        out.extend(_density_claims(summaries["paper-density"]))
    return out


def _density_claims(points: list[dict[str, Any]]) -> list[dict[str, str]]:
    out = []
    for p_dyn, reading in ((0.0, "as the paper's text says (no dynamic obstacles)"),
                           (0.06, "read with p_dyn = 0.06, as the figure may mean")):
        pts = [p for p in points if p["params"].get("p_dyn", p_dyn) == p_dyn]
        if not pts:
            continue
        rows, all_better, identical = [], True, True
        gaps = {}
        for p in pts:
            d = p["params"].get("density")
            pair = oriented_pair(p, "srah", "bfs")
            if pair is None:
                continue
            identical &= pair["a_only"] == 0 and pair["b_only"] == 0
            gap = p["planners"]["srah"]["success_rate"] - p["planners"]["bfs"]["success_rate"]
            gaps[d] = gap
            if d is not None and d > 0.10:
                all_better &= pair["a_only"] > pair["b_only"] and pair["p_value"] < ALPHA
            rows.append(f"rho {d}: {100 * gap:+.1f} pp (p = {pair['p_value']:.2g})")
        if p_dyn == 0.0 and identical:
            verdict = CANNOT_HOLD
            why = ("without dynamic obstacles BFS and SRAH are both complete on a static map, so "
                   "each succeeds exactly when a path exists; they succeeded on the same trials "
                   "at every density. ")
        else:
            verdict = REPRODUCED if all_better else NOT_REPRODUCED
            why = ""
        out.append({"claim": f"SRAH outperforms BFS at every density above 10% ({reading})",
                    "verdict": verdict, "evidence": why + "; ".join(rows)})
        hi = [gaps[d] for d in gaps if d is not None and d >= 0.25]
        lo = [gaps[d] for d in gaps if d is not None and 0.10 < d < 0.25]
        if hi and lo:
            widening = min(hi) > max(lo)
            out.append({
                "claim": f"SRAH's advantage widens at 25-30% density ({reading})",
                "verdict": CANNOT_HOLD if (p_dyn == 0.0 and identical) else (
                    REPRODUCED if widening else NOT_REPRODUCED),
                "evidence": "gaps " + ", ".join(f"rho {d}: {100 * g:+.1f} pp" for d, g in gaps.items()),
            })
        for label in ("greedy", "greedy-walk"):
            rates = [(p["params"].get("density"), p["planners"][label]) for p in pts
                     if label in p["planners"]]
            if len(rates) < 2:
                continue
            (_, first), (_, last) = rates[0], rates[-1]
            degrades = first["ci_low"] > last["ci_high"]
            out.append({
                "claim": f"Greedy is moderate at low density and degrades as density rises "
                         f"({reading}), read as `{label}`",
                "verdict": REPRODUCED if degrades and first["success_rate"] >= 0.3 else NOT_REPRODUCED,
                "evidence": ", ".join(f"rho {d}: {_ci(s)}%" for d, s in rates),
            })
    return out


def _point_table(points: list[dict[str, Any]], keys: list[str]) -> str:
    labels = list(dict.fromkeys(lb for p in points for lb in p["planners"]))
    head = keys + [f"`{lb}` success % [95% CI]" for lb in labels] + ["SRAH - BFS (pp)", "only SRAH / only BFS", "McNemar p"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for p in points:
        cells = [str(p["params"].get(k, "-")) for k in keys]
        cells += [_ci(p["planners"][lb]) if lb in p["planners"] else "-" for lb in labels]
        pair = oriented_pair(p, "srah", "bfs")
        if pair:
            gap = p["planners"]["srah"]["success_rate"] - p["planners"]["bfs"]["success_rate"]
            cells += [f"{100 * gap:+.1f}", f"{pair['a_only']} / {pair['b_only']}", f"{pair['p_value']:.3g}"]
        else:
            cells += ["-", "-", "-"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _scenario_section(store: ResultStore, name: str, s: dict[str, Any]) -> list[str]:
    parts = []
    if s["params"]:
        parts += [f"*{format_params(s['params'])}*", ""]
    parts += [planner_table(s, markdown=True), ""]
    if "srah" in s["planners"]:
        rows = [oriented_pair(s, lb, "srah") for lb in s["planners"] if lb != "srah"]
        parts += ["Paired against grid `srah` on the same trials (exact McNemar):", "",
                  "| planner | only it | only srah | p |", "|---|---|---|---|"]
        parts += [f"| `{p['a']}` | {p['a_only']} | {p['b_only']} | {p['p_value']:.3g} |"
                  for p in rows if p]
        parts.append("")
    point = next(p for p, params, _ in store.points(name) if params == s["params"])
    quality = path_quality(store, name, point)
    if quality:
        parts += ["Path quality against the grid optimum `astar-risk` on the trials both "
                  "solved (J = integral of 1 + phi; risk = integral of phi; bootstrap 95%):", "",
                  "| planner | n | J / J(astar-risk) | length / length(astar-risk) | risk | risk of astar-risk | mean clearance |",
                  "|---|---|---|---|---|---|---|"]
        for lb, q in quality.items():
            parts.append(
                f"| `{lb}` | {q['n']} | {q['cost_ratio']:.3f} [{q['cost_ratio_ci'][0]:.3f}, "
                f"{q['cost_ratio_ci'][1]:.3f}] | {q['length_ratio']:.3f} [{q['length_ratio_ci'][0]:.3f}, "
                f"{q['length_ratio_ci'][1]:.3f}] | {q['risk']:.2f} | {q['reference_risk']:.2f} | "
                f"{q['clearance']:.2f} |")
        parts.append("")
    return parts


def render_report(store: ResultStore, *, quick: bool = False, trials_note: str = "",
                  out_dir: str | Path | None = None) -> str:
    """The Markdown text of REPRODUCTION.md from a results database."""
    names = store.scenario_names()
    summaries = {name: summarise_scenario(store, name) for name in names}
    parts = [
        "# SRAH reproduction report",
        "",
        f"Generated {datetime.date.today().isoformat()} by `srah reproduce` on {machine_description()}.",
        "",
    ]
    if quick:
        parts += ["> **Quick run (`--quick`)**: far fewer trials than the paper; a smoke test of the "
                  "pipeline, not evidence. Run `srah reproduce` without `--quick` for the real numbers.", ""]
    if trials_note:
        parts += [trials_note, ""]
    parts += [
        "Verdicts: **reproduced** (the paper's value lies inside our 95% interval, or its comparison "
        "holds with exact McNemar p < 0.05), **not reproduced** (it does not), **cannot hold** "
        "(the protocol as described makes the claim impossible).",
        "",
        "## Table 1",
        "",
        f"Paper: {TABLE1_SETUP}. Ours: the same setting, trial seeds 0..n-1. Planning times are "
        "from different machines and implementations; compare them within a column.",
        "",
        _table1(summaries, {"bfs": ["bfs"], "greedy": ["greedy", "greedy-walk"], "srah": ["srah"]}),
        "",
        "## Claims",
        "",
        "| claim | verdict | evidence |",
        "|---|---|---|",
    ]
    parts += [f"| {c['claim']} | **{c['verdict']}** | {c['evidence']} |" for c in claims(store, summaries)]
    if "paper-density" in summaries:
        parts += ["", "## Density ablation", "",
                  "The paper: 80 trials per density, no dynamic obstacles. Both readings are run on "
                  "the same maps.", "",
                  _point_table(summaries["paper-density"], ["p_dyn", "density"])]
    if "sensitivity" in summaries:
        keys = store.scenario_info("sensitivity")["sweep_keys"]
        parts += ["", "## Sensitivity to the protocol's unstated choices", "",
                  "Table 1's setting under every combination of the dynamic-obstacle options "
                  "(neighbourhood of the events, persistent or transient obstacles, goal exempt "
                  "or not, events before or after the move). The first row is the default "
                  "reading.", "",
                  _point_table(summaries["sensitivity"], keys)]
    extra = [n for n in names if n not in ("paper-table1", "paper-table1-2000", "paper-density", "sensitivity")]
    for name in extra:
        parts += ["", f"## Scenario `{name}`", "", store.scenario_info(name)["description"], ""]
        for s in summaries[name]:
            parts += _scenario_section(store, name, s)
    figs = sorted((Path(out_dir) / "figures").glob("fig*.*")) if out_dir else []
    parts += ["", "## Figures", ""]
    if figs:
        from srah_ompl.analysis.figures import (
            figures_markdown,  # matplotlib: only when drawn
        )

        parts.append(figures_markdown(figs, relative_to=out_dir))
    else:
        parts.append("No figures in this folder yet: `srah figures DIR` draws them.")
    return "\n".join(parts) + "\n"


def write_report(out_dir: str | Path, *, quick: bool = False, trials_note: str = "") -> Path:
    """Render DIR/REPRODUCTION.md from DIR/results.sqlite; return its path."""
    out_dir = Path(out_dir)
    with ResultStore(out_dir / "results.sqlite") as store:
        text = render_report(store, quick=quick, trials_note=trials_note, out_dir=out_dir)
    path = out_dir / "REPRODUCTION.md"
    path.write_text(text, encoding="utf-8")
    return path
