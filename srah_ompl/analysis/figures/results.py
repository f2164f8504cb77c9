"""Figures of one setting's results: success, steps, planning overhead, paired outcomes and the
per-planner comparison (the paper's Figs. 1-3, and two of ours).

Each function reads a :class:`~srah_ompl.experiments.store.ResultStore` and returns a matplotlib Figure.
The plotted artists carry ``gid`` values (documented per function) so that the plotted data
can be read back and checked without looking at pixels.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib import patheffects
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from srah_ompl.analysis.figures.data import (
    PAPER_KEY,
    TABLE1_SCENARIOS,
    has_trials,
    is_grid_planner,
    main_scenario,
    rows_by_label,
    setup_text,
    solvable_share,
    spec,
    summary,
)
from srah_ompl.analysis.figures.style import (
    PAPER_COLOUR,
    bottom_legend,
    distinct_colours,
    new_figure,
    planner_colour,
    styled,
)
from srah_ompl.analysis.paper import BFS, GREEDY, SRAH, TABLE1
from srah_ompl.analysis.stats import bootstrap_mean_ci, wilson_interval
from srah_ompl.analysis.summary import map_unit, oriented_pair, trial_key
from srah_ompl.analysis.tables import pp_ci
from srah_ompl.experiments.store import ResultStore

__all__ = [
    "success_figure", "steps_figure", "overhead_figure", "paired_figure", "comparison_figure",
]


def _errorbar(ax, x, y, lo, hi, gid: str, horizontal: bool = False, **kw):
    """An interval [lo, hi] around (x, y) (vertical, or horizontal at height y); the interval's
    LineCollection gets ``gid`` (segments [[x, lo], [x, hi]] or [[lo, y], [hi, y]])."""
    opts = dict(fmt="none", ecolor="black", elinewidth=1.1, capsize=3, zorder=3)
    opts.update(kw)
    halo = [patheffects.Stroke(linewidth=2.8, foreground="white"), patheffects.Normal()]
    if horizontal:
        cont = ax.errorbar([x], [y], xerr=[[x - lo], [hi - x]], **opts)
    else:
        cont = ax.errorbar([x], [y], yerr=[[y - lo], [hi - y]], **opts)
    cont.lines[2][0].set_gid(gid)
    for art in (*cont.lines[1], *cont.lines[2]):
        art.set_path_effects(halo)  # visible on bars of any colour
    return cont


# -- 1. success ----------------------------------------------------------------------------
@styled
def success_figure(store: ResultStore, scenarios: Sequence[str] = TABLE1_SCENARIOS,
                   labels: Sequence[str] | None = None):
    """Task success per planner (the paper's Fig. 1): bars with 95% Wilson intervals, one bar
    per run in ``scenarios`` (point 0 of each), beside a hollow bar with the paper's value.

    gids: ``success-bar:{scenario}:{label}`` (Rectangle, height in %),
    ``success-err:{scenario}:{label}`` (interval, %), ``success-paper:{label}``.
    """
    runs = [s for s in scenarios if has_trials(store, s, 0)]
    if not runs:
        raise ValueError(f"none of the scenarios {', '.join(scenarios)} has trials")
    by_run = {s: rows_by_label(store, s, 0) for s in runs}
    if labels is None:
        labels = list(dict.fromkeys(lb for s in runs for lb in by_run[s]))
    labels = list(labels)
    slots = 1 + len(runs)
    width = 0.8 / slots
    fig, ax = new_figure(6.4, 4.2)
    alphas = np.linspace(0.5, 1.0, len(runs)) if len(runs) > 1 else [1.0]
    ns = {}
    for i, label in enumerate(labels):
        colour = planner_colour(label)
        x0 = i - 0.4 + width / 2
        key = PAPER_KEY.get(label)
        if key is not None:
            v = TABLE1[key]["success"]
            bar = ax.bar(x0, v, width, facecolor="white", edgecolor=PAPER_COLOUR, hatch="////",
                         linewidth=0.8, zorder=2)[0]
            bar.set_gid(f"success-paper:{label}")
            ax.text(x0, v + 1.5, f"{v:.1f}", ha="center", va="bottom", fontsize=7)
        for j, s in enumerate(runs):
            rows = by_run[s].get(label, [])
            if not rows:
                continue
            n, k = len(rows), sum(1 for r in rows if r["success"])
            ns.setdefault(s, set()).add(n)
            lo, hi = wilson_interval(k, n)
            x = x0 + (j + 1) * width
            rate = 100 * k / n
            bar = ax.bar(x, rate, width, color=colour, alpha=alphas[j], edgecolor="#333333",
                         linewidth=0.6, zorder=2)[0]
            bar.set_gid(f"success-bar:{s}:{label}")
            _errorbar(ax, x, rate, 100 * lo, 100 * hi, f"success-err:{s}:{label}")
            ax.text(x, 100 * hi + 1.5, f"{rate:.1f}", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(range(len(labels)), labels)
    ax.set_xlim(-0.55, len(labels) - 0.45)
    ax.set_ylim(0, 100)
    ax.set_ylabel("task success (% of trials)")
    ax.set_xlabel("planner (label)")
    ax.set_title(f"Task success, {setup_text(store, runs[0])}\n"
                 "error bars: 95% Wilson intervals; the paper reports no interval")
    handles = [Patch(facecolor="white", edgecolor=PAPER_COLOUR, hatch="////",
                     label="paper, Table 1 (n = 200)")]
    for j, s in enumerate(runs):
        n_text = "/".join(str(n) for n in sorted(ns.get(s, ())))
        handles.append(Patch(facecolor="#888888", alpha=alphas[j], edgecolor="#333333",
                             label=f"ours, {s} (n = {n_text})"))
    bottom_legend(fig, handles, ncol=len(handles))
    return fig


# -- 2. steps ------------------------------------------------------------------------------
@styled
def steps_figure(store: ResultStore, scenario: str | None = None,
                 labels: Sequence[str] | None = None):
    """Steps to completion over successful trials (the paper's Fig. 2): a violin and every
    trial as a dot per planner, the median marked, and the paper's mean +- s.d. beside it.

    gids: ``steps-points:{label}`` (PathCollection; y offsets are the steps),
    ``steps-violin:{label}`` (PolyCollection, drawn when >= 2 distinct values),
    ``steps-median:{label}`` (Line2D), ``steps-mean:{label}`` (Line2D, our mean),
    ``steps-paper:{label}`` (Line2D, paper's mean).
    """
    scenario = scenario or main_scenario(store)
    if scenario is None or not has_trials(store, scenario, 0):
        raise ValueError(f"no trials of scenario {scenario!r}")
    by_label = rows_by_label(store, scenario, 0)
    labels = list(labels or by_label)
    fig, ax = new_figure(6.4, 4.2)
    rng = np.random.default_rng(0)
    ticks = []
    for i, label in enumerate(labels):
        colour = planner_colour(label)
        steps = np.array([r["steps"] for r in by_label.get(label, []) if r["success"]], float)
        n_all = len(by_label.get(label, []))
        ticks.append(f"{label}\n{len(steps)} of {n_all}\nsucceeded")
        if len(steps) == 0:
            ax.text(i, 0.5, "no successes", ha="center", va="center", fontsize=7,
                    transform=ax.get_xaxis_transform())
            continue
        if len(np.unique(steps)) >= 2:
            parts = ax.violinplot([steps], positions=[i], widths=0.7, showextrema=False)
            body = parts["bodies"][0]
            body.set_facecolor(colour)
            body.set_edgecolor("#333333")
            body.set_alpha(0.45)
            body.set_gid(f"steps-violin:{label}")
        jitter = rng.uniform(-0.12, 0.12, len(steps))
        pts = ax.scatter(i + jitter, steps, s=4, color=colour, alpha=0.35 if len(steps) > 200 else 0.7,
                         linewidths=0, zorder=3)
        pts.set_gid(f"steps-points:{label}")
        med = float(np.median(steps))
        (line,) = ax.plot([i - 0.22, i + 0.22], [med, med], color="black", lw=2, zorder=4)
        line.set_gid(f"steps-median:{label}")
        sd = float(np.std(steps, ddof=1)) if len(steps) > 1 else 0.0
        cont = ax.errorbar([i + 0.33], [float(np.mean(steps))], yerr=[[sd], [sd]], fmt="D",
                           color=colour, mec="black", ms=5, capsize=3, lw=1, ecolor="black",
                           zorder=4)
        cont.lines[0].set_gid(f"steps-mean:{label}")
        key = PAPER_KEY.get(label)
        if key is not None:
            m, sd = TABLE1[key]["steps_mean"], TABLE1[key]["steps_std"]
            cont = ax.errorbar([i + 0.45], [m], yerr=[[sd], [sd]], fmt="D", color=PAPER_COLOUR,
                               mfc="white", ms=5, capsize=3, lw=1, zorder=4)
            cont.lines[0].set_gid(f"steps-paper:{label}")
    s = spec(store, scenario, 0)["world"]
    size = s["size"]
    start = s.get("start") or [0, 0]
    goal = s.get("goal") or [size - 1, size - 1]
    shortest = abs(goal[0] - start[0]) + abs(goal[1] - start[1])
    ax.axhline(shortest, color="#999999", lw=0.8, ls=":", zorder=1)
    ax.annotate(f"fewest possible: {shortest}", (0, shortest), xycoords=("axes fraction", "data"),
                xytext=(2, -9), textcoords="offset points", fontsize=7, color="#555555")
    ax.set_xticks(range(len(labels)), ticks)
    ax.set_xlim(-0.6, len(labels) - 0.35)
    ax.set_ylabel("steps to reach the goal (time steps)")
    ax.set_title(f"Steps to completion, successful trials only: {scenario}\n"
                 f"{setup_text(store, scenario)}\n"
                 "violins: kernel density; dots: trials (jittered)")
    handles = [Line2D([], [], color="black", lw=2, label="median (ours)"),
               Line2D([], [], marker="D", color="#888888", mec="black", ls="none",
                      label="mean \u00b1 s.d. (ours)"),
               Line2D([], [], marker="D", color=PAPER_COLOUR, mfc="white", ls="none",
                      label="paper: mean \u00b1 s.d. (successes of 200 trials)")]
    bottom_legend(fig, handles)
    return fig


_PAPER_NAMES = {BFS: "BFS", SRAH: "SRAH", GREEDY: "Greedy"}


# -- 3. overhead ---------------------------------------------------------------------------
@styled
def overhead_figure(store: ResultStore, scenario: str | None = None,
                    labels: Sequence[str] | None = None):
    """Planning time per trial against the mean replan count (the paper's Fig. 3), with 95%
    bootstrap intervals of both means, and the paper's points (hollow diamonds).

    gids: ``overhead-ours:{label}`` (Line2D at (replans mean, plan ms mean)),
    ``overhead-xerr:{label}``, ``overhead-yerr:{label}`` (intervals),
    ``overhead-paper:{key}`` (Line2D at the paper's (replans, ms); key bfs, srah or greedy,
    the latter shared by both greedy readings).
    """
    scenario = scenario or main_scenario(store)
    if scenario is None or not has_trials(store, scenario, 0):
        raise ValueError(f"no trials of scenario {scenario!r}")
    summ = summary(store, scenario, 0)["planners"]
    labels = [lb for lb in (labels or summ) if lb in summ]
    fig, ax = new_figure(6.4, 4.4)
    ns = sorted({summ[lb]["n"] for lb in labels})
    xy = {lb: (summ[lb]["replans_mean"], summ[lb]["plan_time_ms_mean"]) for lb in labels}
    for label in labels:
        s = summ[label]
        colour = planner_colour(label)
        x, y = xy[label]
        (xlo, xhi), (ylo, yhi) = s["replans_ci"], s["plan_time_ms_ci"]
        _errorbar(ax, x, y, xlo, xhi, f"overhead-xerr:{label}", horizontal=True, ecolor=colour)
        _errorbar(ax, x, y, ylo, yhi, f"overhead-yerr:{label}", ecolor=colour)
        (pt,) = ax.plot([x], [y], "o", color=colour, mec="black", mew=0.6, ms=7, zorder=4)
        pt.set_gid(f"overhead-ours:{label}")
        # a point just below a close neighbour takes its label underneath, otherwise above
        below = any(abs(x2 - x) < 0.15 and y < y2 < 1.6 * y for lb2, (x2, y2) in xy.items()
                    if lb2 != label)
        ax.annotate(label, (x, y), xytext=(8, -11 if below else 3), textcoords="offset points",
                    fontsize=7.5, color="black")
    by_key: dict[str, list[str]] = {}
    for label in labels:
        if label in PAPER_KEY:
            by_key.setdefault(PAPER_KEY[label], []).append(label)
    for key, mine in by_key.items():
        px, py = TABLE1[key]["replans"], TABLE1[key]["time_mean"]
        edge = planner_colour(mine[0]) if len(mine) == 1 else PAPER_COLOUR
        (pp,) = ax.plot([px], [py], "D", mfc="white", mec=edge, mew=1.6, ms=7, zorder=4)
        pp.set_gid(f"overhead-paper:{key}")
        for label in mine:
            ax.plot([px, xy[label][0]], [py, xy[label][1]], ls=":", color=planner_colour(label),
                    lw=0.9, zorder=2)
        ax.annotate(f"paper, {_PAPER_NAMES[key]}: {py:.2f} ms", (px, py), xytext=(8, 3),
                    textcoords="offset points", fontsize=7, color="#444444")
    ax.set_yscale("log")
    ax.set_xlim(left=-0.1)
    ax.set_xlabel("replans per trial (mean)")
    ax.set_ylabel("planning time per trial (ms, all plans; log scale)")
    n_text = "/".join(map(str, ns))
    ax.set_title(f"Planning time vs replanning; {scenario}, n = {n_text} trials per planner\n"
                 "error bars: 95% bootstrap intervals of the means (2,000 resamples)")
    handles = [Line2D([], [], marker="o", color="#888888", mec="black", ls="none",
                      label="ours (this machine)"),
               Line2D([], [], marker="D", mfc="white", mec="#888888", mew=1.6, ls="none",
                      label="paper, Table 1 (its machine and implementation)")]
    bottom_legend(fig, handles)
    return fig


# -- 6. paired outcomes --------------------------------------------------------------------
@styled
def paired_figure(store: ResultStore, scenarios: Sequence[str] = TABLE1_SCENARIOS,
                  a: str = SRAH, b: str = BFS, point: int = 0):
    """Paired outcomes of ``a`` and ``b`` on the same trials (both, only a, only b, neither),
    one panel per run, with the exact McNemar p-value of the discordant pairs.

    gids: ``paired:{scenario}:{category}`` (Rectangle, width = count) for the categories
    ``both``, ``a_only``, ``b_only``, ``neither``.
    """
    runs = [s for s in scenarios if has_trials(store, s, point)]
    pairs = {}
    for s in runs:
        p = oriented_pair(summary(store, s, point), a, b)
        if p is not None:
            pairs[s] = p
    if not pairs:
        raise ValueError(f"no scenario among {', '.join(scenarios)} has trials of both {a!r} and {b!r}")
    fig, axes = new_figure(6.4, 1.0 + 2.2 * len(pairs), nrows=len(pairs), squeeze=False)
    cats = [("both", "both succeed", "#9a9a9a"), ("a_only", f"only {a} succeeds", planner_colour(a)),
            ("b_only", f"only {b} succeeds", planner_colour(b)), ("neither", "neither succeeds", "#dddddd")]
    for ax, (s, p) in zip(axes[:, 0], pairs.items()):
        for y, (key, text, colour) in enumerate(cats):
            bar = ax.barh(y, p[key], color=colour, edgecolor="#333333", linewidth=0.6)[0]
            bar.set_gid(f"paired:{s}:{key}")
            ax.text(p[key] + p["n"] * 0.01, y, f"{p[key]} ({100 * p[key] / p['n']:.1f}%)",
                    va="center", fontsize=7.5)
        ax.set_yticks(range(len(cats)), [c[1] for c in cats])
        ax.invert_yaxis()
        ax.set_xlim(0, p["n"] * 1.18)
        ax.set_xlabel("trials (same map and events for both planners)")
        streams = p.get("streams", 1)
        rep = f" ({streams} streams pooled)" if streams > 1 else ""
        sp = p.get("spread")
        spread = (f"\nper stream {100 * sp['min']:+.1f} to {100 * sp['max']:+.1f} pp, "
                  f"{sp['agree']} of {sp['streams']} agree in sign" if sp else "")
        ax.set_title(f"{s}: n = {p['n']:,} paired trials{rep}\n{a} - {b}: "
                     f"{pp_ci(p['diff'], p['diff_ci'])} pp (Newcombe 95%); discordant "
                     f"{p['a_only']} vs {p['b_only']}, exact McNemar p = {p['p_value']:.3g}"
                     + spread)
    fig.suptitle(f"{a} vs {b}, trial by trial; {setup_text(store, runs[0], point)}", fontsize=9.5)
    return fig


# -- 7. grid vs continuous -----------------------------------------------------------------
_METRICS = (
    ("success", "task success (% of trials)"),
    ("cost", "path cost J = \u222b(1 + \u03c6) ds ({unit}),\non the {common} trials every planner solved"),
    ("risk_exposure", "risk exposure (sum of \u03c6 over occupied\ncells), on the {common} trials every planner solved"),
    ("plan_time_ms", "planning time per trial (ms)"),
)


def _path_cost(row) -> float:
    """J of the executed path: its length plus the integral of phi along it (the length
    alone when the row predates the risk integral)."""
    return row["distance"] + (row.get("risk_integral") or 0.0)


@styled
def comparison_figure(store: ResultStore, scenario: str | None = None, point: int = 0,
                      labels: Sequence[str] | None = None):
    """Grid and continuous planners side by side: success (95% Wilson), path cost J (length
    plus the integral of phi along the executed path) and risk exposure on the trials that
    every planner of the figure solved (the same trials for all, so that no planner looks
    cheap by solving only easy maps), and planning time per trial (means with 95% bootstrap
    intervals). The success panel marks the share of trials whose static map has a
    start-goal path. Grid planners are plain bars, continuous ones hatched; no colour is used
    twice (:func:`~srah_ompl.analysis.figures.style.distinct_colours`). Planning time
    switches to a log axis (dots, no bars) when the means span more than 100x.

    gids: ``compare:{metric}:{label}`` (Rectangle, or Line2D on a log axis; value = width or
    x), ``compare-err:{metric}:{label}``; metrics: success (%), cost, risk_exposure,
    plan_time_ms; ``compare:solvable`` (Line2D at the solvable share, %).
    """
    scenario = scenario or main_scenario(store)
    if scenario is None or not has_trials(store, scenario, point):
        raise ValueError(f"no trials of scenario {scenario!r} at point {point}")
    by_label = rows_by_label(store, scenario, point)
    unit = map_unit(store, scenario, next(pr for p, pr, _ in store.points(scenario) if p == point))
    labels = [lb for lb in (labels or by_label) if by_label.get(lb)]
    kinds = {lb: "grid" if is_grid_planner(by_label[lb][0]["planner"]) else "continuous"
             for lb in labels}
    fig, axes = new_figure(7.2, 1.6 + 0.42 * len(labels) * 2, nrows=2, ncols=2, sharey=True)
    colours = distinct_colours(labels)
    solved = [{trial_key(r) for r in by_label[lb] if r["success"]} for lb in labels]
    common = set.intersection(*solved) if solved else set()
    values = {}
    for label in labels:
        rows = by_label[label]
        wins = [r for r in rows if trial_key(r) in common]
        k, n = sum(1 for r in rows if r["success"]), len(rows)
        lo, hi = wilson_interval(k, n)
        values[("success", label)] = (100 * k / n, 100 * lo, 100 * hi)
        for metric, pool in (("cost", wins), ("risk_exposure", wins), ("plan_time_ms", rows)):
            v = [_path_cost(r) if metric == "cost" else r[metric] for r in pool]
            if v:
                a, b = bootstrap_mean_ci(v)
                values[(metric, label)] = (float(np.mean(v)), a, b)
    times = [values[("plan_time_ms", lb)][0] for lb in labels if ("plan_time_ms", lb) in values]
    log_time = bool(times) and min(times) > 0 and max(times) / min(times) > 100
    for ax, (metric, xlabel) in zip(axes.flat, _METRICS):
        xlabel = xlabel.format(common=f"{len(common):,}", unit=unit)
        for y, label in enumerate(labels):
            colour = colours[label]
            hatch = "////" if kinds[label] == "continuous" else None
            if (metric, label) not in values:
                ax.text(0, y, " no trial that every planner solved", va="center", fontsize=7)
                continue
            v, lo, hi = values[(metric, label)]
            if metric == "plan_time_ms" and log_time:
                (art,) = ax.plot([v], [y], "o", color=colour, mec="black", ms=6, zorder=4)
            else:
                art = ax.barh(y, v, color=colour, hatch=hatch, edgecolor="#333333",
                              linewidth=0.6, height=0.65)[0]
            art.set_gid(f"compare:{metric}:{label}")
            _errorbar(ax, v, y, lo, hi, f"compare-err:{metric}:{label}", horizontal=True)
            fmt = "{:.1f}" if metric != "plan_time_ms" else "{:.3g}"
            ax.annotate(fmt.format(v), (hi, y), xytext=(3, 0), textcoords="offset points",
                        va="center", fontsize=7)
        if metric == "plan_time_ms" and log_time:
            ax.set_xscale("log")
            xlabel += ", log scale"
        else:
            ax.set_xlim(left=0)
            ax.margins(x=0.18)
        if metric == "success":
            ax.set_xlim(0, 112)
            ok, n_maps = solvable_share(store, scenario, point)
            if n_maps:
                share = 100 * ok / n_maps
                line = ax.axvline(share, color="#555555", ls="--", lw=1.0, zorder=5)
                line.set_gid("compare:solvable")
                ax.annotate(f"solvable\n{share:.1f}%", (share, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(2, -2), textcoords="offset points", va="top", fontsize=6.5,
                            color="#333333")
                xlabel += f"; dashed: solvable ({ok:,}/{n_maps:,})"
        ax.set_xlabel(xlabel)
    axes[0, 0].set_yticks(range(len(labels)), [f"{lb} ({kinds[lb]})" for lb in labels])
    axes[0, 0].invert_yaxis()
    ns = sorted({len(by_label[lb]) for lb in labels})
    params = {p: a for p, a, _ in store.points(scenario)}.get(point, {})
    where = f"{scenario}" + (f" {params}" if params else "")
    fig.suptitle(f"Planners compared on {where}, n = {'/'.join(map(str, ns))} trials each\n"
                 f"{setup_text(store, scenario, point)}\n"
                 "success: 95% Wilson intervals; means: 95% bootstrap intervals (2,000 resamples)",
                 fontsize=9)
    handles = [Patch(facecolor="#bbbbbb", edgecolor="#333333", label="grid planner")]
    handles += [Patch(facecolor=colours[lb], edgecolor="#333333", label=lb) for lb in labels]
    if "continuous" in kinds.values():
        handles.append(Patch(facecolor="#bbbbbb", edgecolor="#333333", hatch="////",
                             label="continuous planner"))
    bottom_legend(fig, handles)
    return fig
