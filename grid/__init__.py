"""Discrete reference planners over boolean occupancy grids (no I/O, no OMPL)."""

from grid._numba_cache import use_user_cache_when_installed

use_user_cache_when_installed()  # before any kernel is decorated
from grid.hybrid_astar import HybridPlan, hybrid_astar  # noqa: E402
from grid.phi import phi, risk_table, update_phi  # noqa: E402
from grid.search import Plan, astar, bfs, dijkstra, greedy_best_first, greedy_walk  # noqa: E402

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
