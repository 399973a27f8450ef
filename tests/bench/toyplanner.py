"""A tiny seeded planner for the bench tests (importable by worker processes via PYTHONPATH)."""
from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from armplan.planners.base import Outcome, Planner, register, registry
from armplan.result import Status


class ToyPlanner(Planner):
    """Random one-via-point search: start -> p -> goal for random p until the path is free."""

    name: ClassVar[str] = "test-toy"
    description: ClassVar[str] = "test only"
    defaults: ClassVar[dict[str, Any]] = {"tries": 200, "sleep_s": 0.0, "time_limit_s": None}

    def _plan(self, problem, rng, deadline):
        if self.params["sleep_s"]:
            time.sleep(self.params["sleep_s"])  # makes a campaign slow enough to be killed mid-way
        lo, hi = problem.lower, problem.upper
        for i in range(self.params["tries"]):
            p = lo + rng.random(problem.dim) * (hi - lo)
            path = np.stack([problem.start, p, problem.goal])
            if problem.segments_free(path[:-1], path[1:]).all():
                return Outcome(path, Status.EXACT, iterations=i + 1, evaluations=i + 1,
                               history=np.linspace(100.0, 80.0, 5) + rng.random())
        return Outcome(None, Status.NO_SOLUTION, iterations=self.params["tries"])


if "test-toy" not in registry:
    register(ToyPlanner)
