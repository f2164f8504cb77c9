"""What every OMPL query shares: its outcome, its termination condition, its seed, the
exact cost of the path it returns, OMPL's console kept quiet."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import util as ou

from srah_ompl.base.budget import Budget
from srah_ompl.base.raster import path_length
from srah_ompl.base.risk import RiskField

__all__ = ["PlanOutcome", "termination", "derive_seed", "seed_ompl", "quiet", "path_cost",
           "state_xy"]


def derive_seed(trial_seed: int, plan_index: int = 0) -> int:
    """An OMPL seed in [1, 2^31 - 1] from a trial's seed and a plan's index (splitmix64)."""
    z = (int(trial_seed) * 0x9E3779B97F4A7C15 + int(plan_index) + 0x632BE59BD9B4E019) % 2**64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) % 2**64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) % 2**64
    z ^= z >> 31
    return 1 + z % (2**31 - 2)


def quiet(thunk):
    """``thunk()`` with OMPL's console messages off."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        return thunk()
    finally:
        ou.setLogLevel(level)


def seed_ompl(seed: int) -> None:
    """Seed OMPL's random numbers for the planners constructed next (``ou.RNG.setSeed``).

    Each planner and sampler draws the seed of its own generator when it is made, so a
    planner made after this call repeats exactly, even when OMPL has drawn random numbers
    before in the same process. OMPL then logs "Random number generation already started"
    (a warning about generators made before the call); it is silenced for this call only.
    ``seed`` must be in [1, 2^32 - 1] (OMPL ignores 0): pass one from :func:`derive_seed`.
    """
    if not 1 <= int(seed) < 2**32:
        raise ValueError(f"an OMPL seed must be in [1, 2^32 - 1], got {seed!r}")
    quiet(lambda: ou.RNG.setSeed(int(seed)))


class _Termination:
    """A termination condition: a count of evaluations, a deadline, or both."""

    def __init__(self, limit: int | None, seconds: float | None) -> None:
        self.calls = 0
        self._limit = limit if limit is not None else math.inf
        self._deadline = time.perf_counter() + seconds if seconds is not None else math.inf

    def __call__(self) -> bool:
        self.calls += 1
        return self.calls > self._limit or time.perf_counter() >= self._deadline

    def ptc(self) -> ob.PlannerTerminationCondition:
        return ob.PlannerTerminationCondition(self)


def termination(budget: Budget, hang_guard_s: float, *, counted: bool = True) -> _Termination:
    """The termination condition of ``budget`` (capped by ``hang_guard_s`` seconds)."""
    if budget.kind == "seconds":
        return _Termination(None, min(budget.value, hang_guard_s))
    return _Termination(int(budget.value) if counted else None, hang_guard_s)


def state_xy(state) -> tuple[float, float]:
    return float(state[0]), float(state[1])


@dataclass
class PlanOutcome:
    """One query's result: waypoints (or None), exact cost (inf without a path), iterations
    used (termination-condition evaluations; PRM*: roadmap vertices)."""

    points: np.ndarray | None
    cost: float
    iterations: int


def path_cost(points: np.ndarray, objective: str, field: RiskField) -> float:
    """The exact cost of a polyline under ``objective``: J over ``field``, or its length."""
    return field.path_cost(points) if objective == "risk" else path_length(points)
