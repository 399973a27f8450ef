import numpy as np
import pytest

from armplan.robot import fk, load_robot
from armplan.robot.ik import PositionIK, ik, ik_dls, ik_position


def _wrapdiff(a, b):
    d = a - b
    d[..., [0, 3, 5]] = (d[..., [0, 3, 5]] + np.pi) % (2 * np.pi) - np.pi
    return d


@pytest.mark.parametrize("name", ["fanuc_r2000ic_165f", "fanuc_r2000ic_165f_paper"])
def test_fk_ik_property(name, sized):
    """FK(IK(x)) = x for every returned branch, every branch within limits, the original among them."""
    m = load_robot(name)
    n = sized(2000, 100_000)
    q = m.random_configurations(n, 1234)
    worst_p, worst_r = 0.0, 0.0
    for lo in range(0, n, 20_000):
        qq = q[lo:lo + 20_000]
        t = fk(m, qq)[:, 6]
        r = ik(m, t)
        assert r.success.all()
        ok = ~np.isnan(r.solutions[..., 0])
        s = r.solutions[ok]
        tt = np.repeat(t[:, None], 8, 1)[ok]
        ts = fk(m, s)[:, 6]
        worst_p = max(worst_p, np.abs(ts[:, :3, 3] - tt[:, :3, 3]).max())
        worst_r = max(worst_r, np.abs(ts[:, :3, :3] - tt[:, :3, :3]).max())
        assert m.within_limits(s).all()
        d = np.abs(_wrapdiff(np.where(ok[..., None], r.solutions, 1e9), qq[:, None, :])).max(-1).min(-1)
        # the original configuration is one of the branches (up to 2 pi turns), except at wrist singularities
        sing = np.abs(np.sin(qq[:, 4])) < 1e-6
        assert np.all((d < 1e-7) | sing)
        assert np.all(r.residual < 1e-9)
    assert worst_p < 1e-9 and worst_r < 1e-9


def test_branch_selection_follows_reference(model):
    q = model.random_configurations(300, 7)
    t = fk(model, q)[:, 6]
    r = ik(model, t, q_ref=q + 0.01)
    assert np.abs(_wrapdiff(r.q, q)).max() < 1e-7


def test_single_target_and_reasons(model):
    q0 = np.radians([10, 20, -10, 30, -40, 50])
    r = ik(model, fk(model, q0)[6])
    assert r.success is True and r.q.shape == (6,) and r.solutions.ndim == 2 and r.reason == ""
    far = np.eye(4)
    far[:3, 3] = [5.0, 0, 0]
    r = ik(model, far)
    assert not r.success and r.reason == "out of reach" and r.residual > 1
    # a pose reached only with J5 beyond its +-125 deg: tool pointing straight back at the base
    t = fk(model, np.zeros(6))[6].copy()
    t[:3, :3] = np.diag([-1.0, -1.0, 1.0])
    r = ik(model, t)
    assert not r.success and r.reason == "joint limit"
    # wrist singular (J5 = 0): still solved and flagged
    r = ik(model, fk(model, np.zeros(6))[6])
    assert r.success and r.reason == "singular" and r.residual < 1e-9


def test_dls_fallback(model):
    q = model.random_configurations(20, 2)
    t = fk(model, q)[:, 6]
    r = ik_dls(model, t, q + 0.05)
    assert r.success.all() and np.all(r.residual < 1e-6)


def test_position_ik_family(model, sized):
    pik = PositionIK(model)
    rng = np.random.default_rng(3)
    q = model.random_configurations(sized(3000, 20000), 4)
    p = fk(model, q)[:, 6, :3, 3]
    qs, viol, pitch = pik.solve(p)
    ok = viol == 0
    assert ok.mean() > 0.5
    err = np.linalg.norm(fk(model, qs[ok])[:, 6, :3, 3] - p[ok], axis=1)
    assert err.max() < 1e-9
    assert model.within_limits(qs[ok]).all()
    assert np.all(qs[:, 3] == 0) and np.all(qs[:, 5] == 0)
    # continuity: small moves of the target give small joint moves (away from the rare jumps)
    p2 = p[ok] + rng.normal(scale=1e-4, size=(ok.sum(), 3))
    q2, v2, _ = pik.solve(p2)
    dq = np.abs(q2 - qs[ok]).max(1)
    assert np.quantile(dq[v2 == 0], 0.99) < 1e-2
    # the reference's tool-down solution at the paper's start (FANUC WORLD): [112.62, -15.82, -19.68, 0, -70.32]
    r = ik_position(model, [-0.5, 1.2, 0.6])
    assert r.success and np.allclose(np.degrees(r.q[:5]), [112.62, -15.82, -19.68, 0, -70.32], atol=0.01)
    r = ik_position(model, [5.0, 0, 0])
    assert not r.success and r.reason == "out of reach"
