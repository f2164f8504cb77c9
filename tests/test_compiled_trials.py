"""The compiled trial loop against the Python reference loop: the same trial rows, field by
field (all but the measured planning time), for every grid planner of the registry and every
dynamic-obstacle option, and the same event field u(seed, t, cell)."""

from dataclasses import asdict, dataclass

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from srah_ompl.planners.registry import FAMILY_KEYS, PLANNERS, is_continuous, make_planner
from srah_ompl.sim.dynamics import Dynamics
from srah_ompl.sim.engine import compiled_supported, run_trial
from srah_ompl.sim.events import event_u
from srah_ompl.sim.trial_kernel import cell_u_compiled
from srah_ompl.worlds.world import World, random_world

#: Every planner of the registry that does not plan in continuous space.
#: Planners that are not OMPL's; the car (Hybrid A*) and the any-angle planners plan curves
#: and polylines, so they stay on the Python loop (checked below).
GRID_PLANNERS = [name for name in PLANNERS if not is_continuous(name)]
CURVE_FAMILIES = {"hybrid", "anyangle"}
#: The oracle is exact only for persistent obstacles drawn before the move.
ORACLE_ONLY_DEFAULT_EVENTS = {"clairvoyant"}


def row(result) -> dict:
    out = asdict(result)
    out.pop("plan_time_ms")  # measured, not computed
    return out


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**64 - 1), st.integers(0, 10**6), st.integers(0, 5000),
       st.integers(0, 5000))
def test_compiled_event_field_is_the_reference_field(seed, t, r, c):
    assert cell_u_compiled(np.uint64(seed), t, r, c) == event_u(seed, t, r, c)


def test_negative_and_huge_seeds_reduce_modulo_two_to_the_64():
    for seed in (-1, -(2**70) + 5, 2**64 + 3):
        assert cell_u_compiled(np.uint64(seed % 2**64), 7, 1, 2) == event_u(seed, 7, 1, 2)


@st.composite
def trial_settings(draw, name: str):
    """A world, dynamics, a planner entry, t_max and the seeds of a batch of trials."""
    oracle = name in ORACLE_ONLY_DEFAULT_EVENTS
    dynamics = Dynamics(
        p_dyn=draw(st.sampled_from([0.0, 0.06, 0.2, 1.0]) | st.floats(0.0, 0.5)),
        neighbourhood=draw(st.sampled_from([8, 4])),
        persistent=True if oracle else draw(st.booleans()),
        goal_exempt=draw(st.booleans()),
        timing="before" if oracle else draw(st.sampled_from(["before", "after"])))
    size = draw(st.integers(2, 9 if oracle else 20))
    world = dict(size=size, density=draw(st.sampled_from([0.0, 0.1, 0.2, 0.3])),
                 obstacles=draw(st.sampled_from(["bernoulli", "exact"])))
    if draw(st.booleans()):  # any point as start, not only a cell centre
        world["start"] = (draw(st.floats(0.0, size)), draw(st.floats(0.0, size)))
    entry = {"name": name}
    keys = FAMILY_KEYS[PLANNERS[name].family]
    if "connectivity" in keys and name != "greedy-walk":
        entry["connectivity"] = draw(st.sampled_from([4, 8]))
    if "robot_radius" in keys and draw(st.integers(0, 4)) == 0:
        entry["robot_radius"] = 0.45
    t_max = draw(st.sampled_from([300, 1, 2]) | st.integers(1, 80))
    return world, dynamics, entry, t_max, draw(st.integers(0, 2**40))


@dataclass
class Counts:
    trials: int = 0
    replans: int = 0  # replans, or trials stopped by a blocked step
    events: int = 0


COUNTS: dict[str, Counts] = {}


@pytest.mark.parametrize("name", GRID_PLANNERS)
def test_compiled_loop_gives_the_reference_rows(name):
    if PLANNERS[name].family in CURVE_FAMILIES:
        entry = {"name": name, "turning_radius": 2.0} if name == "hybrid-astar" else name
        assert not getattr(make_planner(entry), "grid_moves", False)
        pytest.skip(f"{name} stays on the Python loop: its plans are not chains of grid moves")
    planner = make_planner(name)
    if not planner.grid_moves:
        pytest.skip(f"{name} stays on the Python loop: its plans are not chains of grid moves")
    counts = COUNTS.setdefault(name, Counts())

    @settings(max_examples=30 if name in ORACLE_ONLY_DEFAULT_EVENTS else 45, deadline=None)
    @given(trial_settings(name))
    def check(settings_):
        world_kw, dynamics, entry, t_max, seed0 = settings_
        p = make_planner(entry)
        for seed in range(seed0, seed0 + 12):
            try:
                world = random_world(seed=seed, **world_kw)
            except ValueError:  # the start point fell into the goal cell
                assume(False)
            assert compiled_supported(world, dynamics, p)
            reference = run_trial(world, dynamics, p, seed, t_max, compiled=False)
            compiled = run_trial(world, dynamics, p, seed, t_max, compiled=True)
            assert row(compiled) == row(reference), (entry, dynamics, world_kw, seed, t_max)
            counts.trials += 1
            counts.replans += compiled.replans + (compiled.failure == "blocked")
            counts.events += len(compiled.events)

    check()
    # the examples were not all trivial: trials saw events and replanned (or were stopped)
    assert counts.trials >= 200 and counts.replans > 0 and counts.events > 0


