"""REPRODUCTION.md: the paper's figures beside ours, and a verdict on each of its claims."""

from __future__ import annotations

import datetime
import json
import os
import platform
from pathlib import Path
from typing import Any

import numpy as np

from srah_ompl.analysis.ours import OURS_SCENARIOS, ours_document, ours_markdown
from srah_ompl.analysis.paper import (
    BFS,
    GREEDY,
    GREEDY_WALK,
    PAIRED_REFERENCE,
    SRAH,
    TABLE1,
    TABLE1_NAMES,
    TABLE1_RUNS,
    TABLE1_SETUP,
)
from srah_ompl.analysis.stats import (
    bootstrap_mean_ci,
    independent_difference_ci,
    median_ci,
    wilson_interval,
)
from srah_ompl.analysis.summary import (
    map_unit,
    oriented_pair,
    path_quality,
    summarise_scenario,
    trial_key,
)
from srah_ompl.analysis.tables import (
    common_solved_table,
    format_params,
    length_table,
    planner_table,
    pp_ci,
)
from srah_ompl.base.files import write_replacing
from srah_ompl.experiments.store import ResultStore

__all__ = ["write_report", "render_report", "report_body", "figures_section", "claims", "machine_description", "main_run",
           "density_wording", "paired_time_ratio", "VERDICT_RULES", "PLAN_TIME_BAND",
           "SKIPPED_META", "skipped_scenarios"]

REPRODUCED, NOT_REPRODUCED, CANNOT_HOLD = "reproduced", "not reproduced", "cannot hold"
NOT_TESTABLE = "not testable"

#: How each verdict is reached, written into the report.
VERDICT_RULES = (
    "**reproduced**: a reported rate is compatible with ours, both being samples: the 95% "
    "interval (Newcombe's square-and-add) of our rate minus the paper's, on its 200 trials, "
    "contains 0 (whether the paper's value lies inside our own interval is shown beside it; "
    "with 20,000 trials that interval is far narrower than the paper's sampling error); a "
    "comparison holds "
    "in the paper's direction with exact McNemar p < 0.05 on paired trials (pooled over "
    "replication streams: the exact test on the summed discordant pairs) and at least half "
    "of the streams show a difference of the same sign; a reported difference lies inside "
    "Newcombe's 95% interval of the paired difference; a reported ratio of planning times "
    "holds when the distribution-free 95% interval of the median over trials of the two "
    "planners' ratio in the same trial lies inside the band that reads the claim. "
    "**not reproduced**: it does not. "
    "**cannot hold**: the protocol as described makes the claim impossible. **not "
    "testable**: the data cannot tell the claim from its opposite; in particular a claim "
    "about Greedy without dynamic obstacles is not testable when Greedy, BFS and SRAH "
    "succeed on exactly the same trials at every density, since Greedy's curve is then the "
    "share of solvable maps, a property of the maps and not of Greedy."
)
ALPHA = 0.05
#: Trials behind each of the paper's Table 1 figures.
PAPER_TRIALS = 200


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
    ra = {trial_key(r): r[key] for r in store.trials(scenario, 0, a)}
    rb = {trial_key(r): r[key] for r in store.trials(scenario, 0, b)}
    d = [ra[t] - rb[t] for t in sorted(set(ra) & set(rb))]
    if not d:
        return None, (None, None)
    return float(np.mean(d)), bootstrap_mean_ci(d)


#: "About 3x": the band the paired plan-time ratio SRAH / BFS must lie in.
PLAN_TIME_BAND = (2.0, 4.5)


