"""Shared test helpers."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings
from scipy.ndimage import label

from srah_ompl.experiments.scenario import parse_scenario

# The same examples on every run and machine: a failure is reproducible, CI never flakes.
settings.register_profile("deterministic", derandomize=True, deadline=None)
settings.load_profile("deterministic")


ROOT = Path(__file__).resolve().parents[1]


def run_isolated(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter with the project importable, killed after
    ``timeout`` seconds: a hang fails the test instead of stopping the run, and a crash
    (a segfault) cannot take pytest down."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout, env=env)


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


def bench_module(name: str):
    """The module of ``benchmarks/<name>.py``, imported with the benchmarks folder on the path."""
    import importlib.util
    import sys
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "benchmarks"
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    spec = importlib.util.spec_from_file_location(name, folder / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def committed_run(bench) -> tuple[dict, str]:
    """A benchmark module's saved run (``bench.RESULTS``) and the README block it renders
    into (``bench.BLOCK``), whose markers must be there."""
    import json
    from pathlib import Path

    from srah_ompl.analysis.readme import readme_block

    readme = Path(__file__).resolve().parents[1] / "README.md"
    report = json.loads(Path(bench.RESULTS).read_text(encoding="utf-8"))
    found = readme_block(readme.read_text(encoding="utf-8"), bench.BLOCK)
    assert found is not None, f"README.md lacks the <!-- results:{bench.BLOCK} --> markers"
    return report, found


def brute_force_phi(blocked, thresholds=(2, 3), values=(0.8, 2.0), outside_blocked=False,
                    step=1):
    """phi by counting each free cell's blocked neighbours one by one: the 8 cells ``step``
    cells away in each direction (1: the paper's 8-neighbourhood)."""
    h, w = blocked.shape
    out = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                continue
            count = 0
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    if dr == dc == 0:
                        continue
                    rr, cc = r + dr * step, c + dc * step
                    if 0 <= rr < h and 0 <= cc < w:
                        count += bool(blocked[rr, cc])
                    else:
                        count += outside_blocked
            value = 0.0
            for t, v in zip(thresholds, values):
                if count >= t:
                    value = v
            out[r, c] = value
    return out


def dense_segment_integral(field, p, q, n: int = 200_000) -> float:
    """The integral of a risk field's cost density along p -> q by the midpoint rule over
    ``n`` pieces (a dense numerical oracle for the exact segment cost)."""
    t = (np.arange(n) + 0.5) / n
    x = p[0] + t * (q[0] - p[0])
    y = p[1] + t * (q[1] - p[1])
    h, w = field.height, field.width
    r = np.minimum(y.astype(int), h - 1)
    c = np.minimum(x.astype(int), w - 1)
    return float(field.cost[r * w + c].mean() * np.hypot(q[0] - p[0], q[1] - p[1]))
