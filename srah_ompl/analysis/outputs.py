"""The figures and the report of a results folder, drawn and written side by side.

`srah reproduce` ends with both: the figures (:func:`figures_command`) and REPRODUCTION.md
(:func:`write_report`), which lists the figures and rests on every point's summary. Drawn
and computed one after the other they take over a minute of one core, so with two cores
or more a second process draws the figures of :data:`SECOND` (the replay and its GIF, the
example maps, the per-planner comparisons) while this one computes the summaries (kept for
the report and the figures that show them) and draws the others; the report is written
once both are done. The files are those the two commands write one after the other.
"""

from __future__ import annotations

import os
from pathlib import Path

from srah_ompl.analysis.report import write_report
from srah_ompl.analysis.summary import summarise_scenario
from srah_ompl.experiments.pool import WorkerPool
from srah_ompl.experiments.store import ResultStore

__all__ = ["write_outputs", "SECOND"]

#: The figures (stem groups of :func:`srah_ompl.analysis.figures.draw_all`) the second
#: process draws: those that need no summary.
SECOND = frozenset({"fig4", "fig4b", "fig7", "fig8"})


def _figures(out_dir: str, only=None, skip=()) -> int:
    """Draw figures of ``out_dir``; how many files were written."""
    from srah_ompl.analysis.figures.commands import (
        figures_command,  # matplotlib loads only for drawing
    )

    return len(figures_command(out_dir, only=only, skip=skip))


def write_outputs(out_dir: str | Path, *, quick: bool = False,
                  workers: int | None = None) -> Path:
    """Draw DIR/figures/ and write DIR/REPRODUCTION.md from DIR/results.sqlite; return the
    report's path. ``workers`` is the number of processes to use (default: the cores);
    with 1 the figures come first, then the report, in this process."""
    out_dir = Path(out_dir)
    if (workers or os.cpu_count() or 1) < 2:
        _figures(str(out_dir))
        return write_report(out_dir, quick=quick)
    with WorkerPool(1) as pool:
        second = pool.submit(_figures, str(out_dir), SECOND)
        with ResultStore(out_dir / "results.sqlite", readonly=True) as store:
            for name in store.scenario_names():  # kept for the report (read-only store)
                summarise_scenario(store, name)
        _figures(str(out_dir), skip=SECOND)
        second.result()
    return write_report(out_dir, quick=quick)
