"""Map units: the one place where a planner entry's lengths are turned into cells.

Every length a user gives (API, command line, scenario files) is in map units: metres on a
ROS map, cells on Moving AI and random maps (whose frame is the unit frame). Planners compute
in raster units (cells). The lengths of a planner entry (:data:`LENGTH_KEYS`) are divided by
the map's resolution, and the one inverse length, Nav2's ``cost_scaling_factor`` (1/m), is
multiplied by it, when a planner is built for a map (:func:`entry_in_cells`). Lengths that
come back (J, length, risk, distance travelled, clearance) are multiplied by the resolution.

On a unit frame nothing changes: the entry is returned as it is. Converted values are
rounded to 1e-9 (cells, or per cell), so that 0.15 m on a 0.05 m map is 3 cells exactly,
not 2.9999999999999996.

Examples
--------
>>> from srah_ompl.base.geometry import MapFrame
>>> entry_in_cells({"name": "srah", "robot_radius": 0.2, "cost_scaling_factor": 10.0},
...                MapFrame(0.05))
{'name': 'srah', 'robot_radius': 4.0, 'cost_scaling_factor': 0.5}
>>> unit_name(MapFrame(0.05)), unit_name(MapFrame())
('m', 'cells')
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from srah_ompl.base.geometry import MapFrame

__all__ = ["LENGTH_KEYS", "INVERSE_LENGTH_KEYS", "entry_in_cells", "unit_name"]

_DIGITS = 9

#: Planner keys that are lengths (map units in entries, cells inside planners).
LENGTH_KEYS = ("robot_radius", "inscribed_radius", "inflation_radius", "risk_cell",
               "turning_radius")
#: Planner keys that are inverse lengths (per map unit in entries, per cell inside).
INVERSE_LENGTH_KEYS = ("cost_scaling_factor",)


def unit_name(frame: MapFrame) -> str:
    """The name of a frame's length unit: "cells" for the unit frame, "m" otherwise (ROS
    maps are in metres)."""
    return "cells" if frame.is_unit else "m"


def entry_in_cells(entry: Mapping[str, Any], frame: MapFrame) -> Mapping[str, Any]:
    """A planner entry (map units) with its lengths in cells of ``frame``; the entry itself
    on the unit frame. Values that are not numbers are left for the registry to refuse."""
    if frame.is_unit:
        return entry
    res = frame.resolution
    out = dict(entry)
    for keys, convert in ((LENGTH_KEYS, lambda v: v / res), (INVERSE_LENGTH_KEYS, lambda v: v * res)):
        for key in keys:
            v = out.get(key)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                out[key] = round(convert(v), _DIGITS)
    return out
