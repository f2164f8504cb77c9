"""Bad input found by review: each case is refused before any work, in one line that names
the argument, key or file (exit code 2 on the command line, ValueError/TypeError in the API)."""

from __future__ import annotations

import math
import sqlite3

import numpy as np
import pytest

from srah_ompl.api import plan
from srah_ompl.cli import main
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.scenario import MAX_TRIALS, ScenarioError, parse_scenario
from srah_ompl.experiments.store import ResultStore
from srah_ompl.planners.ompl.planners import check_planner_params
from srah_ompl.worlds.world import random_world
from tests.conftest import small_scenario


def one_line_error(capsys, argv) -> str:
    assert main(argv) == 2, argv
    err = capsys.readouterr().err
    assert err.startswith("srah: error: ") and err.count("\n") == 1, err
    return err


BASE = {"name": "s", "trials": 1, "world": {"size": 5}, "planners": [{"name": "bfs"}]}


def doc(**overrides):
    out = {**BASE, **overrides}
    out["world"] = {**BASE["world"], **overrides.get("world", {})}
    return out


@pytest.mark.parametrize("overrides, message", [
    ({"name": "../../x"}, "name must be 1 to 100 letters"),
    ({"name": "/tmp/abs"}, "name must be 1 to 100 letters"),
    ({"name": ".hidden"}, "not starting with a dot"),
    ({"planners": [{"name": "bfs", "label": "x/../../../lab"}]}, "label must be 1 to 100"),
    ({"seed": 2**63 - 1, "trials": 2}, "does not fit in a 64-bit seed"),
    ({"trials": MAX_TRIALS + 1}, "too many: at most 10,000,000"),
    ({"world": {"size": 200_000}}, "size 200000 is too large: at most 20000"),
    ({"dynamics": {"p_dyn": math.nan}}, "p_dyn must be in [0, 1], got nan"),
    ({"world": {"density": math.inf}}, "density must be in [0, 1), got inf"),
    ({"world": {"goal_radius": math.nan}}, "goal_radius must be a finite number > 0"),
    ({"planners": [{"name": "rrtstar", "inflation_factor": 500}]}, "inflation_factor is gone"),
    ({"planners": [{"name": "rrtstar", "planner_params": {"setFoo": 1.0}}]},
     "setFoo: not a parameter setter of OMPL RRTstar; did you mean"),
    ({"planners": [{"name": "rrtstar", "planner_params": {"getRange": 1}}]},
     "did you mean 'setRange'"),
    ({"planners": [{"name": "rrtstar", "planner_params": {"solve": 1}}]}, "valid: "),
    ({"planners": [{"name": "rrtstar", "planner_params": {"setGoalBias": 5.0}}]},
     "setGoalBias (OMPL's goal_bias) must be in [0, 1], got 5.0"),
    ({"planners": [{"name": "rrtconnect", "planner_params": {"setRange": -1}}]},
     "setRange (OMPL's range) must be > 0, got -1"),
    ({"planners": [{"name": "rrtstar", "planner_params": {"setRange": math.nan}}]},
     "must be a finite number, got nan"),
    ({"planners": [{"name": "prmstar", "planner_params": {"setRange": 1.0}}]},
     "takes no planner_params"),
])
def test_bad_scenarios_are_refused_at_parse_time(overrides, message):
    with pytest.raises(ScenarioError) as err:
        parse_scenario(doc(**overrides), "s.toml")
    assert message in str(err.value) and str(err.value).startswith("s.toml: ")


def test_valid_planner_params_pass_and_keep_their_values():
    assert check_planner_params("rrtstar", {"setRange": 1, "setGoalBias": 0.1}) == {
        "setRange": 1.0, "setGoalBias": 0.1}
    assert check_planner_params("informed_rrtstar", {"setTreePruning": True})
    assert check_planner_params("bitstar", {"setPruning": True, "setSamplesPerBatch": 50})
    assert check_planner_params("fmt", {"setNumSamples": 200, "setRadiusMultiplier": 1.2})


def test_random_endpoints_on_a_map_without_two_connected_free_cells(tmp_path):
    (tmp_path / "one.map").write_text("type octile\nheight 3\nwidth 3\nmap\n@@@\n@.@\n@@@\n")
    d = {"name": "s", "world": {"map": "one.map", "endpoints": "random"},
         "planners": [{"name": "bfs"}]}
    with pytest.raises(ScenarioError, match="no two connected free cells"):
        parse_scenario(d, str(tmp_path / "s.toml"))


def test_trials_and_seed_overrides_on_the_command_line(capsys):
    assert "too many" in one_line_error(capsys, ["run", "paper-table1", "--trials", "100000000"])
    assert "--seed" in one_line_error(capsys, ["plan", "--random", "6,0.1,1", "--random-endpoints",
                                                "--seed", str(2**63)])


