"""The plain-tuple trampolines (``*_t``) give the NamedTuple kernels' values bit for bit, with one compiled
signature each however the caller's arrays are flagged (units: rad, m)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from armplan.problems import make_problem
from armplan.robot.collision import PathCostSettings, batch_clearances, batch_clearances_t, path_cost_kernel
from armplan.robot.collision import path_cost_kernel_t
from armplan.robot.fastcheck import NEAR, NO_BOUNDS, fast_motion_kernel, fast_motion_kernel_t, plain


@pytest.fixture(scope="module")
def joint_problem():
    return make_problem("arm-workcell", preset="cycle-time")


def test_motion_kernel_trampoline_is_the_kernel(joint_problem, sized):
    jp = joint_problem
    c = jp.arm.collision
    rng = np.random.default_rng(3)
    q = jp.robot.to_urdf(jp.robot.random_configurations(2 * sized(20, 200), rng))
    for a, b in zip(q[::2], q[1::2]):
        for clearance in (False, True):
            ref = fast_motion_kernel(a, b, c.chain, c.capsules, c.groups, c.obstacle_arrays, c.reach, c.margin,
                                     c.margin + NEAR, clearance, 1e-4, *NO_BOUNDS)
            got = fast_motion_kernel_t(a.copy(), b.copy(), *plain(c.chain, c.capsules, c.groups, c.obstacle_arrays),
                                       c.reach, c.margin, c.margin + NEAR, clearance, 1e-4, *NO_BOUNDS)
            assert tuple(got) == tuple(ref)


def test_clearance_and_cost_trampolines_are_the_kernels(joint_problem):
    c = joint_problem.arm.collision
    rng = np.random.default_rng(4)
    qu = joint_problem.robot.to_urdf(joint_problem.robot.random_configurations(60, rng))
    ch, ca, _, ob = c.plain
    assert np.array_equal(batch_clearances_t(qu.copy(), ch, ca, ob),
                          batch_clearances(qu, c.chain, c.capsules, c.obstacle_arrays))
    paths = np.ascontiguousarray(qu.reshape(10, 6, -1))
    cfg = PathCostSettings(c.margin, c.margin + NEAR, 8, 6, 4)
    outs = []
    for f, args in ((path_cost_kernel, (c.chain, c.capsules, c.obstacle_arrays, c.reach, cfg)),
                    (path_cost_kernel_t, (ch, ca, ob, c.reach, tuple(cfg)))):
        o = [np.empty(10), np.empty(10), np.empty(10, np.int64), np.empty(10, np.int64)]
        f(paths, *args, np.zeros(10, np.bool_), *o)
        outs.append(o)
    for x, y in zip(*outs):
        assert np.array_equal(x, y)


def test_one_signature_whatever_the_flags(joint_problem):
    # each signature compiles the whole inlined kernel (about a minute of CPU): read-only inputs, JSON and URDF
    # models (read-only and writable chain arrays) must all reuse the first one
    from armplan.bench.mbm import random_cases
    from armplan.robot.urdf import load_urdf

    jp = joint_problem
    ju = random_cases(load_urdf(Path(__file__).parent / "data" / "ur5_dh.urdf"), 1, seed=2)[0].build()
    for p in (jp, ju):
        a, b = p.start.copy(), p.goal.copy()
        ro = p.start.copy()
        ro.setflags(write=False)
        p.motion_free(a, b)
        p.motion_free(ro, b)                       # a read-only start
        p.arm.collision.motion_check(ro, b, clearance=True)
        p.arm.collision.motion_free_urdf(ro, b)
    assert len(fast_motion_kernel_t.signatures) == 1, fast_motion_kernel_t.signatures
