"""Scenario files: validation with clear errors, sweeps, the bundled paper scenarios."""

import pytest
from conftest import small_scenario

from srah_ompl.experiments.runner import world_for
from srah_ompl.experiments.scenario import (
    ScenarioError,
    bundled_scenarios,
    load_scenario,
    parse_scenario,
)


def test_bundled_paper_scenarios_parse_with_the_papers_settings():
    names = set(bundled_scenarios())
    assert {"paper-table1", "paper-density", "sensitivity", "paper-table1-2000"} <= names
    t1 = load_scenario("paper-table1")
    point = t1.points[0]
    assert (t1.trials, point.world.size, point.world.density, point.dynamics.p_dyn,
            point.t_max) == (200, 15, 0.2, 0.06, 300)
    assert [p["label"] for p in t1.planners] == ["bfs", "srah", "greedy", "greedy-walk"]
    assert load_scenario("paper-table1-2000").trials == 2000
    density = load_scenario("paper-density")
    assert [(p.params["density"], p.params["p_dyn"]) for p in density.points][:2] == [(0.1, 0.0), (0.1, 0.06)]
    assert len(density.points) == 10 and density.trials == 2000
    transient = load_scenario("paper-density-transient")
    assert [p.params["density"] for p in transient.points] == [0.1, 0.15, 0.2, 0.25, 0.3]
    assert all(p.dynamics.p_dyn == 0.06 and not p.dynamics.persistent for p in transient.points)
    assert transient.trials == 2000 and transient.planners == density.planners
    sensitivity = load_scenario("sensitivity")
    assert len(sensitivity.points) == 16 and sensitivity.trials == 2000


def test_a_list_makes_a_sweep_over_the_cartesian_product():
    s = small_scenario(world={"size": [8, 10], "density": 0.1}, dynamics={"p_dyn": [0.0, 0.1, 0.2]})
    assert s.sweep_keys == ("size", "p_dyn")
    assert [tuple(p.params.values()) for p in s.points] == [
        (8, 0.0), (8, 0.1), (8, 0.2), (10, 0.0), (10, 0.1), (10, 0.2)]
    assert s.points[3].world.goal is None  # the default: the centre of the last cell
    assert world_for(s.points[3].world, 0).goal == (9.5, 9.5)


def test_start_and_goal_pairs_are_values_not_sweeps():
    s = small_scenario(world={"size": 10, "start_cell": [0, 1], "goal_cell": [[9, 9], [8, 8]]})
    assert [p.world.goal for p in s.points] == [(9.5, 9.5), (8.5, 8.5)]
    assert s.points[0].world.start == (1.5, 0.5)  # cells are (row, col), points (x, y)
    s = small_scenario(world={"size": 10, "start": [1.5, 0.5], "goal": [[9.2, 9.7]],
                              "goal_radius": 0.4})
    w = world_for(s.points[0].world, 0)
    assert (w.start_cell, w.goal_cell, w.goal_region.radius) == ((0, 1), (9, 9), 0.4)


def test_an_old_cell_endpoint_says_how_to_write_it_now():
    with pytest.raises(ScenarioError) as err:
        small_scenario(world={"size": 10, "start": [0, 0], "goal": [9, 9]})
    assert "start = [0, 0] reads as a cell index" in str(err.value)
    assert "start_cell = [0, 0]" in str(err.value) and "start = [0.5, 0.5]" in str(err.value)


