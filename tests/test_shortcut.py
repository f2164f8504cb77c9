"""Shortcutting never makes a path costlier in J nor invalid, for grid and OMPL paths alike."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import grid
from srah_ompl.api import plan
from srah_ompl.base import raster
from srah_ompl.base.footprint import blocked_geometry
from srah_ompl.base.shortcut import segment_rules, shortcut
from srah_ompl.worlds.world import World, random_world


def _j(blocked, points):
    """J by the interpreted exact integral (not the compiled kernel the shortcut uses)."""
    return raster.path_cost(raster.cost_grid(grid.phi(blocked)), points)


def _disc_path_free(blocked, points, radius):
    """Shapely: the disc swept along the polyline meets no blocked square, inside the map."""
    h, w = blocked.shape
    swept = shapely.LineString(points).buffer(radius, quad_segs=64) if len(points) > 1 else \
        shapely.Point(points[0]).buffer(radius, quad_segs=64)
    inside = shapely.box(0, 0, w, h).contains(swept) if radius > 0 else True
    return inside and not swept.intersection(blocked_geometry(blocked)).area > 1e-12


@settings(max_examples=25)
@given(st.integers(0, 10_000), st.sampled_from([0.0, 0.3]), st.sampled_from([4, 8]))
def test_grid_paths_shortcut_never_costlier_never_in_collision(seed, radius, connectivity):
    w = random_world(15, 0.2, seed)
    if radius and not all(_disc_path_free(w.blocked, [p], radius) for p in (w.start, w.goal)):
        return
    base = plan(w, planner="astar-risk", connectivity=connectivity, robot_radius=radius or None)
    if base.path is None:
        return
    short = plan(w, planner="astar-risk", connectivity=connectivity,
                 robot_radius=radius or None, simplify=True)
    assert len(short.path) <= len(base.path)
    assert _j(w.blocked, short.path) <= _j(w.blocked, base.path) + 1e-9
    assert short.cost == pytest.approx(_j(w.blocked, short.path))
    if radius:
        assert _disc_path_free(w.blocked, short.path, radius)
    else:
        assert raster.path_valid(w.blocked, short.path)
    assert short.path[0].tolist() == base.path[0].tolist()
    assert short.path[-1].tolist() == base.path[-1].tolist()


def test_a_long_staircase_in_open_space_becomes_one_segment():
    w = World(np.zeros((40, 40), bool), (0.5, 0.5), (39.5, 39.5))
    r = plan(w, planner="astar", simplify=True)
    assert r.path.tolist() == [[0.5, 0.5], [39.5, 39.5]]


def test_ompl_paths_are_shortcut_by_the_same_function():
    w = random_world(15, 0.2, 3)
    base = plan(w, planner="rrtstar", budget=600, seed=2)
    short = plan(w, planner="rrtstar", budget=600, seed=2, simplify=True)
    assert short.cost <= base.cost + 1e-9 and raster.path_valid(w.blocked, short.path)
    valid, cost = segment_rules(w.blocked, 0.0, 1.0 + grid.phi(w.blocked))
    again = shortcut(base.path, valid, cost)  # unit frame: raster = map coordinates
    np.testing.assert_array_equal(again, short.path)


def test_shortcut_never_takes_a_costlier_chord():
    # a band of high cost: the straight chord through it costs more than going around
    cost = np.ones((3, 9))
    cost[1, 1:8] = 50.0
    valid, seg_cost = segment_rules(np.zeros((3, 9), bool), 0.0, cost)
    around = np.array([[0.5, 1.5], [0.5, 0.5], [8.5, 0.5], [8.5, 1.5]])
    out = shortcut(around, valid, seg_cost)
    assert raster.path_cost(cost, out) <= raster.path_cost(cost, around)
    assert len(out) == 4  # every chord that skips a corner crosses the band


def test_bad_vertices_are_refused():
    with pytest.raises(ValueError, match="vertices must be an"):
        shortcut(np.zeros(3), lambda a, b: True, lambda a, b: 0.0)
