"""The examples a new user runs first: the shipped room map, the plain-OMPL example."""

from __future__ import annotations

import doctest
import importlib.util
import json
import math
import re

import numpy as np

from conftest import ROOT, run_isolated
from srah_ompl.base.geometry import cell_of
from srah_ompl.cli import join_negative_points, main
from srah_ompl.worlds.map_files import load_map

ROOM = ROOT / "examples" / "maps" / "room.yaml"


def _module(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_room_map_is_the_one_its_script_draws():
    room = _module(ROOT / "examples" / "maps" / "make_room.py").room()
    m = load_map(ROOM)
    assert m.frame.resolution == 0.05 and m.frame.origin == (-2.5, -1.5, 0.0)
    assert np.array_equal(m.blocked, np.flipud(room == 0))  # row 0 of a map is its bottom
    h, w = m.blocked.shape
    for point in ((-1.8, -0.5), (1.5, 0.4)):  # the examples' start and goal are free
        assert not m.blocked[cell_of(*m.frame.to_raster(*point), w, h)]


def test_the_ompl_example_repeats_in_one_process_without_ompl_seed_messages():
    # OMPL logs to the process's stdout from C++, so the example runs in its own interpreter.
    done = run_isolated(f"""
        import importlib.util, json
        path = {str(ROOT / "examples" / "own_ompl_planner.py")!r}
        spec = importlib.util.spec_from_file_location("example", path)
        example = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(example)
        argv = ["--start", "-1.8,-0.5", "--goal", "1.5,0.4", "--iterations", "400"]
        runs = [example.main(argv), example.main(argv)]
        print("RUNS", json.dumps(runs))
    """, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "Random number generation already started" not in done.stdout + done.stderr
    first, second = json.loads(done.stdout.split("RUNS ", 1)[1])
    assert first == second and set(first) == {"RRT*", "BIT*"}
    for path in first.values():
        assert path[0] == [-1.8, -0.5] and math.dist(path[-1], (1.5, 0.4)) <= 0.1 + 1e-9


def test_negative_points_join_their_flag_or_its_abbreviation_only():
    argv = ["plan", "--sta", "-1.8,-0.5", "--goal", "-.5,2", "--seed", "-1", "--go", "1,2"]
    assert join_negative_points(argv) == [
        "plan", "--sta=-1.8,-0.5", "--goal=-.5,2", "--seed", "-1", "--go", "1,2"]
    assert join_negative_points(["--start", "-x"]) == ["--start", "-x"]
    assert join_negative_points(["--", "-1,2"]) == ["--", "-1,2"]


def test_the_readmes_first_screen_plans_on_the_shipped_map(monkeypatch):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    head = readme[:readme.index("\n## Quick start")]
    start = head.index("```pycon\n")
    assert head[:start].count("\n") < 25  # the example is on the first screen
    block = head[start + len("```pycon\n"):head.index("```\n", start + 1)]
    monkeypatch.chdir(ROOT)  # the README's path is relative to the clone
    test = doctest.DocTestParser().get_doctest(block, {}, "README first screen", "README.md", 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.summarize(verbose=False) == (0, len(test.examples)) and test.examples


def test_the_readmes_first_command_line_plans_the_same_path(monkeypatch, capsys):
    from srah_ompl.api import plan

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    head = readme[:readme.index("\n## Quick start")]
    command = re.search(r"`(srah plan [^`]+)`", head).group(1).split()
    monkeypatch.chdir(ROOT)
    assert main([*command[1:], "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    r = plan(load_map(ROOM), start=(-1.8, -0.5), goal=(1.5, 0.4), planner="rrtstar",
             robot_radius=0.1, goal_radius=0.1, budget=2000, seed=0)
    assert doc["path"] == r.path.tolist() and doc["cost"] == r.cost
