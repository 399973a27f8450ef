"""Roadmap-seeded CC-AVOA (``init``), the memetic seeds and budgets, and their shared helpers."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from armplan import make_problem, planners
from armplan.bench import suite
from armplan.planners._seeding import roadmap_paths, waypoints_on_path


@pytest.mark.parametrize("k", [3, 5, 12])
def test_waypoints_on_path_keep_the_path(k):
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [10.0, 3.0]])
    W = waypoints_on_path(path, k)
    assert W.shape == (k, 2)
    poly = np.vstack([path[:1], W, path[-1:]])
    seg = np.linalg.norm(np.diff(poly, axis=0), axis=1)
    assert seg.sum() == pytest.approx(4 + 3 + 6, rel=1e-12)  # the same polyline, only subdivided
    for v in path[1:-1]:
        assert np.min(np.linalg.norm(W - v, axis=1)) == 0.0
    with pytest.raises(ValueError):
        waypoints_on_path(path, 1)


def test_roadmap_stops_after_max_rounds_on_a_world_without_path():
    c = suite.make_case("nopath", 2, 0)
    prob = make_problem(c.world)
    paths, checks = roadmap_paths(prob, np.random.default_rng(0), None, 200, 8, max_rounds=3)
    assert paths is None and checks > 0


def test_paper_preset_is_the_faithful_algorithm():
    a = planners.get("ccavoa", preset="paper")
    assert a.params["init"] == "chaotic"
    prob = make_problem("2d-dense")
    r1 = a.solve(prob, rng=3)
    r2 = planners.get("ccavoa", init="chaotic").solve(prob, rng=3)
    assert r1.length == r2.length and np.array_equal(r1.history, r2.history)
    assert planners.get("ccavoa").init_mode(prob) == "roadmap"
    assert planners.get("ccavoa").init_mode(make_problem("arm-seed")) == "chaotic"


@pytest.mark.parametrize("kind", ["maze", "dense", "narrow", "trap"])
def test_seeded_ccavoa_succeeds_where_the_faithful_one_fails(kind):
    """Tuning-range worlds on which the paper's CC-AVOA ends with one segment through an obstacle
    (docs/avoa.md): the roadmap-seeded default finds a valid path, never shorter than the optimum."""
    c = suite.make_case(kind, 2, 1 if kind == "narrow" else 0)
    prob = make_problem(c.world)
    opt = suite.reference(c)
    faithful = planners.get("ccavoa", preset="paper", iterations=150).solve(prob, rng=0)
    seeded = planners.get("ccavoa", iterations=150).solve(prob, rng=0)
    assert not faithful and "collides" in faithful.message
    assert seeded and prob.validate(seeded.path).valid
    assert opt * (1 - 1e-9) <= seeded.length <= opt * 1.2
    assert seeded.extras["roadmap_paths"] >= 1 and seeded.extras["waypoints"] >= 20


def test_seeded_ccavoa_on_a_world_without_path_fails_cleanly():
    c = suite.make_case("nopath", 2, 1)
    res = planners.get("ccavoa", iterations=50, init_rounds=2).solve(make_problem(c.world), rng=0)
    assert not res and res.path is None and "roadmap initialisation found no path" in res.message


def test_memetic_has_a_default_budget_and_keeps_it():
    assert planners.get("memetic").params["time_limit_s"] == 1.0
    c = suite.make_case("nopath", 3, 0)  # sealed goal: the roadmap grows until the deadline
    t = time.perf_counter()
    res = planners.get("memetic", time_limit_s=0.3).solve(make_problem(c.world), rng=0)
    wall = time.perf_counter() - t
    assert not res and res.status.value == "budget-exhausted"
    assert wall < 0.3 + 1.0  # the conformance tests' slack for a loaded machine


def test_memetic_2d_auto_seed_is_exact_and_proves_no_path():
    c = suite.make_case("maze", 2, 3)
    res = planners.get("memetic").solve(make_problem(c.world), rng=0)
    assert res and res.extras["seed"] == "exact"
    assert res.length == pytest.approx(suite.reference(c), rel=1e-4)
    c = suite.make_case("nopath", 2, 0)
    res = planners.get("memetic").solve(make_problem(c.world), rng=0)
    assert not res and res.status.value == "no-solution" and "no path exists" in res.message
    # the roadmap seed on the same kind of world: a clean budget failure
    res = planners.get("memetic", seed="roadmap", time_limit_s=0.2).solve(make_problem(c.world), rng=0)
    assert not res and res.status.value == "budget-exhausted" and math.isinf(res.length)
