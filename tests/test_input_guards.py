"""Malformed arguments to the public grid and raster functions raise, never crash.

The functions run numba-compiled code that indexes without bounds checks, so a bad shape or
index could read or write out of bounds and kill the interpreter. Every case therefore runs
in a subprocess: a crash shows up as a non-zero return code, not as a dead test session.
One subprocess runs a whole table of cases and prints one JSON line per case; the parent
checks that each case raised the expected exception type with a message naming the
argument.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Runs in the subprocess: ``case`` calls a thunk and prints what it raised.
PRELUDE = textwrap.dedent(
    """
    import json, math, sys
    import numpy as np

    def case(label, thunk, types, needle):
        try:
            thunk()
        except Exception as exc:  # noqa: BLE001 - reported to the parent
            ok = isinstance(exc, types) and needle in str(exc)
            got = f"{type(exc).__name__}: {exc}"
        else:
            ok, got = False, "no exception"
        print(json.dumps({"case": label, "ok": ok, "got": got[:300]}), flush=True)

    V, T = ValueError, TypeError
    VT = (ValueError, TypeError)

    def accepted(label, thunk):  # a call that must succeed (NumPy scalars for numbers)
        try:
            thunk()
        except Exception as exc:  # noqa: BLE001 - reported to the parent
            ok, got = False, f"{type(exc).__name__}: {exc}"
        else:
            ok, got = True, "ok"
        print(json.dumps({"case": label, "ok": ok, "got": got[:300]}), flush=True)

    def limit_memory(mb=500):  # the address space: what the process holds now plus mb MB
        import resource
        vm = next(int(line.split()[1]) * 1024 for line in open("/proc/self/status")
                  if line.startswith("VmSize:"))
        resource.setrlimit(resource.RLIMIT_AS, (vm + mb * 2**20, resource.RLIM_INFINITY))
    """
)

GRID_PHI = """
import grid
from grid import phi, risk_table, update_phi
b = np.zeros((10, 10), bool)
s = phi(b)
big = np.zeros((2000, 2000), bool)
many = [(r, c) for r in range(0, 2000, 50) for c in range(0, 2000, 50)]
case("update_phi blocked larger than phi", lambda: update_phi(s, big, many), V, "blocked has shape (2000, 2000) but phi_arr has (10, 10)")
case("update_phi cell off the map", lambda: update_phi(s, b, [(10, 0)]), V, "cells (10, 0) is outside")
case("update_phi negative cell", lambda: update_phi(s, b, [(0, -1)]), V, "cells (0, -1) is outside")
case("update_phi huge cell", lambda: update_phi(s, b, [(2**62, 0)]), V, "cells")
case("update_phi cell beyond int64", lambda: update_phi(s, b, [(2**70, 0)]), T, "cells")
case("update_phi float cell", lambda: update_phi(s, b, [(1.5, 2)]), T, "cells")
case("update_phi nan cell", lambda: update_phi(s, b, [(math.nan, 2)]), T, "cells")
case("update_phi string cells", lambda: update_phi(s, b, [("a", "b")]), T, "cells")
case("update_phi triple cells", lambda: update_phi(s, b, [(1, 2, 3)]), V, "cells")
case("update_phi ragged cells", lambda: update_phi(s, b, [(1, 2), (3,)]), T, "cells")
case("update_phi phi float32", lambda: update_phi(s.astype(np.float32), b, [(1, 1)]), T, "phi_arr")
case("update_phi phi list", lambda: update_phi(s.tolist(), b, [(1, 1)]), T, "phi_arr")
case("update_phi phi read-only", lambda: update_phi(np.broadcast_to(0.0, (10, 10)), b, [(1, 1)]), V, "phi_arr")
case("update_phi 1-D blocked", lambda: update_phi(s, np.zeros(100, bool), [(1, 1)]), V, "blocked")
case("update_phi object blocked", lambda: update_phi(s, np.empty((10, 10), object), [(1, 1)]), T, "blocked")
case("update_phi short table", lambda: update_phi(s, b, [(1, 1)], table=np.zeros(2)), V, "table")
case("update_phi nan table", lambda: update_phi(s, b, [(1, 1)], table=np.full(9, np.nan)), V, "table")
case("phi short table", lambda: phi(b, table=np.zeros(2)), V, "table")
case("phi 2-D table", lambda: phi(b, table=np.zeros((3, 3))), V, "table")
case("phi negative table", lambda: phi(b, table=-np.ones(9)), V, "table")
case("phi inf table", lambda: phi(b, table=np.full(9, np.inf)), V, "table")
case("phi complex table", lambda: phi(b, table=np.zeros(9, complex)), T, "table")
case("phi string table", lambda: phi(b, table="abcdefghi"), T, "table")
case("phi 1-D map", lambda: phi(np.zeros(5, bool)), V, "blocked")
case("phi 3-D map", lambda: phi(np.zeros((2, 2, 2), bool)), V, "blocked")
case("phi string map", lambda: phi(np.array([["a", "b"]])), T, "blocked")
case("phi complex map", lambda: phi(np.zeros((2, 2), complex)), T, "blocked")
case("phi object map", lambda: phi(np.array([[None, 1]], dtype=object)), T, "blocked")
case("phi ragged map", lambda: phi([[0, 1], [0]]), T, "blocked")
case("phi nan map", lambda: phi(np.full((2, 2), np.nan)), V, "blocked")
case("risk_table nan value", lambda: risk_table((2, 3), (0.8, math.nan)), V, "values")
case("risk_table inf value", lambda: risk_table((2, 3), (0.8, math.inf)), V, "values")
case("risk_table float threshold", lambda: risk_table((2.5, 3), (0.8, 2.0)), T, "threshold")
case("risk_table string value", lambda: risk_table((2, 3), ("a", 2.0)), T, "value")
case("risk_table not a sequence", lambda: risk_table(3, 2.0), T, "thresholds")
case("risk_table threshold out of range", lambda: risk_table((2, 9), (0.8, 2.0)), V, "thresholds")
"""

GRID_SEARCH = """
from grid import astar, bfs, dijkstra, greedy_best_first, greedy_walk
b = np.zeros((6, 6), bool)
good = np.zeros((6, 6))
planners = {"bfs": bfs, "astar": astar, "dijkstra": dijkstra,
            "greedy_best_first": greedy_best_first, "greedy_walk": greedy_walk}
