"""The planner registry: every planner name, its family, settings, objective and class.

The registry gathers planner families (:class:`srah_ompl.planners.family.Family`), each
declared beside its class with its frozen settings dataclass: the project's own, then those
that installed distributions offer in the entry-point group :data:`ENTRY_POINT_GROUP`
(``srah_ompl.planners``; each entry point names a :class:`~srah_ompl.planners.family.Family`
object, see the README's "Planner plugins"). Scenario files, the command line and the API
read the one schema of each family through :func:`resolve`: a planner's parameters are
checked in one place whoever builds it. :func:`settings_markdown` renders it for the docs.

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
import warnings
from collections.abc import Callable, Iterable, Mapping
from importlib.metadata import entry_points
from typing import Any

from srah_ompl.base.settings import Settings
from srah_ompl.planners.dstar_planner import DSTAR
from srah_ompl.planners.family import INFLATION_FACTOR_GONE, Family, PlannerSpec
from srah_ompl.planners.grid_planner import GRID
from srah_ompl.planners.hybrid_planner import HYBRID
from srah_ompl.planners.ompl.settings import OMPL
from srah_ompl.planners.oracle import ORACLE
from srah_ompl.planners.theta_planner import ANYANGLE

__all__ = [
    "PlannerSpec",
    "Family",
    "ENTRY_POINT_GROUP",
    "FAMILIES",
    "PLANNERS",
    "DEFAULT_PLANNER",
    "PARAMS",
    "FAMILY_KEYS",
    "INFLATION_FACTOR_GONE",
    "planner_names",
    "spec",
    "family_of",
    "is_continuous",
    "objective_of",
    "resolve",
    "validate_planner_entry",
    "make_planner",
    "check_budget_applies",
    "choices_of",
    "settings_markdown",
]

#: The entry-point group in which a distribution offers planner families: each entry point
#: (``name = module:attribute``) names a :class:`Family` object.
ENTRY_POINT_GROUP = "srah_ompl.planners"

#: The project's own families, in the order their planners are listed.
BUILTIN_FAMILIES: tuple[Family, ...] = (GRID, DSTAR, OMPL, ANYANGLE, HYBRID, ORACLE)


def _plugin_families(known: Iterable[Family]) -> list[Family]:
    """The families of the installed plugins; a broken or clashing one is left out with a
    warning (the others and the project's own planners still work)."""
    names = {s.name for f in known for s in f.planners}
    families = {f.name for f in known}
    out = []
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            family = ep.load()
        except Exception as exc:  # a plugin's bug must not take the command line down
            warnings.warn(f"planner plugin {ep.name!r} ({ep.value}) not loaded: "
                          f"{type(exc).__name__}: {exc}", stacklevel=2)
            continue
        why = (f"it is a {type(family).__name__}, not a srah_ompl.planners.family.Family"
               if not isinstance(family, Family) else
               f"family {family.name!r} exists already" if family.name in families else
               next((f"planner {s.name!r} exists already" for s in family.planners
                     if s.name in names), None))
        if why:
            warnings.warn(f"planner plugin {ep.name!r} ({ep.value}) not loaded: {why}",
                          stacklevel=2)
            continue
        out.append(family)
        families.add(family.name)
        names.update(s.name for s in family.planners)
    return out


#: Every family, by name: the project's own, then the plugins'.
FAMILIES: dict[str, Family] = {f.name: f for f in BUILTIN_FAMILIES}
FAMILIES.update((f.name, f) for f in _plugin_families(BUILTIN_FAMILIES))

#: Every planner, by name.
PLANNERS: dict[str, PlannerSpec] = {s.name: s for f in FAMILIES.values() for s in f.planners}

#: The planner used when none is named (the API's and the command line's default): the paper's.
DEFAULT_PLANNER = "srah"

#: The keys each family accepts (besides ``name`` and ``label``), from its settings.
FAMILY_KEYS: dict[str, tuple[str, ...]] = {n: f.keys() for n, f in FAMILIES.items()}


def _params() -> dict[str, Callable[[str, Any], Any]]:
    out: dict[str, Callable[[str, Any], Any]] = {}
    for f in FAMILIES.values():
        for key in f.keys():
            out.setdefault(key, lambda k, v, s=f.settings: s.check_key(k, v))
    return out


#: Every planner key and its check (returns the normalised value or raises ValueError).
PARAMS: dict[str, Callable[[str, Any], Any]] = _params()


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


def family_of(name: str) -> Family:
    """The family of the registered planner ``name``."""
    return FAMILIES[spec(name).family]


def is_continuous(name: str) -> bool:
    """Whether the named planner plans in continuous space (OMPL)."""
    return name in PLANNERS and PLANNERS[name].continuous


def objective_of(entry: Mapping[str, Any]) -> str:
    """What a resolved entry's planner minimises: "risk" or "length"."""
    if PLANNERS[entry["name"]].continuous:
        return entry["objective"]
    return "length" if entry.get("risk", "none") == "none" else "risk"


def resolve(entry: Mapping[str, Any]) -> dict[str, Any]:
    """Check a planner entry ({"name": ..., key: value, ...}) and fill in every default.

    Entries of plain values are checked once per process and then looked up
    (:meth:`srah_ompl.planners.family.Family.resolve`).

    Returns the entry with every key of its family set, the fixed settings of the planner
    and its ``label`` (default: the name for grid planners, ``<name>-<objective>`` for OMPL
    planners, with ``-<risk>`` added under a risk model other than phi). Raises ValueError
    naming the key and what is wrong with it.
    """
    if "name" not in entry:
        raise ValueError(f"a planner entry needs a name, one of {', '.join(planner_names())}")
    return family_of(entry["name"]).resolve(entry)


def validate_planner_entry(entry: Mapping[str, Any]) -> dict[str, Any]:
    """The entry as a scenario stores it: the user's keys, checked, with its label."""
    resolved = resolve(entry)
    family = family_of(resolved["name"])
    if family.check_entry is not None:
        family.check_entry(resolved)  # e.g. OMPL's own parameters, now rather than in a trial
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
    return family_of(entry.get("name")).build(**entry)  # resolves the entry: one check


def check_budget_applies(planners: str | Iterable[str], option: str = "budget",
                         where: str | None = None) -> None:
    """ValueError unless a run's budget applies to one of ``planners``: it does to OMPL
    planners only (the clairvoyant bound's budget is a key of its entry). Unknown names are
    left for :func:`spec` to refuse. ``option`` names the argument, ``where`` what was given
    (default: the first planner).

    Examples
    --------
    >>> check_budget_applies("srah", "--budget")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: --budget applies to OMPL planners only (rrtstar, ...), not to 'srah'
    """
    names = [planners] if isinstance(planners, str) else list(planners)
    known = [n for n in names if n in PLANNERS]
    if known and not any(PLANNERS[n].continuous for n in known):
        ompl = ", ".join(n for n, s in PLANNERS.items() if s.continuous)
        raise ValueError(f"{option} applies to OMPL planners only ({ompl}), not to "
                         f"{where or repr(names[0])}")


def choices_of(key: str) -> tuple:
    """The values a choice key accepts, as the first family that has it declares them (for
    the command line's options).

    Examples
    --------
    >>> choices_of("connectivity"), choices_of("motion")
    ((4, 8), ('holonomic', 'dubins', 'reeds-shepp'))
    """
    for f in FAMILIES.values():
        if key in f.keys():
            return tuple(getattr(f.settings.check_of(key), "options"))
    raise KeyError(key)


def _value(v: Any) -> str:
    """A default as a table cell."""
    return _text("unset" if v is None else repr(v) if isinstance(v, str) else str(v))


def _text(text: str) -> str:
    return str(text).replace("|", "\\|")


def _settings_rows(settings: type[Settings]) -> list[str]:
    rows = ["| key | type | unit | accepted | default | meaning |",
            "|---|---|---|---|---|---|"]
    rows += [f"| `{d.key}` | {_text(d.type)} | {d.unit or '-'} | {_text(d.range)} | "
             f"{_value(d.default)} | {_text(d.doc)} |" for d in settings.schema()]
    return rows


def settings_markdown(families: Iterable[Family] | None = None) -> str:
    """The planners and each family's settings as a Markdown page (default: every family
    registered, plugins included).

    Lengths are in map units (metres on a ROS map, cells on grid maps); a planner's own
    defaults override its family's.
    """
    families = list(FAMILIES.values() if families is None else families)
    lines = ["# Planners and their settings", "",
             "Generated from the settings dataclasses declared beside each planner class "
             "(`srah planners --markdown` prints it with the installed plugins' planners). "
             "Lengths are in map units (metres on a ROS map, cells on grid maps); a planner's "
             "own defaults override its family's.", "",
             "| planner | family | minimises | optimal | defaults | what it is |",
             "|---|---|---|---|---|---|"]
    for f in families:
        for s in f.planners:
            own = ", ".join(f"{k} = {_value(v)}" for k, v in s.defaults.items()) or "-"
            lines.append(f"| `{s.name}` | {f.name} | {s.objective} | "
                         f"{'yes' if s.optimal else 'no'} | {own} | {_text(s.doc)} |")
    for f in families:
        doc = (f.settings.__doc__ or "").strip().splitlines()[0]
        lines += ["", f"## Family `{f.name}`: `{f.settings.__name__}`", "", doc, ""]
        lines += _settings_rows(f.settings)
    return "\n".join(lines) + "\n"
