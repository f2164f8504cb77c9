"""Risk: the models of a cell's risk (SRAH's phi, Nav2's inflation cost) and the risk field,
the cost density 1 + lambda * risk over a map that changes.

A move's cost on the grid is ``length x (1 + risk(target))``; in continuous space a path's cost
is the exact integral of the density along it (:class:`RiskField`).

A :class:`RiskModel` computes the risk of a whole map and updates it in place after map
changes, and says how far one cell's change reaches (``radius``), which an incremental
planner needs to know which cells' risk to compare (:meth:`grid.dstar_lite.DStarLite.update`).

Examples
--------
>>> import numpy as np
>>> b = np.zeros((4, 4), bool); b[0, 0] = True
>>> f = RiskModel("phi")
>>> risk = f.full(b); f.radius
1
>>> b[3, 3] = True
>>> np.array_equal(f.update(risk, b, [(3, 3)]), RiskModel("phi").full(b))
True
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

import grid
from grid.inflation_cost import InflationParams, inflation_phi, update_inflation_phi
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES
from grid.shut_in import DEFAULT_Q, DEFAULT_SCALE, shut_in_risk, update_shut_in_risk
from srah_ompl.base.raster import (
    cell_of,
    flatten,
    motion_cost,
    motion_cost_compiled,
    motion_costs,
)

__all__ = ["RiskModel", "RISK_MODEL_NAMES", "risk_model_of", "RiskField"]

#: "phi": the paper's blocked-neighbour count (Eq. 1); "inflation": Nav2's inflation cost.
RISK_MODEL_NAMES = ("phi", "inflation", "shut-in")


class RiskModel:
    """One risk model with its parameters.

    Parameters
    ----------
    model : {"phi", "inflation", "shut-in"}
    phi_thresholds, phi_values, outside_blocked
        The phi model's parameters (see :func:`grid.phi`).
    inflation : dict or InflationParams, optional
        The inflation model's parameters (inscribed_radius, inflation_radius,
        cost_scaling_factor, quantise, scale_max; see :mod:`grid.inflation_cost`).
    shut_in_q, shut_in_scale
        The shut-in hazard's parameters (:mod:`grid.shut_in`). It is the one model that
        depends on the goal: :meth:`full` and :meth:`update` then need ``goal``.
    """

    def __init__(
        self,
        model: str = "phi",
        *,
        phi_thresholds=PAPER_THRESHOLDS,
        phi_values=PAPER_VALUES,
        outside_blocked: bool = False,
        inflation: dict[str, Any] | InflationParams | None = None,
        shut_in_q: float = DEFAULT_Q,
        shut_in_scale: float = DEFAULT_SCALE,
    ) -> None:
        if model not in RISK_MODEL_NAMES:
            raise ValueError(f"risk model must be one of {', '.join(RISK_MODEL_NAMES)}, got {model!r}")
        self.model = model
        self._table = grid.risk_table(phi_thresholds, phi_values)
        self._outside = bool(outside_blocked)
        if isinstance(inflation, InflationParams):
            self._inflation = inflation
        else:
            self._inflation = InflationParams(**(inflation or {}))
        self._shut_in = (float(shut_in_q), float(shut_in_scale))

    @property
    def needs_goal(self) -> bool:
        """Whether the risk depends on the goal (the shut-in hazard does)."""
        return self.model == "shut-in"

    @property
    def radius(self) -> int:
        """How far (Chebyshev, in cells) a change of one cell can change the risk."""
        if self.model == "phi":
            return 1
        if self.model == "shut-in":
            return 1 << 30  # connectivity is global: any change can change any cell
        return max(self._inflation.reach, 1)

    def full(self, blocked: np.ndarray, goal: tuple[int, int] | None = None) -> np.ndarray:
        """The risk of every cell of ``blocked`` (float64, 0 on blocked cells)."""
        if self.model == "phi":
            return grid.phi(blocked, table=self._table, outside_blocked=self._outside)
        if self.model == "shut-in":
            if goal is None:
                raise ValueError("the shut-in risk needs the goal cell")
            q, scale = self._shut_in
            return shut_in_risk(blocked, goal, q=q, scale=scale)
        return inflation_phi(blocked, self._inflation)

    def update(
        self, risk: np.ndarray, blocked: np.ndarray, cells: Iterable[tuple[int, int]],
        goal: tuple[int, int] | None = None,
    ) -> np.ndarray:
        """Update ``risk`` in place after ``cells`` changed state; returns it."""
        if self.model == "phi":
            return grid.update_phi(risk, blocked, cells, table=self._table,
                                   outside_blocked=self._outside)
        if self.model == "shut-in":
            if goal is None:
                raise ValueError("the shut-in risk needs the goal cell")
            q, scale = self._shut_in
            return update_shut_in_risk(risk, blocked, cells, goal, q=q, scale=scale)
        return update_inflation_phi(risk, blocked, cells, self._inflation)


def risk_model_of(params: Mapping[str, Any]) -> RiskModel | None:
    """The risk model of a resolved planner entry (:func:`srah_ompl.base.registry.resolve`);
    None for ``risk = "none"``."""
    if params["risk"] == "none":
        return None
    return RiskModel(params["risk"], phi_thresholds=params["phi_thresholds"],
                     phi_values=params["phi_values"], outside_blocked=params["outside_blocked"],
                     inflation=InflationParams(params["inscribed_radius"],
                                               params["inflation_radius"],
                                               params["cost_scaling_factor"]),
                     shut_in_q=params["shut_in_q"], shut_in_scale=params["shut_in_scale"])


class RiskField:
    """phi of a map and the cost density 1 + risk_weight * phi, kept in sync with the map.

    Parameters
    ----------
    blocked : (H, W) bool array
        The map (copied).
    risk_weight : float
        lambda, the weight of phi in the cost density (>= 0).
    model : risk_models.RiskModel, optional
        The risk model whose values are "phi" here: the paper's phi by default, or e.g.
        Nav2's inflation cost.

    Attributes
    ----------
    phi : (H, W) float array
    cost : (H * W,) float64 array
        The cost density of every cell, flat row-major (``cost[r * W + c]``), updated in
        place.
    """

    def __init__(
        self,
        blocked: np.ndarray,
        risk_weight: float = 1.0,
        *,
        model: RiskModel | None = None,
        goal: tuple[int, int] | None = None,
    ) -> None:
        if not risk_weight >= 0:
            raise ValueError(f"risk_weight must be >= 0, got {risk_weight!r}")
        self.blocked = np.array(blocked, dtype=bool)
        self.height, self.width = self.blocked.shape
        self.risk_weight = float(risk_weight)
        self.model = model or RiskModel("phi")
        self.goal = goal
        if self.model.needs_goal and goal is None:
            self.phi = np.zeros(self.blocked.shape)  # until set_goal
        else:
            self.phi = self.model.full(self.blocked, goal)
        self.cost = (1.0 + self.risk_weight * self.phi).ravel()

    def set_goal(self, goal: tuple[int, int]) -> None:
        """The goal cell, for a risk model that depends on it (recomputed in place)."""
        goal = (int(goal[0]), int(goal[1]))
        if self.model.needs_goal and goal != self.goal:
            self.goal = goal
            self.phi[...] = self.model.full(self.blocked, goal)
            self.cost[:] = 1.0 + self.risk_weight * self.phi.ravel()

    def apply_changes(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]) -> None:
        """Update phi and the cost density after ``cells`` of ``blocked`` changed."""
        cells = [(int(r), int(c)) for r, c in cells]
        if not cells:
            return
        for r, c in cells:
            self.blocked[r, c] = bool(blocked[r, c])
        if self.model.needs_goal and self.goal is None:
            return
        self.model.update(self.phi, self.blocked, cells, self.goal)
        reach = self.model.radius
        h, w, lam = self.height, self.width, self.risk_weight
        if reach >= max(h, w):
            self.cost[:] = 1.0 + lam * self.phi.ravel()
            return
        touched = {(rr, cc) for r, c in cells
                   for rr in range(max(r - reach, 0), min(r + reach + 1, h))
                   for cc in range(max(c - reach, 0), min(c + reach + 1, w))}
        for rr, cc in touched:
            self.cost[rr * w + cc] = 1.0 + lam * float(self.phi[rr, cc])

    def density(self, x: float, y: float) -> float:
        """The cost density at the point (x, y) (its cell's 1 + lambda * phi)."""
        r, c = cell_of(min(max(x, 0.0), self.width), min(max(y, 0.0), self.height),
                       self.width, self.height)
        return float(self.cost[r * self.width + c])

    def segment_cost(self, p: tuple[float, float], q: tuple[float, float]) -> float:
        """The exact integral of the cost density along p -> q."""
        return float(motion_cost_compiled(float(p[0]), float(p[1]), float(q[0]), float(q[1]),
                                          self.cost, self.width, self.height))

    def segment_costs(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The integral along every motion a[i] -> b[i] ((n, 2) arrays), vectorised."""
        return motion_costs(a, b, self.cost, self.width, self.height)

    def path_cost(self, points: np.ndarray) -> float:
        """The exact integral of the cost density along the polyline ``points``."""
        pts = [(float(x), float(y)) for x, y in np.asarray(points, dtype=np.float64)]
        return float(sum(self.segment_cost(a, b) for a, b in zip(pts, pts[1:])))

    def path_risk(self, points: np.ndarray) -> float:
        """The integral of phi alone along the polyline (the risk part of the cost)."""
        if self.risk_weight > 0:
            length = float(np.sum(np.hypot(*np.diff(np.asarray(points, dtype=np.float64), axis=0).T)))
            return (self.path_cost(points) - length) / self.risk_weight
        phi_flat = flatten(self.phi)
        pts = [(float(x), float(y)) for x, y in np.asarray(points, dtype=np.float64)]
        return float(sum(motion_cost(a[0], a[1], b[0], b[1], phi_flat, self.width, self.height)
                         for a, b in zip(pts, pts[1:])))