for name, f in planners.items():
    case(f"{name} start off the map", lambda f=f: f(b, (6, 0), (1, 1)), V, f"{name}: start (6, 0) is outside")
    case(f"{name} goal negative", lambda f=f: f(b, (0, 0), (-1, 1)), V, f"{name}: goal (-1, 1) is outside")
    case(f"{name} goal huge", lambda f=f: f(b, (0, 0), (2**80, 1)), V, "goal")
    case(f"{name} goal nan", lambda f=f: f(b, (0, 0), (math.nan, 1)), V, "goal")
    case(f"{name} goal inf", lambda f=f: f(b, (0, 0), (math.inf, 1)), V, "goal")
    case(f"{name} goal fractional", lambda f=f: f(b, (0, 0), (1.5, 1)), V, "goal")
    case(f"{name} goal string", lambda f=f: f(b, (0, 0), "ab"), V, "goal")
    case(f"{name} start None", lambda f=f: f(b, None, (1, 1)), V, "start")
    case(f"{name} 1-D map", lambda f=f: f(np.zeros(6, bool), (0, 0), (1, 1)), V, "blocked")
    case(f"{name} empty map", lambda f=f: f(np.zeros((0, 0), bool), (0, 0), (0, 0)), V, "start")
    case(f"{name} object map", lambda f=f: f(np.full((6, 6), None), (0, 0), (1, 1)), T, "blocked")
    case(f"{name} complex map", lambda f=f: f(np.zeros((6, 6), complex), (0, 0), (1, 1)), T, "blocked")
    if name != "greedy_walk":
        for k in (0, 6, "8", 8.5, None, True):
            case(f"{name} connectivity {k!r}", lambda f=f, k=k: f(b, (0, 0), (1, 1), connectivity=k), V, "connectivity must be 4 or 8")
