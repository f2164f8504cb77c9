"""A planner family: its settings dataclass, its planners and how to build one.

Each family is declared beside its class (``GRID`` in :mod:`srah_ompl.planners.grid_planner`,
``OMPL`` in :mod:`srah_ompl.planners.ompl.settings`, ...) as a :class:`Family`: the frozen
settings dataclass (:mod:`srah_ompl.base.settings`: every key's type, unit, range, default
and doc), the :class:`PlannerSpec` of each planner it offers, and the callable that builds
one. :meth:`Family.resolve` checks an entry against that one schema; the registry
(:mod:`srah_ompl.planners.registry`) gathers the families, its own and those of plugins.

Examples
--------
>>> from srah_ompl.planners.grid_planner import GRID
>>> GRID.resolve({"name": "srah"})["weight"]
1.2
>>> GRID.resolve({"name": "rrtstar"})
Traceback (most recent call last):
...
ValueError: 'rrtstar' is not a grid planner
"""

from __future__ import annotations

import difflib
import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from srah_ompl.base.names import check_file_name
from srah_ompl.base.settings import FrozenEntry, Settings

__all__ = ["PlannerSpec", "Family", "INFLATION_FACTOR_GONE"]

#: The error for entries that still set the old rasterised disc robot's resolution.
INFLATION_FACTOR_GONE = "inflation_factor is gone: the disc robot is now exact; remove it"


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner.

    ``fixed`` are the settings that define it (not user keys); ``defaults`` the user keys'
    values unless an entry overrides them. ``objective`` is what it minimises by default
    ("length" or "risk"); ``optimal`` whether its path is the cheapest under that objective
    (A* with w = 1, Dijkstra, D* Lite; BFS in length for 4-connected moves); ``continuous``
    whether it plans in continuous space (OMPL).
    """

    name: str
    family: str
    doc: str
    objective: str
    optimal: bool = False
    fixed: Mapping[str, Any] = field(default_factory=dict)
    defaults: Mapping[str, Any] = field(default_factory=dict)
    continuous: bool = False


def _name_label(spec: PlannerSpec, out: Mapping[str, Any]) -> str:
    return spec.name


@dataclass(frozen=True, eq=False)  # hashed by identity: a key of the resolve cache
class Family:
    """A family of planners sharing one settings dataclass and one class.

    ``what`` names a member in messages ("a grid planner"); ``build(**entry)`` makes the
    planner of an entry (it may import its class only then, e.g. OMPL); ``label(spec, out)``
    is a resolved entry's default label; ``check_entry(resolved)``, if given, checks a
    scenario's entry further when it is loaded (e.g. OMPL's own parameters).
    """

    name: str
    settings: type[Settings]
    planners: tuple[PlannerSpec, ...]
    build: Callable[..., Any]
    what: str
    label: Callable[[PlannerSpec, Mapping[str, Any]], str] = _name_label
    check_entry: Callable[[Mapping[str, Any]], None] | None = None

    def spec(self, name: str) -> PlannerSpec:
        """The member ``name``; ValueError if it is not one (or no planner at all)."""
        for s in self.planners:
            if s.name == name:
                return s
        from srah_ompl.planners.registry import spec  # the registry gathers the families
        spec(name)  # raises for a name no family has, with a suggestion
        raise ValueError(f"{name!r} is not {self.what}")

    def keys(self) -> tuple[str, ...]:
        """The keys an entry of this family may set (besides ``name`` and ``label``)."""
        return self.settings.keys()

    def resolve(self, entry: Mapping[str, Any]) -> dict[str, Any]:
        """Check an entry of a member and fill in every default.

        Returns the entry with every key of the family set, the fixed settings of the
        planner and its ``label``. Raises ValueError naming the key and what is wrong.
        Entries of plain values are checked once per process and then looked up (an
        :func:`functools.lru_cache` keyed by the frozen entry): a scenario's workers and
        :func:`srah_ompl.api.plan` build planners from the same entries over and over.
        """
        try:
            key = FrozenEntry(entry)
        except TypeError:  # not plain values (numpy scalars, NaN, objects): no cache
            return self._resolve(entry)
        return dict(_resolved(self, key))

    def _resolve(self, entry: Mapping[str, Any]) -> dict[str, Any]:
        s = self.spec(entry["name"])
        if "inflation_factor" in entry:  # the old rasterised disc robot's resolution
            raise ValueError(INFLATION_FACTOR_GONE)
        keys = self.keys()
        valid = ("name", "label") + keys
        for key in entry:
            if key not in valid:
                near = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.5)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise ValueError(f"unknown key {key!r} for planner {s.name!r}{hint}")
        out: dict[str, Any] = {"name": s.name, **self.settings.defaults(), **s.defaults,
                               **entry}
        for key in keys:
            out[key] = self.settings.check_key(key, out[key])
        self.settings(**{k: out[k] for k in keys}).check_together(s.name, s.fixed)
        out["label"] = check_file_name("label", entry.get("label", self.label(s, out)))
        out.update(s.fixed)
        return out


@functools.lru_cache(maxsize=4096)
def _resolved(family: Family, key: FrozenEntry) -> dict[str, Any]:
    return family._resolve(key.entry)
