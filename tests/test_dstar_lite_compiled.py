"""The compiled D* Lite: long random change sequences against a fresh Dijkstra, the re-keying
of the queue, the tie order of the first search, reused arrays and input validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import grid
from grid import _dstar_kernels as kernels
from grid.dstar_lite import (
    G_LIMIT,
    MIN_UNIT_BITS,
    PROBE_AFTER,
    PROBE_CELLS,
    REKEY_MAX,
    DStarLite,
    unit_bits,
)

SQRT2 = math.sqrt(2.0)


def _same(plan, ref):
    assert plan.found == ref.found
    if ref.found:
        assert plan.cost == pytest.approx(ref.cost, abs=1e-9)


@st.composite
def histories(draw):
    h = draw(st.integers(1, 10))
    w = draw(st.integers(2, 10))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    seed = draw(st.integers(0, 2**31 - 1))
    cells = st.tuples(st.integers(0, h - 1), st.integers(0, w - 1))
    start = draw(cells)
    goal = draw(cells)
    # Each step: cells to toggle, then where the agent goes: along the plan (k >= 0 steps)
    # or a jump to a random cell (k < 0).
    steps = draw(st.lists(
        st.tuples(st.lists(cells, max_size=6), st.integers(-1, 4), cells),
        min_size=1, max_size=12,
    ))
    return h, w, density, seed, start, goal, steps


def _risk(kind, blocked, rng_field):
    if kind == "none":
        return None
    if kind == "phi":
        return grid.phi(blocked)
    # An arbitrary field: phi of the map plus fixed per-cell noise (changes only where the
    # map's phi does, so radius 1 still covers it).
    return grid.phi(blocked) * rng_field


# (probe_after, probe_cells): the default, a probe at the first expansion settling one cell,
# a few cells, or more cells than small maps have (an empty frontier), and no probe.
PROBES = [(PROBE_AFTER, PROBE_CELLS), (1, 1), (1, 3), (2, 20), (1, 200), (0, 1)]
# The largest queue that takes a probe's keys at once (see "Probe"): none (every key is
# raised lazily, at pop time), one that small maps outgrow during a search, and the
# default.
REKEY = [0, 8, REKEY_MAX]


@settings(max_examples=200, deadline=None)
@given(histories(), st.sampled_from([4, 8]), st.sampled_from(["none", "phi", "field"]),
       st.sampled_from([None, 0, 3]), st.sampled_from(PROBES), st.sampled_from(REKEY))
def test_random_histories_cost_what_dijkstra_costs(case, connectivity, kind, km_limit, probe,
                                                   rekey_max):
    """After every change and agent move, the plan costs what a fresh Dijkstra finds; with
    a small km limit the queue is re-keyed at (almost) every move."""
    h, w, density, seed, start, goal, steps = case
    rng = np.random.default_rng(seed)
    blocked = rng.random((h, w)) < density
    field = 0.5 + 3.0 * rng.random((h, w))
    blocked[start] = blocked[goal] = False
    risk = _risk(kind, blocked, field)
    d = DStarLite(blocked, goal, phi=risk, connectivity=connectivity, probe_after=probe[0],
                  probe_cells=probe[1])
    if km_limit is not None:
        d._state[kernels.S_KM_LIMIT] = km_limit * d.units
    d._state[kernels.S_REKEY_MAX] = rekey_max
    for changes, k, jump in steps:
        if not blocked[start]:
            plan = d.plan(start)
            ref = grid.dijkstra(blocked, start, goal, phi=risk, connectivity=connectivity)
            _same(plan, ref)
            if ref.found:
                assert d.cost_to_goal(start) == pytest.approx(ref.cost, abs=1e-9)
                if k >= 0:
                    start = tuple(int(v) for v in plan.cells[min(k, len(plan.cells) - 1)])
        if k < 0:
            start = jump
        changed = [c for c in changes if c != goal]
        for c in changed:
            blocked[c] = not blocked[c]
        risk = _risk(kind, blocked, field)
        d.update(changed, blocked, risk)
    for cell in [start, goal]:
        if not blocked[cell]:
            _same(d.plan(cell), grid.dijkstra(blocked, cell, goal, phi=risk,
                                              connectivity=connectivity))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([4, 8]), st.booleans())
def test_cell_arrays_and_lists_update_alike(seed, connectivity, use_phi):
    """Changed cells as a list of pairs, a (k, 2) array or a generator give the same plans."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((12, 12)) < 0.2
    start, goal = (0, 0), (11, 11)
    blocked[start] = blocked[goal] = False
    planners = [DStarLite(blocked, goal, grid.phi(blocked) if use_phi else None,
                          connectivity) for _ in range(3)]
    for _ in range(4):
        cells = [tuple(int(v) for v in rng.integers(0, 12, 2)) for _ in range(5)]
        cells = [c for c in cells if c not in (start, goal)]
        for c in cells:
            blocked[c] = not blocked[c]
        risk = grid.phi(blocked) if use_phi else None
        planners[0].update(cells, blocked, risk)
        planners[1].update(np.array(cells, dtype=np.int64).reshape(-1, 2), blocked, risk)
        planners[2].update((c for c in cells), blocked, risk)
        plans = [p.plan(start) for p in planners]
        ref = grid.dijkstra(blocked, start, goal, phi=risk, connectivity=connectivity)
        for plan in plans:
            _same(plan, ref)
        if ref.found:
            assert all(np.array_equal(plans[0].cells, p.cells) for p in plans[1:])


