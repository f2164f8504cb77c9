"""Poses along a path: spacing, every vertex kept, tangent yaws, arcs kept as arcs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from srah_ompl.base.poses import curvatures, poses_along, wrap_angle

coords = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
polylines = st.lists(st.tuples(coords, coords), min_size=1, max_size=12).map(np.array)


def _arc_lengths(poses):
    return np.hypot(*np.diff(poses[:, :2], axis=0).T)


@given(polylines, st.floats(0.05, 20.0))
def test_spacing_bounds_every_step_and_keeps_every_vertex(points, spacing):
    poses = poses_along(points, spacing)
    assert poses.shape[1] == 3 and len(poses) >= len(points)
    assert (_arc_lengths(poses) <= spacing + 1e-9).all()
    k = 0  # every vertex appears, in order
    for p in points:
        while k < len(poses) and not np.allclose(poses[k, :2], p, atol=1e-12):
            k += 1
        assert k < len(poses), "a vertex was lost"
    assert (np.abs(poses[:, 2]) <= math.pi + 1e-12).all()


@given(polylines)
def test_yaw_is_the_tangent_of_the_segment_ahead(points):
    poses = poses_along(points, None, goal_yaw=0.25)
    assert len(poses) == len(points)
    for i in range(len(points) - 1):
        d = points[i + 1] - points[i]
        if np.hypot(*d) > 0:
            assert abs(wrap_angle(poses[i, 2] - math.atan2(d[1], d[0]))) <= 1e-12
    assert poses[-1, 2] == pytest.approx(0.25)


def test_start_and_goal_yaw_only_on_the_end_poses():
    poses = poses_along(np.array([[0.0, 0.0], [2.0, 0.0]]), 0.5, start_yaw=1.0)
    assert poses[0, 2] == 1.0 and (poses[1:, 2] == 0.0).all() and len(poses) == 5


def test_poses_on_a_circle_are_interpolated_on_the_circle():
    r, theta = 2.0, np.linspace(0, math.pi, 4)  # a left half circle around (0, r)
    poses = np.column_stack([r * np.sin(theta), r - r * np.cos(theta), theta])
    dense = poses_along(poses, 0.1)
    assert np.allclose(np.hypot(dense[:, 0], dense[:, 1] - r), r)  # on the circle
    assert np.allclose(wrap_angle(np.arctan2(dense[:, 1] - r, dense[:, 0]) + math.pi / 2),
                       wrap_angle(dense[:, 2]))  # tangent headings
    assert np.allclose(curvatures(dense), 1 / r)
    # arc length, not chord length, between poses
    steps = 2 * r * np.arcsin(_arc_lengths(dense) / (2 * r))
    assert steps.max() <= 0.1 + 1e-9 and steps.sum() == pytest.approx(math.pi * r)


def test_reversing_on_an_arc_keeps_the_heading_of_the_car():
    # backwards along a right-hand quarter circle: heading 0 at (0, 0), ends at heading pi/2
    r = 1.0
    a = np.array([0.0, 0.0, 0.0])
    b = np.array([-r, r, -math.pi / 2])  # reversing while steering: heading turns to -pi/2
    dense = poses_along(np.vstack([a, b]), 0.05)
    assert np.allclose(np.hypot(dense[:, 0], dense[:, 1] - r), r)
    assert np.allclose(curvatures(dense), 1 / r)


def test_poses_without_a_matching_arc_turn_along_the_chord():
    dense = poses_along(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]]), 0.25)
    assert np.allclose(dense[:, 1], 0.0) and np.allclose(dense[:, 2], [0, 0.25, 0.5, 0.75, 1])


@pytest.mark.parametrize("args, message", [
    ((np.zeros((2, 4)),), "path must be an (n, 2) or (n, 3)"),
    ((np.array([[0.0, np.nan]]),), "finite"),
    ((np.zeros((2, 2)), 0.0), "spacing must be a finite number > 0"),
    ((np.zeros((2, 2)), None, math.inf), "start_yaw"),
])
def test_bad_arguments_are_named(args, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        poses_along(*args)


def test_single_point_and_repeated_points():
    assert poses_along(np.array([[1.0, 2.0]]), 0.5, goal_yaw=0.5).tolist() == [[1.0, 2.0, 0.5]]
    poses = poses_along(np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0]]))
    assert np.allclose(poses[:, 2], math.pi / 2)


# ---------------------------------------------------------------- start and goal poses


def test_plan_takes_start_and_goal_poses_and_keeps_points_as_they_were():
    from srah_ompl.api import plan
    from srah_ompl.worlds.world import random_world

    w = random_world(15, 0.2, 3)
    plain = plan(w, planner="srah")
    posed = plan(w, start=(0.5, 0.5, -1.0), goal=(14.5, 14.5, 2.0), planner="srah", spacing=0.5)
    np.testing.assert_array_equal(plain.path, posed.path)
    assert posed.poses[0].tolist() == [0.5, 0.5, -1.0]
    assert posed.poses[-1].tolist() == [14.5, 14.5, 2.0]
    assert (np.hypot(*np.diff(posed.poses[:, :2], axis=0).T) <= 0.5 + 1e-12).all()
    assert plain.poses[0, 2] == pytest.approx(math.atan2(*(plain.path[1] - plain.path[0])[::-1]))
    doc = posed.to_json()
    assert doc["frame_id"] == "map" and set(doc["poses"][0]) == {"x", "y", "yaw"}


def test_world_poses_are_checked():
    from srah_ompl.worlds.world import World

    with pytest.raises(ValueError, match="start must be a finite pose"):
        World(np.zeros((3, 3), bool), (0.5, 0.5, math.nan), (2.5, 2.5))
    with pytest.raises(ValueError, match="goal_yaw_tolerance must be"):
        World(np.zeros((3, 3), bool), (0.5, 0.5), (2.5, 2.5), goal_yaw_tolerance=-1)
    w = World(np.zeros((3, 3), bool), (0.5, 0.5), (2.5, 2.5, 1.0), goal_yaw_tolerance=0.2)
    assert (w.goal_region.yaw, w.goal_region.yaw_tolerance) == (1.0, 0.2)


def test_scenario_start_pose_and_tolerance():
    from srah_ompl.experiments.runner import world_for
    from srah_ompl.experiments.scenario import ScenarioError, parse_scenario

    doc = {"name": "posed", "trials": 1, "seed": 1,
           "world": {"size": 10, "density": 0.1, "start": [0.5, 0.5, 1.5],
                     "goal": [9.5, 9.5, 0.0], "goal_yaw_tolerance": 0.3},
           "planners": [{"name": "srah"}]}
    point = parse_scenario(doc, "posed.toml").points[0]
    w = world_for(point.world, 1)
    assert (w.start, w.start_yaw, w.goal_yaw, w.goal_yaw_tolerance) == ((0.5, 0.5), 1.5, 0.0, 0.3)
    assert point.spec(1)["world"]["start_yaw"] == 1.5
    plain = parse_scenario({**doc, "world": {"size": 10}}, "plain.toml").points[0]
    assert "start_yaw" not in plain.spec(1)["world"]  # older results keep their keys
    with pytest.raises(ScenarioError, match="pose"):
        parse_scenario({**doc, "world": {"size": 10, "start": [0.5, 0.5, "x"]}}, "bad.toml")