def paired_time_ratio(store: ResultStore, scenario: str, a: str = SRAH,
                      b: str = BFS) -> tuple[int, float, float, float] | None:
    """(n, median, low, high): the median over the trials both ran of the ratio of their
    planning times in that trial, ``a`` over ``b``, with its distribution-free 95% interval
    (:func:`srah_ompl.analysis.stats.median_ci`); None without such trials.

    The planners of a trial run in the same task of the same worker, milliseconds apart
    (:func:`srah_ompl.experiments.runner.run_block`), so whatever slows the machine then
    slows both and cancels in the ratio of the trial's two times; the median keeps the
    trials in which a plan met a pause of the machine from moving it, as they move a mean.
    """
    ra = {trial_key(r): r["plan_time_ms"] for r in store.trials(scenario, 0, a)}
    rb = {trial_key(r): r["plan_time_ms"] for r in store.trials(scenario, 0, b)}
    ratios = [ra[t] / rb[t] for t in sorted(set(ra) & set(rb)) if ra[t] > 0 and rb[t] > 0]
    if not ratios:
        return None
    return (len(ratios), *median_ci(ratios))


def _plan_time_claim(store: ResultStore, scenario: str, s_s: dict[str, Any],
                     b_s: dict[str, Any]) -> list[dict[str, str]]:
    """The plan-time claim, judged on the paired ratio (:func:`paired_time_ratio`): reproduced
    when its whole 95% interval lies in :data:`PLAN_TIME_BAND`."""
    got = paired_time_ratio(store, scenario)
    if got is None:
        return []
    n, med, lo, hi = got
    band_lo, band_hi = PLAN_TIME_BAND
    means = s_s["plan_time_ms_mean"] / max(b_s["plan_time_ms_mean"], 1e-12)
    return [{
        "claim": "SRAH plans about 3x slower than BFS (2.61 vs 0.84 ms per trial)",
        "verdict": REPRODUCED if band_lo <= lo and hi <= band_hi else NOT_REPRODUCED,
        "evidence": f"median over {n:,} trials of SRAH's planning time over BFS's in the "
                    f"same trial: {med:.2f} [{lo:.2f}, {hi:.2f}] (95%, distribution-free), "
                    f"'about 3x' read as inside [{band_lo:g}, {band_hi:g}]; the two are timed "
                    "milliseconds apart on the same trial, so machine load cancels in the "
                    f"ratio (the ratio of the mean times, {means:.2f} here, moves with it: "
                    f"SRAH {s_s['plan_time_ms_mean']:.4f} ms, BFS "
                    f"{b_s['plan_time_ms_mean']:.4f} ms per trial); the ratio depends on the "
                    "implementation, not on the method",
    }]


def main_run(summaries: dict[str, list]) -> str | None:
    """The largest Table 1 run present: the one the verdicts rest on."""
    runs = [r for r in TABLE1_RUNS if r in summaries]
    return runs[-1] if runs else None


def _run_size(point: dict[str, Any]) -> str:
    n = next(iter(point["planners"].values()))["n"]
    k = point.get("streams", 1)
    return f"{n:,} trials" + (f" ({k} streams x {n // k:,})" if k > 1 else "")


def _table1(summaries: dict[str, list], labels_of_paper: dict[str, list[str]]) -> str:
    runs = [name for name in TABLE1_RUNS if name in summaries]
    head = "| planner | paper success % | " + " | ".join(
        f"ours, {_run_size(summaries[r][0])}: success % [95% CI]" for r in runs
    ) + (" | paper steps | ours steps (own successes) | paper plan ms | ours plan ms "
         "(mean +- std; median) | paper replans | ours replans [95% CI] |")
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


def _streams_text(pair: dict[str, Any]) -> str:
    """How many streams agree, for a pooled paired comparison ('' with one stream)."""
    sp = pair.get("spread")
    if not sp:
        return ""
    return (f"; over {sp['streams']} streams of {pair['n'] // sp['streams']:,} trials the "
            f"difference ranges {100 * sp['min']:+.1f} to {100 * sp['max']:+.1f} pp (mean "
            f"{100 * sp['mean']:+.2f}, sd {100 * sp['sd']:.2f}), {sp['agree']} of "
            f"{sp['streams']} agree in sign, {sp['significant']} reach p < 0.05 on their own")


def _stream_rate_counts(store: ResultStore, scenario: str, label: str, claimed: float):
    """How many streams' own Wilson intervals of ``label``'s success hold ``claimed``."""
    per: dict[int, list[int]] = {}
    for r in store.trials(scenario, 0, label):
        per.setdefault(r["stream"], []).append(int(r["success"]))
    inside = 0
    for v in per.values():
        lo, hi = wilson_interval(sum(v), len(v))
        inside += lo <= claimed <= hi
    return inside, len(per)


