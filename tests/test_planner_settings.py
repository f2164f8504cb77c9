"""The planners' typed settings: one schema per family, declared beside its class.

The tables the registry once held by hand (each family's keys, their defaults, the shared
risk defaults) are written out here as the oracle the schema must still contain; the docs page is
the schema rendered; every length key is in map units and converted by the unit module.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from srah_ompl.base.settings import MAP_UNITS, PER_MAP_UNIT
from srah_ompl.base.units import INVERSE_LENGTH_KEYS, LENGTH_KEYS
from srah_ompl.planners.registry import (
    BUILTIN_FAMILIES,
    FAMILIES,
    FAMILY_KEYS,
    PARAMS,
    PLANNERS,
    resolve,
    settings_markdown,
)

ROOT = Path(__file__).resolve().parent.parent

_RISK = ("risk", "phi_thresholds", "phi_values", "outside_blocked", "inscribed_radius",
         "inflation_radius", "cost_scaling_factor", "shut_in_q", "shut_in_scale", "risk_cell")
OLD_KEYS = {
    "grid": ("weight", "connectivity", "replans", "robot_radius") + _RISK,
    "dstar": ("connectivity", "robot_radius") + _RISK,
    "oracle": ("budget",),
    "anyangle": ("weight", "robot_radius", "risk_weight") + _RISK,
    "hybrid": ("motion", "turning_radius", "headings", "robot_radius") + _RISK,
    "ompl": ("objective", "budget", "risk_weight", "simplify", "goal_threshold", "robot_radius",
             "reuse_roadmap", "rewiring", "planner_params", "motion", "turning_radius") + _RISK,
}
OLD_DEFAULTS = {
    "grid": {"weight": 1.0, "connectivity": 4, "replans": True, "risk": "none",
             "robot_radius": 0.0},
    "dstar": {"connectivity": 4, "robot_radius": 0.0},
    "oracle": {},
    "anyangle": {"robot_radius": 0.0, "risk_weight": 1.0, "risk": "phi"},
    "hybrid": {"motion": "dubins", "turning_radius": None, "headings": 72, "robot_radius": 0.0,
               "risk": "phi"},
    "ompl": {"objective": "risk", "risk_weight": 1.0, "simplify": False, "goal_threshold": 0.0,
             "robot_radius": 0.0, "reuse_roadmap": True, "rewiring": "radius",
             "planner_params": {}, "risk": "phi", "motion": "holonomic", "turning_radius": None},
}
OLD_RISK_DEFAULTS = {"phi_thresholds": (2, 3), "phi_values": (0.8, 2.0),
                     "outside_blocked": False, "inscribed_radius": None,
                     "inflation_radius": None, "cost_scaling_factor": None, "shut_in_q": 0.2,
                     "shut_in_scale": 40.0, "risk_cell": None}


@pytest.mark.parametrize("family", sorted(OLD_KEYS))
def test_each_family_has_the_keys_and_defaults_of_the_old_tables(family):
    settings = FAMILIES[family].settings
    # every key of the old tables is still there (a family may have gained keys since)
    assert set(OLD_KEYS[family]) <= set(FAMILY_KEYS[family])
    defaults = settings.defaults()
    expect = {**(OLD_RISK_DEFAULTS if "risk" in OLD_KEYS[family] else {}),
              **OLD_DEFAULTS[family]}
    assert {k: defaults[k] for k in expect} == expect


def test_every_planner_resolves_with_every_key_of_its_family():
    for name, s in PLANNERS.items():
        extra = {"turning_radius": 2.0} if s.family == "hybrid" else {}
        out = resolve({"name": name, **extra})
        assert set(FAMILY_KEYS[s.family]) | {"name", "label"} | set(s.fixed) == set(out)
        for key, value in s.defaults.items():
            assert out[key] == PARAMS[key](key, value)


def test_settings_are_frozen_typed_dataclasses_with_docs():
    for family in BUILTIN_FAMILIES:
        cls = family.settings
        assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen
        for row in cls.schema():
            assert row.type and row.range and row.doc, (family.name, row.key)
        defaults = cls.defaults()
        for key in cls.keys():  # every default passes its own check
            cls.check_key(key, defaults[key])
        with pytest.raises(dataclasses.FrozenInstanceError):
            cls().__setattr__(cls.keys()[0], None)


def test_length_keys_are_in_map_units_and_converted():
    units = {row.key: row.unit for f in BUILTIN_FAMILIES for row in f.settings.schema()}
    assert {k for k, u in units.items() if u == MAP_UNITS} == set(LENGTH_KEYS)
    assert {k for k, u in units.items() if u == PER_MAP_UNIT} == set(INVERSE_LENGTH_KEYS)


def test_the_docs_page_is_the_schema():
    page = (ROOT / "docs" / "planners.md").read_text(encoding="utf-8")
    assert page == settings_markdown(BUILTIN_FAMILIES), (
        "docs/planners.md is stale: write settings_markdown(BUILTIN_FAMILIES) into it")
    for name in PLANNERS:
        assert f"| `{name}` |" in page


def test_one_seed_check_for_the_api_the_command_line_and_scenarios():
    from srah_ompl.base.limits import MAX_SEED
    from srah_ompl.base.settings import SEED

    assert SEED("seed", np.int64(7)) == 7 and type(SEED("seed", np.int64(7))) is int
    assert SEED("seed", MAX_SEED) == MAX_SEED
    for bad in (-1, MAX_SEED + 1, True, 1.0, "3"):
        with pytest.raises(ValueError, match=r"^seed must be an integer in \[0, 2\^63 - 1\]"):
            SEED("seed", bad)
