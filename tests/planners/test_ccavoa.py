"""CC-AVOA: Logistic initialisation, Cauchy mutation, counts and budgets, ablations, planning."""
from __future__ import annotations

import json

import numpy as np
import pytest

from armplan.errors import InputError, UnknownNameError
from armplan.planners import get
from armplan.planners.avoa import AVOA
from armplan.planners.base import PopulationState
from armplan.planners.ccavoa import CCAVOA, logistic_population

from .test_avoa import ConstRng, counting, shifted_sphere


# ------------------------------------------------------------------------------------------------
# Logistic-map initialisation


def test_logistic_orbits_run_per_dimension_over_individuals():
    S = logistic_population(np.random.default_rng(0), 50, 40)
    assert S.shape == (50, 40) and np.all((S > 0) & (S < 1))
    np.testing.assert_allclose(S[1:], 4 * S[:-1] * (1 - S[:-1]), rtol=0, atol=1e-15)
    assert len(np.unique(S[0])) == 40  # one random x0 per dimension, not a shared constant


def test_logistic_init_is_in_bounds_and_arcsine_like():
    lb, ub = np.array([-3.0] * 40), np.array([7.0] * 40)
    pl = CCAVOA()
    shares = []
    for seed in range(4):
        X = pl.initialize(np.random.default_rng(seed), lb, ub, 50)
        assert np.all((X >= lb) & (X <= ub))
        s = (X - lb) / (ub - lb)
        shares.append(np.mean((s < 0.05) | (s > 0.95)))
    # arcsine law: P(within 5% of a bound) = (4/pi) asin(sqrt(0.05)) = 28.7%; uniform gives 10%
    assert 0.24 < np.mean(shares) < 0.33, shares
    u = AVOA().initialize(np.random.default_rng(0), lb, ub, 50)
    su = (u - lb) / (ub - lb)
    assert np.mean((su < 0.05) | (su > 0.95)) < 0.15


class QueueRng:
    """Returns the queued values from ``random``, then falls back to a real Generator."""

    def __init__(self, values):
        self.values = list(values)
        self.g = np.random.default_rng(0)

    def random(self, size=None):
        k = 1 if size is None else int(np.prod(size))
        out = np.array([self.values.pop(0) if self.values else self.g.random() for _ in range(k)])
        return out[0] if size is None else out.reshape(size)


def test_logistic_redraws_degenerate_seeds_and_stuck_orbits():
    # x0 = (0.5, 0.3): 0.5 is degenerate at eta = 4 and redrawn as 0.75, degenerate again -> 0.2
    S = logistic_population(QueueRng([0.5, 0.3, 0.75, 0.2]), 6, 2)
    np.testing.assert_allclose(S[0], [0.2, 0.3])
    # an orbit that hits 1 exactly (x0 just off 0.5, tolerance too small to catch it) is re-seeded
    # instead of going 1 -> 0 -> 0 ...
    x0 = 0.5 + 1e-9
    assert 4 * x0 * (1 - x0) == 1.0
    S = logistic_population(QueueRng([x0, 0.3]), 4, 1, tol=1e-12)
    np.testing.assert_allclose(S[:, 0], [x0, 0.3, 0.84, 4 * 0.84 * 0.16])
    # eta = 4 only covers (0, 1); eta = 3.57 is confined to [0.3425, 0.8925] (avoa-spec 5.1)
    S = logistic_population(np.random.default_rng(1), 400, 20, eta=3.57)
    assert S[5:].min() > 0.34 and S[5:].max() < 0.893


def test_same_seed_same_initial_population_and_seeds_differ():
    lb, ub = np.zeros(5), np.ones(5)
    a = CCAVOA().initialize(np.random.default_rng(3), lb, ub, 10)
    b = CCAVOA().initialize(np.random.default_rng(3), lb, ub, 10)
    c = CCAVOA().initialize(np.random.default_rng(4), lb, ub, 10)
    assert np.array_equal(a, b) and not np.allclose(a, c)


# ------------------------------------------------------------------------------------------------
# Cauchy mutation


def _state(X, lb, ub, rng):
    st = PopulationState(X=X, fit=np.zeros(len(X)), lb=lb, ub=ub, rng=rng)
    st.data["cauchy_kept"] = 0
    return st


