"""The ROS node's parts that need no ROS: its settings, occupancy grids, poses along a path,
and `srah ros-node` without the ROS wheels."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from srah_ompl.base.poses import poses_along
from srah_ompl.planners.registry import FAMILIES, choices_of, planner_names
from srah_ompl.cli import main
from srah_ompl.ros.convert import grid_map_of, quaternion_of, yaw_of
from srah_ompl.ros.settings import (
    SETTINGS,
    TABLE_MARKERS,
    check,
    defaults,
    node_planners,
    parameters_markdown,
    plan_arguments,
    write_parameters_table,
)


def test_every_setting_has_a_description_and_a_valid_default():
    assert {s.name for s in SETTINGS} == {"planner", "robot_radius", "risk", "objective",
                                          "budget", "connectivity", "simplify", "spacing",
                                          "unknown"}
    assert all(s.description for s in SETTINGS)
    assert check(defaults()) == defaults()


@pytest.mark.parametrize("change, reason", [
    ({"planner": "nope"}, "planner: must be one of"),
    ({"planner": "clairvoyant"}, "planner: must be one of"),
    ({"robot_radius": -0.1}, "robot_radius: must be from 0"),
    ({"robot_radius": math.inf}, "robot_radius: must be a finite number"),
    ({"spacing": "0.1"}, "spacing: must be of type float"),
    ({"connectivity": 6}, "connectivity: must be from 0 to 8 in steps of 4"),
    ({"budget": "2000"}, "budget: unknown key 'budget' for planner 'srah'"),
    ({"planner": "rrtstar", "budget": "fast"}, "budget: not a budget"),
    ({"planner": "rrtstar", "risk": "none"}, "risk: risk must be 'phi' or 'inflation'"),
    ({"planner": "rrtstar", "connectivity": 8}, "connectivity: unknown key"),
    ({"simplify": True}, "simplify: unknown key 'simplify' for planner 'srah'"),
    ({"objective": "length"}, "objective: unknown key 'objective'"),
    ({"unknown": "risky"}, "unknown: must be one of: 'blocked', 'free'"),
])
def test_bad_settings_are_refused_naming_the_parameter(change, reason):
    with pytest.raises(ValueError) as err:
        check({**defaults(), **change})
    assert str(err.value).startswith(reason), str(err.value)


def test_plan_arguments_pass_only_what_is_set():
    s = check({**defaults(), "planner": "rrtstar", "budget": "0.5s", "objective": "length",
               "simplify": True, "robot_radius": 0.2})
    assert plan_arguments(s) == {"planner": "rrtstar", "robot_radius": 0.2, "budget": "0.5s",
                                 "objective": "length", "simplify": True}
    s = check({**defaults(), "planner": "dstar-lite", "connectivity": 8, "risk": "phi"})
    assert plan_arguments(s) == {"planner": "dstar-lite", "robot_radius": 0.0,
                                 "connectivity": 8, "risk": "phi"}
    assert set(node_planners()) == set(planner_names()) - {"clairvoyant"}


def test_the_trinary_reading_of_an_occupancy_grid():
    values = np.array([-1, 0, 25, 26, 64, 65, 100, 101, -5], dtype=np.int16)
    blocked = grid_map_of(values, 9, 1, 0.05, (0.0, 0.0, 0.0)).blocked[0]
    assert blocked.tolist() == [True, False, False, True, True, True, True, True, True]
    free = grid_map_of(values, 9, 1, 0.05, (0.0, 0.0, 0.0), unknown="free").blocked[0]
    assert free.tolist() == [False, False, False, False, False, True, True, False, False]


def test_rows_are_along_y_and_the_frame_is_kept():
    m = grid_map_of([0, 0, 0, 100, 0, 0], 3, 2, 0.1, (-1.0, 2.0, 0.5))
    assert m.blocked.tolist() == [[False, False, False], [True, False, False]]
    assert m.frame.resolution == 0.1 and m.frame.origin == (-1.0, 2.0, 0.5)


@pytest.mark.parametrize("args, field", [
    (([0, 0, 0], 2, 2, 0.1, (0.0, 0.0, 0.0)), "data holds 3 values"),
    (([0] * 4, 2, 2, 0.0, (0.0, 0.0, 0.0)), "info.resolution"),
    (([0] * 4, 2, 2, math.nan, (0.0, 0.0, 0.0)), "info.resolution"),
    (([0] * 4, 2, 2, 0.1, (math.inf, 0.0, 0.0)), "info.origin"),
    (([], 0, 0, 0.1, (0.0, 0.0, 0.0)), "info.width and info.height"),
])
def test_inconsistent_grids_are_refused_naming_the_field(args, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        grid_map_of(*args)


@given(st.floats(-math.pi + 1e-6, math.pi - 1e-6), st.floats(0.1, 10.0))
def test_yaw_of_a_quaternion_round_trips_at_any_scale(yaw, scale):
    q = [scale * v for v in quaternion_of(yaw)]
    assert math.isclose(yaw_of(*q), yaw, abs_tol=1e-9)


def test_yaw_of_a_zero_quaternion_is_nan():
    assert math.isnan(yaw_of(0.0, 0.0, 0.0, 0.0))


points = st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=2,
                  max_size=8)


@given(points, st.floats(0.3, 5.0))
def test_poses_keep_every_vertex_and_are_at_most_spacing_apart(path, spacing):
    pts = np.array(path, dtype=float)
    poses = poses_along(pts, spacing, goal_yaw=0.25)
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert steps.max() <= spacing + 1e-9
    assert math.isclose(steps.sum(), np.hypot(*np.diff(pts, axis=0).T).sum(), abs_tol=1e-9)
    kept = {tuple(p) for p in poses[:, :2].tolist()}
    assert all(tuple(p) in kept for p in pts.tolist())
    assert poses[-1, 2] == 0.25
    for (x, y, yaw), (x2, y2, _) in zip(poses[:-1], poses[1:]):  # heading along the path
        if (x, y) != (x2, y2):
            assert math.isclose(yaw, math.atan2(y2 - y, x2 - x), abs_tol=1e-9)


def test_poses_without_spacing_are_the_vertices():
    poses = poses_along([(0, 0), (3, 4)])
    assert poses[:, :2].tolist() == [[0.0, 0.0], [3.0, 4.0]]
    assert all(math.isclose(yaw, math.atan2(4, 3), rel_tol=1e-15) for yaw in poses[:, 2])


def test_ros_node_without_the_wheels_is_a_one_line_error(monkeypatch, capsys):
    for name in ("rclpy", "nav_msgs", "nav_msgs.msg"):
        monkeypatch.setitem(sys.modules, name, None)  # import fails as when not installed
    assert main(["ros-node", "--ros-args", "-p", "planner:=srah"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "srah ros-node needs the ROS 2 wheels: pip install 'srah-ompl[ros]'" in err


def test_ros_node_help_is_ours(capsys):
    assert main(["ros-node", "--help"]) == 0
    assert "--ros-args -p planner:=srah" in capsys.readouterr().out


def test_the_docs_table_is_the_generated_one():
    text = (Path(__file__).resolve().parents[1] / "docs" / "ros.md").read_text()
    start, end = TABLE_MARKERS
    block = text.split(start, 1)[1].split(end, 1)[0]
    assert block == "\n" + parameters_markdown(), (
        "docs/ros.md's parameter table is stale: python -m srah_ompl.ros.settings docs/ros.md")


def test_the_table_names_every_parameter_with_its_ros_type_and_default():
    rows = {r.split(" | ")[0].strip("| `"): r.split(" | ") for r in
            parameters_markdown().splitlines()[2:]}
    assert list(rows) == [s.name for s in SETTINGS]
    assert [rows[n][1:3] for n in ("planner", "robot_radius", "connectivity", "simplify",
                                   "budget")] == [
        ["string", "`srah`"], ["double", "`0.0`"], ["integer", "`0`"], ["bool", "`false`"],
        ["string", '`""`']]
    assert "'clairvoyant'" not in rows["planner"][4] and "'rrtstar'" in rows["planner"][4]


def test_write_parameters_table_rewrites_only_the_block(tmp_path):
    page = tmp_path / "ros.md"
    start, end = TABLE_MARKERS
    page.write_text(f"# head\n{start}\nold | table\n{end}\ntail\n")
    assert write_parameters_table(page) is True
    assert page.read_text() == f"# head\n{start}\n{parameters_markdown()}{end}\ntail\n"
    assert write_parameters_table(page) is False


def test_the_planner_keys_take_their_choices_and_meaning_from_the_planners_schema():
    by_name = {s.name: s for s in SETTINGS}
    assert by_name["risk"].choices == ("", *choices_of("risk"))
    assert by_name["objective"].choices == ("", *choices_of("objective"))
    assert (by_name["connectivity"].high, by_name["connectivity"].step) == (8, 4)
    for key in ("risk", "objective", "budget", "connectivity", "simplify"):
        docs = {d.doc for f in FAMILIES.values() for d in f.settings.schema() if d.key == key}
        assert any(doc in by_name[key].description for doc in docs), key
