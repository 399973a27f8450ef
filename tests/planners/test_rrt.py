"""RRT: reaches the goal in any dimension, keeps its budgets, reports its counts honestly."""
from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan import planners
from armplan.errors import InputError, UnknownNameError
from armplan.planners.rrt import RRT, STEP_FRACTION
from armplan.result import Status


def _ring(sphere_problem, d: int = 2):
    """Goal (40, 40) enclosed by 24 overlapping circles of radius 1.6 on a ring of radius 6."""
    a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    c = np.c_[40 + 6 * np.cos(a), 40 + 6 * np.sin(a)]
    return sphere_problem([0, 0], [50, 50], [2, 2], [40, 40], c, np.full(24, 1.6))


def _check_raw(res, prob, step: float) -> None:
    raw = res.raw_path
    assert res.success, res.message
    np.testing.assert_array_equal(raw[0], prob.start)
    np.testing.assert_array_equal(raw[-1], prob.goal)
    seg = np.linalg.norm(np.diff(raw, axis=0), axis=1)
    assert np.all(seg <= step * (1 + 1e-12)) and np.all(seg > 0)
    assert prob.validate(raw) and prob.validate(res.path)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_reaches_goal_in_any_dimension(sphere_problem, d):
    lo, hi = np.zeros(d), np.full(d, 20.0)
    c = np.array([np.full(d, 10.0), np.r_[5.0, np.full(d - 1, 6.0)]])
    prob = sphere_problem(lo, hi, np.full(d, 1.0), np.full(d, 19.0), c, [4.0, 2.0])
    res = planners.get("rrt").solve(prob, rng=3)
    step = STEP_FRACTION * np.linalg.norm(hi - lo)
    _check_raw(res, prob, step)
    assert res.extras["step_size"] == pytest.approx(step)
    assert res.raw_nodes == len(res.raw_path) >= np.ceil(np.linalg.norm(prob.goal - prob.start) / step) + 1
    assert res.nodes <= res.raw_nodes


def test_same_seed_same_tree_other_seed_other_path(sphere_problem):
    prob = sphere_problem([0, 0], [50, 50], [0, 0], [50, 50], [[25, 25], [12, 30]], [8, 5])
    r1, r2 = (planners.get("rrt").solve(prob, rng=7) for _ in range(2))
    np.testing.assert_array_equal(r1.raw_path, r2.raw_path)
    assert (r1.iterations, r1.evaluations) == (r2.iterations, r2.evaluations)
    r3 = planners.get("rrt").solve(prob, rng=8)
    assert not np.array_equal(r1.raw_path, r3.raw_path)
    g = np.random.default_rng(7)
    r4 = planners.get("rrt").solve(prob, rng=g)
    np.testing.assert_array_equal(r1.raw_path, r4.raw_path)


def test_full_goal_bias_walks_the_straight_line(sphere_problem):
    prob = sphere_problem([0, 0], [10, 10], [0, 0], [10, 10])
    res = planners.get("rrt", goal_bias=1.0, step_size=1.0).solve(prob, rng=0)
    n_steps = int(np.ceil(np.sqrt(200) / 1.0))
    assert res.raw_nodes == n_steps + 1  # start, the steps, the goal reached exactly or by the goal edge
    assert res.length == pytest.approx(np.sqrt(200))
    assert res.nodes == 2  # pruned to the straight segment


def test_goal_within_one_step_of_start(sphere_problem):
    prob = sphere_problem([0, 0], [10, 10], [1, 1], [1.5, 1.2])
    res = planners.get("rrt", step_size=1.0).solve(prob, rng=0)
    assert res.success and res.iterations == 0 and res.raw_nodes == 2 and res.evaluations == 1


def test_goal_connection_is_tried_within_one_step(sphere_problem):
    # uniform sampling only: the goal is reached through the one-step connection rule alone
    prob = sphere_problem([0, 0], [20, 20], [1, 1], [19, 19], [[10, 10]], [3])
    res = planners.get("rrt", goal_bias=0.0).solve(prob, rng=1)
    assert res.success
    assert np.linalg.norm(res.raw_path[-1] - res.raw_path[-2]) <= res.extras["step_size"] * (1 + 1e-12)


