"""The shut-in hazard over a lattice of risk cells: :mod:`grid.shut_in` at a larger scale.

:func:`grid.phi_lattice.phi_lattice` takes SRAH's neighbour count over the lattice of side
``step`` through each cell. The shut-in hazard is taken over the same lattice: the cells
``(a + step i, b + step j)`` of one offset ``(a, b)`` (0 <= a, b < step) form the map
``blocked[a::step, b::step]``, on which a cell's ring is its 8 lattice neighbours one step
away, and the hazard of a cell is :func:`grid.shut_in.shut_in_probability` on the
sublattice that holds it, towards that sublattice's *goal*: its point in the goal's
4-connected free region of ``blocked`` nearest the goal (Euclidean; ties: the first in
row-major order). A sublattice without such a point has no way to the goal: P = 1 on its
free cells, as :mod:`grid.shut_in` gives cells cut off from the goal. The field is
``step**2`` independent problems of ``H W / step**2`` cells, linear in the map overall, and
``step = 1`` is :mod:`grid.shut_in` itself, called directly (bit-identical).

The map given is whatever the caller calls blocked: :mod:`srah_ompl.base.risk` gives the
robot's configuration map, as for phi.

:func:`update_shut_in_lattice_risk` recomputes after a change only the sublattices that hold
a changed cell, each by :func:`grid.shut_in.update_shut_in_risk`, and in full the
sublattices whose goal can have moved. The goal of a sublattice is the first of its points,
in the order (distance to the goal, row-major), in the goal's region; blocking cells only
shrinks that region. So with the changed cells all blocked and all free, the two maps
between which the old and the new map lie, the same first point means the same goal
before and after.

Examples
--------
>>> import numpy as np
>>> from grid.shut_in import shut_in_risk
>>> b = np.zeros((6, 6), bool); b[0, :] = True
>>> np.array_equal(shut_in_lattice_risk(b, (5, 5), 1), shut_in_risk(b, (5, 5)))
True
>>> lattice_goals(b, (5, 5), 2)[:, :, 0].tolist()       # goal rows in each sublattice
[[2, 2], [2, 2]]
>>> r = shut_in_lattice_risk(b, (5, 5), 2)
>>> np.array_equal(r[1::2, 1::2], shut_in_risk(b[1::2, 1::2].copy(), (2, 2)))
True
"""

from __future__ import annotations

import numpy as np

from grid._checks import _cells, _int, _map
from grid.components import label_components
from grid.shut_in import (
    DEFAULT_P_MAX,
    DEFAULT_Q,
    DEFAULT_SCALE,
    shut_in_probability,
    shut_in_risk,
    update_shut_in_risk,
)

__all__ = ["lattice_goals", "shut_in_lattice_probability", "shut_in_lattice_risk",
           "update_shut_in_lattice_risk"]


def _args(blocked, goal, step, fn: str) -> tuple[np.ndarray, int, int, int]:
    blocked = _map(blocked, fn)
    step = _int(step, fn, "step")
    if step < 1:
        raise ValueError(f"{fn}: step must be an integer >= 1 (cells), got {step}")
    try:
        gr, gc = (_int(v, fn, "goal") for v in goal)
    except (TypeError, ValueError):
        raise ValueError(f"{fn}: goal must be a (row, col) pair of ints, got {goal!r}") from None
    h, w = blocked.shape
    if not (0 <= gr < h and 0 <= gc < w):
        raise ValueError(f"goal {goal} is outside the {h}x{w} map")
    return blocked, gr, gc, step