for name in ("astar", "dijkstra"):
    f = planners[name]
    case(f"{name} phi wrong shape", lambda f=f: f(b, (0, 0), (1, 1), phi=np.zeros((10, 10))), V, "phi has shape (10, 10)")
    case(f"{name} phi 1-D", lambda f=f: f(b, (0, 0), (1, 1), phi=np.zeros(36)), V, "phi")
    case(f"{name} phi nan", lambda f=f: f(b, (0, 0), (1, 1), phi=np.full((6, 6), np.nan)), V, "phi must be >= 0 and finite")
    case(f"{name} phi inf far away", lambda f=f: f(b, (0, 0), (1, 1), phi=np.where(np.eye(6) > 0, 0, np.inf)), V, "phi")
    case(f"{name} phi negative", lambda f=f: f(b, (0, 0), (1, 1), phi=-good - 1), V, "phi must be >= 0")
    case(f"{name} phi complex", lambda f=f: f(b, (0, 0), (1, 1), phi=good.astype(complex)), T, "phi")
    case(f"{name} phi object", lambda f=f: f(b, (0, 0), (1, 1), phi=np.full((6, 6), None)), T, "phi")
    case(f"{name} phi strings", lambda f=f: f(b, (0, 0), (1, 1), phi=np.full((6, 6), "x")), T, "phi")
for w in (math.nan, math.inf, -1.0, -1e-300):
    case(f"astar weight {w!r}", lambda w=w: astar(b, (0, 0), (1, 1), weight=w), V, f"astar: weight must be finite and >= 0, got {w!r}")
for w in ("1", None, 1j, [1.0]):
    case(f"astar weight {w!r}", lambda w=w: astar(b, (0, 0), (1, 1), weight=w), T, "astar: weight")
for m in (-1, math.nan, math.inf, 1.5, "3"):
    case(f"greedy_walk max_steps {m!r}", lambda m=m: greedy_walk(b, (0, 0), (1, 1), max_steps=m), VT, "max_steps")
"""

GRID_INFLATION = """
from grid.components import label_components
from grid.inflation_cost import (InflationParams, inflation_costmap, inflation_phi,
                                 nearest_obstacle_distance, update_inflation_phi)
b = np.zeros((10, 10), bool)
r = inflation_phi(b)
big = np.zeros((500, 500), bool)
case("update_inflation_phi map larger than phi", lambda: update_inflation_phi(r, big, [(400, 400)]), V, "blocked has shape (500, 500) but phi_arr has (10, 10)")
case("update_inflation_phi cell off the map", lambda: update_inflation_phi(r, b, [(3, 10)]), V, "cells (3, 10) is outside")
case("update_inflation_phi negative cell", lambda: update_inflation_phi(r, b, [(-5, 3)]), V, "cells (-5, 3)")
case("update_inflation_phi float32 phi", lambda: update_inflation_phi(r.astype(np.float32), b, [(1, 1)]), T, "phi_arr")
case("update_inflation_phi list phi", lambda: update_inflation_phi(r.tolist(), b, [(1, 1)]), T, "phi_arr")
case("update_inflation_phi string cells", lambda: update_inflation_phi(r, b, ["ab"]), T, "cells")
case("update_inflation_phi bad params", lambda: update_inflation_phi(r, b, [(1, 1)], params={"inflation_radius": 3}), T, "params")
for f in (inflation_costmap, inflation_phi, label_components):
    n = f.__name__
    case(f"{n} 1-D map", lambda f=f: f(np.zeros(10, bool)), V, "blocked")
    case(f"{n} 3-D map", lambda f=f: f(np.zeros((2, 2, 2), bool)), V, "blocked")
    case(f"{n} object map", lambda f=f: f(np.full((3, 3), None)), T, "blocked")
    case(f"{n} complex map", lambda f=f: f(np.zeros((3, 3), complex)), T, "blocked")
    case(f"{n} string map", lambda f=f: f(np.full((3, 3), "x")), T, "blocked")
