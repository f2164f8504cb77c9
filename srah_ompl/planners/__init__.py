"""Planners behind :class:`srah_ompl.base.planner.Planner`: the paper's grid planners,
D* Lite, and (in :mod:`srah_ompl.planners.ompl`, the only place that imports OMPL) OMPL's
continuous planners under the risk objective; each family declares its settings beside its
class, and :mod:`srah_ompl.planners.registry` gathers them (and the plugins')."""