@pytest.mark.parametrize("start", [(0, 0), (0, 39), (25, 3), (39, 0)])
@pytest.mark.parametrize("goal", [(39, 39), (5, 39), (2, 20)])
def test_first_search_stops_at_the_start_on_ties(start, goal):
    """On an open 4-connected map nearly every cell ties the start's key; overconsistent
    ties go towards the start, nearest the start-goal line first, so the search expands
    the cells of one path and nothing else."""
    blocked = np.zeros((40, 40), bool)
    plan = DStarLite(blocked, goal).plan(start)
    steps = abs(start[0] - goal[0]) + abs(start[1] - goal[1])
    assert plan.cost == steps
    assert plan.expanded <= steps


def _cost_graph(d, blocked, phi):
    """networkx's graph of the planner's moves on ``blocked``, weighted by its integer costs
    (a move into v costs what the planner charges)."""
    import networkx as nx

    h_, w = blocked.shape
    graph = nx.DiGraph()
    moves = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    if d.connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, -1), (-1, 1)]
    for r in range(h_):
        for c in range(w):
            for dr, dc in moves:
                vr, vc = r + dr, c + dc
                if not (0 <= vr < h_ and 0 <= vc < w) or blocked[r, c] or blocked[vr, vc]:
                    continue
                diagonal = dr and dc
                if diagonal and (blocked[vr, c] or blocked[r, vc]):
                    continue
                v = vr * w + vc
                if phi is not None:
                    cost = int(d._ib[kernels.R_DIAG if diagonal else kernels.R_ORTH, v])
                else:
                    cost = d._unit_diag if diagonal else d._unit
                graph.add_edge(r * w + c, v, weight=cost)
    return graph


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([4, 8]), st.booleans(),
       st.sampled_from([(9, 11, 40), (30, 34, 600)]), st.integers(1, 600),
       st.sampled_from([0.0, 0.2, 0.35]))