for v in (math.nan, math.inf, -1.0, "2", None, True):
    case(f"InflationParams inflation_radius {v!r}", lambda v=v: InflationParams(inflation_radius=v), V, "inflation_radius")
    case(f"InflationParams cost_scaling_factor {v!r}", lambda v=v: InflationParams(cost_scaling_factor=v), V, "cost_scaling_factor")
    case(f"InflationParams scale_max {v!r}", lambda v=v: InflationParams(scale_max=v), V, "scale_max")
case("InflationParams huge radius", lambda: InflationParams(inflation_radius=1e9), V, "inflation_radius must be at most")
case("inflation_phi huge radius", lambda: inflation_phi(b, inflation_radius=1e12), V, "inflation_radius")
case("inflation_costmap negative inscribed", lambda: inflation_costmap(b, inscribed_radius=-1.0), V, "inscribed_radius")
for v in (math.nan, math.inf, -2.0, "2", 1j, None):
    case(f"nearest_obstacle_distance radius {v!r}", lambda v=v: nearest_obstacle_distance(b, v), VT, "radius")
case("nearest_obstacle_distance 1-D map", lambda: nearest_obstacle_distance(np.zeros(4, bool), 2.0), V, "blocked")
"""

RASTER = """
from srah_ompl.base import raster as R
from srah_ompl.base.clearance import segment_clearance
cost = np.ones((3, 3))
flat = np.ones(9)
blocked = np.zeros((3, 3), bool)
u8 = np.zeros(9, np.uint8)
case("motion_costs far outside the map", lambda: R.motion_costs(np.array([[.5, .5]]), np.array([[9000.5, 9000.5]]), np.zeros((3, 3)), 10000, 10000), V, "cost has shape (3, 3)")
case("motion_costs endpoint outside", lambda: R.motion_costs(np.array([[.5, .5]]), np.array([[9.5, .5]]), cost, 3, 3), V, "b has points outside")
case("motion_costs nan", lambda: R.motion_costs(np.array([[np.nan, .5]]), np.array([[1.5, .5]]), cost, 3, 3), V, "a must be finite")
case("motion_costs inf", lambda: R.motion_costs(np.array([[.5, .5]]), np.array([[np.inf, .5]]), cost, 3, 3), V, "b must be finite")
case("motion_costs negative", lambda: R.motion_costs(np.array([[-.5, .5]]), np.array([[1.5, .5]]), cost, 3, 3), V, "a has points outside")
case("motion_costs shapes differ", lambda: R.motion_costs(np.zeros((2, 2)) + .5, np.zeros((3, 2)) + .5, cost, 3, 3), V, "a has shape (2, 2) but b has (3, 2)")
case("motion_costs (n, 3)", lambda: R.motion_costs(np.zeros((2, 3)) + .5, np.zeros((2, 3)) + .5, cost, 3, 3), V, "a must have shape (k, 2)")
case("motion_costs 3 values", lambda: R.motion_costs(np.zeros(3) + .5, np.zeros(3) + .5, cost, 3, 3), V, "a must have shape (k, 2)")
case("motion_costs complex", lambda: R.motion_costs(np.zeros((1, 2), complex), np.zeros((1, 2)), cost, 3, 3), T, "a must be a real-valued")
case("motion_costs object", lambda: R.motion_costs(np.full((1, 2), None), np.zeros((1, 2)), cost, 3, 3), T, "a must be a real-valued")
case("motion_costs width zero", lambda: R.motion_costs(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(0), 0, 0), V, "width must be >= 1")
case("motion_costs width float", lambda: R.motion_costs(np.zeros((1, 2)), np.zeros((1, 2)), cost, 2.5, 3), T, "width")
case("motion_costs height nan", lambda: R.motion_costs(np.zeros((1, 2)), np.zeros((1, 2)), cost, 3, math.nan), T, "height")
case("motion_costs cost transposed", lambda: R.motion_costs(np.zeros((1, 2)), np.zeros((1, 2)), np.ones((2, 3)), 2, 3), V, "cost has shape (2, 3)")
case("motion_costs cost strings", lambda: R.motion_costs(np.zeros((1, 2)), np.zeros((1, 2)), np.full(9, "a"), 3, 3), T, "cost")
case("motions_valid short raster", lambda: R.motions_valid(np.array([[.5, .5]]), np.array([[9000.5, 9000.5]]), u8, 10000, 10000), V, "blocked has shape (9,)")
case("motions_valid nan", lambda: R.motions_valid(np.array([[np.nan, .5]]), np.array([[.5, .5]]), u8, 3, 3), V, "a must be finite")
case("motions_valid float raster", lambda: R.motions_valid(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(9), 3, 3), T, "blocked")
case("motion_valid short list", lambda: R.motion_valid(.5, .5, 2.5, 2.5, [0] * 4, 3, 3), V, "motion_valid: blocked must hold width * height")
case("motion_valid_compiled short raster", lambda: R.motion_valid_compiled(.5, .5, 9000.5, 9000.5, u8, 10000, 10000), V, "blocked must hold")
case("motion_valid_compiled zero width", lambda: R.motion_valid_compiled(0., 0., 0., 0., np.zeros(0, np.uint8), 0, 0), V, "blocked must hold")
case("valid_code_entry short raster", lambda: R.valid_code_entry(.5, .5, 9000.5, 9000.5, u8, 10000, 10000), V, "blocked must hold")
case("motion_cost outside", lambda: R.motion_cost(.5, .5, 9.5, .5, flat.tolist(), 3, 3), V, "motion_cost: an endpoint")
case("motion_cost nan", lambda: R.motion_cost(math.nan, .5, 1.5, .5, flat.tolist(), 3, 3), V, "motion_cost: an endpoint")
case("motion_cost short list", lambda: R.motion_cost(.5, .5, 1.5, .5, [1.0] * 4, 3, 3), V, "cost must hold")
case("motion_cost_compiled outside", lambda: R.motion_cost_compiled(.5, .5, 9000.5, 9000.5, flat, 10000, 10000), V, "motion_cost")
case("motion_cost_compiled short", lambda: R.motion_cost_compiled(.5, .5, 1.5, .5, flat, 9, 9), V, "cost must hold")
case("motion_cost_entry outside", lambda: R.motion_cost_entry(.5, .5, 9000.5, 9000.5, flat, 10000, 10000), V, "motion_cost")
case("segment_cost outside", lambda: R.segment_cost(cost, (.5, .5), (5.5, .5)), V, "segment_cost: segment")
case("segment_cost nan", lambda: R.segment_cost(cost, (math.nan, .5), (1.5, .5)), V, "segment_cost: p must be a finite")
case("segment_cost inf", lambda: R.segment_cost(cost, (.5, .5), (.5, math.inf)), V, "segment_cost: q must be a finite")
case("segment_cost huge", lambda: R.segment_cost(cost, (.5, .5), (1e300, .5)), V, "segment_cost: segment")
case("segment_cost 1-D cost", lambda: R.segment_cost(flat, (.5, .5), (1.5, .5)), V, "cost must be a non-empty 2-D")
case("segment_cost empty cost", lambda: R.segment_cost(np.zeros((0, 0)), (0., 0.), (0., 0.)), V, "cost")
case("segment_cost object cost", lambda: R.segment_cost(np.full((3, 3), None), (.5, .5), (1.5, .5)), T, "cost")
case("segment_cost nan cost", lambda: R.segment_cost(np.full((3, 3), np.nan), (.5, .5), (1.5, .5)), V, "cost is not finite")
case("segment_cost point triple", lambda: R.segment_cost(cost, (.5, .5, .5), (1.5, .5)), T, "p must be an (x, y) pair")
case("segment_cost complex point", lambda: R.segment_cost(cost, (.5, 1j), (1.5, .5)), T, "p must be")
case("segment_cost string point", lambda: R.segment_cost(cost, "ab", (1.5, .5)), T, "p must be")
case("segment_valid nan", lambda: R.segment_valid(blocked, (math.nan, .5), (1.5, .5)), V, "segment_valid: p")
case("segment_valid float map", lambda: R.segment_valid(cost, (.5, .5), (1.5, .5)), T, "blocked")
case("segment_valid 1-D map", lambda: R.segment_valid(np.zeros(9, bool), (.5, .5), (1.5, .5)), V, "blocked")
case("path_valid (k, 3)", lambda: R.path_valid(blocked, np.zeros((3, 3))), V, "points must have shape (k, 2)")
case("path_valid nan", lambda: R.path_valid(blocked, [[.5, .5], [np.nan, 1.]]), V, "points must be finite")
case("path_cost strings", lambda: R.path_cost(cost, [["a", "b"]]), T, "points")
case("path_cost ragged", lambda: R.path_cost(cost, [[.5, .5], [1.]]), T, "points")
case("path_length inf", lambda: R.path_length([[.5, .5], [np.inf, 1.]]), V, "points must be finite")
case("path_length object", lambda: R.path_length(np.full((2, 2), None)), T, "points")
case("traverse nan", lambda: R.traverse((math.nan, 0.), (1., 1.), (3, 3)), V, "traverse: p must be a finite")
case("traverse outside", lambda: R.traverse((.5, .5), (1e18, .5), (3, 3)), V, "traverse: segment")
case("traverse bad shape", lambda: R.traverse((.5, .5), (1., 1.), (3,)), T, "shape")
case("traverse inf shape", lambda: R.traverse((.5, .5), (1., 1.), (math.inf, 3)), T, "height")
case("traverse zero shape", lambda: R.traverse((0., 0.), (0., 0.), (0, 0)), V, "width must be >= 1")
case("segment_vertices nan", lambda: R.segment_vertices((.5, .5), (math.nan, 1.), (3, 3)), V, "segment_vertices: q")
case("segment_vertices string shape", lambda: R.segment_vertices((.5, .5), (1., 1.), "ab"), T, "width")
case("cell_of outside", lambda: R.cell_of(5.0, 1.0, 3, 3), V, "cell_of: the point")
case("cell_of nan", lambda: R.cell_of(math.nan, 1.0, 3, 3), V, "cell_of: the point")
case("cell_of zero size", lambda: R.cell_of(0.0, 0.0, 0, 0), V, "cell_of: the point")
case("cell_of string", lambda: R.cell_of("a", 1.0, 3, 3), V, "cell_of: the point")
case("cost_grid nan weight", lambda: R.cost_grid(cost, math.nan), V, "risk_weight")
case("cost_grid negative weight", lambda: R.cost_grid(cost, -1.0), V, "risk_weight")
case("cost_grid string weight", lambda: R.cost_grid(cost, "1"), T, "risk_weight")
case("cost_grid nan phi", lambda: R.cost_grid(np.full((2, 2), np.nan)), V, "phi_arr")
case("cost_grid complex phi", lambda: R.cost_grid(np.zeros((2, 2), complex)), T, "phi_arr")
case("segment_clearance nan", lambda: segment_clearance(blocked, (math.nan, .5), (.5, .5)), V, "segment_clearance: p")
case("segment_clearance inf", lambda: segment_clearance(blocked, (.5, .5), (.5, math.inf)), V, "segment_clearance: q")
case("segment_clearance huge", lambda: segment_clearance(blocked, (.5, .5), (1e300, .5)), V, "segment_clearance: q")
case("segment_clearance negative", lambda: segment_clearance(blocked, (-.5, .5), (.5, .5)), V, "segment_clearance: p")
case("segment_clearance nan cap", lambda: segment_clearance(blocked, (.5, .5), (.5, .5), cap=math.nan), V, "cap")
case("segment_clearance inf cap", lambda: segment_clearance(blocked, (.5, .5), (.5, .5), cap=math.inf), V, "cap")
case("segment_clearance string cap", lambda: segment_clearance(blocked, (.5, .5), (.5, .5), cap="5"), T, "cap")
case("segment_clearance 1-D map", lambda: segment_clearance(np.zeros(9, bool), (.5, .5), (.5, .5)), V, "blocked")
case("segment_clearance object map", lambda: segment_clearance(np.full((3, 3), None), (.5, .5), (.5, .5)), T, "blocked")
case("segment_clearance complex point", lambda: segment_clearance(blocked, (.5, .5j), (.5, .5)), T, "p must be")
"""

# Random shapes, dtypes and values: each call either succeeds or raises ValueError/TypeError.
HYPOTHESIS = """
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis.extra import numpy as hnp
import grid

