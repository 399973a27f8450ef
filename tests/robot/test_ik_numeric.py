"""Numeric IK (Levenberg-Marquardt + seeded restarts) on the UR5 fixture, the 7-axis Panda and the FANUC."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from armplan.robot import fk
from armplan.robot.ik_numeric import ik_numeric
from armplan.robot.urdf import load_urdf

DATA = Path(__file__).parent / "data"
MBM = Path("/work/shared/benchmarks/mbm-panda")


def _roundtrip(m, n, seed):
    q = m.random_configurations(n, seed)
    poses = fk(m, q)[:, m.dof]
    r = ik_numeric(m, poses, seed=seed)
    assert r.success.all(), r.reason
    assert r.residual.max() <= 1e-9 and m.within_limits(r.q).all()
    assert np.abs(fk(m, r.q)[:, m.dof] - poses).max() < 1e-8
    assert (r.iterations > 0).all()
    return r


def test_ur5_roundtrip(sized):
    _roundtrip(load_urdf(DATA / "ur5_dh.urdf"), sized(10, 200), 1)


@pytest.mark.skipif(not (MBM / "panda_spherized.urdf").exists(), reason="Panda files not present")
def test_panda_roundtrip_and_limits(sized):
    m = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    _roundtrip(m, sized(10, 200), 2)
    # a pose beyond reach: failure with a reason, best effort inside the limits, deterministic
    far = np.eye(4)
    far[:3, 3] = [2.0, 0.0, 0.5]
    a = ik_numeric(m, far, seed=3, restarts=7)
    b = ik_numeric(m, far, seed=3, restarts=7)
    assert not a.success and a.reason == "no convergence" and a.residual > 0.5
    assert m.within_limits(a.q) and np.array_equal(a.q, b.q) and a.iterations == b.iterations


def test_fanuc_numeric_agrees_with_analytic(model):
    q = model.random_configurations(5, 4)
    r = ik_numeric(model, fk(model, q)[:, 6], q0=q + 0.05)
    assert r.success.all() and np.abs(r.q - q).max() < 1e-6


def test_position_only():
    m = load_urdf(DATA / "ur5_dh.urdf")
    q = m.random_configurations(5, 5)
    t = fk(m, q)[:, 6]
    r = ik_numeric(m, t, position_only=True, seed=1)
    assert r.success.all() and np.abs(fk(m, r.q)[:, 6, :3, 3] - t[:, :3, 3]).max() < 1e-9
