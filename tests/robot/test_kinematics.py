import numpy as np
import pytest

from armplan.robot import fk, flange_pose, jacobian




def test_zero_pose(model):
    t = fk(model, np.zeros(6))
    assert t.shape == (7, 4, 4)
    assert np.allclose(t[6, :3, 3], [1.807, 0.0, 1.300], atol=1e-12)
    assert np.allclose(fk(model, np.zeros(6), frame="base_link")[6, :3, 3], [1.807, 0.0, 1.970], atol=1e-12)
    f = flange_pose(model, np.zeros(6), fanuc=True)
    # FANUC flange frame: z out of the faceplate (+X), x up (+Z)
    assert np.allclose(f[:3, 2], [1, 0, 0], atol=1e-12) and np.allclose(f[:3, 0], [0, 0, 1], atol=1e-12)


def test_fanuc_j3_is_from_the_horizontal(model):
    # with J2 tilted, J3 = 0 keeps the forearm horizontal: wrist centre height = upper arm height + 0.225
    q = np.radians([0, 30, 0, 0, 0, 0])
    t = fk(model, q)
    wc = t[4, :3, 3]
    assert np.isclose(wc[2], 1.075 * np.cos(np.radians(30)) + 0.225, atol=1e-12)
    assert np.allclose(t[4, :3, 0], [1, 0, 0], atol=1e-12)


def test_batch_matches_single(any_model):
    q = any_model.random_configurations(20, 3)
    b = fk(any_model, q)
    for i in range(3):
        assert np.allclose(b[i], fk(any_model, q[i]))


def _pin_model(m):
    pin = pytest.importorskip("pinocchio")
    pm = pin.Model()
    parent = 0
    c = m.chain
    base = pin.SE3(c.base[:3, :3].copy(), c.base[:3, 3].copy())
    for j in range(6):
        o = pin.SE3(c.origins[j][:3, :3].copy(), c.origins[j][:3, 3].copy())
        if j == 0:
            o = base * o
        jm = pin.JointModelRevoluteUnaligned(c.axes[j].copy())
        parent = pm.addJoint(parent, jm, o, f"J{j + 1}")
        inertia = pin.Inertia(c.masses[j], c.coms[j].copy(), c.inertias[j].copy())
        pm.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    pm.addFrame(pin.Frame("flange", parent, 0, pin.SE3(c.flange[:3, :3].copy(), c.flange[:3, 3].copy()),
                          pin.FrameType.OP_FRAME))
    return pin, pm


def test_against_pinocchio(any_model, sized):
    pin, pm = _pin_model(any_model)
    data = pm.createData()
    fid = pm.getFrameId("flange")
    q = any_model.random_configurations(sized(200, 5000), 11)
    ours = fk(any_model, q)
    jac = jacobian(any_model, q)
    qu = any_model.to_urdf(q)
    for i in range(len(q)):
        pin.forwardKinematics(pm, data, qu[i])
        pin.updateFramePlacements(pm, data)
        for j in range(6):
            assert np.allclose(data.oMi[j + 1].homogeneous, ours[i, j], atol=1e-12)
        assert np.allclose(data.oMf[fid].homogeneous, ours[i, 6], atol=1e-12)
        if i < 50:
            jw = pin.computeFrameJacobian(pm, data, qu[i], fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            jw = jw.copy()
            jw[:, 1] += jw[:, 2]  # FANUC columns
            assert np.allclose(jw, jac[i], atol=1e-10)


def test_jacobian_finite_differences(any_model):
    q = any_model.random_configurations(30, 5)
    jac = jacobian(any_model, q)
    h = 1e-6
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        tp, tm = fk(any_model, q + dq)[:, 6], fk(any_model, q - dq)[:, 6]
        v = (tp[:, :3, 3] - tm[:, :3, 3]) / (2 * h)
        assert np.allclose(v, jac[:, :3, k], atol=1e-7)
        dr = (tp[:, :3, :3] - tm[:, :3, :3]) / (2 * h) @ np.swapaxes(fk(any_model, q)[:, 6, :3, :3], 1, 2)
        w = np.stack([dr[:, 2, 1], dr[:, 0, 2], dr[:, 1, 0]], -1)
        assert np.allclose(w, jac[:, 3:, k], atol=1e-7)


def test_input_validation(model):
    from armplan.errors import InputError

    with pytest.raises(InputError, match=r"q: must have shape \(n, 6\)"):
        fk(model, np.zeros(5))
    with pytest.raises(InputError, match="finite"):
        fk(model, np.full(6, np.nan))
