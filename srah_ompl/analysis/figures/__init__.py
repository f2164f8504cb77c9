"""Figures of the reproduction: the paper's five and ours, drawn from a results database.

Every figure is a function returning a matplotlib Figure (Agg canvas, no display), so what it
plots can be checked from its artists; :func:`draw_all` draws each figure whose data the
database holds and saves it as PNG (150 dpi) and SVG.

=========================================  =====================================================
file stem                                  figure
=========================================  =====================================================
``fig1-success``                           success per planner, 95% Wilson (paper's Fig. 1)
``fig2-steps``                             steps over successful trials, violins (Fig. 2)
``fig3-overhead``                          planning time vs replans, bootstrap (Fig. 3)
``fig4-example-map``                       12 x 12 map, phi, BFS and SRAH paths (Fig. 4)
``fig4b-example-map-continuous``           the same map, RRT* under risk and length
``fig5-density``                           success vs density, p_dyn = 0 and 0.06 (Fig. 5)
``fig5b-density-transient``                the same at p_dyn = 0.06, transient obstacles
``fig6-paired``                            SRAH vs BFS trial by trial, McNemar
``fig7-planners[-SCENARIO]``               success, path cost, risk, planning time per planner
``fig8-replay`` (+ ``.gif``)               one trial replayed: obstacles appearing, replans
``fig9-sensitivity``                       SRAH - BFS gap under each protocol reading
=========================================  =====================================================
"""

from __future__ import annotations

from collections.abc import Container
from pathlib import Path

from srah_ompl.analysis.figures.data import (
    TABLE1_SCENARIOS,
    has_trials,
    main_scenario,
    point_labels,
)
from srah_ompl.analysis.figures.maps import (
    continuous_map_figure,
    example_map_figure,
    example_seed,
)
from srah_ompl.analysis.figures.markdown import CAPTIONS, figures_markdown
from srah_ompl.analysis.figures.replay import (
    pick_trial,
    trial_strip_figure,
    write_trial_gif,
)
from srah_ompl.analysis.figures.results import (
    comparison_figure,
    overhead_figure,
    paired_figure,
    steps_figure,
    success_figure,
)
from srah_ompl.analysis.figures.style import DPI, planner_colour, save_figure
from srah_ompl.analysis.figures.sweeps import density_figure, sensitivity_figure
from srah_ompl.analysis.paper import BFS, MAP_SCENARIOS, SRAH
from srah_ompl.base.files import make_folder, replacing
from srah_ompl.base.names import file_name_part
from srah_ompl.experiments.store import ResultStore

__all__ = [
    "draw_all", "show_trial", "figures_markdown", "CAPTIONS", "planner_colour",
    "success_figure", "steps_figure", "overhead_figure", "example_map_figure",
    "continuous_map_figure", "density_figure", "paired_figure", "comparison_figure",
    "trial_strip_figure", "write_trial_gif", "sensitivity_figure", "save_figure", "example_seed",
]

_PAPER = (*TABLE1_SCENARIOS, "paper-density", "sensitivity", "paper-density-transient")


def draw_all(store: ResultStore, out_dir: str | Path, *, gif: bool = True,
             continuous: bool = True, only: Container[str] | None = None,
             skip: Container[str] = ()) -> list[Path]:
    """Draw every figure whose data ``store`` holds into ``out_dir`` (PNG + SVG each; the
    replay also as a GIF unless ``gif`` is false) and return the written paths. Scenarios
    that are absent are skipped; the example maps need no data and are always drawn (the
    continuous one when OMPL is importable and ``continuous``). ``only`` and ``skip`` choose
    figures by the part of their file stem before its first ``-`` after ``figN`` (e.g.
    ``fig7`` or ``fig4b``), so that two processes can share the drawing."""
    out_dir = Path(out_dir)
    written: list[Path] = []

    def wanted(stem: str) -> bool:
        group = stem.split("-", 1)[0]
        return (only is None or group in only) and group not in skip

    def save(draw, stem: str) -> None:
        if wanted(stem):
            written.extend(save_figure(draw(), out_dir, stem))

    main = main_scenario(store)
    if any(has_trials(store, s, 0) for s in TABLE1_SCENARIOS):
        save(lambda: success_figure(store), "fig1-success")
    if main:
        save(lambda: steps_figure(store, main), "fig2-steps")
        save(lambda: overhead_figure(store, main), "fig3-overhead")
    save(example_map_figure, "fig4-example-map")
    if continuous:
        save(continuous_map_figure, "fig4b-example-map-continuous")
    if has_trials(store, "paper-density"):
        save(lambda: density_figure(store), "fig5-density")
    if has_trials(store, "paper-density-transient"):
        save(lambda: density_figure(store, "paper-density-transient"), "fig5b-density-transient")
    if wanted("fig6") and any(has_trials(store, s, 0)
                              and {SRAH, BFS} <= set(point_labels(store, s, 0))
                              for s in TABLE1_SCENARIOS):
        save(lambda: paired_figure(store), "fig6-paired")
    if main:
        save(lambda: comparison_figure(store, main), "fig7-planners")
    for name in store.scenario_names() if wanted("fig7") else ():
        if name in _PAPER:
            continue
        pts = [p for p, _, _ in store.points(name) if has_trials(store, name, p)]
        for p in pts:
            stem = f"fig7-planners-{file_name_part(name)}" + (f"-p{p}" if len(pts) > 1 else "")
            save(lambda: comparison_figure(store, name, p), stem)
    if main and wanted("fig8"):
        labels = point_labels(store, main, 0)
        label = SRAH if SRAH in labels else labels[0]
        trial = pick_trial(store, main, label)
        save(lambda: trial_strip_figure(store, main, label, trial), "fig8-replay")
        if gif:
            written.append(write_trial_gif(store, main, label, trial, out_dir / "fig8-replay.gif"))
    if has_trials(store, "sensitivity") and wanted("fig9"):
        pts = [p for p, _, _ in store.points("sensitivity")]
        if any({SRAH, BFS} <= set(point_labels(store, "sensitivity", p)) for p in pts):
            save(lambda: sensitivity_figure(store), "fig9-sensitivity")
    for name in MAP_SCENARIOS if wanted("fig9b") else ():  # one trial on a real map, in metres
        pts = [p for p, _, _ in store.points(name) if has_trials(store, name, p)] \
            if name in store.scenario_names() else []
        if pts:
            labels = point_labels(store, name, pts[-1])
            label = SRAH if SRAH in labels else labels[0]
            trial = pick_trial(store, name, label, pts[-1])
            try:
                fig = trial_strip_figure(store, name, label, trial, pts[-1])
            except (OSError, ValueError):  # its map file is not here: no figure of it
                continue
            save(lambda: fig, f"fig9b-{file_name_part(name)}-trial")
    return written


def show_trial(store: ResultStore, scenario: str, label: str, trial: int,
               out_png: str | Path, gif: str | Path | None = None,
               point: int = 0) -> list[Path]:
    """Replay one stored trial as a strip of frames in ``out_png`` (150 dpi; an ``.svg``
    name gives SVG) and, with ``gif``, as an animated GIF; return the written paths. Raises
    ValueError when the scenario, point, label or trial does not exist."""
    fig = trial_strip_figure(store, scenario, label, trial, point)
    out_png = Path(out_png)
    make_folder(out_png.parent)
    with replacing(out_png) as f:
        fig.savefig(f, dpi=DPI, format=out_png.suffix.lstrip(".").lower() or "png")
    written = [out_png]
    if gif is not None:
        written.append(write_trial_gif(store, scenario, label, trial, gif, point))
    return written