def test_probe_bounds_are_lower_bounds(seed, connectivity, use_phi, size, budget, density):
    """The probe's bound on the cost from the start to every cell is at most the true cost
    (networkx's Dijkstra on the planner's own integer costs), and equal to it for every
    cell it settled; on the larger map the frontier can be too large to scan."""
    import networkx as nx

    rng = np.random.default_rng(seed)
    h_, w, most = size
    budget = min(budget, most)
    blocked = rng.random((h_, w)) < density
    start = (int(rng.integers(h_)), int(rng.integers(w)))
    blocked[start] = False
    phi = grid.phi(blocked) if use_phi else None
    d = DStarLite(blocked, start, phi=phi, connectivity=connectivity, probe_cells=budget)
    pd, ps = d._ib[kernels.R_PD], d._bb[kernels.B_PS]
    touched, qd, qv = d._pb
    fr = d._fr
    free = d._bb[kernels.B_FREE]
    no_costs = np.zeros(0, dtype=np.int64)
    orth = d._ib[kernels.R_ORTH] if use_phi else no_costs
    diag = d._ib[kernels.R_DIAG] if use_phi else no_costs
    graph = _cost_graph(d, blocked, phi)
    s = start[0] * w + start[1]
    graph.add_node(s)
    dist = nx.single_source_dijkstra_path_length(graph, s)
    n_touched, n_fr = kernels.probe(s, free, orth, diag, d._unit, d._unit_diag,
                                    d._h_diag, h_, w, d._diagonal, budget, pd, ps, touched,
                                    qd, qv, fr)
    assert 0 < n_touched <= 8 * budget + 1
    pk = np.empty(13, dtype=np.int64)
    kernels.probe_bounds(fr, n_fr, start[0], start[1], d._unit, d._h_diag, d._diagonal, pk)

    def h(ar, ac, br, bc):
        return kernels._h(ar, ac, br, bc, d._unit, d._h_diag, d._diagonal)

    for r in range(h_):
        for c in range(w):
            u = r * w + c
            if blocked[r, c]:
                continue
            bound = kernels._h_probe(u, r, c, start[0], start[1], pd, ps, fr, n_fr, pk,
                                     d._unit, d._h_diag, d._diagonal)
            if ps[u]:
                assert bound == dist[u]
                continue
            if u in dist:
                assert bound <= dist[u]
            else:
                assert bound <= kernels.UNREACHABLE
            if n_fr:
                # The frontier scan, by brute force: the bound never exceeds it, and
                # 4-connected (where the linear bounds are exact) it is the bound,
                # unless the frontier is too large to scan.
                scan = max(h(r, c, *start), min(int(x[2]) + h(int(x[0]), int(x[1]), r, c)
                                                for x in fr[:n_fr]))
                assert bound <= scan
                if connectivity == 4 and n_fr <= kernels.SCAN_MAX:
                    assert bound == scan
    assert np.count_nonzero(ps) == min(budget, len(dist))
    kernels.unprobe(n_touched, touched, pd, ps)
    assert not ps.any() and (pd == kernels.INF).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([4, 8]), st.booleans(),
       st.sampled_from([(1, 1), (1, 6), (8, 60), (64, 256)]), st.sampled_from(REKEY))
