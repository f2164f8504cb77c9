"""phi over a lattice of risk cells: SRAH's blocked-neighbour count at a larger scale.

The paper's phi (Eq. 1, :func:`grid.phi`) counts the blocked cells among the 8 neighbours
of a cell. Here the neighbours are *risk cells*: the lattice of side ``step`` (in cells)
through the cell, so that the neighbour in direction (dr, dc) is the cell
``(r + dr * step, c + dc * step)``; ``A`` counts the neighbours that are blocked (outside
the map: blocked only with ``outside_blocked``), and phi is ``table[A]``, 0 on blocked cells.

With ``step = 1`` this is :func:`grid.phi` exactly. The map given is whatever the caller
calls blocked; :mod:`srah_ompl.base.risk` gives the robot's configuration map (the cells
where its centre cannot be), so that ``A`` counts the directions in which the robot could
not stand one step of ``step`` cells away, and phi lives where the robot can be.

A cell's value depends only on the cells within :func:`lattice_reach` of it (Chebyshev), so
phi of a window of the map is exact ``lattice_reach`` cells inside the window's edges (or up
to a map edge), which is how :class:`srah_ompl.base.risk.RiskModel` updates it after map
changes.

Examples
--------
>>> import numpy as np
>>> from grid.phi import phi
>>> b = np.zeros((5, 7), bool); b[0, :] = True
>>> np.array_equal(phi_lattice(b, 1), phi(b))
True
>>> phi_lattice(b, 2)[2].tolist()
[0.8, 0.8, 2.0, 2.0, 2.0, 0.8, 0.8]
"""

from __future__ import annotations

import numpy as np

from grid._checks import _int, _map
from grid.phi import _region_kernel, _table

__all__ = ["phi_lattice", "lattice_reach"]


def lattice_reach(step: int) -> int:
    """How far (Chebyshev, in cells) one cell's change reaches: ``step``.

    Examples
    --------
    >>> lattice_reach(1), lattice_reach(8)
    (1, 8)
    """
    return step


def _step(step, fn: str) -> int:
    step = _int(step, fn, "step")
    if step < 1:
        raise ValueError(f"{fn}: step must be an integer >= 1 (cells), got {step}")
    return step


def phi_lattice(
    blocked: np.ndarray,
    step: int,
    *,
    table: np.ndarray | None = None,
    outside_blocked: bool = False,
) -> np.ndarray:
    """phi over a lattice of risk cells of ``step`` map cells (module docs), 0 on blocked
    cells.

    Parameters
    ----------
    blocked : (H, W) bool array
    step : int
        The side of a risk cell in map cells (>= 1; 1 is the paper's phi).
    table, outside_blocked
        As for :func:`grid.phi`.

    Returns
    -------
    (H, W) float64 array
    """
    blocked = _map(blocked, "phi_lattice")
    step = _step(step, "phi_lattice")
    table = _table(table, "phi_lattice")
    h, w = blocked.shape
    out = np.empty((h, w), dtype=np.float64)
    _region_kernel(out, blocked, 0, h, 0, w, table, bool(outside_blocked), step)
    return out
