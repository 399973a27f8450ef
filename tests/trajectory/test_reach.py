"""The O(N) reachability pass (``method="reachability"``, the default) against independent references.

References: the sparse HiGHS LP of the very same rows (``method="lp"``, the session-3 solver, an
optimum of each linearised problem); ``toppra`` (TOPP-RA) on the same path; the rows themselves,
re-evaluated here in numpy on the pass's answer; the pure-Python run of the compiled kernel.
"""
from __future__ import annotations

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.robot.dynamics import DEFAULT_FRICTION, rnea_fanuc
from armplan.robot.model import load_robot
from armplan.trajectory import _reach, topp
from armplan.trajectory.actuators import TAU_PEAK_URDF_EFFORT
from armplan.trajectory.path import blend_path
from armplan.trajectory.topp import time_optimal_trajectory

from test_topp import _random_path, _toppra_total

MODEL = load_robot(None)
TOL = 1e-9


@pytest.fixture(scope="module")
def paths(test_size):
    rng = np.random.default_rng(21)
    n = 4 if test_size == "small" else 40
    return [_random_path(rng, int(rng.integers(2, 6))) for _ in range(n)]


def _ratios(tr):
    s = tr.sample_uniform(1e-3)
    tau = rnea_fanuc(MODEL.chain, s.q, s.qd, s.qdd, payload=165.0, friction=DEFAULT_FRICTION)
    return {"vel": float((np.abs(s.qd) / MODEL.velocity).max()), "acc": float((np.abs(s.qdd) / MODEL.acceleration).max()),
            "jerk": float((np.abs(s.jerk) / MODEL.jerk).max()), "torque": float((np.abs(tau) / TAU_PEAK_URDF_EFFORT).max())}


def test_reachability_matches_the_lp_and_keeps_every_limit(paths):
    """Within a few per cent of the LP solver on the same rows (either may win: the jerk iterations are a
    local method), and every limit kept at 1 ms samples."""
    r = []
    for Q in paths:
        new = time_optimal_trajectory(Q, model=MODEL)
        old = time_optimal_trajectory(Q, model=MODEL, method="lp")
        assert max(_ratios(new).values()) <= 1 + TOL
        r.append(new.duration / old.duration)
    r = np.array(r)
    assert r.max() < 1.03 and r.min() > 0.97, r
    assert np.median(r) < 1.01, r


@pytest.mark.parametrize("seed", [0, 1])
def test_reachability_against_toppra(seed):
    """With a jerk limit 50x the model's, within 3 % of toppra on the same path; with the model's, never
    faster than toppra (toppra has no jerk limit) and no velocity/acceleration limit broken."""
    Q = _random_path(np.random.default_rng(seed), 4)
    path = blend_path(Q)
    ref, _ = _toppra_total(path)
    fast = time_optimal_trajectory(Q, model=MODEL, jmax=50 * MODEL.jerk, torque=False, headroom=0.0, grid_step=0.01,
                                   method="reachability")
    assert abs(fast.duration / ref - 1) < 0.03, (fast.duration, ref)
    tr = time_optimal_trajectory(Q, model=MODEL, torque=False, method="reachability")
    assert tr.duration >= ref * 0.999
    r = _ratios(tr)
    assert r["vel"] <= 1 + TOL and r["acc"] <= 1 + TOL and r["jerk"] <= 1 + TOL


def _piece_problem(seed: int, torque: bool, step: float = 0.04):
    """The rows of the first piece of a random blended path, as ``topp`` builds them."""
    Q = _random_path(np.random.default_rng(seed), 3)
    piece = blend_path(Q).pieces[0]
    lim = topp._limits(MODEL, None, None, None, 6)
    tm = None
    if torque:
        tm = topp.TorqueModel(MODEL.chain, np.asarray(TAU_PEAK_URDF_EFFORT, float), 165.0, DEFAULT_FRICTION)
    alpha = 0.99
    L = piece.length
    j0, t0 = topp._ramp(piece.eval([0.0], 1)[0], lim["vel"], lim["acc"], lim["jerk"], L, alpha, piece.breaks[1])
    j1, t1 = topp._ramp(piece.eval([L], 1, [len(piece.coeffs) - 1])[0], lim["vel"], lim["acc"], lim["jerk"], L,
                        alpha, piece.breaks[-1] - piece.breaks[-2])
    s = topp._grid(piece, j0 * t0 ** 3 / 6, L - j1 * t1 ** 3 / 6, step, 300)
    ends = ((j0 * t0 ** 2 / 2) ** 2, j0 * t0, (j1 * t1 ** 2 / 2) ** 2, -j1 * t1)
    return piece, s, lim, tm, alpha, ends


def _kernel_args(rw, xcap, sq, jl, ends, exact):
    cx = np.concatenate([r[0] for r in rw.node], axis=1)
    cu = np.concatenate([r[1] for r in rw.node], axis=1)
    keep = np.concatenate([np.broadcast_to(r[4], r[0].shape) for r in rw.node], axis=1)
    clo = np.where(keep, np.concatenate([np.broadcast_to(r[2], r[0].shape) for r in rw.node], axis=1), -np.inf)
    chi = np.where(keep, np.concatenate([np.broadcast_to(r[3], r[0].shape) for r in rw.node], axis=1), np.inf)
    (q1L, q2L, q3L), (q1R, q2R, q3R) = rw.ends
    return (rw.ds, cx, cu, clo, chi, xcap, rw.umax * (1 + 1e-9), sq is not None, sq[:-1], sq[1:], q1L, q2L, q3L,
            q1R, q2R, q3R, jl, *rw.jerk_keep, *ends, exact, rw.jmax)


