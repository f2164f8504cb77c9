"""The figures and the report of a results folder, drawn and written side by side.

`srah reproduce` ends with both: the figures (:func:`figures_command`) and REPRODUCTION.md
(:func:`write_report`), which lists the figures and rests on every point's summary (much
of their time: the bootstrap intervals). Drawn and computed one after the other they take
half a minute of one core, so with two cores or more the work is shared by two processes:
a second one first computes the summaries of :data:`SECOND_SUMMARIES` and hands them over,
then draws the figures of :data:`SECOND`, which need no summary; this one computes the
other summaries (kept for the report and the figures that show them), draws the other
figures and, once the second process's summaries are in, renders the report, draws those
of :data:`LAST`, and writes the report with its list of figures once the second process's
figures are drawn. The shares are about equal in CPU time. The files are those the two
commands write one after the other.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from srah_ompl.analysis.report import report_body, write_report
from srah_ompl.analysis.summary import keep_summaries, kept_summaries, summarise_scenario
from srah_ompl.experiments.pool import WorkerPool
from srah_ompl.experiments.store import ResultStore

__all__ = ["write_outputs", "SECOND", "SECOND_SUMMARIES", "LAST"]

#: The figures (stem groups of :func:`srah_ompl.analysis.figures.draw_all`) the second
#: process draws: some of those that need no summary.
SECOND = frozenset({"fig1", "fig4", "fig4b", "fig7", "fig8"})
#: The scenarios whose summaries the second process computes before its figures.
SECOND_SUMMARIES = ("sensitivity", "paper-density-transient")
#: The figures drawn last, on the second process's summaries.
LAST = frozenset({"fig5b", "fig9"})


def _figures(out_dir: str, only=None, skip=()) -> int:
    """Draw figures of ``out_dir``; how many files were written."""
    from srah_ompl.analysis.figures.commands import (
        figures_command,  # matplotlib loads only for drawing
    )

    return len(figures_command(out_dir, only=only, skip=skip))


def _summaries(out_dir: str | Path, names) -> None:
    """Compute (and so keep) the summaries of the scenarios ``names`` that are stored."""
    with ResultStore(Path(out_dir) / "results.sqlite", readonly=True) as store:
        for name in store.scenario_names():
            if name in names:
                summarise_scenario(store, name)


def _second_summaries(out_dir: str) -> dict[tuple, Any]:
    """The second process's first share: its summaries, which it returns."""
    _summaries(out_dir, SECOND_SUMMARIES)
    return kept_summaries()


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
        theirs = pool.submit(_second_summaries, str(out_dir))
        drawn = pool.submit(_figures, str(out_dir), only=SECOND)  # after the summaries
        try:
            with ResultStore(out_dir / "results.sqlite", readonly=True) as store:
                mine = [n for n in store.scenario_names() if n not in SECOND_SUMMARIES]
            _summaries(out_dir, mine)
            _figures(str(out_dir), skip=SECOND | LAST)
            keep_summaries(theirs.result())
            with ResultStore(out_dir / "results.sqlite", readonly=True) as store:
                body = report_body(store, quick=quick)  # all but its list of the figures
            _figures(str(out_dir), only=LAST)
            drawn.result()
        except BaseException:  # Ctrl-C or a failure here: the second process ends now
            pool.stop()
            raise
    return write_report(out_dir, quick=quick, body=body)
