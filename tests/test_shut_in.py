"""The shut-in hazard against an independent brute force over networkx graphs, and the
linear-time algorithm and its incremental update against the first implementation."""

from itertools import product

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from grid.shut_in import (
    ShutInRisk,
    _affected_kernel,
    shut_in_probability,
    shut_in_risk,
    update_shut_in_risk,
)
from grid.shut_in_reference import shut_in_probability_reference
from srah_ompl.base.risk import RiskModel


def _free_graph(blocked):
    h, w = blocked.shape
    g = nx.Graph()
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                continue
            g.add_node((r, c))
            for rr, cc in ((r + 1, c), (r, c + 1)):
                if rr < h and cc < w and not blocked[rr, cc]:
                    g.add_edge((r, c), (rr, cc))
    return g


def _brute_probability(blocked, goal, q):
    """Enumerate every blocked subset of each cell's ring and ask networkx for a path."""
    h, w = blocked.shape
    out = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if blocked[r, c] or (r, c) == tuple(goal):
                continue
            ring = [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
                    if (dr, dc) != (0, 0) and 0 <= r + dr < h and 0 <= c + dc < w
                    and not blocked[r + dr, c + dc] and (r + dr, c + dc) != tuple(goal)]
            p = 0.0
            for bits in product((0, 1), repeat=len(ring)):
                b = blocked.copy()
                for cell, bit in zip(ring, bits):
                    if bit:
                        b[cell] = True
                if not nx.has_path(_free_graph(b), (r, c), tuple(goal)):
                    k = sum(bits)
                    p += q ** k * (1 - q) ** (len(ring) - k)
            out[r, c] = p
    return out


maps = arrays(np.bool_, st.tuples(st.integers(1, 5), st.integers(1, 5)),
              elements=st.booleans())


