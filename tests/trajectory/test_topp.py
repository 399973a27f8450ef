"""Time-optimal jerk-limited timing: limits at 1 ms samples, toppra and the analytic double-S optimum.

References: ``toppra`` (TOPP-RA, velocity / acceleration / torque, no jerk) on the very same
geometric path; the closed-form minimum-time rest-to-rest double-S profile (Biagiotti & Melchiorri,
*Trajectory Planning for Automatic Machines and Robots*, sec. 3.4) on straight joint lines.
"""
from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

from armplan.errors import InputError, RobotModelError
from armplan.robot.dynamics import DEFAULT_FRICTION, rnea_fanuc
from armplan.robot.model import load_robot, robot_from_dict
from armplan.trajectory.actuators import TAU_PEAK_URDF_EFFORT
from armplan.trajectory.path import blend_path
from armplan.trajectory.topp import (TimeOptimalTrajectory, time_optimal_timing, time_optimal_trajectory)

MODEL = load_robot(None)
DT = 1e-3
TOL = 1e-9


def _random_path(rng: np.random.Generator, n: int) -> np.ndarray:
    q = [MODEL.mid.copy()]
    while len(q) < n:
        c = q[-1] + rng.uniform(-0.7, 0.7, 6) * np.array([1.0, 0.5, 0.5, 1.0, 0.8, 1.0])
        if MODEL.within_limits(c):
            q.append(c)
    return np.array(q)


def _limits_ok(tr: TimeOptimalTrajectory, payload: float = 165.0, torque: bool = True) -> dict[str, float]:
    s = tr.sample_uniform(DT)
    r = {"vel": float((np.abs(s.qd) / MODEL.velocity).max()), "acc": float((np.abs(s.qdd) / MODEL.acceleration).max()),
         "jerk": float((np.abs(s.jerk) / MODEL.jerk).max())}
    if torque:
        tau = rnea_fanuc(MODEL.chain, s.q, s.qd, s.qdd, payload=payload, friction=DEFAULT_FRICTION)
        r["torque"] = float((np.abs(tau) / TAU_PEAK_URDF_EFFORT).max())
    return r


@pytest.fixture(scope="module")
def random_cases(test_size):
    rng = np.random.default_rng(7)
    n = 3 if test_size == "small" else 30
    return [_random_path(rng, int(rng.integers(2, 6))) for _ in range(n)]


def test_limits_at_1ms_samples(random_cases):
    for Q in random_cases:
        tr = time_optimal_trajectory(Q, model=MODEL)
        r = _limits_ok(tr)
        assert max(r.values()) <= 1.0 + TOL, r
        for k, v in tr.verification.items():
            if k != "gravity":
                assert v <= 1.0 + TOL, (k, v)
        # rest at both ends, and the motion starts and ends at the path ends
        q, qd, qdd = tr.sample([0.0, tr.duration])
        assert np.allclose(q, Q[[0, -1]], atol=1e-9)
        assert np.abs(qd).max() < 1e-9 and np.abs(qdd).max() < 1e-9


def test_derivatives_are_consistent():
    """qd, qdd, jerk are the time derivatives of q (central differences, away from jerk jumps)."""
    Q = _random_path(np.random.default_rng(3), 4)
    tr = time_optimal_trajectory(Q, model=MODEL)
    t = np.linspace(0.01, tr.duration - 0.01, 400)
    h = 1e-5
    q_p, qd_p, qdd_p = tr.sample(t + h)
    q_m, qd_m, qdd_m = tr.sample(t - h)
    _, qd, qdd = tr.sample(t)
    assert np.abs((q_p - q_m) / (2 * h) - qd).max() < 1e-5
    assert np.abs((qd_p - qd_m) / (2 * h) - qdd).max() < 1e-4
    jerk = tr.jerk(t)
    fd = (qdd_p - qdd_m) / (2 * h)
    # jerk may jump at grid nodes; all but a few samples straddle none
    close = np.all(np.abs(fd - jerk) < 1e-3 * MODEL.jerk, axis=1)
    assert close.mean() > 0.95


def _double_s(L: float, v: float, a: float, j: float) -> float:
    """Minimum rest-to-rest time of a double-S profile (Biagiotti & Melchiorri sec. 3.4)."""
    Ta = a / j + v / a if v * j >= a * a else 2 * np.sqrt(v / j)
    if L / v >= Ta:
        return L / v + Ta
    if L >= 2 * a ** 3 / j ** 2:
        Tj = a / j
        return 2 * (Tj / 2 + np.sqrt((Tj / 2) ** 2 + L / a))
    return 4 * (L / (2 * j)) ** (1 / 3)


@pytest.mark.parametrize("d", [[0.3, 0, 0, 0, 0, 0], [1.5, 0.4, -0.3, 0.2, 0.1, 0.0], [3.0, 1.0, 0.5, 2, 1, 1],
                               [0.05, 0.02, 0.0, 0.0, 0.0, 0.1]])
