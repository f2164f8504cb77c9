"""Figures over a scenario's sweep: success against obstacle density (the paper's Fig. 5)
and the SRAH - BFS gap under each reading of the protocol (sensitivity)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.lines import Line2D

from srah_ompl.analysis.figures.data import has_trials, rows_by_label, setup_text
from srah_ompl.analysis.figures.style import (
    PAPER_COLOUR,
    bottom_legend,
    new_figure,
    planner_colour,
    styled,
)
from srah_ompl.analysis.paper import BFS, SRAH
from srah_ompl.analysis.stats import (
    bootstrap_mean_ci,
    mcnemar_exact,
    paired_counts,
    wilson_interval,
)
from srah_ompl.analysis.summary import trial_key
from srah_ompl.experiments.store import ResultStore

__all__ = ["density_figure", "sensitivity_figure", "paired_gap", "option_text"]

#: The paper's Table 1 gap, SRAH - BFS, in percentage points.
PAPER_GAP_PP = 62.0 - 56.5


# -- 5. density ----------------------------------------------------------------------------
@styled
def density_figure(store: ResultStore, scenario: str = "paper-density",
                   labels: Sequence[str] | None = None):
    """Task success against static obstacle density, one panel per p_dyn (the paper's Fig. 5
    has none: its text says no dynamic obstacles), with 95% Wilson intervals. Planners are
    offset a little along x so that their intervals do not hide each other.

    gids: ``density:{p_dyn:g}:{label}`` (Line2D; x = density plus the planner's small offset,
    within 15% of the density step; y = success %),
    ``density-err:{p_dyn:g}:{label}:{density:g}`` (interval, %).
    """
    if not has_trials(store, scenario):
        raise ValueError(f"no trials of scenario {scenario!r}")
    points = store.points(scenario)
    panels: dict[float, list[tuple[int, float]]] = {}
    for p, params, spec in points:
        p_dyn = params.get("p_dyn", spec["dynamics"]["p_dyn"])
        density = params.get("density", spec["world"]["density"])
        panels.setdefault(p_dyn, []).append((p, density))
    rows = {p: rows_by_label(store, scenario, p) for p, _, _ in points}
    if labels is None:
        labels = list(dict.fromkeys(lb for p in rows for lb in rows[p]))
    labels = list(labels)
    fig, axes = new_figure(3.4 * len(panels) + 0.4, 4.0, ncols=len(panels), squeeze=False,
                           sharey=True)
    densities = sorted({d for pts in panels.values() for _, d in pts})
    step = min(np.diff(densities)) if len(densities) > 1 else 0.1
    offsets = (np.arange(len(labels)) - (len(labels) - 1) / 2) * step * 0.09
    ns = set()
    for ax, (p_dyn, pts) in zip(axes[0], sorted(panels.items())):
        pts = sorted(pts, key=lambda t: t[1])
        for off, label in zip(offsets, labels):
            xs, ys = [], []
            for p, d in pts:
                rs = rows[p].get(label, [])
                if not rs:
                    continue
                n, k = len(rs), sum(1 for r in rs if r["success"])
                ns.add(n)
                lo, hi = wilson_interval(k, n)
                xs.append(d)
                ys.append(100 * k / n)
                cont = ax.errorbar([d + off], [100 * k / n],
                                   yerr=[[100 * (k / n - lo)], [100 * (hi - k / n)]], fmt="none",
                                   ecolor=planner_colour(label), elinewidth=1.1, capsize=2.5)
                cont.lines[2][0].set_gid(f"density-err:{p_dyn:g}:{label}:{d:g}")
            (line,) = ax.plot(np.array(xs) + off, ys, "-o", color=planner_colour(label), ms=4.5,
                              mec="black", mew=0.5, label=label)
            line.set_gid(f"density:{p_dyn:g}:{label}")
        what = "no dynamic obstacles (the paper's text)" if p_dyn == 0 else "as in Table 1"
        ax.set_title(f"p_dyn = {p_dyn:g}: {what}")
        ax.set_xticks(densities, [f"{d:g}" for d in densities])
        ax.set_xlabel("static obstacle density \u03c1 (fraction of cells)")
        ax.set_ylim(0, 100)
    axes[0, 0].set_ylabel("task success (% of trials)")
    w = store.points(scenario)[0][2]
    fig.suptitle(f"Task success vs obstacle density ({scenario}): {w['world']['size']} \u00d7 "
                 f"{w['world']['size']} maps, T_max = {w['t_max']}, n = "
                 f"{'/'.join(map(str, sorted(ns)))} trials per point\n"
                 "error bars: 95% Wilson intervals; planners offset slightly in x for legibility",
                 fontsize=9)
    bottom_legend(fig, [Line2D([], [], color=planner_colour(lb), marker="o", mec="black",
                               mew=0.5, label=lb) for lb in labels])
    return fig


# -- 9. sensitivity ------------------------------------------------------------------------
def paired_gap(rows_a: list[dict[str, Any]], rows_b: list[dict[str, Any]]) -> dict[str, Any]:
    """Success of a minus success of b over the trials both ran: the mean difference, its
    95% percentile bootstrap interval (resampling trials, 2,000 resamples, seed 0) and the
    exact McNemar p-value."""
    sa = {trial_key(r): bool(r["success"]) for r in rows_a}
    sb = {trial_key(r): bool(r["success"]) for r in rows_b}
    common = sorted(set(sa) & set(sb))
    d = [int(sa[t]) - int(sb[t]) for t in common]
    counts = paired_counts([sa[t] for t in common], [sb[t] for t in common])
    lo, hi = bootstrap_mean_ci(d) if d else (float("nan"), float("nan"))
    return {"n": len(common), "gap": float(np.mean(d)) if d else float("nan"), "ci": (lo, hi),
            "p_value": mcnemar_exact(counts["a_only"], counts["b_only"]), **counts}


_OPTION_TEXT = {
    "neighbourhood": lambda v: f"{v}-nbhd",
    "persistent": lambda v: "persistent" if v else "transient",
    "goal_exempt": lambda v: "goal exempt" if v else "goal can block",
    "timing": lambda v: f"events {v} move",
}


def option_text(params: dict[str, Any], keys: Sequence[str] | None = None) -> str:
    """A sweep point's options in words, in ``keys`` order, e.g. "8-nbhd, persistent, ...".

    >>> option_text({"timing": "after", "neighbourhood": 4}, ["neighbourhood", "timing"])
    '4-nbhd, events after move'
    """
    keys = [k for k in (keys or []) if k in params] + [k for k in params if k not in (keys or [])]
    return ", ".join(_OPTION_TEXT.get(k, lambda v, k=k: f"{k} = {v}")(params[k]) for k in keys)


@styled
def sensitivity_figure(store: ResultStore, scenario: str = "sensitivity", a: str = SRAH,
                       b: str = BFS):
    """The success gap ``a`` - ``b`` (percentage points) at every point of a sweep, with its
    95% percentile bootstrap interval over the paired trials and the exact McNemar p; the
    first point is the default reading. The paper's Table 1 gap is marked.

    gids: ``sensitivity:{point}`` (Line2D at (gap in pp, row)), ``sensitivity-err:{point}``.
    """
    if not has_trials(store, scenario):
        raise ValueError(f"no trials of scenario {scenario!r}")
    points = store.points(scenario)
    gaps = []
    for p, params, _ in points:
        rows = rows_by_label(store, scenario, p)
        if rows.get(a) and rows.get(b):
            gaps.append((p, params, paired_gap(rows[a], rows[b])))
    if not gaps:
        raise ValueError(f"no point of {scenario!r} has trials of both {a!r} and {b!r}")
    try:
        keys = store.scenario_info(scenario)["sweep_keys"]
    except KeyError:
        keys = []
    fig, ax = new_figure(7.2, 2.0 + 0.28 * len(gaps))
    ticks, p_ticks = [], []
    for y, (p, params, g) in enumerate(gaps):
        x, (lo, hi) = 100 * g["gap"], g["ci"]
        cont = ax.errorbar([x], [y], xerr=[[x - 100 * lo], [100 * hi - x]], fmt="none",
                           ecolor="black", elinewidth=1.1, capsize=2.5)
        cont.lines[2][0].set_gid(f"sensitivity-err:{p}")
        (pt,) = ax.plot([x], [y], "o", color=planner_colour(a), mec="black", ms=6, zorder=4)
        pt.set_gid(f"sensitivity:{p}")
        default = " (default)" if y == 0 else ""
        ticks.append(f"{option_text(params, keys)}{default}")
        p_ticks.append(f"p = {g['p_value']:.2g}")
    ax.axvline(0, color="#777777", lw=0.9)
    ax.axvline(PAPER_GAP_PP, color=PAPER_COLOUR, lw=1, ls="--")
    ax.annotate(f"paper, Table 1: {PAPER_GAP_PP:+.1f}", (PAPER_GAP_PP, 1.0),
                xycoords=("data", "axes fraction"), xytext=(3, -2), textcoords="offset points",
                va="top", fontsize=7.5)
    ax.set_yticks(range(len(gaps)), ticks)
    ax.set_ylim(len(gaps) - 0.5, -0.5)
    right = ax.twinx()
    right.set_ylim(ax.get_ylim())
    right.set_yticks(range(len(gaps)), p_ticks)
    right.tick_params(length=0)
    right.spines["right"].set_visible(False)
    right.spines["top"].set_visible(False)
    ax.set_xlabel(f"success of {a} minus success of {b} (percentage points)")
    ns = sorted({g["n"] for _, _, g in gaps})
    fig.suptitle(f"{a} - {b} success gap under each reading of the dynamic-obstacle protocol "
                 f"({scenario})\n{setup_text(store, scenario, gaps[0][0])}, n = "
                 f"{'/'.join(map(str, ns))} paired trials per row\nerror bars: 95% percentile "
                 "bootstrap over paired trials (2,000 resamples); right: exact McNemar p",
                 fontsize=9)
    return fig
