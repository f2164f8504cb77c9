"""The README's result tables and claims, generated from the results so that they cannot drift.

:func:`results_document` distils a results database into a small JSON document (committed as
``docs/results.json``); :func:`render_blocks` turns that document into Markdown blocks; and
:func:`update_readme` writes each block between its marker comments in README.md::

    <!-- results:table1 -->
    ...generated, do not edit...
    <!-- /results:table1 -->

`srah readme-tables DIR` does all three. A test renders the blocks from the committed JSON
and fails when README.md differs, so a hand edit of a number, or results that changed
without the README, is caught.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from srah_ompl.analysis.ours import ours_document, ours_markdown
from srah_ompl.analysis.paper import BFS, GREEDY, GREEDY_WALK, SRAH, TABLE1, TABLE1_RUNS
from srah_ompl.analysis.report import claims, density_wording, main_run, paired_time_ratio
from srah_ompl.analysis.summary import oriented_pair, path_quality, summarise_scenario
from srah_ompl.analysis.tables import pp_ci
from srah_ompl.experiments.store import ResultStore

__all__ = ["results_document", "render_blocks", "update_readme", "write_readme_tables",
           "continuous_only", "ours_only", "paper_only",
           "readme_block", "BLOCKS", "ReadmeError"]

#: The generated blocks, by marker name.
BLOCKS = ("table1", "claims", "replications", "ours", "continuous")

_LABELS = ((BFS, BFS, f"BFS + Replan (`{BFS}`)"), (GREEDY, GREEDY, f"Greedy, as `{GREEDY}`"),
           (GREEDY, GREEDY_WALK, f"Greedy, as `{GREEDY_WALK}`"), (SRAH, SRAH, f"SRAH (`{SRAH}`)"))


class ReadmeError(ValueError):
    """README.md lacks a marker pair, or the results lack what a block needs."""


def _planner_doc(s: dict[str, Any]) -> dict[str, Any]:
    keys = ("n", "successes", "success_rate", "ci_low", "ci_high", "steps_mean", "steps_std",
            "plan_time_ms_mean", "plan_time_ms_median", "replans_mean", "replans_ci")
    return {k: s[k] for k in keys}


def results_document(store: ResultStore) -> dict[str, Any]:
    """What the README shows, from a results database (JSON-serialisable)."""
    names = store.scenario_names()
    summaries = {n: summarise_scenario(store, n) for n in names}
    main = main_run(summaries)
    if main is None:
        raise ReadmeError(f"{store.path}: no Table 1 run ({', '.join(TABLE1_RUNS)})")
    doc: dict[str, Any] = {"main": main, "runs": {}, "meta": {}}
    for key in ("reproduce_wall_s", "reproduce_workers", "quick"):
        value = store.get_meta(key)
        if value is not None:
            doc["meta"][key] = value
    for run in TABLE1_RUNS:
        if run in summaries:
            point = summaries[run][0]
            doc["runs"][run] = {"streams": point.get("streams", 1),
                                "planners": {lb: _planner_doc(s) for lb, s in point["planners"].items()}}
    pair = oriented_pair(summaries[main][0], SRAH, BFS)
    if pair:
        doc["srah_vs_bfs"] = {k: pair[k] for k in ("n", "a_only", "b_only", "p_value", "diff",
                                                   "diff_ci", "streams")}
        if "per_stream" in pair:
            doc["srah_vs_bfs"]["per_stream"] = [
                {k: t[k] for k in ("stream", "n", "a_only", "b_only", "p_value", "diff", "diff_ci")}
                for t in pair["per_stream"]]
            doc["srah_vs_bfs"]["spread"] = pair["spread"]
    doc["claims"] = claims(store, summaries)
    ratio = paired_time_ratio(store, main)
    if ratio is not None:
        doc["plan_time_ratio"] = dict(zip(("n", "median", "low", "high"), ratio))
    if "paper-density" in summaries:
        doc["density_wording"] = density_wording(summaries["paper-density"], 0.06)
    if "sensitivity" in summaries:
        gaps, bfs = [], []
        for p in summaries["sensitivity"]:
            q = oriented_pair(p, SRAH, BFS)
            if q:
                gaps.append({"params": p["params"], "diff": q["diff"], "diff_ci": q["diff_ci"],
                             "p_value": q["p_value"]})
                bfs.append(p["planners"][BFS]["success_rate"])
        doc["sensitivity"] = {"gaps": gaps, "bfs_min": min(bfs), "bfs_max": max(bfs)}
    doc["ours"] = ours_document(store)
    doc["continuous"] = _continuous_document(store, summaries)
    return json.loads(json.dumps(doc))  # plain JSON types, as read back from the file


def _pct(s: dict[str, Any]) -> str:
    return f"{100 * s['success_rate']:.1f} [{100 * s['ci_low']:.1f}, {100 * s['ci_high']:.1f}]"


def _run_title(run: str, r: dict[str, Any]) -> str:
    n = next(iter(r["planners"].values()))["n"]
    k = r["streams"]
    return f"ours, {n:,} trials" + (f" ({k} x {n // k:,})" if k > 1 else "")


def _table1(doc: dict[str, Any]) -> str:
    runs = [r for r in TABLE1_RUNS if r in doc["runs"]]
    main = doc["runs"][doc["main"]]
    meta = doc.get("meta", {})
    lines = []
    if "reproduce_wall_s" in meta:
        lines += [f"Measured by `srah reproduce` with {meta.get('reproduce_workers', '?')} "
                  f"workers: {float(meta['reproduce_wall_s']):.0f} s wall for the whole command "
                  "(trials, figures, report). Intervals are 95% Wilson intervals; steps are "
                  "means over each planner's own successful trials, as in the paper.", ""]
    head = (["planner", "paper success %"] + [_run_title(r, doc["runs"][r]) for r in runs]
            + ["paper steps", "ours steps", "paper plan ms / trial",
               "ours plan ms / trial (mean; median)", "paper replans", "ours replans [95% CI]"])
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, label, name in _LABELS:
        if label not in main["planners"]:
            continue
        p, s = TABLE1[key], main["planners"][label]
        cells = [name, f"{p['success']:.1f}"]
        cells += [_pct(doc["runs"][r]["planners"][label]) if label in doc["runs"][r]["planners"]
                  else "-" for r in runs]
        cells += [f"{p['steps_mean']:.1f} +- {p['steps_std']:.1f}",
                  f"{s['steps_mean']:.1f} +- {s['steps_std']:.1f}",
                  f"{p['time_mean']:.2f} +- {p['time_std']:.2f}",
                  f"{s['plan_time_ms_mean']:.3f}; {s['plan_time_ms_median']:.3f}",
                  f"{p['replans']:.2f}",
                  f"{s['replans_mean']:.2f} [{s['replans_ci'][0]:.2f}, {s['replans_ci'][1]:.2f}]"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"Our steps, plan times and replans are from `{doc['main']}`. Plan times "
              "come from different machines and implementations: compare them within a column."]
    return "\n".join(lines)


def _claims(doc: dict[str, Any]) -> str:
    groups: dict[str, list[str]] = {}
    for c in doc["claims"]:
        groups.setdefault(c["verdict"], []).append(c["claim"])
    lines = [f"Verdicts of `REPRODUCTION.md` (rules and evidence there), on `{doc['main']}`:", ""]
    for verdict in ("reproduced", "not reproduced", "cannot hold", "not testable"):
        if verdict in groups:
            lines.append(f"- **{verdict.capitalize()}**: " + "; ".join(groups[verdict]) + ".")
    pair = doc.get("srah_vs_bfs")
    if pair:
        lines.append(f"- **SRAH against BFS**: {pp_ci(pair['diff'], pair['diff_ci'])} pp "
                     f"(Newcombe 95%) over {pair['n']:,} paired trials, only SRAH solved "
                     f"{pair['a_only']}, only BFS {pair['b_only']}, exact McNemar p = "
                     f"{pair['p_value']:.2g}" + (" pooled over streams" if pair["streams"] > 1 else "")
                     + ".")
    if doc.get("density_wording"):
        lines.append(f"- **Density ablation with p_dyn = 0.06**: {doc['density_wording']}.")
    sens = doc.get("sensitivity")
    if sens:
        g = sorted(sens["gaps"], key=lambda x: x["diff"])
        lines.append(
            f"- **Sensitivity** (`scenarios/sensitivity.toml`, {len(g)} readings of the "
            f"protocol): SRAH - BFS from {100 * g[0]['diff']:+.1f} pp to {100 * g[-1]['diff']:+.1f} pp; "
            f"{sum(1 for x in g if x['diff_ci'][0] > 0)} of {len(g)} readings have a 95% "
            f"interval above 0; BFS succeeds in {100 * sens['bfs_min']:.1f}% to "
            f"{100 * sens['bfs_max']:.1f}% of trials.")
    main = doc["runs"][doc["main"]]["planners"]
    if SRAH in main and BFS in main:
        s, b = main[SRAH]["plan_time_ms_mean"], main[BFS]["plan_time_ms_mean"]
        ratio = doc.get("plan_time_ratio")
        here = (f"the median over {ratio['n']:,} trials of SRAH's planning time over BFS's in "
                f"the same trial is {ratio['median']:.2f} [{ratio['low']:.2f}, "
                f"{ratio['high']:.2f}] (95%, distribution-free; load cancels in it, not in the "
                f"ratio of the means, {s / b:.2f})" if ratio else
                f"the SRAH/BFS ratio is {s / b:.2f} here")
        lines.append(f"- **Speed**: our SRAH plans in {s:.3f} ms per trial "
                     f"({TABLE1[SRAH]['time_mean'] / s:.0f} times below the paper's "
                     f"{TABLE1[SRAH]['time_mean']:.2f} ms); {here}, 3.1 in the paper: an "
                     "artefact of implementations, not of the method.")
    return "\n".join(lines)


def _replications(doc: dict[str, Any]) -> str:
    pair = doc.get("srah_vs_bfs")
    if not pair or "per_stream" not in pair:
        return f"`{doc['main']}` has one stream: no spread over replications to show."
    sp = pair["spread"]
    per = ", ".join(f"{100 * t['diff']:+.2f}" for t in pair["per_stream"])
    n = pair["n"] // sp["streams"]
    return (f"SRAH - BFS in each of the {sp['streams']} independent streams of {n:,} trials "
            f"(pp): {per}. Mean {100 * sp['mean']:+.2f}, sd {100 * sp['sd']:.2f}, range "
            f"{100 * sp['min']:+.2f} to {100 * sp['max']:+.2f}; {sp['agree']} of {sp['streams']} "
            f"streams agree in sign and {sp['significant']} reach p < 0.05 on their own. Pooled: "
            f"{pp_ci(pair['diff'], pair['diff_ci'], 2)} pp (Newcombe 95%), exact McNemar p = "
            f"{pair['p_value']:.2g} on the summed discordant pairs.")


_BUDGET = ("budget_exhausted_start", "budget_exhausted_replan")


def _continuous_document(store: ResultStore, summaries: dict[str, Any]) -> dict[str, Any] | None:
    """The continuous comparison: dynamic success against grid SRAH, failures by kind, and
    the static path quality against the optimal grid path."""
    if "continuous-vs-grid" not in summaries:
        return None
    point = summaries["continuous-vs-grid"][0]
    out: dict[str, Any] = {"n": max(s["n"] for s in point["planners"].values()), "planners": {}}
    for label, s in point["planners"].items():
        pair = oriented_pair(point, label, SRAH) if label != SRAH else None
        fails = s["failures"]
        out["planners"][label] = {
            "n": s["n"], "success_rate": s["success_rate"], "ci_low": s["ci_low"], "ci_high": s["ci_high"],
            "plan_time_ms_mean": s["plan_time_ms_mean"],
            "budget_failures": sum(fails.get(k, 0) for k in _BUDGET),
            "map_failures": sum(v for k, v in fails.items() if k not in _BUDGET),
            "vs_srah": None if pair is None else {k: pair[k] for k in ("a_only", "b_only", "p_value")},
        }
    if "continuous-static" in summaries:
        out["static"] = path_quality(store, "continuous-static")
    # The JSON file sorts its keys: keep the scenario's order of the planners apart.
    out["order"] = list(dict.fromkeys([*out["planners"], *out.get("static", {})]))
    return out


def _continuous(doc: dict[str, Any]) -> str:
    c = doc.get("continuous")
    if not c:
        return "No continuous results here: `srah reproduce --continuous` runs them."
    static = c.get("static", {})
    lines = [f"`continuous-vs-grid`: up to {c['n']:,} trials of Table 1's setting (n per planner "
             "below; a planner with fewer trials ran the first ones, and is compared with "
             "`srah` on those); `continuous-static`: the same maps without dynamic obstacles. "
             "Failures are split into those where no path existed (map) and those where a "
             "sampling planner's budget ran out although one did (budget).", "",
             "| planner | n, dynamic | success %, dynamic [95% CI] | vs grid `srah` (only it / "
             "only srah, McNemar p) | failures: map / budget | static: J / J(astar-risk) "
             "[95% CI] | static: length ratio | static: risk (cells) | plan ms per trial, dynamic |",
             "|---|---|---|---|---|---|---|---|---|"]
    labels = c["order"]
    for label in labels:
        p, q = c["planners"].get(label), static.get(label)
        cells = [f"`{label}`"]
        if p:
            vs = p["vs_srah"]
            cells += [f"{p.get('n', c['n']):,}",
                      f"{100 * p['success_rate']:.1f} [{100 * p['ci_low']:.1f}, {100 * p['ci_high']:.1f}]",
                      "-" if vs is None else f"{vs['a_only']} / {vs['b_only']}, p = {vs['p_value']:.2g}",
                      f"{p['map_failures']} / {p['budget_failures']}"]
        else:
            cells += ["-", "-", "-", "-"]
        if q:
            cells += [f"{q['cost_ratio']:.3f} [{q['cost_ratio_ci'][0]:.3f}, {q['cost_ratio_ci'][1]:.3f}]",
                      f"{q['length_ratio']:.3f}", f"{q['risk']:.2f}"]
        else:
            cells += ["-", "-", "-"]
        cells.append(f"{p['plan_time_ms_mean']:.2f}" if p else "-")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def render_blocks(doc: dict[str, Any]) -> dict[str, str]:
    """The Markdown of every README block, from a :func:`results_document`."""
    return {"table1": _table1(doc), "claims": _claims(doc), "replications": _replications(doc),
            "ours": ours_markdown(doc.get("ours")), "continuous": _continuous(doc)}


def _marker_re(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- results:{name} -->\n)(.*?)(<!-- /results:{name} -->)", re.S)


def update_readme(text: str, blocks: dict[str, str]) -> str:
    """``text`` with each block written between its markers; ReadmeError when one is missing."""
    for name, body in blocks.items():
        pattern = _marker_re(name)
        if not pattern.search(text):
            raise ReadmeError(f"README has no <!-- results:{name} --> ... "
                              f"<!-- /results:{name} --> markers")
        text = pattern.sub(lambda m: m.group(1) + body.rstrip("\n") + "\n" + m.group(3), text)
    return text


def readme_block(text: str, name: str) -> str | None:
    """The text between the markers of block ``name`` in README ``text``, or None."""
    m = _marker_re(name).search(text)
    return None if m is None else m.group(2).rstrip("\n")


def readme_blocks(text: str) -> dict[str, str]:
    """The text between each pair of markers of README ``text`` (for comparison)."""
    out = {}
    for name in BLOCKS:
        body = readme_block(text, name)
        if body is not None:
            out[name] = body
    return out


def continuous_only(store: ResultStore, doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` (a committed :func:`results_document`) with its continuous part recomputed from
    ``store``, which needs to hold only the continuous scenarios."""
    names = [n for n in store.scenario_names() if n in ("continuous-vs-grid", "continuous-static")]
    summaries = {n: summarise_scenario(store, n) for n in names}
    part = _continuous_document(store, summaries)
    if part is None:
        raise ReadmeError(f"{store.path}: no continuous-vs-grid run")
    return json.loads(json.dumps({**doc, "continuous": part}))


