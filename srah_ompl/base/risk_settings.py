"""The settings planner families share: the disc robot and its risk model, a car's motion.

A planner family's settings dataclass derives from :class:`RiskSettings` (and may give
``risk`` another default); :meth:`RiskSettings.check_together` checks the phi table and, under
the inflation model, Nav2's parameters as the robot fills them in. Lengths are in map units
(metres on a ROS map, cells on grid maps).

Examples
--------
>>> RiskSettings.defaults()["risk"], RiskSettings.check_key("shut_in_q", 0.5)
('phi', 0.5)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import grid
from grid.inflation_cost import InflationParams
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES
from srah_ompl.base.risk import (
    DEFAULT_Q,
    DEFAULT_SCALE,
    RISK_MODEL_NAMES,
    default_risk_cell,
    inflation_defaults,
)
from srah_ompl.base.settings import (
    MAP_UNITS,
    PER_MAP_UNIT,
    Boolean,
    Choice,
    Finite,
    IntList,
    NumberList,
    Optional,
    Positive,
    Settings,
    setting,
)

__all__ = ["RiskSettings", "risk_setting", "radius_setting", "MOTIONS", "motion_setting",
           "turning_radius_setting"]

#: How a robot moves: a disc that turns on the spot, or a car (forwards; both ways).
MOTIONS = ("holonomic", "dubins", "reeds-shepp")

_FROM_ROBOT = "from the robot"


def risk_setting(default: str) -> Any:
    """The ``risk`` field with another default (a family that plans without risk by default)."""
    return setting(default, Choice("none", *RISK_MODEL_NAMES),
                   "the risk model in the cost 1 + risk ('none': length only)")


def radius_setting() -> Any:
    """The ``robot_radius`` field: a disc robot (0, the default, is a point)."""
    return setting(0.0, Finite(), "the disc robot's radius (0: a point robot)", MAP_UNITS)


def motion_setting(default: str) -> Any:
    """The ``motion`` field: a disc that turns on the spot, or a car on Dubins or
    Reeds-Shepp curves."""
    return setting(default, Choice(*MOTIONS),
                   "how the robot moves: turns on the spot, or a car (forwards; both ways)")


def turning_radius_setting() -> Any:
    """The ``turning_radius`` field of a car (needed with a car-like motion)."""
    return setting(None, Optional(Positive("the smallest turning radius"), "needed for a car"),
                   "the car's smallest turning radius", MAP_UNITS)


@dataclass(frozen=True)
class RiskSettings(Settings):
    """The disc robot and the risk model (phi, Nav2's inflation cost or the shut-in hazard)."""

    risk: str = risk_setting("phi")
    phi_thresholds: tuple[int, ...] = setting(
        PAPER_THRESHOLDS, IntList(), "phi's obstacle-count thresholds (the paper's by default)")
    phi_values: tuple[float, ...] = setting(
        PAPER_VALUES, NumberList(), "phi's value above each threshold (the paper's by default)")
    outside_blocked: bool = setting(
        False, Boolean(), "count the cells outside the map as obstacles in phi")
    inscribed_radius: float | None = setting(
        None, Optional(Finite(), _FROM_ROBOT), "inflation: Nav2's inscribed radius", MAP_UNITS)
    inflation_radius: float | None = setting(
        None, Optional(Finite(), _FROM_ROBOT), "inflation: Nav2's inflation radius", MAP_UNITS)
    cost_scaling_factor: float | None = setting(
        None, Optional(Finite(), _FROM_ROBOT), "inflation: Nav2's cost scaling factor",
        PER_MAP_UNIT)
    shut_in_q: float = setting(DEFAULT_Q, Finite(0.0, 1.0),
                               "shut-in: the chance that a ring cell closes in one step")
    shut_in_scale: float = setting(DEFAULT_SCALE, Finite(),
                                   "shut-in: risk per nat of survival (scale * -log(1 - P))")
    risk_cell: float | None = setting(
        None, Optional(Positive(), "the robot's diameter"),
        "the side of a risk cell (phi at the robot's scale)", MAP_UNITS)
    robot_radius: float = radius_setting()

    def check_together(self, name: str, fixed: Mapping[str, Any]) -> None:
        grid.risk_table(self.phi_thresholds, self.phi_values)  # raises with the reason
        if self.risk != "inflation":
            return  # the inflation defaults follow the robot: checked only where they are used
        radius = self.robot_radius or 0.0
        cell = self.risk_cell if self.risk_cell is not None else default_risk_cell(radius)
        inflation = inflation_defaults(radius, cell)
        inflation.update({k: getattr(self, k) for k in inflation if getattr(self, k) is not None})
        InflationParams(**inflation)
