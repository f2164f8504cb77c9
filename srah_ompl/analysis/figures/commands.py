"""The figure commands behind `srah figures DIR` and `srah show-trial DIR`."""

from __future__ import annotations

from collections.abc import Container
from pathlib import Path

from srah_ompl.analysis.figures import draw_all, show_trial
from srah_ompl.base.names import file_name_part
from srah_ompl.experiments.store import ResultStore

__all__ = ["figures_command", "show_trial_command"]


def _database(dir: str | Path) -> Path:
    db = Path(dir) / "results.sqlite"
    if not db.is_file():
        raise ValueError(f"{dir}: no results.sqlite in this folder (create one with "
                         f"`srah reproduce --out {dir}` or `srah run SCENARIO --out {dir}`)")
    return db


def figures_command(dir: str | Path, gif: bool = True, only: Container[str] | None = None,
                    skip: Container[str] = ()) -> list[Path]:
    """Draw every figure the results in DIR/results.sqlite allow into DIR/figures/ (those
    ``only`` and ``skip`` choose, as :func:`draw_all` reads them); return the written
    files. ValueError when DIR has no results database."""
    db = _database(dir)
    with ResultStore(db, readonly=True) as store:
        return draw_all(store, Path(dir) / "figures", gif=gif, only=only, skip=skip)


def show_trial_command(dir: str | Path, planner_label: str, trial: int,
                       gif: str | Path | None = None, scenario: str | None = None,
                       out: str | Path | None = None, point: int = 0) -> list[Path]:
    """Replay trial ``trial`` of ``planner_label`` from DIR/results.sqlite as a strip of
    frames (default DIR/figures/trial-SCENARIO-LABEL-TRIAL.png) and optionally a GIF.

    ``scenario`` defaults to the first stored scenario holding that trial of that label
    (e.g. trial 500 comes from ``paper-table1-2000`` when ``paper-table1`` has 200). Raises
    ValueError (naming the valid labels, or the stored trial range) when the label or the
    trial does not exist.
    """
    db = _database(dir)
    with ResultStore(db, readonly=True) as store:
        names = store.scenario_names()
        if scenario is None:
            having = [n for n in names
                      if next(iter(store.trials(n, point, planner_label)), None) is not None]
            if not having:
                valid = sorted({r["label"] for name in names for r in store.trials(name)})
                points = {n: sorted({r["point"] for r in store.trials(n, label=planner_label)})
                          for n in names}
                points = {n: p for n, p in points.items() if p}
                if points:  # the label exists, the point does not
                    raise ValueError(f"no point {point} with {planner_label!r} in {db}; --point "
                                     "may be " + "; ".join(f"{n}: {', '.join(map(str, p))}"
                                                           for n, p in points.items()))
                raise ValueError(f"no planner labelled {planner_label!r} in {db}; valid labels: "
                                 f"{', '.join(valid) or 'none (the database holds no trials)'}")
            ranges = {n: [r["trial"] for r in store.trials(n, point, planner_label)] for n in having}
            with_trial = [n for n in having if trial in ranges[n]]
            if not with_trial:
                raise ValueError(f"no trial {trial} of {planner_label!r} in {db}; stored trials: "
                                 + "; ".join(f"{n} {min(t)}..{max(t)}" for n, t in ranges.items()))
            scenario = with_trial[0]
        if out is None:
            out = Path(dir) / "figures" / (f"trial-{file_name_part(scenario)}-"
                                           f"{file_name_part(planner_label)}-{trial}.png")
        return show_trial(store, scenario, planner_label, trial, out, gif=gif, point=point)
