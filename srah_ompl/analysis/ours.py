"""Our risk model, the shut-in hazard, against SRAH: its evidence in a few numbers and the
Markdown that the README and REPRODUCTION.md show.

The numbers come from three scenarios run on held-out seeds (their files say which seeds
were used for what): ``shut-in-heldout`` (20,000 paired trials at the paper's setting, 10
independent streams), ``shut-in-robustness`` (densities 0.1-0.3, persistent and transient
obstacles) and ``shut-in-ceiling`` (stream 0 with the clairvoyant planner, an upper bound).
:func:`ours_document` distils them from the results database; :func:`ours_markdown` writes
them out. Verdict rule: the model beats SRAH when the pooled paired test (exact McNemar on
the discordant pairs summed over streams) gives p < 0.01 in its favour, and it is "not
worse" at a setting unless its paired interval lies wholly below 0 there.
"""

from __future__ import annotations

from typing import Any

from srah_ompl.analysis.paper import BFS, SHUT_IN, SRAH, TUNED_PHI
from srah_ompl.analysis.stats import mcnemar_exact
from srah_ompl.analysis.summary import oriented_pair, summarise_scenario
from srah_ompl.analysis.tables import pp_ci
from srah_ompl.experiments.store import ResultStore

__all__ = ["OURS_SCENARIOS", "ours_document", "ours_markdown"]

OURS_SCENARIOS = ("shut-in-heldout", "shut-in-robustness", "shut-in-ceiling")
MODEL = SHUT_IN
_ROWS = (SHUT_IN, SRAH, TUNED_PHI, BFS)


def _pair_doc(point: dict[str, Any], a: str, b: str) -> dict[str, Any] | None:
    pair = oriented_pair(point, a, b)
    if pair is None:
        return None
    out = {k: pair[k] for k in ("n", "a_only", "b_only", "p_value", "diff", "diff_ci")}
    if "spread" in pair:
        out["spread"] = pair["spread"]
        out["per_stream"] = [t["diff"] for t in pair["per_stream"]]
    return out


def _rates(point: dict[str, Any]) -> dict[str, Any]:
    return {label: {k: s[k] for k in ("n", "success_rate", "ci_low", "ci_high",
                                      "plan_time_ms_mean", "failures")}
            for label, s in point["planners"].items()}


def ours_document(store: ResultStore) -> dict[str, Any] | None:
    """The evidence on our risk model in a results database, or None if it holds none."""
    names = set(store.scenario_names())
    if "shut-in-heldout" not in names:
        return None
    doc: dict[str, Any] = {}
    main = summarise_scenario(store, "shut-in-heldout")[0]
    doc["heldout"] = {"streams": main.get("streams", 1), "planners": _rates(main),
                      "pairs": {b: _pair_doc(main, MODEL, b) for b in _ROWS[1:]
                                if b in main["planners"]}}
    if "shut-in-robustness" in names:
        doc["robustness"] = [
            {"params": p["params"], "pair": _pair_doc(p, MODEL, SRAH)}
            for p in summarise_scenario(store, "shut-in-robustness")]
    if "shut-in-ceiling" in names:
        p = summarise_scenario(store, "shut-in-ceiling")[0]
        rates = _rates(p)
        n = rates["clairvoyant"]["n"]
        fail = rates["clairvoyant"]["failures"]
        doc["ceiling"] = {
            "n": n, "planners": rates,
            "lower": rates["clairvoyant"]["success_rate"],
            "upper": rates["clairvoyant"]["success_rate"]
            + fail.get("budget_exhausted_start", 0) / n,
            "solvable": 1 - rates[BFS]["failures"].get("no_path_start", 0) / n,
        }
    return doc


def _pct(r: dict[str, Any]) -> str:
    return f"{100 * r['success_rate']:.2f} [{100 * r['ci_low']:.2f}, {100 * r['ci_high']:.2f}]"


def _vs(pair: dict[str, Any], b: str) -> str:
    return (f"{pp_ci(pair['diff'], pair['diff_ci'], 2)} pp against `{b}` (only {MODEL} "
            f"solved {pair['a_only']:,}, only {b} {pair['b_only']:,}; exact McNemar p = "
            f"{pair['p_value']:.2g})")


