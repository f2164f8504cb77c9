"""A planner from another distribution: registered through the entry-point group
``srah_ompl.planners``, it appears in ``srah planners`` (and its settings table), runs in a
scenario with ``srah run`` and plans with ``srah plan``.

The plugin is the README's example ("Planner plugins"), laid out as an installer leaves a
distribution (a ``*.dist-info`` folder with ``entry_points.txt`` beside its module) on a
temporary path given to a fresh interpreter. Its planner is breadth-first search through :func:`grid.bfs`, so the oracle is
the built-in ``bfs``: the same trials give the same rows, the same map the same length.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _readme_block(first_line: str) -> str:
    """The README's code block that starts with ``first_line`` (the plugin as documented)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    start = readme.index(first_line + "\n")
    return readme[start:readme.index("```\n", start)]


PLUGIN = _readme_block("# srah_wave_plugin.py")
ENTRY_POINTS = _readme_block("# the plugin's pyproject.toml")

SCENARIO = """
name = "plugin-run"
trials = 12
[world]
size = 10
density = 0.2
[dynamics]
p_dyn = 0.06
[[planners]]
name = "bfs"
[[planners]]
name = "wave-bfs"
connectivity = 4
"""


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory) -> Path:
    site = tmp_path_factory.mktemp("site")
    (site / "srah_wave_plugin.py").write_text(PLUGIN, encoding="utf-8")
    info = site / "srah_wave_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: srah-wave-plugin\n"
                                   "Version: 0.1\n", encoding="utf-8")
    # pyproject.toml's [project.entry-points."srah_ompl.planners"] table, as an installer
    # writes it into entry_points.txt, and one entry point that cannot load
    table = ENTRY_POINTS.split('[project.entry-points."srah_ompl.planners"]\n', 1)[1]
    (info / "entry_points.txt").write_text(
        "[srah_ompl.planners]\n" + table.replace('"', "")
        + "broken = srah_wave_plugin:MISSING\n", encoding="utf-8")
    return site


def srah(site: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(site)])}
    return subprocess.run([sys.executable, "-m", "srah_ompl", *args], capture_output=True,
                          text=True, timeout=240, env=env, cwd=site)


def test_the_plugin_planner_is_listed_with_its_settings(plugin_path):
    r = srah(plugin_path, "planners", "--markdown")
    assert r.returncode == 0, r.stderr
    assert "| `wave-bfs` | wave | length | yes |" in r.stdout
    assert "## Family `wave`: `WaveSettings`" in r.stdout
    assert "| `connectivity` | int | - | one of 4, 8 | 4 |" in r.stdout
    # the broken entry point is left out with a one-line reason, the rest still works
    assert "planner plugin 'broken' (srah_wave_plugin:MISSING) not loaded" in r.stderr


def test_the_plugin_planner_runs_in_a_scenario_like_its_oracle(plugin_path, tmp_path):
    scenario = tmp_path / "plugin.toml"
    scenario.write_text(SCENARIO, encoding="utf-8")
    r = srah(plugin_path, "run", str(scenario), "--out", str(tmp_path / "out"), "--json",
             "--workers", "1")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    bfs, wave = doc["planners"]["bfs"], doc["planners"]["wave-bfs"]
    assert wave["n"] == 12
    assert {k: wave[k] for k in ("successes", "steps_mean", "replans_mean", "failures")} == \
        {k: bfs[k] for k in ("successes", "steps_mean", "replans_mean", "failures")}


def test_the_plugin_planner_plans_and_refuses_a_bad_setting(plugin_path):
    args = ("plan", "--random", "15,0.2,7", "--start", "0.5,0.5", "--goal", "14.5,14.5",
            "--json")
    ours = srah(plugin_path, *args, "--planner", "bfs")
    r = srah(plugin_path, *args, "--planner", "wave-bfs")
    assert r.returncode == 0 and ours.returncode == 0, r.stderr
    assert json.loads(r.stdout)["length"] == json.loads(ours.stdout)["length"]
    bad = srah(plugin_path, *args, "--planner", "wave-bfs", "--risk", "phi")
    assert bad.returncode == 2
    assert "unknown key 'risk' for planner 'wave-bfs'" in bad.stderr
