"""The planner registry: every planner name, its class, defaults, objective and parameters.

One table (:data:`PLANNERS`) says, for each name a scenario, the command line or the API may
use: which class implements it (by import path, so that OMPL is imported only when an OMPL
planner is built), the fixed settings that make it that planner (SRAH is A* with w = 1.2 on
the cost 1 + phi), the defaults a user may override, the objective it minimises and whether
it finds the least-cost path under that objective. Each family of planners accepts one set of
keys, and each key has one check (:data:`PARAMS`); :func:`resolve` applies both, so a
planner's parameters are checked in one place whoever builds it.

Examples
--------
>>> resolve({"name": "srah"})["weight"]
1.2
>>> resolve({"name": "rrtstar", "objective": "length"})["label"]
'rrtstar-length'
>>> resolve({"name": "srah", "weight": -1})
Traceback (most recent call last):
...
ValueError: weight must be a finite number >= 0, got -1
"""

from __future__ import annotations

import difflib
import importlib
import json
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import grid
from grid.inflation_cost import InflationParams
from grid.phi import PAPER_THRESHOLDS, PAPER_VALUES
from grid.shut_in import DEFAULT_Q, DEFAULT_SCALE
from srah_ompl.base.budget import Budget
from srah_ompl.base.risk import RISK_MODEL_NAMES, default_risk_cell, inflation_defaults
from srah_ompl.base.limits import as_real, shown
from srah_ompl.base.risk import RISK_MODEL_NAMES

__all__ = [
    "PlannerSpec",
    "PLANNERS",
    "DEFAULT_PLANNER",
    "PARAMS",
    "FAMILY_KEYS",
    "planner_names",
    "spec",
    "is_continuous",
    "objective_of",
    "resolve",
    "validate_planner_entry",
    "make_planner",
    "check_file_name",
    "file_name_part",
]

#: Names that become part of a file or folder name (scenario names, planner labels): letters,
#: digits and ``-_.+``, not starting with a dot, at most 100 characters. No ``/``, ``..`` or
#: absolute path can then take a result outside the folder it belongs in.
SAFE_NAME = re.compile(r"[A-Za-z0-9_+\-][A-Za-z0-9._+\-]{0,99}")


def check_file_name(key: str, v: Any) -> str:
    """``v`` if it is a safe file-name part (:data:`SAFE_NAME`), else ValueError naming ``key``."""
    if not isinstance(v, str) or not SAFE_NAME.fullmatch(v):
        raise ValueError(f"{key} must be 1 to 100 letters, digits or - _ . + (not starting "
                         f"with a dot; it names files), got {v!r}")
    return v


def file_name_part(text: str) -> str:
    """``text`` made safe for a file name: every other character becomes ``_``."""
    out = re.sub(r"[^A-Za-z0-9._+\-]", "_", str(text))[:100]
    return "_" + out[1:] if not out or out[0] == "." else out

