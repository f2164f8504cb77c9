"""Planner names and per-entry parameters: one registry for scenarios, the CLI and outputs."""

from __future__ import annotations

import difflib
from typing import Any

from srah_ompl.planners.dstar_planner import DSTAR_PLANNERS, DStarLitePlanner
from srah_ompl.planners.grid_planner import GRID_PLANNERS, RISK_MODELS, GridPlanner
from srah_ompl.base.planner import Planner

__all__ = ["PLANNER_KEYS", "planner_names", "validate_planner_entry", "make_planner",
           "is_continuous"]

_NAV2_KEYS = ("inscribed_radius", "inflation_radius", "cost_scaling_factor")
_GRID_KEYS = ("weight", "connectivity", "replans", "risk", "phi_thresholds", "phi_values",
              "outside_blocked") + _NAV2_KEYS
_DSTAR_KEYS = ("connectivity", "risk", "phi_thresholds", "phi_values", "outside_blocked") + _NAV2_KEYS
_OMPL_KEYS = ("objective", "budget", "risk_weight", "simplify", "goal_threshold",
              "robot_radius", "inflation_factor", "reuse_roadmap", "planner_params",
              "risk") + _NAV2_KEYS
PLANNER_KEYS: tuple[str, ...] = tuple(dict.fromkeys(
    ("name", "label") + _GRID_KEYS + _DSTAR_KEYS + _OMPL_KEYS))


def _ompl_names() -> tuple[str, ...]:
    from srah_ompl.planners.ompl.planners import PLANNERS

    return PLANNERS


def planner_names() -> list[str]:
    """Every planner name a scenario or the command line may use."""
    return list(GRID_PLANNERS) + list(DSTAR_PLANNERS) + list(_ompl_names())


def is_continuous(name: str) -> bool:
    """Whether the named planner plans in continuous space (OMPL)."""
    return name in _ompl_names()


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_risk(out: dict[str, Any], models: tuple[str, ...]) -> None:
    from grid.inflation_cost import InflationParams

    if "risk" in out and out["risk"] not in models:
        raise ValueError(f"risk must be one of {', '.join(map(repr, models))}, got {out['risk']!r}")
    for key in _NAV2_KEYS:
        if key in out and not _is_number(out[key]):
            raise ValueError(f"{key} must be a number (cells), got {out[key]!r}")
    InflationParams(**{k: float(out[k]) for k in _NAV2_KEYS if k in out})  # raises with the reason


def _check_grid(out: dict[str, Any]) -> None:
    if "weight" in out and (not _is_number(out["weight"]) or out["weight"] < 0):
        raise ValueError(f"weight must be a number >= 0, got {out['weight']!r}")
    if "connectivity" in out and out["connectivity"] not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {out['connectivity']!r}")
    _check_risk(out, RISK_MODELS)
    for key in ("replans", "outside_blocked"):
        if key in out and not isinstance(out[key], bool):
            raise ValueError(f"{key} must be true or false, got {out[key]!r}")
    thresholds = out.get("phi_thresholds", [2, 3])
    values = out.get("phi_values", [0.8, 2.0])
    if not (isinstance(thresholds, list) and all(isinstance(t, int) for t in thresholds)):
        raise ValueError(f"phi_thresholds must be a list of integers, got {thresholds!r}")
    if not (isinstance(values, list) and all(_is_number(v) for v in values)):
        raise ValueError(f"phi_values must be a list of numbers, got {values!r}")
    from grid import risk_table

    risk_table(thresholds, values)  # raises ValueError with the reason


def _check_ompl(out: dict[str, Any]) -> None:
    from srah_ompl.planners.ompl.planners import Budget

    if out.setdefault("objective", "risk") not in ("risk", "length"):
        raise ValueError(f"objective must be 'risk' or 'length', got {out['objective']!r}")
    if "budget" in out:
        Budget.parse(out["budget"])  # raises ValueError with the reason
    for key in ("risk_weight", "goal_threshold", "robot_radius"):
        if key in out and (not _is_number(out[key]) or out[key] < 0):
            raise ValueError(f"{key} must be a number >= 0, got {out[key]!r}")
    if "goal_threshold" in out and out["goal_threshold"] >= 0.5:
        raise ValueError(f"goal_threshold must be < 0.5, got {out['goal_threshold']!r}")
    if "inflation_factor" in out and (not isinstance(out["inflation_factor"], int)
                                      or isinstance(out["inflation_factor"], bool)
                                      or out["inflation_factor"] < 1):
        raise ValueError(f"inflation_factor must be an integer >= 1, got {out['inflation_factor']!r}")
    for key in ("simplify", "reuse_roadmap"):
        if key in out and not isinstance(out[key], bool):
            raise ValueError(f"{key} must be true or false, got {out[key]!r}")
    if "planner_params" in out and not isinstance(out["planner_params"], dict):
        raise ValueError("planner_params must be a table of OMPL setter names to values")
    _check_risk(out, RISK_MODELS[1:])


def validate_planner_entry(entry: dict[str, Any]) -> dict[str, Any]:
    """Check a planner entry ({"name": ..., params}) and return it with its label filled in.

    Grid planners take the grid keys, OMPL planners the continuous ones; the default label
    is the name for grid planners and ``<name>-<objective>`` for OMPL planners
    (``<name>-risk-inflation`` under the inflation risk model). Raises
    ValueError naming the key and what is wrong with it.
    """
    name = entry.get("name")
    names = planner_names()
    if name is None:
        raise ValueError(f"a planner entry needs a name, one of {', '.join(names)}")
    if name not in names:
        near = difflib.get_close_matches(str(name), names, n=1, cutoff=0.4)
        hint = f"; did you mean {near[0]!r}?" if near else f"; known: {', '.join(names)}"
        raise ValueError(f"unknown planner name {name!r}{hint}")
    continuous = is_continuous(name)
    keys = _OMPL_KEYS if continuous else _DSTAR_KEYS if name in DSTAR_PLANNERS else _GRID_KEYS
    valid = ("name", "label") + keys
    for key in entry:
        if key not in valid:
            near = difflib.get_close_matches(key, valid, n=1, cutoff=0.5)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            kind = "an OMPL" if continuous else "a D* Lite" if name in DSTAR_PLANNERS else "a grid"
            raise ValueError(f"unknown key {key!r} for {kind} planner {name!r}{hint}")
    out = dict(entry)
    (_check_ompl if continuous else _check_grid)(out)
    default = name
    if continuous:
        default = f"{name}-{out['objective']}"
        if out.get("risk", "phi") != "phi" and out["objective"] == "risk":
            default += f"-{out['risk']}"
    label = out.setdefault("label", default)
    if not isinstance(label, str) or not label:
        raise ValueError(f"label must be a non-empty string, got {label!r}")
    return out


def make_planner(entry: dict[str, Any]) -> Planner:
    """Build a planner from a validated entry."""
    params = {k: v for k, v in entry.items() if k != "name"}
    if is_continuous(entry["name"]):
        from srah_ompl.planners.ompl.planners import OmplPlanner

        return OmplPlanner(entry["name"], **params)
    for key in ("phi_thresholds", "phi_values"):
        if key in params:
            params[key] = tuple(params[key])
    if entry["name"] in DSTAR_PLANNERS:
        return DStarLitePlanner(entry["name"], **params)
    return GridPlanner(entry["name"], **params)
