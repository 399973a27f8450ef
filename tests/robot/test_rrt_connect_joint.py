import numpy as np

from armplan.planners import get
from armplan.problems import ArmProblem
from armplan.robot.collision import dense_path_clearance


def dense_check(pr, q):
    best = dense_path_clearance(pr.robot, pr.world.obstacles, q, pr.frame)
    assert best >= pr.margin - 1e-3, f"dense check: clearance {best:.4f} m < margin {pr.margin}"


def test_rrt_connect_joint_returns_a_valid_joint_path():
    pr = ArmProblem("arm-seed")
    r = get("rrt_connect_joint").solve(pr, rng=0)
    assert r, r.message
    q = np.array(r.joint_path)
    assert q.shape == (len(r.path), 6)
    assert np.allclose(pr.flange_positions(q), r.path, atol=1e-9)
    assert np.allclose(r.path[0], pr.start) and np.allclose(r.path[-1], pr.goal)
    assert pr.validate(r.path, joint_path=q)
    dense_check(pr, q)


def test_same_seed_same_result():
    pr = ArmProblem("arm-workcell")
    a = get("rrt_connect_joint").solve(pr, rng=2)
    b = get("rrt_connect_joint").solve(pr, rng=2)
    assert bool(a) == bool(b) and np.array_equal(a.joint_path, b.joint_path)
    if a:
        dense_check(pr, np.array(a.joint_path))
