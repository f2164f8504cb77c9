"""The paper's reported figures (Durrani and Durrani, SRAH, April 2026), for comparison."""

from __future__ import annotations

__all__ = ["TABLE1", "TABLE1_SETUP", "PAPER_SCENARIOS", "CONTINUOUS_SCENARIOS", "QUICK_TRIALS",
           "MAP_SCENARIOS", "PAIRED_REFERENCE",
           "TABLE1_RUNS", "SRAH", "BFS", "GREEDY", "GREEDY_WALK", "ASTAR_RISK", "SHUT_IN",
           "TUNED_PHI", "RRTSTAR"]

# The labels of the paper's scenarios, as the scenario files name their planners.
SRAH = "srah"
BFS = "bfs"
GREEDY = "greedy"
GREEDY_WALK = "greedy-walk"
ASTAR_RISK = "astar-risk"
SHUT_IN = "shut-in"
TUNED_PHI = "srah-tuned-phi"
RRTSTAR = "rrtstar"

#: Table 1: 200 trials, N = 15, rho = 0.20, p_dyn = 0.06, T_max = 300. Success in %, steps
#: mean +- std over successful trials, planning time in ms (mean +- std), mean replans.
TABLE1: dict[str, dict[str, float]] = {
    BFS: {"success": 56.5, "steps_mean": 31.9, "steps_std": 5.3, "time_mean": 0.84,
          "time_std": 0.70, "replans": 1.66},
    GREEDY: {"success": 4.0, "steps_mean": 30.3, "steps_std": 1.9, "time_mean": 0.17,
             "time_std": 0.54, "replans": 0.00},
    SRAH: {"success": 62.0, "steps_mean": 32.3, "steps_std": 6.2, "time_mean": 2.61,
           "time_std": 2.06, "replans": 1.80},
}
TABLE1_NAMES = {BFS: "BFS + Replan", GREEDY: "Greedy (no replan)", SRAH: "SRAH (ours)"}
TABLE1_SETUP = "200 trials, N = 15, rho = 0.20, p_dyn = 0.06, T_max = 300"

#: The scenarios `srah reproduce` runs, in report order.
PAPER_SCENARIOS = ("paper-table1", "paper-table1-2000", "paper-table1-replicated",
                   "paper-density", "sensitivity", "paper-density-transient")

#: The Table 1 runs, smallest first; the verdicts rest on the largest one present.
TABLE1_RUNS = ("paper-table1", "paper-table1-2000", "paper-table1-replicated")

#: Run too by `srah reproduce --continuous`: the paper's setting carried into OMPL.
CONTINUOUS_SCENARIOS = ("continuous-vs-grid", "continuous-static", "ros-dynamic", "car-like")

#: Scenarios on map files that are not shipped: `srah reproduce` skips them without the maps.
MAP_SCENARIOS = ("ros-dynamic", "car-like")

#: The planner that the other planners of a scenario without grid `srah` are paired against.
PAIRED_REFERENCE = {"car-like": "hybrid-astar-dubins"}

#: Trial counts of `srah reproduce --quick` (a smoke test, not evidence).
QUICK_TRIALS = {"paper-table1": 40, "paper-table1-2000": 100, "paper-table1-replicated": 100,
                "paper-density": 16, "paper-density-transient": 16,
                "sensitivity": 20, "continuous-vs-grid": 4, "continuous-static": 4, "ros-dynamic": 2, "car-like": 2,
                "shut-in-heldout": 20, "shut-in-robustness": 10, "shut-in-ceiling": 20}