def test_walls_near_the_agent_cost_what_dijkstra_costs(seed, connectivity, use_phi, probe,
                                                       rekey_max):
    """Obstacles appear on and around the plan just ahead of a walking agent on 24 x 24
    maps (the case the probe is for): every replan costs what a fresh Dijkstra finds."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((24, 24)) < 0.2
    start, goal = (0, 0), (23, 23)
    blocked[start] = blocked[goal] = False
    phi = grid.phi(blocked) if use_phi else None
    d = DStarLite(blocked, goal, phi=phi, connectivity=connectivity, probe_after=probe[0],
                  probe_cells=probe[1])
    d._state[kernels.S_REKEY_MAX] = rekey_max
    plan = d.plan(start)
    for _ in range(8):
        if not plan.found or len(plan.cells) < 6:
            break
        start = tuple(int(v) for v in plan.cells[2])
        r, c = (int(v) for v in plan.cells[4])
        changed = [(rr, cc) for rr in range(r - 1, r + 2) for cc in range(c - 1, c + 2)
                   if 0 <= rr < 24 and 0 <= cc < 24 and (rr, cc) not in (start, goal)
                   and rng.random() < 0.6]
        for cell in changed:
            blocked[cell] = True
        if use_phi:
            phi = grid.phi(blocked)
        d.update(changed, blocked, phi)
        plan = d.plan(start)
        _same(plan, grid.dijkstra(blocked, start, goal, phi=phi, connectivity=connectivity))


def _assert_keys_are_lower_bounds(d, blocked, phi, start):
    """Each queued key's k1 - km is at most min(g, rhs) plus the true cost from the start
    (networkx's Dijkstra on the planner's integer costs), and a key above the plain one is
    listed as raised."""
    import networkx as nx

    w = blocked.shape[1]
    graph = _cost_graph(d, blocked, phi)
    graph.add_node(start[0] * w + start[1])
    dist = nx.single_source_dijkstra_path_length(graph, start[0] * w + start[1])
    g = np.minimum(d._ib[kernels.R_G], d._ib[kernels.R_RHS])
    km = int(d._state[kernels.S_KM])
    listed = d._ib[kernels.R_RAISED, :int(d._state[kernels.S_N_RAISED])]
    assert sorted(listed) == list(np.flatnonzero(d._bb[kernels.B_RAISED]))
    for i in range(int(d._state[kernels.S_HEAP])):
        u = int(d._ib[kernels.R_HU, i])
        k1 = int(d._ib[kernels.R_HK1, i])
        if u in dist and g[u] < kernels.INF:
            assert k1 - km <= int(g[u]) + dist[u], f"the key of {divmod(u, w)} is too high"
        # a key above the plain one is listed, to be lowered if it stops holding
        plain = int(g[u]) + kernels._h(u // w, u % w, *start, d._unit, d._h_diag,
                                       d._diagonal) + km
        assert k1 <= plain or d._bb[kernels.B_RAISED, u]


def _keys_history(seed, connectivity, density, use_phi=False, rekey_max=REKEY_MAX,
                  p_jump=0.0, p_free=0.0, p_drop=0.0):
    """A 16 x 16 history for the key tests below: after every plan it costs what Dijkstra
    finds, and each queued key's k1 - km is at most min(g, rhs) plus the true cost from the
    start (networkx's Dijkstra on the planner's integer costs). Between plans the agent
    walks part of its plan, obstacles appear around it, and with the given chances it
    jumps to a free cell, a blocked cell near it is freed, or (with phi) the risk around
    it falls."""
    rng = np.random.default_rng(seed)
    n = 16
    blocked = rng.random((n, n)) < density
    start, goal = (0, 0), (n - 1, n - 1)
    blocked[start] = blocked[goal] = False
    scale = np.ones((n, n))
    phi = grid.phi(blocked) * scale if use_phi else None
    d = DStarLite(blocked, goal, phi=phi, connectivity=connectivity, probe_after=2,
                  probe_cells=int(rng.integers(4, 40)))
    d._state[kernels.S_REKEY_MAX] = rekey_max
    for _ in range(12):
        plan = d.plan(start)
        _same(plan, grid.dijkstra(blocked, start, goal, phi=phi, connectivity=connectivity))
        # the scratch rows are left clean (pooled arrays rely on it)
        assert not d._bb[kernels.B_MARK].any() and not d._bb[kernels.B_PS].any()
        assert (d._ib[kernels.R_PD] == kernels.INF).all()
        _assert_keys_are_lower_bounds(d, blocked, phi, start)
        if not plan.found or len(plan.cells) < 8:
            break
        steps = int(rng.integers(1, len(plan.cells) - 3))
        start = tuple(int(v) for v in plan.cells[steps])
        if p_jump and rng.random() < p_jump:
            start = tuple(int(v) for v in rng.choice(np.argwhere(~blocked)))
        r, c = (int(v) for v in plan.cells[steps + 2])
        changed = [(rr, cc) for rr in range(r - 1, r + 2) for cc in range(c - 1, c + 2)
                   if 0 <= rr < n and 0 <= cc < n and (rr, cc) not in (start, goal)
                   and not blocked[rr, cc] and rng.random() < 0.4]
        near = np.argwhere(blocked)
        near = near[np.abs(near - start).max(axis=1) <= 3]  # where it opens shortcuts
        if p_free and rng.random() < p_free and len(near):
            changed.append(tuple(int(v) for v in rng.choice(near)))
        for cell in changed:
            blocked[cell] = not blocked[cell]
        radius = 1
        if use_phi and p_drop and rng.random() < p_drop:
            r, c = start
            scale[max(r - 3, 0):r + 4, max(c - 3, 0):c + 4] *= 0.2
            changed.append(start)  # its state is unchanged: phi is compared around it
            radius = 3
        if use_phi:
            phi = grid.phi(blocked) * scale
        d.update(changed, blocked, phi, phi_radius=radius)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([4, 8]), st.sampled_from([0.25, 0.35]),
       st.booleans(), st.sampled_from(REKEY), st.sampled_from([0.0, 0.3]))
def test_queued_keys_stay_lower_bounds(seed, connectivity, density, use_phi, rekey_max,
                                       p_change):
    """Probe keys kept across plans stay lower bounds while obstacles only appear and the
    agent walks its plan, and plain keys replace them when a cell is freed, phi falls or
    the agent jumps (see "Probe")."""
    _keys_history(seed, connectivity, density, use_phi, rekey_max, p_jump=0.15,
                  p_free=p_change, p_drop=p_change)


@pytest.mark.parametrize("seed, connectivity, density", [
    (4, 8, 0.35), (26, 4, 0.25), (28, 8, 0.25)])
def test_km_covers_walks_longer_than_the_heuristic(seed, connectivity, density):
    """Histories where km grown by the heuristic distance alone (instead of the cost of the
    walk) would leave kept probe keys above the true ones."""
    _keys_history(seed, connectivity, density)


@pytest.mark.parametrize("seed, connectivity, density, p_free", [
    (36, 8, 0.25, 1.0), (117, 8, 0.25, 0.5), (170, 8, 0.35, 0.5)])
def test_freed_cells_replace_kept_probe_keys(seed, connectivity, density, p_free):
    """Histories where probe keys kept past a freed cell next to the agent (a shortcut)
    would be above the true ones."""
    _keys_history(seed, connectivity, density, p_free=p_free)


@pytest.mark.parametrize("change, loose", [
    ("block", False), ("risk up", False), ("free", True), ("risk down", True),
    ("risk down elsewhere", False)])
def test_only_cheaper_moves_mark_kept_probe_keys_for_lowering(change, loose):
    """Kept probe keys stay lower bounds while costs only rise; update() marks them to be
    lowered at the next plan when a cell is freed or phi falls within ``phi_radius`` of a
    changed cell (histories rarely keep a key that a fall would make too high, so this is
    checked here directly)."""
    blocked = np.zeros((8, 8), bool)
    blocked[2, 2] = True
    phi = np.full((8, 8), 2.0)
    d = DStarLite(blocked, (7, 7), phi=phi, connectivity=8)
    d.plan((0, 0))
    cell = (4, 4)
    if change == "block":
        blocked[cell] = True
    elif change == "free":
        blocked[2, 2] = False
        cell = (2, 2)
    elif change == "risk up":
        phi[3:6, 3:6] = 3.0
    else:
        phi[3:6, 3:6] = 1.0
        if change == "risk down elsewhere":
            cell = (0, 7)  # the fall is beyond phi_radius of it: not looked at
    d.update([cell], blocked, phi, phi_radius=1)
    assert d._state[kernels.S_LOOSE] == loose
    d.plan((0, 0))
    assert d._state[kernels.S_LOOSE] == 0


def test_reused_arrays_start_clean():
    """A planner's arrays go to the next planner of the same size; it must not see the old
    search."""
    rng = np.random.default_rng(3)
    for _ in range(4):
        blocked = rng.random((20, 20)) < 0.25
        blocked[0, 0] = blocked[19, 19] = False
        risk = grid.phi(blocked)
        for phi in (None, risk):
            d = DStarLite(blocked, (19, 19), phi=phi, connectivity=8)
            _same(d.plan((0, 0)), grid.dijkstra(blocked, (0, 0), (19, 19), phi=phi,
                                                 connectivity=8))
            d.update([(5, 5)], blocked, phi)
            del d


def test_unit_bits_keep_sums_below_the_limit():
    for side in (1, 15, 64, 256, 512, 1024, 4096):
        for diagonal in (False, True):
            for max_phi in (0.0, 2.0, 15.0, 1000.0):
                bits = unit_bits(side, side, max_phi, diagonal)
                unit = 1 << bits
                length = SQRT2 if diagonal else 1.0
                move = math.ceil(length * (1.0 + max_phi) * unit)
                assert side * side * move + 2 * side * unit <= G_LIMIT
                if bits < 40:  # the next finer unit would not fit
                    finer = 1 << (bits + 1)
                    move = math.ceil(length * (1.0 + max_phi) * finer)
                    assert side * side * move + 2 * side * finer > G_LIMIT
    assert unit_bits(64, 64, 15.0, True) == 40
    assert unit_bits(4096, 4096, 15.0, True) >= 30
    # The largest g + h + km stays below infinity and no sum reaches 2^63.
    assert G_LIMIT + G_LIMIT < kernels.INF and kernels.INF + G_LIMIT + G_LIMIT < 2**63


def test_costs_are_right_with_coarser_units():
    """A large max_phi coarsens the unit; a plan still costs what Dijkstra finds."""
    rng = np.random.default_rng(1)
    blocked = rng.random((30, 30)) < 0.2
    blocked[0, 0] = blocked[29, 29] = False
    risk = grid.phi(blocked) * 100.0
    d = DStarLite(blocked, (29, 29), phi=risk, connectivity=8, max_phi=1e6)
    assert d.units < 2**40
    _same(d.plan((0, 0)), grid.dijkstra(blocked, (0, 0), (29, 29), phi=risk, connectivity=8))


# ----------------------------------------------------------------- validation


def _planner(phi=True, connectivity=4):
    blocked = np.zeros((4, 5), bool)
    blocked[1, 1] = True
    return blocked, DStarLite(blocked, (3, 4), grid.phi(blocked) if phi else None, connectivity)


@pytest.mark.parametrize("blocked, error, match", [
    (np.zeros(5, bool), ValueError, "blocked must be a 2-D"),
    (np.zeros((2, 2, 2), bool), ValueError, "blocked must be a 2-D"),
    (np.zeros((0, 3), bool), ValueError, "blocked must not be empty"),
    (np.zeros((3, 3)), TypeError, "blocked must be a boolean"),
    (np.array([["a", "b"], ["c", "d"]]), TypeError, "blocked must be a boolean"),
    (np.array([[None, 1], [1, None]], dtype=object), TypeError, "blocked must be a boolean"),
])
def test_bad_maps(blocked, error, match):
    with pytest.raises(error, match=match):
        DStarLite(blocked, (0, 0))


def test_integer_maps_are_read_as_nonzero():
    blocked = np.zeros((3, 3), dtype=np.int32)
    blocked[1, :2] = 7
    assert DStarLite(blocked, (2, 0)).plan((0, 0)).cost == 6.0


@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf, 16.0])
def test_bad_phi_in_the_constructor(value):
    blocked = np.zeros((3, 3), bool)
    phi = np.zeros((3, 3))
    phi[1, 2] = value
    with pytest.raises(ValueError, match=r"phi must be finite.*at \(1, 2\)"):
        DStarLite(blocked, (0, 0), phi=phi)


def test_phi_types_and_max_phi():
    blocked = np.zeros((3, 3), bool)
    with pytest.raises(TypeError, match="phi must be a real"):
        DStarLite(blocked, (0, 0), phi=np.full((3, 3), "x"))
    with pytest.raises(TypeError, match="phi must be a real"):
        DStarLite(blocked, (0, 0), phi=np.zeros((3, 3), complex))
    with pytest.raises(ValueError, match="phi has shape"):
        DStarLite(blocked, (0, 0), phi=np.zeros(9))
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="max_phi"):
            DStarLite(blocked, (0, 0), max_phi=bad)
    with pytest.raises(TypeError, match="max_phi"):
        DStarLite(blocked, (0, 0), max_phi="big")
    # Integer phi is fine; so is a phi above 15 with a larger max_phi.
    assert DStarLite(blocked, (0, 0), phi=np.ones((3, 3), int)).plan((0, 2)).cost == 4.0
    d = DStarLite(blocked, (0, 0), phi=np.full((3, 3), 99.0), max_phi=100.0)
    assert d.plan((0, 2)).cost == pytest.approx(200.0)


def test_map_too_large_for_exact_keys():
    with pytest.raises(ValueError, match="too large for exact integer keys"):
        DStarLite(np.zeros((64, 64), bool), (0, 0), max_phi=2.0**40)
    assert MIN_UNIT_BITS >= 20


@pytest.mark.parametrize("cell, match", [
    ((4, 0), "outside"), ((-1, 0), "outside"), ((0, 5), "outside"),
    ((1.5, 0), "pair of ints"), (("a", 0), "pair of ints"), ((0,), "pair of ints"),
    (7, "pair of ints"), (None, "pair of ints"), ((math.nan, 0), "pair of ints"),
])
def test_bad_cells(cell, match):
    blocked, d = _planner()
    with pytest.raises(ValueError, match=match):
        d.plan(cell)
    with pytest.raises(ValueError, match=match):
        DStarLite(blocked, cell)
    with pytest.raises(ValueError, match=match):
        d.update([cell], blocked, grid.phi(blocked))
    with pytest.raises(ValueError, match=match):
        d.cost_to_goal(cell)


def test_whole_floats_and_numpy_ints_are_cells():
    _, d = _planner()
    assert d.plan((np.int64(0), 0.0)).cost == d.plan((0, 0)).cost


@pytest.mark.parametrize("cells, match", [
    (np.array([[0, 0, 0]]), "pairs"),
    (np.array([0, 1]), "pairs"),
    (np.array([[0, 9]]), "outside"),
    (np.array([[-1, 0]]), "outside"),
    (np.array([[0.5, 1.0]]), "pairs of ints"),
    (np.array([["a", "b"]]), "pairs of ints"),
    ([(0, 0), (0, 1, 2)], "pair of ints"),
])
def test_bad_changed_cells(cells, match):
    blocked, d = _planner()
    with pytest.raises(ValueError, match=match):
        d.update(cells, blocked, grid.phi(blocked))


def test_bad_update_arguments_change_nothing():
    blocked, d = _planner()
    start = (0, 0)
    before = d.plan(start).cost
    phi = grid.phi(blocked)
    with pytest.raises(ValueError, match="blocked has shape"):
        d.update([(0, 2)], np.zeros((3, 3), bool), phi)
    with pytest.raises(TypeError, match="blocked must be a boolean"):
        d.update([(0, 2)], blocked.astype(float), phi)
    with pytest.raises(ValueError, match="phi has shape"):
        d.update([(0, 2)], blocked, phi[:2])
    with pytest.raises(TypeError, match="phi must be a real"):
        d.update([(0, 2)], blocked, phi.astype(str))
    with pytest.raises(ValueError, match="phi_radius must be >= 0"):
        d.update([(0, 2)], blocked, phi, phi_radius=-1)
    with pytest.raises(TypeError, match="phi_radius must be an int"):
        d.update([(0, 2)], blocked, phi, phi_radius=1.5)
    # A NaN or negative phi next to a change is refused before anything changes.
    new = blocked.copy()
    new[0, 2] = True
    for value in (math.nan, -1.0, math.inf):
        bad = grid.phi(new)
        bad[0, 3] = value
        with pytest.raises(ValueError, match=r"phi must be finite.*\(0, 3\)"):
            d.update([(0, 2)], new, bad)
    assert d.plan(start).cost == before
    # The planner still works after the refusals.
    d.update([(0, 2)], new, grid.phi(new))
    _same(d.plan(start), grid.dijkstra(new, start, (3, 4), phi=grid.phi(new)))


def test_huge_phi_radius_is_clipped():
    blocked, d = _planner()
    new = blocked.copy()
    new[2, 2] = True
    d.update([(2, 2)], new, grid.phi(new), phi_radius=10**9)
    _same(d.plan((0, 0)), grid.dijkstra(new, (0, 0), (3, 4), phi=grid.phi(new)))


def test_phi_is_ignored_without_risk():
    blocked, d = _planner(phi=False)
    new = blocked.copy()
    new[0, 2] = True
    d.update([(0, 2)], new, "anything")
    _same(d.plan((0, 0)), grid.dijkstra(new, (0, 0), (3, 4)))


def test_every_cell_changed_at_once_with_a_wide_phi_radius():
    rng = np.random.default_rng(7)
    blocked = rng.random((20, 20)) < 0.2
    blocked[0, 0] = blocked[19, 19] = False
    d = DStarLite(blocked, (19, 19), phi=grid.phi(blocked), connectivity=8)
    d.plan((0, 0))
    new = rng.random((20, 20)) < 0.2
    new[0, 0] = new[19, 19] = False
    cells = np.argwhere(np.ones((20, 20), bool))  # all 400, as an array
    d.update(cells, new, grid.phi(new), phi_radius=50)
    _same(d.plan((0, 0)), grid.dijkstra(new, (0, 0), (19, 19), phi=grid.phi(new),
                                        connectivity=8))


@pytest.mark.parametrize("kwargs, error, match", [
    ({"probe_after": -1}, ValueError, "probe_after must be >= 0"),
    ({"probe_after": 2.5}, TypeError, "probe_after must be an int"),
    ({"probe_cells": 0}, ValueError, "probe_cells must be >= 1"),
    ({"probe_cells": "8"}, TypeError, "probe_cells must be an int"),
])
def test_bad_probe_settings(kwargs, error, match):
    with pytest.raises(error, match=match):
        DStarLite(np.zeros((3, 3), bool), (2, 2), **kwargs)


def test_opposite_moves():
    from grid._kernels import DCOL, DROW

    for m in range(8):
        o = kernels.OPPOSITE[m]
        assert (DROW[o], DCOL[o]) == (-DROW[m], -DCOL[m]) and (o >= 4) == (m >= 4)
