"""Identity tests of the batched RNEA (armplan.robot.dynamics) against physics and pinocchio."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.robot import dynamics as dyn

_spec = importlib.util.spec_from_file_location(
    "_refchain", Path(__file__).resolve().parents[1] / "trajectory" / "_refchain.py")
_refchain = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_refchain)


@pytest.fixture(scope="module")
def chain():
    return _refchain.get_chain()


def _states(rng, n):
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    qd = rng.uniform(-2, 2, (n, 6))
    qdd = rng.uniform(-5, 5, (n, 6))
    return q, qd, qdd


def test_reference_gravity_examples(chain):
    """The reference's derived gravity torques (URDF axes) are reproduced to 1 N m."""
    qf = np.deg2rad([[0, 76, -10, 0, 0, 0], [0, -60, 0, 0, 0, 0]])
    z = np.zeros_like(qf)
    t0 = dyn.rnea(chain, dyn.fanuc_to_urdf(qf), z, z)
    t1 = dyn.rnea(chain, dyn.fanuc_to_urdf(qf), z, z, payload=165.0)
    np.testing.assert_allclose(t0[0], [0, -5214, 1284, 5, 11, 0], atol=1.0)
    np.testing.assert_allclose(t1[0], [0, -9349, 3730, 5, 354, 0], atol=1.0)
    np.testing.assert_allclose(t1[1], [0, 1364, 3653, 5, 359, 0], atol=1.0)


@pytest.mark.parametrize("payload", [None, 165.0])
def test_gravity_is_gradient_of_potential(chain, payload):
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, (8, 6))
    tg = dyn.gravity_torques(chain, q, payload=payload)
    h = 1e-6
    grad = np.empty_like(q)
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        grad[:, j] = (dyn.potential_energy(chain, q + e, payload)
                      - dyn.potential_energy(chain, q - e, payload)) / (2 * h)
    np.testing.assert_allclose(tg, grad, atol=1e-4 * np.abs(tg).max())


def test_linear_in_acceleration(chain):
    rng = np.random.default_rng(2)
    q, qd, a1 = _states(rng, 16)
    a2 = rng.uniform(-5, 5, (16, 6))
    z = np.zeros_like(q)
    t0 = dyn.rnea(chain, q, qd, z, payload=165.0)
    lhs = dyn.rnea(chain, q, qd, a1 + a2, payload=165.0) - t0
    rhs = (dyn.rnea(chain, q, qd, a1, payload=165.0) - t0) + (dyn.rnea(chain, q, qd, a2, payload=165.0) - t0)
    np.testing.assert_allclose(lhs, rhs, atol=1e-8 * np.abs(lhs).max())
    # and M(q) from unit accelerations is symmetric positive definite, M qd.qd/2 = kinetic energy
    zq = np.zeros_like(q)
    tg = dyn.rnea(chain, q, zq, zq, payload=165.0)
    M = np.stack([dyn.rnea(chain, q, zq, np.tile(np.eye(6)[j], (16, 1)), payload=165.0) - tg
                  for j in range(6)], axis=2)
    np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-8 * np.abs(M).max())
    assert np.all(np.linalg.eigvalsh(M) > 0)
    T = 0.5 * np.einsum("ni,nij,nj->n", qd, M, qd)
    np.testing.assert_allclose(T, dyn.kinetic_energy(chain, q, qd, payload=165.0), rtol=1e-9)


def test_power_balance_along_trajectory(chain):
    """d/dt (T + V) = tau . qd without friction, along a smooth analytic trajectory."""
    t = np.linspace(0.0, 2.0, 4001)
    rng = np.random.default_rng(3)
    A, w, ph = rng.uniform(0.2, 1.0, 6), rng.uniform(0.5, 2.0, 6), rng.uniform(0, 6, 6)
    q = A * np.sin(w * t[:, None] + ph)
    qd = A * w * np.cos(w * t[:, None] + ph)
    qdd = -A * w ** 2 * np.sin(w * t[:, None] + ph)
    tau = dyn.rnea(chain, q, qd, qdd, payload=165.0)
    E = dyn.kinetic_energy(chain, q, qd, 165.0) + dyn.potential_energy(chain, q, 165.0)
    dE = np.gradient(E, t)
    P = np.einsum("ni,ni->n", tau, qd)
    inner = slice(5, -5)
    assert np.abs(dE[inner] - P[inner]).max() < 1e-4 * np.abs(P).max()


