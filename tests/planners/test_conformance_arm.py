"""Conformance on the arm: every planner that accepts arm problems, in Cartesian and in joint space.

The same contract as tests/planners/test_conformance.py, on the bundled ``arm-seed`` world, for each
planner on an :class:`ArmProblem` (flange path, ``space="cartesian"``) and on a :class:`JointProblem`
(joint path, ``space="joint"``): the joint motion is valid under an independent dense check
(:func:`~armplan.robot.collision.dense_path_clearance`: plain numpy distances on densely sampled joint
lines), the same seed gives the same result, budgets are kept, a bad start or goal gives a status, and
the problem is left as it was. Budgets are small so that the file stays fast.

Not run here: ``astar`` (a grid over the space: 25^3 cells of IK and whole-arm checks in Cartesian
space, 25^6 in joint space) and ``memetic`` (its roadmap is sized for the point worlds); both refuse
nothing, they are only too slow for a conformance run. The OMPL adapters are represented by their
RRT-Connect and RRT (wall-time planners; the others share the same adapter).
"""
from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np
import pytest

from armplan import planners
from armplan.planners.base import registry
from armplan.problems import ArmProblem, JointProblem
from armplan.result import Status
from armplan.robot.collision import dense_path_clearance
from armplan.world import load_world

from ._endpoints import bad_endpoint

WORLD = "arm-seed"
SKIP = {"astar", "memetic"}
PLANNERS = [n for n in planners.names() if registry[n].__module__.startswith("armplan.") and n not in SKIP
            and (not n.startswith("ompl:") or n in ("ompl:RRTConnect", "ompl:RRT"))]
#: joint-space planners plan in joint space whatever problem they get
SPACES = ("cartesian", "joint")
SMALL = {"iterations": 40, "population": 20}
OVERRIDES: dict[str, dict[str, Any]] = {"ompl:RRTConnect": {"time_limit_s": 1.0}, "ompl:RRT": {"time_limit_s": 2.0},
                                        "mealpy:OriginalGWO": {"iterations": 60, "population": 30}}
TINY = {"iterations": ("iterations", 2), "max_iterations": ("iterations", 3), "max_evaluations": ("evaluations", 60)}


def params_for(name: str) -> dict[str, Any]:
    d = registry[name].defaults
    p = {k: v for k, v in SMALL.items() if k in d}
    p.update(OVERRIDES.get(name, {}))
    return p


def make(space: str, world: Any = WORLD) -> ArmProblem | JointProblem:
    arm = ArmProblem(world)
    return arm if space == "cartesian" else JointProblem(arm)


@functools.lru_cache(maxsize=None)
def _problem(space: str) -> ArmProblem | JointProblem:
    return make(space)


def skip_if_not_applicable(name: str, space: str) -> None:
    """Planners that refuse a problem kind say so (``Planner.not_applicable``); only those are skipped."""
    reason = planners.get(name, **params_for(name)).not_applicable(_problem(space))
    if reason is not None:
        pytest.skip(reason)


@functools.lru_cache(maxsize=None)
def solved(name: str, space: str):
    skip_if_not_applicable(name, space)
    prob = make(space)
    return prob, planners.get(name, **params_for(name)).solve(prob, rng=0)


def joint_path_of(prob: ArmProblem | JointProblem, res) -> np.ndarray:
    return np.asarray(res.joint_path, dtype=float)


def test_there_is_something_to_test():
    assert {"rrt", "ccavoa", "avoa", "rrt_connect_joint"} <= set(PLANNERS)


