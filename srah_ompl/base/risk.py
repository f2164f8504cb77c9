"""Risk models for move costs ``length x (1 + risk(target))``: SRAH's phi or Nav2 inflation.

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

from collections.abc import Iterable
from typing import Any

import numpy as np

import grid
from grid.inflation_cost import InflationParams, inflation_phi, update_inflation_phi
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES

__all__ = ["RiskModel", "RISK_MODEL_NAMES", "make_risk_model"]

#: "phi": the paper's blocked-neighbour count (Eq. 1); "inflation": Nav2's inflation cost.
RISK_MODEL_NAMES = ("phi", "inflation")


class RiskModel:
    """One risk model with its parameters.

    Parameters
    ----------
    model : {"phi", "inflation"}
    phi_thresholds, phi_values, outside_blocked
        The phi model's parameters (see :func:`grid.phi`).
    inflation : dict or InflationParams, optional
        The inflation model's parameters (inscribed_radius, inflation_radius,
        cost_scaling_factor, quantise, scale_max; see :mod:`grid.inflation_cost`).
    """

    def __init__(
        self,
        model: str = "phi",
        *,
        phi_thresholds=PAPER_THRESHOLDS,
        phi_values=PAPER_VALUES,
        outside_blocked: bool = False,
        inflation: dict[str, Any] | InflationParams | None = None,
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

    @property
    def radius(self) -> int:
        """How far (Chebyshev, in cells) a change of one cell can change the risk."""
        return 1 if self.model == "phi" else max(self._inflation.reach, 1)

    def full(self, blocked: np.ndarray) -> np.ndarray:
        """The risk of every cell of ``blocked`` (float64, 0 on blocked cells)."""
        if self.model == "phi":
            return grid.phi(blocked, table=self._table, outside_blocked=self._outside)
        return inflation_phi(blocked, self._inflation)

    def update(
        self, risk: np.ndarray, blocked: np.ndarray, cells: Iterable[tuple[int, int]]
    ) -> np.ndarray:
        """Update ``risk`` in place after ``cells`` changed state; returns it."""
        if self.model == "phi":
            return grid.update_phi(risk, blocked, cells, table=self._table,
                                   outside_blocked=self._outside)
        return update_inflation_phi(risk, blocked, cells, self._inflation)


def make_risk_model(
    risk: str,
    *,
    phi_thresholds=PAPER_THRESHOLDS,
    phi_values=PAPER_VALUES,
    outside_blocked: bool = False,
    inscribed_radius: float = 1.0,
    inflation_radius: float = 3.0,
    cost_scaling_factor: float = 1.0,
) -> RiskModel | None:
    """The risk model a planner entry names ("none" gives None), from its flat parameters."""
    if risk == "none":
        return None
    return RiskModel(risk, phi_thresholds=phi_thresholds, phi_values=phi_values,
                     outside_blocked=outside_blocked,
                     inflation=InflationParams(inscribed_radius, inflation_radius,
                                               cost_scaling_factor))
