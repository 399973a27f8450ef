"""Actuator report, D(P), QP smoothing and the batched dual-loop evaluation."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.robot.dynamics import rnea_fanuc
from armplan.trajectory import actuators as act
from armplan.trajectory import quintic as qm
from armplan.trajectory.dual_loop import dynamic_penalty_batch, evaluate_dynamics_batch
from armplan.trajectory.limits import default_limits
from armplan.trajectory.smoothing import SmoothingStatus, smooth_waypoints, smoothness_cost

START = np.deg2rad([32.71, 18.70, -45.98, 0, -44.02, -32.71])
GOAL = np.deg2rad([-21.07, 50.49, -29.24, 0, -60.76, 21.07])


def _paths(P, M=8, noise=0.05, seed=0):
    rng = np.random.default_rng(seed)
    Q = np.linspace(START, GOAL, M) + rng.normal(0, noise, (P, M, 6))
    Q[:, 0], Q[:, -1] = START, GOAL
    return Q


# ----------------------------------------------------------------------------- actuators

def test_actuator_report_by_hand():
    t = np.linspace(0, 2, 2001)
    tau = np.zeros((len(t), 6))
    tau[:, 0] = 1000.0 * np.sin(np.pi * t)       # RMS 1000/sqrt(2), peak 1000
    qd = np.zeros_like(tau)
    qd[:, 0] = 1.0
    rep = act.actuator_report(t, qd, np.zeros_like(tau), tau)
    assert rep.peak[0] == pytest.approx(1000.0)
    assert rep.rms[0] == pytest.approx(1000 / np.sqrt(2), rel=1e-5)
    assert rep.energy[0] == pytest.approx(4000 / np.pi, rel=1e-5)        # int |1000 sin| dt over 2 s
    assert rep.energy_signed[0] == pytest.approx(0.0, abs=1e-6)
    L = act.default_actuator_limits()
    expect = (0.5 * 1000 / L.tau_peak[0] + 0.3 * rep.rms[0] / L.tau_cont[0]
              + 0.2 * rep.energy[0] / (L.tau_cont[0] * L.vel[0]))
    assert rep.D == pytest.approx(expect)
    assert rep and not rep.violations
    assert rep.peak_margin[0] == pytest.approx(0.9)


def test_actuator_report_flags_violations():
    t = np.linspace(0, 1, 101)
    tau = np.zeros((101, 6))
    tau[:, 1] = 25000.0
    qd = np.zeros_like(tau)
    qd[:, 4] = 4.0
    rep = act.actuator_report(t, qd, np.zeros_like(tau), tau)
    assert not rep and rep.hard_violation
    assert rep.D > act.PROHIBITIVE_PENALTY
    text = " | ".join(rep.violations)
    assert "J2: peak torque" in text and "J2: rms torque" in text and "J5: velocity" in text
    with pytest.raises(InputError, match="uniformly spaced"):
        act.actuator_report(np.r_[0, 0.1, 0.3], np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 6)))
    with pytest.raises(InputError, match=r"tau\[0\]\[2\]: must be finite"):
        bad = np.zeros((3, 6))
        bad[0, 2] = np.inf
        act.actuator_report(np.r_[0, 1, 2.0], np.zeros((3, 6)), np.zeros((3, 6)), bad)


# ----------------------------------------------------------------------------- smoothing

def test_smoothing_reduces_cost_and_respects_trust_region():
    Q = _paths(1, 10, noise=0.08, seed=3)[0]
    r = smooth_waypoints(Q, delta=0.05)
    assert r and r.status == SmoothingStatus.SMOOTHED
    assert r.cost_after < r.cost_before
    assert np.abs(r.path - Q).max() <= 0.05 + 1e-7
    np.testing.assert_array_equal(r.path[[0, -1]], Q[[0, -1]])
    assert default_limits().position_excess(r.path).max() <= 1e-9


def test_smoothing_collision_fallbacks():
    Q = _paths(1, 8, noise=0.08, seed=4)[0]
    calls = []

    def never(path):
        calls.append(path)
        return False

    r = smooth_waypoints(Q, collision_check=never, max_halvings=3)
    assert not r and r.status == SmoothingStatus.COLLIDED
    np.testing.assert_array_equal(r.path, Q)
    assert len(calls) == 4 and r.attempts == 4

    # accept only paths within 0.02 rad of the original: the first (0.05) fails, 0.025 then 0.0125
    ok = lambda p: np.abs(p - Q).max() <= 0.02  # noqa: E731
    r2 = smooth_waypoints(Q, delta=0.05, collision_check=ok)
    assert r2.status == SmoothingStatus.SMOOTHED_SHRUNK
    assert np.abs(r2.path - Q).max() <= 0.02
    assert r2.cost_after <= smoothness_cost(Q)


def test_smoothing_input_checks():
    Q = _paths(1, 5)[0]
    bad = Q.copy()
    bad[2, 1] = 2.0  # J2 beyond +76 deg
    with pytest.raises(InputError, match=r"waypoints\[2\]\[1\]: .* outside the joint limits"):
        smooth_waypoints(bad)
    with pytest.raises(InputError, match="delta"):
        smooth_waypoints(Q, delta=-1)
    assert smooth_waypoints(Q[:2]).status == SmoothingStatus.NOTHING_TO_DO


# ----------------------------------------------------------------------------- dual loop

def test_dual_loop_matches_single_pipeline(model):
    Q = _paths(5, 6)
    res = evaluate_dynamics_batch(model, Q, samples_per_segment=20)
    for p in range(5):
        tr = qm.quintic_trajectory(Q[p], iterations=3)
        assert res.duration[p] == pytest.approx(tr.duration, rel=1e-9)
        K = 20 * 5 + 1
        t = np.linspace(0, tr.duration, K)
        q, qd, qdd = tr.sample(t)
        from armplan.robot.dynamics import DEFAULT_FRICTION
        tau = rnea_fanuc(model.chain, q, qd, qdd, payload=165.0, friction=DEFAULT_FRICTION)
        rep = act.actuator_report(t, qd, qdd, tau)
        assert res.D[p] == pytest.approx(rep.D, rel=1e-9)
        np.testing.assert_allclose(res.peak[p], rep.peak, rtol=1e-9)


def test_dual_loop_backends_agree_and_payload_matters(model):
    Q = _paths(20, 7)
    a = evaluate_dynamics_batch(model, Q, backend="numba")
    b = evaluate_dynamics_batch(model, Q, backend="numpy")
    np.testing.assert_allclose(a.D, b.D, rtol=1e-9)
    D0, _ = dynamic_penalty_batch(model, Q, payload=None)
    assert np.all(a.D > D0)                       # the rated payload costs torque
    assert a.D.shape == (20,) and a.hard_violation.dtype == bool


def test_dual_loop_flags_hard_violations(model):
    Q = _paths(4, 6)
    tight = act.ActuatorLimits(tau_peak=np.full(6, 100.0), tau_cont=np.full(6, 50.0),
                               vel=default_limits().vel, acc=default_limits().acc)
    D, hard = dynamic_penalty_batch(model, Q, actuator_limits=tight)
    assert hard.all() and np.all(D >= act.PROHIBITIVE_PENALTY)
    D, hard = dynamic_penalty_batch(model, Q)
    assert not hard.any() and np.all(D < 10)


def test_dual_loop_with_smoothing(model):
    Q = _paths(3, 8, noise=0.08)
    r = evaluate_dynamics_batch(model, Q, smoothing=True, collision_check=lambda p: True)
    assert r.smoothed.all()
    assert np.all([smoothness_cost(r.paths[i]) < smoothness_cost(Q[i]) for i in range(3)])


def test_dual_loop_input_errors(model):
    with pytest.raises(InputError, match="joint_paths"):
        dynamic_penalty_batch(model, np.zeros((2, 5, 5)))
    Q = _paths(2, 4)
    Q[1, 2, 3] = np.nan
    with pytest.raises(InputError, match=r"joint_paths\[1\]\[2\]\[3\]: must be finite"):
        dynamic_penalty_batch(model, Q)