def test_straight_line_matches_double_s_optimum(d):
    d = np.array(d)
    Q = np.stack([MODEL.mid, MODEL.mid + d])
    e = d / np.linalg.norm(d)
    nz = np.abs(e) > 0
    lims = [float((x[nz] / np.abs(e[nz])).min()) for x in (MODEL.velocity, MODEL.acceleration, MODEL.jerk)]
    ref = _double_s(float(np.linalg.norm(d)), *lims)
    tr = time_optimal_trajectory(Q, model=MODEL, torque=False, headroom=0.0)
    assert tr.duration >= ref * (1 - 1e-6)  # nothing beats the optimum
    assert tr.duration <= ref * 1.03


class _ToppraPath:
    """A :class:`PathPiece` as a toppra geometric path."""

    def __new__(cls, piece):
        import toppra as ta

        class P(ta.interpolator.AbstractGeometricPath):
            def __call__(self, ss, order=0):
                return piece.eval(np.atleast_1d(ss), order)

            @property
            def dof(self):
                return 6

            @property
            def path_interval(self):
                return np.array([0.0, piece.length])

            @property
            def waypoints(self):
                return None

        return P()


def _toppra_duration(piece, tau_max=None, n_grid=601):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    cons = [constraint.JointVelocityConstraint(np.stack([-MODEL.velocity, MODEL.velocity], 1)),
            constraint.JointAccelerationConstraint(np.stack([-MODEL.acceleration, MODEL.acceleration], 1))]
    if tau_max is not None:
        def inv_dyn(q, qd, qdd):
            return rnea_fanuc(MODEL.chain, np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd),
                              payload=165.0)[0]
        cons.append(constraint.JointTorqueConstraint(inv_dyn, np.stack([-tau_max, tau_max], 1),
                                                     np.zeros(6)))
    inst = algo.TOPPRA(cons, _ToppraPath(piece), gridpoints=np.linspace(0, piece.length, n_grid if tau_max is None else 301),
                       parametrizer="ParametrizeConstAccel")
    jt = inst.compute_trajectory(0, 0)
    return float(jt.duration), jt


def _toppra_total(path, tau_max=None):
    """toppra's duration of a whole blended path: its rest-to-rest pieces one after the other."""
    out = [_toppra_duration(p, tau_max) for p in path.pieces]
    return sum(d for d, _ in out), [jt for _, jt in out]


@pytest.mark.parametrize("seed", [0, 1])
def test_against_toppra_same_path(seed):
    """Ours within a few percent of toppra's time-optimal duration on the same path and limits.

    toppra has no jerk limit, so ours runs with a jerk limit 50x the model's (the comparison) and
    with the model's (never faster than toppra, and no limit toppra keeps broken).
    """
    Q = _random_path(np.random.default_rng(seed), 4)
    path = blend_path(Q)
    assert "blend" in path.corner
    ref, jts = _toppra_total(path)
    fast = time_optimal_trajectory(Q, model=MODEL, jmax=50 * MODEL.jerk, torque=False, headroom=0.0, grid_step=0.01)
    assert abs(fast.duration / ref - 1) < 0.03, (fast.duration, ref)
    tr = time_optimal_trajectory(Q, model=MODEL, torque=False)
    assert tr.duration >= ref * 0.999
    s = tr.sample_uniform(DT)
    assert (np.abs(s.qd) <= MODEL.velocity * (1 + TOL)).all()
    assert (np.abs(s.qdd) <= MODEL.acceleration * (1 + TOL)).all()
    # toppra's own samples keep the same velocity limits (sanity of the reference setup)
    for jt in jts:
        t = np.linspace(0, jt.duration, 2001)
        assert (np.abs(jt(t, 1)) <= MODEL.velocity * 1.001).all()


def test_against_toppra_with_torque():
    """With torque limits low enough to bind, ours stays within a few percent of toppra's TOPP-RA."""
    Q = _random_path(np.random.default_rng(5), 3)
    path = blend_path(Q)
    tau_max = 0.3 * TAU_PEAK_URDF_EFFORT
    ref, _ = _toppra_total(path, tau_max)
    free, _ = _toppra_total(path)
    assert ref > free * 1.02  # the torque limit binds
    tr = time_optimal_trajectory(Q, model=MODEL, jmax=50 * MODEL.jerk, friction=None, tau_max=tau_max, headroom=0.0,
                                 grid_step=0.01)
    assert abs(tr.duration / ref - 1) < 0.04, (tr.duration, ref)
    s = tr.sample_uniform(DT)
    tau = rnea_fanuc(MODEL.chain, s.q, s.qd, s.qdd, payload=165.0)
    assert (np.abs(tau) <= tau_max * (1 + 1e-6)).all()