def test_fanuc_mapping_by_virtual_work(chain):
    """tau_fanuc . dq_fanuc = tau_urdf . dq_urdf for every virtual displacement."""
    rng = np.random.default_rng(4)
    q, qd, qdd = _states(rng, 10)
    tf = dyn.rnea_fanuc(chain, q, qd, qdd, payload=165.0)
    tu = dyn.rnea(chain, dyn.fanuc_to_urdf(q), dyn.fanuc_to_urdf(qd), dyn.fanuc_to_urdf(qdd), payload=165.0)
    dqf = rng.normal(size=(10, 6))
    np.testing.assert_allclose(np.einsum("ni,ni->n", tf, dqf),
                               np.einsum("ni,ni->n", tu, dyn.fanuc_to_urdf(dqf)), rtol=1e-10, atol=1e-6)
    np.testing.assert_allclose(tf[:, 1], tu[:, 1] + tu[:, 2])
    np.testing.assert_allclose(tf[:, 2], tu[:, 2])
    np.testing.assert_allclose(dyn.torque_fanuc_to_urdf(tf), tu, atol=1e-9)
    # gravity in FANUC coordinates is the gradient of V(q_urdf(q_fanuc))
    h = 1e-6
    e = np.zeros(6)
    e[1] = h
    V = lambda x: dyn.potential_energy(chain, dyn.fanuc_to_urdf(x), 165.0)  # noqa: E731
    z = np.zeros_like(q)
    g2 = (V(q + e) - V(q - e)) / (2 * h)
    np.testing.assert_allclose(dyn.rnea_fanuc(chain, q, z, z, payload=165.0)[:, 1], g2,
                               atol=1e-4 * np.abs(g2).max())


def test_friction_model(chain):
    q = np.zeros((3, 6))
    qd = np.array([[0.0] * 6, [1.0] * 6, [-1.0] * 6])
    z = np.zeros_like(q)
    base = dyn.rnea_fanuc(chain, q, qd, z)
    fr = dyn.rnea_fanuc(chain, q, qd, z, friction=dyn.DEFAULT_FRICTION) - base
    np.testing.assert_allclose(fr[0], 0.0, atol=1e-12)          # smooth: zero at rest
    np.testing.assert_allclose(fr[1], -fr[2])                   # odd
    expect = np.array(dyn.DEFAULT_FRICTION.viscous) + np.array(dyn.DEFAULT_FRICTION.coulomb)
    np.testing.assert_allclose(fr[1], expect, rtol=1e-6)
    assert np.all(fr[1] > 0)                                    # dissipative


def test_input_errors(chain):
    q = np.zeros((2, 6))
    with pytest.raises(InputError, match=r"qd\[1\]\[3\]: must be finite"):
        bad = q.copy()
        bad[1, 3] = np.nan
        dyn.rnea(chain, q, bad, q)
    with pytest.raises(InputError, match="qdd: must have shape"):
        dyn.rnea(chain, q, q, np.zeros((2, 5)))
    with pytest.raises(InputError, match="payload"):
        dyn.rnea(chain, q, q, q, payload=-1.0)


def _pin_model(chain, payload):
    pin = pytest.importorskip("pinocchio")
    model = pin.Model()
    parent = 0
    for i in range(6):
        O = np.asarray(chain.origins[i])
        jm = pin.JointModelRevoluteUnaligned(np.asarray(chain.axes[i], float))
        parent = model.addJoint(parent, jm, pin.SE3(O[:3, :3], O[:3, 3]), f"J{i + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(float(chain.masses[i]), np.asarray(chain.coms[i], float),
                                                    np.asarray(chain.inertias[i], float)), pin.SE3.Identity())
    if payload:
        F = np.asarray(chain.flange)
        model.appendBodyToJoint(parent, pin.Inertia(payload, F[:3, 3], np.zeros((3, 3))), pin.SE3.Identity())
    model.gravity.linear = np.asarray(chain.gravity, float)
    return pin, model


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("payload", [0.0, 165.0])
def test_matches_pinocchio(chain, payload, backend):
    pin, model = _pin_model(chain, payload)
    data = model.createData()
    rng = np.random.default_rng(5)
    q, qd, qdd = _states(rng, 200)
    ours = dyn.rnea(chain, q, qd, qdd, payload=payload, backend=backend)
    ref = np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(q))])
    err = np.abs(ours - ref).max()
    assert err < 1e-8 * max(1.0, np.abs(ref).max()), err