def test_cauchy_scale_is_a_fraction_of_the_range_and_clamped():
    lb, ub = np.array([0.0, -1.0]), np.array([10.0, 1.0])
    X = np.array([[5.0, 0.0], [9.99, 0.99]])
    pl = CCAVOA(cauchy_c=0.01)
    xi = 0.5 + np.arctan(2.0) / np.pi  # C = tan((xi - 1/2) pi) = 2
    m = pl._mutate(_state(X, lb, ub, ConstRng(r=xi)), X)
    np.testing.assert_allclose(m, [[5.2, 0.04], [10.0, 1.0]])  # x + 0.01 * range * 2, then clamped
    big = CCAVOA(cauchy_c=50.0)._mutate(_state(X, lb, ub, np.random.default_rng(0)), np.repeat(X, 500, 0))
    assert np.all((big >= lb) & (big <= ub)) and np.mean((big == lb) | (big == ub)) > 0.9


def test_cauchy_draws_are_independent_per_coordinate():
    lb, ub = -np.ones(40), np.ones(40)
    X = np.zeros((2000, 40))
    m = CCAVOA(cauchy_c=1e-3)._mutate(_state(X, lb, ub, np.random.default_rng(2)), X)
    k = m / 2e-3  # back to standard Cauchy
    assert abs(np.median(np.abs(k)) - 1.0) < 0.05  # median |C| = 1 for a standard Cauchy
    assert abs(np.corrcoef(np.sign(k[:, 0]), np.sign(k[:, 1]))[0, 1]) < 0.1


def test_greedy_keeps_the_mutant_only_if_strictly_better():
    f = shifted_sphere(0.0)
    lb, ub = -np.ones(3), np.ones(3)
    pl = CCAVOA(cauchy_c=0.5)
    rng = np.random.default_rng(5)
    Xn = rng.uniform(-1, 1, (200, 3))
    before = f(Xn)
    calls = []

    def ev(X):
        calls.append(X.copy())
        return f(X)
    st = _state(Xn.copy(), lb, ub, rng)
    X, fit = pl._evaluate_offspring(st, Xn.copy(), ev)
    assert len(calls) == 2
    fm = f(calls[1])
    keep = fm < before
    np.testing.assert_array_equal(fit, np.minimum(before, fm))
    np.testing.assert_array_equal(X[keep], calls[1][keep])
    np.testing.assert_array_equal(X[~keep], Xn[~keep])
    assert st.data["cauchy_kept"] == keep.sum() and 0 < keep.sum() < 200


def test_always_mode_replaces_unconditionally():
    lb, ub = -np.ones(3), np.ones(3)
    rng = np.random.default_rng(5)
    Xn = rng.uniform(-1, 1, (50, 3))
    calls = []
    st = _state(Xn.copy(), lb, ub, rng)
    X, fit = CCAVOA(cauchy_mode="always")._evaluate_offspring(
        st, Xn.copy(), lambda X: calls.append(X.copy()) or shifted_sphere(0.0)(X))
    assert len(calls) == 1 and np.array_equal(X, calls[0]) and not np.allclose(X, Xn)


# ------------------------------------------------------------------------------------------------
# counts, budgets, ablations, regression


@pytest.mark.parametrize("params,per", [({}, 2), ({"cauchy_mode": "always"}, 1), ({"cauchy": False}, 1),
                                        ({"chaotic_init": False}, 2)])
def test_evaluation_counts_follow_spec_sec_6(params, per):
    n, T = 9, 11
    f, calls = counting(shifted_sphere(0.2))
    pl = CCAVOA(population=n, iterations=T, **params)
    r = pl.optimize(f, -np.ones(4), np.ones(4), 1)
    assert pl.evals_per_iteration(n) == per * n
    assert r.evaluations == calls[0] == n + per * n * T