def claims(store: ResultStore, summaries: dict[str, list]) -> list[dict[str, str]]:
    """Each claim of the paper with a verdict and its evidence (rules: VERDICT_RULES)."""
    out: list[dict[str, str]] = []
    main_name = main_run(summaries)
    if main_name is not None:
        main = summaries[main_name][0]
        pl = main["planners"]
        streams = main.get("streams", 1)
        for key, label in ((SRAH, SRAH), (BFS, BFS), (GREEDY, GREEDY),
                           (GREEDY, GREEDY_WALK)):
            if label not in pl:
                continue
            s, claimed = pl[label], TABLE1[key]["success"] / 100
            inside = s["ci_low"] <= claimed <= s["ci_high"]
            k_paper = round(claimed * PAPER_TRIALS)
            d, lo, hi = independent_difference_ci(s["successes"], s["n"], k_paper, PAPER_TRIALS)
            ok = lo <= 0 <= hi
            rep = ""
            if streams > 1:
                within, k = _stream_rate_counts(store, main_name, label, claimed)
                rep = (f"; the paper's value lies inside {within} of the {k} streams' own "
                       "intervals")
            out.append({
                "claim": f"{TABLE1_NAMES[key]} succeeds in {100 * claimed:.1f}% of trials (Table 1)"
                         + ("" if key == label else f", read as `{label}`"),
                "verdict": REPRODUCED if ok else NOT_REPRODUCED,
                "evidence": f"`{label}`: {_ci(s)}% over {_run_size(main)} (95% Wilson), the "
                            f"paper's value {'inside' if inside else 'outside'} it; ours minus "
                            f"the paper's {k_paper}/{PAPER_TRIALS}: {pp_ci(d, (lo, hi))} pp "
                            "(Newcombe 95%, independent samples)" + rep,
            })
        pair = oriented_pair(main, SRAH, BFS)
        if pair:
            sp = pair.get("spread")
            agree_ok = sp is None or 2 * sp["agree"] >= sp["streams"]
            better = (pair["a_only"] > pair["b_only"] and pair["p_value"] < ALPHA and agree_ok)
            out.append({
                "claim": "SRAH outperforms BFS + replan (62.0% vs 56.5%, +5.5 pp, 9.7% relative)",
                "verdict": REPRODUCED if better else NOT_REPRODUCED,
                "evidence": f"paired difference {pp_ci(pair['diff'], pair['diff_ci'])} pp "
                            f"(Newcombe 95%) over {pair['n']:,} paired trials; only SRAH "
                            f"succeeded in {pair['a_only']}, only BFS in {pair['b_only']}; "
                            f"exact McNemar p = {pair['p_value']:.3g}"
                            + (" (pooled over streams)" if sp else "") + _streams_text(pair),
            })
            lo, hi = pair["diff_ci"]
            out.append({
                "claim": "SRAH's gain over BFS is 5.5 percentage points",
                "verdict": REPRODUCED if lo <= 0.055 <= hi else NOT_REPRODUCED,
                "evidence": f"paired gain {pp_ci(pair['diff'], pair['diff_ci'])} pp (Newcombe "
                            f"95%, {pair['n']:,} paired trials)"
                            + (f"; the largest of {sp['streams']} streams gives "
                               f"{100 * sp['max']:+.1f} pp" if sp else ""),
            })
            mean, (lo, hi) = _paired_diff_ci(store, main_name, "replans", SRAH, BFS)
            if mean is not None:
                up = lo > 0
                out.append({
                    "claim": "SRAH replans more often than BFS (1.80 vs 1.66 per trial)",
                    "verdict": REPRODUCED if up else NOT_REPRODUCED,
                    "evidence": f"SRAH {pl[SRAH]['replans_mean']:.2f}, BFS "
                                f"{pl[BFS]['replans_mean']:.2f}; paired difference "
                                f"{mean:+.2f} [{lo:+.2f}, {hi:+.2f}] (bootstrap 95%)",
                })
            s_s, s_b = pl[SRAH], pl[BFS]
            both = pair.get("both_solved", {})
            st = both.get("steps")
            if st and st["diff"] is not None:
                ok = abs(st["diff"]) <= 2.0
                out.append({
                    "claim": "SRAH and BFS take similar numbers of steps (32.3 vs 31.9, "
                             "successful trials)",
                    "verdict": REPRODUCED if ok else NOT_REPRODUCED,
                    "evidence": f"on the {both['n']:,} trials both solved: SRAH {st['a']:.1f}, "
                                f"BFS {st['b']:.1f}, paired difference {st['diff']:+.2f} "
                                f"[{st['diff_ci'][0]:+.2f}, {st['diff_ci'][1]:+.2f}] "
                                f"(bootstrap 95%); over each one's own successes SRAH "
                                f"{s_s['steps_mean']:.1f}, BFS {s_b['steps_mean']:.1f}; "
                                "'similar' read as within 2 steps",
                })
            out.extend(_plan_time_claim(store, main_name, s_s, s_b))
    if "paper-density" in summaries:
        out.extend(_density_claims(summaries["paper-density"]))
    return out


