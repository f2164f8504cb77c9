"""Typed planner settings: frozen dataclasses whose fields carry their check, unit and doc.

A planner family declares its settings beside its class as a frozen dataclass of
:class:`Settings` whose fields are made by :func:`setting`: a type, a default, a check (which
states the range), a unit (map units for every length: metres on a ROS map, cells on grid
maps) and a one-line doc. That one declaration is the schema that scenario files, the command
line, the API and the documentation read (:meth:`Settings.keys`, :meth:`Settings.defaults`,
:meth:`Settings.check_key`, :meth:`Settings.schema`). This module knows no planner.

Examples
--------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Demo(Settings):
...     weight: float = setting(1.0, Finite(), "the heuristic weight")
>>> Demo.keys(), Demo.defaults(), Demo.check_key("weight", 2)
(('weight',), {'weight': 1.0}, 2.0)
>>> Demo.check_key("weight", -1)
Traceback (most recent call last):
...
ValueError: weight must be a finite number >= 0, got -1
>>> Demo.schema()[0].range
'>= 0'
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from srah_ompl.base.budget import Budget
from srah_ompl.base.limits import MAX_SEED, as_real, shown

__all__ = [
    "Check", "Finite", "Positive", "Integer", "Boolean", "Choice", "IntList", "NumberList",
    "BudgetCheck",
    "SetterTable", "Optional", "IntRange", "setting", "Settings", "SettingDoc", "MAP_UNITS",
    "PER_MAP_UNIT", "FrozenEntry", "SEED",
]

#: The unit of every length setting (metres on a ROS map, cells on a grid map).
MAP_UNITS = "map units"
#: The unit of an inverse length (Nav2's cost_scaling_factor).
PER_MAP_UNIT = "1/map unit"


class Check:
    """A setting's check: ``check(key, value)`` returns the normalised value or raises
    ValueError naming ``key``; :attr:`range` says what it accepts (for the docs)."""

    range = "any value"

    def __call__(self, key: str, v: Any) -> Any:
        return v


@dataclass(frozen=True)
class Finite(Check):
    """A finite real number in [low, high] (or [low, below)); ``noun`` names it in the
    message ("" for a bare range: "p must be in [0, 1]"), ``text``, if given, says the range
    ("in [0, pi] radians")."""

    low: float = 0.0
    high: float = math.inf
    below: float | None = None
    noun: str = "a finite number"
    text: str = ""

    @property
    def range(self) -> str:
        if self.text:
            return self.text
        if self.below is not None:
            return f"in [{self.low:g}, {self.below:g})"
        return f">= {self.low:g}" if self.high == math.inf else f"in [{self.low:g}, {self.high:g}]"

    def __call__(self, key: str, v: Any) -> float:
        x = as_real(v)
        if x is None or not math.isfinite(x) or not self.low <= x <= self.high \
                or (self.below is not None and not x < self.below):
            noun = f"{self.noun} " if self.noun else ""
            raise ValueError(f"{key} must be {noun}{self.range}, got {shown(v)}")
        return x


@dataclass(frozen=True)
class Positive(Check):
    """A finite number > 0 (``what`` explains it in the message)."""

    what: str = ""
    range = "> 0"

    def __call__(self, key: str, v: Any) -> float:
        x = as_real(v)
        if x is None or not 0 < x < math.inf:
            extra = f" ({self.what})" if self.what else ""
            raise ValueError(f"{key} must be a finite number > 0{extra}, got {shown(v)}")
        return x


@dataclass(frozen=True)
class Integer(Check):
    """An integer >= ``low`` (not a bool)."""

    low: int = 0

    @property
    def range(self) -> str:
        return f"integer >= {self.low}"

    def __call__(self, key: str, v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, int) or v < self.low:
            raise ValueError(f"{key} must be an integer >= {self.low}, got {shown(v)}")
        return v


@dataclass(frozen=True)
class IntRange(Check):
    """An integer in [low, high] (a numpy integer too; not a bool); ``what`` explains it in
    the message, ``text``, if given, says the range."""

    low: int
    high: int
    what: str = ""
    text: str = ""

    @property
    def range(self) -> str:
        return self.text or f"integer in [{self.low}, {self.high}]"

    def __call__(self, key: str, v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) \
                or not self.low <= v <= self.high:
            extra = f" ({self.what})" if self.what else ""
            text = self.text or f"an integer in [{self.low}, {self.high}]"
            raise ValueError(f"{key} must be {text}{extra}, got {shown(v)}")
        return int(v)


class Boolean(Check):
    """true or false."""

    range = "true or false"

    def __call__(self, key: str, v: Any) -> bool:
        if not isinstance(v, bool):
            raise ValueError(f"{key} must be true or false, got {v!r}")
        return v


class Choice(Check):
    """One of a few values (``either``: two, named "a or b" in the message)."""

    def __init__(self, *options: Any, either: bool = False) -> None:
        self.options = options
        self.either = either

    @property
    def range(self) -> str:
        return "one of " + ", ".join(map(repr, self.options))

    def __call__(self, key: str, v: Any) -> Any:
        if isinstance(v, bool) or v not in self.options:
            if self.either:
                raise ValueError(f"{key} must be {' or '.join(map(repr, self.options))}, "
                                 f"got {v!r}")
            raise ValueError(f"{key} must be one of {', '.join(map(repr, self.options))}, "
                             f"got {v!r}")
        return v


class IntList(Check):
    """A list of integers (a tuple once checked)."""

    range = "list of integers"

    def __call__(self, key: str, v: Any) -> tuple[int, ...]:
        if not (isinstance(v, (list, tuple))
                and all(isinstance(t, int) and not isinstance(t, bool) for t in v)):
            raise ValueError(f"{key} must be a list of integers, got {v!r}")
        return tuple(v)


class NumberList(Check):
    """A list of finite numbers (a tuple of floats once checked)."""

    range = "list of finite numbers"

    def __call__(self, key: str, v: Any) -> tuple[float, ...]:
        values = [as_real(t) for t in v] if isinstance(v, (list, tuple)) else [None]
        if not all(t is not None and math.isfinite(t) for t in values):
            raise ValueError(f"{key} must be a list of finite numbers, got {shown(v)}")
        return tuple(values)


class BudgetCheck(Check):
    """A planning budget (:class:`srah_ompl.base.budget.Budget`)."""

    range = "iterations (2000) or seconds ('0.5s')"

    def __call__(self, key: str, v: Any) -> Budget:
        return Budget.parse(v)  # raises ValueError with the reason


@dataclass(frozen=True)
class SetterTable(Check):
    """A table of setter names to values (applied to a planner object of ``library``)."""

    library: str = ""

    @property
    def range(self) -> str:
        return f"table of {self.library} setter names to values".replace("  ", " ")

    def __call__(self, key: str, v: Any) -> dict:
        if not isinstance(v, dict) or not all(isinstance(k, str) for k in v):
            raise ValueError(f"{key} must be a {self.range}, got {v!r}")
        return dict(v)


@dataclass(frozen=True)
class Optional(Check):
    """``inner``, or None (unset: ``unset`` says what is used then)."""

    inner: Check
    unset: str = "derived"

    @property
    def range(self) -> str:
        return f"{self.inner.range}, or unset ({self.unset})"

    def __call__(self, key: str, v: Any) -> Any:
        return None if v is None else self.inner(key, v)


#: A seed: an integer in [0, 2^63 - 1].
SEED = IntRange(0, MAX_SEED, text="an integer in [0, 2^63 - 1]")


def setting(default: Any, check: Check, doc: str, unit: str = "", *,
            factory: bool = False) -> Any:
    """A settings field: its default, check, doc and unit (``factory``: the default is a
    callable that makes it, for mutable defaults)."""
    meta = {"check": check, "doc": doc, "unit": unit}
    if factory:
        return dataclasses.field(default_factory=default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


@dataclass(frozen=True)
class SettingDoc:
    """One row of a settings table: key, type, unit, accepted range, default and meaning."""

    key: str
    type: str
    unit: str
    range: str
    default: Any
    doc: str


@dataclass(frozen=True)
class Settings:
    """The base of a family's settings dataclass (frozen; fields made by :func:`setting`).

    Subclasses may override :meth:`check_together` for checks of several keys at once.
    """

    #: Keys refused with a message of their own (a key that was removed), key -> message.
    gone: ClassVar[Mapping[str, str]] = {}

    @classmethod
    def _fields(cls) -> tuple[dataclasses.Field, ...]:
        return dataclasses.fields(cls)

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """Every key of the family, in declaration order."""
        return tuple(f.name for f in cls._fields())

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """Every key's default value."""
        return {f.name: f.default_factory() if f.default is dataclasses.MISSING else f.default
                for f in cls._fields()}

    @classmethod
    def check_of(cls, key: str) -> Check:
        """The check of ``key`` (KeyError for a key the family does not have)."""
        return _field(cls, key).metadata["check"]

    @classmethod
    def check_key(cls, key: str, value: Any) -> Any:
        """``value`` normalised by the check of ``key`` (ValueError naming ``key``)."""
        return cls.check_of(key)(key, value)

    @classmethod
    def schema(cls) -> list[SettingDoc]:
        """The rows of this family's settings table (for the docs and ``--help``)."""
        return [SettingDoc(f.name, _type_name(f.type), f.metadata["unit"],
                           f.metadata["check"].range, cls.defaults()[f.name], f.metadata["doc"])
                for f in cls._fields()]

    def check_together(self, name: str, fixed: Mapping[str, Any]) -> None:
        """Checks of several keys at once for planner ``name`` (ValueError naming them)."""

    def as_dict(self) -> dict[str, Any]:
        """Every key and its value (not deep-copied, unlike :func:`dataclasses.asdict`)."""
        return {f.name: getattr(self, f.name) for f in self._fields()}