dtypes = st.sampled_from([np.bool_, np.int8, np.uint8, np.int64, np.float64, np.float32,
                          np.complex128, np.object_, np.str_])
shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=6)

def arrays(dtype=dtypes, shape=shapes):
    def build(dt, sh):
        if dt is np.object_:
            return st.just(np.full(sh, None, dtype=object))
        if dt is np.str_:
            return st.just(np.full(sh, "x"))
        return hnp.arrays(dt, sh)
    return st.tuples(dtype, shape).flatmap(lambda t: build(*t))

ints = st.integers(-(2**70), 2**70) | st.integers(-3, 8)
cells = st.lists(st.tuples(ints, ints), max_size=5) | st.lists(st.floats(allow_nan=True), max_size=4)
cfg = settings(max_examples=50, deadline=None, database=None, derandomize=True,
               suppress_health_check=list(HealthCheck))
failures = []

def run(label, thunk):
    try:
        thunk()
    except (ValueError, TypeError):
        pass
    except Exception as exc:  # anything else is a failure
        failures.append(f"{label}: {type(exc).__name__}: {exc}"[:300])

@cfg
@given(arrays(), arrays(dtype=st.sampled_from([np.float64, np.float32, np.int64, np.complex128])))
def phi_random(blocked, table):
    run("phi", lambda: grid.phi(blocked))
    run("phi table", lambda: grid.phi(np.zeros((3, 3), bool), table=table))

