"""Conformance: every registered planner, on every bundled point world (OMPL's PlannerTest idea).

For each planner and world: the path is valid (checked here by dense sampling, independently of
the library's validator), the same seed gives the same result, budgets are kept, a bad start or
goal gives a status rather than a crash, and the problem is left exactly as it was.

Budgets are kept small so that the file runs in well under 90 s; they are derived from each
planner's parameter names (``iterations``, ``max_iterations``, ...), and ``OVERRIDES`` holds
per-planner settings where the generic ones are not enough for a reliable success.
"""
from __future__ import annotations

import dataclasses
import functools
import time
from typing import Any

import numpy as np
import pytest

from armplan import planners
from armplan.errors import InputError
from armplan.planners.base import registry
from armplan.problem import PointProblem
from armplan.result import Status
from armplan.world import World, bundled_worlds, load_world, world_from_dict

from ._endpoints import bad_endpoint

POINT_WORLDS = [n for n in bundled_worlds() if not load_world(n).is_arm]
# joint-space planners (requires_arm) are covered by tests/robot
# (planners registered by the test suite itself, e.g. the bench toy planner, are not product planners)
PLANNERS = [n for n in planners.names()
            if not registry[n].requires_arm and registry[n].__module__.startswith("armplan.")]

#: per-planner settings on top of the generic small budgets (raise a budget here rather than
#: weaken a check when a planner legitimately needs more to succeed)
OVERRIDES: dict[str, dict[str, Any]] = {
    "astar": {"resolution": 2.0},  # 25 x 25 (x 25) cells: quick, still finds the passages
}
# OMPL planners run on wall time with a process-wide RNG that cannot be re-seeded per run. A wall-time
# budget made these checks depend on the machine's load (FMT, BFMT, RRT*, PRM*, BIT* missed a path at
# load 15-20), so they stop at their first exact solution instead (stop_at_solution: an infinite cost
# threshold, independent of speed) with a generous wall-time cap that only a hang would reach. The budget
# itself is checked by test_time_limit_stops_an_impossible_search (0.3 s, no path exists).
for _n in registry:
    if _n.startswith("ompl:"):
        OVERRIDES.setdefault(_n, {"time_limit_s": 60.0, "stop_at_solution": True})
#: generic small budgets by parameter name
SMALL = {"iterations": 60}
#: tiny budgets for the budget test, by parameter name, and how each shows in the result
TINY = {"iterations": ("iterations", 3), "max_iterations": ("iterations", 5),
        "max_expansions": ("iterations", 5), "max_evaluations": ("evaluations", 120)}
#: effectively unlimited budgets for the time-limit test
HUGE = {"iterations": 100_000, "max_iterations": 10**9, "max_nodes": 10**6, "max_expansions": None}
TIME_LIMIT_S = 0.3
TIME_SLACK_S = 1.0


def params_for(name: str, **extra: Any) -> dict[str, Any]:
    defaults = registry[name].defaults
    p = {k: v for k, v in SMALL.items() if k in defaults}
    p.update(OVERRIDES.get(name, {}))
    p.update({k: v for k, v in extra.items() if k in defaults})
    return p


def count_budgeted(name: str) -> bool:
    """Does the planner stop on counts (iterations, nodes, ...) rather than on wall time alone?"""
    d = registry[name].defaults
    return any(k in d for k in (*TINY, "max_nodes")) or d.get("time_limit_s") is None


def skip_if_not_applicable(name: str, world: str | World) -> None:
    """Skip the pairs a planner declares it does not apply to (e.g. the exact 2-D planner on 3-D)."""
    reason = planners.get(name, **params_for(name)).not_applicable(PointProblem(world))
    if reason is not None:
        pytest.skip(reason)


@functools.lru_cache(maxsize=None)
def solved(name: str, world: str, seed: int = 0):
    skip_if_not_applicable(name, world)
    prob = PointProblem(world)
    return prob, planners.get(name, **params_for(name)).solve(prob, rng=seed)


# ------------------------------------------------------------------------------------------------
# an independent reference check: dense sampling of every segment, plain numpy