def test_default_engine_is_the_compiled_loop_for_grid_planners():
    world = random_world(15, 0.2, 3)
    p = make_planner("srah")
    assert compiled_supported(world, Dynamics(), p)
    assert row(run_trial(world, Dynamics(), p, 3)) == row(run_trial(world, Dynamics(), p, 3,
                                                                    compiled=False))


@dataclass(frozen=True)
class MovingObstacles(Dynamics):
    """Dynamics with an option the compiled loop does not know."""

    speed: float = 0.5


def test_what_the_compiled_loop_does_not_model_runs_on_the_reference_loop():
    world = random_world(10, 0.1, 1)
    p = make_planner("bfs")
    radius_world = World(world.blocked, world.start, world.goal, goal_radius=0.4)
    assert not compiled_supported(radius_world, Dynamics(), p)
    assert not compiled_supported(world, MovingObstacles(), p)

    class Jumper(type(p)):
        """Plans that skip a cell: not grid moves."""

        def plan(self, view, start, goal):
            path = super().plan(view, start, goal)
            if path is not None and len(path.cells) > 2:
                return type(path)(cells=path.cells[::2], cost=path.cost)
            return path

    jumper = Jumper("bfs")
    with pytest.raises(ValueError, match="chains of grid moves"):
        run_trial(world, Dynamics(), jumper, 1, compiled=True)
    assert row(run_trial(world, Dynamics(), jumper, 1)) == row(
        run_trial(world, Dynamics(), jumper, 1, compiled=False))
    with pytest.raises(ValueError, match="chains of grid moves"):
        run_trial(radius_world, Dynamics(), p, 1, compiled=True)


def test_buffers_that_fill_up_are_grown_without_changing_a_row(monkeypatch):
    from srah_ompl.sim import engine

    monkeypatch.setattr(engine, "_FIRST_ROWS", 2)  # events, changes and cells all overflow
    dynamics = Dynamics(p_dyn=0.3, persistent=False)
    longest = 0
    for name in ("bfs", "greedy-walk", "dstar-lite"):
        p = make_planner(name)
        for seed in range(6):
            world = random_world(30, 0.1, seed)
            reference = run_trial(world, dynamics, p, seed, 500, compiled=False)
            longest = max(longest, min(len(reference.events), reference.steps))
            assert row(run_trial(world, dynamics, p, seed, 500, compiled=True)) == row(reference)
    assert longest > 16  # every buffer was grown several times


def test_seeds_beyond_int64_and_negative_ones_give_the_reference_rows():
    world = random_world(15, 0.1, 4)
    p = make_planner("bfs")
    for dynamics in (Dynamics(p_dyn=0.3), Dynamics(p_dyn=0.3, persistent=False, timing="after")):
        for seed in (2**63 - 1, 2**63, 2**64 - 1, 2**70 + 1, -1, -(2**63), -(2**63) - 1):
            reference = run_trial(world, dynamics, p, seed, compiled=False)
            assert reference.events  # the seed's field was drawn
            assert row(run_trial(world, dynamics, p, seed, compiled=True)) == row(reference)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 40), st.integers(1, 40),
       st.sampled_from([(0, 1), (1, 0), (0, -1), (-1, 0), (0, 0)]),
       st.sampled_from([0.0, 0.25, 0.5]) | st.floats(0.0, 0.5))
def test_a_row_or_column_move_between_free_cells_keeps_a_clearance_of_half_a_cell(
        seed, h, w, move, m):
    # The compiled loop takes the smallest clearance m <= 0.5 as the clearance capped at m
    # of such a move without computing it: it must be m itself, bit for bit.
    from srah_ompl.base.clearance import segment_clearance

    rng = np.random.default_rng(seed)
    blocked = rng.random((h, w)) < rng.choice([0.2, 0.5, 0.9])
    r0, c0 = int(rng.integers(h)), int(rng.integers(w))
    r1, c1 = r0 + move[0], c0 + move[1]
    assume(0 <= r1 < h and 0 <= c1 < w)
    blocked[r0, c0] = blocked[r1, c1] = False
    assert segment_clearance(blocked, (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5), m) == m