def _goals(blocked: np.ndarray, gr: int, gc: int, step: int) -> np.ndarray:
    out = np.full((step, step, 2), -1, dtype=np.int64)
    if blocked[gr, gc]:
        return out
    labels, _ = label_components(blocked)
    region = labels == labels[gr, gc]
    h, w = blocked.shape
    # First the square of half-side 2 step around the goal: a point found there at a
    # distance <= 2 step is nearer than any point outside it.
    reach = 2 * step
    r0, c0 = max(gr - reach, 0), max(gc - reach, 0)
    pts = np.argwhere(region[r0:gr + reach + 1, c0:gc + reach + 1]) + (r0, c0)
    d = (pts[:, 0] - gr) ** 2 + (pts[:, 1] - gc) ** 2
    for i in np.lexsort((pts[:, 1], pts[:, 0], d))[::-1]:  # the first one of each offset last
        if d[i] <= reach * reach:
            r, c = pts[i]
            out[r % step, c % step] = (r // step, c // step)
    for a in range(min(step, h)):
        for b in range(min(step, w)):
            if out[a, b, 0] >= 0:
                continue
            sub = np.argwhere(region[a::step, b::step])
            if len(sub):
                d = (a + step * sub[:, 0] - gr) ** 2 + (b + step * sub[:, 1] - gc) ** 2
                out[a, b] = sub[int(np.argmin(d))]
    return out


def lattice_goals(blocked: np.ndarray, goal, step: int) -> np.ndarray:
    """The goal of every sublattice (module docs), in its own coordinates.

    Returns
    -------
    (step, step, 2) int64 array
        ``out[a, b]`` is the (row, col) in ``blocked[a::step, b::step]`` of the goal of the
        sublattice of offset (a, b), (-1, -1) where it has none.

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((4, 4), bool); b[:, 1] = True     # the goal's region: column 0
    >>> lattice_goals(b, (0, 0), 2)[:, :, 1].tolist()  # goal columns; none at offset b = 1
    [[0, -1], [0, -1]]
    """
    blocked, gr, gc, step = _args(blocked, goal, step, "lattice_goals")
    return _goals(blocked, gr, gc, step)


def _cut_off(sub: np.ndarray) -> np.ndarray:
    """P of a sublattice without a goal: 1 on its free cells."""
    return (~sub).astype(np.float64)


def _risk_of(p: np.ndarray, scale: float, p_max: float) -> np.ndarray:
    """The risk of a probability, as :func:`grid.shut_in.shut_in_risk` takes it."""
    return scale * -np.log1p(-np.minimum(p, p_max))


def _check_parameters(q: float, scale: float, p_max: float) -> None:
    """The risk's parameters, checked by :func:`grid.shut_in.shut_in_risk` (on one cell)."""
    shut_in_risk(np.zeros((1, 1), bool), (0, 0), q, scale, p_max)


def _field(blocked: np.ndarray, goals: np.ndarray, step: int, of_sub, cut_off) -> np.ndarray:
    """The field assembled from its sublattices: ``of_sub(sub, goal)``, or ``cut_off(sub)``
    for a sublattice without a goal."""
    out = np.zeros(blocked.shape, dtype=np.float64)
    h, w = blocked.shape
    for a in range(min(step, h)):
        for b in range(min(step, w)):
            sub = np.ascontiguousarray(blocked[a::step, b::step])
            g = tuple(int(v) for v in goals[a, b])
            out[a::step, b::step] = of_sub(sub, g) if g[0] >= 0 else cut_off(sub)
    return out


def shut_in_lattice_probability(blocked: np.ndarray, goal, step: int,
                                q: float = DEFAULT_Q) -> np.ndarray:
    """P of every cell over risk cells of ``step`` cells (module docs), 0 on blocked cells.

    Parameters
    ----------
    blocked : (H, W) bool array
    goal : (row, col)
    step : int
        The side of a risk cell in cells (>= 1; 1 is :func:`grid.shut_in.shut_in_probability`).
    q : float
        One step's blocking probability of a ring cell.

    Returns
    -------
    (H, W) float64 array

    Examples
    --------
    >>> import numpy as np
    >>> p = shut_in_lattice_probability(np.zeros((10, 10), bool), (9, 9), 2, q=0.5)
    >>> float(p[0, 0]), float(p[1, 1])   # the corners of two sublattices of 5 x 5
    (0.25, 0.25)
    """
    blocked, gr, gc, step = _args(blocked, goal, step, "shut_in_lattice_probability")
    if step == 1:
        return shut_in_probability(blocked, (gr, gc), q)
    return _field(blocked, _goals(blocked, gr, gc, step), step,
                  lambda sub, g: shut_in_probability(sub, g, q), _cut_off)


def shut_in_lattice_risk(
    blocked: np.ndarray,
    goal,
    step: int,
    q: float = DEFAULT_Q,
    scale: float = DEFAULT_SCALE,
    p_max: float = DEFAULT_P_MAX,
) -> np.ndarray:
    """The shut-in risk ``scale * -log(1 - min(P, p_max))`` over risk cells of ``step``
    cells (module docs); parameters as :func:`grid.shut_in.shut_in_risk`.

    Examples
    --------
    >>> import numpy as np
    >>> r = shut_in_lattice_risk(np.zeros((12, 12), bool), (11, 11), 3)   # four 4 x 4 lattices
    >>> float(r[11, 11]), bool(r[0, 0] == r[2, 2] > r[3, 3] > 0)           # corners > middle
    (0.0, True)
    """
    blocked, gr, gc, step = _args(blocked, goal, step, "shut_in_lattice_risk")
    if step == 1:
        return shut_in_risk(blocked, (gr, gc), q, scale, p_max)
    _check_parameters(q, scale, p_max)
    return _field(blocked, _goals(blocked, gr, gc, step), step,
                  lambda sub, g: shut_in_risk(sub, g, q, scale, p_max),
                  lambda sub: _risk_of(_cut_off(sub), scale, p_max))


def update_shut_in_lattice_risk(
    risk: np.ndarray,
    blocked: np.ndarray,
    cells,
    goal,
    step: int,
    q: float = DEFAULT_Q,
    scale: float = DEFAULT_SCALE,
    p_max: float = DEFAULT_P_MAX,
) -> np.ndarray:
    """Update ``risk`` (from :func:`shut_in_lattice_risk`) in place after the cells ``cells``
    of ``blocked`` may have changed state (module docs); equal to the full field to the last
    bit. Returns ``risk``.

    Examples
    --------
    >>> import numpy as np
    >>> b = np.zeros((9, 9), bool)
    >>> risk = shut_in_lattice_risk(b, (8, 8), 3)
    >>> b[3:6, 3] = True
    >>> risk = update_shut_in_lattice_risk(risk, b, [(3, 3), (4, 3), (5, 3)], (8, 8), 3)
    >>> np.array_equal(risk, shut_in_lattice_risk(b, (8, 8), 3))
    True
    """
    blocked, gr, gc, step = _args(blocked, goal, step, "update_shut_in_lattice_risk")
    if step == 1:
        return update_shut_in_risk(risk, blocked, cells, (gr, gc), q, scale, p_max)
    if not (isinstance(risk, np.ndarray) and risk.dtype == np.float64 and risk.shape == blocked.shape):
        raise ValueError(f"update_shut_in_lattice_risk: risk must be a float64 array of shape "
                         f"{blocked.shape}, got {getattr(risk, 'dtype', type(risk).__name__)} "
                         f"{getattr(risk, 'shape', '')}")
    _check_parameters(q, scale, p_max)
    rc = _cells(cells, blocked.shape, "update_shut_in_lattice_risk")
    if rc is None:
        return risk
    rc = np.unique(rc.reshape(-1, 2), axis=0)
    with_all, without = blocked.copy(), blocked.copy()
    with_all[rc[:, 0], rc[:, 1]] = True
    without[rc[:, 0], rc[:, 1]] = False
    kept_goals = _goals(with_all, gr, gc, step)
    kept = np.all(kept_goals == _goals(without, gr, gc, step), axis=2)
    goals = kept_goals if kept.all() else _goals(blocked, gr, gc, step)
    h, w = blocked.shape
    for a in range(min(step, h)):
        for b in range(min(step, w)):
            on = rc[(rc[:, 0] % step == a) & (rc[:, 1] % step == b)]
            if kept[a, b] and not len(on):
                continue  # neither its map nor its goal changed
            sub = np.ascontiguousarray(blocked[a::step, b::step])
            g = tuple(int(v) for v in goals[a, b])
            if g[0] < 0:
                risk[a::step, b::step] = _risk_of(_cut_off(sub), scale, p_max)
            elif kept[a, b]:
                part = np.ascontiguousarray(risk[a::step, b::step])
                update_shut_in_risk(part, sub, (on - (a, b)) // step, g, q, scale, p_max)
                risk[a::step, b::step] = part
            else:
                risk[a::step, b::step] = shut_in_risk(sub, g, q, scale, p_max)
    return risk
