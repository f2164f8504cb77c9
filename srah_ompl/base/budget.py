"""How long a sampling planner may work: an iteration count (repeatable) or seconds."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from srah_ompl.base.limits import shown

__all__ = ["Budget", "MAX_ITERATIONS"]

#: The largest iteration budget: FMT* takes it as its sample count, a C++ unsigned int.
MAX_ITERATIONS = 2**31 - 1


@dataclass(frozen=True)
class Budget:
    """How long a planner may work: ``kind`` is "iterations" or "seconds".

    Examples
    --------
    >>> Budget.parse("2000"), Budget.parse(0.5), str(Budget.parse("2000it"))
    (Budget(kind='iterations', value=2000), Budget(kind='seconds', value=0.5), '2000it')
    """

    kind: str
    value: float

    def __post_init__(self) -> None:
        if self.kind not in ("iterations", "seconds"):
            raise ValueError(f"budget kind must be 'iterations' or 'seconds', got {self.kind!r}")
        if self.kind == "iterations" and isinstance(self.value, int) \
                and not 0 < self.value <= MAX_ITERATIONS:  # before a float of a huge int
            raise ValueError(f"an iteration budget must be in [1, {MAX_ITERATIONS}] (OMPL "
                             f"counts samples in 32 bits), got {shown(self.value)}")
        if not (isinstance(self.value, (int, float)) and math.isfinite(self.value)
                and self.value > 0):
            raise ValueError(f"budget must be a finite number > 0, got {self.value!r}")
        if self.kind == "iterations" and int(self.value) != self.value:
            raise ValueError(f"an iteration budget must be a whole number, got {self.value!r}")
        if self.kind == "iterations" and self.value > MAX_ITERATIONS:
            raise ValueError(f"an iteration budget must be at most {MAX_ITERATIONS} (OMPL "
                             f"counts samples in 32 bits), got {self.value!r}")

    @classmethod
    def parse(cls, spec) -> Budget:
        """A budget from an int (iterations), a float (seconds), "2000", "2000it", "0.5s"."""
        if isinstance(spec, Budget):
            return spec
        if isinstance(spec, (bool, np.bool_)):
            raise ValueError(f"not a budget: {spec!r}")
        if isinstance(spec, (int, np.integer)):  # NumPy scalars as the Python numbers
            return cls("iterations", int(spec))
        if isinstance(spec, (float, np.floating)):
            return cls("seconds", float(spec))
        if isinstance(spec, str):
            m = re.fullmatch(r"\s*(\d+)\s*(it|iter|iterations)?\s*", spec)
            if m:
                return cls("iterations", int(m.group(1)))
            m = re.fullmatch(r"\s*(\d+(?:\.\d*)?|\.\d+)\s*(s|sec|seconds)\s*", spec)
            if m:
                return cls("seconds", float(m.group(1)))
        raise ValueError(f"not a budget: {spec!r} (use e.g. 2000, '2000it' or '0.5s')")

    def __str__(self) -> str:
        return f"{int(self.value)}it" if self.kind == "iterations" else f"{self.value:g}s"