#: The class that implements each family, as "module:attribute" (imported when first built).
FAMILY_CLASSES = {
    "grid": "srah_ompl.planners.grid_planner:GridPlanner",
    "dstar": "srah_ompl.planners.dstar_planner:DStarLitePlanner",
    "ompl": "srah_ompl.planners.ompl.planners:OmplPlanner",
    "oracle": "srah_ompl.planners.oracle:ClairvoyantPlanner",
    "anyangle": "srah_ompl.planners.theta_planner:ThetaPlanner",
    "hybrid": "srah_ompl.planners.hybrid_planner:HybridAStarPlanner",
}


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner.

    ``fixed`` are the settings that define it (not user keys); ``defaults`` the user keys'
    values unless an entry overrides them. ``objective`` is what it minimises by default
    ("length" or "risk"); ``optimal`` whether its path is the cheapest under that objective
    (A* with w = 1, Dijkstra, D* Lite; BFS in length for 4-connected moves).
    """

    name: str
    family: str
    doc: str
    objective: str
    optimal: bool = False
    fixed: Mapping[str, Any] = field(default_factory=dict)
    defaults: Mapping[str, Any] = field(default_factory=dict)

    @property
    def continuous(self) -> bool:
        return self.family == "ompl"


def _grid(name, doc, objective, optimal=False, **fixed) -> PlannerSpec:
    defaults = {k: fixed.pop(k) for k in ("weight", "risk", "replans") if k in fixed}
    return PlannerSpec(name, "grid", doc, objective, optimal, fixed, defaults)


def _ompl(name, ompl_class, budget, doc) -> PlannerSpec:
    return PlannerSpec(name, "ompl", doc, "risk", False, {"ompl_class": ompl_class},
                       {"budget": budget})


#: Every planner, by name. OMPL budgets are iterations; they sit above the smallest budget at
#: which >= 95% of 15 x 15 paper maps (rho = 0.2) are solved at the first try with the risk
#: objective (benchmarks/bench_ompl.py: RRT* 500, Informed RRT* 1000, BIT* 4000, FMT* 250
#: samples, PRM* 250, RRT-Connect 500), leaving the optimising planners room to improve.
PLANNERS: dict[str, PlannerSpec] = {s.name: s for s in (
    _grid("bfs", "breadth-first shortest path, replans", "length", True, algorithm="bfs"),
    _grid("astar", "A*, unit cost, w = 1, replans", "length", True, algorithm="astar"),
    _grid("astar-risk", "A*, cost 1 + phi, w = 1 (the optimal risk-cost path), replans",
          "risk", True, algorithm="astar", risk="phi"),
    _grid("srah", "SRAH: weighted A*, cost 1 + phi, w = 1.2, replans", "risk",
          algorithm="astar", weight=1.2, risk="phi"),
    _grid("shut-in", "weighted A*, w = 1.2, cost 1 + the shut-in hazard (ours), replans",
          "risk", algorithm="astar", weight=1.2, risk="shut-in"),
    _grid("dijkstra", "Dijkstra, unit cost, replans", "length", True, algorithm="dijkstra"),
    _grid("greedy", "greedy best-first search planned once, no replan", "length",
          algorithm="greedy", replans=False),
    _grid("greedy-walk", "walk to the free unvisited 4-neighbour nearest the goal, no replan",
          "length", algorithm="greedy-walk", replans=False),
    PlannerSpec("dstar-lite", "dstar", "D* Lite, unit cost, incremental replans", "length",
                True, defaults={"risk": "none"}),
    PlannerSpec("dstar-lite-srah", "dstar", "D* Lite, cost 1 + phi (w = 1), incremental replans",
                "risk", True, defaults={"risk": "phi"}),
    _ompl("rrtstar", "RRTstar", 5000, "OMPL RRT*, radius rewiring"),
    _ompl("informed_rrtstar", "InformedRRTstar", 5000, "OMPL Informed RRT*"),
    _ompl("bitstar", "BITstar", 5000, "OMPL BIT*"),
    _ompl("fmt", "FMT", 1000, "OMPL FMT* (the budget is its sample count)"),
    _ompl("prmstar", "PRMstar", 2000, "OMPL PRM* roadmap with our own query"),
    _ompl("rrtconnect", "RRTConnect", 2000, "OMPL RRT-Connect (feasibility only)"),
    PlannerSpec("theta-risk", "anyangle", "Theta*, exact cost 1 + phi along each segment, "
                "w = 1, replans (a polyline path)", "risk", defaults={"weight": 1.0}),
    PlannerSpec("theta-srah", "anyangle", "Theta*, exact cost 1 + phi along each segment, "
                "w = 1.2 (SRAH's weight), replans (a polyline path)", "risk",
                defaults={"weight": 1.2}),
    PlannerSpec("hybrid-astar", "hybrid",
                "risk-aware Hybrid A*: a car on arcs and straights at turning_radius, binned "
                "headings, Dubins (or Reeds-Shepp) shots, cost 1 + phi, replans", "risk",
                defaults={"risk": "phi"}),
    PlannerSpec("clairvoyant", "oracle",
                "knows the event field in advance and searches every trajectory: an upper "
                "bound on what any planner can reach, not a robot", "length",
                defaults={"budget": 500_000}),
)}

#: The planner used when none is named (the API's and the command line's default): the paper's.
DEFAULT_PLANNER = "srah"


# ---------------------------------------------------------------------------- parameters

def _finite(key: str, v: Any, low: float = 0.0, high: float = math.inf, *,
            below: float | None = None) -> float:
    x = as_real(v)
    if x is None or not math.isfinite(x) or not low <= x <= high \
            or (below is not None and not x < below):
        bound = f"in [{low:g}, {below:g})" if below is not None else (
            f">= {low:g}" if high == math.inf else f"in [{low:g}, {high:g}]")
        raise ValueError(f"{key} must be a finite number {bound}, got {shown(v)}")
    return x


def _boolean(key: str, v: Any) -> bool:
    if not isinstance(v, bool):
        raise ValueError(f"{key} must be true or false, got {v!r}")
    return v


def _choice(*options) -> Callable[[str, Any], Any]:
    def check(key: str, v: Any) -> Any:
        if isinstance(v, bool) or v not in options:
            raise ValueError(f"{key} must be one of {', '.join(map(repr, options))}, got {v!r}")
        return v
    return check


def _int_list(key: str, v: Any) -> tuple[int, ...]:
    if not (isinstance(v, (list, tuple))
            and all(isinstance(t, int) and not isinstance(t, bool) for t in v)):
        raise ValueError(f"{key} must be a list of integers, got {v!r}")
    return tuple(v)


def _number_list(key: str, v: Any) -> tuple[float, ...]:
    values = [as_real(t) for t in v] if isinstance(v, (list, tuple)) else [None]
    if not all(t is not None and math.isfinite(t) for t in values):
        raise ValueError(f"{key} must be a list of finite numbers, got {shown(v)}")
    return tuple(values)


def _budget(key: str, v: Any) -> Budget:
    return Budget.parse(v)  # raises ValueError with the reason


def _params_table(key: str, v: Any) -> dict:
    if not isinstance(v, dict) or not all(isinstance(k, str) for k in v):
        raise ValueError(f"{key} must be a table of OMPL setter names to values, got {v!r}")
    return dict(v)


def _cells(key: str, v: Any) -> float:
    return _finite(key, v)


def _derived(check: Callable[[str, Any], Any]) -> Callable[[str, Any], Any]:
    """``check``, or None for a value derived from the robot (:mod:`srah_ompl.base.risk`)."""
    return lambda k, v: None if v is None else check(k, v)


def _positive(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < math.inf:
        raise ValueError(f"{key} must be a finite number > 0, got {v!r}")
    return float(v)


def _turning_radius(key: str, v: Any) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ValueError(f"{key} must be a finite number > 0 (the smallest turning radius), "
                         f"got {v!r}")
    return float(v)


def _headings(key: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not 4 <= v <= 720:
        raise ValueError(f"{key} must be an integer in [4, 720] (heading bins), got {v!r}")
    return v


#: How a robot moves: a disc that turns on the spot, or a car (forwards; both ways).
MOTIONS = ("holonomic", "dubins", "reeds-shepp")


#: The error for entries that still set the old rasterised disc robot's resolution.
INFLATION_FACTOR_GONE = "inflation_factor is gone: the disc robot is now exact; remove it"

#: Every planner key and its check (returns the normalised value or raises ValueError).
PARAMS: dict[str, Callable[[str, Any], Any]] = {
    "weight": lambda k, v: _finite(k, v),
    "connectivity": _choice(4, 8),
    "replans": _boolean,
    "risk": _choice("none", *RISK_MODEL_NAMES),
    "phi_thresholds": _int_list,
    "phi_values": _number_list,
    "outside_blocked": _boolean,
    "inscribed_radius": _derived(_cells),
    "inflation_radius": _derived(_cells),
    "cost_scaling_factor": _derived(_cells),
    "risk_cell": _derived(_positive),
    "shut_in_q": lambda k, v: _finite(k, v, 0.0, 1.0),
    "shut_in_scale": lambda k, v: _finite(k, v),
    "objective": _choice("risk", "length"),
    "budget": _budget,
    "risk_weight": lambda k, v: _finite(k, v),
    "simplify": _boolean,
    "goal_threshold": lambda k, v: _finite(k, v, below=0.5),
    "robot_radius": lambda k, v: _finite(k, v),
    "reuse_roadmap": _boolean,
    "rewiring": _choice("radius", "knearest"),
    "planner_params": _params_table,
    "motion": _choice(*MOTIONS),
    "turning_radius": _turning_radius,
    "headings": lambda k, v: _headings(k, v),
}

_RISK_KEYS = ("risk", "phi_thresholds", "phi_values", "outside_blocked", "inscribed_radius",
              "inflation_radius", "cost_scaling_factor", "shut_in_q", "shut_in_scale",
              "risk_cell")
#: The keys each family accepts (besides ``name`` and ``label``).
FAMILY_KEYS: dict[str, tuple[str, ...]] = {
    "grid": ("weight", "connectivity", "replans", "robot_radius") + _RISK_KEYS,
    "dstar": ("connectivity", "robot_radius") + _RISK_KEYS,
    "oracle": ("budget",),
    "anyangle": ("weight", "robot_radius", "risk_weight") + _RISK_KEYS,
    "hybrid": ("motion", "turning_radius", "headings", "robot_radius") + _RISK_KEYS,
    "ompl": ("objective", "budget", "risk_weight", "simplify", "goal_threshold", "robot_radius",
             "reuse_roadmap", "rewiring", "planner_params", "motion",
             "turning_radius") + _RISK_KEYS,
}
#: Defaults every member of a family shares (a spec's own defaults override them).
_FAMILY_DEFAULTS: dict[str, dict[str, Any]] = {
    "grid": {"weight": 1.0, "connectivity": 4, "replans": True, "risk": "none",
             "robot_radius": 0.0},
    "dstar": {"connectivity": 4, "robot_radius": 0.0},
    "oracle": {},
    "anyangle": {"robot_radius": 0.0, "risk_weight": 1.0, "risk": "phi"},
    "hybrid": {"motion": "dubins", "turning_radius": None, "headings": 72, "robot_radius": 0.0,
               "risk": "phi"},
    "ompl": {"objective": "risk", "risk_weight": 1.0, "simplify": False, "goal_threshold": 0.0,
             "robot_radius": 0.0, "reuse_roadmap": True,
             "rewiring": "radius", "planner_params": {}, "risk": "phi",
             "motion": "holonomic", "turning_radius": None},
}
_RISK_DEFAULTS = {"phi_thresholds": PAPER_THRESHOLDS, "phi_values": PAPER_VALUES,
                  "outside_blocked": False, "inscribed_radius": None, "inflation_radius": None,
                  "cost_scaling_factor": None, "shut_in_q": DEFAULT_Q,
                  "shut_in_scale": DEFAULT_SCALE, "risk_cell": None}


def planner_names() -> list[str]:
    """Every planner name a scenario, the command line or the API may use."""
    return list(PLANNERS)


def spec(name: str) -> PlannerSpec:
    """The registered planner ``name``; ValueError with a suggestion if there is none."""
    try:
        return PLANNERS[name]
    except (KeyError, TypeError):
        names = planner_names()
        near = difflib.get_close_matches(str(name), names, n=1, cutoff=0.4)
        hint = f"; did you mean {near[0]!r}?" if near else f"; known: {', '.join(names)}"
        raise ValueError(f"unknown planner name {name!r}{hint}") from None


def is_continuous(name: str) -> bool:
    """Whether the named planner plans in continuous space (OMPL)."""
    return name in PLANNERS and PLANNERS[name].continuous


def objective_of(entry: Mapping[str, Any]) -> str:
    """What a resolved entry's planner minimises: "risk" or "length"."""
    if PLANNERS[entry["name"]].continuous:
        return entry["objective"]
    return "length" if entry.get("risk", "none") == "none" else "risk"


