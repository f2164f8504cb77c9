"""Markdown that embeds the drawn figures, with a caption for each (for REPRODUCTION.md and
the README)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

__all__ = ["CAPTIONS", "figures_markdown", "caption_for"]

_NO_IMAGE = ("The paper's source has no image for this figure (an empty `\\includegraphics{ }`), "
             "so the paper's numbers shown are those of its Table 1.")

#: (title, caption) per file stem; ``fig7-planners-*`` share the ``fig7-planners`` entry.
CAPTIONS: dict[str, tuple[str, str]] = {
    "fig1-success": (
        "Task success per planner (paper's Fig. 1)",
        "Bars: share of trials reaching the goal within T_max, with 95% Wilson intervals, for "
        "each Table 1 run (trial counts in the legend; trial i uses seed i in both, so the "
        "smaller run is the start of the larger one). Hollow hatched bars: the paper's Table 1 values (no interval reported); "
        "both readings of Greedy are set beside the paper's one Greedy figure. " + _NO_IMAGE,
    ),
    "fig2-steps": (
        "Steps to completion over successful trials (paper's Fig. 2)",
        "Violins: kernel density of steps over successful trials only; dots: every such trial "
        "(jittered in x); black bar: median; filled diamond: our mean \u00b1 s.d.; hollow diamond: "
        "the paper's mean \u00b1 s.d. The dotted line is the fewest steps possible (the Manhattan "
        "distance from start to goal). Tick labels give how many trials succeeded. " + _NO_IMAGE,
    ),
    "fig3-overhead": (
        "Planning time against replans (paper's Fig. 3)",
        "Mean planning time per trial (all plans of the trial, the first included; log scale) "
        "against the mean number of replans, with 95% bootstrap intervals of both means. "
        "Hollow diamonds: the paper's Table 1 values, measured on another machine with "
        "another implementation, so only the ratios between planners are comparable. "
        + _NO_IMAGE,
    ),
    "fig4-example-map": (
        "Example 12 x 12 map with BFS and SRAH paths (paper's Fig. 4)",
        "random_world(12, 0.2, seed) for the first seed from 0 on which the BFS and SRAH "
        "paths differ. Orange: free cells with phi > 0, darker for larger phi; grey: "
        "obstacles. The legend gives each path's number of moves and the sum of phi over the "
        "cells it enters. The paper's example map itself is not available.",
    ),
    "fig4b-example-map-continuous": (
        "The example map in continuous space: RRT* under the risk and the length objective",
        "One OMPL RRT* run per objective (fixed seed, default iteration budget) from the start "
        "cell's centre to the goal cell's centre. J is the exact integral of 1 + phi along "
        "the path; length is Euclidean. One run of a sampling planner, an illustration rather "
        "than evidence.",
    ),
    "fig5-density": (
        "Task success against obstacle density (paper's Fig. 5)",
        "Success with 95% Wilson intervals per density (trials per point in the title). Left: no dynamic "
        "obstacles, as the paper's text says; right: p_dyn = 0.06, a reading under which "
        "the figure's claims could hold. Planners are offset slightly along x so that their intervals stay "
        "visible. Without dynamic obstacles BFS and SRAH are both complete, so they succeed "
        "on the same maps and their curves coincide. " + _NO_IMAGE,
    ),
    "fig5b-density-transient": (
        "Task success against obstacle density, transient obstacles",
        "As Fig. 5's right panel (p_dyn = 0.06, the same maps and events), with every dynamic "
        "obstacle gone after one time step. Success with 95% Wilson intervals per density "
        "(trials per point in the title).",
    ),
    "fig6-paired": (
        "SRAH against BFS trial by trial",
        "For the same trials (same map, same dynamic-obstacle events): how often both, only "
        "SRAH, only BFS or neither reached the goal. The exact McNemar test uses the two "
        "discordant counts only; the difference in success is given with Newcombe's 95% "
        "interval for paired proportions. A replicated run pools its streams and gives the "
        "range of the per-stream differences.",
    ),
    "fig7-planners": (
        "Planners compared: success, path cost, risk exposure, planning time",
        "Success with 95% Wilson intervals, beside the share of trials whose static map has a "
        "start-goal path (dashed: no planner can do better without dynamic obstacles); path "
        "cost J (executed length plus the integral of phi along it) and risk exposure (sum of "
        "phi over the cells occupied, step by step) on the trials that every planner of the "
        "figure solved, so that all means are over the same trials, and planning time per "
        "trial over all trials, as means with 95% bootstrap intervals. Grid planners plain, "
        "continuous planners hatched; each planner has its own colour.",
    ),
    "fig8-replay": (
        "One trial replayed",
        "Frames of one stored trial: the start, each replan and the end. Grey: static "
        "obstacles; black: dynamic obstacles that have appeared (a white cross in the frame "
        "they appear); circles: where the agent replanned; dotted: the rest of the path it "
        "went on to take.",
    ),
    "fig9-sensitivity": (
        "SRAH - BFS success gap under each reading of the protocol",
        "The paired success difference with a 95% percentile bootstrap interval over the "
        "paired trials (2,000 resamples), and the exact McNemar p, for every combination of "
        "the dynamic-obstacle options the paper leaves unstated; the first row is the "
        "default reading. The dashed line is the paper's +5.5 points.",
    ),
}


def caption_for(stem: str) -> tuple[str, str]:
    """(title, caption) of a figure file stem."""
    if stem in CAPTIONS:
        return CAPTIONS[stem]
    if stem.startswith("fig9b-") and stem.endswith("-trial"):
        return (f"One trial of scenario {stem[len('fig9b-'):-len('-trial')]} on a ROS map, in "
                "metres", "Frames of one stored trial on the scenario's last map (the first "
                "successful one with at least two replans): the start, each replan and the end. "
                "Grey: static obstacles; black: the disc obstacles that have appeared; circles: "
                "where the robot replanned; dotted: the rest of the path it went on to take. "
                "Axes in metres, in the map's frame.")
    if stem.startswith("fig7-planners-"):
        title, text = CAPTIONS["fig7-planners"]
        return f"{title}: scenario {stem[len('fig7-planners-'):]}", text
    return stem, ""


def figures_markdown(paths: Iterable[str | Path], relative_to: str | Path,
                     heading_level: int = 3) -> str:
    """Markdown embedding each PNG of ``paths`` (as returned by :func:`draw_all`) with its
    title and caption; links are relative to the folder ``relative_to`` (where the Markdown
    file lives). SVG and GIF versions of a figure are linked below its caption."""
    paths = [Path(p) for p in paths]
    by_stem: dict[str, dict[str, Path]] = {}
    for p in paths:
        by_stem.setdefault(p.stem, {})[p.suffix.lstrip(".").lower()] = p

    def rel(p: Path) -> str:
        return os.path.relpath(p, relative_to).replace(os.sep, "/")

    hashes = "#" * heading_level
    parts = []
    for stem, files in by_stem.items():
        if "png" not in files:
            continue
        title, text = caption_for(stem)
        links = [f"[{fmt.upper()}]({rel(files[fmt])})" for fmt in ("svg", "gif") if fmt in files]
        parts += [f"{hashes} {title}", "", f"![{title}]({rel(files['png'])})", ""]
        parts += [text + (" " if text and links else "") + (
            ("Also as " + ", ".join(links) + ".") if links else ""), ""]
    return "\n".join(parts).rstrip() + "\n"
