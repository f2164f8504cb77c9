"""Planner names and per-entry parameters: one registry for scenarios, the CLI and outputs."""

from __future__ import annotations

import difflib
from typing import Any

from srah_ompl.grid_planners import GRID_PLANNERS, RISK_MODELS, GridPlanner
from srah_ompl.planner import Planner

__all__ = ["PLANNER_KEYS", "planner_names", "validate_planner_entry", "make_planner"]

_GRID_KEYS = ("weight", "connectivity", "replans", "risk", "phi_thresholds", "phi_values",
              "outside_blocked")
PLANNER_KEYS: tuple[str, ...] = ("name", "label") + _GRID_KEYS


def planner_names() -> list[str]:
    """Every planner name a scenario or the command line may use."""
    return list(GRID_PLANNERS)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def validate_planner_entry(entry: dict[str, Any]) -> dict[str, Any]:
    """Check a planner entry ({"name": ..., params}) and return it with its label filled in.

    Raises ValueError naming the key and what is wrong with it.
    """
    name = entry.get("name")
    if name is None:
        raise ValueError(f"a planner entry needs a name, one of {', '.join(planner_names())}")
    if name not in GRID_PLANNERS:
        near = difflib.get_close_matches(str(name), planner_names(), n=1, cutoff=0.4)
        hint = f"; did you mean {near[0]!r}?" if near else f"; known: {', '.join(planner_names())}"
        raise ValueError(f"unknown planner name {name!r}{hint}")
    for key in entry:
        if key not in PLANNER_KEYS:
            near = difflib.get_close_matches(key, PLANNER_KEYS, n=1, cutoff=0.5)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ValueError(f"unknown key {key!r} for planner {name!r}{hint}")
    out = dict(entry)
    label = out.setdefault("label", name)
    if not isinstance(label, str) or not label:
        raise ValueError(f"label must be a non-empty string, got {label!r}")
    if "weight" in out and (not _is_number(out["weight"]) or out["weight"] < 0):
        raise ValueError(f"weight must be a number >= 0, got {out['weight']!r}")
    if "connectivity" in out and out["connectivity"] not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {out['connectivity']!r}")
    if "risk" in out and out["risk"] not in RISK_MODELS:
        raise ValueError(f"risk must be one of {', '.join(map(repr, RISK_MODELS))}, got {out['risk']!r}")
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
    return out


def make_planner(entry: dict[str, Any]) -> Planner:
    """Build a planner from a validated entry."""
    params = {k: v for k, v in entry.items() if k != "name"}
    for key in ("phi_thresholds", "phi_values"):
        if key in params:
            params[key] = tuple(params[key])
    return GridPlanner(entry["name"], **params)
