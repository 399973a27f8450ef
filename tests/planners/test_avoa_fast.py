"""The numba fast path of AVOA / CC-AVOA against the numpy reference.

* the compiled draw produces bit-for-bit the numbers of the numpy Generator calls, in the same order;
* ``apply_moves``, the Cauchy mutant, the greedy selection and the guide archive agree on random
  states and draws, for every move and every switch combination;
* whole runs follow the same trajectory (first iterations; chaos amplifies ulp differences later)
  with the same evaluation counts; ``backend`` selects and falls back as documented.
"""
from __future__ import annotations

import itertools

import numpy as np

import armplan.backend
import pytest

from armplan.errors import InputError, UnknownNameError
from armplan.planners import _avoa_kernels as K
from armplan.planners import avoa as A
from armplan.planners import ccavoa as C
from armplan.planners.avoa import AVOA, MOVES
from armplan.planners.base import PopulationState
from armplan.planners.ccavoa import CCAVOA

from .test_avoa import _elitist_reference, _matlab_reference, counting, shifted_rastrigin, shifted_sphere

pytestmark = pytest.mark.skipif(not K.AVAILABLE, reason="numba not importable")

RTOL = 1e-12

#: (hunger_paper, p1, pa, pb, l1, levy_c, eps): every switch combination of avoa-spec sec. 4 that
#: reaches the kernels (t_index enters through tau, best_update through the archive tests)
SIGMA = A.levy_sigma()
SWITCHES = [dict(hunger_paper=hp, pa=pa, pb=pb, levy_c=lc, eps=eps)
            for hp, (pa, pb), lc, eps in itertools.product(
                (False, True), ((0.6, 0.4), (0.4, 0.6)), (SIGMA, SIGMA ** 2, 0.01 * SIGMA, 0.01 * SIGMA ** 2),
                (0.0, 1e-9))]


def _state(rng: np.random.Generator, n: int, d: int, scale: float):
    lb = -scale * (0.5 + rng.random(d))
    ub = scale * (0.5 + rng.random(d))
    X = lb + rng.random((n, d)) * (ub - lb)
    b1, b2 = X[rng.integers(n)].copy(), X[rng.integers(n)].copy()
    return X, b1, b2, lb, ub


def _draws(rng, n, d, tau, sw, p1=0.6):
    return A.draw(rng, n, d, tau, float(A.hunger_g(tau, 2.5)), sw["hunger_paper"], p1, sw["pa"], sw["pb"])


def _both(X, dr, b1, b2, lb, ub, sw, l1=0.8):
    L = A.levy_steps(dr.G, sw["levy_c"])
    ref, nan_ref = A.apply_moves(X, dr.F, dr.code, dr.U, L, b1, b2, lb, ub, l1, sw["eps"])
    out = np.empty_like(X)
    nan_nb = K.apply_moves(X, dr.F, dr.code, np.ascontiguousarray(dr.U), L, b1, b2, lb, ub, l1, sw["eps"], out)
    return ref, nan_ref, out, nan_nb


def _assert_close(a, b):
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    scale = np.maximum(np.abs(a), np.abs(b))
    ok = np.isnan(a) | (np.abs(a - b) <= RTOL * scale)
    assert ok.all(), (np.abs(a - b)[~ok], a[~ok], b[~ok])


# ------------------------------------------------------------------------------------------------
# draws


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("cauchy", [False, True])
def test_compiled_draw_is_the_numpy_stream_bit_for_bit(seed, cauchy):
    meta = np.random.default_rng(seed)
    n, d = int(meta.integers(2, 60)), int(meta.integers(1, 45))
    tau = float(meta.random())
    sw = SWITCHES[seed % len(SWITCHES)]
    bit = (np.random.PCG64, np.random.SFC64, np.random.MT19937)[seed % 3]
    r_np, r_nb = np.random.Generator(bit(seed)), np.random.Generator(bit(seed))
    g = float(A.hunger_g(tau, 2.5))
    u = np.empty(2 + 5 * n)
    F, code, moves = np.empty(n), np.empty(n, dtype=np.int64), np.zeros(6, dtype=np.int64)
    G, XI = np.empty((n, 2 * d)), np.empty((n, d))
    for _ in range(3):  # several iterations: the generator state must stay in step
        ref = A.draw(r_np, n, d, tau, g, sw["hunger_paper"], 0.6, sw["pa"], sw["pb"], cauchy)
        k4 = K.draw_iteration(r_nb, u, tau, g, sw["hunger_paper"], 0.6, sw["pa"], sw["pb"], cauchy, F, code,
                              moves, G, XI)
        assert (-2.0 + 4.0 * u[0], u[1]) == (ref.h, ref.r1)
        np.testing.assert_array_equal(u[2:].reshape(n, 5), ref.U)
        np.testing.assert_array_equal(F, ref.F)
        np.testing.assert_array_equal(code, ref.code)
        assert k4 == len(ref.G) == int((ref.code == MOVES.index("X4")).sum())
        np.testing.assert_array_equal(G[:k4], ref.G)
        if cauchy:
            np.testing.assert_array_equal(XI, ref.xi)
    assert moves.sum() == 3 * n
    assert r_np.random() == r_nb.random()  # same state afterwards