@pytest.mark.parametrize("space", SPACES)
@pytest.mark.parametrize("name", PLANNERS)
def test_valid_motion(name, space):
    prob, res = solved(name, space)
    assert res.success and res.status == Status.EXACT, f"{name} ({space}): {res.status}: {res.message}"
    arm = prob if isinstance(prob, ArmProblem) else prob.arm
    q = joint_path_of(prob, res)
    fl = arm.flange_positions(q)
    np.testing.assert_allclose(fl[0], arm.start, atol=1e-6)
    np.testing.assert_allclose(fl[-1], arm.goal, atol=1e-6)
    assert arm.robot.within_limits(q).all()
    assert np.all((fl >= arm.lower - 1e-9) & (fl <= arm.upper + 1e-9))
    # independent: numpy distances along joint lines sampled every 4 mrad (boxes sampled along each capsule)
    best = dense_path_clearance(arm.robot, arm.world.obstacles, q, arm.frame)
    assert best >= arm.margin - 1e-3, f"{name} ({space}): dense clearance {best:.4f} m < margin {arm.margin}"
    if space == "cartesian":
        assert res.path.shape[1] == 3
        np.testing.assert_allclose(res.path, fl, atol=1e-6)  # the path is the joint nodes' flange
    else:
        assert res.path.shape[1] == 6
        np.testing.assert_array_equal(res.path[0], prob.start)
        np.testing.assert_array_equal(res.path[-1], prob.goal)
        assert res.length == pytest.approx(float(np.linalg.norm(np.diff(res.path, axis=0), axis=1).sum()), rel=1e-12)


@pytest.mark.parametrize("space", SPACES)
@pytest.mark.parametrize("name", PLANNERS)
def test_same_seed_same_result(name, space):
    if name.startswith("ompl:"):
        pytest.skip("OMPL planners run on wall time with a process-wide RNG")
    _, r1 = solved(name, space)
    r2 = planners.get(name, **params_for(name)).solve(make(space), rng=0)
    assert (r1.success, r1.status, r1.iterations, r1.evaluations) == (r2.success, r2.status, r2.iterations,
                                                                        r2.evaluations)
    for attr in ("path", "raw_path", "history"):
        a, b = getattr(r1, attr), getattr(r2, attr)
        assert (a is None) == (b is None), attr
        if a is not None:
            np.testing.assert_array_equal(a, b, err_msg=attr)
    assert r1.length == r2.length


def _snapshot(prob: ArmProblem | JointProblem) -> dict[str, Any]:
    w = prob.world
    arrays = {f.name: getattr(w, f.name) for f in dataclasses.fields(w)}
    arrays.update({f"obs.{f.name}": getattr(w.obstacles, f.name) for f in dataclasses.fields(w.obstacles)})
    arrays.update(start=prob.start, goal=prob.goal, lower=prob.lower, upper=prob.upper)
    snap = {k: (v.dtype.str, v.shape, v.tobytes()) if isinstance(v, np.ndarray) else repr(v)
            for k, v in arrays.items()}
    snap["problem"] = repr(prob.describe())
    return snap


@pytest.mark.parametrize("space", SPACES)
@pytest.mark.parametrize("name", PLANNERS)
def test_problem_not_mutated(name, space):
    prob, _ = solved(name, space)  # skips a planner that does not apply
    assert _snapshot(prob) == _snapshot(make(space))


@pytest.mark.parametrize("space", SPACES)
@pytest.mark.parametrize("name", PLANNERS)
def test_budgets_respected(name, space):
    skip_if_not_applicable(name, space)
    budgets = [k for k in TINY if k in registry[name].defaults]
    if not budgets:
        pytest.skip(f"{name} has no iteration or evaluation budget")
    for k in budgets:
        field, limit = TINY[k]
        res = planners.get(name, **{**params_for(name), k: limit}).solve(make(space), rng=0)
        assert getattr(res, field) <= limit, f"{k}={limit}: {field} = {getattr(res, field)}"
        if not res:
            assert res.status in (Status.BUDGET_EXHAUSTED, Status.NO_SOLUTION) and res.path is None


@pytest.mark.parametrize("how", ["obstacle", "unreachable"])
@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("space", SPACES)
@pytest.mark.parametrize("name", PLANNERS)
def test_invalid_endpoint_gives_status(name, space, which, how):
    skip_if_not_applicable(name, space)
    prob = make(space, bad_endpoint(load_world(WORLD), which, how, beyond=2.0))
    res = planners.get(name, **params_for(name)).solve(prob, rng=0)
    assert not res and res.path is None
    assert res.status == (Status.INVALID_START if which == "start" else Status.INVALID_GOAL)
    assert which in res.message
