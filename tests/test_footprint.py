"""The exact disc robot against independent checks: shapely distances, dense sampling, rebuilds."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from ompl import util as ou
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import grid
from srah_ompl.base import raster
from srah_ompl.base.footprint import (
    QUAD_SEGS,
    DiscFootprint,
    GridFootprint,
    centre_blocked,
    free_geometry,
)
from srah_ompl.base.planner import MapView
from srah_ompl.planners.registry import resolve
from srah_ompl.planners.dstar_planner import DStarLitePlanner
from srah_ompl.planners.grid_planner import GridPlanner
from srah_ompl.planners.ompl.space import RasterSpace

ou.setLogLevel(ou.LOG_NONE)

ROS_MAPS = Path(__file__).resolve().parents[2] / "shared" / "data" / "maps" / "ros"
MARGIN = 1e-6


# ------------------------------------------------------------------------------ oracles

def obstacles(blocked: np.ndarray):
    """The union of the blocked closed squares, built independently of the module."""
    rows, cols = np.nonzero(blocked)
    if rows.size == 0:
        return None
    return shapely.union_all(shapely.box(cols, rows, cols + 1, rows + 1))


def border_gap(blocked: np.ndarray, pts) -> float:
    """Least distance from the points to the map border (negative outside)."""
    h, w = blocked.shape
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    return float(np.min([pts[:, 0], w - pts[:, 0], pts[:, 1], h - pts[:, 1]]))


def seg(p, q):
    p, q = tuple(map(float, p)), tuple(map(float, q))
    return shapely.Point(p) if p == q else shapely.LineString([p, q])


def oracle_distance(union, blocked, geom) -> float:
    """Clearance of a point or segment: the distance to the blocked squares and the border."""
    d = math.inf if union is None else float(shapely.distance(union, geom))
    return min(d, border_gap(blocked, shapely.get_coordinates(geom)))


@st.composite
def maps(draw, lo=3, hi=8, max_rho=0.4):
    h = draw(st.integers(lo, hi))
    w = draw(st.integers(lo, hi))
    rho = draw(st.floats(0.0, max_rho))
    seed = draw(st.integers(0, 2**31 - 1))
    return np.random.default_rng(seed).random((h, w)) < rho


def coords(limit: float):
    """Coordinates in [0, limit]: floats, and the awkward ones (grid lines, half cells)."""
    return st.one_of(st.floats(0.0, limit), st.integers(0, int(2 * limit)).map(lambda k: k / 2))


# ------------------------------------------------------------------------------ validity

@settings(max_examples=120, deadline=None)
@given(maps(), st.floats(1e-3, 2.0), st.data())
def test_points_and_segments_match_shapely(blocked, radius, data):
    h, w = blocked.shape
    fp = DiscFootprint(blocked, radius)
    union = obstacles(blocked)
    for _ in range(40):
        p = (data.draw(coords(w)), data.draw(coords(h)))
        q = (data.draw(coords(w)), data.draw(coords(h)))
        if data.draw(st.booleans()):  # also near-tangent segments: end at distance ~ r
            q = (p[0], p[1]) if data.draw(st.booleans()) else (q[0], p[1])
        for geom, got in ((shapely.Point(p), fp.point_valid(*p)),
                          (seg(p, q), fp.segment_valid(p, q))):
            d = oracle_distance(union, blocked, geom)
            if abs(d - radius) > MARGIN:
                assert got == (d > radius), (p, q, d, radius)
    # The batch versions agree with the scalar ones.
    rng = np.random.default_rng(int(blocked.sum()) + h * w)
    a = rng.random((200, 2)) * [w + 1, h + 1] - 0.5
    b = rng.random((200, 2)) * [w + 1, h + 1] - 0.5
    assert (fp.points_valid(a) == [fp.point_valid(*p) for p in a]).all()
    assert (fp.segments_valid(a, b) == [fp.segment_valid(p, q) for p, q in zip(a, b)]).all()


def test_tie_rule_touching_is_valid():
    blocked = np.zeros((6, 6), bool)
    blocked[3, 3] = True
    fp = DiscFootprint(blocked, 0.5)
    assert fp.point_valid(2.5, 3.5)  # exactly 0.5 left of the square
    assert not fp.point_valid(np.nextafter(2.5, 3.0), 3.5)
    assert fp.point_valid(0.5, 0.5) and not fp.point_valid(0.49, 0.5)  # the border too
    assert fp.segment_valid((2.5, 0.5), (2.5, 5.5))  # slides along the square's side
    assert not fp.segment_valid((2.51, 0.5), (2.51, 5.5))
    # Round corner: a disc centred on the square's diagonal at distance exactly 0.5 touches.
    s = 0.5 / math.sqrt(2.0)
    assert not fp.point_valid(3.0 - s + 1e-9, 3.0 - s + 1e-9)
    assert fp.point_valid(3.0 - s - 1e-9, 3.0 - s - 1e-9)
    assert not fp.segment_valid((1.0, 2.2), (4.0, 5.2))  # crosses the rounded corner
    assert not fp.segment_valid((0.6, 3.5), (5.4, 3.5))  # through the square, ends far away


def test_radius_005_removes_only_what_lies_within_it():
    rng = np.random.default_rng(7)
    blocked = np.zeros((10, 10), bool)
    blocked.flat[rng.choice(100, 2, replace=False)] = True  # 2% obstacles
    r = 0.05
    fp = DiscFootprint(blocked, r)
    n = 2000
    xs = (np.arange(n) + 0.5) * (10.0 / n)
    pts = np.stack(np.meshgrid(xs, xs), axis=-1).reshape(-1, 2)
    free_frac = fp.points_valid(pts).mean()
    exact = free_geometry(blocked, r, quad_segs=256).area / 100.0
    assert free_frac == pytest.approx(exact, rel=0.01)
    # Without the border band, the obstacles take only their rounded squares (~2.4%).
    rounded = shapely.union_all([shapely.buffer(shapely.box(c, r_, c + 1, r_ + 1), r, quad_segs=256)
                                 for r_, c in zip(*np.nonzero(blocked))]).intersection(
        shapely.box(0, 0, 10, 10)).area / 100.0
    assert rounded < 0.03
    assert 1.0 - free_frac < rounded + 4 * r * 10 / 100.0 + 0.001  # obstacles + border band


@settings(max_examples=40, deadline=None)
@given(maps(), st.floats(0.05, 1.5), st.integers(0, 10_000))
def test_raster_space_rejects_every_invalid_state_and_motion(blocked, radius, seed):
    h, w = blocked.shape
    space = RasterSpace(blocked, robot_radius=radius)
    si = space.si
    union = obstacles(blocked)
    rng = np.random.default_rng(seed)
    a = rng.random((150, 2)) * [w, h]
    b = a + rng.normal(0.0, 1.5, a.shape)
    b = np.clip(b, 0.0, [w, h])
    for p, q in zip(a, b):
        sp, sq = space.make_state(*p), space.make_state(*q)
        dp = oracle_distance(union, blocked, shapely.Point(p))
        ds = oracle_distance(union, blocked, seg(p, q))
        if abs(dp - radius) > MARGIN:
            assert si.isValid(sp) == (dp > radius)
        if abs(ds - radius) > MARGIN:
            assert si.checkMotion(sp, sq) == (ds > radius)
            assert space.segment_valid(p, q) == (ds > radius)


def test_zero_radius_is_the_raster_rule():
    rng = np.random.default_rng(5)
    blocked = rng.random((7, 8)) < 0.35
    fp = DiscFootprint(blocked, 0.0)
    space = RasterSpace(blocked)
    a = np.vstack([rng.random((300, 2)) * [8, 7], rng.integers(0, 8, (100, 2)).astype(float)])
    b = np.vstack([rng.random((300, 2)) * [8, 7], rng.integers(0, 8, (100, 2)).astype(float)])
    a[:, 1] = np.minimum(a[:, 1], 7)
    b[:, 1] = np.minimum(b[:, 1], 7)
    for p, q in zip(a, b):
        assert fp.segment_valid(p, q) == raster.segment_valid(blocked, p, q)
        assert fp.point_valid(*p) == space.point_valid(*p)  # a pinch vertex: valid point,
        # though its zero-length motion is not (raster rule)
    assert (fp.segments_valid(a, b) == raster.motions_valid(a, b, blocked, 8, 7)).all()


# ------------------------------------------------------------------------------ changes

@settings(max_examples=30, deadline=None)
@given(maps(), st.floats(0.0, 2.0), st.lists(st.tuples(st.integers(0, 7), st.integers(0, 7)),
                                             min_size=1, max_size=8))
def test_incremental_updates_equal_a_rebuild(blocked, radius, flips):
    h, w = blocked.shape
    fp = DiscFootprint(blocked, radius)
    gf = GridFootprint(blocked, radius)
    live = blocked.copy()
    p, q = (w / 3, h / 3), (2 * w / 3, 2 * h / 3)
    fp.connected(p, q)  # fill the cache, which the changes must invalidate
    for r, c in flips:
        r, c = r % h, c % w
        live[r, c] = not live[r, c]
        before = gf.blocked.copy()
        moved = gf.apply_changes(live, [(r, c)])
        assert set(moved) == set(zip(*np.nonzero(before != gf.blocked)))
        fp.apply_changes(live, [(r, c)])
    fresh = DiscFootprint(live, radius)
    assert (fp.flat == fresh.flat).all() and (fp.prefix == fresh.prefix).all()
    assert (gf.blocked == GridFootprint(live, radius).blocked).all()
    assert fp.connected(p, q) == fresh.connected(p, q)
    rng = np.random.default_rng(len(flips))
    a, b = rng.random((100, 2)) * [w, h], rng.random((100, 2)) * [w, h]
    assert (fp.segments_valid(a, b) == fresh.segments_valid(a, b)).all()


# ------------------------------------------------------------------------------ grid planners

@settings(max_examples=60, deadline=None)
@given(maps(), st.one_of(st.floats(0.0, 2.5), st.sampled_from([0.5, 1.0, 1.5, 2.0])))
def test_grid_blocks_exactly_the_cells_whose_centre_is_within_r(blocked, radius):
    h, w = blocked.shape
    plan_map = centre_blocked(blocked, radius)
    if radius == 0:
        assert (plan_map == blocked).all()
        return
    fp = DiscFootprint(blocked, radius)
    union = obstacles(blocked)
    for r in range(h):
        for c in range(w):
            x, y = c + 0.5, r + 0.5
            # The same rule as the disc (same float formula, the tie included) ...
            assert plan_map[r, c] == (not fp.point_valid(x, y))
            # ... and the shapely distance away from ties.
            d = oracle_distance(union, blocked, shapely.Point(x, y))
            if abs(d - radius) > MARGIN:
                assert plan_map[r, c] == (d < radius)


def test_grid_tie_at_exactly_r_is_free():
    blocked = np.zeros((7, 7), bool)
    blocked[3, 3] = True
    m = centre_blocked(blocked, 0.5)
    assert m.sum() == 1  # neighbours' centres are exactly 0.5 away: free
    m = centre_blocked(blocked, 1.5)  # centres 1.5 away on the axes are free
    assert m[3, 1] == False and m[3, 2] and m[1, 3] == False  # noqa: E712
    assert m[0].all() and m[:, 0].all()  # the border: centres 0.5 < 1.5 from it


def test_grid_planners_use_the_disc_cells_and_replan_incrementally():
    rng = np.random.default_rng(3)
    blocked = rng.random((20, 20)) < 0.12
    start, goal = (1, 1), (18, 18)
    blocked[start] = blocked[goal] = False
    radius = 0.6
    for name in ("astar", "srah", "dstar-lite", "dstar-lite-srah"):
        planner = (DStarLitePlanner(name, robot_radius=radius) if name.startswith("dstar")
                   else GridPlanner(name, robot_radius=radius))
        view = MapView(blocked=blocked.copy())
        planner.reset(view.blocked.copy(), 0)
        for step in range(6):
            pm = centre_blocked(view.blocked, radius)
            path = planner.plan(view, (start[1] + 0.5, start[0] + 0.5), goal)
            phi = grid.phi(view.blocked) if name.endswith("srah") or name == "srah" else None
            ref = grid.astar(pm, start, goal, phi=phi) if not (pm[start] or pm[goal]) else None
            if ref is None or ref.cells is None:
                assert path is None
            else:
                assert path is not None
                assert not pm[tuple(path.cells.T)].any()
                if name != "srah":  # w = 1: the optimal cost
                    assert path.cost == pytest.approx(ref.cost)
            # new obstacles on the way, logged as changes
            free = np.argwhere(~view.blocked)
            for r, c in free[rng.choice(len(free), 4, replace=False)]:
                if (r, c) not in (start, goal):
                    view.blocked[r, c] = True
                    view.changes.append((int(r), int(c)))


def test_registry_keys():
    assert resolve({"name": "astar", "robot_radius": 0.5})["robot_radius"] == 0.5
    assert resolve({"name": "dstar-lite"})["robot_radius"] == 0.0
    for bad in (-0.1, math.nan, math.inf, True, "1"):
        with pytest.raises(ValueError, match="robot_radius"):
            resolve({"name": "srah", "robot_radius": bad})
    for name in ("rrtstar", "astar", "dstar-lite"):
        with pytest.raises(ValueError, match="inflation_factor is gone: the disc robot is now "
                                             "exact; remove it"):
            resolve({"name": name, "inflation_factor": 2})
    with pytest.raises(ValueError, match="inflation_factor is gone"):
        RasterSpace(np.zeros((3, 3), bool), robot_radius=0.2, inflation_factor=2)


# ------------------------------------------------------------------------------ connectivity

def sampled_labels(fp: DiscFootprint, h_step: float):
    """Components of a dense sample grid: valid samples joined by valid 8-neighbour segments."""
    ny, nx = int(round(fp.height / h_step)), int(round(fp.width / h_step))
    xs = (np.arange(nx) + 0.5) * h_step
    ys = (np.arange(ny) + 0.5) * h_step
    pts = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)  # index = iy * nx + ix
    ok = fp.points_valid(pts)
    idx = np.arange(ny * nx).reshape(ny, nx)
    src, dst = [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        y0, y1 = max(0, -dy), ny - max(0, dy)
        x0, x1 = max(0, -dx), nx - max(0, dx)
        a = idx[y0:y1, x0:x1].ravel()
        b = idx[y0 + dy:y1 + dy, x0 + dx:x1 + dx].ravel()
        keep = ok[a] & ok[b]
        a, b = a[keep], b[keep]
        good = fp.segments_valid(pts[a], pts[b])
        src.append(a[good])
        dst.append(b[good])
    src, dst = np.concatenate(src), np.concatenate(dst)
    g = coo_matrix((np.ones(len(src)), (src, dst)), shape=(len(pts), len(pts)))
    _, labels = connected_components(g, directed=False)
    return pts, ok, labels


def test_zero_radius_connectivity_is_4_connectivity_of_cells():
    blocked = np.zeros((2, 2), bool)
    blocked[0, 1] = blocked[1, 0] = True  # diagonal contact only
    fp = DiscFootprint(blocked, 0.0)
    assert not fp.connected((0.5, 0.5), (1.5, 1.5))
    assert not fp.segment_valid((0.5, 0.5), (1.5, 1.5))
    assert not fp.connected((1.0, 1.0), (1.5, 1.5))  # the pinch vertex itself is isolated
    assert fp.point_valid(1.0, 1.0) and fp.connected((1.0, 1.0), (1.0, 1.0))
    blocked = np.array([[False, False], [True, False]])
    fp = DiscFootprint(blocked, 0.0)
    assert fp.connected((0.2, 0.2), (1.9, 1.9)) and not fp.connected((0.2, 0.2), (0.5, 1.5))


@settings(max_examples=25, deadline=None)
@given(maps(3, 7, 0.45), st.integers(0, 10_000))
def test_zero_radius_connectivity_matches_dense_sampling(blocked, seed):
    fp = DiscFootprint(blocked, 0.0)
    pts, ok, labels = sampled_labels(fp, 0.25)
    rng = np.random.default_rng(seed)
    good = np.nonzero(ok)[0]
    if len(good) < 2:
        return
    for _ in range(60):
        i, j = rng.choice(good, 2)
        assert fp.connected(pts[i], pts[j]) == (labels[i] == labels[j])


@settings(max_examples=15, deadline=None)
@given(maps(4, 7, 0.3), st.floats(0.1, 1.0), st.integers(0, 10_000))
def test_disc_connectivity_is_sandwiched_by_dense_sampling(blocked, radius, seed):
    """Sampled paths at r are real paths (so connected at r); a path with clearance r + m
    keeps a tube of width m that the samples (spacing h < m / 2) cannot miss."""
    h_step, m = 0.05, 0.15
    fp = DiscFootprint(blocked, radius)
    wide = DiscFootprint(blocked, radius + m)
    pts, ok, labels = sampled_labels(fp, h_step)
    rng = np.random.default_rng(seed)
    good = np.nonzero(ok)[0]
    if len(good) < 2:
        return
    for _ in range(40):
        i, j = rng.choice(good, 2)
        p, q = tuple(pts[i]), tuple(pts[j])
        if labels[i] == labels[j]:
            assert fp.connected(p, q)
        if wide.connected(p, q):
            assert labels[i] == labels[j]
        if not fp.connected(p, q):
            assert labels[i] != labels[j]


def test_disc_connectivity_hand_examples():
    blocked = np.zeros((5, 9), bool)
    blocked[:, 4] = True
    blocked[2, 4] = False  # a one-cell door
    assert DiscFootprint(blocked, 0.49).connected((1.5, 2.5), (7.5, 2.5))
    assert DiscFootprint(blocked, 0.5).connected((1.5, 2.5), (7.5, 2.5))  # exactly fits
    assert not DiscFootprint(blocked, 0.51).connected((1.5, 2.5), (7.5, 2.5))
    fp = DiscFootprint(blocked, 0.51)
    assert fp.connected((1.5, 2.5), (0.6, 0.6)) and not fp.connected((1.5, 2.5), (3.9, 2.5))
    assert QUAD_SEGS >= 32


# ------------------------------------------------------------------------------ ROS maps

def _ros_maps():
    return sorted(ROS_MAPS.glob("*/*.yaml")) if ROS_MAPS.is_dir() else []


@pytest.mark.skipif(not _ros_maps(), reason="shared ROS maps not available")
@pytest.mark.parametrize("path", _ros_maps(), ids=lambda p: p.parent.name)
def test_ompl_plan_with_a_radius_on_ros_maps(path):
    from srah_ompl.planners.ompl.planners import OmplPlanner
    from srah_ompl.worlds.map_files import load_map

    blocked = load_map(path).blocked
    h, w = blocked.shape
    radius = 2.1 if min(h, w) > 50 else 0.3
    fp = DiscFootprint(blocked, radius)
    # Start and goal: valid cell centres in one free component, far apart.
    centres = np.argwhere(~centre_blocked(blocked, radius))
    assert len(centres) > 10
    rng = np.random.default_rng(0)
    start = goal = None
    for _ in range(200):
        a, b = centres[rng.choice(len(centres), 2, replace=False)]
        pa, pb = (a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5)
        if math.dist(pa, pb) > min(h, w, 160) / 4 and fp.connected(pa, pb):
            start, goal = pa, (int(b[0]), int(b[1]))
            break
    assert start is not None
    planner = OmplPlanner("rrtconnect", "length", budget=20_000, robot_radius=radius,
                          hang_guard_s=60.0)
    planner.reset(blocked.copy(), 3)
    path = planner.plan(MapView(blocked=blocked.copy()), start, goal)
    assert path is not None
    pts = path.points
    assert tuple(pts[0]) == start and tuple(pts[-1]) == (goal[1] + 0.5, goal[0] + 0.5)
    union = obstacles(blocked)
    for p in pts:
        assert oracle_distance(union, blocked, shapely.Point(p)) >= radius - 1e-9
    for p, q in zip(pts, pts[1:]):
        assert oracle_distance(union, blocked, seg(p, q)) >= radius - 1e-9