@settings(max_examples=40, deadline=None)
@given(maps, st.integers(0, 24), st.sampled_from([0.06, 0.3, 0.5, 1.0]))
def test_matches_brute_force(blocked, goal_index, q):
    h, w = blocked.shape
    goal = divmod(goal_index % (h * w), w)
    blocked = blocked.copy()
    blocked[goal] = False
    np.testing.assert_allclose(shut_in_probability(blocked, goal, q),
                               _brute_probability(blocked, goal, q), atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(arrays(np.bool_, (6, 6), elements=st.booleans()), st.floats(0.0, 1.0))
def test_probability_properties(blocked, q):
    blocked = blocked.copy()
    blocked[5, 5] = False
    p = shut_in_probability(blocked, (5, 5), q)
    assert np.all((p >= 0) & (p <= 1 + 1e-12))
    assert np.all(p[blocked] == 0) and p[5, 5] == 0
    g = _free_graph(blocked)
    for r, c in zip(*np.nonzero(~blocked)):
        if (r, c) != (5, 5) and not nx.has_path(g, (r, c), (5, 5)):
            assert p[r, c] == 1.0  # already cut off


@settings(max_examples=30, deadline=None)
@given(arrays(np.bool_, (6, 6), elements=st.booleans()),
       st.floats(0.0, 0.5), st.floats(0.0, 0.5))
def test_monotone_in_q(blocked, q1, q2):
    blocked = blocked.copy()
    blocked[0, 0] = False
    lo, hi = sorted((q1, q2))
    assert np.all(shut_in_probability(blocked, (0, 0), lo)
                  <= shut_in_probability(blocked, (0, 0), hi) + 1e-12)


@settings(max_examples=30, deadline=None)
@given(arrays(np.bool_, (5, 7), elements=st.booleans()), st.floats(0.0, 100.0))
def test_risk_raster_and_model(blocked, scale):
    blocked = blocked.copy()
    blocked[4, 6] = False
    risk = shut_in_risk(blocked, (4, 6), 0.15, scale)
    assert risk.dtype == np.float64 and np.all(risk >= 0) and np.all(np.isfinite(risk))
    assert np.all(risk[blocked] == 0)
    model = ShutInRisk((4, 6), q=0.15, scale=scale)
    full = model.full(blocked)
    np.testing.assert_array_equal(full, risk)
    b2 = blocked.copy()
    b2[2, 3] = not b2[2, 3]
    np.testing.assert_array_equal(model.update(full, b2, [(2, 3)]), model.full(b2))


def test_corridor_hazard_is_q():
    b = np.ones((3, 7), bool)
    b[1, :] = False
    p = shut_in_probability(b, (1, 6), 0.2)
    np.testing.assert_allclose(p[1, :5], 0.2)
    assert p[1, 5] == 0.0  # next to the goal, which no event can block


def test_rejects_bad_arguments():
    with pytest.raises(ValueError):
        shut_in_probability(np.zeros((3, 3), bool), (0, 0), q=1.5)
    with pytest.raises(ValueError):
        shut_in_probability(np.zeros((3, 3), bool), (5, 0))
    with pytest.raises(ValueError):
        shut_in_risk(np.zeros((3, 3), bool), (0, 0), scale=-1.0)


# --- the linear-time algorithm against the first implementation (one labelling per cell) ---

def _kind_map(kind: str, h: int, w: int, seed: int, density: float) -> np.ndarray:
    """A random map of one kind: scattered obstacles, rooms with doors, or corridors."""
    rng = np.random.default_rng(seed)
    if kind == "random":
        return rng.random((h, w)) < density
    b = np.zeros((h, w), bool)
    if kind == "rooms":  # walls every few cells, each wall with a door or two
        for r in range(int(rng.integers(1, 4)), h, int(rng.integers(2, 5))):
            b[r, :] = True
            b[r, rng.integers(0, w, size=int(rng.integers(0, 3)))] = False
        for c in range(int(rng.integers(1, 4)), w, int(rng.integers(2, 5))):
            b[:, c] = True
            b[rng.integers(0, h, size=int(rng.integers(0, 3))), c] = False
    else:  # corridors: blocked everywhere but a few random walks
        b[:] = True
        for _ in range(int(rng.integers(1, 4))):
            r, c = int(rng.integers(h)), int(rng.integers(w))
            for _ in range(int(rng.integers(1, 3 * (h + w)))):
                b[r, c] = False
                dr, dc = ((1, 0), (-1, 0), (0, 1), (0, -1))[int(rng.integers(4))]
                r, c = min(max(r + dr, 0), h - 1), min(max(c + dc, 0), w - 1)
    return b | (rng.random((h, w)) < density / 4)


kinded_maps = st.builds(_kind_map, st.sampled_from(["random", "rooms", "corridors"]),
                        st.integers(1, 14), st.integers(1, 14), st.integers(0, 2**32 - 1),
                        st.sampled_from([0.0, 0.1, 0.2, 0.35, 0.5]))


@settings(max_examples=300, deadline=None)
@given(kinded_maps, st.integers(0, 195), st.sampled_from([0.2, 0.06, 0.3, 0.5, 1.0, 0.0]),
       st.sampled_from(["free", "walled in", "blocked"]))
def test_linear_time_hazard_equals_the_reference_to_the_bit(blocked, goal_index, q, goal_kind):
    h, w = blocked.shape
    goal = divmod(goal_index % (h * w), w)
    blocked = blocked.copy()
    blocked[goal] = goal_kind == "blocked"
    if goal_kind == "walled in":  # the goal cut off from every other cell
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if 0 <= goal[0] + dr < h and 0 <= goal[1] + dc < w:
                blocked[goal[0] + dr, goal[1] + dc] = True
    np.testing.assert_array_equal(shut_in_probability(blocked, goal, q),
                                  shut_in_probability_reference(blocked, goal, q))


@pytest.mark.parametrize("seed", range(4))
def test_linear_time_hazard_equals_the_reference_on_larger_maps(seed):
    rng = np.random.default_rng(seed)
    for kind in ("random", "rooms", "corridors"):
        b = _kind_map(kind, 24, 31, int(rng.integers(2**32)), 0.25)
        goal = (int(rng.integers(24)), int(rng.integers(31)))
        b[goal] = False
        np.testing.assert_array_equal(shut_in_probability(b, goal),
                                      shut_in_probability_reference(b, goal))


@settings(max_examples=150, deadline=None)
@given(kinded_maps, st.integers(0, 195), st.integers(0, 2**32 - 1), st.integers(1, 6))
def test_incremental_hazard_equals_the_full_one_after_random_events(blocked, goal_index,
                                                                    seed, events):
    h, w = blocked.shape
    goal = divmod(goal_index % (h * w), w)
    blocked = blocked.copy()
    blocked[goal] = False
    rng = np.random.default_rng(seed)
    model = ShutInRisk(goal)
    risk = model.full(blocked)
    for _ in range(events):
        cells = [(int(rng.integers(h)), int(rng.integers(w))) for _ in range(int(rng.integers(1, 4)))]
        for cell in cells:
            if cell != goal and rng.random() < 0.9:  # some listed cells keep their state
                blocked[cell] = not blocked[cell]
        model.update(risk, blocked, cells)
        np.testing.assert_array_equal(risk, shut_in_risk(blocked, goal))


def test_update_after_the_goal_itself_changed_equals_the_full_field():
    before = np.array([[1, 0, 1, 1, 1], [0, 0, 0, 1, 0], [0, 1, 0, 0, 0]], bool)
    risk = shut_in_risk(before, (0, 0))  # the goal blocked: every cell cut off
    after = before.copy()
    after[0, 0] = after[2, 1] = False
    update_shut_in_risk(risk, after, [(0, 0), (2, 1)], (0, 0))
    np.testing.assert_array_equal(risk, shut_in_risk(after, (0, 0)))
    update_shut_in_risk(risk, before, [(0, 0), (2, 1)], (0, 0))
    np.testing.assert_array_equal(risk, shut_in_risk(before, (0, 0)))


def test_incremental_update_recomputes_little_for_an_event_in_the_open():
    b = np.zeros((40, 40), bool)
    b[20, 20] = True
    mark = np.zeros(b.shape, bool)
    count = _affected_kernel(b, np.array([[20, 20]]), 39, 39, mark)
    assert count == 25 and mark[18:23, 18:23].all()  # the 5 x 5 box around the new obstacle


def test_risk_model_updates_the_shut_in_raster_incrementally():
    b = _kind_map("rooms", 12, 12, 7, 0.1)
    b[11, 11] = False
    model = RiskModel("shut-in")
    risk = model.full(b, (11, 11))
    b[3, 4] = not b[3, 4]
    model.update(risk, b, [(3, 4)], (11, 11))
    np.testing.assert_array_equal(risk, shut_in_risk(b, (11, 11)))
    with pytest.raises(ValueError, match="goal"):
        model.update(risk, b, [(3, 4)])


def test_update_rejects_a_raster_of_another_shape():
    with pytest.raises(ValueError, match="update_shut_in_risk: risk"):
        update_shut_in_risk(np.zeros((2, 2)), np.zeros((3, 3), bool), [(0, 0)], (2, 2))
    with pytest.raises(ValueError, match="outside"):
        update_shut_in_risk(np.zeros((3, 3)), np.zeros((3, 3), bool), [(5, 0)], (2, 2))


def test_one_component_shortcuts_agree_with_the_face_walks():
    """Cells whose obstacle components show one outside component (no two runs of blocked
    loop cells with one label have outer cells on both of their arcs) are looked up by ring:
    the face walks must find one component there too."""
    import grid.shut_in as s
    from grid.clairvoyant import _goal_distance
    from grid.face_walks import _exits

    rng = np.random.default_rng(3)
    work = [np.empty(n, np.int64) for n in (12, 12, 12, 16, 12, 16, 8)]
    shortcut = 0
    for _ in range(60):
        h, w = (int(v) for v in rng.integers(3, 14, 2))
        b = _kind_map(["random", "rooms", "corridors"][_ % 3], h, w, int(rng.integers(2**32)),
                      float(rng.uniform(0, 0.5)))
        goal = (int(rng.integers(h)), int(rng.integers(w)))
        b[goal] = False
        walk = np.full(4 * h * w, -1, np.int64)
        pos, length, n_walks = np.empty_like(walk), np.empty_like(walk), np.zeros(1, np.int64)
        exits = _exits(b)
        depth = np.empty((h, w), np.int64)
        _goal_distance(b, *goal, depth)
        label = s._obstacle_labels(b)
        loop_off = s._LOOP_DR * (w + 4) + s._LOOP_DC
        memo = s._memo(0.2)
        pad = np.ones((h + 4, w + 4), bool)
        pad[2:-2, 2:-2] = b
        for r, c in zip(*np.nonzero(~b)):
            pat = sum(1 << ((dr + 2) * 5 + 2 - dc) for dr in range(-2, 3) for dc in range(-2, 3)
                      if not pad[r + 2 + dr, c + 2 + dc])
            loop = sum(int(pad[r + 2 + dr, c + 2 + dc]) << t
                       for t, (dr, dc) in enumerate(zip(s._LOOP_DR, s._LOOP_DC)))
            _, one = s._cell_probability(b, r, c, pat, *goal, 0.2, walk, pos, length, n_walks,
                                         exits, depth, *memo[:3], s._TABLES, s._ORTH_MASK, *work,
                                         False, *memo[3:])
            held = 0  # the loop slots of the free outer cells of free ring cells
            for k, t in zip(s._OUT_RING, s._OUT_SLOT):
                if not (pad[r + 2 + s._RING_DR[k], c + 2 + s._RING_DC[k]]
                        or pad[r + 2 + s._LOOP_DR[t], c + 2 + s._LOOP_DC[t]]):
                    held |= 1 << int(t)
            if s._one_outside(label, (r + 2) * (w + 4) + c + 2, loop_off, loop, held,
                              np.empty(8, np.int64)):
                shortcut += 1
                assert one
    assert shortcut > 1000


@settings(max_examples=120, deadline=None)
@given(kinded_maps, st.integers(0, 195), st.integers(0, 2**32 - 1), st.integers(2, 12))
def test_repaired_distances_and_components_give_the_full_field(blocked, goal_index, seed,
                                                               events):
    """Updates one after another, each repairing what the last one kept (the full field
    keeps nothing): blockings and freeings anywhere (the border, beside the goal, the goal
    itself blocked and freed, several at once, some listed cells unchanged); the kept goal
    distances equal a fresh BFS and the field the full one, to the bit."""
    import grid.shut_in as s
    from grid.clairvoyant import _goal_distance

    h, w = blocked.shape
    goal = divmod(goal_index % (h * w), w)
    blocked = blocked.copy()
    blocked[goal] = False
    rng = np.random.default_rng(seed)
    s._KEPT.clear()
    risk = shut_in_risk(blocked, goal)
    for _ in range(events):
        cells = []
        for _ in range(int(rng.integers(1, 5))):
            if rng.random() < 0.3:  # a border cell
                t = int(rng.integers(h * w))
                cell = [(0, t % w), (h - 1, t % w), (t % h, 0), (t % h, w - 1)][t % 4]
            elif rng.random() < 0.1:  # the goal itself
                cell = goal
            elif cells and rng.random() < 0.5:  # next to the last one
                cell = (min(max(cells[-1][0] + int(rng.integers(-1, 2)), 0), h - 1),
                        min(max(cells[-1][1] + int(rng.integers(-1, 2)), 0), w - 1))
            else:
                cell = (int(rng.integers(h)), int(rng.integers(w)))
            cells.append(cell)
        for cell in set(cells):
            if rng.random() < (0.85 if cell != goal else 0.5):
                blocked[cell] = not blocked[cell]
        update_shut_in_risk(risk, blocked, cells, goal)
        np.testing.assert_array_equal(risk, shut_in_risk(blocked, goal))
        depth = np.empty((h, w), np.int64)
        _goal_distance(blocked, *goal, depth)
        if (h, w, *goal) in s._KEPT:  # (not after the goal changed or while it is blocked)
            np.testing.assert_array_equal(s._KEPT[(h, w, *goal)][1], depth)


def test_an_update_that_misses_a_change_rebuilds_what_it_kept():
    """The kept map differs from the new one outside the listed cells: the distances and
    components are rebuilt, not repaired from a map that is not the caller's."""
    b = np.zeros((8, 8), bool)
    risk = shut_in_risk(b, (7, 7))
    update_shut_in_risk(risk, b, [(0, 0)], (7, 7))  # keeps the open map
    b[3, 0:7] = True  # a wall, not reported ...
    risk = shut_in_risk(b, (7, 7))
    b[5, 5] = True    # ... and one reported cell
    update_shut_in_risk(risk, b, [(5, 5)], (7, 7))
    np.testing.assert_array_equal(risk, shut_in_risk(b, (7, 7)))


def test_the_kept_maps_are_bounded(monkeypatch):
    """Beyond the cell budget the oldest kept map goes; updates stay exact."""
    import grid.shut_in as s

    monkeypatch.setattr(s, "_KEPT_CELLS", 100)
    s._KEPT.clear()
    maps = {shape: _kind_map("rooms", *shape, 3, 0.2) for shape in ((8, 9), (9, 8))}
    risks = {}
    for shape, b in maps.items():
        b[0, 0] = False
        risks[shape] = shut_in_risk(b, (0, 0))
    for step in range(4):
        for shape, b in maps.items():
            cell = (3 + step, 4)
            b[cell] = not b[cell]
            update_shut_in_risk(risks[shape], b, [cell], (0, 0))
            np.testing.assert_array_equal(risks[shape], shut_in_risk(b, (0, 0)))
            assert list(s._KEPT) == [(*shape, 0, 0)]


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 255), st.integers(0, 255), st.lists(st.integers(0, 255), min_size=8,
                                                           max_size=8),
       st.sampled_from([0.2, 0.1, 0.35]))