# ------------------------------------------------------------------------------------------------
# the pure move


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("si", range(len(SWITCHES)))
def test_apply_moves_agree_on_every_move_and_switch(seed, si):
    sw = SWITCHES[si]
    rng = np.random.default_rng(1000 * si + seed)
    n, d = 40, int(rng.integers(1, 41))
    X, b1, b2, lb, ub = _state(rng, n, d, scale=float(10.0 ** rng.uniform(-2, 3)))
    for forced in (None, *range(6)):  # a natural mix of moves, then every vulture on one move
        dr = _draws(rng, n, d, float(rng.random()), sw)
        if forced is not None:
            code = np.full(n, forced, dtype=np.int64)
            G = rng.standard_normal((n if forced == 5 else 0, 2 * d))
            dr = dr._replace(code=code, G=G)
        ref, nan_ref, out, nan_nb = _both(X, dr, b1, b2, lb, ub, sw, l1=float(rng.random()))
        assert nan_ref == nan_nb
        _assert_close(ref, out)
        ok = ~np.isnan(out)
        assert np.all((out[ok] >= np.broadcast_to(lb, out.shape)[ok]) & (out[ok] <= np.broadcast_to(ub, out.shape)[ok]))


def test_apply_moves_agree_on_degenerate_inputs():
    """0/0 in X3 (NaN), x/0 (inf, clamped), Levy v = 0, guides at the origin: same results, same NaN count."""
    n, d = 6, 3
    lb, ub = -np.ones(d), np.ones(d)
    X = np.zeros((n, d))
    X[3:] = 1.0  # b - x^2 = 0 with b = 1: x/0
    b1, b2 = np.zeros(d), np.ones(d)
    rng = np.random.default_rng(0)
    for sw in SWITCHES:
        dr = _draws(rng, n, d, 0.5, sw)
        for forced in range(6):
            G = rng.standard_normal((n if forced == 5 else 0, 2 * d))
            if forced == 5:
                G[:, d:] = 0.0  # |v| = 0: inf step (or inf * 0 = NaN where R = x)
            dr = dr._replace(code=np.full(n, forced, dtype=np.int64), G=G)
            ref, nan_ref, out, nan_nb = _both(X, dr, b1, b2, lb, ub, sw)
            assert nan_ref == nan_nb
            _assert_close(ref, out)


@pytest.mark.parametrize("seed", range(5))
def test_cauchy_mutant_and_greedy_selection_agree(seed):
    rng = np.random.default_rng(seed)
    n, d = 50, 40
    X, _, _, lb, ub = _state(rng, n, d, scale=float(10.0 ** rng.uniform(-1, 2)))
    xi = rng.random((n, d))
    xi[0, 0] = 0.0  # tan(-pi/2): a huge kick, clamped
    sigma = 0.01 * (ub - lb)
    cv = C.cauchy_variates(xi)
    ref = C.cauchy_mutant(X, cv, sigma, lb, ub)
    out = np.empty_like(X)
    K.cauchy_mutant(X, cv, sigma, lb, ub, out)
    _assert_close(ref, out)
    assert out[0, 0] == lb[0]
    f, fm = rng.random(n), rng.random(n)
    fm[:5] = f[:5]  # ties keep the parent
    Xa, fa, ka = C.greedy_select(X.copy(), f.copy(), ref, fm)
    Xb, fb = X.copy(), f.copy()
    kb = K.greedy_select(Xb, fb, ref, fm)
    assert ka == kb and np.array_equal(Xa, Xb) and np.array_equal(fa, fb)


# ------------------------------------------------------------------------------------------------
# the guide archive


@pytest.mark.parametrize("mode,ref", [("matlab", _matlab_reference), ("top2_elitist", _elitist_reference),
                                      ("current_top2", None)])
