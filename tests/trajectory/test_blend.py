"""The blend-region proof behind CNT: never says free where dense sampling finds a collision."""
from __future__ import annotations

import os

import numpy as np
import pytest

import armplan
from armplan.robot.collision import ArmCollision
from armplan.trajectory.blend import CNT_LEVELS, corner_cnt, corner_free, densify

N = 300 if os.environ.get("ARMPLAN_TEST_SIZE", "").lower() == "large" else 40


@pytest.fixture(scope="module")
def coll():
    pr = armplan.make_problem("arm-workcell")
    return pr, ArmCollision(pr.robot, pr.world.obstacles, pr.margin, pr.frame)


def _region(P, a, b, lam, k=25):
    u, v = np.meshgrid(np.linspace(0, 1, k), np.linspace(0, 1, k))
    u, v = u.ravel(), v.ravel()
    return P - (lam * u)[:, None] * a + (lam * v)[:, None] * b


def test_proven_regions_are_free_under_dense_sampling(coll):
    pr, c = coll
    rng = np.random.default_rng(7)
    m = pr.robot
    verdicts = []
    # corners around the configurations of a real plan, where obstacles are near
    base = armplan.planners.get("rrt_connect_joint").solve(pr, rng=0).joint_path
    while len(verdicts) < N:
        P = base[rng.integers(len(base))] + rng.normal(0, 0.15, 6)
        a, b = rng.normal(0, 0.4, 6), rng.normal(0, 0.4, 6)
        if not (m.within_limits(P) and c.free(P[None])[0]):
            continue
        lam = float(rng.choice([0.125, 0.25, 0.5]))
        ok = corner_free(c, P, a, b, lam)
        Q = _region(P, a, b, lam)
        dense_ok = bool(m.within_limits(Q).all() and (c.clearance(Q) >= c.margin).all())
        if ok:
            assert dense_ok, (P, a, b, lam)  # soundness: a proven region has no colliding sample
        verdicts.append((ok, dense_ok))
    ok = np.array(verdicts)
    # both outcomes occur, and the proof is not hopelessly conservative where sampling finds it free
    assert ok[:, 0].any() and (~ok[:, 1]).any()
    assert ok[ok[:, 1], 0].mean() >= 0.5


def test_corner_cnt_ends_and_straight_points(coll):
    pr, c = coll
    q = armplan.planners.get("rrt_connect_joint").solve(pr, rng=0).joint_path
    Q, inserted = densify(q, 2)
    np.testing.assert_allclose(Q[::2], q)
    np.testing.assert_allclose(Q[1::2], (q[:-1] + q[1:]) / 2)
    cnt = corner_cnt(c, Q, straight=inserted)
    assert cnt[0] == cnt[-1] == 0 and set(cnt[inserted]) == {100} and set(cnt) <= {0, *CNT_LEVELS}
    # each corner gets the largest proven level: the next larger one is not proven free, the given one is
    for i in np.flatnonzero(~inserted)[1:-1]:
        a, b = Q[i] - Q[i - 1], Q[i + 1] - Q[i]
        if cnt[i]:
            assert corner_free(c, Q[i], a, b, cnt[i] / 200.0)
        larger = [n for n in CNT_LEVELS if n > cnt[i]]
        if larger:
            assert not corner_free(c, Q[i], a, b, min(larger) / 200.0)
    # a region that leaves the joint limits is refused whatever the obstacles
    P = Q[2]
    assert not corner_free(c, P, P - Q[0] + 10.0, Q[0] - P, 0.5)  # far outside the joint limits
