"""Shared test configuration: hypothesis profiles, the test-size knob, a geometry-free problem.

``ARMPLAN_TEST_SIZE`` = ``small`` (default, CI) or ``large`` (long randomised runs) sets the
hypothesis example count and the ``test_size`` fixture. ``HYPOTHESIS_PROFILE`` picks the profile
(default ``ci``: no deadline, derandomised, so CI runs are reproducible).
"""
from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import settings

SIZES = {"small": 25, "large": 500}


def _size() -> str:
    s = os.environ.get("ARMPLAN_TEST_SIZE", "small").strip().lower() or "small"
    if s not in SIZES:
        raise pytest.UsageError(f"ARMPLAN_TEST_SIZE: must be one of {', '.join(SIZES)}, got '{s}'")
    return s


settings.register_profile("ci", deadline=None, derandomize=True, max_examples=SIZES[_size()])
settings.register_profile("dev", deadline=None, max_examples=SIZES[_size()])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="session")
def test_size() -> str:
    """``"small"`` (default) or ``"large"``, from ``ARMPLAN_TEST_SIZE``."""
    return _size()


# ------------------------------------------------------------------------------------------------
# a tiny exact problem that needs no armplan.geometry: spheres only, plain numpy, any dimension


def _make_sphere_problem_class() -> type:
    from armplan.geometry.obstacles import Obstacles
    from armplan.problem import PathCosts, Problem, Validation
    from armplan.world import World

    class SphereProblem(Problem):
        """A point in a box among spheres (touching allowed), exact, for planner unit tests."""

        def __init__(self, lower, upper, start, goal, centers=(), radii=(), **kw) -> None:
            lower = np.asarray(lower, dtype=float)
            d = len(lower)
            z = np.zeros((0, d))
            obs = Obstacles(d, np.asarray(centers, dtype=float).reshape(-1, d), np.asarray(radii, dtype=float),
                            z, z)
            w = World(name="fake", description="spheres only", dim=d, units="unit", scale=1.0,
                      lower=lower, upper=np.asarray(upper, dtype=float), start=np.asarray(start, dtype=float),
                      goal=np.asarray(goal, dtype=float), obstacles=obs)
            super().__init__(w, **kw)
            self.c = obs.sphere_centers
            self.r = obs.sphere_radii
            self.segment_queries = 0

        def _inb(self, p: np.ndarray) -> np.ndarray:
            return np.all((p >= self.lower) & (p <= self.upper), axis=-1)

        def points_free(self, p):
            p = np.asarray(p, dtype=float)
            d2 = ((p[:, None, :] - self.c[None]) ** 2).sum(-1)
            return self._inb(p) & np.all(d2 >= self.r ** 2, axis=1)

        def segments_free(self, a, b):
            a = np.asarray(a, dtype=float)
            b = np.asarray(b, dtype=float)
            self.segment_queries += len(a)
            ab = b - a
            L2 = (ab * ab).sum(-1)
            ac = self.c[None] - a[:, None, :]
            t = np.clip((ac * ab[:, None, :]).sum(-1) / np.where(L2 > 0, L2, 1.0)[:, None], 0.0, 1.0)
            q = a[:, None, :] + t[..., None] * ab[:, None, :]
            d2 = ((q - self.c[None]) ** 2).sum(-1)
            # the box is convex: a segment is inside iff its ends are
            return self._inb(a) & self._inb(b) & np.all(d2 >= self.r ** 2, axis=1)

        def validate(self, path):
            path = np.asarray(path, dtype=float)
            if path.ndim != 2 or len(path) < 2:
                return Validation(False, "path must have at least 2 points")
            ok = self.segments_free(path[:-1], path[1:])
            if not ok.all():
                i = int(np.argmin(ok))
                return Validation(False, f"segment {i} collides or leaves the bounds", i)
            return Validation(True)

        def path_costs(self, paths):
            paths = np.asarray(paths, dtype=float)
            length = np.linalg.norm(np.diff(paths, axis=1), axis=-1).sum(-1)
            P, M, d = paths.shape
            ok = self.segments_free(paths[:, :-1].reshape(-1, d), paths[:, 1:].reshape(-1, d)).reshape(P, M - 1)
            bad = ~ok.all(axis=1)
            return PathCosts(length, (~ok).sum(1).astype(float), bad)

    return SphereProblem


@pytest.fixture(scope="session")
def sphere_problem() -> type:
    """The class ``SphereProblem(lower, upper, start, goal, centers, radii)``: exact, numpy only."""
    return _make_sphere_problem_class()