def _check_risk_model(out: dict[str, Any]) -> None:
    grid.risk_table(out["phi_thresholds"], out["phi_values"])  # raises with the reason
    if out.get("risk") != "inflation":
        return  # the inflation defaults follow the robot: checked only where they are used
    radius = out.get("robot_radius") or 0.0
    cell = out["risk_cell"] if out["risk_cell"] is not None else default_risk_cell(radius)
    inflation = inflation_defaults(radius, cell)
    inflation.update({k: out[k] for k in inflation if out[k] is not None})
    InflationParams(**inflation)


_RESOLVED: dict[str, dict[str, Any]] = {}


def resolve(entry: Mapping[str, Any]) -> dict[str, Any]:
    """Check a planner entry ({"name": ..., key: value, ...}) and fill in every default.

    Entries of plain JSON values are checked once per process and then looked up: a
    scenario's workers and :func:`srah_ompl.api.plan` build planners from the same entries
    over and over.

    Returns the entry with every key of its family set, the fixed settings of the planner
    and its ``label`` (default: the name for grid planners, ``<name>-<objective>`` for OMPL
    planners, with ``-<risk>`` added under a risk model other than phi). Raises ValueError
    naming the key and what is wrong with it.
    """
    try:
        key = json.dumps(entry, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError):  # not plain JSON (a Budget, numpy scalars, NaN): no cache
        return _resolve(entry)
    if key not in _RESOLVED:
        if len(_RESOLVED) > 4096:
            _RESOLVED.clear()
        _RESOLVED[key] = _resolve(entry)
    return dict(_RESOLVED[key])


