"""The OMPL planners' settings and names, declared without importing OMPL.

OMPL itself is imported only when a planner is built (:data:`OMPL`'s ``build`` imports
:class:`srah_ompl.planners.ompl.planners.OmplPlanner`), so listing and checking these
planners' settings works wherever OMPL is not installed.

Examples
--------
>>> OMPL.resolve({"name": "rrtstar", "objective": "length"})["label"]
'rrtstar-length'
>>> OMPL.spec("fmt").fixed["ompl_class"]
'FMT'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from srah_ompl.base.budget import Budget
from srah_ompl.base.risk_settings import RiskSettings, motion_setting, turning_radius_setting
from srah_ompl.base.settings import (
    Boolean,
    BudgetCheck,
    Choice,
    Finite,
    SetterTable,
    setting,
)
from srah_ompl.planners.family import Family, PlannerSpec

__all__ = ["OmplSettings", "OMPL"]


@dataclass(frozen=True)
class OmplSettings(RiskSettings):
    """The settings of the OMPL planners (lengths in map units)."""

    objective: str = setting("risk", Choice("risk", "length"),
                             "what it minimises: the risk integral or the length")
    budget: Budget = setting(5000, BudgetCheck(), "per plan: iterations or seconds")
    risk_weight: float = setting(1.0, Finite(), "lambda in the cost density 1 + lambda phi")
    simplify: bool = setting(False, Boolean(), "shortcut each path (never costlier)")
    goal_threshold: float = setting(
        0.0, Finite(below=0.5), "distance to the goal centre that counts as reached "
        "(0: OMPL's default)", "cells")
    reuse_roadmap: bool = setting(True, Boolean(),
                                  "PRM*: keep the roadmap across the replans of a trial")
    rewiring: str = setting("radius", Choice("radius", "knearest"),
                            "RRT*, Informed RRT*: rewire within the RRT* radius or to the "
                            "k nearest")
    planner_params: dict = setting(dict, SetterTable("OMPL"), "OMPL setter name -> value, applied "
                                   "to the OMPL planner (e.g. setRange)", factory=True)
    motion: str = motion_setting("holonomic")
    turning_radius: float | None = turning_radius_setting()

    def check_together(self, name: str, fixed: Mapping[str, Any]) -> None:
        super().check_together(name, fixed)
        if self.motion != "holonomic":
            if self.turning_radius is None:
                raise ValueError(f"motion {self.motion!r} needs a turning_radius (> 0)")
            if fixed["ompl_class"] == "PRMstar":
                raise ValueError(f"motion {self.motion!r} is not offered for {name!r} (its "
                                 "roadmap query joins states by straight segments); use "
                                 "rrtstar")
        if self.risk == "none":
            raise ValueError("risk must be 'phi' or 'inflation' for an OMPL planner "
                             "(use objective = 'length' for no risk), got 'none'")


def _label(s: PlannerSpec, out: Mapping[str, Any]) -> str:
    """``<name>-<objective>``, with ``-<risk>`` under another risk model than phi and
    ``-<motion>`` for a car."""
    label = f"{s.name}-{out['objective']}"
    if out["risk"] != "phi" and out["objective"] == "risk":
        label += f"-{out['risk']}"
    if out.get("motion", "holonomic") != "holonomic":
        label += f"-{out['motion']}"
    return label


def _build(**entry: Any):
    from srah_ompl.planners.ompl.planners import OmplPlanner  # OMPL is imported only here
    return OmplPlanner(**entry)


def _check_entry(resolved: Mapping[str, Any]) -> None:
    """The entry's planner_params against the OMPL planner's own parameters."""
    if resolved["planner_params"]:
        from srah_ompl.planners.ompl.planners import check_planner_params
        check_planner_params(resolved["name"], resolved["planner_params"])


def _ompl(name, ompl_class, budget, doc) -> PlannerSpec:
    return PlannerSpec(name, "ompl", doc, "risk", False, {"ompl_class": ompl_class},
                       {"budget": budget}, continuous=True)


#: The OMPL planners. Budgets are iterations; they sit above the smallest budget at which
#: >= 95% of 15 x 15 paper maps (rho = 0.2) are solved at the first try with the risk
#: objective (benchmarks/bench_ompl.py: RRT* 500, Informed RRT* 1000, BIT* 4000, FMT* 250
#: samples, PRM* 250, RRT-Connect 500), leaving the optimising planners room to improve.
OMPL = Family("ompl", OmplSettings, (
    _ompl("rrtstar", "RRTstar", 5000, "OMPL RRT*, radius rewiring"),
    _ompl("informed_rrtstar", "InformedRRTstar", 5000, "OMPL Informed RRT*"),
    _ompl("bitstar", "BITstar", 5000, "OMPL BIT*"),
    _ompl("fmt", "FMT", 1000, "OMPL FMT* (the budget is its sample count)"),
    _ompl("prmstar", "PRMstar", 2000, "OMPL PRM* roadmap with our own query"),
    _ompl("rrtconnect", "RRTConnect", 2000, "OMPL RRT-Connect (feasibility only)"),
), _build, "an OMPL planner", _label, _check_entry)