def test_rings_without_linked_cells_outside_the_goals_component_use_the_table(
        open_mask, goal_bits, singles, q):
    """A ring whose components other than the goal's touch it at one cell each (the goal
    outside the box) has, by the general enumeration, the value of the one-component ring
    whose joined cells are the goal's: to the bit."""
    import grid.shut_in as s

    goal_ring = open_mask & goal_bits
    via = np.zeros(8, np.int64)
    for k in range(8):
        if (goal_ring >> k) & 1:
            via[k] = goal_ring
        elif (open_mask >> k) & 1 and singles[k] & 1:
            via[k] = 1 << k  # a component of its own
    memo = s._memo(q)
    rings, ring_of = memo[3], memo[4]
    table = rings[ring_of[s._TRIT[open_mask] + s._TRIT[goal_ring] + s._RINGS]]
    general = s._ring_cut_probability(open_mask, open_mask, goal_ring, via, q, s._ORTH_MASK)
    assert np.float64(table).tobytes() == np.float64(general).tobytes()


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255),
       st.lists(st.integers(0, 255), min_size=8, max_size=8), st.sampled_from([0.2, 0.1, 0.35]))
def test_rings_with_one_linking_component_besides_the_goals_use_the_table(
        open_mask, goal_bits, linked_bits, singles, q):
    """A ring whose free cells outside the goal's component share one other component (or
    one of their own each; the goal outside the box; the two components may share corner
    cells, which have two outer cells) has, by the general enumeration, the value of the
    one-linked table (_one_linked_rings): to the bit."""
    import grid.shut_in as s

    goal_ring = open_mask & goal_bits
    linked = open_mask & ~(goal_ring & s._ORTH_MASK) & linked_bits
    via = np.zeros(8, np.int64)
    for k in range(8):
        if (goal_ring >> k) & 1:
            via[k] = goal_ring | (linked if (linked >> k) & 1 else 0)
        elif (linked >> k) & 1:
            via[k] = linked
        elif (open_mask >> k) & 1 and singles[k] & 1:
            via[k] = 1 << k  # a component of its own
    memo = s._memo(q)
    rings, ring_of = memo[3], memo[4]
    i = (2 * s._RINGS + s._LINK_WEIGHT[open_mask] + s._LINK_WEIGHT[goal_ring]
         + 2 * s._LINK_WEIGHT[linked])
    general = s._ring_cut_probability(open_mask, open_mask, goal_ring, via, q, s._ORTH_MASK)
    assert np.float64(rings[ring_of[i]]).tobytes() == np.float64(general).tobytes()