@cfg
@given(arrays(), arrays(), cells)
def update_phi_random(phi_arr, blocked, changed):
    run("update_phi", lambda: grid.update_phi(phi_arr, blocked, changed))

@cfg
@given(arrays(), st.tuples(ints, ints), st.tuples(ints, ints),
       st.floats(allow_nan=True, allow_infinity=True), st.none() | arrays(), st.sampled_from([4, 8, 6]))
def astar_random(blocked, start, goal, weight, phi, connectivity):
    run("astar", lambda: grid.astar(blocked, start, goal, weight=weight, phi=phi, connectivity=connectivity))

@cfg
@given(hnp.arrays(np.bool_, st.tuples(st.integers(1, 6), st.integers(1, 6))),
       st.lists(st.tuples(st.integers(-2, 8), st.integers(-2, 8)), max_size=5))
def update_phi_valid_or_rejected(blocked, changed):
    s = grid.phi(blocked)
    h, w = blocked.shape
    inside = all(0 <= r < h and 0 <= c < w for r, c in changed)
    try:
        grid.update_phi(s, blocked, changed)
    except ValueError as exc:
        assert not inside and "cells" in str(exc), exc
    else:
        assert inside and np.array_equal(s, grid.phi(blocked))

for test in (phi_random, update_phi_random, astar_random, update_phi_valid_or_rejected):
    try:
        test()
        ok, got = not failures, "; ".join(failures[:5])
    except Exception as exc:  # a falsified assertion
        ok, got = False, f"{type(exc).__name__}: {exc}"[:300]
    print(json.dumps({"case": "hypothesis " + test.__name__, "ok": ok, "got": got}), flush=True)
    failures.clear()
