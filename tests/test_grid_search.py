"""Tests for grid.search: costs against networkx references, path validity, greedy planners."""

from __future__ import annotations

import doctest
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import grid.search
from grid import (
    Plan,
    _kernels,
    astar,
    bfs,
    dijkstra,
    greedy_best_first,
    greedy_walk,
    phi,
)

SETTINGS = settings(max_examples=150, deadline=None, database=None)

ORTHOGONAL = [(1, 0), (0, 1), (-1, 0), (0, -1)]
DIAGONAL = [(1, 1), (-1, 1), (-1, -1), (1, -1)]


@st.composite
def problems(draw, max_side: int = 12, max_density: float = 0.5):
    """A random map with two free cells (possibly equal, possibly disconnected)."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    density = draw(st.floats(0.0, max_density))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((h, w)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    return blocked, tuple(map(int, free[i])), tuple(map(int, free[j]))


def moves(connectivity: int) -> list[tuple[int, int]]:
    return ORTHOGONAL + (DIAGONAL if connectivity == 8 else [])


def legal(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int], connectivity: int) -> bool:
    """Whether a -> b is one legal move: in bounds, onto a free cell, no corner cutting."""
    h, w = blocked.shape
    dr, dc = b[0] - a[0], b[1] - a[1]
    if (dr, dc) not in moves(connectivity):
        return False
    if not (0 <= b[0] < h and 0 <= b[1] < w) or blocked[b]:
        return False
    if dr and dc:
        return not blocked[a[0] + dr, a[1]] and not blocked[a[0], a[1] + dc]
    return True


def reference_graph(
    blocked: np.ndarray, risk: np.ndarray | None = None, connectivity: int = 4
) -> nx.DiGraph:
    """The move graph built cell by cell, weight = length * (1 + risk[target])."""
    h, w = blocked.shape
    graph = nx.DiGraph()
    for r in range(h):
        for c in range(w):
            if blocked[r, c]:
                continue
            graph.add_node((r, c))
            for dr, dc in moves(connectivity):
                t = (r + dr, c + dc)
                if legal(blocked, (r, c), t, connectivity):
                    length = math.hypot(dr, dc)
                    extra = 0.0 if risk is None else risk[t]
                    graph.add_edge((r, c), t, weight=length * (1.0 + extra))
    return graph


def reference_cost(graph: nx.DiGraph, start, goal, weighted: bool = True) -> float:
    try:
        if weighted:
            return nx.dijkstra_path_length(graph, start, goal, weight="weight")
        return float(nx.shortest_path_length(graph, start, goal))
    except nx.NetworkXNoPath:
        return math.inf


def path_cost(
    blocked: np.ndarray,
    plan: Plan,
    start,
    goal,
    connectivity: int = 4,
    risk: np.ndarray | None = None,
) -> float:
    """Check that plan.cells is a legal path from start to goal and return its cost."""
    cells = [tuple(map(int, rc)) for rc in plan.cells]
    assert plan.cells.dtype == np.int64 and plan.cells.shape == (len(cells), 2)
    assert cells[0] == start and cells[-1] == goal
    assert all(not blocked[rc] for rc in cells)
    total = 0.0
    for a, b in zip(cells, cells[1:]):
        assert legal(blocked, a, b, connectivity), f"illegal move {a} -> {b}"
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        total += length * (1.0 + (0.0 if risk is None else risk[b]))
    return total


def close(a: float, b: float) -> bool:
    return a == b or math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


@SETTINGS
@given(problems(), st.sampled_from([4, 8]))
def test_bfs_finds_a_path_with_the_fewest_moves(problem, connectivity):
    blocked, start, goal = problem
    plan = bfs(blocked, start, goal, connectivity=connectivity)
    hops = reference_cost(reference_graph(blocked, None, connectivity), start, goal, False)
    if math.isinf(hops):
        assert not plan.found and plan.cost == math.inf
        return
    assert len(plan.cells) - 1 == hops
    assert close(plan.cost, path_cost(blocked, plan, start, goal, connectivity))
    if connectivity == 4:
        assert plan.cost == hops


@SETTINGS
@given(problems(), st.booleans(), st.sampled_from([4, 8]))
def test_dijkstra_cost_equals_networkx_shortest_path_cost(problem, with_phi, connectivity):
    blocked, start, goal = problem
    risk = phi(blocked) if with_phi else None
    plan = dijkstra(blocked, start, goal, phi=risk, connectivity=connectivity)
    expected = reference_cost(reference_graph(blocked, risk, connectivity), start, goal)
    assert plan.found == (not math.isinf(expected))
    assert close(plan.cost, expected)
    if plan.found:
        assert close(plan.cost, path_cost(blocked, plan, start, goal, connectivity, risk))


@SETTINGS
@given(problems(), st.booleans(), st.sampled_from([4, 8]))
def test_astar_with_unit_weight_is_optimal(problem, with_phi, connectivity):
    blocked, start, goal = problem
    risk = phi(blocked) if with_phi else None
    plan = astar(blocked, start, goal, phi=risk, connectivity=connectivity)
    optimum = dijkstra(blocked, start, goal, phi=risk, connectivity=connectivity)
    assert plan.found == optimum.found
    assert close(plan.cost, optimum.cost)


@SETTINGS
@given(problems(), st.sampled_from([1.2, 2.0, 5.0]), st.sampled_from([4, 8]))
def test_weighted_astar_costs_at_most_weight_times_the_optimum(problem, weight, connectivity):
    blocked, start, goal = problem
    risk = phi(blocked)
    plan = astar(blocked, start, goal, weight=weight, phi=risk, connectivity=connectivity)
    optimum = dijkstra(blocked, start, goal, phi=risk, connectivity=connectivity)
    assert plan.found == optimum.found
    if plan.found:
        assert optimum.cost - 1e-9 <= plan.cost <= weight * optimum.cost + 1e-9
        assert close(plan.cost, path_cost(blocked, plan, start, goal, connectivity, risk))


@SETTINGS
@given(problems(max_density=0.4), st.booleans(), st.sampled_from([1.0, 0.5, 0.0]))
def test_eight_connected_astar_matches_brute_force_octile_dijkstra(problem, with_phi, weight):
    blocked, start, goal = problem
    risk = phi(blocked) if with_phi else None
    plan = astar(blocked, start, goal, weight=weight, phi=risk, connectivity=8)
    expected = reference_cost(reference_graph(blocked, risk, 8), start, goal)
    assert close(plan.cost, expected)
    if plan.found:
        assert close(plan.cost, path_cost(blocked, plan, start, goal, 8, risk))


@SETTINGS
@given(problems(), st.sampled_from([4, 8]))
def test_every_planner_returns_a_legal_path_whose_cost_is_its_move_sum(problem, connectivity):
    blocked, start, goal = problem
    risk = phi(blocked)
    conn = {"connectivity": connectivity}
    plans = {
        "bfs": (bfs(blocked, start, goal, **conn), None),
        "astar": (astar(blocked, start, goal, weight=2.0, phi=risk, **conn), risk),
        "dijkstra": (dijkstra(blocked, start, goal, **conn), None),
        "greedy": (greedy_best_first(blocked, start, goal, **conn), None),
    }
    if connectivity == 4:
        plans["walk"] = (greedy_walk(blocked, start, goal), None)
    for name, (plan, cell_risk) in plans.items():
        if plan.found:
            cost = path_cost(blocked, plan, start, goal, connectivity, cell_risk)
            assert close(plan.cost, cost), name
            assert plan.expanded >= (0 if name == "walk" else 1), name
        else:
            assert plan.cells is None and plan.cost == math.inf, name


@SETTINGS
@given(problems(max_density=0.6), st.sampled_from([4, 8]))
def test_greedy_best_first_finds_a_path_exactly_when_one_exists(problem, connectivity):
    blocked, start, goal = problem
    plan = greedy_best_first(blocked, start, goal, connectivity=connectivity)
    assert plan.found == nx.has_path(reference_graph(blocked, None, connectivity), start, goal)


@SETTINGS
@given(problems(max_density=0.4))
def test_a_successful_greedy_walk_only_steps_onto_new_cells(problem):
    blocked, start, goal = problem
    plan = greedy_walk(blocked, start, goal)
    if plan.found:
        cells = [tuple(rc) for rc in plan.cells.tolist()]
        assert len(set(cells)) == len(cells)
        assert plan.cost == plan.expanded == len(cells) - 1
        assert bfs(blocked, start, goal).cost <= plan.cost


def test_start_equal_to_goal_gives_a_one_cell_plan_of_cost_zero():
    blocked = np.zeros((3, 3), bool)
    for plan in (
        bfs(blocked, (1, 1), (1, 1)),
        astar(blocked, (1, 1), (1, 1), phi=phi(blocked)),
        dijkstra(blocked, (1, 1), (1, 1)),
        greedy_best_first(blocked, (1, 1), (1, 1)),
        greedy_walk(blocked, (1, 1), (1, 1)),
    ):
        assert plan.found and plan.cost == 0.0
        assert plan.cells.tolist() == [[1, 1]]


def test_no_path_is_returned_as_a_value_not_raised():
    blocked = np.zeros((3, 5), bool)
    blocked[:, 2] = True
    for plan in (
        bfs(blocked, (0, 0), (0, 4)),
        astar(blocked, (0, 0), (0, 4), weight=1.2, phi=phi(blocked)),
        dijkstra(blocked, (0, 0), (0, 4), connectivity=8),
        greedy_best_first(blocked, (0, 0), (0, 4)),
        greedy_walk(blocked, (0, 0), (0, 4)),
    ):
        assert not plan.found
        assert plan.cells is None and plan.cost == math.inf
    # Left of the wall are 6 free cells, and all of them are expanded before giving up.
    assert astar(blocked, (0, 0), (0, 4)).expanded == 6


def test_astar_breaks_f_ties_towards_the_goal_then_first_in_first_out():
    # On an open map every cell on a monotone path has f = 4. Preferring the smaller h goes
    # deep at once; the FIFO counter then prefers the first generated neighbour, (+1, 0).
    plan = astar(np.zeros((3, 3), bool), (0, 0), (2, 2))
    assert plan.cells.tolist() == [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]]
    assert plan.expanded == 5


def test_greedy_walk_fails_in_a_dead_end_that_a_planner_escapes():
    blocked = np.zeros((3, 5), bool)
    blocked[1, 1:4] = True
    blocked[0, 3] = True
    # The walk is lured along row 0 into the pocket at (0, 2).
    plan = greedy_walk(blocked, (0, 0), (0, 4))
    assert not plan.found and plan.cost == math.inf and plan.expanded == 2
    assert astar(blocked, (0, 0), (0, 4)).cost == 8.0


def test_greedy_walk_goes_straight_down_a_corridor():
    plan = greedy_walk(np.zeros((1, 6), bool), (0, 0), (0, 5))
    assert plan.cells.tolist() == [[0, c] for c in range(6)]
    assert plan.cost == 5.0 and plan.expanded == 5


def test_greedy_walk_breaks_ties_in_the_fixed_neighbour_order():
    blocked = np.zeros((3, 3), bool)
    # (+1, 0) before (0, +1).
    assert greedy_walk(blocked, (0, 0), (2, 2)).cells.tolist() == [
        [0, 0], [1, 0], [2, 0], [2, 1], [2, 2]
    ]
    # (0, +1) before (-1, 0).
    assert greedy_walk(blocked, (2, 0), (0, 2)).cells.tolist() == [
        [2, 0], [2, 1], [2, 2], [1, 2], [0, 2]
    ]
    # (-1, 0) before (0, -1).
    assert greedy_walk(blocked, (2, 2), (0, 0)).cells.tolist() == [
        [2, 2], [1, 2], [0, 2], [0, 1], [0, 0]
    ]


def test_greedy_walk_gives_up_after_max_steps_moves():
    corridor = np.zeros((1, 6), bool)
    short = greedy_walk(corridor, (0, 0), (0, 5), max_steps=4)
    assert not short.found and short.expanded == 4
    assert greedy_walk(corridor, (0, 0), (0, 5), max_steps=5).found


def test_greedy_best_first_heads_for_the_goal_before_exploring():
    blocked = np.zeros((5, 5), bool)
    blocked[2, 1:] = True
    plan = greedy_best_first(blocked, (0, 4), (4, 4))
    assert plan.found
    assert close(plan.cost, path_cost(blocked, plan, (0, 4), (4, 4)))
    assert plan.expanded < dijkstra(blocked, (0, 4), (4, 4)).expanded


def test_diagonal_moves_do_not_cut_corners():
    blocked = np.array([[False, True], [True, False]])
    assert not astar(blocked, (0, 0), (1, 1), connectivity=8).found
    blocked[0, 1] = False
    plan = astar(blocked, (0, 0), (1, 1), connectivity=8)
    assert plan.cost == 2.0 and len(plan.cells) == 3


@pytest.mark.parametrize(
    "planner", [bfs, astar, dijkstra, greedy_best_first, greedy_walk], ids=lambda f: f.__name__
)
def test_a_blocked_start_is_rejected_naming_the_start(planner):
    blocked = np.zeros((4, 4), bool)
    blocked[1, 2] = True
    with pytest.raises(ValueError, match=r"start \(1, 2\) is blocked"):
        planner(blocked, (1, 2), (3, 3))


@pytest.mark.parametrize(
    "planner", [bfs, astar, dijkstra, greedy_best_first, greedy_walk], ids=lambda f: f.__name__
)
@pytest.mark.parametrize("goal", [(4, 0), (0, -1), (-1, 2)])
def test_a_goal_outside_the_map_is_rejected_naming_the_goal(planner, goal):
    with pytest.raises(ValueError, match=r"goal .* is outside the 4 x 3 map"):
        planner(np.zeros((4, 3), bool), (0, 0), goal)


def test_a_blocked_goal_and_a_malformed_cell_are_rejected():
    blocked = np.zeros((3, 3), bool)
    blocked[2, 2] = True
    with pytest.raises(ValueError, match=r"goal \(2, 2\) is blocked"):
        astar(blocked, (0, 0), (2, 2))
    with pytest.raises(ValueError, match="start must be a"):
        astar(blocked, (0, 0, 0), (1, 1))


@pytest.mark.parametrize("planner", [bfs, astar, dijkstra, greedy_best_first])
@pytest.mark.parametrize("connectivity", [0, 6, 16, "8"])
def test_an_unknown_connectivity_is_rejected(planner, connectivity):
    with pytest.raises(ValueError, match="connectivity must be 4 or 8"):
        planner(np.zeros((3, 3), bool), (0, 0), (2, 2), connectivity=connectivity)


def test_a_map_that_is_not_2d_is_rejected():
    with pytest.raises(ValueError, match="blocked must be a 2-D array"):
        astar(np.zeros((2, 3, 3), bool), (0, 0), (1, 1))


@pytest.mark.parametrize("weight", [-0.5, math.inf, math.nan])
def test_a_negative_or_non_finite_weight_is_rejected(weight):
    with pytest.raises(ValueError, match="weight must be finite and >= 0"):
        astar(np.zeros((3, 3), bool), (0, 0), (2, 2), weight=weight)


def test_phi_of_the_wrong_shape_or_with_negative_values_is_rejected():
    blocked = np.zeros((3, 3), bool)
    with pytest.raises(ValueError, match="phi has shape"):
        astar(blocked, (0, 0), (2, 2), phi=np.zeros((3, 4)))
    bad = np.zeros((3, 3))
    bad[1, 0] = -1.0
    with pytest.raises(ValueError, match="phi must be >= 0"):
        dijkstra(blocked, (0, 0), (2, 2), phi=bad)
    with pytest.raises(ValueError, match="max_steps must be >= 0"):
        greedy_walk(blocked, (0, 0), (2, 2), max_steps=-1)


def test_maps_given_as_lists_ints_or_strided_views_are_accepted():
    plan = astar([[0, 0, 0], [1, 1, 0], [0, 0, 0]], (0, 0), (2, 0), phi=np.zeros((3, 3), int))
    assert plan.cost == 6.0
    blocked = np.zeros((6, 6), bool)
    blocked[2, :5] = True
    risk = phi(blocked)
    view = astar(blocked[::-1].T, (0, 0), (0, 5), phi=risk[::-1].T)
    copy = astar(blocked[::-1].T.copy(), (0, 0), (0, 5), phi=risk[::-1].T.copy())
    assert np.array_equal(view.cells, copy.cells) and view.cost == copy.cost


def test_repeated_calls_return_identical_paths():
    rng = np.random.default_rng(7)
    blocked = rng.random((40, 40)) < 0.25
    blocked[0, 0] = blocked[39, 39] = False
    risk = phi(blocked)
    other = rng.random((90, 70)) < 0.2
    other[0, 0] = other[89, 69] = False
    for planner, kwargs in [
        (astar, {"weight": 1.2, "phi": risk}),
        (astar, {"connectivity": 8}),
        (dijkstra, {"phi": risk}),
        (bfs, {}),
        (greedy_best_first, {}),
        (greedy_walk, {}),
    ]:
        first = planner(blocked, (0, 0), (39, 39), **kwargs)
        # A search on a larger map in between reallocates and reuses the search buffers.
        astar(other, (0, 0), (89, 69), phi=phi(other))
        second = planner(blocked, (0, 0), (39, 39), **kwargs)
        assert first.found == second.found
        if first.found:
            assert np.array_equal(first.cells, second.cells)
        assert (first.cost, first.expanded) == (second.cost, second.expanded)


def test_a_search_that_overflows_its_heap_is_retried_with_more_room(monkeypatch):
    rng = np.random.default_rng(3)
    blocked = rng.random((30, 30)) < 0.2
    blocked[0, 0] = blocked[29, 29] = False
    risk = phi(blocked)
    expected = dijkstra(blocked, (0, 0), (29, 29), phi=risk)

    sizes = []

    def cramped(cells, entries):
        sizes.append(entries)
        return _kernels.buffers(cells, entries - cells + 1)

    monkeypatch.setattr(grid.search, "_buffers", cramped)
    plan = dijkstra(blocked, (0, 0), (29, 29), phi=risk)
    assert len(sizes) > 1
    assert np.array_equal(plan.cells, expected.cells) and plan.cost == expected.cost


def test_plan_cells_are_read_only_and_found_reflects_them():
    plan = bfs(np.zeros((2, 2), bool), (0, 0), (1, 1))
    assert plan.found
    with pytest.raises(ValueError):
        plan.cells[0, 0] = 5
    assert not Plan(None, math.inf, 0).found


def test_docstring_examples_run():
    result = doctest.testmod(grid.search, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
