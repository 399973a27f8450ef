"""The fused AVOA / CC-AVOA loop gives the reference loop's numbers bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from armplan import planners
from armplan.planners.avoa import AVOA
from armplan.planners.base import PopulationPlanner
from armplan.problems.point import PointProblem

CONFIGS = [("ccavoa", {}), ("ccavoa", {"init": "chaotic"}), ("ccavoa", {"cauchy_mode": "always"}),
           ("ccavoa", {"cauchy": False}),
           ("avoa", {}), ("avoa", {"preset": "mealpy", "repair": False}),
           ("avoa", {"best_update": "top2_elitist"}), ("ccavoa", {"penalty_free": True})]


def _run(name, cfg, world, seed, fused, monkeypatch, **extra):
    cfg = {k: v for k, v in cfg.items() if k != "penalty_free"}
    calls = {"step": 0}
    with monkeypatch.context() as m:
        if not fused:
            m.setattr(AVOA, "_iterate", PopulationPlanner._iterate)
        pl = planners.get(name, **{"iterations": 60, **cfg, **extra})
        step = type(pl).step

        def counted(self, state, evaluate):
            calls["step"] += 1
            return step(self, state, evaluate)

        m.setattr(type(pl), "step", counted)
        # patching step disables the fused path (a changed step): re-enable it for the count
        m.setattr(type(pl), "_fused_mode", lambda self: None if not fused else _mode(self))
        res = pl.solve(PointProblem(world), rng=seed)
    return res, calls["step"]


def _mode(pl):
    if pl.name == "avoa" or not pl.params["cauchy"]:
        return 0
    return 1 if pl.params["cauchy_mode"] == "greedy" else 2


@pytest.mark.parametrize("name,cfg", CONFIGS)
@pytest.mark.parametrize("world", ["2d-dense", "3d-moderate"])
def test_fused_equals_reference(name, cfg, world, monkeypatch):
    for seed in range(2):
        a, steps = _run(name, cfg, world, seed, True, monkeypatch)
        b, ref_steps = _run(name, cfg, world, seed, False, monkeypatch)
        assert ref_steps == 60 and steps < 60  # the fused loop ran (steps only for the S12 NaN guard)
        assert (a.success, a.iterations, a.evaluations) == (b.success, b.iterations, b.evaluations)
        assert np.array_equal(a.history, b.history)
        assert a.length == b.length and a.extras["best_fitness"] == b.extras["best_fitness"]


def test_nan_guard_falls_back_to_the_reference_step(monkeypatch):
    """Coordinates clamped to a bound at 0 next to a guide at 0 make X3 divide 0 by 0 (S12): the
    fused loop hands that iteration to the reference step and still matches it."""
    seen = 0
    for seed in range(12):
        a, steps = _run("ccavoa", {"init": "chaotic"}, "2d-dense", seed, True, monkeypatch, iterations=200)
        b, _ = _run("ccavoa", {"init": "chaotic"}, "2d-dense", seed, False, monkeypatch, iterations=200)
        assert np.array_equal(a.history, b.history) and a.length == b.length
        seen += steps
        if seen:
            break
    assert seen, "no seed produced a NaN move; pick a world with a bound at 0"


def test_budgets_keep_their_meaning():
    p = PointProblem("2d-dense")
    r = planners.get("ccavoa", max_evaluations=1000).solve(p, rng=0)
    assert r.evaluations <= 1000 and r.iterations == (1000 - 50) // 100
    r = planners.get("ccavoa", iterations=10**6).solve(p, rng=0, time_limit_s=0.2)
    assert r.time_s < 1.5 and 0 < r.iterations < 10**6
