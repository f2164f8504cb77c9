"""Risk-aware robot path planning: the SRAH paper's grid planners, reproduced and carried into
OMPL's continuous planners, compared on the same dynamic-obstacle trials.

The names a user needs first::

    from srah_ompl import load_map, World, plan, random_world
    m = load_map("map.yaml")                      # a ROS map, in metres
    r = plan(m, start=(-1.8, -0.5), goal=(1.5, 0.4), planner="rrtstar", robot_radius=0.1)

Everything else lives in the layers: :mod:`srah_ompl.base` (geometry, risk, the planner
interface and registry), :mod:`srah_ompl.worlds`, :mod:`srah_ompl.sim` (the trial engine),
:mod:`srah_ompl.planners` (OMPL in :mod:`srah_ompl.planners.ompl`),
:mod:`srah_ompl.experiments` and :mod:`srah_ompl.analysis`.
"""

from importlib.metadata import PackageNotFoundError, version

import grid  # noqa: F401  (first: it chooses numba's cache folder before any kernel exists)
from srah_ompl.api import PlanResult, plan
from srah_ompl.base.geometry import MapFrame
from srah_ompl.base.planner import GoalRegion, MapView, PlannedPath, Planner
from srah_ompl.planners.registry import make_planner, planner_names
from srah_ompl.base.risk import RiskModel
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.scenario import load_scenario
from srah_ompl.experiments.store import ResultStore
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import TrialResult, run_trial
from srah_ompl.worlds.map_files import load_map
from srah_ompl.worlds.world import GridMap, World, random_world

try:
    __version__ = version("srah-ompl")
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "__version__", "plan", "PlanResult", "load_map", "GridMap", "World", "random_world",
    "MapFrame", "GoalRegion", "make_planner", "planner_names", "Planner", "MapView",
    "PlannedPath", "RiskModel", "Dynamics", "run_trial", "TrialResult", "load_scenario",
    "run_scenario", "ResultStore",
]
