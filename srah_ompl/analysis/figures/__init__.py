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
from srah_ompl.analysis.paper import BFS, SRAH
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
             continuous: bool = True) -> list[Path]:
    """Draw every figure whose data ``store`` holds into ``out_dir`` (PNG + SVG each; the
    replay also as a GIF unless ``gif`` is false) and return the written paths. Scenarios
    that are absent are skipped; the example maps need no data and are always drawn (the
    continuous one when OMPL is importable and ``continuous``)."""
    out_dir = Path(out_dir)
    written: list[Path] = []

    def save(fig, stem: str) -> None:
        written.extend(save_figure(fig, out_dir, stem))

    main = main_scenario(store)
    if any(has_trials(store, s, 0) for s in TABLE1_SCENARIOS):
        save(success_figure(store), "fig1-success")
    if main:
        save(steps_figure(store, main), "fig2-steps")
        save(overhead_figure(store, main), "fig3-overhead")
    save(example_map_figure(), "fig4-example-map")
    if continuous:
        save(continuous_map_figure(), "fig4b-example-map-continuous")
    if has_trials(store, "paper-density"):
        save(density_figure(store), "fig5-density")
    if has_trials(store, "paper-density-transient"):
        save(density_figure(store, "paper-density-transient"), "fig5b-density-transient")
    if any(has_trials(store, s, 0) and {SRAH, BFS} <= set(point_labels(store, s, 0))
           for s in TABLE1_SCENARIOS):
        save(paired_figure(store), "fig6-paired")
    if main:
        save(comparison_figure(store, main), "fig7-planners")
    for name in store.scenario_names():
        if name in _PAPER:
            continue
        pts = [p for p, _, _ in store.points(name) if has_trials(store, name, p)]
        for p in pts:
            stem = f"fig7-planners-{file_name_part(name)}" + (f"-p{p}" if len(pts) > 1 else "")
            save(comparison_figure(store, name, p), stem)
    if main:
        labels = point_labels(store, main, 0)
        label = SRAH if SRAH in labels else labels[0]
        trial = pick_trial(store, main, label)
        save(trial_strip_figure(store, main, label, trial), "fig8-replay")
        if gif:
            written.append(write_trial_gif(store, main, label, trial, out_dir / "fig8-replay.gif"))
    if has_trials(store, "sensitivity"):
        pts = [p for p, _, _ in store.points("sensitivity")]
        if any({SRAH, BFS} <= set(point_labels(store, "sensitivity", p)) for p in pts):
            save(sensitivity_figure(store), "fig9-sensitivity")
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
