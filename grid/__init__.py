"""Discrete reference planners over boolean occupancy grids (no I/O, no OMPL)."""

from grid.hybrid_astar import HybridPlan, hybrid_astar
from grid.phi import phi, risk_table, update_phi
from grid.search import Plan, astar, bfs, dijkstra, greedy_best_first, greedy_walk

__all__ = [
    "phi",
    "risk_table",
    "update_phi",
    "Plan",
    "bfs",
    "astar",
    "dijkstra",
    "greedy_best_first",
    "greedy_walk",
    "HybridPlan",
    "hybrid_astar",
]
