"""The inflation risk model: the cost that ROS 2 Nav2's costmap inflation layer gives a cell.

Nav2's inflation layer (``nav2_costmap_2d``, InflationLayer::computeCost; documented under
"Inflation Layer Parameters" of the Nav2 configuration guide) assigns each cell a cost from
the Euclidean distance ``d`` between its centre and the centre of the nearest obstacle cell:

- ``d == 0`` (the obstacle itself): 254, LETHAL_OBSTACLE;
- ``0 < d <= inscribed_radius``: 253, INSCRIBED_INFLATED_OBSTACLE;
- ``inscribed_radius < d <= inflation_radius``:
  ``(253 - 1) * exp(-cost_scaling_factor * (d - inscribed_radius))``, which Nav2 stores
  in an unsigned char, i.e. truncated to an integer (``quantise=True``, the default);
- beyond ``inflation_radius``: 0 (FREE_SPACE).

The parameters keep Nav2's names but are measured in cells here (Nav2 takes metres and
divides by the resolution). Nav2 also truncates the inflation radius to whole cells before
comparing; with an integer ``inflation_radius`` the two agree.

Scaling to phi
    phi's largest value is 2.0 (paper, Eq. 1) and the largest cost a free cell can get is
    253, so the risk is ``phi = 2.0 * cost / 253`` on free cells (``scale_max`` / 253 in
    general): a cell inside the inscribed radius costs as much as a bottleneck cell, and
    the decay beyond it keeps Nav2's shape. Blocked cells get 0, as in :func:`grid.phi`
    (they are never entered). :func:`inflation_costmap` gives the raw Nav2 costs, 254 on
    obstacles.

Distances are exact: for each cell the obstacle cells within ``inflation_radius`` are
scanned directly (a window of side 2 ceil(R) + 1), compiled with numba; the radius is small,
so this is both exact and fast, and an update after map changes only recomputes the cells
within ``inflation_radius`` of the changed cells, which is exactly the set whose nearest
obstacle within reach can differ (:func:`update_inflation_phi` equals a full recompute).

Examples
--------
>>> import numpy as np
>>> b = np.zeros((1, 6), bool); b[0, 0] = True
>>> inflation_costmap(b, inscribed_radius=1.0, inflation_radius=3.0,
...                   cost_scaling_factor=1.0).tolist()
[[254, 253, 92, 34, 0, 0]]
>>> inflation_phi(b, inscribed_radius=1.0, inflation_radius=3.0,
...               cost_scaling_factor=1.0).round(4).tolist()
[[0.0, 2.0, 0.7273, 0.2688, 0.0, 0.0]]
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numba
import numpy as np

from grid._checks import _cells, _map, _number, _phi_out

__all__ = [
    "InflationParams",
    "LETHAL_OBSTACLE",
    "INSCRIBED_INFLATED_OBSTACLE",
    "inflation_costmap",
    "inflation_phi",
    "update_inflation_phi",
    "nearest_obstacle_distance",
]

LETHAL_OBSTACLE = 254
#: The largest inflation radius accepted, in cells: the exact scan costs O(radius^2) per cell.
MAX_INFLATION_RADIUS = 1024
INSCRIBED_INFLATED_OBSTACLE = 253


@dataclass(frozen=True)
class InflationParams:
    """Nav2's inflation parameters, in cells; ``scale_max`` is phi of an inscribed cell.

    Nav2's defaults are inflation_radius 0.55 m and cost_scaling_factor 10 per metre (at
    0.05 m per cell: 11 cells and 0.5 per cell); the defaults here are chosen for the
    paper's unit cells.
    """

    inscribed_radius: float = 1.0
    inflation_radius: float = 3.0
    cost_scaling_factor: float = 1.0
    quantise: bool = True
    scale_max: float = 2.0

    def __post_init__(self) -> None:
        for name in ("inscribed_radius", "inflation_radius", "cost_scaling_factor", "scale_max"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if self.inflation_radius > MAX_INFLATION_RADIUS:
            raise ValueError(
                f"inflation_radius must be at most {MAX_INFLATION_RADIUS} cells, got "
                f"{self.inflation_radius!r}"
            )
        if self.inflation_radius < self.inscribed_radius:
            raise ValueError(
                f"inflation_radius ({self.inflation_radius}) must be >= inscribed_radius "
                f"({self.inscribed_radius})"
            )

    @property
    def reach(self) -> int:
        """The window half-width in cells: how far one cell's state reaches."""
        return int(math.floor(self.inflation_radius))


@numba.njit(cache=True)
def _region(out, blocked, r0, r1, c0, c1, reach, table):
    """out[r, c] = table[d2] for the squared distance d2 to the nearest blocked cell with
    d2 < len(table) (0 when the cell itself is blocked), else 0; on rows [r0, r1) and
    columns [c0, c1), clipped to the map."""
    h, w = blocked.shape
    r2max = table.shape[0] - 1
    for r in range(max(r0, 0), min(r1, h)):
        for c in range(max(c0, 0), min(c1, w)):
            if blocked[r, c]:
                out[r, c] = table[0]
                continue
            best = -1
            for rr in range(max(r - reach, 0), min(r + reach + 1, h)):
                dr = rr - r
                for cc in range(max(c - reach, 0), min(c + reach + 1, w)):
                    if blocked[rr, cc]:
                        dc = cc - c
                        d2 = dr * dr + dc * dc
                        if d2 <= r2max and (best < 0 or d2 < best):
                            best = d2
            out[r, c] = table[best] if best >= 0 else 0.0


@numba.njit(cache=True)
def _update(out, blocked, rc, reach, table):
    for k in range(rc.shape[0]):
        r = rc[k, 0]
        c = rc[k, 1]
        _region(out, blocked, r - reach, r + reach + 1, c - reach, c + reach + 1, reach, table)


