"""OPW analytic IK: all 8 branches against py-opw-kinematics, round trips, the FANUC parameters as data."""
from __future__ import annotations

import math

import numpy as np
import pytest

from armplan.errors import RobotModelError
from armplan.robot import fk, ik
from armplan.robot.opw import OPWParameters, OPWSolver, ik_opw, opw_fk, opw_ik

opw = pytest.importorskip("py_opw_kinematics")

# published OPW parameter sets (m): opw_kinematics / py-opw-kinematics examples
ROBOTS = {
    "fanuc_r2000ib_200r": dict(a1=0.720, a2=-0.225, b=0.0, c1=0.600, c2=1.075, c3=1.280, c4=0.235,
                               offsets=(0, 0, -math.pi / 2, 0, 0, 0)),
    "kuka_kr6_r700": dict(a1=0.025, a2=-0.035, b=0.0, c1=0.400, c2=0.315, c3=0.365, c4=0.080,
                          offsets=(0, -math.pi / 2, 0, 0, 0, 0), signs=(-1, 1, 1, -1, 1, -1)),
    "abb_irb2400_10": dict(a1=0.100, a2=-0.135, b=0.0, c1=0.615, c2=0.705, c3=0.755, c4=0.085,
                           offsets=(0, 0, -math.pi / 2, 0, 0, 0)),
    "staubli_tx40_lateral": dict(a1=0.0, a2=0.0, b=0.035, c1=0.320, c2=0.225, c3=0.225, c4=0.065),
}


def _reference(p: OPWParameters):
    km = opw.KinematicModel(a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4, offsets=tuple(p.offsets),
                            flip_axes=tuple(s < 0 for s in p.signs))
    return opw.Robot(km, degrees=False)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_fk_and_all_branches_match_py_opw(name, sized):
    p = OPWParameters(**ROBOTS[name])
    ref = _reference(p)
    rng = np.random.default_rng(7)
    q = rng.uniform(-2.5, 2.5, (sized(40, 400), 6))
    th = np.asarray(p.signs) * q - np.asarray(p.offsets)
    poses = opw_fk(p, th)
    ref_poses = np.array([ref.forward(tuple(x)).as_matrix() for x in q])
    assert np.abs(poses - ref_poses).max() < 1e-12
    from scipy.spatial.transform import RigidTransform

    rr = ref.reach(RigidTransform.from_matrix(ref_poses))
    ours = (opw_ik(p, poses) + np.asarray(p.offsets)) * np.asarray(p.signs)
    ok = ~np.isnan(rr.joints[..., 0])
    assert np.array_equal(ok, ~np.isnan(ours[..., 0]))
    d = np.angle(np.exp(1j * (ours - rr.joints)))  # same angle up to 2 pi
    assert np.abs(d[ok]).max() < 1e-7
    # every branch reproduces the pose; the generating configuration is among them
    back = opw_fk(p, np.where(np.isnan(ours), 0, np.asarray(p.signs) * ours - np.asarray(p.offsets)))
    assert np.abs(back - poses[:, None])[ok].max() < 1e-9
    dist = np.abs(np.angle(np.exp(1j * (ours - q[:, None])))).max(axis=2)
    assert np.nanmin(dist, axis=1).max() < 1e-7


def test_fanuc_opw_parameters_are_data_and_match_the_analytic_ik(model, sized):
    assert model.opw == OPWParameters(a1=0.312, a2=-0.225, b=0.0, c1=0.67, c2=1.075, c3=1.28, c4=0.215,
                                      offsets=(0, 0, -math.pi / 2, 0, 0, 0), signs=(1, 1, -1, -1, -1, -1))
    q = model.random_configurations(sized(100, 2000), 11)
    poses = fk(model, q)[:, 6]
    r = ik_opw(model, poses, q_ref=q)
    assert r.success.all() and r.residual.max() < 1e-9 and np.abs(r.q - q).max() < 1e-7
    # same valid branch set as the hand-written analytic solver
    a = ik(model, poses, q_ref=q)
    for i in range(len(q)):
        s1 = r.solutions[i][~np.isnan(r.solutions[i, :, 0])]
        s2 = a.solutions[i][~np.isnan(a.solutions[i, :, 0])]
        assert len(s1) == len(s2)
        for x in s2:
            # the same branch; the turn of J4/J6 (range 4 pi) may differ by 2 pi far from the reference
            assert np.abs(np.angle(np.exp(1j * (s1 - x)))).max(axis=1).min() < 1e-7


def test_opw_wrist_singularity_and_reach(model):
    q = np.array([0.3, 0.2, -0.1, 0.7, 0.0, -0.4])  # J5 = 0: only J4 + J6 is defined
    pose = fk(model, q)[6]
    r = ik_opw(model, pose, q_ref=q)
    assert r.success and r.residual < 1e-9 and abs(r.q[3] - q[3]) < 1e-9
    far = np.eye(4)
    far[:3, 3] = [10.0, 0, 1]
    r = ik_opw(model, far)
    assert not r.success and r.reason == "out of reach"


def test_opw_parameters_that_do_not_describe_the_chain_raise(model):
    bad = OPWParameters(a1=0.3, a2=-0.225, b=0.0, c1=0.67, c2=1.075, c3=1.28, c4=0.215,
                        offsets=(0, 0, -math.pi / 2, 0, 0, 0), signs=(1, 1, -1, -1, -1, -1))
    with pytest.raises(RobotModelError, match="do not describe the chain"):
        OPWSolver(model, bad)
    with pytest.raises(RobotModelError, match=r"robot.opw.signs"):
        OPWParameters.from_dict({**model.opw.to_dict(), "signs": [1, 1, 2, 1, 1, 1]}, "robot.opw")
