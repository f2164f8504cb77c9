"""Plans through the ROS 2 node against `srah_ompl.plan` called directly, on the same map.

    SRAH_MAP_PATH=DIR python benchmarks/bench_ros.py [--requests 20] [--save FILE.json]

Needs the ``ros`` extra. The maps are not shipped: ``ros/turtlebot3_world/map.yaml`` and
``ros/nav2_warehouse/warehouse.yaml`` are looked up in the folders of SRAH_MAP_PATH, as
scenarios do (a missing map is skipped with a note).

For each map, `srah ros-node` runs in a subprocess (its own ROS_DOMAIN_ID, discovery on
localhost) with planner ``srah``, a robot radius of 0.2 m and poses every 0.05 m; this
process publishes the map on /map and, for R start-goal pairs (free points 0.3 m or more
from obstacles in the map's largest free region, drawn from a fixed seed, solvable), times
one GetPlan call through the node (the request and answer over the middleware, the node's
plan() call, the poses and the Path message) and one direct `plan()` call on the same map
and settings, alternating which goes first, after an untimed warm-up of each. Reported:
the median latency of each (ms), requests per second of one client calling in sequence (1 /
mean latency), the ratio node / direct of the medians (the cost of going through ROS), and
the median time the node itself spent per request (its debug log: plan(), the poses and
the Path message), which leaves the rest to the middleware and the client.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.ndimage import distance_transform_edt, label

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from machine import describe  # noqa: E402
from srah_ompl import plan  # noqa: E402
from srah_ompl.experiments.scenario import map_candidates  # noqa: E402
from srah_ompl.ros.client import PlanClient  # noqa: E402
from srah_ompl.worlds.ros_map import load_ros_map  # noqa: E402
from srah_ompl.worlds.world import GridMap  # noqa: E402

MAPS = {"turtlebot3_world": "ros/turtlebot3_world/map.yaml",
        "nav2_warehouse": "ros/nav2_warehouse/warehouse.yaml"}
RADIUS, SPACING, TOLERANCE, CLEARANCE = 0.2, 0.05, 0.25, 0.3  # m
ANSWERED = re.compile(r"get_plan answered in ([0-9.]+) ms")


def endpoints(m, n: int, seed: int) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """n solvable start-goal pairs (metres) in the largest free region, CLEARANCE from
    obstacles."""
    free = ~m.blocked
    labels, _ = label(free)
    sizes = np.bincount(labels.ravel())[1:]
    region = labels == 1 + int(np.argmax(sizes))
    ok = region & (distance_transform_edt(free) * m.resolution >= CLEARANCE)
    cells = np.argwhere(ok)
    rng = np.random.default_rng(seed)
    grid_map = GridMap(m.blocked, m.frame)
    pairs = []
    while len(pairs) < n:
        a, b = cells[rng.integers(len(cells), size=2)]
        s, g = m.cell_to_world(*a), m.cell_to_world(*b)
        if np.hypot(s[0] - g[0], s[1] - g[1]) < 1.0:
            continue
        if plan(grid_map, s, g, planner="srah", robot_radius=RADIUS,
                goal_radius=TOLERANCE).path is not None:
            pairs.append((s, g))
    return pairs


def run_map(name: str, path: Path, requests: int, domain: int) -> dict:
    m = load_ros_map(path)
    grid_map = GridMap(m.blocked, m.frame)
    pairs = endpoints(m, requests + 1, seed=0)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "ROS_DOMAIN_ID": str(domain),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    log = tempfile.TemporaryFile("w+")
    node = subprocess.Popen([sys.executable, "-m", "srah_ompl", "ros-node", "--ros-args",
                             "-p", f"robot_radius:={RADIUS}", "-p", f"spacing:={SPACING}",
                             "--log-level", "srah_planner:=debug"],
                            env=env, stdout=subprocess.DEVNULL, stderr=log)
    client = PlanClient(domain, "srah_bench_client")
    try:
        client.publish_map(m.occupancy, m.resolution, m.origin)
        s, g = pairs[0]
        deadline = time.monotonic() + 300
        while not client.plan(s, g, TOLERANCE, timeout=300).poses:  # the node has the map
            if time.monotonic() > deadline:
                raise TimeoutError("the node did not take the map within 300 s")
        plan(grid_map, s, g, planner="srah", robot_radius=RADIUS, goal_radius=TOLERANCE)
        via_node, direct = [], []

        def through_node(s, g):
            t0 = time.perf_counter()
            path = client.plan(s, g, TOLERANCE, timeout=300)
            via_node.append((time.perf_counter() - t0) * 1e3)
            assert path.poses, "the node found no path"

        def call_plan(s, g):
            t0 = time.perf_counter()
            r = plan(grid_map, s, g, planner="srah", robot_radius=RADIUS,
                     goal_radius=TOLERANCE)
            direct.append((time.perf_counter() - t0) * 1e3)
            assert r.path is not None

        for i, (s, g) in enumerate(pairs[1:]):
            first, second = (through_node, call_plan) if i % 2 == 0 else (call_plan,
                                                                          through_node)
            first(s, g)
            second(s, g)
    finally:
        client.close()
        node.send_signal(2)
        try:
            node.wait(timeout=30)
        except subprocess.TimeoutExpired:
            node.kill()
    log.seek(0)
    # the node's own time per request (plan(), poses, messages): the last len(via_node)
    handler = [float(x) for x in ANSWERED.findall(log.read())][-len(via_node):]
    h, w = m.blocked.shape
    med_node, med_direct = statistics.median(via_node), statistics.median(direct)
    return {"map": name, "cells": f"{w} x {h}", "resolution_m": m.resolution,
            "requests": requests, "node_median_ms": round(med_node, 2),
            "direct_median_ms": round(med_direct, 2),
            "node_requests_per_s": round(1e3 / statistics.mean(via_node), 2),
            "direct_requests_per_s": round(1e3 / statistics.mean(direct), 2),
            "ratio_node_over_direct": round(med_node / med_direct, 3),
            "node_handler_median_ms": round(statistics.median(handler), 2)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=20, help="timed requests per map")
    ap.add_argument("--save", help="write the results as JSON to this file")
    args = ap.parse_args()
    rows, skipped = [], []
    for k, (name, rel) in enumerate(MAPS.items()):
        path = next((p for p in map_candidates(rel) if p.exists()), None)
        if path is None:
            skipped.append(f"{name}: {rel} not found in the folders of SRAH_MAP_PATH")
            continue
        rows.append(run_map(name, path, args.requests, 10 + (os.getpid() + k) % 90))
    report = {"machine": describe(), "planner": "srah", "robot_radius_m": RADIUS,
              "spacing_m": SPACING, "tolerance_m": TOLERANCE, "rows": rows,
              "skipped": skipped}
    print(f"machine: {report['machine']}")
    print("| map | cells | node median ms | of it in the node's handler, ms | plan() median ms "
          "| node requests/s | plan() requests/s | node / plan() |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['map']} | {r['cells']} | {r['node_median_ms']} | "
              f"{r['node_handler_median_ms']} | {r['direct_median_ms']} | "
              f"{r['node_requests_per_s']} | {r['direct_requests_per_s']} | "
              f"{r['ratio_node_over_direct']} |")
    for note in skipped:
        print(f"skipped: {note}")
    if args.save:
        Path(args.save).write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
