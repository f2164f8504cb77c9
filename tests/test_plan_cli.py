"""`plan()` and `srah plan`: one call for any planner, measured in continuous space."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import grid
from srah_ompl.api import plan
from srah_ompl.worlds.map_input import MapError
from srah_ompl.worlds.movingai import load_movingai_map
from srah_ompl.worlds.world import random_world

SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "maps" / "movingai"


def srah(*args):
    return subprocess.run([sys.executable, "-m", "srah_ompl", *args], capture_output=True,
                          text=True, timeout=120)


def test_grid_plan_is_cell_centres_with_cost_length_and_risk():
    world = random_world(15, 0.2, 7)
    r = plan(world, planner="srah")
    g = grid.astar(world.blocked, world.start_cell, world.goal_cell, weight=1.2, phi=grid.phi(world.blocked))
    assert np.array_equal(r.path, g.cells[:, ::-1] + 0.5)
    assert r.length == pytest.approx(len(g.cells) - 1)
    # along cell centres each move is half in either cell: J = grid cost + (phi_start - phi_goal) / 2
    phi = grid.phi(world.blocked)
    assert r.cost == pytest.approx(g.cost + (phi[world.start_cell] - phi[world.goal_cell]) / 2, abs=1e-9)
    assert r.cost == pytest.approx(r.length + r.risk)


def test_unsolvable_plan_is_a_value():
    blocked = np.zeros((3, 3), bool)
    blocked[1, :] = True
    from srah_ompl.worlds.world import World

    r = plan(World.from_cells(blocked, (0, 0), (2, 2)), planner="bfs")
    assert r.path is None and r.cost is None and r.failure == "no_path"
    assert json.loads(json.dumps(r.to_json(), allow_nan=False))["cost"] is None


def test_srah_plan_json_keys_and_determinism():
    args = ("plan", "--random", "15,0.2,7", "--start", "0.5,0.5", "--goal", "14.5,14.5",
            "--planner", "srah", "--json")
    a, b = srah(*args), srah(*args)
    assert a.returncode == 0, a.stderr
    da, db = json.loads(a.stdout), json.loads(b.stdout)
    assert set(da) == {"path", "cost", "length", "risk", "plan_time_ms", "objective", "failure",
                       "unit", "frame_id", "poses"}
    assert da["path"] == db["path"] and da["cost"] == db["cost"]
    assert da["path"][0] == [0.5, 0.5] and da["path"][-1] == [14.5, 14.5]


def test_srah_plan_plot_writes_a_png(tmp_path):
    out = tmp_path / "p.png"
    r = srah("plan", "--random", "12,0.2,3", "--start", "0.5,0.5", "--goal", "11.5,11.5",
             "--plot", str(out))
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, message", [
    (("--random", "15,0.2", "--start", "0,0", "--goal", "1,1"), "--random must be N,RHO,SEED"),
    (("--random", "15,0.2,1", "--start", "0,0", "--goal", "15.5,1"), "is outside the map"),
    (("--random", "15,0.2,1", "--start", "0.5,0.5", "--goal", "0.7,0.7"),
     "already in the goal region"),
    (("--random", "15,0.2,1", "--start", "1,1", "--goal", "9,9", "--goal-radius", "0"),
     "--goal-radius must be a finite number > 0"),
    (("--random", "15,0.2,1", "--start", "1,1", "--goal", "9,9", "--robot-radius", "nan"),
     "--robot-radius must be a finite number >= 0"),
    (("--random", "15,0.2,1", "--start", "a,b", "--goal", "1,1"), "--start must be X,Y"),
    (("--random", "15,0.2,1", "--start", "0,0", "--goal", "1,1", "--planner", "sarh"),
     "did you mean 'srah'"),
    (("--map", "nowhere.map", "--start", "0,0", "--goal", "1,1"), "nowhere.map: cannot read"),
    (("--start", "0,0", "--goal", "1,1"), "one of the arguments --map --random is required"),
])
def test_srah_plan_usage_errors_exit_2(args, message):
    r = srah("plan", *args)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr


def test_movingai_map_rows_are_flipped_once(tmp_path):
    f = tmp_path / "t.map"
    f.write_bytes(b"type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n@..\r\n.T.\r\n")
    blocked = load_movingai_map(f)
    assert blocked.tolist() == [[False, True, False], [True, False, False]]
    f.write_text("type octile\nheight 3\nwidth 3\nmap\n...\n...\n")
    with pytest.raises(MapError, match="3 map rows announced, 2 found"):
        load_movingai_map(f)
    f.write_text("type octile\nheight 1\nwidth 3\nmap\n.x.\n")
    with pytest.raises(MapError, match=r"t.map:5: unknown terrain character 'x'"):
        load_movingai_map(f)


@pytest.mark.skipif(not SHARED.is_dir(), reason="shared Moving AI maps not available")
def test_berlin_map_loads_with_its_header_size():
    blocked = load_movingai_map(SHARED / "Berlin_1_256.map")
    assert blocked.shape == (256, 256) and 0.1 < blocked.mean() < 0.5


def test_srah_plan_with_ompl_same_seed_and_budget_gives_the_same_path():
    args = ("plan", "--random", "15,0.2,7", "--start", "0.5,0.5", "--goal", "14.5,14.5",
            "--planner", "rrtstar", "--budget", "600", "--seed", "3", "--json")
    a, b = srah(*args), srah(*args)
    assert a.returncode == 0, a.stderr
    assert "leaked" not in a.stderr and a.stderr == ""
    da, db = json.loads(a.stdout), json.loads(b.stdout)
    assert da["path"] == db["path"] and da["cost"] == db["cost"]
    assert da["path"][0] == [0.5, 0.5] and da["path"][-1] == [14.5, 14.5]
    assert da["cost"] >= da["length"] > np.hypot(14, 14) - 1e-9


def test_plan_from_any_point_into_a_goal_disc_repeats_exactly():
    args = ("plan", "--random", "15,0.2,3", "--start", "0.5,0.5", "--goal", "14.5,14.5",
            "--planner", "rrtstar", "--objective", "risk", "--seed", "7", "--goal-radius", "0.4",
            "--json")
    a, b = srah(*args), srah(*args)
    assert a.returncode == 0, a.stderr
    da = json.loads(a.stdout)
    assert da == {**json.loads(b.stdout), "plan_time_ms": da["plan_time_ms"]}
    assert da["path"][0] == [0.5, 0.5]
    assert np.hypot(*(np.array(da["path"][-1]) - 14.5)) <= 0.4 + 1e-9
    world = random_world(15, 0.2, 3)
    r = plan(world, start=(2.7, 0.3), goal=(11.2, 13.9), planner="rrtstar", budget=1500,
             goal_radius=0.3)
    assert r.path[0].tolist() == [2.7, 0.3] and np.hypot(*(r.path[-1] - (11.2, 13.9))) <= 0.3


def test_plan_compares_grid_and_continuous_in_one_call():
    world = random_world(15, 0.2, 7)
    grid_plan = plan(world, planner="astar-risk")
    cont = plan(world, planner="rrtstar", objective="risk", budget=800, seed=1)
    assert cont.path is not None and grid_plan.path is not None
    from srah_ompl.base.raster import path_valid

    assert path_valid(world.blocked, cont.path)
    assert cont.cost == pytest.approx(cont.length + cont.risk)
    assert cont.length < grid_plan.length  # free directions beat 4-connected moves


def test_a_start_in_collision_for_the_disc_is_a_usage_error():
    r = srah("plan", "--random", "15,0.0,1", "--start", "0.2,0.5", "--goal", "14.5,14.5",
             "--planner", "rrtstar", "--robot-radius", "0.3")
    assert r.returncode == 2 and "start (0.2, 0.5) is in collision" in r.stderr
    assert "Traceback" not in r.stderr


def test_scen_runs_an_ompl_planner_and_writes_one_row_per_problem(tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\t4.82842712\n"
                                     "0\tm.map\t4\t3\t0\t2\t3\t0\t4.82842712\n")
    out = tmp_path / "per.csv"
    r = srah("scen", str(tmp_path / "m.scen"), "--planner", "rrtstar", "--budget", "400",
             "--per-problem", str(out), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["n"] == doc["solved"] == 2 and doc["max_abs_error"] is None
    rows = out.read_text().splitlines()
    assert rows[0].startswith("line,start_row,start_col") and len(rows) == 3
    r = srah("scen", str(tmp_path / "m.scen"), "--connectivity", "4")
    assert r.returncode == 0 and "optimal lengths are for 8-connected moves" in r.stdout


def test_negative_map_frame_coordinates_are_values_not_options():
    r = srah("plan", "--random", "15,0.2,1", "--start", "-1.5,-0.5", "--goal", "5.5,5.5")
    assert r.returncode == 2 and "start (-1.5, -0.5) is outside the map" in r.stderr


def test_srah_plan_exits_1_without_a_path_and_0_with_one(tmp_path, capsys):
    from conftest import path_exists

    from srah_ompl.cli import main

    (tmp_path / "wall.map").write_text("type octile\nheight 3\nwidth 3\nmap\n.@.\n.@.\n.@.\n")
    blocked = load_movingai_map(tmp_path / "wall.map")
    assert not path_exists(blocked, (0, 0), (2, 2))  # the oracle: the wall cuts the map
    args = ["plan", "--map", str(tmp_path / "wall.map"), "--start", "0.5,0.5", "--planner", "bfs"]
    assert main([*args, "--goal", "2.5,2.5"]) == 1
    assert "bfs: no path: no path exists" in capsys.readouterr().out
    assert main([*args, "--goal", "2.5,2.5", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["failure"] == "no_path"
    assert main([*args, "--goal", "0.5,2.5"]) == 0
    assert "bfs: cost J" in capsys.readouterr().out