def test_unreachable_goal_exhausts_iterations(sphere_problem):
    prob = _ring(sphere_problem)
    assert prob.points_free(prob.goal[None])[0]
    res = planners.get("rrt", max_iterations=1500).solve(prob, rng=0)
    assert not res and res.status == Status.BUDGET_EXHAUSTED and res.path is None
    assert res.iterations == 1500 and "max_iterations" in res.message
    # every segment check is counted (the base class asks nothing more on failure)
    assert res.evaluations == prob.segment_queries


def test_max_nodes_is_respected(sphere_problem):
    prob = _ring(sphere_problem)
    res = planners.get("rrt", max_nodes=100, max_iterations=10**6).solve(prob, rng=0)
    assert res.status == Status.BUDGET_EXHAUSTED and "max_nodes" in res.message
    assert res.extras["tree_nodes"] == 100


def test_time_limit_stops_early(sphere_problem):
    prob = _ring(sphere_problem)
    t = time.perf_counter()
    res = planners.get("rrt", max_iterations=10**7, max_nodes=10**6).solve(prob, rng=0, time_limit_s=0.2)
    assert time.perf_counter() - t < 1.5
    assert res.status == Status.BUDGET_EXHAUSTED and "time limit" in res.message


def test_nearest_neighbour_matches_brute_force():
    from armplan.planners._tree import Tree
    from armplan.planners.rrt import _Nearest

    rng = np.random.default_rng(0)
    nodes = rng.random((3000, 3))
    tree = Tree(nodes[0], len(nodes))
    nn = _Nearest(tree)
    for n in (1, 50, 300, 700, 1000, 1500, 3000):  # below and above the k-d tree rebuild size; the tree grows
        while len(tree) < n:
            tree.add(nodes[len(tree)], 0)
        for x in rng.random((20, 3)):
            i = nn.query(x, n)
            d = np.linalg.norm(nodes[:n] - x, axis=1)
            assert d[i] == d.min()


@pytest.mark.parametrize("bad", [{"goal_bias": 1.5}, {"goal_bias": -0.1}, {"step_size": 0}, {"step_size": np.inf},
                                 {"max_iterations": 0}, {"max_nodes": 1}, {"max_iterations": 2.5}])
def test_bad_parameters_raise(bad):
    with pytest.raises(InputError, match=next(iter(bad))):
        RRT(**bad)


def test_unknown_parameter_suggests():
    with pytest.raises(UnknownNameError, match="goal_bias"):
        planners.get("rrt", goal_bais=0.1)


def test_documented():
    assert RRT.description and "LaValle" in RRT.reference


def test_bundled_2d_dense_every_seed():
    from armplan.problem import PointProblem

    prob = PointProblem("2d-dense")
    for seed in range(5):
        res = planners.get("rrt").solve(prob, rng=seed)
        assert res.success, res.message
        assert res.length >= 71.728 - 1e-6  # never shorter than the exact shortest path


@given(st.integers(0, 2**31 - 1), st.integers(2, 3))
def test_random_worlds_never_crash_or_lie(sphere_problem, seed, d):
    g = np.random.default_rng(seed)
    c = g.uniform(0, 10, (6, d))
    r = g.uniform(0.5, 2.0, 6)
    pts = g.uniform(0, 10, (40, d))
    ok = np.all(np.linalg.norm(pts[:, None] - c[None], axis=-1) >= r, axis=1)
    if ok.sum() < 2:
        return
    s, e = pts[ok][:2]
    prob = sphere_problem(np.zeros(d), np.full(d, 10.0), s, e, c, r)
    res = planners.get("rrt", max_iterations=400).solve(prob, rng=seed)
    if res:
        _check_raw(res, prob, res.extras["step_size"])
    else:
        assert res.status == Status.BUDGET_EXHAUSTED and res.path is None
