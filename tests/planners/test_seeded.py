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
    planners.get("memetic", time_limit_s=0.05).solve(make_problem(c.world), rng=0)  # compile outside the clock
    t = time.process_time()
    res = planners.get("memetic", time_limit_s=0.3).solve(make_problem(c.world), rng=0)
    cpu = time.process_time() - t
    assert not res and res.status.value == "budget-exhausted"
    # CPU, not wall time: the wall clock of a loaded machine counts the waits for a core too (session 8: 1.3 s of
    # wall at load 7); a planner that ran on past its (wall-clock) deadline would spend the CPU and fail here
    assert cpu < 0.3 + 1.0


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


def test_bridge_samples_are_free_midpoints_between_blocked_points():
    from armplan.planners._seeding import bridge_samples

    c = suite.make_case("narrow", 3, 1)
    prob = make_problem(c.world)
    m = bridge_samples(prob, np.random.default_rng(0), 20000, 1.7)
    assert len(m) and prob.points_free(m).all()


def test_bridge_roadmap_finds_the_3d_hole_that_uniform_sampling_misses():
    """Suite 3-D narrow world: a hole of about 1 in a 50 x 50 wall (1e-5 of the volume)."""
    from armplan.planners._seeding import roadmap_paths

    prob = make_problem(suite.make_case("narrow", 3, 1).world)
    uni, _ = roadmap_paths(prob, np.random.default_rng(0), None, 1200, 12, max_rounds=4)
    br, _ = roadmap_paths(prob, np.random.default_rng(0), None, 1200, 12, max_rounds=4, bridge=4800)
    assert uni is None
    assert br is not None and prob.validate(br[0])


def test_memetic_corridor_graph_when_the_whole_graph_does_not_fit():
    c = suite.make_case("dense", 2, 1)
    pl = planners.get("memetic", exact_share=1e-9, time_limit_s=30.0)  # the whole graph never "fits"
    res = pl.solve(make_problem(c.world), rng=0)
    assert res and res.extras["seed"] == "corridor"
    opt = suite.reference(c)
    assert opt * (1 - 1e-9) <= res.length <= opt * 1.001