@pytest.mark.parametrize("seed,torque", [(3, False), (4, True), (5, True)])
def test_pass_answer_satisfies_its_rows(seed, torque):
    """Re-evaluated in numpy: the pass's (x, u) keeps every node row, x <= xcap, the fixed ends and, with
    frozen speeds, the frozen jerk rows, or with ``exact`` the true jerk at the actual speed."""
    piece, s, lim, tm, alpha, ends = _piece_problem(seed, torque)
    rw = topp._path_rows(piece, s, lim, tm, alpha)
    x0 = topp._reach_profile(piece, s, lim, tm, alpha, *ends, rhos=(1.0,))  # a jerk-feasible iterate
    assert x0 is not None
    rho = 1.2
    xbar = x0[0]
    xcap = np.minimum(rw.xmax, rho * xbar)
    sq = np.sqrt(rho * xbar)
    jl = rw.jmax / np.sqrt(rho)
    (q1L, q2L, q3L), (q1R, q2R, q3R) = rw.ends
    for exact in (False, True):
        st, x, u = _reach.reach_profile(*_kernel_args(rw, xcap, sq, jl, ends, exact))
        assert st == 0
        scale = 1e-7
        assert x[0] == ends[0] and u[0] == ends[1] and x[-1] == ends[2] and u[-1] == ends[3]
        assert np.all(x >= 0) and np.all(x <= xcap * (1 + scale) + 1e-12)
        # the interval law x_{i+1} = x_i + ds (u_i + u_{i+1}) (the last node is snapped to the end state)
        gap = x[1:] - x[:-1] - rw.ds * (u[:-1] + u[1:])
        assert np.abs(gap[:-1]).max() < 1e-9 * max(1.0, x.max())
        assert abs(gap[-1]) < 1e-5 * max(ends[2], 1e-3)
        for cx, cu, lo, hi, keep in rw.node:
            v = cx * x[:, None] + cu * u[:, None]
            keep = np.broadcast_to(keep, v.shape)
            tol = 1e-6 * (np.abs(cx) * x.max() + np.abs(cu) * np.abs(u).max() + np.abs(hi))
            assert np.all(~keep | (v <= hi + tol)) and np.all(~keep | (v >= lo - tol))
        k = np.diff(u) / rw.ds
        kL, kR = rw.jerk_keep
        left = q3L * x[:-1, None] + 3 * q2L * u[:-1, None] + q1L * k[:, None]
        right = q3R * x[1:, None] + 3 * q2R * u[1:, None] + q1R * k[:, None]
        inner = slice(0, -1)  # the last interval ends at the snapped end state
        if exact:
            jl_true = rw.jmax * (1 + 1e-6)
            assert np.all(~kL[inner] | (np.sqrt(x[:-1, None]) * np.abs(left) <= jl_true)[inner])
            assert np.all(~kR[inner] | (np.sqrt(x[1:, None]) * np.abs(right) <= jl_true)[inner])
        else:
            assert np.all(~kL[inner] | (sq[:-1, None] * np.abs(left) <= jl * (1 + 1e-6))[inner])
            assert np.all(~kR[inner] | (sq[1:, None] * np.abs(right) <= jl * (1 + 1e-6))[inner])


@pytest.mark.parametrize("seed,torque", [(6, False), (7, True)])
def test_jerk_free_pass_is_the_lp_optimum(seed, torque):
    """Without jerk rows the pass is TOPP-RA on the same rows: its travel time matches the LP's minimum
    (the LP's objective is an outer approximation of the time, hence the tolerance)."""
    piece, s, lim, tm, alpha, ends = _piece_problem(seed, torque)
    big = dict(lim, jerk=lim["jerk"] * 1e6)
    ours = topp._reach_profile(piece, s, big, tm, alpha, *ends, rhos=())
    lp = topp._lp_profile(piece, s, big, tm, alpha, *ends, rhos=(1.0,))
    ds = np.diff(s)
    t_ours, t_lp = topp._profile_time(*ours, ds), topp._profile_time(*lp, ds)
    assert t_ours <= t_lp * 1.005, (t_ours, t_lp)
    assert t_ours >= t_lp * 0.98, (t_ours, t_lp)


def test_python_run_equals_compiled():
    """The kernel's pure-Python run (what runs without numba) gives the compiled answer."""
    if not hasattr(_reach.reach_profile, "py_func"):
        pytest.skip("numba not installed: the Python run is the only one")
    piece, s, lim, tm, alpha, ends = _piece_problem(8, False, step=0.3)
    rw = topp._path_rows(piece, s, lim, tm, alpha)
    x0 = topp._reach_profile(piece, s, lim, tm, alpha, *ends, rhos=())[0]
    args = _kernel_args(rw, np.minimum(rw.xmax, 1.1 * x0), np.sqrt(1.1 * x0), rw.jmax / np.sqrt(1.1), ends, True)
    a = _reach.reach_profile(*args)
    # the helpers are compiled too; the Python run calls their Python versions through the module
    names = ("_clip", "_copy", "_cut", "_tidy", "_rows_on_next", "_bounds", "_jerk_ok")
    saved = {n: getattr(_reach, n) for n in names}
    try:
        for n in names:
            setattr(_reach, n, saved[n].py_func)
        b = _reach.reach_profile.py_func(*args)
    finally:
        for n, f in saved.items():
            setattr(_reach, n, f)
    assert a[0] == b[0] == 0
    assert np.allclose(a[1], b[1], rtol=1e-12, atol=1e-14) and np.allclose(a[2], b[2], rtol=1e-12, atol=1e-12)


def test_method_is_validated():
    Q = _random_path(np.random.default_rng(0), 2)
    with pytest.raises(InputError, match="method"):
        time_optimal_trajectory(Q, model=MODEL, method="simplex")