def dense_valid(path: np.ndarray, w: World, spacing: float) -> tuple[bool, str]:
    """Sample every segment of ``path`` at ``spacing`` and test bounds and obstacles directly."""
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != w.dim or len(path) < 2 or not np.all(np.isfinite(path)):
        return False, "not a finite (n >= 2, dim) array"
    scale = float(np.abs(np.r_[w.lower, w.upper]).max()) or 1.0
    tol = 1e-9 * scale
    o = w.obstacles
    for i, (a, b) in enumerate(zip(path[:-1], path[1:])):
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / spacing)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        q = a + t * (b - a)
        if np.any(q < w.lower - tol) or np.any(q > w.upper + tol):
            return False, f"segment {i} leaves the bounds"
        if o.n_spheres:
            dist = np.linalg.norm(q[:, None, :] - o.sphere_centers[None], axis=-1)
            if np.any(dist < o.sphere_radii - tol):
                return False, f"segment {i} enters a sphere"
        if o.n_boxes:
            inside = np.all(np.abs(q[:, None, :] - o.box_centers[None]) < o.box_half - tol, axis=-1)
            if np.any(inside):
                return False, f"segment {i} enters a box"
    return True, ""


def snapshot(prob: PointProblem) -> dict[str, Any]:
    """Every array of the world, bit for bit, and the problem's parameters."""
    w = prob.world
    arrays = {f.name: getattr(w, f.name) for f in dataclasses.fields(w)}
    arrays.update({f"obs.{f.name}": getattr(w.obstacles, f.name) for f in dataclasses.fields(w.obstacles)})
    snap = {k: (v.dtype.str, v.shape, v.tobytes()) if isinstance(v, np.ndarray) else repr(v)
            for k, v in arrays.items()}
    snap["problem"] = repr(prob.describe())
    return snap


def test_reference_check_catches_collisions():
    w = load_world("2d-sparse")
    line = np.stack([w.start, w.goal])  # the diagonal crosses the circle at (25, 27)
    assert not dense_valid(line, w, 0.01)[0]
    assert not dense_valid(np.array([[0.0, 0.0], [0.0, 60.0]]), w, 0.01)[0]
    assert dense_valid(np.array([[0.0, 0.0], [0.0, 50.0], [50.0, 50.0]]), w, 0.01)[0]
    box = dataclasses.replace(w, obstacles=type(w.obstacles)(2, np.zeros((0, 2)), np.zeros(0), [[5.0, 5.0]],
                                                             [[1.0, 1.0]]))
    assert not dense_valid(np.array([[0.0, 5.0], [10.0, 5.0]]), box, 0.01)[0]
    assert dense_valid(np.array([[0.0, 6.0], [10.0, 6.0]]), box, 0.01)[0]  # touching a face is allowed


def test_not_applicable_raises_one_line():
    with pytest.raises(InputError, match="visibility.*2-D"):
        planners.get("visibility").solve(PointProblem("3d-moderate"), rng=0)


def test_there_is_something_to_test():
    assert {"rrt", "astar"} <= set(PLANNERS)
    assert {"2d-sparse", "2d-dense", "3d-moderate"} <= set(POINT_WORLDS)


@pytest.mark.parametrize("name", PLANNERS)
def test_described(name):
    cls = registry[name]
    assert cls.name == name and cls.description and cls.reference


@pytest.mark.parametrize("world", POINT_WORLDS)
@pytest.mark.parametrize("name", PLANNERS)
def test_valid_path(name, world):
    prob, res = solved(name, world)
    assert res.success and res.status == Status.EXACT, f"{name} on {world}: {res.status}: {res.message}"
    w = prob.world
    spacing = 2e-4 * float(np.linalg.norm(w.upper - w.lower))
    for label, path in (("path", res.path), ("raw_path", res.raw_path)):
        np.testing.assert_array_equal(path[0], w.start, err_msg=label)
        np.testing.assert_array_equal(path[-1], w.goal, err_msg=label)
        ok, why = dense_valid(path, w, spacing)
        assert ok, f"{name} on {world}: {label}: {why}"
    length = float(np.linalg.norm(np.diff(res.path, axis=0), axis=1).sum())
    assert res.length == pytest.approx(length, rel=1e-12)
    assert res.length >= np.linalg.norm(w.goal - w.start) - 1e-9
    assert res.planner == name and res.seed == 0


@pytest.mark.parametrize("world", POINT_WORLDS)
@pytest.mark.parametrize("name", PLANNERS)
def test_counts_match_paths(name, world):
    """PlanResult: ``nodes`` / ``raw_nodes`` are the numbers of points in ``path`` / ``raw_path``."""
    _, res = solved(name, world)
    if not res:
        pytest.skip("no path (test_valid_path reports it)")
    assert res.nodes == len(res.path)
    assert res.raw_nodes == len(res.raw_path), (f"raw_nodes = {res.raw_nodes} but raw_path has "
                                                f"{len(res.raw_path)} points")
    # pruning never adds nodes to the path it prunes (the raw path, or the planner's own refinement)
    assert res.extras.get("refined_nodes", len(res.raw_path)) >= res.nodes


