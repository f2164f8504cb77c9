"""Planning in the map frame: metres and a ROS origin in, metres out, checked independently
with shapely on the maps written by others (skipped without them) and on a rotated frame."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from srah_ompl import GridMap, MapFrame, World, load_map, plan

ROOT = Path(__file__).resolve().parent.parent
ROS = ROOT.parent / "shared" / "data" / "maps" / "ros"
TB3 = ROS / "turtlebot3_world" / "map.yaml"


def _obstacles(grid_map: GridMap) -> shapely.STRtree:
    """The blocked squares as polygons in the map frame (an STR tree of them)."""
    rows, cols = np.nonzero(grid_map.blocked)
    boxes = []
    for r, c in zip(rows, cols):
        x, y = grid_map.frame.to_map(np.array([c, c + 1, c + 1, c]), np.array([r, r, r + 1, r + 1]))
        boxes.append(shapely.Polygon(np.column_stack([x, y])))
    return shapely.STRtree(boxes)


def _clearance(tree: shapely.STRtree, geom) -> float:
    near = tree.query(geom.buffer(5.0))
    if len(near) == 0:
        return math.inf
    return float(min(shapely.distance(geom, tree.geometries[i]) for i in near))


def _check_path(grid_map: GridMap, path: np.ndarray, radius: float) -> None:
    tree = _obstacles(grid_map)
    (x0, x1), (y0, y1) = grid_map.bounds()
    for p in path:
        assert _clearance(tree, shapely.Point(p)) >= radius - 1e-9
    for p, q in zip(path, path[1:]):
        assert _clearance(tree, shapely.LineString([p, q])) >= radius - 1e-9


@pytest.mark.skipif(not TB3.is_file(), reason="shared ROS maps not available")
@pytest.mark.parametrize("planner", ["rrtstar"])
def test_a_plan_in_metres_on_turtlebot3_keeps_the_disc_free(planner):
    m = load_map(TB3)
    assert m.frame == MapFrame(0.05, (-10.0, -10.0, 0.0))
    extra = {"budget": 3000} if planner == "rrtstar" else {}
    r = plan(m, start=(-1.8, -0.5), goal=(1.5, 0.4), planner=planner, robot_radius=0.1,
             goal_radius=0.1, **extra)
    assert r.path is not None, r.failure
    if planner == "rrtstar":
        assert r.path[0].tolist() == [-1.8, -0.5]  # the start as given, not a round trip
        assert math.dist(r.path[-1], (1.5, 0.4)) <= 0.1 + 1e-9
        _check_path(m, r.path, 0.1)
    assert r.length >= math.dist((-1.8, -0.5), (1.5, 0.4)) - 0.1


def test_a_rotated_frame_maps_points_and_lengths_both_ways():
    blocked = np.zeros((6, 10), bool)
    blocked[2:4, 4] = True
    frame = MapFrame(0.5, (3.0, -1.0, math.pi / 6))
    m = GridMap(blocked, frame)
    start, goal = frame.to_map(0.5, 0.5), frame.to_map(9.5, 5.5)
    r = plan(m, start=start, goal=goal, planner="rrtstar", budget=1500, goal_radius=0.2)
    assert np.allclose(r.path[0], start)
    _check_path(m, r.path, 0.0)
    raster = frame.points_to_raster(r.path)
    assert r.length == pytest.approx(np.hypot(*np.diff(raster, axis=0).T).sum() * 0.5)
    w = World(blocked, start, goal, frame=frame)
    assert w.start_cell == (0, 0) and w.goal_cell == (5, 9)


def test_the_example_plans_with_plain_ompl_in_metres():
    if not TB3.is_file():
        pytest.skip("shared ROS maps not available")
    spec = importlib.util.spec_from_file_location("example", ROOT / "examples" / "own_ompl_planner.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    paths = example.main([str(TB3), "--iterations", "1500"])
    assert set(paths) == {"RRT*", "BIT*"}
    m = load_map(TB3)
    for path in paths.values():
        path = np.asarray(path)
        assert np.allclose(path[0], (-1.8, -0.5), atol=1e-12) and math.dist(path[-1], (1.5, 0.4)) <= 0.1 + 1e-9
        _check_path(m, path, 0.1)
