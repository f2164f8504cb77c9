"""Shared test helpers."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings
from scipy.ndimage import label

from srah_ompl.scenario import parse_scenario

# The same examples on every run and machine: a failure is reproducible, CI never flakes.
settings.register_profile("deterministic", derandomize=True, deadline=None)
settings.load_profile("deterministic")


def path_exists(blocked: np.ndarray, start, goal) -> bool:
    """4-connected reachability by connected-component labelling (an independent oracle)."""
    labels, _ = label(~blocked)
    return labels[start] != 0 and labels[start] == labels[goal]


def small_scenario(**overrides):
    doc = {
        "name": "small", "trials": 12, "seed": 3, "t_max": 300,
        "world": {"size": 10, "density": 0.2},
        "dynamics": {"p_dyn": 0.06},
        "planners": [{"name": "bfs"}, {"name": "srah"}, {"name": "greedy-walk"}],
    }
    doc.update(overrides)
    return parse_scenario(doc, "small.toml")


@pytest.fixture
def scenario():
    return small_scenario()
