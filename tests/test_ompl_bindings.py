"""One test per behaviour of OMPL 2.0.1's Python bindings that the project relies on.

If an OMPL upgrade changes one of these, the test that fails names the workaround in
srah_ompl that should be revisited.
"""

from __future__ import annotations

import math
import subprocess

import pytest
from conftest import run_isolated
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

ou.setLogLevel(ou.LOG_NONE)


def _space_info(checker=None):
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(checker or (lambda s: True))
    si.setup()
    return si


def _dist(a, b):
    """Euclidean distance between two states or (x, y) points."""
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _length(points):
    return sum(_dist(a, b) for a, b in zip(points, points[1:]))


def _state(si, x, y):
    s = si.allocState()
    s[0] = x
    s[1] = y
    return s


class _Counting(ob.OptimizationObjective):
    def __init__(self, si):
        super().__init__(si)
        self.calls = 0

    def motionCost(self, s1, s2):  # noqa: N802
        self.calls += 1
        return ob.Cost(2.0 * _dist(s1, s2))

    def stateCost(self, s):  # noqa: N802
        return ob.Cost(2.0)


def _iterations(n):
    count = [0]

    def fn():
        count[0] += 1
        return count[0] > n

    return fn, count


def _solve(si, objective, iterations, seed, planner_cls=og.RRTstar, configure=None):
    """Solve (1, 1) -> (9, 9): (points, termination checks, path, planner)."""
    ou.RNG.setSeed(seed)
    planner = planner_cls(si)
    if configure:
        configure(planner)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(_state(si, 1.0, 1.0), _state(si, 9.0, 9.0))
    pdef.setOptimizationObjective(objective)
    planner.setProblemDefinition(pdef)
    planner.setup()
    fn, count = _iterations(iterations)
    planner.solve(ob.PlannerTerminationCondition(fn))
    assert pdef.hasExactSolution()
    path = pdef.getSolutionPath()
    return [(s[0], s[1]) for s in path.getStates()], count[0], path, planner


def test_state_cost_override_ignored_on_state_cost_integral_objective():
    """Why RiskObjective subclasses OptimizationObjective and integrates itself."""
    si = _space_info()
    called = []

    class Five(ob.StateCostIntegralObjective):
        def stateCost(self, s):  # noqa: N802
            called.append(1)
            return ob.Cost(5.0)

    obj = Five(si, True)
    cost = obj.motionCost(_state(si, 1.0, 1.0), _state(si, 2.0, 1.0)).value()
    assert cost == pytest.approx(1.0)
    assert not called


def test_optimization_objective_subclass_used_by_rrtstar():
    si = _space_info()
    obj = _Counting(si)
    points, _, path, _ = _solve(si, obj, 300, seed=3)
    assert obj.calls > 300
    assert path.cost(obj).value() == pytest.approx(2.0 * _length(points))


@pytest.mark.parametrize("base", [ob.OptimizationObjective, ob.PathLengthOptimizationObjective])
def test_override_bound_on_the_instance_is_used(base):
    """RiskObjective and the motion validator bind their hot methods per instance."""
    si = _space_info()

    class Obj(base):
        def __init__(self, si):
            super().__init__(si)
            self.motionCost = lambda s1, s2: ob.Cost(7.0)

        def motionCost(self, s1, s2):  # noqa: N802
            return ob.Cost(1.0)

        def stateCost(self, s):  # noqa: N802
            return ob.Cost(1.0)

    obj = Obj(si)
    path = og.PathGeometric(si, _state(si, 1.0, 1.0), _state(si, 2.0, 1.0))
    assert path.cost(obj).value() == pytest.approx(7.0)  # called from C++


class _TwiceLength(ob.PathLengthOptimizationObjective):
    """Twice the length on a subclass of the path-length objective, counting the overrides."""

    def __init__(self, si, factor=2.0):
        super().__init__(si)
        self.factor = factor
        self.calls = {"motionCost": 0, "motionCostHeuristic": 0}

    def motionCost(self, s1, s2):  # noqa: N802
        self.calls["motionCost"] += 1
        return ob.Cost(self.factor * _dist(s1, s2))

    def stateCost(self, s):  # noqa: N802
        return ob.Cost(self.factor)

    def motionCostHeuristic(self, s1, s2):  # noqa: N802
        self.calls["motionCostHeuristic"] += 1
        return ob.Cost(_dist(s1, s2))


def test_path_length_subclass_overrides_are_used_from_cpp():
    """RiskObjective subclasses the path-length objective and replaces its cost functions."""
    si = _space_info()
    obj = _TwiceLength(si)
    path = og.PathGeometric(si, _state(si, 1.0, 1.0), _state(si, 4.0, 5.0))
    assert path.cost(obj).value() == pytest.approx(10.0)
    points, _, path, _ = _solve(si, obj, 300, seed=3)
    assert obj.calls["motionCost"] > 300
    assert path.cost(obj).value() == pytest.approx(2.0 * _length(points))
    # BIT* asks for the heuristic: the Python override answers, not the C++ motionCost.
    _solve(si, obj, 300, seed=5, planner_cls=og.BITstar)
    assert obj.calls["motionCostHeuristic"] > 0


def test_path_length_subclass_keeps_the_cpp_cost_to_go():
    """The Euclidean cost-to-go that informed planners use comes with the base class."""
    si = _space_info()
    obj = _TwiceLength(si)
    assert obj.hasCostToGoHeuristic()
    goal = ob.GoalState(si)
    goal.setState(_state(si, 9.0, 9.0))
    goal.setThreshold(0.5)
    assert obj.costToGo(_state(si, 1.0, 3.0), goal).value() == pytest.approx(10.0 - 0.5)
    assert obj.costToGo(_state(si, 9.0, 9.2), goal).value() == 0.0
    assert not _Counting(si).hasCostToGoHeuristic()


