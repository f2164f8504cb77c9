"""Risk at the robot's scale and one unit system: phi over a lattice of risk cells on the
robot's configuration map, lengths in map units everywhere, checked against brute force,
scipy's distance transform (Nav2's inflation formula), a dense numerical integral, shapely
and the same world written in cells."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

import grid
from conftest import brute_force_phi, dense_segment_integral
from grid.phi_lattice import phi_lattice
from srah_ompl.api import plan
from srah_ompl.base.footprint import centre_blocked
from srah_ompl.base.geometry import MapFrame
from srah_ompl.base.raster import cell_path_integral
from srah_ompl.planners.registry import resolve
from srah_ompl.base.risk import RiskField, RiskModel, risk_model_of
from srah_ompl.base.units import entry_in_cells
from srah_ompl.experiments.runner import run_chunk
from srah_ompl.experiments.scenario import ScenarioError, parse_scenario
from srah_ompl.worlds.map_files import load_map
from srah_ompl.worlds.world import GridMap, random_world

maps = st.integers(0, 2**32 - 1).map(
    lambda s: np.random.default_rng(s).random((np.random.default_rng(s).integers(3, 14),
                                                np.random.default_rng(s + 1).integers(3, 14))) < 0.3)


@settings(max_examples=60, deadline=None)
@given(maps, st.booleans())
def test_lattice_of_one_cell_is_the_papers_phi(blocked, outside):
    assert np.array_equal(phi_lattice(blocked, 1, outside_blocked=outside),
                          grid.phi(blocked, outside_blocked=outside))


@settings(max_examples=60, deadline=None)
@given(maps, st.integers(1, 5), st.booleans())
def test_lattice_matches_brute_force(blocked, step, outside):
    assert np.array_equal(phi_lattice(blocked, step, outside_blocked=outside),
                          brute_force_phi(blocked, outside_blocked=outside, step=step))


@settings(max_examples=40, deadline=None)
@given(maps)
def test_default_model_is_bit_identical_to_the_papers_phi(blocked):
    """Paper maps: a point robot and one-cell risk cells, through every way of building it."""
    paper = grid.phi(blocked)
    for model in (RiskModel("phi"), risk_model_of(resolve({"name": "srah"})),
                  risk_model_of(resolve({"name": "rrtstar"}))):
        assert model.paper_scale and model.radius == 1
        assert np.array_equal(model.full(blocked), paper)
    inflation = risk_model_of(resolve({"name": "srah", "risk": "inflation"}))
    assert np.array_equal(inflation.full(blocked), grid.inflation_cost.inflation_phi(blocked))


@settings(max_examples=40, deadline=None)
@given(maps, st.sampled_from([0.0, 0.7, 1.5, 2.2]), st.sampled_from([None, 1.0, 2.6, 4.0]),
       st.integers(0, 2**32 - 1), st.booleans())
def test_update_equals_a_full_recompute(blocked, radius, cell, seed, outside):
    model = RiskModel("phi", robot_radius=radius, risk_cell=cell, outside_blocked=outside)
    risk = model.full(blocked)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        cells = [(int(rng.integers(blocked.shape[0])), int(rng.integers(blocked.shape[1])))
                 for _ in range(int(rng.integers(1, 4)))]
        for c in cells:
            blocked[c] = not blocked[c]
        model.update(risk, blocked, cells)
        assert np.array_equal(risk, model.full(blocked))
        assert model.radius >= model.step


def test_phi_lives_where_the_robot_can_be():
    """A 2-cell robot in a room: phi is 0 where it cannot stand, > 0 within a step of its
    configuration obstacles, 0 in the open; the paper's phi is 0 everywhere it can stand."""
    b = np.zeros((40, 40), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    model = RiskModel("phi", robot_radius=2.0)
    assert model.step == 4
    risk = model.full(b)
    config = centre_blocked(b, 2.0)
    assert not risk[config].any()
    assert (grid.phi(b)[~config] == 0).all()
    assert risk[20, 4] > 0 and risk[20, 20] == 0
    assert np.array_equal(risk, phi_lattice(config, 4))


@pytest.mark.parametrize("seed", range(4))
def test_objective_at_the_robots_scale_is_the_exact_integral(seed):
    blocked = random_world(30, 0.08, seed).blocked
    field = RiskField(blocked, 1.5, model=RiskModel("phi", robot_radius=1.2))
    assert field.phi.max() > 0 and not np.array_equal(field.phi, grid.phi(blocked))
    rng = np.random.default_rng(seed)
    for _ in range(5):
        p, q = tuple(rng.uniform(0, 30, 2)), tuple(rng.uniform(0, 30, 2))
        assert field.segment_cost(p, q) == pytest.approx(dense_segment_integral(field, p, q), rel=1e-4)


# ------------------------------------------------------------------ maps in metres

def _write_ros(folder: Path, name: str, blocked: np.ndarray, resolution: float,
               origin=(0.0, 0.0, 0.0)) -> Path:
    """A ROS map_server map (P5 image, row 0 at the bottom of the map)."""
    h, w = blocked.shape
    image = np.where(np.flipud(blocked), 0, 254).astype(np.uint8)
    (folder / f"{name}.pgm").write_bytes(f"P5\n{w} {h}\n255\n".encode() + image.tobytes())
    (folder / f"{name}.yaml").write_text(
        f"image: {name}.pgm\nresolution: {resolution}\norigin: [{origin[0]}, {origin[1]}, "
        f"{origin[2]}]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return folder / f"{name}.yaml"


def _room(h=48, w=64) -> np.ndarray:
    b = np.zeros((h, w), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    b[10:30, 20:24] = True   # a wall
    b[30:44, 40:42] = True   # another
    return b


def _nav2_phi(blocked, res, inscribed, inflation, csf) -> np.ndarray:
    """Nav2's inflation cost (docs.nav2.org, "Inflation Layer Parameters"; the cost decays
    as 252 exp(-cost_scaling_factor (d - inscribed))) from scipy's distance transform, in
    metres, scaled to phi (2 cost / 253 on free cells)."""
    d = ndimage.distance_transform_edt(~blocked) * res
    cost = np.where(d <= inflation, np.floor(252.0 * np.exp(-csf * (d - inscribed))), 0.0)
    cost[d <= inscribed] = 253.0
    return np.where(blocked, 0.0, 2.0 * cost / 253.0)


def test_inflation_in_metres_is_nav2s_formula(tmp_path):
    grid_map = load_map(_write_ros(tmp_path, "room", _room(), 0.05, (-1.0, -2.0, 0.0)))
    entry = {"name": "srah", "risk": "inflation", "robot_radius": 0.2,
             "inflation_radius": 0.55, "cost_scaling_factor": 10.0}
    model = risk_model_of(resolve(entry_in_cells(entry, grid_map.frame)))
    assert model.inflation.inscribed_radius == 4.0  # inscribed = the robot's radius
    expected = _nav2_phi(grid_map.blocked, 0.05, 0.2, 0.55, 10.0)
    assert np.abs(model.full(grid_map.blocked) - expected).max() <= 2.0 / 253 + 1e-12
    assert np.mean(model.full(grid_map.blocked) == expected) > 0.999
    # the same parameters read in cells would inflate 0.55 cells: nothing beyond the robot
    assert not np.array_equal(risk_model_of(resolve(entry)).full(grid_map.blocked), expected)


def test_plan_reports_j_and_risk_under_the_model_in_use(tmp_path):
    grid_map = load_map(_write_ros(tmp_path, "room", _room(), 0.05))
    start, goal = (0.4, 0.4), (2.8, 1.9)
    inf = plan(grid_map, start, goal, planner="srah", risk="inflation", robot_radius=0.2,
               inflation_radius=0.55, cost_scaling_factor=10.0)
    phi = plan(grid_map, start, goal, planner="srah", robot_radius=0.2)
    assert inf.unit == phi.unit == "m"
    assert inf.cost == pytest.approx(inf.length + inf.risk)
    assert not np.array_equal(inf.path, phi.path)
    # the inflation planner's own measure: its risk under inflation, not phi's
    model = risk_model_of(resolve(entry_in_cells(
        {"name": "srah", "risk": "inflation", "robot_radius": 0.2, "inflation_radius": 0.55,
         "cost_scaling_factor": 10.0}, grid_map.frame)))
    cells = np.floor(grid_map.frame.points_to_raster(inf.path)).astype(int)[:, ::-1]
    _, risk = cell_path_integral(cells, model.full(grid_map.blocked))
    assert inf.risk == pytest.approx(risk * 0.05)


def test_srah_keeps_away_from_walls_at_the_robots_scale(tmp_path):
    grid_map = load_map(_write_ros(tmp_path, "room", _room(), 0.05))
    start, goal = (0.4, 0.4), (2.8, 1.9)
    s = plan(grid_map, start, goal, planner="srah", robot_radius=0.2)
    a = plan(grid_map, start, goal, planner="astar", robot_radius=0.2)
    obstacles = _obstacles(grid_map)
    cs = [obstacles.distance(shapely.Point(p)) for p in s.path]
    ca = [obstacles.distance(shapely.Point(p)) for p in a.path]
    assert min(cs) >= 0.2 - 1e-9 and min(ca) >= 0.2 - 1e-9
    assert np.mean(cs) > np.mean(ca) + 0.02
    assert s.risk < a.risk  # both measured by phi at the robot's scale


def _obstacles(grid_map: GridMap):
    rows, cols = np.nonzero(grid_map.blocked)
    f = grid_map.frame
    boxes = [shapely.box(*f.to_map(c, r), *f.to_map(c + 1, r + 1)) for r, c in zip(rows, cols)]
    return shapely.union_all(boxes)


def _scenario(yaml: Path, unit: str, k: float, planners: list[dict]) -> dict:
    """A scenario on ``yaml`` with every length in ``unit`` (k map units per cell)."""
    out = []
    for e in planners:
        e = dict(e)
        for key in ("robot_radius", "risk_cell", "inflation_radius"):
            if key in e:
                e[key] = e[key] * k
        if "cost_scaling_factor" in e:
            e["cost_scaling_factor"] = e["cost_scaling_factor"] / k
        out.append(e)
    doc = {"name": "units", "trials": 3, "seed": 4, "t_max": 400, "length_unit": unit,
           "world": {"map": str(yaml), "start_cell": [5, 5], "goal_cell": [40, 57],
                     "goal_radius": 1.5 * k},
           "dynamics": {"p_dyn": 0.05}, "planners": out}
    return doc


PLANNERS = [
    {"name": "srah", "robot_radius": 2.0},
    {"name": "srah", "label": "srah-inflation", "risk": "inflation", "robot_radius": 2.0,
     "inflation_radius": 8.0, "cost_scaling_factor": 0.5},
    {"name": "bfs", "robot_radius": 2.0, "risk_cell": 3.0},
    {"name": "rrtstar", "robot_radius": 2.0, "budget": 300},
]


def test_a_scenario_in_metres_and_the_same_world_in_cells_give_the_same_trials(tmp_path):
    k = 0.25  # exact in binary, so that the two raster inputs are the same floats
    metres = _write_ros(tmp_path, "m", _room(), k, (-3.0, 2.0, 0.0))
    cells = _write_ros(tmp_path, "c", _room(), 1.0)
    sm = parse_scenario(_scenario(metres, "m", k, PLANNERS), "m.toml")
    sc = parse_scenario(_scenario(cells, "cells", 1.0, PLANNERS), "c.toml")
    frame = MapFrame(k, (-3.0, 2.0, 0.0))
    for em, ec in zip(sm.planners, sc.planners):
        rm = run_chunk("m", sm.points[0], em, [(t, 4 + t) for t in range(3)])
        rc = run_chunk("c", sc.points[0], ec, [(t, 4 + t) for t in range(3)])
        for a, b in zip(rm, rc):
            a, b = dict(a), dict(b)
            for key in ("success", "failure", "steps", "replans", "plans", "events",
                        "replan_steps", "risk_exposure"):
                assert a[key] == b[key], (em["label"], key)
            for key in ("distance", "risk_integral", "min_clearance"):
                assert a[key] == pytest.approx(b[key] * k, rel=1e-9, abs=1e-12), key
            assert np.allclose(np.array(a["path"]), frame.points_to_map(np.array(b["path"])),
                               atol=1e-8)


def test_disc_robot_executed_paths_keep_the_robot_radius(tmp_path):
    yaml = _write_ros(tmp_path, "m", _room(), 0.05)
    doc = _scenario(yaml, "m", 0.05, [{"name": "srah", "robot_radius": 4.0},
                                      {"name": "rrtstar", "robot_radius": 4.0, "budget": 500}])
    doc["dynamics"]["p_dyn"] = 0.0
    sc = parse_scenario(doc, "m.toml")
    obstacles = _obstacles(load_map(yaml))
    for entry in sc.planners:
        for row in run_chunk("m", sc.points[0], entry, [(0, 4)]):
            assert row["success"]
            line = shapely.LineString(row["path"])
            assert obstacles.distance(line) >= 0.2 - 1e-9
            assert row["min_clearance"] >= 0.2 - 1e-9
            if entry["name"] == "srah":  # every point of a grid path is recorded
                assert row["min_clearance"] == pytest.approx(obstacles.distance(line), abs=1e-9)


def test_old_scenario_lengths_on_a_map_in_metres_fail_with_how_to_write_them(tmp_path):
    yaml = _write_ros(tmp_path, "m", _room(), 0.05)
    doc = _scenario(yaml, "m", 1.0, [{"name": "srah", "robot_radius": 4}])
    del doc["length_unit"]
    with pytest.raises(ScenarioError, match=r"robot_radius = 4.0 was read in cells.*"
                       r"write robot_radius = 0\.2 .*length_unit = \"m\""):
        parse_scenario(doc, "old.toml")
    doc["planners"] = [{"name": "srah", "risk": "inflation", "cost_scaling_factor": 0.5}]
    with pytest.raises(ScenarioError, match=r"cost_scaling_factor = 10 "):
        parse_scenario(doc, "old.toml")
    doc["length_unit"] = "cells"
    with pytest.raises(ScenarioError, match="length_unit = 'cells' but lengths on m.yaml are in m"):
        parse_scenario(doc, "old.toml")
    doc["length_unit"] = "m"
    parse_scenario(doc, "new.toml")
    del doc["length_unit"]
    doc["planners"] = [{"name": "srah"}]  # no lengths: the same meaning as before
    parse_scenario(doc, "plain.toml")


def test_trial_lengths_are_in_map_units(tmp_path):
    yaml = _write_ros(tmp_path, "m", _room(), 0.05)
    sc = parse_scenario(_scenario(yaml, "m", 0.05, [{"name": "astar"}]), "m.toml")
    row = run_chunk("m", sc.points[0], sc.planners[0], [(0, 4)])[0]
    path = np.array(row["path"])
    assert row["distance"] == pytest.approx(np.sum(np.hypot(*np.diff(path, axis=0).T)))


# ------------------------------------------------------- unknown space, sampling, endpoints

def test_sampling_bounds_are_the_known_free_box_grown_by_the_robot(tmp_path):
    from srah_ompl.planners.ompl.space import RasterSpace, sampling_bounds

    paper = random_world(15, 0.3, 2).blocked
    assert sampling_bounds(paper, 0.0) == ((0.0, 15.0), (0.0, 15.0))  # bit-identical runs
    b = np.ones((300, 300), bool)  # mostly unknown (blocked)
    b[100:120, 200:230] = False
    space = RasterSpace(b, robot_radius=1.5)
    assert space.bounds == ((198.5, 231.5), (98.5, 121.5))
    lo, hi = space.space.getBounds().low, space.space.getBounds().high
    assert (lo[0], hi[0], lo[1], hi[1]) == (198.5, 231.5, 98.5, 121.5)
    r = plan(GridMap(b), (201.5, 101.5), (228.5, 118.5), planner="rrtstar", budget=500,
             robot_radius=1.0, goal_radius=1.0)
    assert r.path is not None


def test_unknown_is_blocked_or_free_per_map(tmp_path):
    b = _room()
    yaml = _write_ros(tmp_path, "u", b, 0.05)
    img = tmp_path / "u.pgm"
    raw = bytearray(img.read_bytes())
    head = len(raw) - b.size
    pixels = np.frombuffer(bytes(raw[head:]), np.uint8).reshape(b.shape).copy()
    pixels[5:10, 5:10] = 205  # unknown
    img.write_bytes(bytes(raw[:head]) + pixels.tobytes())
    doc = _scenario(yaml, "m", 0.05, [{"name": "srah"}])
    doc["world"]["unknown"] = "free"
    assert parse_scenario(doc, "u.toml").points[0].world.unknown_free
    doc["world"]["unknown"] = "blocked"
    assert not parse_scenario(doc, "u.toml").points[0].world.unknown_free
    doc["world"]["unknown"] = "maybe"
    with pytest.raises(ScenarioError, match=r"\[world\] unknown must be \"blocked\" or \"free\""):
        parse_scenario(doc, "u.toml")
    assert load_map(yaml).blocked.sum() == load_map(yaml, unknown_free=True).blocked.sum() + 25


@pytest.mark.parametrize("seed", range(6))
def test_random_endpoints_are_drawn_where_the_robot_fits(tmp_path, seed, capsys):
    import json

    from srah_ompl.base.footprint import DiscFootprint
    from srah_ompl.cli import main

    yaml = _write_ros(tmp_path, "room", _room(), 0.05, (-1.0, -1.0, 0.0))
    grid_map = load_map(yaml)
    disc = DiscFootprint(grid_map.blocked, 4.0)
    assert main(["plan", "--map", str(yaml), "--random-endpoints", "--robot-radius", "0.2",
                 "--seed", str(seed), "--json"]) == 0
    path = np.array(json.loads(capsys.readouterr().out)["path"])
    for p in (path[0], path[-1]):
        assert disc.point_valid(*grid_map.frame.to_raster(*p))


# ------------------------------------------------------- dynamic trials at the robot's scale

PHYSICAL = {"p_dyn": 0.03, "obstacle_radius": 1.5, "spawn_distance": 8.0, "speed": 2.0}


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 50), st.floats(3.0, 60.0), st.floats(3.0, 44.0),
       st.sampled_from([0.0, 2.0]))
def test_disc_events_are_near_the_robot_never_on_it_and_common(seed, t, x, y, keep_out):
    from srah_ompl.sim.dynamics import Dynamics, spawn_discs

    d = Dynamics(p_dyn=0.2, obstacle_radius=1.5, spawn_distance=8.0)
    b = _room()
    hits = spawn_discs(d, seed, t, b, (x, y), (60.5, 44.5), keep_out)
    assert hits == spawn_discs(d, seed, t, b.copy(), (x, y), (60.5, 44.5), keep_out)
    for r, c in hits:
        assert not b[r, c]
        assert math.hypot(c + 0.5 - x, r + 0.5 - y) <= 8.0 + 1.5 + 1e-9
        assert math.hypot(c + 0.5 - x, r + 0.5 - y) > keep_out  # the robot's disc stays free


def test_paper_dynamics_are_stored_as_before():
    from srah_ompl.sim.dynamics import Dynamics

    assert Dynamics().spec() == {"p_dyn": 0.06, "neighbourhood": 8, "persistent": True,
                                 "goal_exempt": True, "timing": "before"}
    point = parse_scenario({"name": "p", "planners": [{"name": "srah"}]}).points[0]
    assert set(point.spec(0)["dynamics"]) == set(Dynamics().spec())
    assert "robot_radius" not in point.spec(0)["world"]


def test_dynamic_trials_in_metres_and_in_cells_are_the_same(tmp_path):
    k = 0.25
    metres = _write_ros(tmp_path, "m", _room(), k, (-3.0, 2.0, 0.0))
    cells = _write_ros(tmp_path, "c", _room(), 1.0)
    docs = []
    for yaml, unit, scale in ((metres, "m", k), (cells, "cells", 1.0)):
        doc = _scenario(yaml, unit, scale, PLANNERS[:1] + PLANNERS[3:])
        doc["dynamics"] = {key: v if key == "p_dyn" else v * scale for key, v in PHYSICAL.items()}
        docs.append(parse_scenario(doc, f"{unit}.toml"))
    sm, sc = docs
    frame = MapFrame(k, (-3.0, 2.0, 0.0))
    events = 0
    for em, ec in zip(sm.planners, sc.planners):
        rm = run_chunk("m", sm.points[0], em, [(t, 4 + t) for t in range(3)])
        rc = run_chunk("c", sc.points[0], ec, [(t, 4 + t) for t in range(3)])
        for a, b in zip(rm, rc):
            for key in ("success", "failure", "steps", "replans", "events"):
                assert a[key] == b[key], (em["label"], key)
            assert a["distance"] == pytest.approx(b["distance"] * k, rel=1e-9)
            assert np.allclose(np.array(a["path"]), frame.points_to_map(np.array(b["path"])),
                               atol=1e-8)
            events += len(a["events"])
            if a["success"]:  # the disc kept its radius from what was there at the time
                assert a["min_clearance"] >= 2.0 * k - 1e-9
    assert events > 0


def test_physical_speed_is_a_risk_cell_per_step_by_default(tmp_path):
    yaml = _write_ros(tmp_path, "m", _room(), 0.05)
    doc = _scenario(yaml, "m", 0.05, [{"name": "astar", "robot_radius": 4.0}])
    doc["dynamics"] = {"p_dyn": 0.0, "obstacle_radius": 0.1, "spawn_distance": 0.5}
    row = run_chunk("m", parse_scenario(doc, "m.toml").points[0],
                    parse_scenario(doc, "m.toml").planners[0], [(0, 4)])[0]
    path = np.array(row["path"])
    steps = np.abs(np.diff(path, axis=0)).sum(axis=1)  # 4-connected: Manhattan per step
    assert row["success"] and np.allclose(steps[:-1], 0.4)  # the diameter of a 0.2 m robot
    with pytest.raises(ScenarioError, match="obstacle_radius and spawn_distance go together"):
        doc["dynamics"] = {"obstacle_radius": 0.1}
        parse_scenario(doc, "m.toml")


SHARED_MAPS = Path(__file__).resolve().parents[2] / "shared" / "data" / "maps"


@pytest.mark.skipif(not (SHARED_MAPS / "ros").is_dir(), reason="shared ROS maps not available")
def test_ros_dynamic_scenario_describes_the_robot_in_metres(monkeypatch):
    from srah_ompl.experiments.scenario import load_scenario

    monkeypatch.setenv("SRAH_MAP_PATH", str(SHARED_MAPS))
    s = load_scenario("ros-dynamic")
    assert [p.world.robot_radius for p in s.points] == [0.2, 0.2]
    assert all(p.dynamics.physical and p.dynamics.obstacle_radius == 0.15 for p in s.points)
    assert {e["name"] for e in s.planners} >= {"bfs", "astar", "srah", "shut-in", "rrtstar",
                                               "bitstar", "prmstar"}
    assert {e.get("risk") for e in s.planners if e["name"] == "rrtstar"} == {None, "shut-in"}


def test_ros_dynamic_needs_its_maps(monkeypatch):
    from srah_ompl.experiments.scenario import load_scenario

    monkeypatch.delenv("SRAH_MAP_PATH", raising=False)
    with pytest.raises(ScenarioError, match="SRAH_MAP_PATH"):
        load_scenario("ros-dynamic")


def test_plan_names_its_unit_and_takes_a_risk_cell(tmp_path, capsys):
    from srah_ompl.cli import main

    yaml = _write_ros(tmp_path, "room", _room(), 0.05)
    assert main(["plan", "--map", str(yaml), "--start", "0.4,0.4", "--goal", "2.8,1.9",
                 "--robot-radius", "0.2", "--risk-cell", "0.3"]) == 0
    out = capsys.readouterr().out
    assert " m, length " in out and " m, risk " in out
    assert main(["plan", "--map", str(yaml), "--start", "0.4,0.4", "--goal", "2.8,1.9",
                 "--risk-cell", "-1"]) == 2
    assert "--risk-cell must be a finite number > 0" in capsys.readouterr().err


def test_risk_setup_takes_phi_at_the_robots_scale(tmp_path):
    from srah_ompl.planners.ompl.setup import RiskSetup

    grid_map = load_map(_write_ros(tmp_path, "room", _room(), 0.05))
    rs = RiskSetup(grid_map, robot_radius=0.2)
    assert np.array_equal(rs.field.phi, RiskModel("phi", robot_radius=4.0).full(grid_map.blocked))
    assert np.array_equal(RiskSetup(grid_map).field.phi, grid.phi(grid_map.blocked))


def test_results_and_ompl_logs_name_the_unit(tmp_path):
    from srah_ompl.experiments.ompl_log import export_ompl
    from srah_ompl.experiments.runner import run_scenario
    from srah_ompl.experiments.store import ResultStore

    yaml = _write_ros(tmp_path, "m", _room(), 0.05)
    doc = _scenario(yaml, "m", 0.05, [{"name": "astar", "robot_radius": 4.0}])
    doc["trials"] = 1
    scenario = parse_scenario(doc, "m.toml")
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(scenario, store, workers=1)
    log = export_ompl(tmp_path, tmp_path / "out.log")[0].read_text()
    assert "length_unit VARCHAR(128) = m" in log
