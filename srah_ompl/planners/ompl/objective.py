"""The risk objective J = integral of (1 + lambda * phi) ds, exact over the raster, for OMPL.

OMPL 2.0.1's Python bindings ignore a ``stateCost`` override on a subclass of
``ob.StateCostIntegralObjective`` (its ``motionCost`` keeps returning the plain length), so
:class:`RiskObjective` computes the integral itself in ``motionCost``: phi is constant on each
cell, so the integral along a segment is the sum over the cells the segment crosses of
(1 + lambda * phi(cell)) x (length inside the cell), computed exactly by
:func:`srah_ompl.base.raster.motion_cost`.

It subclasses ``ob.PathLengthOptimizationObjective`` and overrides its cost functions:

* ``motionCost(s1, s2)``: the exact integral above.
* ``stateCost(s)`` = 1 + lambda * phi at the state's cell.
* ``motionCostHeuristic(s1, s2)`` = ``|s1 s2|``, admissible because the cost density is >= 1.

What it keeps from the path-length objective, all in C++, is sound for J for the same
reason (J of a path >= its length):

* the cost-to-go heuristic, the Euclidean distance to the goal region (``setCostToGoHeuristic``
  rejects Python callables in 2.0.1, so this is the only way to give planners one);
* the informed sampler of the path-length objective, which samples the ellipse
  ``{x : |start x| + |x goal| <= c}``: every path of cost <= c has length <= c, so it lies in
  that ellipse;
* the cost algebra (``combineCosts``, ``isCostBetterThan``, ...), which the binding of the
  path-length objective does not route through Python: RRT* runs 6-10% faster than on a
  subclass of ``ob.OptimizationObjective``, whose binding looks every one of those up on the
  Python object.

One thing is not sound for J: RRT*'s tree pruning bounds the cost-to-come of a state by
``motionCost(start, state)``, a lower bound only when the straight line is the cheapest
path. :mod:`srah_ompl.planners.ompl.planners` turns pruning off for Informed RRT* under this
objective (it keeps informed sampling).

phi is :func:`grid.phi.phi` of the map, kept current on map changes by
:func:`grid.phi.update_phi` in :class:`RiskField`. For comparison, :func:`length_objective`
returns OMPL's own C++ ``PathLengthOptimizationObjective``.
"""

from __future__ import annotations

import numpy as np
from ompl import base as ob

from srah_ompl.base.raster import (
    motion_cost_compiled,
    motion_cost_entry,
)
from srah_ompl.base.risk import RiskField

__all__ = ["RiskObjective", "length_objective", "make_objective", "OBJECTIVES"]

OBJECTIVES = ("risk", "length")


class RiskObjective(ob.PathLengthOptimizationObjective):
    """OMPL objective: the exact integral of 1 + lambda * phi along each motion (module docs).

    Holds a reference to ``field.cost``, so updates through :meth:`RiskField.apply_changes`
    are seen at once. ``motionCost`` is also bound per instance as a closure over its data
    (the binding looks overrides up on the instance, and a closure skips the attribute
    lookups); the class method computes the same value.
    """

    def __init__(self, si: ob.SpaceInformation, field: RiskField) -> None:
        super().__init__(si)
        self.field = field
        self._cost = cost = field.cost
        self._w = w = field.width
        self._h = h = field.height
        if not (cost.dtype == np.float64 and cost.ndim == 1 and cost.flags.c_contiguous):
            raise ValueError("the cost field must be a flat C-contiguous float64 array")
        kernel = motion_cost_entry
        make_cost = ob.Cost

        def motion_cost_fast(s1, s2):
            return make_cost(kernel(s1[0], s1[1], s2[0], s2[1], cost, w, h))

        self.motionCost = motion_cost_fast

    def motionCost(self, s1, s2):  # noqa: N802 (OMPL's name)
        return ob.Cost(motion_cost_compiled(s1[0], s1[1], s2[0], s2[1], self._cost, self._w, self._h))

    def stateCost(self, s):  # noqa: N802
        w, h = self._w, self._h
        c = min(max(int(s[0]), 0), w - 1)
        r = min(max(int(s[1]), 0), h - 1)
        return ob.Cost(float(self._cost[r * w + c]))

    def motionCostHeuristic(self, s1, s2):  # noqa: N802
        dx = s1[0] - s2[0]
        dy = s1[1] - s2[1]
        return ob.Cost((dx * dx + dy * dy) ** 0.5)


def length_objective(si: ob.SpaceInformation) -> ob.OptimizationObjective:
    """OMPL's C++ path-length objective (no Python callbacks)."""
    return ob.PathLengthOptimizationObjective(si)


def make_objective(kind: str, si: ob.SpaceInformation, field: RiskField) -> ob.OptimizationObjective:
    """``"risk"`` -> :class:`RiskObjective`; ``"length"`` -> :func:`length_objective`."""
    if kind == "risk":
        return RiskObjective(si, field)
    if kind == "length":
        return length_objective(si)
    raise ValueError(f"unknown objective {kind!r}; known: {', '.join(OBJECTIVES)}")
