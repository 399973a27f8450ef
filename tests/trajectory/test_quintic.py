"""Quintic trajectory: boundary conditions, C0..C4 continuity, limits, derivatives, properties."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

from armplan.errors import InputError
from armplan.trajectory import quintic as qm
from armplan.trajectory.limits import ACC_NOMINAL, VEL_MAX

EPS = 1e-9


def _waypoints(seed, n=7, spread=1.0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(-spread, spread, (n, 6)), axis=0)


def _check(tr, Q):
    # interpolation, rest at both ends
    np.testing.assert_allclose(tr.sample(tr.knots)[0], Q, atol=1e-9)
    for order in (1, 2):
        np.testing.assert_allclose(tr.derivative([0.0, tr.duration], order), 0.0, atol=1e-9)
    # continuity of q, qd, qdd (and jerk, snap: C4 spline) at interior knots
    if len(Q) > 2:
        c = tr.coeffs
        h = tr.durations
        for order in range(5):
            left = qm._polyval(qm._deriv(c[:-1], order), h[:-1])
            right = qm._deriv(c[1:], order)[:, 0]
            scale = max(1.0, np.abs(left).max())
            np.testing.assert_allclose(left, right, atol=1e-8 * scale, err_msg=f"order {order}")
    # limits held on a dense sampling and by the rigorous bounds
    s = tr.sample_uniform(tr.duration / 4000)
    assert np.all(np.abs(s.qd) <= tr.vmax * (1 + EPS))
    assert np.all(np.abs(s.qdd) <= tr.amax * (1 + EPS))
    vb, ab = tr.peak_bounds()
    assert np.all(vb <= tr.vmax * (1 + EPS)) and np.all(ab <= tr.amax * (1 + EPS))
    assert np.all(np.abs(s.qd).max(axis=0) <= vb * (1 + 1e-9) + 1e-12)   # atol: subnormal motions
    assert np.all(np.abs(s.qdd).max(axis=0) <= ab * (1 + 1e-9) + 1e-12)
    # time-optimal under the final uniform scaling: some limit is (nearly) active
    if np.abs(np.diff(Q, axis=0)).max() > 1e-3:
        assert max((vb / tr.vmax).max(), (ab / tr.amax).max()) > 1 - 1e-6
    assert np.all(np.isfinite(s.q)) and np.all(np.isfinite(s.jerk))


@pytest.mark.parametrize("scaling", ["per-segment", "uniform"])
@pytest.mark.parametrize("seed", range(4))
def test_random_paths(seed, scaling):
    Q = _waypoints(seed)
    tr = qm.quintic_trajectory(Q, time_scaling=scaling)
    _check(tr, Q)
    np.testing.assert_allclose(tr.vmax, VEL_MAX)
    np.testing.assert_allclose(tr.amax, ACC_NOMINAL)


def test_per_segment_never_slower_than_uniform():
    for seed in range(5):
        Q = _waypoints(seed, 9)
        assert (qm.quintic_trajectory(Q).duration
                <= qm.quintic_trajectory(Q, time_scaling="uniform").duration + 1e-12)


def test_numeric_derivatives():
    Q = _waypoints(11)
    tr = qm.quintic_trajectory(Q)
    t = np.linspace(0.0, tr.duration, 20001)
    q, qd, qdd = tr.sample(t)
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(q, dt, axis=0)[1:-1], qd[1:-1], atol=1e-6)
    np.testing.assert_allclose(np.gradient(qd, dt, axis=0)[1:-1], qdd[1:-1], atol=1e-5)
    np.testing.assert_allclose(np.gradient(qdd, dt, axis=0)[2:-2], tr.jerk(t)[2:-2], atol=1e-4)


def test_two_waypoints_is_rest_to_rest_quintic():
    Q = np.array([np.zeros(6), [1.0, 0, 0, 0, 0, 0]])
    tr = qm.quintic_trajectory(Q, vmax=np.ones(6), amax=100 * np.ones(6))
    # velocity-limited: T = 1.875 dq / vmax
    assert tr.duration == pytest.approx(1.875, rel=1e-3)
    _check(tr, Q)


def test_repeated_and_stationary_joints():
    Q = _waypoints(3, 5)
    Q = np.insert(Q, 2, Q[2], axis=0)   # repeated waypoint
    Q[:, 3] = 0.3                       # a joint that never moves
    tr = qm.quintic_trajectory(Q)
    _check(tr, Q)
    s = tr.sample_uniform(0.01)
    np.testing.assert_allclose(s.q[:, 3], 0.3, atol=1e-12)


def test_slowdown_and_fit_quintic():
    Q = _waypoints(5)
    tr = qm.quintic_trajectory(Q)
    slow = qm.quintic_trajectory(Q, slowdown=2.0)
    assert slow.duration == pytest.approx(2 * tr.duration)
    vb, _ = slow.peak_bounds()
    assert np.all(vb <= slow.vmax / 2 * (1 + 1e-6))
    fit = qm.fit_quintic(Q, tr.knots)
    t = np.linspace(0, tr.duration, 101)
    np.testing.assert_allclose(fit.sample(t)[0], tr.sample(t)[0], atol=1e-9)


def test_banded_equals_dense():
    rng = np.random.default_rng(8)
    Q = rng.normal(size=(3, 10, 6))
    h = rng.uniform(0.05, 3.0, (3, 9))
    np.testing.assert_allclose(qm.spline_coefficients(Q, h, "banded"),
                               qm.spline_coefficients(Q, h, "dense"), rtol=1e-8, atol=1e-8)


def test_batch_matches_single():
    Qs = np.stack([_waypoints(s, 6) for s in range(4)])
    h, c = qm.time_parameterize_batch(Qs, VEL_MAX, ACC_NOMINAL)
    for b in range(4):
        tr = qm.quintic_trajectory(Qs[b])
        np.testing.assert_allclose(h[b], tr.durations, rtol=1e-9)
    t, q, qd, qdd = qm.sample_batch(h, c, 50)
    tr = qm.quintic_trajectory(Qs[2])
    q2, qd2, qdd2 = tr.sample(t[2])
    np.testing.assert_allclose(q[2], q2, atol=1e-9)
    np.testing.assert_allclose(qdd[2], qdd2, atol=1e-7)


def test_samples_object():
    tr = qm.quintic_trajectory(_waypoints(1, 4))
    s = tr.sample_uniform(0.1)
    assert s.t[0] == 0 and s.t[-1] == pytest.approx(tr.duration)
    assert np.all(np.diff(s.t) > 0)
    s2 = s.with_tau(np.ones_like(s.q))
    d = s2.to_dict()
    assert set(d) == {"t", "q", "qd", "qdd", "jerk", "tau"}
    with pytest.raises(InputError, match="tau: must have shape"):
        s.with_tau(np.ones((2, 6)))


def test_input_errors():
    Q = _waypoints(0, 4)
    bad = Q.copy()
    bad[3, 2] = np.nan
    with pytest.raises(InputError, match=r"waypoints\[3\]\[2\]: must be finite, got nan"):
        qm.quintic_trajectory(bad)
    with pytest.raises(InputError, match="at least 2 waypoints"):
        qm.quintic_trajectory(Q[:1])
    with pytest.raises(InputError, match=r"vmax\[4\]: must be a finite number > 0"):
        qm.quintic_trajectory(Q, vmax=[1, 1, 1, 1, 0, 1])
    with pytest.raises(InputError, match="time_scaling"):
        qm.quintic_trajectory(Q, time_scaling="fast")
    with pytest.raises(InputError, match="slowdown"):
        qm.quintic_trajectory(Q, slowdown=0.5)
    with pytest.raises(InputError, match="strictly increasing"):
        qm.fit_quintic(Q, [0, 1, 1, 2])
    with pytest.raises(InputError, match="dt"):
        qm.quintic_trajectory(Q).sample_uniform(0.0)


_wp = st.integers(2, 9).flatmap(lambda n: st.lists(
    st.lists(st.floats(-3, 3, allow_nan=False), min_size=6, max_size=6), min_size=n, max_size=n))


@settings(suppress_health_check=[HealthCheck.too_slow])  # example count: ARMPLAN_TEST_SIZE profile
@given(_wp, st.sampled_from(["per-segment", "uniform"]))
def test_property_random_waypoints(wps, scaling):
    Q = np.array(wps)
    tr = qm.quintic_trajectory(Q, time_scaling=scaling)
    _check(tr, Q)


def test_numba_kernels_match_numpy():
    rng = np.random.default_rng(12)
    Q = np.cumsum(rng.uniform(-1, 1, (30, 7, 6)), axis=1)
    a = qm.time_parameterize_batch(Q, VEL_MAX, ACC_NOMINAL, backend="numba")
    b = qm.time_parameterize_batch(Q, VEL_MAX, ACC_NOMINAL, backend="numpy")
    np.testing.assert_allclose(a[0], b[0], rtol=1e-9)
    sa = qm.sample_batch(*a, 41, backend="numba")
    sb = qm.sample_batch(*a, 41, backend="numpy")
    for x, y in zip(sa, sb):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9)
    with pytest.raises(InputError, match="backend"):
        qm.sample_batch(*a, 41, backend="gpu")