@pytest.mark.parametrize("argv, message", [
    (["plan", "--random", "6,nan,1", "--random-endpoints"], "--random: RHO"),
    (["plan", "--random", "100000,0.2,0", "--random-endpoints"],
     "--random: N must be an integer in [2, 20000] (an N x N map takes about N^2 x 50 bytes"),
    (["plan", "--random", "6,0.1,9223372036854775808", "--random-endpoints"],
     "--random: SEED must be an integer in [0, 2^63 - 1], got 9223372036854775808"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--budget", "abc"],
     "argument --budget: not a budget: 'abc'"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--planner", "rrtstar", "--budget",
      "abc"], "argument --budget"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--budget", ""], "argument --budget"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--budget", "100"],
     "--budget applies to OMPL planners"),
    (["plan", "--random", "6,0.1,1", "--start", "0.5,0.5", "--goal", "0.5,0.5"],
     "already in the goal region"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--plot", "/nonexistent/d/a.png"],
     "the folder /nonexistent/d does not exist"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--plot", "a.xyz"],
     "unknown file type '.xyz'; use one of"),
    (["run", "paper-table1", "--out", "/proc/srah-x"], "cannot create the results folder"),
    (["run", "paper-table1", "--budget", "100"], "has none"),
    (["export-ompl", ".", "/nonexistent/d/x.log"], "does not exist"),
    (["scen", "missing.scen", "--per-problem", "/nonexistent/d/x.csv"], "--per-problem"),
])
def test_command_line_mistakes(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert message in one_line_error(capsys, argv)


def test_plan_with_a_start_equal_to_the_goal_on_a_map_file(capsys, tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 3\nwidth 3\nmap\n...\n...\n...\n")
    err = one_line_error(capsys, ["plan", "--map", str(tmp_path / "m.map"), "--start", "1.5,1.5",
                                  "--goal", "1.5,1.5"])
    assert "already in the goal region" in err


@pytest.fixture
def results(tmp_path):
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(small_scenario(trials=1, planners=[{"name": "bfs"}]), store, workers=1)
    return tmp_path


def test_show_trial_mistakes(capsys, results):
    d = str(results)
    assert "no point 5 with 'bfs'" in one_line_error(
        capsys, ["show-trial", d, "--planner", "bfs", "--trial", "0", "--point", "5"])
    assert "no planner labelled 'nope'" in one_line_error(
        capsys, ["show-trial", d, "--planner", "nope", "--trial", "0"])
    assert "'.png'" in one_line_error(
        capsys, ["show-trial", d, "--planner", "bfs", "--trial", "0", "--gif", "x.png"])
    assert "cannot write there" in one_line_error(
        capsys, ["show-trial", d, "--planner", "bfs", "--trial", "0", "--out", "/proc/x.png"])


def test_a_stored_label_with_slashes_stays_inside_the_folder(capsys, results):
    db = sqlite3.connect(results / "results.sqlite")
    for table in ("trials", "planners"):
        db.execute(f"UPDATE {table} SET label = 'x/../../../lab'")
    db.commit()
    db.close()
    assert main(["show-trial", str(results), "--planner", "x/../../../lab", "--trial", "0"]) == 0
    written = capsys.readouterr().out.split()[-1]
    assert written.startswith(str(results / "figures" / "trial-small-x_.._.._.._lab-0"))
    assert not list(results.parent.parent.glob("lab*"))


W = random_world(8, 0.0, 1)


@pytest.mark.parametrize("kwargs, kind, message", [
    ({"world": "x"}, TypeError, "world must be a World"),
    ({"world": np.zeros(3), "start": (0.5, 0.5), "goal": (1.5, 1.5)}, ValueError, "2-D"),
    ({"world": np.zeros((4, 4)), "start": "ab", "goal": (1.5, 1.5)}, ValueError, "start must be"),
    ({"world": np.full((4, 4), 0.5), "start": (0.5, 0.5), "goal": (1.5, 1.5)}, ValueError,
     "blocked must hold booleans"),
    ({"world": W, "budget": 0}, ValueError, "budget applies to OMPL planners only"),
    ({"world": W, "planner": "rrtstar", "budget": 0}, ValueError, "budget must be"),
    ({"world": W, "objective": "speed"}, ValueError, "objective must be 'risk' or 'length'"),
    ({"world": W, "risk_weight": -1}, ValueError, "risk_weight must be a finite number >= 0"),
    ({"world": W, "risk_weight": 2.0}, ValueError, "risk_weight applies to OMPL planners only"),
    ({"world": W, "robot_radius": math.nan}, ValueError, "robot_radius"),
    ({"world": W, "seed": "abc"}, TypeError, "seed must be an integer"),
    ({"world": W, "seed": 2**63}, ValueError, "seed must be an integer in [0, 2^63 - 1]"),
    ({"world": W, "seed": -1}, ValueError, "seed must be an integer in [0, 2^63 - 1], got -1"),
    ({"world": W, "simplify": 1}, ValueError, "simplify must be true or false, got 1"),
    ({"world": W, "spacing": 0}, ValueError, "spacing must be a finite number > 0 (map units)"),
    ({"world": W, "planner": 5}, TypeError, "planner must be a planner name"),
])
def test_the_api_names_the_bad_argument(kwargs, kind, message):
    kwargs = dict(kwargs)
    world = kwargs.pop("world")
    with pytest.raises(kind) as err:
        plan(world, **kwargs)
    assert message in str(err.value)