def density_wording(points: list[dict[str, Any]], p_dyn: float, a: str = SRAH,
                    b: str = BFS) -> str:
    """Where ``a`` is ahead of and behind ``b`` across the densities of one p_dyn, in words,
    from the paired differences and their Newcombe intervals (nothing typed by hand)."""
    rows = []
    for p in points:
        if p["params"].get("p_dyn", p_dyn) != p_dyn:
            continue
        pair = oriented_pair(p, a, b)
        if pair is not None and pair["diff"] is not None:
            rows.append((p["params"].get("density"), pair))
    if not rows:
        return ""

    def span(ds):
        ds = sorted(ds)
        return f"rho {ds[0]:g}" if len(ds) == 1 else f"rho {ds[0]:g}-{ds[-1]:g}" if all(
            d in ds for d in [x for x, _ in rows if ds[0] <= x <= ds[-1]]) else (
            "rho " + ", ".join(f"{d:g}" for d in ds))

    ahead = [d for d, q in rows if q["diff"] > 0]
    behind = [d for d, q in rows if q["diff"] < 0]
    equal = [d for d, q in rows if q["diff"] == 0]
    sig = [d for d, q in rows if q["diff_ci"][0] > 0 or q["diff_ci"][1] < 0]
    parts = []
    if ahead:
        parts.append(f"{a.upper()} ahead at {span(ahead)}")
    if behind:
        parts.append(f"behind at {span(behind)}")
    if equal:
        parts.append(f"equal at {span(equal)}")
    n = rows[0][1]["n"]
    tail = (f"with {n} trials per point the 95% interval excludes 0 only at {span(sig)}"
            if sig else f"with {n} trials per point no interval excludes 0")
    detail = "; ".join(f"rho {d:g}: {pp_ci(q['diff'], q['diff_ci'])} pp" for d, q in rows)
    return f"{', '.join(parts)}; {tail} ({detail}, Newcombe 95%)"


