"""The obstacle-free duration bound: formula, turns, and its search against denser searches."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.problems import make_problem
from armplan.robot.model import load_robot
from armplan.trajectory.bounds import duration_bound, rest_to_rest_time, world_duration_bound
from armplan.world import load_world

MODEL = load_robot(None)


def _toppra_line(d: float, v: float, a: float) -> float:
    """toppra's time-optimal rest-to-rest duration along a 1-joint straight line (independent reference)."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    path = ta.SplineInterpolator([0.0, 1.0], np.array([[0.0], [d]]), bc_type="natural")
    cons = [constraint.JointVelocityConstraint(np.array([[-v, v]])),
            constraint.JointAccelerationConstraint(np.array([[-a, a]]))]
    inst = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, 1, 2001), parametrizer="ParametrizeConstAccel")
    return float(inst.compute_trajectory(0, 0).duration)


@pytest.mark.parametrize("d", [0.05, 0.5, 1.0, 3.0])
def test_single_joint_time_matches_toppra(d):
    v, a = MODEL.velocity[0], MODEL.acceleration[0]
    qb = np.zeros(6)
    qb[0] = d
    t = float(rest_to_rest_time(np.zeros(6), qb, MODEL.velocity, MODEL.acceleration))
    assert t == pytest.approx(_toppra_line(d, v, a), rel=2e-3)


def test_other_turn_of_wide_joints():
    qa, qb = np.zeros(6), np.zeros(6)
    qa[5], qb[5] = -3.0, 3.0  # J6 +-360 deg: the short way round is 2 pi - 6 rad
    plain = rest_to_rest_time(qa, qb, MODEL.velocity, MODEL.acceleration)
    turn = rest_to_rest_time(qa, qb, MODEL.velocity, MODEL.acceleration, MODEL.lower, MODEL.upper)
    short = np.zeros(6)
    short[5] = 2 * np.pi - 6.0
    assert turn == pytest.approx(rest_to_rest_time(np.zeros(6), short, MODEL.velocity, MODEL.acceleration))
    assert turn < plain


def test_world_bound_is_below_the_planners_configurations_and_near_a_denser_search():
    pr = make_problem(load_world("arm-workcell"))
    b = world_duration_bound(pr)
    w = pr.world
    q, code, _, _ = pr.configurations(np.stack([w.start, w.goal]))
    assert (code == 0).all()
    fixed = float(rest_to_rest_time(q[0], q[1], MODEL.velocity, MODEL.acceleration, MODEL.lower, MODEL.upper))
    assert b.duration_s <= fixed + 1e-12
    # the pair attains the bound and reaches the points
    fl = pr.flange_positions(np.stack([b.q_start, b.q_goal]))
    assert np.allclose(fl, [w.start, w.goal], atol=1e-6)
    assert float(rest_to_rest_time(b.q_start, b.q_goal, MODEL.velocity, MODEL.acceleration, MODEL.lower,
                                   MODEL.upper)) == pytest.approx(b.duration_s)
    dense = duration_bound(pr.robot, w.start, w.goal, pr.frame, n_orientations=700, refine=4, rounds=10, seed=9)
    assert b.duration_s <= dense.duration_s * 1.01
