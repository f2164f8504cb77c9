"""Upper bounds on every count, size and depth the package accepts, and their checks.

Each bound is checked before anything of that size is allocated, so a hostile or mistyped
input ends in a one-line error instead of exhausting memory or running for days. The README's
"Bad input" table lists them.

Examples
--------
>>> check_count("trials x replications", 10**12, MAX_TOTAL_TRIALS, "stored rows")
Traceback (most recent call last):
...
ValueError: trials x replications = 1000000000000 is too many: at most 10,000,000 (stored rows)
>>> check_nesting({"a": [[1]]}, "x.toml")
>>> print(shown("a" * 100, 10))
'aaaaaaaa…
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "MAX_TRIALS", "MAX_TOTAL_TRIALS", "MAX_REPLICATIONS", "MAX_SWEEP_POINTS", "MAX_PLANNERS",
    "MAX_CLUSTER_WORKERS", "MAX_MAP_SIDE", "MAX_MAP_PIXELS", "MAX_TEXT_BYTES",
    "MAX_DATA_BYTES", "MAX_NESTING", "MAX_HEADER_DIGITS", "MAX_SEED", "check_count", "check_nesting",
    "check_pixels", "shown", "as_real",
]

#: Trials per planner and sweep point. Each trial is one row of about 0.5 to 2 KB in
#: results.sqlite (its path and events as JSON).
MAX_TRIALS = 10_000_000
#: Stored rows of one run: trials x replications x sweep points x planners. The run keeps a
#: set of the stored trials (about 200 bytes each) in memory: 2 GB at this bound.
MAX_TOTAL_TRIALS = 10_000_000
#: Replication streams of a scenario.
MAX_REPLICATIONS = 100_000
#: Points of a sweep (the product of the lengths of its lists), counted before expanding it.
MAX_SWEEP_POINTS = 10_000
#: Planner entries of a scenario.
MAX_PLANNERS = 1_000
#: Workers of ``--cluster local:K`` (each one a process of about 150 MB).
MAX_CLUSTER_WORKERS = 256
#: The side of a random map; an N x N map takes about N^2 x 50 bytes while planning.
MAX_MAP_SIDE = 20_000
#: Pixels (cells) of a map file, as its header declares them (Moving AI, PGM, PNG).
MAX_MAP_PIXELS = MAX_MAP_SIDE**2
#: Bytes of a scenario (TOML) or a map's YAML file.
MAX_TEXT_BYTES = 1 << 20
#: Bytes of a map file, an image or a ``.scen`` file (a 16-bit PGM of MAX_MAP_PIXELS).
MAX_DATA_BYTES = 2 * MAX_MAP_PIXELS + (1 << 16)
#: Nesting depth of lists and tables in a scenario, a map YAML or a stored JSON value.
MAX_NESTING = 32
#: The largest seed: trial seeds are stored as SQLite INTEGERs (signed 64-bit).
MAX_SEED = 2**63 - 1
#: Digits of a number in a file header (PGM width, height, maxval and P2 samples).
MAX_HEADER_DIGITS = 12


def check_count(what: str, value: int, bound: int, why: str) -> None:
    """Raise ValueError ``"WHAT = V is too many: at most BOUND (WHY)"`` when value > bound."""
    if value > bound:
        raise ValueError(f"{what} = {value} is too many: at most {bound:,} ({why})")


def check_pixels(width: int, height: int, where: str) -> None:
    """Raise ValueError naming ``where`` when a declared width x height exceeds
    MAX_MAP_PIXELS (or is not positive)."""
    if width < 1 or height < 1:
        raise ValueError(f"{where}: map size {width} x {height} is empty")
    if width * height > MAX_MAP_PIXELS:
        raise ValueError(
            f"{where}: map size {shown(width, 20)} x {shown(height, 20)} is too large: at most "
            f"{MAX_MAP_PIXELS:,} pixels ({MAX_MAP_SIDE:,} x {MAX_MAP_SIDE:,}; a cell takes "
            "about 50 bytes while planning)")


def nesting(obj: Any) -> int:
    """The nesting depth of lists, tuples and dicts in ``obj`` (0 for a scalar), without
    recursion, stopping once it exceeds MAX_NESTING."""
    deepest, stack = 0, [(obj, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children = item.values()
        elif isinstance(item, (list, tuple)):
            children = item
        else:
            continue
        deepest = max(deepest, depth + 1)
        if deepest > MAX_NESTING:
            break
        stack.extend((child, depth + 1) for child in children)
    return deepest


def check_nesting(obj: Any, where: str) -> None:
    """Raise ValueError naming ``where`` when ``obj`` nests deeper than MAX_NESTING."""
    if nesting(obj) > MAX_NESTING:
        raise ValueError(f"{where}: lists or tables nested more than {MAX_NESTING} deep")


def shown(value: Any, width: int = 60) -> str:
    """``repr(value)`` cut to ``width`` characters, for messages about untrusted values."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 200:
        return f"a number of about {int(value.bit_length() * 0.30103) + 1} digits"
    text = repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def as_real(value: Any) -> float | None:
    """``value`` as a float when it is a real number: an int, a float or a NumPy integer or
    floating scalar (not a bool); an int beyond the float range becomes +-inf. None for
    anything else.

    Examples
    --------
    >>> as_real(np.float32(0.5)), as_real(10**400), as_real(True), as_real("1")
    (0.5, inf, None, None)
    """
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (int, np.integer)):
        try:
            return float(value)
        except OverflowError:
            return math.inf if value > 0 else -math.inf
    if isinstance(value, (float, np.floating)):
        return float(value)
    return None
