"""Plain OMPL RRT* and BIT* with the project's validity rules and risk objective, on a ROS
map in metres.

    python examples/own_ompl_planner.py MAP.yaml --start -1.8,-0.5 --goal 1.5,0.4

`RiskSetup` is built once from the map: it gives the SpaceInformation (exact validity of a
disc robot, exact motion validator) and the risk objective; everything else is OMPL's own
API. Points and radii are in the map frame (metres).
"""

from __future__ import annotations

import argparse

from ompl import geometric as og
from ompl import util as ou

from srah_ompl import load_map
from srah_ompl.planners.ompl.setup import RiskSetup


def main(argv: list[str] | None = None) -> dict[str, list]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map", help="a ROS map_server .yaml")
    ap.add_argument("--start", default="-1.8,-0.5", help="x,y in metres")
    ap.add_argument("--goal", default="1.5,0.4", help="x,y in metres")
    ap.add_argument("--robot-radius", type=float, default=0.1, help="metres")
    ap.add_argument("--goal-radius", type=float, default=0.1, help="metres")
    ap.add_argument("--iterations", type=int, default=3000)
    args = ap.parse_args(argv)
    start = tuple(float(v) for v in args.start.split(","))
    goal = tuple(float(v) for v in args.goal.split(","))

    ou.setLogLevel(ou.LOG_NONE)
    setup = RiskSetup(load_map(args.map), robot_radius=args.robot_radius)
    paths = {}
    for name, make in (("RRT*", og.RRTstar), ("BIT*", og.BITstar)):
        ou.RNG.setSeed(1)
        ss = setup.simple_setup(start, goal, goal_radius=args.goal_radius)
        ss.setPlanner(make(setup.si))
        ss.solve(setup.iterations(args.iterations))
        if not ss.haveExactSolutionPath():
            print(f"{name}: no path within {args.iterations} iterations")
            continue
        path = setup.path_to_map(ss.getSolutionPath())
        paths[name] = path.tolist()
        print(f"{name}: {len(path)} waypoints, J = {setup.cost(path):.3f} m, "
              f"from {path[0].round(3).tolist()} to {path[-1].round(3).tolist()}")
    return paths


if __name__ == "__main__":
    main()