def test_blends_are_checked_and_failures_stop():
    Q = _random_path(np.random.default_rng(11), 5)
    seen = []

    def record(qs):
        seen.append(np.array(qs))
        return True

    tr = time_optimal_trajectory(Q, model=MODEL, check=record)
    blends = [c for c in tr.path.corner if c == "blend"]
    assert len(seen) == len(blends) > 0
    # every blended stretch of the motion lies within 1e-3 rad of the polyline through the checked samples
    s = tr.sample_uniform(0.005).q
    pts = np.concatenate(seen)
    d = np.min(np.linalg.norm(s[:, None] - pts[None], axis=2), axis=1)
    poly = np.min([_seg(s, a, b) for a, b in zip(Q[:-1], Q[1:])], axis=0)
    assert np.all((d < 5e-3) | (poly < 1e-9))
    # a check that refuses everything: stops at every corner, motion exactly on the chords
    tr0 = time_optimal_trajectory(Q, model=MODEL, check=lambda qs: False)
    assert set(tr0.path.corner) <= {"stop"}
    assert tr0.stops.all()
    s0 = tr0.sample_uniform(0.01).q
    assert np.min([_seg(s0, a, b) for a, b in zip(Q[:-1], Q[1:])], axis=0).max() < 1e-9
    assert tr0.duration > tr.duration


def _seg(q, a, b):
    d = b - a
    t = np.clip((q - a) @ d / (d @ d), 0, 1)
    return np.linalg.norm(q - (a + t[:, None] * d), axis=1)


def test_timing_adapter_stops_stretch_and_roundtrip():
    Q = _random_path(np.random.default_rng(2), 5)
    Q = np.insert(Q, 2, Q[2], axis=0)  # a repeated waypoint
    stops = np.zeros(len(Q), bool)
    stops[[0, 3, -1]] = True
    tp = time_optimal_timing(Q, MODEL, 1.0, stops)
    tr = tp.trajectory
    assert len(tp.times) == len(Q) and np.all(np.diff(tp.times) >= 0)
    q, qd, _ = tr.sample(tp.times)
    assert np.allclose(q[stops], Q[stops], atol=1e-9)
    assert np.abs(qd[stops]).max() < 1e-9
    slow = time_optimal_timing(Q, MODEL, 2.0, stops).trajectory
    assert slow.duration == pytest.approx(2 * tr.duration)
    t = np.linspace(0, tr.duration, 101)
    assert np.allclose(slow.sample(2 * t)[1], tr.sample(t)[1] / 2, atol=1e-9)
    back = TimeOptimalTrajectory.from_dict(json.loads(json.dumps(tr.to_dict())))
    assert np.array_equal(back.sample(t)[2], tr.sample(t)[2])
    with pytest.raises(InputError, match="stops"):
        time_optimal_timing(Q, MODEL, 1.0, np.zeros(len(Q), bool))


def test_model_jerk_limits_are_data():
    raw = json.loads((resources.files("armplan") / "models" / "fanuc_r2000ic_165f.json").read_text())
    assert raw["jerk_status"] == "estimated" and raw["sources"]["jerk"].startswith("estimated")
    assert np.allclose(MODEL.jerk, 4 * MODEL.acceleration, rtol=1e-3)
    for j in raw["joints"]:
        del j["jerk"]
    m = robot_from_dict(raw)
    assert np.allclose(m.jerk, 4 * m.acceleration)
    raw["joints"][2]["jerk"] = -1
    with pytest.raises(RobotModelError, match=r"joints\[2\]\.jerk"):
        robot_from_dict(raw)


def test_blend_stays_in_the_corner_parallelogram():
    """Each blend lies in {w - u a + v b : u, v in [0, d / min(|a|, |b|)]} (the execution's CNT region)."""
    from armplan.trajectory.quintic import _polyval

    rng = np.random.default_rng(4)
    for _ in range(40):
        Q = rng.normal(size=(3, 6))
        path = blend_path(Q, blend=rng.uniform(0.05, 0.5))
        if path.corner[0] != "blend":
            continue
        p = path.pieces[0]
        k = p.kinds.index("blend")
        q = _polyval(p.coeffs[k][None], np.linspace(0, p.breaks[k + 1] - p.breaks[k], 301))
        a, b = Q[1] - Q[0], Q[2] - Q[1]
        uv, *_ = np.linalg.lstsq(np.stack([-a, b], 1), (q - Q[1]).T, rcond=None)
        assert np.allclose(np.stack([-a, b], 1) @ uv, (q - Q[1]).T, atol=1e-9)  # in the corner's plane
        lam = path.blend_size[0] / min(np.linalg.norm(a), np.linalg.norm(b))
        assert uv.min() >= -1e-9 and uv.max() <= lam + 1e-9


def test_per_waypoint_blend_sizes():
    Q = _random_path(np.random.default_rng(12), 5)
    tr = time_optimal_trajectory(Q, model=MODEL, blend=[0, 0.5, 0.0, 0.25, 0])
    assert tr.path.corner[1] == "stop" and tr.stops[2]
    q, qd, _ = tr.sample(tr.knots[2:3])
    assert np.allclose(q[0], Q[2], atol=1e-9) and np.abs(qd).max() < 1e-9