def _outside_ellipse(planner, si, start, goal, c):
    """Share of the tree's states outside the ellipse |start x| + |x goal| <= c."""
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    states = [data.getVertex(i).getState() for i in range(data.numVertices())]
    return sum(_dist(s, start) + _dist(s, goal) > c + 1e-9 for s in states) / len(states)


def test_informed_rrtstar_samples_the_length_ellipse_of_a_subclass():
    """With pruning off (as the risk objective needs), Informed RRT* still samples the
    ellipse of the path-length informed sampler: few tree states lie outside it."""
    si = _space_info()

    def configure(planner):
        planner.setKNearest(False)
        if isinstance(planner, og.InformedRRTstar):
            planner.setTreePruning(False)
            assert planner.getInformedSampling()

    fractions = {}
    for cls in (og.RRTstar, og.InformedRRTstar):
        obj = _TwiceLength(si, factor=1.0)
        _, _, path, planner = _solve(si, obj, 3000, 11, cls, configure)
        cost = path.cost(obj).value()
        fractions[cls.__name__] = _outside_ellipse(planner, si, (1.0, 1.0), (9.0, 9.0), 1.05 * cost)
    assert fractions["RRTstar"] > 0.5
    assert fractions["InformedRRTstar"] < 0.5 * fractions["RRTstar"]


def test_seeding_repeats_runs():
    si = _space_info()
    a = _solve(si, ob.PathLengthOptimizationObjective(si), 200, seed=1)[0]
    b = _solve(si, ob.PathLengthOptimizationObjective(si), 200, seed=2)[0]
    c = _solve(si, ob.PathLengthOptimizationObjective(si), 200, seed=1)[0]
    assert a == c
    assert a != b


def test_termination_condition_from_python_counts_iterations():
    si = _space_info()
    ou.RNG.setSeed(5)
    planner = og.RRTstar(si)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(_state(si, 1.0, 1.0), _state(si, 9.0, 9.0))
    planner.setProblemDefinition(pdef)
    planner.setup()
    fn, count = _iterations(123)
    planner.solve(ob.PlannerTerminationCondition(fn))
    assert count[0] == 124
    assert planner.numIterations() == 123


def test_motion_validator_subclass_replaces_state_sampling():
    validity_calls = []
    si = _space_info(lambda s: validity_calls.append(1) or True)

    class Counting(ob.MotionValidator):
        def __init__(self, si):
            super().__init__(si)
            self.calls = 0

        def checkMotion(self, s1, s2):  # noqa: N802
            self.calls += 1
            return True

    mv = Counting(si)
    si.setMotionValidator(mv)
    si.setup()
    _solve(si, ob.PathLengthOptimizationObjective(si), 200, seed=2)
    assert mv.calls >= 200
    # Only sampled states are checked, never states interpolated along motions.
    assert len(validity_calls) <= 2 * 200 + 10


def test_cost_to_go_heuristic_cannot_be_set_from_python():
    """Why the risk objective keeps the C++ cost-to-go of the path-length objective."""
    si = _space_info()
    obj = _Counting(si)
    with pytest.raises(TypeError):
        obj.setCostToGoHeuristic(lambda s, g: ob.Cost(0.0))


_PRM_SETUP = """
    from ompl import base as ob, geometric as og, util as ou
    ou.setLogLevel(ou.LOG_NONE)
    space = ob.RealVectorStateSpace(2); space.setBounds(0.0, 10.0)
    si = ob.SpaceInformation(space); si.setStateValidityChecker(lambda s: True); si.setup()
    class Obj(ob.OptimizationObjective):
        def motionCost(self, a, b):
            return ob.Cost(((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5)
        def stateCost(self, s):
            return ob.Cost(1.0)
    def st(x, y):
        s = si.allocState(); s[0] = x; s[1] = y; return s
    ou.RNG.setSeed(4)
    prm = og.PRMstar(si)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(st(1.0, 1.0), st(9.0, 9.0))
    pdef.setOptimizationObjective(Obj(si))
    prm.setProblemDefinition(pdef); prm.setup()
"""


def test_grow_roadmap_and_planner_data_with_python_objective():
    code = _PRM_SETUP + """
    n = [0]
    def fn():
        n[0] += 1
        return n[0] > 400
    prm.growRoadmapPtc(ob.PlannerTerminationCondition(fn))
    prm.growRoadmap(0.05)
    pd = ob.PlannerData(si); prm.getPlannerData(pd)
    v = pd.getVertex(0).getState()
    print(prm.milestoneCount(), pd.numVertices(), pd.numEdges(), len(pd.getEdges(0)), v[0] >= 0)
    """
    out = run_isolated(code, timeout=60)
    assert out.returncode == 0, out.stderr
    milestones, vertices, edges, first, ok = out.stdout.split()
    assert int(milestones) >= 200 and int(vertices) == int(milestones)
    assert int(edges) > 0 and int(first) > 0 and ok == "True"


def test_prm_solve_with_python_objective_still_deadlocks():
    """Why srah_ompl.planners.ompl.roadmap never calls PRMstar.solve(); if this fails, it no
    longer hangs. The deadlock is a race between two threads: on a loaded machine a call
    can slip through, so it counts as gone only if three calls in a row return."""
    code = _PRM_SETUP + """
    prm.solve(0.2)
    print("returned")
    """
    for _ in range(3):
        try:
            out = run_isolated(code, timeout=5)
        except subprocess.TimeoutExpired:
            return  # the known deadlock (the child is killed by subprocess.run)
    pytest.fail(f"PRMstar.solve() returned three times (rc={out.returncode}): the deadlock is gone")
