"""A planner that misbehaves on purpose, for the campaign robustness tests (importable by workers)."""
from __future__ import annotations

import os
import signal
from typing import Any, ClassVar

import numpy as np

from armplan.planners.base import Outcome, Planner, register, registry
from armplan.result import Status


class FaultyPlanner(Planner):
    """Straight line start -> goal, except at ``bad_seed``: ``mode`` "raise" raises ZeroDivisionError,
    "die" kills its own process (a worker crash), "ok" behaves."""

    name: ClassVar[str] = "test-faulty"
    description: ClassVar[str] = "test only"
    defaults: ClassVar[dict[str, Any]] = {"mode": "raise", "bad_seed": 1, "time_limit_s": None}

    def _plan(self, problem, rng, deadline):
        seed = int(rng.bit_generator.seed_seq.entropy)
        if seed == self.params["bad_seed"]:
            if self.params["mode"] == "raise":
                return 1 / 0
            if self.params["mode"] == "die":
                os.kill(os.getpid(), signal.SIGKILL)
        mid = (np.asarray(problem.start) + np.asarray(problem.goal)) / 2
        return Outcome(np.stack([problem.start, mid, problem.goal]), Status.EXACT, iterations=1, evaluations=1)


if "test-faulty" not in registry:
    register(FaultyPlanner)
