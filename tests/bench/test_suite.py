"""The generalisation suite: deterministic worlds of the documented kinds and sizes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from armplan import make_problem
from armplan.bench import suite


def _seeds(test_size):
    return range(2) if test_size == "small" else range(20)


def test_same_seed_same_world_other_seed_other_world():
    a, b = suite.world_dict("dense", 2, 3)[0], suite.world_dict("dense", 2, 3)[0]
    assert a == b
    assert suite.world_dict("dense", 2, 4)[0] != a
    assert suite.make_case("maze", 3, 1).name == f"suite{suite.VERSION}-maze-3d-1"


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kind", suite.KINDS)
def test_kinds(kind, dim, test_size):
    for seed in _seeds(test_size):
        c = suite.make_case(kind, dim, seed)
        w = c.world
        assert w.dim == dim and 10 <= len(w.obstacles) <= 300, (c.name, len(w.obstacles))
        prob = make_problem(w)
        assert prob.points_free(np.stack([w.start, w.goal])).all()
        assert np.linalg.norm(w.goal - w.start) > 0
        if dim == 2:
            L = suite.reference(c)
            if kind == "nopath":
                assert L == math.inf
            elif kind == "maze":  # a perfect maze connects every pair of cells
                assert math.isfinite(L) and L >= np.linalg.norm(w.goal - w.start)
        if kind == "nopath":
            assert c.has_path is False and suite.reference(c) == math.inf


def test_start_and_goal_are_not_only_at_corners():
    pts = np.array([p for c in suite.cases(range(5), dims=(2,), kinds=("random", "dense"))
                    for p in (c.world.start, c.world.goal)])
    corner = np.min([np.linalg.norm(pts - q, axis=1) for q in ([0, 0], [50, 0], [0, 50], [50, 50])], axis=0)
    assert np.median(corner) > 10


def test_dense_counts_span_the_range():
    n = [len(c.world.obstacles) for c in suite.cases(range(8), dims=(2,), kinds=("dense",))]
    assert min(n) >= 100 and max(n) <= 300 and max(n) - min(n) > 50


def test_seed_ranges_do_not_overlap():
    assert not set(suite.TUNE_SEEDS) & set(suite.REPORT_SEEDS)
