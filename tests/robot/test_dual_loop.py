"""The dual loop: F = alpha L + beta C + gamma D, and hard actuator limits as part of validity."""
from __future__ import annotations

import numpy as np

import armplan
from armplan.problems import DualLoopArmProblem
from armplan.robot.kinematics import fk


def _path_through(problem, q_mid):
    mid = fk(problem.robot, np.asarray(q_mid, dtype=float)[None], problem.world.frame)[0, 6, :3, 3]
    return np.stack([problem.start, mid, problem.goal])


def test_a_geometrically_valid_path_that_breaks_a_hard_limit_is_invalid():
    geo = armplan.make_problem("arm-seed")
    dual = armplan.make_problem("arm-seed", dual_loop=True)
    assert isinstance(dual, DualLoopArmProblem)
    # found by the pruning of a real plan: J1 swings 3.2 rad one way and back; the timed spline through
    # these waypoints overshoots a position limit
    path = _path_through(geo, [-1.30137027, -0.74724445, 0.99269941, 0.43900434, 1.38230066, 0.0])
    assert geo.validate(path), geo.validate(path).reason
    v = dual.validate(path)
    assert not v and "hard actuator limit" in v.reason
    D, hard = dual.dynamic_penalty(path[None])
    assert hard[0] and D[0] >= 1e6
    # its fitness carries the prohibitive penalty on top of the geometric fitness
    assert dual.fitness(path[None])[0] - geo.fitness(path[None])[0] >= dual.gamma * 1e6 * 0.99


def test_dual_loop_plan_is_valid_under_the_hard_limits():
    dual = armplan.make_problem("arm-seed", dual_loop=True)
    r = armplan.planners.get("ccavoa", iterations=60).solve(dual, rng=0)
    assert r.success, r.message
    assert dual.validate(r.path)
    assert r.extras["hard_actuator_violation"] is False and 0 < r.extras["dynamic_penalty"] < 10