def _same_trials(p: dict[str, Any], labels) -> bool:
    """Whether every pair of ``labels`` succeeded on exactly the same trials at point ``p``."""
    for i, a in enumerate(labels):
        for b in labels[i + 1:]:
            pair = oriented_pair(p, a, b)
            if pair is None or pair["a_only"] or pair["b_only"]:
                return False
    return True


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
            pair = oriented_pair(p, SRAH, BFS)
            if pair is None:
                continue
            identical &= pair["a_only"] == 0 and pair["b_only"] == 0
            gaps[d] = pair["diff"]
            if d is not None and d > 0.10:
                all_better &= pair["a_only"] > pair["b_only"] and pair["p_value"] < ALPHA
            rows.append(f"rho {d}: {pp_ci(pair['diff'], pair['diff_ci'])} pp "
                        f"(p = {pair['p_value']:.2g})")
        if p_dyn == 0.0 and identical:
            verdict = CANNOT_HOLD
            why = ("without dynamic obstacles BFS and SRAH are both complete on a static map, so "
                   "each succeeds exactly when a path exists; they succeeded on the same trials "
                   "at every density. ")
        else:
            verdict = REPRODUCED if all_better else NOT_REPRODUCED
            why = density_wording(pts, p_dyn) + ". Per density: "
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
        for label in (GREEDY, GREEDY_WALK):
            rates = [(p["params"].get("density"), p["planners"][label]) for p in pts
                     if label in p["planners"]]
            if len(rates) < 2:
                continue
            (_, first), (_, last) = rates[0], rates[-1]
            degrades = first["ci_low"] > last["ci_high"]
            same = all(_same_trials(p, [label, BFS, SRAH]) for p in pts
                       if {label, BFS, SRAH} <= set(p["planners"]))
            evidence = ", ".join(f"rho {d}: {_ci(s)}%" for d, s in rates)
            if same:
                verdict = NOT_TESTABLE
                evidence = (f"`{label}`, BFS and SRAH succeed on exactly the same trials at "
                            "every density, so this curve is the share of maps with a path "
                            "(a property of the maps, not of Greedy): " + evidence)
            else:
                verdict = REPRODUCED if degrades and first["success_rate"] >= 0.3 else NOT_REPRODUCED
            out.append({
                "claim": f"Greedy is moderate at low density and degrades as density rises "
                         f"({reading}), read as `{label}`",
                "verdict": verdict, "evidence": evidence,
            })
    return out


def _replications_section(summaries: dict[str, list]) -> list[str]:
    """Per-stream tables of SRAH against BFS for every replicated Table 1 run."""
    parts: list[str] = []
    for name in TABLE1_RUNS:
        if name not in summaries:
            continue
        point = summaries[name][0]
        pair = oriented_pair(point, SRAH, BFS)
        if not pair or "per_stream" not in pair:
            continue
        sp = pair["spread"]
        per_n = pair["n"] // sp["streams"]
        parts += [
            "", "## Replications", "",
            f"`{name}`: {sp['streams']} independent streams of {per_n:,} trials (stream 0 is "
            "the single-draw run; every other stream draws new maps and new dynamic-obstacle "
            "events from `stream_seed(seed + i, k)`). SRAH against BFS in each:", "",
            "| stream | n | SRAH success % | BFS success % | SRAH - BFS, pp [Newcombe 95%] | only SRAH / only BFS | exact McNemar p |",
            "|---|---|---|---|---|---|---|",
        ]
        for t in pair["per_stream"]:
            n = t["n"]
            sr = (t["both"] + t["a_only"]) / n
            br = (t["both"] + t["b_only"]) / n
            parts.append(f"| {t['stream']} | {n} | {100 * sr:.1f} | {100 * br:.1f} | "
                         f"{pp_ci(t['diff'], t['diff_ci'], 2)} | {t['a_only']} / {t['b_only']} | "
                         f"{t['p_value']:.3g} |")
        parts.append(f"| **pooled** | {pair['n']:,} | {100 * point['planners'][SRAH]['success_rate']:.1f} | "
                     f"{100 * point['planners'][BFS]['success_rate']:.1f} | "
                     f"{pp_ci(pair['diff'], pair['diff_ci'], 2)} | {pair['a_only']} / "
                     f"{pair['b_only']} | {pair['p_value']:.3g} |")
        parts += [
            "",
            f"Spread of the per-stream difference: mean {100 * sp['mean']:+.2f} pp, sd "
            f"{100 * sp['sd']:.2f}, min {100 * sp['min']:+.2f}, max {100 * sp['max']:+.2f}; "
            f"{sp['agree']} of {sp['streams']} streams agree in sign with the pooled "
            f"difference and {sp['significant']} reach p < 0.05 on their own (a single "
            f"{per_n:,}-trial run would have given any of these).",
            "",
            "Pooling: the streams are independent samples of the same experiment, so the "
            "pooled test is the exact McNemar test on the discordant pairs summed over "
            "streams, a stratified exact test under the null that in every stream a "
            "discordant pair favours either planner with probability 1/2 (the exact "
            "counterpart of the Cochran-Mantel-Haenszel test with a common odds ratio of 1); "
            "the pooled interval is Newcombe's hybrid score interval (method 10, 1998) of "
            "the paired difference on all pooled trials. With independent maps every trial "
            "is independent of every other, so both are valid as they stand; with shared "
            "maps (`independent_maps = false`) the streams' trials of one map are "
            "correlated and the spread over streams is the honest measure.",
        ]
    return parts