def _field(cls: type, key: str) -> dataclasses.Field:
    for f in dataclasses.fields(cls):
        if f.name == key:
            return f
    raise KeyError(key)


def _type_name(t: Any) -> str:
    return t if isinstance(t, str) else getattr(t, "__name__", str(t))


def _frozen(v: Any) -> Any:
    """A hashable, type-keeping image of a plain value (1, 1.0 and True differ; so do 0.0
    and -0.0); TypeError for anything else, or a float that is not finite."""
    t = type(v)
    if v is None or t in (str, int, bool):
        return (t.__name__, v)
    if t is float:
        if not math.isfinite(v):
            raise TypeError("not a finite float")
        return ("float", v.hex())
    if t in (list, tuple):
        return (t.__name__, tuple(_frozen(x) for x in v))
    if t is dict and all(type(k) is str for k in v):
        return ("dict", tuple(sorted((k, _frozen(x)) for k, x in v.items())))
    if dataclasses.is_dataclass(v) and not isinstance(v, type) \
            and v.__dataclass_params__.frozen:
        return (t.__name__, _frozen(v.__dict__))
    raise TypeError(f"cannot freeze a {t.__name__}")


class FrozenEntry:
    """A planner entry (or resolved settings) as a hashable key for :func:`functools.lru_cache`:
    equal when their values and the values' types are (TypeError for values that are not
    plain: numpy scalars, NaN, objects). ``entry`` is the mapping itself; ``key``, if given,
    is the mapping compared instead (e.g. the entry's resolved settings).

    Examples
    --------
    >>> FrozenEntry({"w": 1, "t": [2, 3]}) == FrozenEntry({"t": [2, 3], "w": 1})
    True
    >>> one = FrozenEntry({"w": 1})
    >>> one == FrozenEntry({"w": 1.0}), one == FrozenEntry({"w": True})
    (False, False)
    """

    __slots__ = ("entry", "_key", "_hash")

    def __init__(self, entry: Mapping[str, Any], key: Mapping[str, Any] | None = None) -> None:
        self.entry = entry
        self._key = _frozen(dict(entry if key is None else key))
        self._hash = hash(self._key)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return isinstance(other, FrozenEntry) and self._key == other._key

