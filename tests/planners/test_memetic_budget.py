"""memetic keeps its budget (issue 11: never past 1.5x) on big worlds with a deliberately tiny budget.

The clock is virtual: ``time.perf_counter`` is replaced by a counter that advances only with counted
work (segment and point tests times the obstacles they meet, exact-graph candidates, path checks),
so the test is deterministic and independent of the machine's load. What it checks is the planner's
rule, "bounded work between two deadline checks, and none started after the deadline": a phase that
ran a long loop without looking at the clock would show up as a run far past its virtual budget.
(A wall-time check on a no-path world is in ``test_conformance.py``.)
"""
from __future__ import annotations

import time

import numpy as np
import pytest

import armplan.optimum as optimum
from armplan import make_problem, planners
from armplan.bench import suite
from armplan.planners import _band_kernel, memetic
from armplan.world import world_from_dict

#: virtual seconds per segment- (or point-) obstacle test: about what the compiled tests cost
PAIR_S = 2e-9
#: virtual seconds per exact-graph candidate segment (a grid walk, about 0.1 us on a quiet core)
CAND_S = 1e-7


class VirtualClock:
    """A ``perf_counter`` stand-in: ``t`` advances only through :meth:`spend`; the largest amount of
    work spent between two reads is kept (the "bounded work between checks" of the planner)."""

    def __init__(self) -> None:
        self.t = 1000.0
        self.since_read = 0.0
        self.max_gap = 0.0

    def __call__(self) -> float:
        self.max_gap = max(self.max_gap, self.since_read)
        self.since_read = 0.0
        return self.t

    def spend(self, s: float) -> None:
        self.t += s
        self.since_read += s


def _big_world(dim: int, n: int, seed: int, sealed: bool = False):
    """``n`` clutter obstacles in the suite's 50-wide box; ``sealed``: the goal inside a closed shell
    (no path exists)."""
    rng = np.random.default_rng(seed)
    obs = suite._clutter(rng, dim, n, (0.2, 0.9), (0.3, 1.6))
    if sealed:
        c = np.full(dim, 40.0)
        shell = suite._cup(c, 3.0, 1.0, 0, 1, dim, closed=True)
        obs = [o for o in obs if np.max(np.abs(np.asarray(o["center"]) - c)) > 6.0] + shell
        s = suite._free_point(rng, dim, obs, (np.full(dim, 2.0), np.full(dim, 12.0)))
        g = c.copy()
    else:
        s, g = suite._endpoints(rng, dim, obs)
    d = {"format": "armplan-world/1", "name": f"big-{dim}d-{n}", "units": "unit",
         "bounds": {"lower": [0.0] * dim, "upper": [50.0] * dim},
         "start": [float(x) for x in s], "goal": [float(x) for x in g], "obstacles": obs}
    return world_from_dict(d, "test")


def _instrument(monkeypatch, clock: VirtualClock, problem) -> None:
    n = max(1, len(problem.obstacles))
    # the compiled elastic band tests segments without segments_free: it stays on (it would be off for
    # a problem whose segments_free is replaced) and its sweeps are counted as the tests they make
    compiled = memetic._band_applies(problem)
    assert compiled
    monkeypatch.setattr(memetic, "_band_applies", lambda p: compiled)
    sweeps = _band_kernel.band_sweeps_compiled

    def band(q, *args):
        done, stopped = sweeps(q, *args)
        clock.spend(PAIR_S * 2 * max(0, len(q) - 2) * done * n)
        return done, stopped

    monkeypatch.setattr(_band_kernel, "band_sweeps_compiled", band)
    seg, pts, val = problem.segments_free, problem.points_free, problem.validate

    def segments_free(a, b):
        clock.spend(PAIR_S * len(a) * n)
        return seg(a, b)

    def points_free(p):
        clock.spend(PAIR_S * len(p) * n)
        return pts(p)

    def validate(path):
        clock.spend(PAIR_S * len(path) * n)
        return val(path)

    monkeypatch.setattr(problem, "segments_free", segments_free)
    monkeypatch.setattr(problem, "points_free", points_free)
    monkeypatch.setattr(problem, "validate", validate)

    def counted(fn, work):
        def wrapper(*args):
            clock.spend(work(*args))
            return fn(*args)
        return wrapper

    no = lambda C, R, blo, bhi: len(R) + len(blo)  # noqa: E731
    monkeypatch.setattr(optimum, "_points_free", counted(
        optimum._points_free, lambda p, own, C, R, blo, bhi, *r: PAIR_S * len(p) * no(C, R, blo, bhi)))
    monkeypatch.setattr(optimum, "_segments_clear_grid", counted(
        optimum._segments_clear_grid, lambda a, *r: CAND_S * len(a)))
    monkeypatch.setattr(optimum, "_point_edges", counted(
        optimum._point_edges, lambda P, *r: CAND_S * (r[-1] - r[-2]) * len(P)))
    monkeypatch.setattr(optimum, "_tangent_edges", counted(
        optimum._tangent_edges, lambda P, Q, cand, *r: CAND_S * 2 * (r[-1] - r[-2]) * len(cand)))
    monkeypatch.setattr(optimum, "_bitangent_edges", counted(
        optimum._bitangent_edges, lambda cand, *r: CAND_S * 4 * (r[-1] - r[-2]) * len(cand)))


@pytest.mark.parametrize("dim, n, sealed", [(2, 3000, False), (2, 3000, True), (3, 3000, False), (3, 3000, True)])
@pytest.mark.parametrize("budget", [0.002, 0.02, 0.1])
def test_tiny_budget_on_big_worlds_is_kept(monkeypatch, dim, n, sealed, budget):
    w = _big_world(dim, n, seed=7 + dim, sealed=sealed)
    pl = planners.get("memetic")
    problem = make_problem(w)
    pl.solve(problem, rng=0, time_limit_s=1e-3)  # compile everything with the real clock
    problem = make_problem(w)
    clock = VirtualClock()
    _instrument(monkeypatch, clock, problem)
    monkeypatch.setattr(time, "perf_counter", clock)
    t0 = clock.t
    res = pl.solve(problem, rng=0, time_limit_s=budget)
    used = clock.t - t0
    assert used <= 1.5 * budget, (f"{res.status}: {used / budget:.2f}x the budget; largest work between two "
                                  f"clock reads {clock.max_gap * 1e3:.2f} ms (virtual)")
    assert clock.max_gap <= 0.25 * max(budget, 0.02)
    if sealed:
        assert not res and res.path is None


def test_exact_graph_deadline_is_kept(monkeypatch):
    """The whole exact graph of a big 2-D world, given a deadline it cannot meet, stops within a
    bounded amount of work after it (virtual clock as above)."""
    w = _big_world(2, 1500, seed=3)
    optimum.shortest_polyline(suite.make_case("dense", 2, 0).world)  # compiled
    clock = VirtualClock()
    _instrument(monkeypatch, clock, make_problem(w))
    monkeypatch.setattr(time, "perf_counter", clock)
    for budget in (0.001, 0.01, 0.05):
        t0 = clock.t
        with pytest.raises(optimum.GraphTimeout):
            optimum.shortest_polyline(w, deadline=t0 + budget)
        assert clock.t - t0 <= budget + 0.005
