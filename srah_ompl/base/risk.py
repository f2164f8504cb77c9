"""Risk: the models of a cell's risk (SRAH's phi, Nav2's inflation cost) and the risk field,
the cost density 1 + lambda * risk over a map that changes.

A move's cost on the grid is ``length x (1 + risk(target))``; in continuous space a path's cost
is the exact integral of the density along it (:class:`RiskField`).

A :class:`RiskModel` computes the risk of a whole map and updates it in place after map
changes, and says how far one cell's change reaches (``radius``), which an incremental
planner needs to know which cells' risk to compare (:meth:`grid.dstar_lite.DStarLite.update`).

The robot's scale (docs/design.md, "Risk at the robot's scale"): with a robot radius r
(cells) and a risk cell of side s (cells), phi is SRAH's blocked-neighbour count over a
lattice of risk cells (:func:`grid.phi_lattice.phi_lattice` with ``step = max(1, round(s))``)
taken on the robot's configuration map, the cells whose centre the disc cannot occupy
(:func:`srah_ompl.base.footprint.centre_blocked`). The default risk cell is the robot's
diameter 2r, or one map cell for a point robot; with r = 0 and s = 1 it is the paper's phi,
computed by :func:`grid.phi` itself. The shut-in hazard is taken over the same risk cells on
the same configuration map (:mod:`grid.shut_in_lattice`); with r = 0 and s = 1 it is
:func:`grid.shut_in.shut_in_risk` on the map itself. The inflation model's defaults follow the same scale:
inscribed radius r (one risk cell for a point robot), inflation radius the inscribed radius
plus two risk cells, cost scaling factor 1 per risk cell; on the paper's maps 1, 3 and 1.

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

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

import grid
from grid.inflation_cost import InflationParams, inflation_phi, update_inflation_phi
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES
from grid.phi_lattice import lattice_reach, phi_lattice
from grid.shut_in import DEFAULT_Q, DEFAULT_SCALE, shut_in_risk, update_shut_in_risk
from grid.shut_in_lattice import shut_in_lattice_risk, update_shut_in_lattice_risk
from srah_ompl.base.footprint import (
    GridFootprint,
    centre_blocked,
    centre_blocked_window,
    check_radius,
)
from srah_ompl.base.raster import (
    cell_of,
    flatten,
    motion_cost,
    motion_cost_compiled,
    motion_costs,
)

__all__ = ["RiskModel", "RISK_MODEL_NAMES", "risk_model_of", "RiskField", "default_risk_cell",
           "inflation_defaults"]

#: "phi": the paper's blocked-neighbour count (Eq. 1); "inflation": Nav2's inflation cost.
RISK_MODEL_NAMES = ("phi", "inflation", "shut-in")


def default_risk_cell(robot_radius: float) -> float:
    """The default side of a risk cell: the robot's diameter, one cell for a point robot
    (any unit, as long as both are in it; 1 is one map cell).

    >>> default_risk_cell(4.0), default_risk_cell(0.0)
    (8.0, 1.0)
    """
    return 2.0 * robot_radius if robot_radius > 0 else 1.0


def inflation_defaults(robot_radius: float, risk_cell: float) -> dict[str, float]:
    """The inflation parameters used when none are given, in the unit of the arguments
    (module docs): inscribed = robot radius (one risk cell for a point robot), inflation
    radius = inscribed + 2 risk cells, cost scaling factor = 1 / risk cell.

    >>> inflation_defaults(0.0, 1.0)
    {'inscribed_radius': 1.0, 'inflation_radius': 3.0, 'cost_scaling_factor': 1.0}
    """
    inscribed = robot_radius if robot_radius > 0 else risk_cell
    return {"inscribed_radius": inscribed, "inflation_radius": inscribed + 2.0 * risk_cell,
            "cost_scaling_factor": 1.0 / risk_cell}


class RiskModel:
    """One risk model with its parameters.

    Parameters
    ----------
    model : {"phi", "inflation", "shut-in"}
    phi_thresholds, phi_values, outside_blocked
        The phi model's parameters (see :func:`grid.phi`).
    inflation : dict or InflationParams, optional
        The inflation model's parameters (inscribed_radius, inflation_radius,
        cost_scaling_factor, quantise, scale_max; see :mod:`grid.inflation_cost`), in cells;
        missing ones take :func:`inflation_defaults`.
    shut_in_q, shut_in_scale
        The shut-in hazard's parameters (:mod:`grid.shut_in`), taken over the risk cells on
        the configuration map (:mod:`grid.shut_in_lattice`). It is the one model that
        depends on the goal: :meth:`full` and :meth:`update` then need ``goal``.
    robot_radius : float
        The disc robot's radius in cells (0: a point).
    risk_cell : float, optional
        The side of a risk cell in cells (default :func:`default_risk_cell`); the phi
        model rounds it to a whole number of cells, at least 1.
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
        robot_radius: float = 0.0,
        risk_cell: float | None = None,
    ) -> None:
        if model not in RISK_MODEL_NAMES:
            raise ValueError(f"risk model must be one of {', '.join(RISK_MODEL_NAMES)}, got {model!r}")
        self.model = model
        self._table = grid.risk_table(phi_thresholds, phi_values)
        self._outside = bool(outside_blocked)
        self.robot_radius = check_radius(robot_radius)
        if risk_cell is None:
            risk_cell = default_risk_cell(self.robot_radius)
        if isinstance(risk_cell, bool) or not isinstance(risk_cell, (int, float)) \
                or not 0 < risk_cell < math.inf:
            raise ValueError(f"risk_cell must be a finite number > 0, got {risk_cell!r}")
        self.risk_cell = float(risk_cell)
        #: The phi model's lattice step in cells; 1 with a point robot is the paper's phi.
        self.step = max(1, int(round(self.risk_cell)))
        if isinstance(inflation, InflationParams):
            self._inflation = inflation
        else:
            given = {k: v for k, v in (inflation or {}).items() if v is not None}
            self._inflation = InflationParams(
                **{**inflation_defaults(self.robot_radius, self.risk_cell), **given})
        self._shut_in = (float(shut_in_q), float(shut_in_scale))
        self._footprint: GridFootprint | None = None  # the shut-in model's configuration map

    @property
    def inflation(self) -> InflationParams:
        """The inflation model's parameters (in cells)."""
        return self._inflation

    @property
    def paper_scale(self) -> bool:
        """Whether phi is the paper's: a point robot and risk cells of one cell."""
        return self.robot_radius == 0.0 and self.step == 1

    def _config_reach(self) -> int:
        """How far (cells) a map change moves the configuration map (the disc's stencil)."""
        return int(math.ceil(self.robot_radius + 0.5)) if self.robot_radius > 0 else 0

    @property
    def needs_goal(self) -> bool:
        """Whether the risk depends on the goal (the shut-in hazard does)."""
        return self.model == "shut-in"

    @property
    def radius(self) -> int:
        """How far (Chebyshev, in cells) a change of one cell can change the risk."""
        if self.model == "phi":
            return 1 if self.paper_scale else self._config_reach() + lattice_reach(self.step)
        if self.model == "shut-in":
            return 1 << 30  # connectivity is global: any change can change any cell
        return max(self._inflation.reach, 1)

    def full(self, blocked: np.ndarray, goal: tuple[int, int] | None = None) -> np.ndarray:
        """The risk of every cell of ``blocked`` (float64, 0 on blocked cells)."""
        if self.model == "phi":
            if self.paper_scale:
                return grid.phi(blocked, table=self._table, outside_blocked=self._outside)
            return phi_lattice(self._config(blocked), self.step, table=self._table, outside_blocked=self._outside)
        if self.model == "shut-in":
            if goal is None:
                raise ValueError("the shut-in risk needs the goal cell")
            q, scale = self._shut_in
            if self.paper_scale:
                return shut_in_risk(blocked, goal, q=q, scale=scale)
            return shut_in_lattice_risk(self._kept_config(blocked), goal, self.step, q=q,
                                        scale=scale)
        return inflation_phi(blocked, self._inflation)

    def update(
        self, risk: np.ndarray, blocked: np.ndarray, cells: Iterable[tuple[int, int]],
        goal: tuple[int, int] | None = None,
    ) -> np.ndarray:
        """Update ``risk`` in place after ``cells`` changed state; returns it."""
        if self.model == "phi":
            if self.paper_scale:
                return grid.update_phi(risk, blocked, cells, table=self._table,
                                       outside_blocked=self._outside)
            return self._update_lattice(risk, blocked, cells)
        if self.model == "shut-in":
            if goal is None:
                raise ValueError("the shut-in risk needs the goal cell")
            q, scale = self._shut_in
            if self.paper_scale:
                return update_shut_in_risk(risk, blocked, cells, goal, q=q, scale=scale)
            config, moved = self._moved_config(blocked, cells)
            return update_shut_in_lattice_risk(risk, config, moved, goal, self.step, q=q,
                                               scale=scale)
        return update_inflation_phi(risk, blocked, cells, self._inflation)

    def _config(self, blocked: np.ndarray) -> np.ndarray:
        """The robot's configuration map (the map itself for a point robot)."""
        return centre_blocked(blocked, self.robot_radius) if self.robot_radius > 0 else blocked

    def _kept_config(self, blocked: np.ndarray) -> np.ndarray:
        """The configuration map of ``blocked``, kept (with the disc's footprint) for the
        updates that follow."""
        if self.robot_radius == 0:
            return blocked
        fp = self._footprint
        if fp is None or fp.map.shape != blocked.shape or not np.array_equal(fp.map, blocked):
            fp = self._footprint = GridFootprint(blocked, self.robot_radius)
        return fp.blocked

    def _moved_config(self, blocked: np.ndarray, cells: Iterable[tuple[int, int]]):
        """The configuration map of ``blocked`` and the cells of it that may have changed
        with ``cells``: exactly those that did, from the kept footprint when ``blocked`` is
        its map but for ``cells``; else every cell within the disc's stencil of them."""
        if self.robot_radius == 0:
            return blocked, cells
        cells = list(cells) if not isinstance(cells, np.ndarray) else cells
        fp = self._footprint
        if fp is not None and fp.map.shape == blocked.shape:
            moved = fp.apply_changes(blocked, cells)
            if np.array_equal(fp.map, blocked):
                return fp.blocked, moved
        self._footprint = None
        return self._kept_config(blocked), self._config_cells(cells, blocked.shape)

    def _config_cells(self, cells: Iterable[tuple[int, int]], shape: tuple[int, int]) -> np.ndarray:
        """The cells of the configuration map that a change of ``cells`` can change (those
        within the disc's stencil), as an (n, 2) array."""
        rc = np.asarray(list(cells) if not isinstance(cells, np.ndarray) else cells,
                        dtype=np.int64).reshape(-1, 2)
        reach = self._config_reach()
        if reach == 0 or rc.size == 0:
            return rc
        d = np.arange(-reach, reach + 1)
        box = np.stack(np.meshgrid(d, d, indexing="ij"), axis=-1).reshape(-1, 2)
        out = (rc[:, None, :] + box[None, :, :]).reshape(-1, 2)
        out = out[(out[:, 0] >= 0) & (out[:, 0] < shape[0]) & (out[:, 1] >= 0) & (out[:, 1] < shape[1])]
        return np.unique(out, axis=0)

    def _update_lattice(self, risk: np.ndarray, blocked: np.ndarray,
                        cells: Iterable[tuple[int, int]]) -> np.ndarray:
        """phi at the robot's scale, recomputed on the box of cells a change can reach."""
        rc = np.asarray(list(cells) if not isinstance(cells, np.ndarray) else cells, dtype=np.int64)
        if rc.size == 0:
            return risk
        h, w = blocked.shape
        lat = lattice_reach(self.step)
        grow = self._config_reach() + lat
        (lo_r, lo_c), (hi_r, hi_c) = rc.reshape(-1, 2).min(axis=0), rc.reshape(-1, 2).max(axis=0)
        b0, b1 = max(int(lo_r) - grow, 0), min(int(hi_r) + grow + 1, h)
        d0, d1 = max(int(lo_c) - grow, 0), min(int(hi_c) + grow + 1, w)
        w0, w1 = max(b0 - lat, 0), min(b1 + lat, h)
        v0, v1 = max(d0 - lat, 0), min(d1 + lat, w)
        config = centre_blocked_window(blocked, self.robot_radius, (w0, w1), (v0, v1))
        sub = phi_lattice(config, self.step, table=self._table, outside_blocked=self._outside)
        risk[b0:b1, d0:d1] = sub[b0 - w0:b1 - w0, d0 - v0:d1 - v0]
        return risk


def risk_model_of(params: Mapping[str, Any]) -> RiskModel | None:
    """The risk model of a resolved planner entry (:func:`srah_ompl.planners.registry.resolve`,
    lengths in cells); None for ``risk = "none"``."""
    if params["risk"] == "none":
        return None
    return RiskModel(params["risk"], phi_thresholds=params["phi_thresholds"],
                     phi_values=params["phi_values"], outside_blocked=params["outside_blocked"],
                     inflation={k: params.get(k) for k in
                                ("inscribed_radius", "inflation_radius", "cost_scaling_factor")},
                     shut_in_q=params["shut_in_q"], shut_in_scale=params["shut_in_scale"],
                     robot_radius=params.get("robot_radius", 0.0),
                     risk_cell=params.get("risk_cell"))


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