def test_archive_kernels_match_numpy_and_the_sequential_rule(mode, ref):
    rng = np.random.default_rng(12)
    for _ in range(200):
        n = int(rng.integers(2, 9))
        states = {b: PopulationState(X=np.zeros((n, 1)), fit=np.zeros(n), lb=-np.ones(1), ub=np.ones(1), rng=rng)
                  for b in ("numpy", "numba")}
        planners = {b: AVOA(best_update=mode, backend=b) for b in states}
        for st in states.values():
            st.data.update(best1_x=np.zeros(1), best1_f=np.inf, best2_x=np.zeros(1), best2_f=np.inf)
        b1, b2 = (np.zeros(1), np.inf), (np.zeros(1), np.inf)
        for _ in range(4):
            X = rng.integers(0, 1000, (n, 1)).astype(float)
            f = rng.integers(0, 6, n).astype(float)
            f[rng.random(n) < 0.1] = np.inf
            for b, st in states.items():
                st.X, st.fit = X, f
                planners[b]._update_bests(st)
            if ref is not None:
                b1, b2 = ref(b1, b2, X, f)
            else:  # mealpy: the two best of the current population (stable order on ties)
                o = np.argsort(f, kind="stable")[:2]
                b1, b2 = (X[o[0]], f[o[0]]), (X[o[1]], f[o[1]])
            for st in states.values():
                d = st.data
                assert (d["best1_f"], d["best2_f"]) == (b1[1], b2[1])
                np.testing.assert_array_equal(d["best1_x"], b1[0])
                np.testing.assert_array_equal(d["best2_x"], b2[0])


# ------------------------------------------------------------------------------------------------
# whole runs


RUNS = [("avoa", {}), ("avoa", {"preset": "mealpy"}), ("avoa", {"hunger": "paper", "prob_map": "paper"}),
        ("ccavoa", {}), ("ccavoa", {"cauchy_mode": "always"}), ("ccavoa", {"preset": "mealpy"})]


@pytest.mark.parametrize("name,params", RUNS)
@pytest.mark.parametrize("seed", [0, 3])
def test_backends_follow_the_same_trajectory(name, params, seed):
    f = shifted_sphere(3.0)
    lb, ub = -10 * np.ones(12), 10 * np.ones(12)
    out = {}
    for b in ("numpy", "numba"):
        g, calls = counting(f)
        cls = AVOA if name == "avoa" else CCAVOA
        out[b] = cls(population=16, iterations=20, backend=b, **params).optimize(g, lb, ub, seed), calls[0]
    (a, ca), (c, cc) = out["numpy"], out["numba"]
    assert ca == cc == a.evaluations == c.evaluations
    np.testing.assert_allclose(a.history, c.history, rtol=1e-9)
    assert a.fun == pytest.approx(c.fun, rel=1e-9)


def test_backends_agree_statistically_on_long_runs():
    """Past ~20 iterations ulp differences grow, but the distribution of outcomes must be the same."""
    f = shifted_rastrigin(2.0)
    lb, ub = -5.12 * np.ones(8), 5.12 * np.ones(8)
    res = {b: [CCAVOA(population=20, iterations=150, backend=b).optimize(f, lb, ub, s).fun for s in range(8)]
           for b in ("numpy", "numba")}
    ratio = np.median(res["numba"]) / np.median(res["numpy"])
    assert 0.2 < ratio < 5, res


def test_population_moves_use_every_branch_and_count_the_same():
    n, d = 400, 5
    lb, ub = -np.ones(d), np.ones(d)
    moves = {}
    for b in ("numpy", "numba"):
        pl = AVOA(population=n, backend=b)
        rng = np.random.default_rng(3)
        st = PopulationState(X=pl.initialize(rng, lb, ub, n), fit=np.zeros(n), lb=lb, ub=ub, rng=rng, t=0, T=10)
        st.fit = (st.X ** 2).sum(1)
        pl.setup(st)
        Xn = pl.move(st)
        moves[b] = st.data["moves"].copy(), Xn
    assert np.array_equal(moves["numpy"][0], moves["numba"][0]) and np.all(moves["numba"][0] > 0)
    _assert_close(moves["numpy"][1], moves["numba"][1])


# ------------------------------------------------------------------------------------------------
# backend selection


def test_backend_parameter(monkeypatch):
    assert AVOA().params["backend"] == "auto" and AVOA().uses_numba()
    assert not AVOA(backend="numpy").uses_numba() and AVOA(backend="numba").uses_numba()
    with pytest.raises(UnknownNameError, match="numpy"):
        AVOA(backend="numbaa")
    monkeypatch.setattr(armplan.backend, "NUMBA_AVAILABLE", False)
    assert not AVOA().uses_numba()  # 'auto' falls back to numpy
    r = CCAVOA(population=6, iterations=3).optimize(shifted_sphere(0.0), -np.ones(2), np.ones(2), 0)
    assert r.evaluations == 6 + 2 * 6 * 3
    with pytest.raises(InputError, match="numba"):
        CCAVOA(backend="numba", population=6, iterations=3).optimize(shifted_sphere(0.0), -np.ones(2), np.ones(2), 0)
