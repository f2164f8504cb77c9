"""Plain OMPL RRT* and BIT* with the project's validity rules and risk objective, on a ROS
map in metres.

    python examples/own_ompl_planner.py                 # the shipped maps/room.yaml
    python examples/own_ompl_planner.py MAP.yaml --start -1.8,-0.5 --goal 1.5,0.4

`RiskSetup` is built once from the map: it gives the SpaceInformation (exact validity of a
disc robot, exact motion validator) and the risk objective, and seeds OMPL before each
planner is made, as `srah_ompl.plan` does, so every run repeats; everything else is OMPL's
own API. Points and radii are in the map frame (metres).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ompl import geometric as og
from ompl import util as ou

from srah_ompl import load_map
from srah_ompl.cli import join_negative_points
from srah_ompl.planners.ompl.setup import RiskSetup

ROOM = Path(__file__).resolve().parent / "maps" / "room.yaml"


def main(argv: list[str] | None = None) -> dict[str, list]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("map", nargs="?", default=str(ROOM), help="a ROS map_server .yaml")
    ap.add_argument("--start", default="-1.8,-0.5", help="x,y in metres")
    ap.add_argument("--goal", default="1.5,0.4", help="x,y in metres")
    ap.add_argument("--robot-radius", type=float, default=0.1, help="metres")
    ap.add_argument("--goal-radius", type=float, default=0.1, help="metres")
    ap.add_argument("--iterations", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=1)
    # argparse would take "-1.8,-0.5" for an option: join it to its flag first
    args = ap.parse_args(join_negative_points(sys.argv[1:] if argv is None else list(argv)))
    start = tuple(float(v) for v in args.start.split(","))
    goal = tuple(float(v) for v in args.goal.split(","))

    ou.setLogLevel(ou.LOG_WARN)  # OMPL's warnings and errors show, its progress lines do not
    setup = RiskSetup(load_map(args.map), robot_radius=args.robot_radius)
    paths = {}
    for name, make in (("RRT*", og.RRTstar), ("BIT*", og.BITstar)):
        setup.seed(args.seed)  # before the planner is made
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