def _point_table(points: list[dict[str, Any]], keys: list[str]) -> str:
    labels = list(dict.fromkeys(lb for p in points for lb in p["planners"]))
    head = keys + [f"`{lb}` success % [95% CI]" for lb in labels] + [
        "SRAH - BFS, pp [Newcombe 95%]", "only SRAH / only BFS", "McNemar p"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for p in points:
        cells = [str(p["params"].get(k, "-")) for k in keys]
        cells += [_ci(p["planners"][lb]) if lb in p["planners"] else "-" for lb in labels]
        pair = oriented_pair(p, SRAH, BFS)
        if pair:
            cells += [pp_ci(pair["diff"], pair["diff_ci"]), f"{pair['a_only']} / {pair['b_only']}",
                      f"{pair['p_value']:.3g}"]
        else:
            cells += ["-", "-", "-"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _reference_pairs(store: ResultStore, name: str, point: int, s: dict[str, Any], ref: str,
                     unit: str) -> list[str]:
    """Every planner of a point paired against ``ref`` on the same trials: success (exact
    McNemar, Newcombe's interval of the difference) and, on the trials both solved, J and
    length of the executed paths as ratios to ``ref``'s (bootstrap 95%)."""
    rows = [oriented_pair(s, lb, ref) for lb in s["planners"] if lb != ref]
    parts = [f"Paired against `{ref}` on the same trials (exact McNemar; success difference "
             "with Newcombe's 95% interval):", "",
             f"| planner | only it | only {ref} | success difference (pp) | p |",
             "|---|---|---|---|---|"]
    parts += [f"| `{p['a']}` | {p['a_only']} | {p['b_only']} | {pp_ci(p['diff'], p['diff_ci'])} "
              f"| {p['p_value']:.3g} |" for p in rows if p]
    quality = {lb: q for lb, q in path_quality(store, name, point, reference=ref).items()
               if lb != ref}
    if quality:
        parts += ["", f"Executed paths against `{ref}` on the trials both solved (J = integral "
                  "of 1 + phi; bootstrap 95%):", "",
                  f"| planner | n | J / J({ref}) | length / length({ref}) | risk integral "
                  f"({unit}) | risk integral of {ref} ({unit}) | mean least clearance ({unit}) |",
                  "|---|---|---|---|---|---|---|"]
        parts += [f"| `{lb}` | {q['n']} | {q['cost_ratio']:.3f} [{q['cost_ratio_ci'][0]:.3f}, "
                  f"{q['cost_ratio_ci'][1]:.3f}] | {q['length_ratio']:.3f} "
                  f"[{q['length_ratio_ci'][0]:.3f}, {q['length_ratio_ci'][1]:.3f}] | "
                  f"{q['risk']:.2f} | {q['reference_risk']:.2f} | {q['clearance']:.3f} |"
                  for lb, q in quality.items()]
    return parts + [""]


def _scenario_section(store: ResultStore, name: str, s: dict[str, Any]) -> list[str]:
    parts = []
    if s["params"]:
        parts += [f"*{format_params(s['params'])}*", ""]
    parts += [planner_table(s, markdown=True), ""]
    unit = map_unit(store, name, s["params"])
    if unit != "cells":  # a map in metres: lengths, named in their unit
        parts += [f"Lengths over each planner's own successes, in {unit}:", "",
                  length_table(s, unit, markdown=True), ""]
    if SRAH in s["planners"]:
        rows = [oriented_pair(s, lb, SRAH) for lb in s["planners"] if lb != SRAH]
        parts += ["Paired against grid `srah` on the same trials (the difference in success "
                  "with Newcombe's 95% interval, the discordant pairs, exact McNemar):", "",
                  "| planner | it - srah, pp [Newcombe 95%] | only it | only srah | McNemar p |",
                  "|---|---|---|---|---|"]
        parts += [f"| `{p['a']}` | {pp_ci(p['diff'], p['diff_ci'])} | {p['a_only']} | "
                  f"{p['b_only']} | {p['p_value']:.3g} |" for p in rows if p]
        parts.append("")
    if s.get("common_solved") and s["common_solved"]["n"] and len(s["planners"]) > 1:
        parts += ["Over each planner's own successes and over the trials that every planner "
                  "solved (the same trials for all):", "",
                  common_solved_table(s, markdown=True, unit=unit), ""]
    point = next(p for p, params, _ in store.points(name) if params == s["params"])
    if PAIRED_REFERENCE.get(name) in s["planners"]:
        parts += _reference_pairs(store, name, point, s, PAIRED_REFERENCE[name], unit)
    quality = path_quality(store, name, point)
    if quality:
        parts += ["Path quality against the grid optimum `astar-risk` on the trials both "
                  "solved (J = integral of 1 + phi; risk = integral of phi; bootstrap 95%):", "",
                  f"| planner | n | J / J(astar-risk) | length / length(astar-risk) | risk ({unit}) "
                  f"| risk of astar-risk ({unit}) | mean clearance ({unit}) |",
                  "|---|---|---|---|---|---|---|"]
        for lb, q in quality.items():
            parts.append(
                f"| `{lb}` | {q['n']} | {q['cost_ratio']:.3f} [{q['cost_ratio_ci'][0]:.3f}, "
                f"{q['cost_ratio_ci'][1]:.3f}] | {q['length_ratio']:.3f} [{q['length_ratio_ci'][0]:.3f}, "
                f"{q['length_ratio_ci'][1]:.3f}] | {q['risk']:.2f} | {q['reference_risk']:.2f} | "
                f"{q['clearance']:.2f} |")
        parts.append("")
    return parts


#: The meta key of the scenarios `srah reproduce` skipped (a JSON object: name -> reason).
SKIPPED_META = "skipped_scenarios"


def skipped_scenarios(store: ResultStore) -> dict[str, str]:
    """The scenarios the last `srah reproduce` into this store skipped, with the reason."""
    text = store.get_meta(SKIPPED_META)
    try:
        doc = json.loads(text) if text else {}
    except ValueError:
        return {}
    return {str(k): str(v) for k, v in doc.items()} if isinstance(doc, dict) else {}


def render_report(store: ResultStore, *, quick: bool = False, trials_note: str = "",
                  out_dir: str | Path | None = None) -> str:
    """The Markdown text of REPRODUCTION.md from a results database."""
    return report_body(store, quick=quick, trials_note=trials_note) + figures_section(out_dir)


def report_body(store: ResultStore, *, quick: bool = False, trials_note: str = "") -> str:
    """REPRODUCTION.md up to its figures (:func:`figures_section` follows it)."""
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
    main = main_run(summaries)
    parts += [
        "Verdicts: " + VERDICT_RULES,
        "",
        "## Table 1",
        "",
        f"Paper: {TABLE1_SETUP}. Ours: the same setting, trial seeds 0..n-1"
        + (f"; the verdicts rest on `{main}`" if main else "") + ". Steps are means over each "
        "planner's own successful trials, as in the paper (a selection: a planner that solves "
        "only easy maps looks fast); the table after it compares them on the same trials. "
        "Planning times are from different machines and implementations; compare them within "
        "a column.",
        "",
        _table1(summaries, {BFS: [BFS], GREEDY: [GREEDY, GREEDY_WALK], SRAH: [SRAH]}),
        "",
    ]
    if main:
        parts += [f"Steps, path cost J = integral of (1 + phi) ds and risk exposure on `{main}`: "
                  "over each planner's own successes and over the trials that every planner "
                  "solved (the same trials for all):", "",
                  common_solved_table(summaries[main][0], markdown=True, unit="cells"), ""]
    parts += _replications_section(summaries)
    parts += ["", "## Claims", "", "| claim | verdict | evidence |", "|---|---|---|"]
    parts += [f"| {c['claim']} | **{c['verdict']}** | {c['evidence']} |" for c in claims(store, summaries)]
    if "paper-density" in summaries:
        parts += ["", "## Density ablation", "",
                  "The paper: 80 trials per density, no dynamic obstacles. Both readings are run on "
                  "the same maps.", "",
                  _point_table(summaries["paper-density"], ["p_dyn", "density"])]
    if "paper-density-transient" in summaries:
        parts += ["", "The p_dyn = 0.06 reading with transient obstacles (each lasts one time "
                  "step), on the same maps and events:", "",
                  _point_table(summaries["paper-density-transient"], ["density"])]
    if "sensitivity" in summaries:
        keys = store.scenario_info("sensitivity")["sweep_keys"]
        parts += ["", "## Sensitivity to the protocol's unstated choices", "",
                  "Table 1's setting under every combination of the dynamic-obstacle options "
                  "(neighbourhood of the events, persistent or transient obstacles, goal exempt "
                  "or not, events before or after the move). The first row is the default "
                  "reading.", "",
                  _point_table(summaries["sensitivity"], keys)]
    ours = ours_document(store)
    if ours:
        parts += ["", "## A risk model of ours: the shut-in hazard", "",
                  "The risk of a cell is the probability that one step in it leaves the agent "
                  "cut off from the goal by obstacles appearing around it "
                  "(`grid/shut_in.py`); the planner `shut-in` is weighted A* (w = 1.2) on the "
                  "cost 1 + 40 (-log(1 - P)), with P for a blocking probability of 0.2 per "
                  "ring cell. Designed and tuned on map seeds 1,000,000-1,003,999 only.", "",
                  ours_markdown(ours)]
    extra = [n for n in names if n not in (*TABLE1_RUNS, "paper-density", "sensitivity",
                                            "paper-density-transient", *OURS_SCENARIOS)]
    skipped = skipped_scenarios(store)
    for name in extra:
        parts += ["", f"## Scenario `{name}`", "", store.scenario_info(name)["description"], ""]
        if name in skipped:
            parts += [f"Skipped by the last `srah reproduce` ({skipped[name]}); the results "
                      "below come from another run.", ""]
        for s in summaries[name]:
            parts += _scenario_section(store, name, s)
    for name in skipped:
        if name not in names:
            parts += ["", f"## Scenario `{name}`", "", f"Skipped: {skipped[name]}."]
    return "\n".join(parts) + "\n"


def figures_section(out_dir: str | Path | None) -> str:
    """REPRODUCTION.md's last section: the figures in DIR/figures (none without ``out_dir``)."""
    figs = sorted((Path(out_dir) / "figures").glob("fig*.*")) if out_dir else []
    parts = ["", "## Figures", ""]
    if figs:
        from srah_ompl.analysis.figures import (
            figures_markdown,  # matplotlib: only when drawn
        )

        parts.append(figures_markdown(figs, relative_to=out_dir))
    else:
        parts.append("No figures in this folder yet: `srah figures DIR` draws them.")
    return "\n".join(parts) + "\n"


def write_report(out_dir: str | Path, *, quick: bool = False, trials_note: str = "",
                 body: str | None = None) -> Path:
    """Render DIR/REPRODUCTION.md from DIR/results.sqlite; return its path. ``body``, the
    :func:`report_body` of that database rendered before, is used as it is."""
    out_dir = Path(out_dir)
    if body is None:
        with ResultStore(out_dir / "results.sqlite", readonly=True) as store:
            body = report_body(store, quick=quick, trials_note=trials_note)
    text = body + figures_section(out_dir)
    path = out_dir / "REPRODUCTION.md"
    write_replacing(path, text)
    return path