def _resolve(entry: Mapping[str, Any]) -> dict[str, Any]:
    if "name" not in entry:
        raise ValueError(f"a planner entry needs a name, one of {', '.join(planner_names())}")
    s = spec(entry["name"])
    if "inflation_factor" in entry:  # the old rasterised disc robot's resolution
        raise ValueError(INFLATION_FACTOR_GONE)
    valid = ("name", "label") + FAMILY_KEYS[s.family]
    for key in entry:
        if key not in valid:
            near = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.5)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ValueError(f"unknown key {key!r} for planner {s.name!r}{hint}")
    out: dict[str, Any] = {"name": s.name, **_RISK_DEFAULTS, **_FAMILY_DEFAULTS[s.family],
                           **s.defaults, **entry}
    for key in FAMILY_KEYS[s.family]:
        out[key] = PARAMS[key](key, out[key])
    _check_risk_model(out)
    if s.family == "oracle" and out["budget"].kind != "iterations":
        raise ValueError("the clairvoyant planner's budget is a number of expanded states, "
                         f"got {out['budget']}")
    if s.family == "ompl" and out["motion"] != "holonomic":
        if out["turning_radius"] is None:
            raise ValueError(f"motion {out['motion']!r} needs a turning_radius (> 0)")
        if s.fixed["ompl_class"] == "PRMstar":
            raise ValueError(f"motion {out['motion']!r} is not offered for {s.name!r} (its "
                             "roadmap query joins states by straight segments); use rrtstar")
    if s.family == "hybrid":
        if out["motion"] == "holonomic":
            raise ValueError(f"{s.name!r} is a car: motion must be 'dubins' or 'reeds-shepp'")
        if out["turning_radius"] is None:
            raise ValueError(f"{s.name!r} needs a turning_radius (> 0)")
    if s.family == "ompl" and out["risk"] == "none":
        raise ValueError("risk must be 'phi' or 'inflation' for an OMPL planner "
                         "(use objective = 'length' for no risk), got 'none'")
    label = check_file_name("label", entry.get("label", _default_label(s, out)))
    out["label"] = label
    out.update(s.fixed)
    return out