def ours_only(store: ResultStore, doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` (a committed :func:`results_document`) with its ``ours`` part recomputed from
    ``store``, which needs to hold the shut-in scenarios (`srah reproduce --ours`)."""
    part = ours_document(store)
    if part is None:
        raise ReadmeError(f"{store.path}: no shut-in-heldout run")
    return json.loads(json.dumps({**doc, "ours": part}))


def paper_only(store: ResultStore, doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` (a committed :func:`results_document`) with everything but its ``ours`` and
    ``continuous`` parts recomputed from ``store``, which needs to hold only the paper's
    scenarios (`srah reproduce` without ``--ours`` and ``--continuous``)."""
    new = results_document(store)
    return json.loads(json.dumps({**new, **{k: doc.get(k) for k in _KEPT_BY_PAPER}}))


#: The parts of the results document that ``only = "paper"`` keeps as committed.
_KEPT_BY_PAPER = ("ours", "continuous")
#: Each ``only``: the function that recomputes its part of the document, and the README
#: blocks it rewrites.
_ONLY = {"continuous": (continuous_only, ("continuous",)), "ours": (ours_only, ("ours",)),
         "paper": (paper_only, tuple(b for b in BLOCKS if b not in _KEPT_BY_PAPER))}


def write_readme_tables(results_dir: str | Path, readme: str | Path = "README.md",
                        json_path: str | Path = "docs/results.json",
                        only: str | None = None) -> tuple[Path, Path]:
    """Write ``json_path`` from DIR/results.sqlite and the README blocks from it.

    With ``only = "continuous"`` just that part of ``json_path`` and that README block are
    rewritten, from a DIR that holds the continuous scenarios' runs alone (``only = "ours"``:
    the shut-in part, from a DIR that holds the shut-in scenarios); with ``only =
    "paper"`` everything but the ``ours`` and ``continuous`` parts and blocks, from a DIR
    that holds the paper's scenarios alone.
    """
    db = Path(results_dir) / "results.sqlite"
    if not db.is_file():
        raise ReadmeError(f"{results_dir}: no results.sqlite in this folder")
    if only not in (None, *_ONLY):
        raise ReadmeError(f"only must be one of {', '.join(_ONLY)}, got {only!r}")
    with ResultStore(db, readonly=True) as store:
        if only:
            try:
                old = json.loads(Path(json_path).read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise ReadmeError(f"{json_path}: cannot read the committed results: {exc}") from None
            doc = _ONLY[only][0](store, old)
        else:
            doc = results_document(store)
    json_path, readme = Path(json_path), Path(readme)
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    text = readme.read_text(encoding="utf-8")
    blocks = render_blocks(doc)
    if only:
        blocks = {b: blocks[b] for b in _ONLY[only][1]}
    readme.write_text(update_readme(text, blocks), encoding="utf-8")
    return json_path, readme