"""

# plan() with NumPy scalars wherever a Python number goes, and hostile values for every
# argument: each must work, or raise ValueError / TypeError naming the argument.
API = """
from srah_ompl.api import plan
from srah_ompl.worlds.world import random_world
W = random_world(8, 0.0, 1)
plan(W, planner="rrtstar", budget=50, goal_radius=0.5)  # compile and load OMPL first
limit_memory()
reals = [np.float64, np.float32, np.float16, np.int64, np.int32, np.int16, np.uint8, np.uint64]
for t in reals:
    n = t.__name__
    accepted(f"start and goal {n}", lambda t=t: plan(W, start=(t(1), t(1)), goal=(t(6), t(6))))
    accepted(f"goal_radius {n}", lambda t=t: plan(W, goal_radius=t(1)))
    accepted(f"robot_radius {n}", lambda t=t: plan(W, robot_radius=t(0)))
    accepted(f"weight {n}", lambda t=t: plan(W, planner="srah", weight=t(1)))
    accepted(f"risk_weight {n}", lambda t=t: plan(W, planner="rrtstar", budget=50,
                                                  goal_radius=0.5, risk_weight=t(1)))
    if t().dtype.kind in "iu":
        accepted(f"seed {n}", lambda t=t: plan(W, seed=t(3)))
        accepted(f"budget {n} (iterations)", lambda t=t: plan(W, planner="rrtstar",
                                                               budget=t(50), goal_radius=0.5))
    else:
        accepted(f"budget {n} (seconds)", lambda t=t: plan(W, planner="rrtstar",
                                                            budget=t(0.01), goal_radius=0.5))