@pytest.mark.parametrize("mode", ["greedy", "always"])
def test_max_evaluations_is_never_exceeded(mode):
    n = 6
    for max_ev in (6, 17, 6 + 12 * 3, 6 + 12 * 3 + 11):
        f, calls = counting(shifted_sphere(0.2))
        r = CCAVOA(population=n, iterations=40, max_evaluations=max_ev, cauchy_mode=mode).optimize(
            f, -np.ones(4), np.ones(4), 0)
        per = 2 * n if mode == "greedy" else n
        assert calls[0] == r.evaluations <= max_ev and r.stop == "evaluations"
        assert r.evaluations == n + per * ((max_ev - n) // per)


def test_both_operators_off_is_avoa_bit_for_bit():
    f = shifted_sphere(3.0)
    lb, ub = -10 * np.ones(6), 10 * np.ones(6)
    for preset in ("matlab", "mealpy"):
        a = AVOA(preset=preset, population=12, iterations=30).optimize(f, lb, ub, 9)
        c = CCAVOA(preset=preset, population=12, iterations=30, chaotic_init=False, cauchy=False).optimize(
            f, lb, ub, 9)
        assert a.fun == c.fun and np.array_equal(a.x, c.x) and np.array_equal(a.history, c.history)


def test_params_validation_and_json():
    json.dumps(get("ccavoa").params)
    assert CCAVOA.reference and CCAVOA.description and CCAVOA.reference != AVOA.reference
    assert {k: v for k, v in CCAVOA.defaults.items() if k in AVOA.defaults} == AVOA.defaults
    for bad in (dict(eta=4.5), dict(eta=0), dict(cauchy_c=0.0), dict(cauchy="yes"), dict(chaotic_init=1)):
        with pytest.raises(InputError):
            CCAVOA(**bad)
    with pytest.raises(UnknownNameError, match="greedy"):
        CCAVOA(cauchy_mode="greedyy")


def test_same_seed_same_result_and_pinned_regression():
    f = shifted_sphere(30.0)
    lb, ub = -100 * np.ones(10), 100 * np.ones(10)
    a = CCAVOA(population=20, iterations=50).optimize(f, lb, ub, 7)
    b = CCAVOA(population=20, iterations=50).optimize(f, lb, ub, 7)
    assert a.fun == b.fun and np.array_equal(a.x, b.x)
    assert a.fun == pytest.approx(PINNED_CCAVOA, rel=1e-12)
    c = CCAVOA(population=20, iterations=50, cauchy_mode="always").optimize(f, lb, ub, 7)
    assert c.fun == pytest.approx(PINNED_CCAVOA_ALWAYS, rel=1e-12)


PINNED_CCAVOA = 14.347940571806514  # re-pinned: draws restructured, Cauchy as tan((xi - 1/2) pi)
PINNED_CCAVOA_ALWAYS = 33.70526761960864


def test_always_mode_cannot_refine_below_its_kick_size():
    """avoa-spec 5.2 / sec. 8: unconditional kicks ruin the final accuracy; greedy does not."""
    f = shifted_sphere(30.0)
    lb, ub = -100 * np.ones(10), 100 * np.ones(10)
    run = lambda **kw: np.median([CCAVOA(population=20, iterations=150, **kw).optimize(f, lb, ub, s).fun
                                  for s in range(6)])
    assert run(cauchy_mode="always") > 100 * run(cauchy_mode="greedy")


# ------------------------------------------------------------------------------------------------
# planning


def test_solve_on_a_geometry_free_problem(sphere_problem):
    prob = sphere_problem([0, 0], [10, 10], [0.5, 0.5], [9.5, 9.5], centers=[[5, 5]], radii=[2.0])
    res = get("ccavoa", population=20, iterations=60, waypoints=4, repair=False).solve(prob, rng=0)
    assert res.success, res.message
    assert prob.validate(res.path).valid and res.evaluations == 20 + 2 * 20 * 60


def _geometry_ready() -> bool:
    try:
        import armplan.geometry as g

        return callable(getattr(g, "path_costs", None))
    except ImportError:
        return False


@pytest.mark.skipif(not _geometry_ready(), reason="armplan.geometry.path_costs not available yet")
def test_ccavoa_plans_on_2d_sparse():
    from armplan.problem import PointProblem

    prob = PointProblem("2d-sparse")
    res = get("ccavoa", iterations=100).solve(prob, rng=1)
    assert res.success, res.message
    assert prob.validate(res.path).valid
    np.testing.assert_allclose(res.path[0], prob.start)
    np.testing.assert_allclose(res.path[-1], prob.goal)
    assert res.length >= float(np.linalg.norm(prob.goal - prob.start)) - 1e-9
    assert res.evaluations == 50 + 2 * 50 * 100
