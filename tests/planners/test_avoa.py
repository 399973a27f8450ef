"""AVOA: single moves on hand cases, the guide archive, switches, counts, regression, mealpy agreement."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from armplan.errors import InputError, UnknownNameError
from armplan.planners import describe, get
from armplan.planners.avoa import (AVOA, MATLAB_SWITCHES, MEALPY_SWITCHES, MOVES, N_UNIFORM, U_BRANCH, Draws,
                                   hunger_g, hunger_rates, levy_sigma, move_codes)
from armplan.planners.base import PopulationState


# ------------------------------------------------------------------------------------------------
# helpers


class ConstRng:
    """A stand-in Generator whose every draw is a fixed value, so single moves can be hand-checked.

    ``random`` returns ``r`` (for the Cauchy uniforms ``xi`` too); ``uniform(a, b)`` returns
    ``a + u (b - a)``; ``standard_normal`` returns ``normal`` (so a Levy step is ``levy_c * 1 / 1``).
    Not a ``numpy.random.Generator``: the numba backend draws through the numpy calls with it.
    """

    def __init__(self, r: float = 0.5, u: float = 0.5, normal: float = 1.0) -> None:
        self.r, self.u, self.n = r, u, normal

    def random(self, size=None):
        return self.r if size is None else np.full(size, self.r)

    def uniform(self, low=0.0, high=1.0, size=None):
        v = low + self.u * (high - low)
        return v if size is None else np.full(size, v)

    def standard_normal(self, size=None):
        return self.n if size is None else np.full(size, self.n)


LB = np.array([0.0, 0.0])
UB = np.array([10.0, 10.0])
BACKENDS = ["numpy", "numba"]


def one_move(F: float, x, b1, b2=(0.0, 0.0), r: float = 0.5, backend: str = "numpy",
             **params) -> tuple[np.ndarray, PopulationState]:
    """x' of a single vulture at ``x`` with guide archive ``b1, b2``, pinned ``F`` and every uniform
    draw ``r`` (Levy normals 1), through :meth:`AVOA.move` with hand-made draws."""
    pl = AVOA(backend=backend, **params)
    X = np.array([x], dtype=float)
    st = PopulationState(X=X, fit=np.zeros(1), lb=LB, ub=UB, rng=ConstRng(r), t=0, T=10)
    st.data.update(best1_x=np.array(b1, float), best1_f=0.0, best2_x=np.array(b2, float), best2_f=1.0,
                   nan_repairs=0, moves=np.zeros(6, dtype=np.int64))
    run = pl._run(st)
    U = np.full((1, N_UNIFORM), r)
    Fa = np.array([F])
    code = move_codes(Fa, U[:, U_BRANCH], run.p1, run.pa, run.pb)
    st.data["moves"] += np.bincount(code, minlength=6)
    G = np.ones((int((code == MOVES.index("X4")).sum()), 2 * X.shape[1]))
    return pl.move(st, Draws(0.0, r, U, Fa, code, G, None))[0], st


def shifted_sphere(shift: float):
    return lambda X: ((np.atleast_2d(X) - shift) ** 2).sum(-1)


def shifted_rastrigin(shift: float):
    def f(X):
        Z = np.atleast_2d(X) - shift
        return 10.0 * Z.shape[-1] + (Z * Z - 10.0 * np.cos(2 * np.pi * Z)).sum(-1)
    return f


# ------------------------------------------------------------------------------------------------
# constants and schedule


def test_levy_sigma_for_beta_1_5():
    assert levy_sigma(1.5) == pytest.approx(0.696575, abs=1e-6)


def test_hunger_disturbance_range():
    tau = np.linspace(0, 1, 200001)
    g = hunger_g(tau, 2.5)
    assert g[0] == 0.0 and abs(g[-1]) < 1e-15
    assert g.max() == pytest.approx(0.2046, abs=1e-4)
    assert g.min() == pytest.approx(-0.0026, abs=1e-4)


def test_hunger_rate_code_and_paper_forms():
    # h = -2 + 4u, r1 = u, z = -1 + 2u from the uniform block; u = 0.75 -> h = 1, r1 = 0.75, z = 0.5
    for t_index, tau in (("zero_based", 0.3), ("one_based", 0.4)):
        h, r1, z, g = 1.0, 0.75, 0.5, hunger_g(tau, 2.5)
        for hunger, want in (("code", ((2 * r1 + 1) * (1 - tau) + h * g) * z),
                             ("paper", (2 * r1 + 1) * z * (1 - tau) + h * g)):
            for backend in BACKENDS:
                st = PopulationState(X=np.zeros((2, 2)), fit=np.zeros(2), lb=LB, ub=UB, rng=ConstRng(r=0.75),
                                     t=3, T=10)
                st.data["moves"] = np.zeros(6, dtype=np.int64)
                dr = AVOA(t_index=t_index, hunger=hunger, backend=backend).draw(st)
                assert (dr.h, dr.r1) == (h, r1)
                np.testing.assert_allclose(dr.F, [want, want], rtol=1e-15)
    zs = np.array([-1.0, 0.5])
    np.testing.assert_allclose(hunger_rates(zs, 1.0, 0.25, 0.3, 0.1), ((1.5 * 0.7) + 0.1) * zs, rtol=1e-15)
    np.testing.assert_allclose(hunger_rates(zs, 1.0, 0.25, 0.3, 0.1, paper=True), 1.5 * zs * 0.7 + 0.1, rtol=1e-15)


# ------------------------------------------------------------------------------------------------
# the six moves on hand cases (r = 0.5 for every uniform draw, so c = 2r = 1; guide = Best1)


@pytest.mark.parametrize("backend", BACKENDS)
def test_move_E1(backend):
    # R - |c R - x| F = (5, 6) - |(4, -3)| 1.5 = (-1, 1.5) -> clamped to (0, 1.5)
    xn, st = one_move(1.5, (1, 9), (5, 6), p1=1.0, backend=backend)
    np.testing.assert_allclose(xn, [0.0, 1.5])
    assert st.data["moves"].tolist() == [1, 0, 0, 0, 0, 0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_move_E2_subtracts_scalar_F_and_adds_a_diagonal_vector(backend):
    # R - F + r2 (lb + r3 (ub - lb)) = (5, 6) - 1.5 + 0.5 (0 + 0.5 * 10) = (6, 7)
    xn, st = one_move(1.5, (1, 9), (5, 6), p1=0.0, backend=backend)
    np.testing.assert_allclose(xn, [6.0, 7.0])
    assert st.data["moves"][MOVES.index("E2")] == 1
    # negative F counts as exploration too (|F| >= 1)
    xn, _ = one_move(-1.0, (1, 9), (5, 6), p1=0.0, backend=backend)
    np.testing.assert_allclose(xn, [8.5, 9.5])


@pytest.mark.parametrize("backend", BACKENDS)
def test_move_X1_siege(backend):
    # |c R - x| (F + r4) - (R - x) = (4, 3) 1.25 - (4, -3) = (1, 6.75); code map: P3 picks X1
    xn, st = one_move(0.75, (1, 9), (5, 6), p3=1.0, p2=0.0, backend=backend)
    np.testing.assert_allclose(xn, [1.0, 6.75])
    assert st.data["moves"][MOVES.index("X1")] == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_move_X2_rotational_flight(backend):
    x, R = np.array([1.0, 9.0]), np.array([5.0, 6.0])
    s1 = R * (0.5 * x / (2 * np.pi)) * np.cos(x)
    s2 = R * (0.5 * x / (2 * np.pi)) * np.sin(x)
    xn, st = one_move(0.75, x, R, p3=0.0, p2=1.0, backend=backend)
    np.testing.assert_allclose(xn, np.clip(R - (s1 + s2), LB, UB))
    assert st.data["moves"][MOVES.index("X2")] == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_move_X3_accumulation_uses_both_bests(backend):
    x, b1, b2, F = np.array([1.0, 2.0]), np.array([5.0, 6.0]), np.array([3.0, 7.0]), 0.25
    a1 = b1 - (b1 * x) / (b1 - x * x) * F
    a2 = b2 - (b2 * x) / (b2 - x * x) * F
    xn, st = one_move(F, x, b1, b2, p2=1.0, backend=backend)  # code map: P2 picks X3 in stage 2
    np.testing.assert_allclose(xn, np.clip((a1 + a2) / 2, LB, UB))
    assert st.data["moves"][MOVES.index("X3")] == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_move_X4_levy(backend):
    # R - |R - x| * Levy * F with Levy = sigma_u * u / |v|^(2/3) = sigma_u (u = sigma, v = 1)
    x, R, F = np.array([1.0, 9.0]), np.array([5.0, 6.0]), 0.25
    xn, _ = one_move(F, x, R, p2=0.0, backend=backend)
    np.testing.assert_allclose(xn, R - np.abs(R - x) * levy_sigma() * F)
    xn, _ = one_move(F, x, R, p2=0.0, levy_std="sigma2", levy_scale=0.01, backend=backend)
    np.testing.assert_allclose(xn, R - np.abs(R - x) * 0.01 * levy_sigma() ** 2 * F)


def test_prob_map_swaps_the_exploitation_probabilities():
    # p2 = 1, p3 = 0: code -> stage 1 rotates (X2), stage 2 accumulates (X3); paper -> the reverse
    kw = dict(p2=1.0, p3=0.0)
    for prob_map, s1_move, s2_move in (("code", "X2", "X3"), ("paper", "X1", "X4")):
        _, st = one_move(0.75, (1, 2), (5, 6), (3, 7), prob_map=prob_map, **kw)
        assert st.data["moves"][MOVES.index(s1_move)] == 1
        _, st = one_move(0.25, (1, 2), (5, 6), (3, 7), prob_map=prob_map, **kw)
        assert st.data["moves"][MOVES.index(s2_move)] == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_guide_roulette_uses_best2_with_probability_1_minus_l1(backend):
    # r = 0.9 > l1 = 0.8: Best2 guides, whatever l2 says ([M]: l2 has no effect)
    xn, _ = one_move(1.5, (1, 9), (5, 6), (2, 3), r=0.9, p1=1.0, l2=0.0, backend=backend)
    R, x = np.array([2.0, 3.0]), np.array([1.0, 9.0])
    np.testing.assert_allclose(xn, np.clip(R - np.abs(1.8 * R - x) * 1.5, LB, UB))


@pytest.mark.parametrize("backend", BACKENDS)
def test_nan_guard_replaces_nan_coordinates_and_counts_them(backend):
    # X3 with Best1 = Best2 = x = 0: 0/0 -> NaN in both coordinates -> U(lb, ub) = 0.5 * 10
    xn, st = one_move(0.25, (0, 0), (0, 0), (0, 0), p2=1.0, backend=backend)
    np.testing.assert_allclose(xn, [5.0, 5.0])
    assert st.data["nan_repairs"] == 2
    # mealpy's epsilon removes the 0/0
    xn, st = one_move(0.25, (0, 0), (0, 0), (0, 0), p2=1.0, denominator_eps=1e-9, backend=backend)
    np.testing.assert_allclose(xn, [0.0, 0.0])
    assert st.data["nan_repairs"] == 0


def test_population_update_is_vectorised_over_all_phases():
    """A real population moves through every phase in one call; each row matches its own phase."""
    pl = AVOA(population=400)
    rng = np.random.default_rng(3)
    lb, ub = -np.ones(5), np.ones(5)
    st = PopulationState(X=pl.initialize(rng, lb, ub, 400), fit=np.zeros(400), lb=lb, ub=ub, rng=rng, t=0, T=10)
    st.fit = (st.X ** 2).sum(1)
    pl.setup(st)
    Xn = pl.move(st)
    assert Xn.shape == st.X.shape and np.all((Xn >= lb) & (Xn <= ub))
    assert np.all(st.data["moves"] > 0), st.data["moves"]
    assert st.data["moves"].sum() == 400


# ------------------------------------------------------------------------------------------------
# the guide archive (S2)


def _matlab_reference(b1, b2, X, f):
    """The [M] rule written as the sequential loop of avoa-spec S2."""
    (x1, f1), (x2, f2) = b1, b2
    for xi, fi in zip(X, f):
        if fi < f1:
            x1, f1 = xi, fi
        elif f1 < fi < f2:
            x2, f2 = xi, fi
    return (x1, f1), (x2, f2)


def _elitist_reference(b1, b2, X, f):
    (x1, f1), (x2, f2) = b1, b2
    for xi, fi in zip(X, f):
        if fi < f1:
            (x2, f2), (x1, f1) = (x1, f1), (xi, fi)
        elif fi < f2:
            x2, f2 = xi, fi
    return (x1, f1), (x2, f2)


@pytest.mark.parametrize("mode,ref", [("matlab", _matlab_reference), ("top2_elitist", _elitist_reference)])
def test_archive_matches_the_sequential_rule(mode, ref):
    rng = np.random.default_rng(11)
    pl = AVOA(best_update=mode)
    for trial in range(60):
        n = int(rng.integers(2, 9))
        st = PopulationState(X=np.zeros((n, 1)), fit=np.zeros(n), lb=-np.ones(1), ub=np.ones(1), rng=rng)
        st.data.update(best1_x=np.zeros(1), best1_f=np.inf, best2_x=np.zeros(1), best2_f=np.inf)
        b1, b2 = (np.zeros(1), np.inf), (np.zeros(1), np.inf)
        for _ in range(4):  # several generations, integer fitness so that ties happen
            st.X = rng.integers(0, 1000, (n, 1)).astype(float)
            st.fit = rng.integers(0, 6, n).astype(float)
            st.fit[rng.random(n) < 0.1] = np.inf
            pl._update_bests(st)
            b1, b2 = ref(b1, b2, st.X, st.fit)
            d = st.data
            assert (d["best1_f"], d["best2_f"]) == (b1[1], b2[1])
            np.testing.assert_array_equal(d["best1_x"], b1[0])
            np.testing.assert_array_equal(d["best2_x"], b2[0])


def test_matlab_archive_hand_cases():
    pl = AVOA()
    X = np.arange(5.0)[:, None]
    st = PopulationState(X=X, fit=np.array([5.0, 3.0, 4.0, 1.0, 2.0]), lb=-np.ones(1), ub=np.ones(1), rng=None)
    pl.setup(st)
    assert (st.data["best1_f"], st.data["best2_f"]) == (1.0, 2.0)
    # strictly decreasing in index order: Best2 is never set and stays the zero vector
    st.X = X + 10.0
    st.fit = np.array([0.9, 0.8, 0.7, 0.6, 0.5])
    pl.setup(st)
    assert st.data["best1_f"] == 0.5 and st.data["best2_f"] == np.inf
    np.testing.assert_array_equal(st.data["best2_x"], [0.0])
    # old Best1 is not demoted ([M]); top2_elitist demotes it
    st.fit = np.array([5.0, 4.0, 3.0, 2.0, 1.0])
    pl.setup(st)
    assert st.data["best2_f"] == np.inf
    AVOA(best_update="top2_elitist").setup(st)
    assert (st.data["best1_f"], st.data["best2_f"]) == (1.0, 2.0)


def test_current_top2_forgets():
    pl = AVOA(best_update="current_top2")
    st = PopulationState(X=np.arange(3.0)[:, None], fit=np.array([1.0, 2.0, 3.0]), lb=-np.ones(1),
                         ub=np.ones(1), rng=None)
    pl.setup(st)
    st.fit = np.array([9.0, 8.0, 7.0])
    pl._update_bests(st)
    assert (st.data["best1_f"], st.data["best2_f"]) == (7.0, 8.0)


# ------------------------------------------------------------------------------------------------
# parameters, registry, presets


def test_registry_description_reference_and_json_params():
    pl = get("avoa")
    assert isinstance(pl, AVOA) and pl.reference and AVOA.description
    row = next(r for r in describe() if r["name"] == "avoa")
    assert row["description"] == AVOA.description
    json.dumps(pl.params)
    json.dumps(get("avoa", preset="mealpy").params)
    for k in ("l1", "l2", "w", "p1", "p2", "p3", *MATLAB_SWITCHES, "population", "iterations"):
        assert k in AVOA.defaults
    assert {k: AVOA.defaults[k] for k in MATLAB_SWITCHES} == MATLAB_SWITCHES


def test_presets():
    pl = AVOA(preset="mealpy")
    assert {k: pl.params[k] for k in MEALPY_SWITCHES} == MEALPY_SWITCHES
    assert AVOA(preset="mealpy", t_index="zero_based").params["t_index"] == "zero_based"
    assert "preset" not in pl.params
    assert AVOA(**pl.params).params == pl.params  # params alone reproduce the planner
    with pytest.raises(UnknownNameError, match="mealpy"):
        AVOA(preset="mealpi")


@pytest.mark.parametrize("bad", [dict(p1=1.5), dict(l1=-0.1), dict(w=0), dict(levy_scale=0.0),
                                 dict(denominator_eps=-1.0), dict(p2="x"), dict(population=1)])
def test_bad_values_raise_input_error(bad):
    with pytest.raises(InputError):
        AVOA(**bad)


@pytest.mark.parametrize("bad", [dict(hunger="papr"), dict(best_update="elitist"), dict(levy_std=1)])
def test_bad_switches_raise_with_the_valid_values(bad):
    with pytest.raises(UnknownNameError, match="must be one of"):
        AVOA(**bad)


def test_unknown_parameter_raises():
    with pytest.raises(UnknownNameError, match="did you mean 'p1'"):
        AVOA(pp1=0.5)


# ------------------------------------------------------------------------------------------------
# loop: counts, budgets, reproducibility


def counting(f):
    calls = [0]

    def g(X):
        calls[0] += len(X)
        return f(X)
    return g, calls


def test_evaluation_count_is_N_plus_NT():
    f, calls = counting(shifted_sphere(1.0))
    r = AVOA(population=7, iterations=13).optimize(f, -5 * np.ones(3), 5 * np.ones(3), 0)
    assert r.evaluations == calls[0] == 7 + 7 * 13 and r.iterations == 13 and len(r.history) == 13


def test_max_evaluations_is_never_exceeded():
    for max_ev in (7, 20, 7 + 7 * 5, 7 + 7 * 5 + 6):
        f, calls = counting(shifted_sphere(1.0))
        r = AVOA(population=7, iterations=50, max_evaluations=max_ev).optimize(f, -np.ones(3), np.ones(3), 0)
        assert calls[0] == r.evaluations <= max_ev and r.stop == "evaluations"
        assert r.evaluations == 7 + 7 * ((max_ev - 7) // 7)


def test_best_is_the_best_ever_evaluated():
    f, _ = counting(shifted_sphere(0.3))
    seen = []

    def rec(X):
        seen.append(f(X))
        return seen[-1]
    r = AVOA(population=10, iterations=20).optimize(rec, -np.ones(4), np.ones(4), 5)
    assert r.fun == min(s.min() for s in seen)
    assert np.all(np.diff(r.history) <= 0)
    assert f(r.x[None])[0] == r.fun


def test_same_seed_same_result_and_pinned_regression():
    f = shifted_sphere(30.0)
    lb, ub = -100 * np.ones(10), 100 * np.ones(10)
    a = AVOA(population=20, iterations=50).optimize(f, lb, ub, 7)
    b = AVOA(population=20, iterations=50).optimize(f, lb, ub, 7)
    assert a.fun == b.fun and np.array_equal(a.x, b.x) and np.array_equal(a.history, b.history)
    assert a.fun == pytest.approx(PINNED_AVOA, rel=1e-12)
    m = AVOA(preset="mealpy", population=20, iterations=50).optimize(f, lb, ub, 7)
    assert m.fun == pytest.approx(PINNED_AVOA_MEALPY, rel=1e-12)
    assert AVOA(population=20, iterations=50).optimize(f, lb, ub, 8).fun != a.fun


PINNED_AVOA = 5.953532044212628  # re-pinned: draws restructured (avoa module docstring, draw order)
PINNED_AVOA_MEALPY = 4.997800763040512


def test_solve_on_a_geometry_free_problem(sphere_problem):
    prob = sphere_problem([0, 0], [10, 10], [0.5, 0.5], [9.5, 9.5], centers=[[5, 5]], radii=[2.0])
    res = get("avoa", population=20, iterations=60, waypoints=4, repair=False).solve(prob, rng=0)
    assert res.success, res.message
    assert prob.validate(res.path).valid
    assert res.evaluations == 20 + 20 * 60
    straight = math.dist([0.5, 0.5], [9.5, 9.5])
    assert straight < res.length < 1.3 * straight


# ------------------------------------------------------------------------------------------------
# statistics: agreement with mealpy under MEALPY_SWITCHES, and where the MATLAB core differs

N_, T_, D_, SEEDS = 20, 80, 10, 16  # Rastrigin finals are bimodal: 10 seeds put medians 7x apart
FUNCS = {"sphere": (shifted_sphere(30.0), 100.0), "rastrigin": (shifted_rastrigin(2.0), 5.12)}


def _ours(f, b, seeds=range(SEEDS), **params):
    lb, ub = -b * np.ones(D_), b * np.ones(D_)
    name = params.pop("name", "avoa")
    return np.array([get(name, population=N_, iterations=T_, **params).optimize(f, lb, ub, s).fun
                     for s in seeds])


@pytest.fixture(scope="module")
def mealpy_runs():
    mealpy = pytest.importorskip("mealpy")
    from mealpy import AVOA as MAVOA

    out = {}
    for name, (f, b) in FUNCS.items():
        lb, ub = -b * np.ones(D_), b * np.ones(D_)
        prob = {"obj_func": lambda x, f=f: float(f(x)[0]), "bounds": mealpy.FloatVar(lb=lb, ub=ub),
                "minmax": "min", "log_to": None}
        out[name] = np.array([MAVOA.OriginalAVOA(epoch=T_, pop_size=N_).solve(prob, seed=1000 + s).target.fitness
                              for s in range(SEEDS)])
    return out


@pytest.mark.parametrize("name", sorted(FUNCS))
def test_mealpy_switches_agree_with_mealpy(mealpy_runs, name):
    f, b = FUNCS[name]
    ours, theirs = _ours(f, b, preset="mealpy"), mealpy_runs[name]
    p = mannwhitneyu(ours, theirs).pvalue
    ratio = np.median(ours) / np.median(theirs)
    assert p > 0.01 and 0.1 < ratio < 10, (p, ratio, np.median(ours), np.median(theirs))
    # the same test has the power to reject a clearly different optimiser (negative control)
    wrong = _ours(f, b, name="ccavoa", preset="mealpy", cauchy_mode="always", cauchy_c=0.05)
    assert mannwhitneyu(wrong, theirs).pvalue < 0.01


def test_matlab_core_differs_from_mealpy_where_the_spec_says():
    """avoa-spec sec. 8: the best-ever guide archive beats mealpy's memory-less guides on a shifted sphere."""
    f = shifted_sphere(30.0)
    lb, ub = -100 * np.ones(D_), 100 * np.ones(D_)
    runs = {k: np.array([get("avoa", population=20, iterations=200, preset=k).optimize(f, lb, ub, s).fun
                         for s in range(10)]) for k in ("matlab", "mealpy")}
    assert mannwhitneyu(runs["matlab"], runs["mealpy"], alternative="less").pvalue < 0.01
    assert np.median(runs["matlab"]) < 0.2 * np.median(runs["mealpy"])


def test_one_based_last_iteration_collapses_onto_the_guides():
    """avoa-spec sec. 3 row 2: with t = 1..T the last iteration has F ~ 0, so every vulture lands on
    Best1, Best2 or their mean; with t = 0..T-1 ([M]) it does not."""
    rng_seed, n, d = 4, 30, 3
    lb, ub = -10 * np.ones(d), 10 * np.ones(d)
    for t_index, collapses in (("one_based", True), ("zero_based", False)):
        pl = AVOA(population=n, t_index=t_index, denominator_eps=1e-9)
        rng = np.random.default_rng(rng_seed)
        X = pl.initialize(rng, lb, ub, n)
        st = PopulationState(X=X, fit=(X ** 2).sum(1), lb=lb, ub=ub, rng=rng, t=9, T=10)
        pl.setup(st)
        Xn = pl.move(st)
        b1, b2 = st.data["best1_x"], st.data["best2_x"]
        targets = np.stack([b1, b2, (b1 + b2) / 2])
        dist = np.abs(Xn[:, None, :] - targets[None]).max(-1).min(-1)
        assert np.all(dist < 1e-12) == collapses, (t_index, dist.max())
