import math

import numpy as np
import pytest

from armplan import make_problem, planners
from armplan.optimum import best_known_length, shortest_path, shortest_path_length
from armplan.world import load_world, world_from_dict


def _world(circles, start=(0, 0), goal=(50, 50), upper=(50, 50)):
    return world_from_dict({
        "format": "armplan-world/1", "name": "t", "bounds": {"lower": [0, 0], "upper": list(upper)},
        "start": list(start), "goal": list(goal),
        "obstacles": [{"type": "sphere", "center": list(c), "radius": r} for c, r in circles]}, "test")


def test_bundled_exact_values():
    assert round(shortest_path_length("2d-sparse"), 6) == 72.449458
    assert round(shortest_path_length("2d-dense"), 6) == 71.727976


def test_free_straight_line():
    assert shortest_path_length(_world([((10, 40), 3)])) == pytest.approx(50 * math.sqrt(2), abs=1e-12)


@pytest.mark.parametrize("r", [1.0, 5.0, 12.0])
def test_one_circle_on_the_diagonal(r):
    d = 25 * math.sqrt(2)
    exact = 2 * math.sqrt(d * d - r * r) + r * (math.pi - 2 * math.acos(r / d))
    assert shortest_path_length(_world([((25, 25), r)])) == pytest.approx(exact, rel=1e-12)


def test_bounds_block_the_short_side():
    # circle below the line: the short way is over the top, but the circle pokes through the upper wall
    s, g, c, r = (0, 25), (50, 25), (25, 20), 8.0
    d = math.hypot(25, 5)
    phi, alpha = math.atan(5 / 25), math.acos(r / d)
    top = 2 * math.sqrt(d * d - r * r) + r * (math.pi - 2 * phi - 2 * alpha)
    bottom = 2 * math.sqrt(d * d - r * r) + r * (math.pi + 2 * phi - 2 * alpha)
    assert shortest_path_length(_world([(c, r)], s, g)) == pytest.approx(top, rel=1e-12)
    assert shortest_path_length(_world([(c, r)], s, g, upper=(50, 27))) == pytest.approx(bottom, rel=1e-12)


def test_overlapping_circles_form_one_blob():
    # two overlapping circles on the line: over the top, along the shared outer tangent y = 31
    w = _world([((20, 25), 6), ((30, 25), 6)], (0, 25), (50, 25))
    alpha = math.acos(6 / 20)
    exact = 2 * math.sqrt(20 ** 2 - 36) + 2 * 6 * (math.pi / 2 - alpha) + 10
    assert shortest_path_length(w) == pytest.approx(exact, rel=1e-12)


def test_blocked_world_is_infinite():
    w = _world([((25, 25), 10), ((10, 45), 16), ((40, 5), 16)], upper=(50, 50))
    assert shortest_path_length(w) == math.inf


@pytest.mark.parametrize("name", ["2d-sparse", "2d-dense"])
def test_polyline_is_valid_and_close(name):
    L, poly = shortest_path(name)
    prob = make_problem(name)
    assert prob.validate(poly).valid
    assert L <= prob.length(poly) <= L * 1.001


def test_random_worlds_lower_bound_and_polyline():
    """Overlapping random circles: the polyline is valid, and no planner's valid path is shorter."""
    rng = np.random.default_rng(5)
    astar = planners.get("astar") if "astar" in planners.names() else None
    checked = 0
    for _ in range(12):
        circles = []
        while len(circles) < 7:
            c = rng.uniform(5, 45, 2)
            r = float(rng.uniform(2, 7))
            if np.linalg.norm(c) > r + 0.5 and np.linalg.norm(c - 50) > r + 0.5:
                circles.append((tuple(c), r))
        w = _world(circles)
        L, poly = shortest_path(w)
        if not math.isfinite(L):
            continue
        prob = make_problem(w)
        assert prob.validate(poly).valid
        assert prob.length(poly) <= L * 1.002
        if astar is not None:
            res = astar.solve(prob, rng=0)
            if res:
                assert res.length >= L - 1e-9
        checked += 1
    assert checked >= 8


def test_best_known_3d():
    assert best_known_length("2d-dense") == pytest.approx(71.727976, abs=1e-6)
    v = best_known_length("3d-moderate")
    assert v is not None and 86.6 < v < 90.0  # straight line is 50 * sqrt(3) = 86.603
    assert best_known_length(load_world("arm-seed")) is None
