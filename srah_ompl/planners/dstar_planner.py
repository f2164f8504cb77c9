"""D* Lite behind the trial engine's planner interface: one incremental search per trial.

``dstar-lite`` plans on unit costs (length only); ``dstar-lite-srah`` on SRAH's costs
``length x (1 + phi)`` (weight 1, so its plans are optimal under that cost, like
``astar-risk``, where SRAH's weighted A* is within 1.2 of it). The planner builds one
:class:`grid.dstar_lite.DStarLite` at the first plan of a trial and, at every replan, feeds
it the cells changed since (the map view's change log) and the risk updated incrementally,
so a replan repairs the previous search instead of starting again. All of it happens inside
:meth:`DStarLitePlanner.plan` and so counts as planning time.

Examples
--------
>>> import numpy as np
>>> from srah_ompl.base.planner import MapView
>>> p = DStarLitePlanner("dstar-lite")
>>> view = MapView(np.zeros((4, 4), bool))
>>> p.reset(view.blocked.copy(), seed=0)
>>> p.plan(view, (0.5, 0.5), (3, 3)).cost
6.0
>>> view.blocked[1, 0] = view.blocked[0, 1] = True; view.changes += [(1, 0), (0, 1)]
>>> p.plan(view, (0.5, 0.5), (3, 3)) is None  # walled in
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from grid.dstar_lite import DStarLite
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES
from srah_ompl.base.planner import MapView, Path, Planner
from srah_ompl.base.risk import RISK_MODEL_NAMES, make_risk_model

__all__ = ["DStarLitePlanner", "DSTAR_PLANNERS"]

Cell = tuple[int, int]

#: name -> (default risk model, description)
DSTAR_PLANNERS: dict[str, tuple[str, str]] = {
    "dstar-lite": ("none", "D* Lite, unit cost, incremental replans"),
    "dstar-lite-srah": ("phi", "D* Lite, cost 1 + phi (w = 1), incremental replans"),
}


@dataclass
class DStarLitePlanner(Planner):
    """D* Lite kept across the replans of a trial.

    Parameters
    ----------
    name : {"dstar-lite", "dstar-lite-srah"}
    label : str
        Defaults to ``name``.
    connectivity : {4, 8}
    risk : {"none", "phi", "inflation"}, optional
        The risk model; by default none for ``dstar-lite`` and phi for ``dstar-lite-srah``.
    phi_thresholds, phi_values, outside_blocked
        Parameters of phi.
    inscribed_radius, inflation_radius, cost_scaling_factor
        Parameters of the inflation model in cells, named as in Nav2 (see
        :mod:`grid.inflation_cost`).
    """

    name: str
    label: str = ""
    connectivity: int = 4
    risk: str | None = None
    phi_thresholds: tuple[int, ...] = PAPER_THRESHOLDS
    phi_values: tuple[float, ...] = PAPER_VALUES
    outside_blocked: bool = False
    inscribed_radius: float = 1.0
    inflation_radius: float = 3.0
    cost_scaling_factor: float = 1.0
    replans: bool = True
    _search: DStarLite | None = field(default=None, init=False, repr=False)
    _risk: np.ndarray | None = field(default=None, init=False, repr=False)
    _cursor: int = field(default=0, init=False, repr=False)
    _goal: Cell | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.name not in DSTAR_PLANNERS:
            raise ValueError(f"unknown D* Lite planner {self.name!r}")
        self.label = self.label or self.name
        self.risk = DSTAR_PLANNERS[self.name][0] if self.risk is None else self.risk
        if self.risk not in ("none",) + RISK_MODEL_NAMES:
            raise ValueError(f"risk must be none, phi or inflation, got {self.risk!r}")
        if self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity}")
        self._field = make_risk_model(
            self.risk, phi_thresholds=self.phi_thresholds, phi_values=self.phi_values,
            outside_blocked=self.outside_blocked, inscribed_radius=self.inscribed_radius,
            inflation_radius=self.inflation_radius, cost_scaling_factor=self.cost_scaling_factor)

    def reset(self, blocked: np.ndarray, seed: int) -> None:
        self._search = None
        self._risk = None
        self._cursor = 0
        self._goal = None

    def plan(self, view: MapView, start: tuple[float, float], goal: Cell) -> Path | None:
        cell = (int(math.floor(start[1])), int(math.floor(start[0])))
        goal = (int(goal[0]), int(goal[1]))
        blocked = view.blocked
        if self._search is None or goal != self._goal:
            if blocked[goal]:
                return None
            self._risk = None if self._field is None else self._field.full(blocked)
            self._search = DStarLite(blocked, goal, self._risk, self.connectivity)
            self._goal = goal
        else:
            changed = list(view.changes_since(self._cursor))
            if changed:
                if self._field is not None:
                    self._field.update(self._risk, blocked, changed)
                self._search.update(changed, blocked, self._risk,
                                    phi_radius=1 if self._field is None else self._field.radius)
        self._cursor = len(view.changes)
        if blocked[goal]:
            return None
        result = self._search.plan(cell)
        if result.cells is None:
            return None
        return Path(cells=result.cells, cost=result.cost, expanded=result.expanded)
