"""Reading what the figures plot out of a results database, in one place."""

from __future__ import annotations

import os
from typing import Any

import grid
from srah_ompl.analysis.paper import BFS, GREEDY, GREEDY_WALK, SRAH
from srah_ompl.analysis.summary import summarise_point
from srah_ompl.planners.registry import is_continuous
from srah_ompl.experiments.runner import trial_seeds, world_for
from srah_ompl.experiments.scenario import WorldSpec
from srah_ompl.experiments.store import ResultStore

__all__ = [
    "PAPER_KEY", "has_trials", "main_scenario", "point_labels", "rows_by_label", "summary",
    "setup_text", "is_grid_planner", "solvable_share",
]

#: Which row of the paper's Table 1 a label is compared with (both greedy readings -> Greedy).
PAPER_KEY = {BFS: BFS, SRAH: SRAH, GREEDY: GREEDY, GREEDY_WALK: GREEDY}

#: The Table 1 scenarios, in the order their bars stand.
TABLE1_SCENARIOS = ("paper-table1", "paper-table1-2000", "paper-table1-replicated")


def has_trials(store: ResultStore, scenario: str, point: int | None = None) -> bool:
    if scenario not in store.scenario_names():
        return False
    return next(iter(store.trials(scenario, point)), None) is not None


def main_scenario(store: ResultStore) -> str | None:
    """The Table 1 run with the most trials present (2,000 before 200), else None."""
    for name in reversed(TABLE1_SCENARIOS):
        if has_trials(store, name):
            return name
    return None


def point_labels(store: ResultStore, scenario: str, point: int = 0) -> list[str]:
    """Labels that have trials at a point, in the scenario's order."""
    present = store.trial_labels(scenario, point)
    return [lb for lb in store.labels(scenario, point) if lb in present] + sorted(
        present - set(store.labels(scenario, point)))


def rows_by_label(store: ResultStore, scenario: str, point: int = 0,
                  with_paths: bool = False) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {lb: [] for lb in point_labels(store, scenario, point)}
    for row in store.trials(scenario, point, with_paths=with_paths):
        out[row["label"]].append(row)
    return out


def summary(store: ResultStore, scenario: str, point: int = 0) -> dict[str, Any]:
    """:func:`srah_ompl.analysis.summary.summarise_point` of one point."""
    params = {p: a for p, a, _ in store.points(scenario)}.get(point, {})
    return summarise_point(store, scenario, point, params)


def spec(store: ResultStore, scenario: str, point: int = 0) -> dict[str, Any]:
    return {p: s for p, _, s in store.points(scenario)}[point]


def setup_text(store: ResultStore, scenario: str, point: int = 0) -> str:
    """A short description of a point's setting, e.g. "15 x 15, rho = 0.2, p_dyn = 0.06,
    T_max = 300"; a static setting (p_dyn = 0) says so and gives no T_max, which cannot bind
    a planner that plans once on a map that never changes."""
    s = spec(store, scenario, point)
    w, d = s["world"], s["dynamics"]
    where = (f"map {os.path.basename(w['map'])}" if w.get("map") else
             f"{w['size']} \u00d7 {w['size']} maps, \u03c1 = {w['density']:g}")
    if d["p_dyn"] == 0:
        return f"{where}, static (no dynamic obstacles)"
    return f"{where}, p_dyn = {d['p_dyn']:g}, T_max = {s['t_max']}"


def solvable_share(store: ResultStore, scenario: str, point: int = 0) -> tuple[int, int]:
    """(trials whose static map has a start-goal path, trials) at a point, over the trials
    stored for its first label; the map of each is rebuilt from its seeds."""

    s = spec(store, scenario, point)
    w = s["world"]
    labels = point_labels(store, scenario, point)
    if not labels:
        return 0, 0
    ok = n = 0
    for r in store.trials(scenario, point, labels[0]):
        map_seed, _ = trial_seeds(r["seed"], r.get("stream", 0), s.get("independent_maps", False))
        world = world_for(WorldSpec(**w), map_seed)
        n += 1
        ok += bool(grid.bfs(world.blocked, world.start_cell, world.goal_cell).found)
    return ok, n


def is_grid_planner(name: str) -> bool:
    """Whether a registered planner name is a grid planner (else continuous)."""
    return not is_continuous(name)