def _params(params: InflationParams | None, kwargs, fn: str = "") -> InflationParams:
    if params is not None and kwargs:
        raise TypeError("pass either params or keyword parameters, not both")
    if params is not None and not isinstance(params, InflationParams):
        raise TypeError(f"{fn}: params must be an InflationParams, got {type(params).__name__}")
    return params if params is not None else InflationParams(**kwargs)


def _r2max(p: InflationParams) -> int:
    # The largest integer squared distance d2 with sqrt(d2) <= inflation_radius.
    reach = p.reach
    return max(d2 for d2 in range(2 * reach * reach + 1) if math.sqrt(d2) <= p.inflation_radius)


def nearest_obstacle_distance(blocked: np.ndarray, radius: float) -> np.ndarray:
    """Euclidean distance (cell centres) to the nearest blocked cell, inf beyond ``radius``.

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((1, 4), bool); b[0, 0] = True
    >>> nearest_obstacle_distance(b, 2.0).tolist()
    [[0.0, 1.0, 2.0, inf]]
    """
    radius = _number(radius, "nearest_obstacle_distance", "radius")
    blocked = _map(blocked, "nearest_obstacle_distance")
    p = InflationParams(inscribed_radius=0.0, inflation_radius=radius)
    # Tabulate d^2 + 1 so that "no obstacle within reach" (0) stays apart from d = 0 (1).
    table = np.arange(_r2max(p) + 1, dtype=np.float64) + 1.0
    out = np.empty(blocked.shape, dtype=np.float64)
    _region(out, blocked, 0, blocked.shape[0], 0, blocked.shape[1], p.reach, table)
    far = out == 0
    out = np.sqrt(out - 1.0, where=~far, out=np.full(out.shape, np.inf))
    return out


def _cost_table(p: InflationParams) -> np.ndarray:
    """Nav2 cost by integer squared distance 0 .. r2max."""
    n = _r2max(p) + 1
    table = np.zeros(n, dtype=np.float64)
    for d2 in range(n):
        d = math.sqrt(d2)
        if d2 == 0:
            table[d2] = LETHAL_OBSTACLE
        elif d <= p.inscribed_radius:
            table[d2] = INSCRIBED_INFLATED_OBSTACLE
        else:
            v = (INSCRIBED_INFLATED_OBSTACLE - 1) * math.exp(
                -p.cost_scaling_factor * (d - p.inscribed_radius)
            )
            table[d2] = math.floor(v) if p.quantise else v
    return table


def _phi_table(p: InflationParams) -> np.ndarray:
    table = _cost_table(p) * p.scale_max / INSCRIBED_INFLATED_OBSTACLE
    table[0] = 0.0  # blocked cells: 0, as in grid.phi
    return table


def _fill(blocked: np.ndarray, p: InflationParams, table: np.ndarray) -> np.ndarray:
    h, w = blocked.shape
    out = np.empty((h, w), dtype=np.float64)
    _region(out, blocked, 0, h, 0, w, p.reach, table)
    return out


def inflation_costmap(
    blocked: np.ndarray, params: InflationParams | None = None, **kwargs
) -> np.ndarray:
    """Nav2 inflation-layer costs of every cell (uint8 when quantised, else float64).

    Parameters
    ----------
    blocked : (H, W) bool array
    params : InflationParams, optional
        Or the same fields as keywords (inscribed_radius, inflation_radius,
        cost_scaling_factor, quantise).

    Returns
    -------
    (H, W) array: 254 on obstacles, 253 within the inscribed radius, the exponential decay
    up to the inflation radius, 0 beyond.
    """
    p = _params(params, kwargs, "inflation_costmap")
    costs = _fill(_map(blocked, "inflation_costmap"), p, _cost_table(p))
    return costs.astype(np.uint8) if p.quantise else costs


def inflation_phi(blocked: np.ndarray, params: InflationParams | None = None, **kwargs) -> np.ndarray:
    """The inflation risk of every cell: ``scale_max * cost / 253`` on free cells, 0 on blocked.

    Parameters as for :func:`inflation_costmap` (plus ``scale_max``, default 2.0).

    Returns
    -------
    (H, W) float64 array in [0, scale_max].
    """
    p = _params(params, kwargs, "inflation_phi")
    return _fill(_map(blocked, "inflation_phi"), p, _phi_table(p))


def update_inflation_phi(
    phi_arr: np.ndarray,
    blocked: np.ndarray,
    cells: Iterable[tuple[int, int]],
    params: InflationParams | None = None,
    **kwargs,
) -> np.ndarray:
    """Update ``phi_arr`` in place after ``cells`` changed state (blocked or freed).

    Only the cells within ``floor(inflation_radius)`` (Chebyshev) of a changed cell are
    recomputed, a superset of those within Euclidean distance ``inflation_radius``, which are
    the only ones whose value can change; the result equals :func:`inflation_phi` of the new
    map exactly. ``phi_arr`` must be a C-contiguous float64 array. Returns ``phi_arr``.

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((8, 8), bool); risk = inflation_phi(b)
    >>> b[3, 4] = True
    >>> np.array_equal(update_inflation_phi(risk, b, [(3, 4)]), inflation_phi(b))
    True
    """
    p = _params(params, kwargs, "update_inflation_phi")
    blocked = _map(blocked, "update_inflation_phi")
    _phi_out(phi_arr, blocked, "update_inflation_phi")
    rc = _cells(cells, blocked.shape, "update_inflation_phi")
    if rc is not None:
        _update(phi_arr, blocked, rc, p.reach, _phi_table(p))
    return phi_arr
