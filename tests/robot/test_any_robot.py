"""Any URDF robot through ArmProblem / JointProblem / rrt_connect_joint: N dof, joint-space ends, numeric IK.

Robots: the spherized Panda (7 dof, SRDF self pairs), the UR5 fixture (6 dof, no analytic IK: numeric), the
4-dof chain of ``test_fastcheck`` (revolute + prismatic). Every returned path is checked by an independent
dense sampling of the exact clearance kernel (``ArmCollision.clearance``, not the verdict kernel).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from armplan import planners
from armplan.errors import InputError
from armplan.geometry.obstacles import Obstacles
from armplan.problems import ArmProblem, JointProblem
from armplan.result import Status
from armplan.robot.kinematics import fk
from armplan.robot.urdf import load_urdf
from armplan.world import World

from .test_fastcheck import FOUR_DOF

MBM = Path("/work/shared/benchmarks/mbm-panda")
DATA = Path(__file__).parent / "data"


def _world(obstacles: Obstacles, half: float = 2.0) -> World:
    z = np.zeros(3)
    return World(name="any-robot", description="test", dim=3, units="m", scale=1.0, lower=-half * np.ones(3),
                 upper=half * np.ones(3), start=z, goal=z, obstacles=obstacles, robot="urdf", frame=None)


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    p = tmp_path_factory.mktemp("robots") / "four_dof.urdf"
    p.write_text(FOUR_DOF)
    # the UR5 fixture's test spheres sit on the joint axes: its remaining self pairs depend on one joint each
    # and cut the +-2 pi joint box into slabs that joint-space lines cannot cross, so it plans against
    # obstacles only here (its self pairs are covered in test_fastcheck)
    ur5 = dataclasses.replace(load_urdf(DATA / "ur5_dh.urdf"), self_collision=False)
    out = {"four": load_urdf(p), "ur5": ur5}
    if (MBM / "panda_spherized.urdf").exists():
        out["panda"] = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    return out


def _scene(m, rng, n_obs: int = 4):
    """Obstacles placed where they miss two random free configurations (returned as start and goal)."""
    reach = float(np.linalg.norm(fk(m, m.random_configurations(100, 0))[:, :, :3, 3], axis=2).max())
    while True:
        c = rng.uniform(-0.7, 0.7, (n_obs, 3)) * reach
        obs = Obstacles(3, c[:2], rng.uniform(0.05, 0.12, 2) * reach, c[2:], rng.uniform(0.05, 0.15, (n_obs - 2, 3))
                        * reach)
        ap = ArmProblem(_world(obs, 2 * reach), robot=m, margin=0.01, start_q=m.mid, goal_q=m.mid)
        q = m.random_configurations(40, rng)
        ok = ap.robot_clearance(q) >= 0.02
        if ok.sum() >= 2:
            qs, qg = q[ok][:2]
            return obs, reach, qs, qg


def _dense_ok(ap: ArmProblem, q: np.ndarray) -> bool:
    """Independent check: every joint line sampled at <= 2 mrad steps, exact clearance >= margin."""
    for a, b in zip(q[:-1], q[1:]):
        n = max(2, int(np.ceil(np.abs(b - a).max() / 0.002)) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        if ap.robot_clearance(a + s * (b - a)).min() < ap.margin - 1e-12:
            return False
    return bool(ap.robot.within_limits(q).all())


@pytest.mark.parametrize("name", ["panda", "ur5", "four"])
def test_rrt_connect_joint_plans_any_robot_in_joint_space(robots, name, sized):
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    rng = np.random.default_rng({"panda": 0, "ur5": 1, "four": 2}[name])
    n_ok = 0
    for k in range(sized(2, 8)):
        obs, reach, qs, qg = _scene(m, rng)
        ap = ArmProblem(_world(obs, 2 * reach), robot=m, margin=0.01, start_q=qs, goal_q=qg, shortcut=True)
        jp = JointProblem(ap)
        assert jp.dim == m.dof and not ap.analytic
        assert np.array_equal(jp.start, qs) and np.array_equal(jp.goal, qg)
        assert np.allclose(ap.start, fk(m, qs)[m.dof, :3, 3])
        r = planners.get("rrt_connect_joint", max_iterations=3000).solve(jp, k)
        if r.status == Status.EXACT:
            n_ok += 1
            q = np.asarray(r.path)
            assert q.shape[1] == m.dof and np.allclose(q[0], qs) and np.allclose(q[-1], qg)
            assert jp.validate(q).valid and _dense_ok(ap, q)
            assert r.extras["joint_convention"] == "URDF, rad" and r.extras["clearance_m"] >= 0.01
        else:
            assert r.path is None or not r.success
    assert n_ok >= 1


@pytest.mark.parametrize("name", ["panda", "four"])
def test_joint_space_ends_are_checked(robots, name):
    if name not in robots:
        pytest.skip("Panda files not present")
    m = robots[name]
    obs, reach, qs, qg = _scene(m, np.random.default_rng(3))
    w = _world(obs, 2 * reach)
    with pytest.raises(InputError, match="start_q"):
        ArmProblem(w, robot=m, start_q=qs[:-1], goal_q=qg)
    with pytest.raises(InputError, match="goal_q"):
        ArmProblem(w, robot=m, start_q=qs, goal_q=[float("nan")] * m.dof)
    out = m.upper + 0.1
    jp = JointProblem(ArmProblem(w, robot=m, start_q=out, goal_q=qg))
    r = planners.get("rrt_connect_joint").solve(jp, 0)
    assert r.status == Status.INVALID_START and "start_q" in r.message and r.path is None
    # a goal inside an obstacle: the obstacle's sphere centred on the goal's flange
    fl = fk(m, qg)[m.dof, :3, 3]
    hit = Obstacles(3, fl[None], np.array([0.05]), np.zeros((0, 3)), np.zeros((0, 3)))
    r = planners.get("rrt_connect_joint").solve(JointProblem(ArmProblem(_world(hit, 2 * reach), robot=m,
                                                                        start_q=qs, goal_q=qg)), 0)
    assert r.status == Status.INVALID_GOAL and "collides" in r.message


def test_numeric_ik_for_cartesian_ends(robots):
    """A UR5 world with Cartesian ends: the numeric IK (fixed flange orientation) gives end configurations
    whose flange is at the start and goal; the joint problem plans between them."""
    m = robots["ur5"]
    rng = np.random.default_rng(4)
    obs, reach, qs, qg = _scene(m, rng, 4)
    ps, pg = fk(m, qs)[m.dof, :3, 3], fk(m, qg)[m.dof, :3, 3]
    ap0 = ArmProblem(_world(obs, 2 * reach), robot=m, margin=0.01, start_q=qs, goal_q=qs)
    rot = fk(m, qs)[m.dof, :3, :3]
    w = World(name="ur5-cart", description="", dim=3, units="m", scale=1.0, lower=-2 * reach * np.ones(3),
              upper=2 * reach * np.ones(3), start=ps, goal=ps + 0.3 * (pg - ps), obstacles=obs, robot="urdf",
              frame=None)
    ap = ArmProblem(w, robot=m, margin=0.01)
    assert not ap.analytic and ap0.analytic is False
    q, code = ap.end_configurations()
    t = fk(m, q)[:, m.dof]
    assert np.allclose(t[:, :3, 3], [w.start, w.goal], atol=1e-8)
    assert np.allclose(t[0, :3, :3], fk(m, m.mid)[m.dof, :3, :3], atol=1e-7)
    with pytest.raises(InputError, match="orientation"):
        ArmProblem(w, robot=m, orientation="search")
    if (code == 0).all():
        r = planners.get("rrt_connect_joint").solve(JointProblem(ap), 0)
        assert r.status == Status.EXACT and _dense_ok(ap, np.asarray(r.path))
    assert rot.shape == (3, 3)
