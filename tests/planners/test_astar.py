"""Grid A*: the shortest path of its grid graph (checked against Dijkstra), honest failures."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from armplan import planners
from armplan.errors import InputError, UnknownNameError
from armplan.planners.astar import AStar
from armplan.result import Status


def _grid_dijkstra(prob, shape, h, s_cell, g_cell) -> float:
    """Reference: Dijkstra over every exactly-checked edge of the (3**d - 1)-connected grid."""
    d = len(shape)
    coords = np.indices(shape).reshape(d, -1).T
    centres = prob.lower + (coords + 0.5) * h
    free = prob.points_free(centres)
    idx = np.arange(len(centres)).reshape(shape)
    rows, cols, w = [], [], []
    for o in itertools.product((-1, 0, 1), repeat=d):
        if not any(o):
            continue
        nc = coords + np.array(o)
        ok = np.all((nc >= 0) & (nc < np.array(shape)), axis=1)
        u = np.flatnonzero(ok)
        v = idx[tuple(nc[ok].T)]
        m = free[u] & free[v]
        u, v = u[m], v[m]
        f = prob.segments_free(centres[u], centres[v])
        rows.append(u[f])
        cols.append(v[f])
        w.append(np.linalg.norm(centres[u[f]] - centres[v[f]], axis=1))
    n = len(centres)
    G = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()
    return float(dijkstra(G, indices=int(s_cell))[int(g_cell)])


@pytest.mark.parametrize("d", [2, 3])
def test_optimal_on_its_grid(sphere_problem, d):
    # start and goal on cell centres: the planner's graph is then exactly the grid graph
    n = 20 if d == 2 else 10
    c = np.array([np.full(d, n / 2), np.r_[n * 0.3, np.full(d - 1, n * 0.6)], np.r_[np.full(d - 1, n * 0.7), n * 0.35]])
    prob = sphere_problem(np.zeros(d), np.full(d, float(n)), np.full(d, 0.5), np.full(d, n - 0.5),
                          c, [n * 0.2, n * 0.1, n * 0.12])
    res = planners.get("astar", resolution=1.0).solve(prob, rng=0)
    assert res.success, res.message
    shape = (n,) * d
    ref = _grid_dijkstra(prob, shape, np.ones(d), 0, n ** d - 1)
    assert res.extras["grid_length"] == pytest.approx(ref, rel=1e-12)
    assert prob.length(res.raw_path) == pytest.approx(ref, rel=1e-12)
    assert res.length <= ref + 1e-9


def test_default_resolution_gives_unit_cells_on_bundled_worlds():
    from armplan.problem import PointProblem

    for name, shape in (("2d-sparse", (50, 50)), ("3d-moderate", (50, 50, 50))):
        s, h = AStar().grid(PointProblem(name))
        assert s == shape and np.allclose(h, 1.0)
    s, h = AStar(resolution=3.0).grid(PointProblem("2d-dense"))
    assert s == (17, 17) and np.allclose(h, 50 / 17)  # cells tile the bounds exactly


def test_bundled_worlds_solved_and_never_shorter_than_exact():
    from armplan.problem import PointProblem

    for name, exact in (("2d-sparse", 72.449), ("2d-dense", 71.728)):
        res = planners.get("astar").solve(PointProblem(name), rng=0)
        assert res.success, res.message
        assert exact - 1e-3 <= res.length <= exact * 1.03


def test_free_straight_segment_is_the_answer(sphere_problem):
    prob = sphere_problem([0, 0], [10, 10], [1, 1], [9, 2])
    res = planners.get("astar").solve(prob, rng=0)
    assert res.success and res.raw_nodes == 2 and res.iterations == 0


def test_unreachable_goal_is_no_solution(sphere_problem):
    a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    c = np.c_[40 + 6 * np.cos(a), 40 + 6 * np.sin(a)]
    prob = sphere_problem([0, 0], [50, 50], [2, 2], [40, 40], c, np.full(24, 1.6))
    res = planners.get("astar").solve(prob, rng=0)
    assert not res and res.status == Status.NO_SOLUTION and res.path is None
    assert "unreachable" in res.message
    # counts: every cell centre once, plus every segment asked for
    assert res.evaluations == 2500 + prob.segment_queries


def test_no_visible_cell_is_no_solution(sphere_problem):
    # one cell whose centre lies inside the only obstacle
    prob = sphere_problem([0, 0], [10, 10], [0, 0], [10, 10], [[5, 5]], [2])
    res = planners.get("astar", resolution=10.0).solve(prob, rng=0)
    assert res.status == Status.NO_SOLUTION and "sees no free grid cell" in res.message


def test_start_in_a_pocket_reaches_a_farther_cell(sphere_problem):
    # the obstacle hides every cell of the start's own block; (7.5, 0.5) is the nearest visible centre
    prob = sphere_problem([0, 0], [10, 10], [0.1, 0.1], [9.5, 9.5], [[0.9, 0.9], [5, 5]], [0.75, 2])
    res = planners.get("astar", resolution=1.0).solve(prob, rng=0)
    assert res.success, res.message
    assert np.linalg.norm(res.raw_path[1] - prob.start) > 2.0


def test_max_expansions(sphere_problem):
    prob = sphere_problem([0, 0], [20, 20], [0, 0], [20, 20], [[10, 10]], [5])
    res = planners.get("astar", max_expansions=5).solve(prob, rng=0)
    assert res.status == Status.BUDGET_EXHAUSTED and res.iterations == 5 and "max_expansions" in res.message


def test_time_limit(sphere_problem):
    prob = sphere_problem([0, 0, 0], [50, 50, 50], [0, 0, 0], [50, 50, 50], [[25, 25, 25]], [15])
    res = planners.get("astar", resolution=0.5).solve(prob, rng=0, time_limit_s=0.1)
    assert res.status == Status.BUDGET_EXHAUSTED and "time limit" in res.message


def test_four_dimensions(sphere_problem):
    prob = sphere_problem(np.zeros(4), np.full(4, 6.0), np.full(4, 0.5), np.full(4, 5.5), [np.full(4, 3.0)], [1.5])
    res = planners.get("astar", resolution=1.0).solve(prob, rng=0)
    assert res.success and prob.validate(res.raw_path)


def test_too_fine_grid_raises(sphere_problem):
    prob = sphere_problem([0, 0], [10, 10], [0, 0], [10, 10], [[5, 5]], [2])
    with pytest.raises(InputError, match="max_cells"):
        planners.get("astar", resolution=1e-3).solve(prob, rng=0)


@pytest.mark.parametrize("bad", [{"resolution": 0}, {"resolution": -1.0}, {"max_expansions": 0},
                                 {"max_cells": 0}, {"resolution": float("nan")}])
def test_bad_parameters_raise(bad):
    with pytest.raises(InputError, match=next(iter(bad))):
        AStar(**bad)


def test_unknown_parameter():
    with pytest.raises(UnknownNameError, match="resolution"):
        planners.get("astar", resolutoin=1.0)


def test_documented():
    assert AStar.description and "Hart" in AStar.reference