def _pooled_by_kind(rob: list[dict[str, Any]]) -> str:
    """Where the model helps: the robustness pairs pooled over the densities, by obstacle
    kind (the discordant pairs summed, an exact McNemar test on the sums)."""
    parts = []
    for persistent in (True, False):
        pairs = [x["pair"] for x in rob if x["params"].get("persistent", True) == persistent]
        if not pairs:
            continue
        a = sum(x["a_only"] for x in pairs)
        b = sum(x["b_only"] for x in pairs)
        n = sum(x["n"] for x in pairs)
        p = mcnemar_exact(a, b)
        kind = "persistent" if persistent else "transient"
        verdict = ("a significant gain" if p < 0.05 and a > b else
                   "a significant loss" if p < 0.05 else "no significant gain")
        parts.append(f"{kind} obstacles {100 * (a - b) / n:+.2f} pp (only {MODEL} solved {a:,}, "
                     f"only {SRAH} {b:,}; exact McNemar p = {p:.2g}): {verdict}")
    return ("- Where it helps, pooled over the densities 0.1-0.3 (the same pairs): "
            + "; ".join(parts) + ". The hazard models obstacles that stay; obstacles that "
            "vanish again rarely shut the agent in for good.")


def ours_markdown(doc: dict[str, Any] | None) -> str:
    """The README / report text on our risk model."""
    if not doc:
        return ("No results of the shut-in scenarios here: `srah reproduce --ours` runs them.")
    h = doc["heldout"]
    rates = h["planners"]
    n = next(iter(rates.values()))["n"]
    lines = [f"Held-out trials (`scenarios/shut-in-heldout.toml`: {n:,} paired trials, "
             f"{h['streams']} independent streams with new maps and events, at the paper's "
             "setting):", "",
             "| planner | success % [95% CI] | plan ms / trial |", "|---|---|---|"]
    for label in _ROWS:
        if label in rates:
            r = rates[label]
            lines.append(f"| `{label}` | {_pct(r)} | {r['plan_time_ms_mean']:.3f} |")
    lines.append("")
    srah = h["pairs"].get(SRAH)
    if srah:
        verdict = ("**beats SRAH**" if srah["p_value"] < 0.01 and srah["diff"] > 0
                   else "does **not** beat SRAH at p < 0.01")
        lines.append(f"- The shut-in hazard {verdict}: {_vs(srah, SRAH)}, pooled over the "
                     "streams.")
        sp = srah.get("spread")
        if sp:
            lines.append(f"- Over the {sp['streams']} streams the gap is "
                         f"{100 * sp['mean']:+.2f} pp on average (sd {100 * sp['sd']:.2f}, "
                         f"from {100 * sp['min']:+.2f} to {100 * sp['max']:+.2f}); "
                         f"{sp['agree']} of {sp['streams']} streams agree in sign and "
                         f"{sp['significant']} reach p < 0.05 on their own.")
    for b in (TUNED_PHI, BFS):
        pair = h["pairs"].get(b)
        if pair:
            lines.append(f"- {_vs(pair, b)}.")
    rob = doc.get("robustness")
    if rob:
        worse = [x for x in rob if x["pair"]["diff_ci"][1] is not None and x["pair"]["diff_ci"][1] < 0]
        parts = [f"rho {x['params'].get('density')}, "
                 f"{'persistent' if x['params'].get('persistent', True) else 'transient'}: "
                 f"{pp_ci(x['pair']['diff'], x['pair']['diff_ci'], 2)} (p = {x['pair']['p_value']:.2g})"
                 for x in rob]
        lines.append("- Against SRAH over densities and obstacle kinds "
                     "(`scenarios/shut-in-robustness.toml`, pp): " + "; ".join(parts) + ". "
                     + ("Not significantly worse anywhere." if not worse else
                        f"Significantly worse at {len(worse)} setting(s)."))
        lines.append(_pooled_by_kind(rob))
    c = doc.get("ceiling")
    if c:
        cp = c["planners"]
        gap = c["lower"] - cp[SRAH]["success_rate"]
        closed = cp[MODEL]["success_rate"] - cp[SRAH]["success_rate"]
        bound = (f"{100 * c['lower']:.2f}%" if c["upper"] == c["lower"] else
                 f"between {100 * c['lower']:.2f}% and {100 * c['upper']:.2f}%")
        lines.append(f"- The ceiling (`scenarios/shut-in-ceiling.toml`, stream 0, {c['n']:,} "
                     f"trials): a clairvoyant planner that knows every future event reaches "
                     f"{bound}, against {100 * c['solvable']:.2f}% of maps with a static path. "
                     f"SRAH reaches {100 * cp[SRAH]['success_rate']:.2f}% and the shut-in "
                     f"hazard {100 * cp[MODEL]['success_rate']:.2f}% on the same trials: it "
                     f"closes {100 * closed:.2f} of the {100 * gap:.2f} pp between SRAH and "
                     "the ceiling; the rest is the price of not knowing the events.")
    return "\n".join(lines)