@pytest.mark.parametrize("overrides, message", [
    ({"dynamics": {"p_dny": 0.1}}, "unknown key 'p_dny' in [dynamics]; did you mean 'p_dyn'?"),
    ({"trails": 5}, "did you mean 'trials'?"),
    ({"world": {"densty": 0.1}}, "did you mean 'density'?"),
    ({"dynamics": {"p_dyn": 1.5}}, "p_dyn must be in [0, 1], got 1.5"),
    ({"world": {"density": 1.0}}, "density must be in [0, 1), got 1.0"),
    ({"world": {"size": 1}}, "size must be an integer >= 2, got 1"),
    ({"world": {"size": 10, "goal_cell": [10, 3]}}, "goal_cell [10, 3] is outside the 10x10 map"),
    ({"world": {"size": 10, "goal": [10.5, 3.5]}}, "goal [10.5, 3.5] is outside the 10x10 map"),
    ({"world": {"size": 10, "start_cell": [1, 1], "goal_cell": [1, 1]}},
     "start and goal are in the same cell"),
    ({"world": {"size": 10, "goal_radius": 0}}, "goal_radius must be a finite number > 0"),
    ({"world": {"size": 10, "goal": [float("nan"), 1.5]}}, "goal must be finite"),
    ({"dynamics": {"neighbourhood": 6}}, "neighbourhood must be 4 or 8"),
    ({"dynamics": {"timing": "during"}}, "timing must be 'before' or 'after'"),
    ({"trials": 0}, "trials must be an integer >= 1"),
    ({"planners": []}, "planners must be a non-empty array"),
    ({"planners": [{"name": "sarh"}]}, "unknown planner name 'sarh'; did you mean 'srah'?"),
    ({"planners": [{"name": "srah", "wieght": 2}]}, "did you mean 'weight'?"),
    ({"planners": [{"name": "srah", "weight": -1}]}, "weight must be a finite number >= 0"),
    ({"planners": [{"name": "bfs"}, {"name": "bfs"}]}, "label 'bfs' is used twice"),
    ({"planners": [{"name": "srah", "phi_thresholds": [3, 2], "phi_values": [1, 2]}]},
     "strictly increasing"),
])
def test_bad_scenarios_name_the_file_the_key_and_the_reason(overrides, message):
    with pytest.raises(ScenarioError) as err:
        small_scenario(**overrides)
    assert message in str(err.value)
    assert str(err.value).startswith("small.toml: ")


def test_start_blocked_is_impossible_because_endpoints_are_cleared():
    s = small_scenario(world={"size": 6, "density": 0.9, "start_cell": [2, 2], "goal_cell": [5, 0]})
    world = world_for(s.points[0].world, 1)
    assert not world.blocked[2, 2] and not world.blocked[5, 0]


def test_invalid_toml_and_missing_files_are_scenario_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("trials = [", encoding="utf-8")
    with pytest.raises(ScenarioError, match="bad.toml: not valid TOML"):
        load_scenario(str(bad))
    with pytest.raises(ScenarioError, match="no such scenario file; did you mean 'paper-table1'"):
        load_scenario("paper-tabel1")


MAPS = __import__("pathlib").Path(__file__).resolve().parents[2] / "shared" / "data" / "maps"


def write_map(tmp_path, rows):
    path = tmp_path / "m.map"
    path.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n")
    return path


def test_a_map_file_world_with_fixed_and_random_endpoints(tmp_path):
    write_map(tmp_path, ["....", ".@@.", "...."])
    source = str(tmp_path / "s.toml")
    fixed = parse_scenario({"world": {"map": "m.map", "start_cell": [0, 0], "goal_cell": [2, 3]},
                            "planners": [{"name": "bfs"}]}, source)
    w = world_for(fixed.points[0].world, 5)
    assert w.blocked.tolist() == [[False] * 4, [False, True, True, False], [False] * 4]
    assert (w.start_cell, w.goal_cell, w.start) == ((0, 0), (2, 3), (0.5, 0.5))
    rand = parse_scenario({"world": {"map": "m.map", "endpoints": "random"},
                           "planners": [{"name": "bfs"}]}, source)
    worlds = [world_for(rand.points[0].world, s) for s in range(20)]
    draws = {(w.start_cell, w.goal_cell) for w in worlds}
    assert len(draws) > 5 and all(a != b for a, b in draws)
    assert world_for(rand.points[0].world, 3).start == world_for(rand.points[0].world, 3).start
    assert len(fixed.points[0].spec(0)["world"]["map_digest"]) == 64


