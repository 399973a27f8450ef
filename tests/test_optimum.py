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


# -- boxes (and boxes mixed with circles) -------------------------------------------------------


def _world_boxes(boxes, circles=(), start=(0, 0), goal=(50, 50), upper=(50, 50)):
    obs = [{"type": "box", "center": list(c), "size": list(s)} for c, s in boxes]
    obs += [{"type": "sphere", "center": list(c), "radius": r} for c, r in circles]
    return world_from_dict({
        "format": "armplan-world/1", "name": "t", "bounds": {"lower": [0, 0], "upper": list(upper)},
        "start": list(start), "goal": list(goal), "obstacles": obs}, "test")


def test_one_box_on_the_diagonal():
    # around the corner (20, 30) (or (30, 20)): two equal legs of length sqrt(20^2 + 30^2)
    assert shortest_path_length(_world_boxes([((25, 25), (10, 10))])) == pytest.approx(2 * math.sqrt(1300),
                                                                                        rel=1e-12)


def test_wall_with_a_slot_and_a_circle_in_front():
    # a wall x in [24, 26] with a slot y in [30, 31]; start (0, 30.5), goal (50, 30.5): straight through
    w = _world_boxes([((25, 15), (2, 30)), ((25, 40.5), (2, 19))], start=(0, 30.5), goal=(50, 30.5))
    assert shortest_path_length(w) == pytest.approx(50.0, rel=1e-12)
    # a circle of radius 2 at (10, 30.5) in front: the path bends around it, then threads the slot
    w = _world_boxes([((25, 15), (2, 30)), ((25, 40.5), (2, 19))], [((10, 30.5), 2.0)], (0, 30.5), (50, 30.5))
    L = shortest_path_length(w)
    assert 50.0 < L < 50.0 + 2 * 2.0  # longer than the line, shorter than a detour of the full diameter
    assert best_known_length(w) == L
    L2, poly = shortest_path(w)
    assert make_problem(w).validate(poly).valid and L2 == L


def test_sealed_goal_in_a_box_shell_is_infinite():
    shell = [((40, 36), (10, 2)), ((40, 44), (10, 2)), ((36, 40), (2, 10)), ((44, 40), (2, 10))]
    assert shortest_path_length(_world_boxes(shell, start=(2, 2), goal=(40, 40))) == math.inf


def _corner_graph_reference(w) -> float:
    """Box-only worlds: Dijkstra over start, goal and the free box corners, each edge checked with
    armplan's conservative segment test on the boxes shrunk by 1e-7 (so grazing passes): an independent
    implementation of the same theorem (shortest paths among convex polygons bend only at corners)."""
    import dataclasses
    import heapq

    from armplan.geometry.obstacles import Obstacles

    o = w.obstacles
    shrunk = Obstacles(2, np.zeros((0, 2)), np.zeros(0), o.box_centers, o.box_half - 1e-7)
    prob = make_problem(dataclasses.replace(w, obstacles=shrunk))
    lo, hi = o.box_lo, o.box_hi
    corners = np.concatenate([lo, hi, np.c_[lo[:, 0], hi[:, 1]], np.c_[hi[:, 0], lo[:, 1]]])
    pts = np.concatenate([[w.start, w.goal], corners])
    pts = pts[np.r_[True, True, prob.points_free(pts[2:])]]
    n = len(pts)
    ii, jj = np.triu_indices(n, 1)
    free = prob.segments_free(pts[ii], pts[jj])
    adj = [[] for _ in range(n)]
    for i, j in zip(ii[free], jj[free]):
        d = float(np.linalg.norm(pts[i] - pts[j]))
        adj[i].append((j, d))
        adj[j].append((i, d))
    dist = [math.inf] * n
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, e in adj[u]:
            if d + e < dist[v]:
                dist[v] = d + e
                heapq.heappush(heap, (d + e, v))
    return dist[1]


@pytest.mark.parametrize("seed", range(6))
def test_box_worlds_match_the_corner_graph(seed, test_size):
    rng = np.random.default_rng(100 + seed)
    for _ in range(2 if test_size == "small" else 20):
        boxes = []
        while len(boxes) < 12:
            c, s = rng.uniform(3, 47, 2), rng.uniform(1, 12, 2)
            if np.all(np.abs(c) > s / 2 + 0.5) and np.all(np.abs(c - 50) > s / 2 + 0.5):
                boxes.append((tuple(c), tuple(s)))
        w = _world_boxes(boxes)
        L = shortest_path_length(w)
        ref = _corner_graph_reference(w)
        if math.isinf(ref):
            assert math.isinf(L)
        else:
            assert L == pytest.approx(ref, rel=1e-6)


def test_mixed_worlds_polyline_valid_and_a_lower_bound():
    """Circles and boxes, overlapping: the polyline is valid and close, and memetic never beats it."""
    rng = np.random.default_rng(9)
    checked = 0
    for _ in range(6):
        boxes = [(tuple(rng.uniform(5, 45, 2)), tuple(rng.uniform(1, 10, 2))) for _ in range(6)]
        circles = [(tuple(rng.uniform(5, 45, 2)), float(rng.uniform(1, 6))) for _ in range(6)]
        try:
            w = _world_boxes(boxes, circles)
        except Exception:  # an obstacle covers the start or the goal
            continue
        L, poly = shortest_path(w)
        if not math.isfinite(L):
            continue
        prob = make_problem(w)
        assert prob.validate(poly).valid
        assert L <= prob.length(poly) <= L * (1 + 1e-3)
        res = planners.get("memetic").solve(prob, rng=0, time_limit_s=0.3)
        if res:
            assert res.length >= L * (1 - 1e-9)
        checked += 1
    assert checked >= 3


def test_visibility_planner_returns_the_optimum():
    res = planners.get("visibility").solve(make_problem("2d-dense"), rng=0)
    assert res and res.extras["exact_length"] == pytest.approx(71.727976, abs=1e-6)
    assert 71.727976 <= res.length <= 71.727976 * (1 + 1e-4)
    w = _world_boxes([((40, 36), (10, 2)), ((40, 44), (10, 2)), ((36, 40), (2, 10)), ((44, 40), (2, 10))],
                     start=(2, 2), goal=(40, 40))
    res = planners.get("visibility").solve(make_problem(w), rng=0)
    assert not res and res.status.value == "no-solution" and "no path exists" in res.message


def test_subset_graph_is_a_valid_upper_bound_and_exact_with_every_obstacle():
    """The corridor graph (memetic): nodes only at the chosen obstacles, every obstacle blocking."""
    from armplan.bench import suite
    from armplan.optimum import shortest_polyline

    for seed in (0, 1):
        c = suite.make_case("dense", 2, seed)
        o = c.world.obstacles
        full, poly = shortest_polyline(c.world)
        every = (np.arange(o.n_spheres), np.arange(o.n_boxes))
        L, p2 = shortest_polyline(c.world, subset=every)
        assert L == pytest.approx(full, rel=1e-12) and np.array_equal(poly, p2)
        half = (np.arange(0, o.n_spheres, 2), np.arange(0, o.n_boxes, 2))
        Lh, ph = shortest_polyline(c.world, subset=half)
        assert Lh >= full * (1 - 1e-9)
        if np.isfinite(Lh):
            assert make_problem(c.world).validate(ph)


def test_graph_deadline_raises():
    import time

    from armplan.bench import suite
    from armplan.optimum import GraphTimeout, shortest_polyline

    with pytest.raises(GraphTimeout):
        shortest_polyline(suite.make_case("dense", 2, 0).world, deadline=time.perf_counter() - 1.0)