hostile = [10**400, -10**400, math.nan, math.inf, -math.inf, np.float64("nan"),
           np.float32("inf"), "x", "1", 1j, [1, 2], {}, b"1", True, np.bool_(True), -1]
for v in hostile:
    r = repr(v)[:20]
    case(f"start x {r}", lambda v=v: plan(W, start=(v, 0.5)), VT, "start")
    case(f"goal {r}", lambda v=v: plan(W, goal=(0.5, v)), VT, "goal")
    case(f"goal_radius {r}", lambda v=v: plan(W, goal_radius=v), VT, "goal_radius")
    case(f"robot_radius {r}", lambda v=v: plan(W, robot_radius=v), VT, "robot_radius")
    case(f"risk_weight {r}", lambda v=v: plan(W, planner="rrtstar", risk_weight=v), VT, "risk_weight")
    case(f"weight {r}", lambda v=v: plan(W, planner="srah", weight=v), VT, "weight")
    if v != "1":
        case(f"budget {r}", lambda v=v: plan(W, planner="rrtstar", budget=v), VT, "budget")
    case(f"planner {r}", lambda v=v: plan(W, planner=v), VT, "planner")
    case(f"objective {r}", lambda v=v: plan(W, objective=v), VT, "objective")
    if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
        case(f"seed {r}", lambda v=v: plan(W, seed=v), VT, "seed")
case("world None", lambda: plan(None), VT, "world")
case("world array", lambda: plan(np.zeros((3, 3))), VT, "start")
"""

GROUPS = {
    "grid_phi": GRID_PHI,
    "grid_search": GRID_SEARCH,
    "grid_inflation": GRID_INFLATION,
    "raster": RASTER,
    "hypothesis": HYPOTHESIS,
    "api": API,
}


def _run(code: str) -> tuple[subprocess.CompletedProcess, list[dict]]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    proc = subprocess.run(
        [sys.executable, "-c", PRELUDE + textwrap.dedent(code)],
        capture_output=True, text=True, timeout=120, cwd=ROOT, env=env,
    )
    results = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    return proc, results


def _expected_count(code: str) -> int | None:
    """The number of cases a table without loops prints, or None if it loops."""
    return None if "for " in code else code.count("\ncase(")


@pytest.mark.parametrize("group", list(GROUPS))
def test_malformed_arguments_raise_naming_the_argument(group):
    code = GROUPS[group]
    proc, results = _run(code)
    assert proc.returncode == 0, (
        f"the subprocess died with return code {proc.returncode} after {len(results)} cases "
        f"(last: {results[-1]['case'] if results else None}); stderr:\n{proc.stderr[-3000:]}"
    )
    assert results, proc.stderr[-3000:]
    expected = _expected_count(code)
    if expected is not None:
        assert len(results) == expected
    failing = [f"{r['case']}: {r['got']}" for r in results if not r["ok"]]
    assert not failing, f"{len(failing)} of {len(results)} cases failed:\n" + "\n".join(failing)