@pytest.mark.parametrize("world, message", [
    ({"map": "nowhere.map", "start_cell": [0, 0], "goal_cell": [1, 1]}, "map 'nowhere.map' not found"),
    ({"map": "m.map", "start_cell": [0, 0]}, "goal (or goal_cell) is needed with a map file"),
    ({"map": "m.map", "start_cell": [1, 1], "goal_cell": [0, 0]},
     "start (1.5, 1.5) lies in the blocked cell (row, col) = (1, 1) on the map m.map"),
    ({"map": "m.map", "start_cell": [0, 0], "goal_cell": [5, 0]}, "goal_cell [5, 0] is outside the 3x4 map"),
    ({"map": "m.map", "start": [0.5, 0.5], "goal": [0.5, 0.6]}, "already in the goal region"),
    ({"map": "m.map", "size": 4, "endpoints": "random"}, "size does not apply to a map file"),
    ({"map": "m.map", "endpoints": "anywhere"}, "endpoints must be 'fixed' or 'random'"),
    ({"endpoints": "random"}, "endpoints needs a map file"),
])
def test_bad_map_worlds_are_named(tmp_path, world, message):
    write_map(tmp_path, ["....", ".@@.", "...."])
    with pytest.raises(ScenarioError, match=__import__("re").escape(message)):
        parse_scenario({"world": world, "planners": [{"name": "bfs"}]}, str(tmp_path / "s.toml"))


def test_a_malformed_map_file_is_a_scenario_error(tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n")
    with pytest.raises(ScenarioError, match=r"s.toml: \[world\] map: .*m.map.*2 map rows announced, 1 found"):
        parse_scenario({"world": {"map": "m.map", "endpoints": "random"},
                        "planners": [{"name": "bfs"}]}, str(tmp_path / "s.toml"))


@pytest.mark.skipif(not MAPS.is_dir(), reason="shared maps not available")
@pytest.mark.parametrize("name", ["turtlebot3-world", "berlin"])
def test_real_map_scenarios_run_with_the_map_path(name, monkeypatch, tmp_path):
    monkeypatch.setenv("SRAH_MAP_PATH", str(MAPS))
    from srah_ompl.experiments.runner import run_scenario
    from srah_ompl.experiments.store import ResultStore

    s = load_scenario(name).with_trials(2)
    s = __import__("dataclasses").replace(s, planners=[p for p in s.planners if p["name"] != "rrtstar"])
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(s, store, workers=1)
        rows = list(store.trials(name))
    assert len(rows) == 2 * len(s.planners)
    assert all(r["failure"] != "no_path_start" for r in rows)  # endpoints are connected


def test_a_planner_may_run_fewer_of_the_same_trials(tmp_path):
    from srah_ompl.experiments.runner import run_scenario
    from srah_ompl.experiments.store import ResultStore

    s = small_scenario(planners=[{"name": "srah"}, {"name": "theta-risk", "trials": 5}])
    assert (s.trials_of("srah"), s.trials_of("theta-risk")) == (12, 5)
    assert [p["label"] for p in s.planners] == ["srah", "theta-risk"]
    assert s.with_trials(3).trials_of("theta-risk") == 3
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(s, store, workers=1)
        rows = list(store.trials("small"))
    counts = {lb: sorted(r["trial"] for r in rows if r["label"] == lb) for lb in ("srah", "theta-risk")}
    assert counts == {"srah": list(range(12)), "theta-risk": list(range(5))}
    with pytest.raises(ScenarioError, match=r"planners\[0\]: trials = 13 is more than the "
                                            r"scenario's trials = 12"):
        small_scenario(planners=[{"name": "srah", "trials": 13}])
    with pytest.raises(ScenarioError, match=r"planners\[0\]: trials must be an integer >= 1"):
        small_scenario(planners=[{"name": "srah", "trials": 0}])