def test_batch_equals_single(chain):
    rng = np.random.default_rng(6)
    q, qd, qdd = _states(rng, 5)
    batch = dyn.rnea(chain, q, qd, qdd, payload=165.0)
    for k in range(5):
        np.testing.assert_allclose(dyn.rnea(chain, q[k], qd[k], qdd[k], payload=165.0)[0], batch[k])


def test_one_rnea_for_both_conventions(chain):
    """``rnea_fanuc`` is ``rnea(..., convention="fanuc")``: the same numbers on both backends, friction
    on the FANUC joint velocities; a bad convention or a non-6-joint FANUC call names the field."""
    rng = np.random.default_rng(11)
    q, qd, qdd = _states(rng, 80)
    for backend in ("numpy", "numba"):
        tf = dyn.rnea(chain, q, qd, qdd, payload=165.0, friction=dyn.DEFAULT_FRICTION, backend=backend,
                      convention="fanuc")
        np.testing.assert_array_equal(tf, dyn.rnea_fanuc(chain, q, qd, qdd, payload=165.0,
                                                         friction=dyn.DEFAULT_FRICTION, backend=backend))
        tu = dyn.rnea(chain, dyn.fanuc_to_urdf(q), dyn.fanuc_to_urdf(qd), dyn.fanuc_to_urdf(qdd), payload=165.0,
                      backend=backend)
        np.testing.assert_allclose(tf, dyn.torque_urdf_to_fanuc(tu) + dyn.DEFAULT_FRICTION.torque(qd), atol=1e-9)
    with pytest.raises(InputError, match="^convention: must be one of urdf, fanuc"):
        dyn.rnea(chain, q, qd, qdd, convention="FANUC")


PRISMATIC_URDF = """<robot name="rprp">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.01 0.02 0.1"/><mass value="4.0"/>
    <inertia ixx="0.05" ixy="0.001" ixz="0.002" iyy="0.04" iyz="0.003" izz="0.03"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.1 0 -0.02"/><mass value="2.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.025"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0.05 0.03"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0.0005" ixz="0" iyy="0.012" iyz="0.001" izz="0.008"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.02 0 0.04"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial></link>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="l1"/><origin xyz="0.1 0 0.3" rpy="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.4" velocity="0.1" effort="450"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.05 0 0.2" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1" effort="100"/></joint>
  <joint name="slide" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0" rpy="0 0.4 0.1"/>
    <axis xyz="0.6 0 0.8"/><limit lower="-0.2" upper="0.2" velocity="0.3" effort="200"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0.1 0.05" rpy="0.2 0.1 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="50"/></joint>
</robot>"""


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_prismatic_joints_match_pinocchio_from_the_same_urdf(backend):
    # A linear track or torso lift (MotionBenchMaker's Fetch) made every plan fail after planning: the dynamics
    # refused prismatic joints. Reference: pinocchio's own URDF parser and RNEA (independent of our loader).
    pin = pytest.importorskip("pinocchio")
    from armplan.robot.urdf import load_urdf

    chain = load_urdf(PRISMATIC_URDF, require_geometry=False).chain
    model = pin.buildModelFromXML(PRISMATIC_URDF)
    data = model.createData()
    np.testing.assert_allclose(chain.gravity, model.gravity.linear)
    rng = np.random.default_rng(21)
    q = np.column_stack([rng.uniform(0, 0.4, 100), rng.uniform(-3, 3, 100), rng.uniform(-0.2, 0.2, 100),
                         rng.uniform(-3, 3, 100)])
    qd, qdd = rng.normal(0, 1, (100, 4)), rng.normal(0, 3, (100, 4))
    ours = dyn.rnea(chain, q, qd, qdd, backend=backend)
    ref = np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(q))])
    assert np.abs(ours - ref).max() < 1e-9 * max(1.0, np.abs(ref).max())
    # energy balance on the same chain: d(T + V)/dt = tau . qd with no friction (kinetic/potential energies)
    h = 1e-6
    q0, v0, a0 = q[:5], qd[:5], qdd[:5]
    e = lambda qq, vv: dyn.kinetic_energy(chain, qq, vv) + dyn.potential_energy(chain, qq)
    dE = (e(q0 + h * v0, v0 + h * a0) - e(q0 - h * v0, v0 - h * a0)) / (2 * h)
    np.testing.assert_allclose(dE, np.einsum("ni,ni->n", dyn.rnea(chain, q0, v0, a0, backend=backend), v0),
                               rtol=1e-5, atol=1e-6)