def _default_label(s: PlannerSpec, out: Mapping[str, Any]) -> str:
    if not s.continuous:
        return s.name
    label = f"{s.name}-{out['objective']}"
    if out["risk"] != "phi" and out["objective"] == "risk":
        label += f"-{out['risk']}"
    if out.get("motion", "holonomic") != "holonomic":
        label += f"-{out['motion']}"
    return label


def validate_planner_entry(entry: Mapping[str, Any]) -> dict[str, Any]:
    """The entry as a scenario stores it: the user's keys, checked, with its label."""
    resolved = resolve(entry)
    if PLANNERS[resolved["name"]].continuous and resolved["planner_params"]:
        # Checked against the OMPL planner's own parameters now, not inside a trial.
        ompl_planners = importlib.import_module("srah_ompl.planners.ompl.planners")
        ompl_planners.check_planner_params(resolved["name"], resolved["planner_params"])
    out = {**entry, "label": resolved["label"]}
    if PLANNERS[resolved["name"]].continuous:
        out.setdefault("objective", resolved["objective"])
    return out


def make_planner(entry: Mapping[str, Any] | str, **params: Any):
    """Build the planner of an entry (or of a name with keyword parameters).

    Examples
    --------
    >>> make_planner("srah").weight
    1.2
    """
    entry = {"name": entry, **params} if isinstance(entry, str) else {**entry, **params}
    s = spec(entry.get("name"))
    module, _, attr = FAMILY_CLASSES[s.family].partition(":")
    cls = getattr(importlib.import_module(module), attr)  # OMPL is imported only here
    return cls(**entry)  # the class resolves the entry: one check of each key