@pytest.mark.parametrize("world", POINT_WORLDS)
@pytest.mark.parametrize("name", PLANNERS)
def test_same_seed_same_result(name, world):
    if not count_budgeted(name):
        pytest.skip(f"{name} stops on wall time only, so its result depends on timing "
                    f"(Planner.solve: same seed, same result, wall-time budgets aside)")
    _, r1 = solved(name, world)
    r2 = planners.get(name, **params_for(name)).solve(PointProblem(world), rng=0)
    assert (r1.success, r1.status, r1.iterations, r1.evaluations) == (r2.success, r2.status, r2.iterations,
                                                                        r2.evaluations)
    for attr in ("path", "raw_path", "history"):
        a, b = getattr(r1, attr), getattr(r2, attr)
        assert (a is None) == (b is None), attr
        if a is not None:
            np.testing.assert_array_equal(a, b, err_msg=attr)
    assert r1.length == r2.length


@pytest.mark.parametrize("world", POINT_WORLDS)
@pytest.mark.parametrize("name", PLANNERS)
def test_problem_not_mutated(name, world):
    prob, _ = solved(name, world)  # the problem that planner has just solved
    assert snapshot(prob) == snapshot(PointProblem(world))  # == a freshly built one, bit for bit


@pytest.mark.parametrize("world", POINT_WORLDS)
@pytest.mark.parametrize("name", PLANNERS)
def test_budgets_respected(name, world):
    defaults = registry[name].defaults
    budgets = [k for k in TINY if k in defaults]
    if not budgets:
        pytest.skip(f"{name} has no iteration or evaluation budget")
    skip_if_not_applicable(name, world)
    for k in budgets:
        field, limit = TINY[k]
        res = planners.get(name, **{**params_for(name), k: limit}).solve(PointProblem(world), rng=0)
        assert getattr(res, field) <= limit, f"{k}={limit}: {field} = {getattr(res, field)}"
        if res:
            assert dense_valid(res.path, load_world(world), 0.01)[0]
        else:
            assert res.status in (Status.BUDGET_EXHAUSTED, Status.NO_SOLUTION) and res.path is None


def _enclosed_goal_world() -> World:
    """2-D: the goal sits inside a closed ring of overlapping circles; no path exists."""
    a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ring = [{"type": "sphere", "center": [40 + 6 * np.cos(t), 40 + 6 * np.sin(t)], "radius": 1.6} for t in a]
    return world_from_dict({"format": "armplan-world/1", "name": "enclosed", "bounds": {"lower": [0, 0],
                            "upper": [50, 50]}, "start": [2, 2], "goal": [40, 40], "obstacles": ring})


@pytest.mark.parametrize("how", ["argument", "parameter"])
@pytest.mark.parametrize("name", PLANNERS)
def test_time_limit_stops_an_impossible_search(name, how):
    prob = PointProblem(_enclosed_goal_world())
    p = params_for(name, **HUGE)
    kw: dict[str, Any] = {"time_limit_s": TIME_LIMIT_S}
    if how == "parameter":
        if "time_limit_s" not in registry[name].defaults:
            pytest.skip(f"{name} has no time_limit_s parameter")
        p, kw = {**p, "time_limit_s": TIME_LIMIT_S}, {}
    # Compilation is not part of a budget (the first run after install compiles for up to a minute,
    # and time_s leaves it out): run once untimed so the wall clock below measures planning only.
    planners.get(name, **p).solve(prob, rng=0, **kw)
    t = time.perf_counter()
    res = planners.get(name, **p).solve(prob, rng=0, **kw)
    wall = time.perf_counter() - t
    assert not res and res.path is None
    assert res.status in (Status.BUDGET_EXHAUSTED, Status.NO_SOLUTION), res.status
    if registry[name].supports_time_budget:
        assert wall < TIME_LIMIT_S + TIME_SLACK_S, f"{name} ran {wall:.2f} s on a {TIME_LIMIT_S} s budget"
        assert res.time_s <= wall


@pytest.mark.parametrize("how", ["obstacle", "out-of-bounds"])
@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize("world", POINT_WORLDS)
@pytest.mark.parametrize("name", PLANNERS)
def test_invalid_endpoint_gives_status(name, world, which, how):
    skip_if_not_applicable(name, world)
    prob = PointProblem(bad_endpoint(load_world(world), which, how, beyond=0.1))
    res = planners.get(name, **params_for(name)).solve(prob, rng=0)
    assert not res and res.path is None
    assert res.status == (Status.INVALID_START if which == "start" else Status.INVALID_GOAL)
    assert which in res.message
