"""The planning node's parameters: name, type, default, range and meaning, and their check.

Pure Python (no ROS import): :mod:`srah_ompl.ros.node` declares each :data:`SETTINGS` entry
as a ROS parameter with a descriptor, and every change, at start-up or at run time, goes
through :func:`check`, which applies the planner registry's own checks
(:func:`srah_ompl.planners.registry.resolve`). Lengths are in metres (the map frame's unit).

Examples
--------
>>> s = defaults()
>>> plan_arguments(s)
{'planner': 'srah', 'robot_radius': 0.0}
>>> check({**s, "planner": "rrtstar", "budget": "0.5s", "simplify": True})["simplify"]
True
>>> check({**s, "budget": "2000"})
Traceback (most recent call last):
...
ValueError: budget: unknown key 'budget' for planner 'srah'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from srah_ompl.base.settings import SettingDoc
from srah_ompl.planners.registry import (
    BUILTIN_FAMILIES,
    DEFAULT_PLANNER,
    FAMILIES,
    FAMILY_KEYS,
    PARAMS,
    choices_of,
    planner_names,
    resolve,
    spec,
)

__all__ = ["Setting", "SETTINGS", "UNKNOWN_READINGS", "defaults", "check", "plan_arguments",
           "node_planners", "parameters_markdown", "write_parameters_table"]

#: How the node reads unknown cells (-1, and values between free and occupied).
UNKNOWN_READINGS = ("blocked", "free")
#: The largest length a parameter may take, in metres.
MAX_LENGTH = 1000.0


def node_planners() -> tuple[str, ...]:
    """The planners the node offers: every registered one that plans for a robot on a map
    (not the clairvoyant bound, which needs the future)."""
    return tuple(n for n in planner_names() if spec(n).family != "oracle")


@dataclass(frozen=True)
class Setting:
    """One node parameter. Its ROS type is that of ``default`` (str, float, int, bool);
    ``choices`` lists a string's allowed values, ``low``/``high``/``step`` a number's range
    (step 0: any value in it)."""

    name: str
    default: Any
    description: str
    choices: tuple[str, ...] = ()
    low: float | None = None
    high: float | None = None
    step: float = 0

    @property
    def ros_type(self) -> str:
        """The ROS parameter type, lower case without the prefix: string, double, integer,
        bool."""
        return _ROS_TYPES[type(self.default)]

    def constraints(self) -> str:
        """The allowed values in words (the descriptor's ``additional_constraints``)."""
        if self.choices:
            return "one of: " + ", ".join(repr(c) for c in self.choices)
        if self.low is not None:
            step = f" in steps of {self.step:g}" if self.step else ""
            return f"from {self.low:g} to {self.high:g}{step}"
        return ""


_ROS_TYPES = {str: "string", float: "double", int: "integer", bool: "bool"}


def _planner_doc(key: str) -> SettingDoc:
    """The schema row of planner setting ``key``, as the first family that has it declares it."""
    return next(d for f in FAMILIES.values() for d in f.settings.schema() if d.key == key)


def _planner_setting(key: str, default: Any, scope: str, own: bool = False,
                     **range_: Any) -> Setting:
    """A node parameter of the planners' own key, its meaning from their settings schema;
    ``default`` ("" or 0) leaves the planner's own value (``own``: named as that family's
    default), False is the planners' False."""
    doc = _planner_doc(key)
    text = f"{scope}: {doc.doc}" if scope else doc.doc
    if default is False:
        return Setting(key, default, text, **range_)
    unset = f"{'empty' if default == '' else default}: the planner's own" + \
        (f" ({doc.default})" if own else "")
    return Setting(key, default, f"{text}; {unset}", **range_)


_CONNECTIVITY = choices_of("connectivity")

SETTINGS: tuple[Setting, ...] = (
    Setting("planner", DEFAULT_PLANNER, "the planner (grid planners plan on the map's cells, "
            "OMPL planners in continuous space)", choices=node_planners()),
    Setting("robot_radius", 0.0, "radius of the disc robot in metres (0: a point robot); "
            "every pose of a path keeps this distance from occupied cells and the map border",
            low=0.0, high=MAX_LENGTH),
    _planner_setting("risk", "", "", choices=("", *choices_of("risk"))),
    _planner_setting("objective", "", "OMPL planners", True,
                     choices=("", *choices_of("objective"))),
    _planner_setting("budget", "", "OMPL planners ('2000' iterations or '0.5s')"),
    _planner_setting("connectivity", 0, "grid planners", True, low=0,
                     high=max(_CONNECTIVITY), step=min(_CONNECTIVITY)),
    _planner_setting("simplify", False, "OMPL planners"),
    Setting("spacing", 0.05, "largest distance in metres between consecutive poses of an "
            "answered path, every vertex kept; 0: the path's vertices only",
            low=0.0, high=MAX_LENGTH),
    Setting("unknown", "blocked", "how unknown cells (-1, and values between free <= 25 and "
            "occupied >= 65) are read", choices=UNKNOWN_READINGS),
)

_BY_NAME = {s.name: s for s in SETTINGS}


def defaults() -> dict[str, Any]:
    """Every setting at its default."""
    return {s.name: s.default for s in SETTINGS}


def _entry(values: dict[str, Any]) -> dict[str, Any]:
    """The registry entry of the settings: only the keys set away from "the planner's own"."""
    entry: dict[str, Any] = {"name": values["planner"]}
    for key in ("risk", "objective", "budget"):
        if values[key] != "":
            entry[key] = values[key]
    if values["connectivity"]:
        entry["connectivity"] = values["connectivity"]
    if values["simplify"]:
        entry["simplify"] = True
    return entry


def check(values: dict[str, Any]) -> dict[str, Any]:
    """The settings if they are valid together, else ValueError naming the parameter.

    Checks each value's type, choices and range, then the planner's keys with the registry's
    checks (a key the planner does not take is refused, not ignored).
    """
    out = dict(values)
    for name, value in out.items():
        s = _BY_NAME.get(name)
        if s is None:
            raise ValueError(f"{name}: not a parameter of this node")
        if type(value) is not type(s.default) and not (isinstance(s.default, float)
                                                       and type(value) is int):
            raise ValueError(f"{name}: must be of type {type(s.default).__name__}, got "
                             f"{value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{name}: must be a finite number, got {value!r}")
        if s.choices and value not in s.choices:
            raise ValueError(f"{name}: must be {s.constraints()}, got {value!r}")
        if s.low is not None and not s.low <= value <= s.high:
            raise ValueError(f"{name}: must be {s.constraints()}, got {value!r}")
        if s.step and value % s.step:
            raise ValueError(f"{name}: must be {s.constraints()}, got {value!r}")
    entry = _entry(out)
    for key in list(entry)[1:]:
        try:
            PARAMS[key](key, entry[key])
        except ValueError as exc:
            raise ValueError(f"{key}: {exc}") from None
    try:
        resolve(entry)  # the keys together, for this planner
    except ValueError as exc:
        msg = str(exc)
        key = next((k for k in list(entry)[1:] if repr(k) in msg or msg.startswith(k)),
                   "planner")
        raise ValueError(f"{key}: {msg}") from None
    return out


def plan_arguments(values: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of :func:`srah_ompl.api.plan` for (checked) settings."""
    entry = _entry(values)
    out: dict[str, Any] = {"planner": entry.pop("name"),
                           "robot_radius": float(values["robot_radius"])}
    family = spec(out["planner"]).family
    for key in ("objective", "budget"):
        if key in entry:
            out[key] = entry.pop(key)
    out.update((k, v) for k, v in entry.items() if k in FAMILY_KEYS[family])
    return out


#: The markers of the parameter table in docs/ros.md.
TABLE_MARKERS = ("<!-- ros-parameters -->", "<!-- /ros-parameters -->")


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")


def parameters_markdown() -> str:
    """The node's parameters as a Markdown table (the one in docs/ros.md): type, default,
    meaning and allowed values, from :data:`SETTINGS`; the planners listed are the built-in
    ones (an installed plugin's planners are offered too)."""
    builtin = {p.name for f in BUILTIN_FAMILIES for p in f.planners}
    rows = ["| parameter | type | default | meaning | allowed |", "|---|---|---|---|---|"]
    for s in SETTINGS:
        if s.name == "planner":
            s = Setting(s.name, s.default, s.description,
                        choices=tuple(c for c in s.choices if c in builtin))
        default = str(s.default).lower() if isinstance(s.default, bool) else s.default
        shown = f'`"{default}"`' if default == "" else f"`{default}`"
        allowed = s.constraints().replace("''", '""') or ("true or false"
                                                           if s.ros_type == "bool" else "-")
        rows.append(f"| `{s.name}` | {s.ros_type} | {shown} | {_cell(s.description)} | "
                    f"{_cell(allowed)} |")
    return "\n".join(rows) + "\n"


def write_parameters_table(path: str | Path) -> bool:
    """Write :func:`parameters_markdown` between the :data:`TABLE_MARKERS` of ``path``;
    True if the file changed."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    start, end = TABLE_MARKERS
    head, rest = text.split(start, 1)
    tail = rest.split(end, 1)[1]
    new = f"{head}{start}\n{parameters_markdown()}{end}{tail}"
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


if __name__ == "__main__":  # python -m srah_ompl.ros.settings docs/ros.md
    import sys

    for name in sys.argv[1:] or ["docs/ros.md"]:
        print(f"{name}: {'rewritten' if write_parameters_table(name) else 'unchanged'}")
