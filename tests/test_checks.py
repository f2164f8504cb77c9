"""One set of argument checks: the grid functions, the raster geometry, clearance and D* Lite
refuse the same mistakes with the same words (each naming its function and argument)."""

from __future__ import annotations

import re

import numpy as np
import pytest

import grid
from conftest import small_scenario
from grid.dstar_lite import DStarLite
from srah_ompl.base.clearance import segment_clearance
from srah_ompl.base.raster import segment_valid
from srah_ompl.base.settings import Boolean, Choice, Finite, Integer, Positive
from srah_ompl.experiments.scenario import ScenarioError
from srah_ompl.worlds.world import World

FREE = np.zeros((4, 4), bool)


@pytest.mark.parametrize("call", [
    lambda m: grid.astar(m, (0, 0), (1, 1)),
    lambda m: grid.phi(m),
    lambda m: DStarLite(m, (1, 1)),
    lambda m: segment_clearance(m, (0.5, 0.5), (1.5, 1.5), 2.0),
])
def test_a_map_that_is_not_2_d_is_refused_alike(call):
    with pytest.raises(ValueError, match="blocked must be a 2-D array, got shape \\(4,\\)"):
        call(np.zeros(4, bool))


@pytest.mark.parametrize("call", [
    lambda m: DStarLite(m, (1, 1)),
    lambda m: segment_clearance(m, (0.5, 0.5), (1.5, 1.5), 2.0),
])
def test_maps_read_exactly_refuse_float_arrays(call):
    # grid's searches read a float map as truthy where blocked; D* Lite and the clearance
    # take only boolean (or 0/1 integer) maps, through the same check with other kinds.
    assert grid.bfs(FREE.astype(float), (0, 0), (3, 3)).cells is not None
    with pytest.raises(TypeError, match="blocked must be a boolean \\(or integer 0/1\\) array"):
        call(FREE.astype(float))


def test_counts_and_points_use_the_shared_wording():
    with pytest.raises(TypeError, match="probe_cells must be an integer, got '8'"):
        DStarLite(FREE, (1, 1), probe_cells="8")
    with pytest.raises(ValueError, match="probe_after must be >= 0, got -1"):
        DStarLite(FREE, (1, 1), probe_after=-1)
    for fn, call in (("segment_valid", lambda: segment_valid(FREE, (0.5, "a"), (1.5, 1.5))),
                     ("segment_clearance",
                      lambda: segment_clearance(FREE, (0.5, "a"), (1.5, 1.5), 1.0))):
        with pytest.raises(TypeError, match=f"{fn}: p must be an \\(x, y\\) pair of real numbers"):
            call()
    with pytest.raises(ValueError, match="segment_clearance: cap must be finite and >= 0"):
        segment_clearance(FREE, (0.5, 0.5), (1.5, 1.5), -1.0)


@pytest.mark.parametrize("table, key, value, check", [
    ("world", "goal_radius", 0, Positive("map units")),
    ("world", "density", 1.0, Finite(0.0, below=1.0, noun="")),
    ("world", "size", 1, Integer(2)),
    ("dynamics", "p_dyn", 1.5, Finite(0.0, 1.0, noun="")),
    ("dynamics", "neighbourhood", 6, Choice(4, 8, either=True)),
    ("dynamics", "persistent", 1, Boolean()),
    ("dynamics", "obstacle_radius", -1.0, Positive("map units")),
])
def test_scenario_numbers_are_refused_by_the_settings_checks(table, key, value, check):
    with pytest.raises(ValueError) as expected:
        check(key, value)
    with pytest.raises(ScenarioError) as got:
        small_scenario(**{table: {"size": 10, key: value} if table == "world" else {key: value}})
    assert str(got.value).endswith(f"[{table}] {expected.value}")


def test_a_worlds_goal_radius_is_a_length_setting():
    assert World(FREE, (0.5, 0.5), (3.5, 3.5), goal_radius=np.float32(0.5)).goal_radius == 0.5
    for bad in (0, -1.0, float("nan"), True, "1"):
        with pytest.raises(ValueError) as expected:
            Positive()("goal_radius", bad)
        with pytest.raises(ValueError, match=f"^{re.escape(str(expected.value))}$"):
            World(FREE, (0.5, 0.5), (3.5, 3.5), goal_radius=bad)


def test_a_goal_yaw_tolerance_is_refused_alike_by_world_scenario_and_command_line(capsys):
    from srah_ompl.cli import main

    wording = "goal_yaw_tolerance must be an angle in [0, pi] radians, got 4"
    with pytest.raises(ValueError, match=f"^{re.escape(wording)}$"):
        World(FREE, (0.5, 0.5), (3.5, 3.5, 0.0), goal_yaw_tolerance=4)
    with pytest.raises(ScenarioError) as err:
        small_scenario(world={"size": 10, "goal_yaw_tolerance": 4})
    assert str(err.value).endswith(f"[world] {wording}")
    assert main(["plan", "--random", "5,0,1", "--goal-yaw-tolerance", "4"]) == 2
    assert f"--{wording.replace('_', '-')}.0" in capsys.readouterr().err
