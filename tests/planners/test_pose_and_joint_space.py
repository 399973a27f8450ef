"""Population planners on the arm with a free flange approach per waypoint (PoseProblem, paper sec. 4.5.4)
and in joint space (JointProblem: waypoints are configurations).

References: forward kinematics of the returned configurations (position and approach direction of every
waypoint); the plain numpy dense check (``dense_path_clearance``) of every joint path; finite differences
for the continuity of the IK branch in the decision vector.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from armplan import planners
from armplan.errors import InputError
from armplan.problems import ArmProblem, JointProblem, PoseProblem, make_problem
from armplan.robot.collision import dense_path_clearance
from armplan.robot.ik import ik_params
from armplan.robot.kinematics import fk

WORLD = "arm-seed"
POPULATION = {"ccavoa": {"iterations": 40, "population": 20}, "avoa": {"iterations": 40, "population": 20},
              "mealpy:OriginalAVOA": {"iterations": 40, "population": 20}}


@functools.lru_cache(maxsize=None)
def _pose() -> PoseProblem:
    return make_problem(WORLD, orientation="waypoint")


def _approach_of(prob: PoseProblem, q: np.ndarray) -> np.ndarray:
    """(pitch, yaw) of the flange x axis of configurations ``q`` (the IK family's definition, from FK)."""
    T = fk(prob.robot, q, prob.arm.frame)[:, 6]
    a, p = T[:, :3, 0], T[:, :3, 3]
    loc = p + ik_params(prob.robot, prob.arm.frame).offset
    pitch = np.arcsin(np.clip(a[:, 2], -1, 1))
    yaw = np.arctan2(a[:, 1], a[:, 0]) - np.arctan2(loc[:, 1], loc[:, 0])
    return np.stack([pitch, (yaw + np.pi) % (2 * np.pi) - np.pi], 1)


def test_decision_vector_is_position_and_approach():
    prob = _pose()
    arm = prob.arm
    assert isinstance(prob, PoseProblem) and prob.dim == 5 and arm.orientation == "fixed"
    np.testing.assert_array_equal(prob.start[:3], arm.start)
    np.testing.assert_array_equal(prob.start[3:], arm.approach["start"])
    np.testing.assert_array_equal(prob.goal[3:], arm.approach["goal"])
    np.testing.assert_allclose(prob.lower[3:], [-math.pi / 2] * 2)
    np.testing.assert_allclose(prob.upper[3:], [math.pi / 2] * 2)
    # the paper preset keeps today's formulation: flange positions only, one approach per problem
    paper = make_problem(WORLD, preset="paper")
    assert type(paper) is ArmProblem and paper.dim == 3 and paper.orientation == "fixed"


def test_each_waypoint_gets_its_own_approach_on_one_branch():
    prob = _pose()
    rng = np.random.default_rng(3)
    X = prob.start + rng.uniform(-1, 1, (400, 5)) * np.array([0.5, 0.5, 0.5, 0.6, 0.6])
    X[:, 3:] = np.clip(X[:, 3:], -1.4, 1.4)
    q, code, _, _ = prob.configurations(X)
    ok = code < 2
    assert ok.sum() > 100
    T = fk(prob.robot, q[ok], prob.arm.frame)[:, 6]
    np.testing.assert_allclose(T[:, :3, 3], X[ok, :3], atol=1e-9)  # the flange is at the waypoint
    np.testing.assert_allclose(_approach_of(prob, q[ok]), X[ok, 3:], atol=1e-7)  # ...with its approach
    # one branch everywhere: J6 = 0, wrist not flipped, and the IK continuous in the decision vector
    assert np.all(q[ok, 5] == 0) and np.all(np.abs(q[ok, 3]) <= math.pi / 2 + 1e-12)
    h = 1e-6
    q2, code2, _, _ = prob.configurations(X[ok] + h * rng.normal(size=(int(ok.sum()), 5)))
    both = code2 < 2
    assert np.abs(q2[both] - q[ok][both]).max() < 1e-3


@pytest.mark.parametrize("name", sorted(POPULATION))
def test_population_planners_search_position_and_approach(name):
    prob = _pose()
    res = planners.get(name, **POPULATION[name]).solve(prob, rng=0)
    assert res.success, res.message
    X = np.asarray(res.path)
    assert X.shape[1] == 5 and prob.validate(X)
    q = np.asarray(res.joint_path)
    np.testing.assert_allclose(fk(prob.robot, q, prob.arm.frame)[:, 6, :3, 3], X[:, :3], atol=1e-9)
    np.testing.assert_allclose(_approach_of(prob, q), X[:, 3:], atol=1e-7)
    assert dense_path_clearance(prob.robot, prob.world.obstacles, q, prob.arm.frame) >= prob.margin - 1e-3
    np.testing.assert_allclose(res.extras["approach_deg"], np.degrees(X[:, 3:]))
    arm_res = prob.to_arm_result(res)
    assert np.asarray(arm_res.path).shape == (len(X), 3) and prob.arm.validate(arm_res.path, joint_path=q)
    assert arm_res.length == pytest.approx(prob.length(X))


@pytest.mark.parametrize("name", sorted(POPULATION))
def test_population_planners_search_joint_space(name):
    prob = make_problem(WORLD, space="joint")
    assert isinstance(prob, JointProblem) and prob.dim == 6
    res = planners.get(name, **POPULATION[name]).solve(prob, rng=0)
    assert res.success, res.message
    q = np.asarray(res.path)
    assert q.shape[1] == 6 and np.abs(q[0] - prob.start).max() < 1e-9 and np.abs(q[-1] - prob.goal).max() < 1e-9
    assert prob.robot.within_limits(q).all()
    assert dense_path_clearance(prob.robot, prob.world.obstacles, q, prob.arm.frame) >= prob.arm.margin - 1e-3


def test_pose_option_errors():
    with pytest.raises(InputError, match="orientation: 'waypoint' is a Cartesian encoding"):
        make_problem(WORLD, orientation="waypoint", space="joint")
    with pytest.raises(InputError, match="orientation: 'waypoint' is not available with the dual loop"):
        make_problem(WORLD, orientation="waypoint", dual_loop=True)
    with pytest.raises(InputError, match="shortcut: not available"):
        make_problem(WORLD, orientation="waypoint", shortcut=True)
    with pytest.raises(InputError, match="through make_problem"):
        ArmProblem(WORLD, orientation="waypoint")
    prob = _pose()
    with pytest.raises(InputError, match=r"paths: must have shape \(P, M, 5\)"):
        prob.path_costs(np.zeros((1, 3, 3)))
    assert not prob.validate(np.stack([prob.start, prob.start + 0.01]))
