"""The car-like scenario: on the shared ROS map in metres, run by `srah reproduce --continuous`
(skipped without its map), and its report section with the paired statistics against Hybrid
A*."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import small_scenario

from srah_ompl.analysis.paper import CONTINUOUS_SCENARIOS, MAP_SCENARIOS, PAIRED_REFERENCE
from srah_ompl.analysis.report import render_report
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.scenario import ScenarioError, load_scenario
from srah_ompl.experiments.store import ResultStore

SHARED_MAPS = Path(__file__).resolve().parents[2] / "shared" / "data" / "maps"


def test_run_by_reproduce_continuous_and_skipped_without_its_map(monkeypatch):
    assert "car-like" in CONTINUOUS_SCENARIOS and "car-like" in MAP_SCENARIOS
    monkeypatch.delenv("SRAH_MAP_PATH", raising=False)
    with pytest.raises(ScenarioError, match="SRAH_MAP_PATH"):
        load_scenario("car-like")


@pytest.mark.skipif(not (SHARED_MAPS / "ros").is_dir(), reason="shared ROS maps not available")
def test_on_the_turtlebot3_world_in_metres(monkeypatch):
    monkeypatch.setenv("SRAH_MAP_PATH", str(SHARED_MAPS))
    s = load_scenario("car-like")
    assert [p.dynamics.p_dyn for p in s.points] == [0.0, 0.01]
    assert all(p.world.robot_radius == 0.2 and p.world.endpoints == "random" for p in s.points)
    labels = [e["label"] for e in s.planners]
    assert PAIRED_REFERENCE["car-like"] == labels[0] == "hybrid-astar-dubins"
    assert {"hybrid-astar-reeds-shepp", "rrtstar-risk-dubins", "rrtstar-length-dubins",
            "rrtstar-risk-reeds-shepp", "rrtstar-length-reeds-shepp"} <= set(labels)
    hybrid = next(e for e in s.planners if e["label"] == "hybrid-astar-reeds-shepp")
    assert hybrid["turning_radius"] == 0.5 and hybrid["motion"] == "reeds-shepp"  # metres


def test_its_section_pairs_every_planner_with_hybrid_astar(tmp_path):
    scenario = small_scenario(
        name="car-like", trials=3, seed=1, t_max=100, world={"size": 12, "density": 0.1},
        dynamics={"p_dyn": 0.0},
        planners=[{"name": "hybrid-astar", "label": "hybrid-astar-dubins", "motion": "dubins",
                   "turning_radius": 1.5},
                  {"name": "rrtstar", "motion": "reeds-shepp", "turning_radius": 1.5,
                   "budget": 300}])
    with ResultStore(tmp_path / "results.sqlite") as store:
        run_scenario(scenario, store, workers=1)
        text = render_report(store)
    section = text[text.index("## Scenario `car-like`"):text.index("## Figures")]
    assert "Paired against `hybrid-astar-dubins` on the same trials" in section
    assert "| `rrtstar-risk-reeds-shepp` |" in section
    assert "J / J(hybrid-astar-dubins)" in section
