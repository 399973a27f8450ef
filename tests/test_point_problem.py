"""PointProblem: the fused population fast path equals the reference pipeline; fitness ordering."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.problem import PointProblem, make_problem
from armplan.world import world_from_dict

BOXES = world_from_dict({
    "format": "armplan-world/1", "name": "boxes", "bounds": {"lower": [0, 0, 0], "upper": [10, 10, 10]},
    "start": [0, 0, 0], "goal": [10, 10, 10],
    "obstacles": [{"type": "box", "center": [5, 5, 5], "size": [3, 2, 4]},
                  {"type": "sphere", "center": [6, 5, 5], "radius": 1.5},
                  {"type": "sphere", "center": [2, 8, 5], "radius": 1.0}]})


@pytest.mark.parametrize("world", ["2d-dense", "3d-moderate", BOXES], ids=["2d-dense", "3d-moderate", "boxes"])
@pytest.mark.parametrize("penalty", ["graded", "binary"])
@pytest.mark.parametrize("repair", [False, True])
def test_fused_objective_equals_reference(world, penalty, repair):
    fast = PointProblem(world, penalty=penalty)
    ref = PointProblem(world, penalty=penalty, backend="numpy")
    k = 7
    rng = np.random.default_rng(7)
    X = rng.uniform(np.tile(fast.lower, k) - 0.5, np.tile(fast.upper, k) + 0.5, size=(60, k * fast.dim))
    X[2, 3] = np.nan
    X1, X2 = X.copy(), X.copy()
    f1 = fast.population_objective(k, repair)(X1)
    f2 = ref.population_objective(k, repair)(X2)
    assert np.array_equal(np.isfinite(f1), np.isfinite(f2)) and not np.isfinite(f1[2])
    ok = np.isfinite(f2)
    np.testing.assert_allclose(f1[ok], f2[ok], rtol=1e-12)
    np.testing.assert_allclose(X1[ok], X2[ok], rtol=0, atol=1e-12)  # the repair edits the population in place
    if repair:
        assert not np.array_equal(X1[ok], X[ok])
    # the reference is the documented formula
    np.testing.assert_allclose(f2[ok], ref.fitness(ref.decode(X2, k))[ok], rtol=1e-12)


def test_every_invalid_path_costs_more_than_every_valid_one():
    p = PointProblem("2d-dense")
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 50, size=(400, 6))
    paths = p.decode(X, 3)
    f = p.fitness(paths)
    valid = np.array([bool(p.validate(q)) for q in paths])
    assert valid.any() and (~valid).any()
    assert f[~valid].min() > f[valid].max()
    np.testing.assert_allclose(f[valid], [p.length(q) for q in paths[valid]])


def test_problem_arguments_are_checked():
    with pytest.raises(InputError, match="penalty: must be one of graded, binary"):
        PointProblem("2d-dense", penalty="soft")
    with pytest.raises(InputError, match="beta: must be a finite number > 0"):
        PointProblem("2d-dense", beta=float("nan"))
    with pytest.raises(InputError, match="margin: only for arm worlds"):
        make_problem("2d-dense", margin=0.1)
    with pytest.raises(InputError, match="is an arm world"):
        PointProblem("arm-seed")


def test_validate_rejects_a_path_that_does_not_join_start_and_goal():
    # an OMPL planner once returned [goal, goal] (length 0) as an exact solution
    p = PointProblem("2d-sparse")
    assert not p.validate(np.stack([p.goal, p.goal]))
    assert "start" in p.validate(np.stack([p.goal, p.goal])).reason
    assert not p.validate(np.stack([p.start, p.start]))


def test_validate_repeats_are_answered_from_the_last_check():
    """The last verdict is reused only for the same numbers in the same shape (``PointProblem.validate``)."""
    p = PointProblem("2d-dense")
    free = np.array([p.start, p.goal])
    free = np.array([p.start, [0.0, 50.0], p.goal]) if not p.validate(free) else free
    hit = np.array([p.start, [9.0, 42.0], p.goal])  # through the centre of sphere 10
    first = p.validate(hit)
    assert not first and p.validate(hit.copy()) is first
    ok = p.validate(free)
    assert ok and p.validate(free.copy()) is ok
    moved = free.copy()
    moved[1] = [9.0, 42.0]
    assert not p.validate(moved) and not p.validate(hit)
