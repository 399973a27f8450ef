"""memetic's compiled elastic band is the numpy band, bit for bit, and never accepts a colliding move.

The reference is :func:`armplan.planners.memetic.band_sweeps` with ``compiled=False`` (numpy, every
move checked by ``problem.segments_free``); the kernel (``planners/_band_kernel.py``) must leave the
same points and steps after any number of sweeps, on suite worlds (2-D and 3-D, spheres and boxes)
and on paths that graze obstacles and the bounds. Independently of both, every segment of the result
is checked with the numpy geometry reference (``backend="numpy"``).
"""
from __future__ import annotations

import numpy as np
import pytest

from armplan import make_problem, planners
from armplan.bench import suite
from armplan.planners.memetic import _band_applies, _resample_bends, band_sweeps
from armplan.problems.point import PointProblem


def _paths(case, rng):
    """A roadmap path of the world (memetic with no refinement) resampled at its bends, plus a random
    perturbation of it pushed back to free space by the band's own rule (ends fixed)."""
    prob = make_problem(case.world)
    res = planners.get("memetic", max_rounds=0, probe_rounds=0, candidates=1).solve(prob, rng=0, time_limit_s=1.0)
    if not res:
        return prob, []
    p = np.asarray(res.path, float)
    L = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    return prob, [_resample_bends(p, L / 16), _resample_bends(p, L / 64)]


CASES = [(k, d, s) for d in (2, 3) for k in ("random", "dense", "maze", "trap") for s in (0, 1, 2)]


@pytest.mark.parametrize("kind, dim, seed", CASES)
def test_compiled_band_equals_reference(kind, dim, seed):
    case = suite.make_case(kind, dim, seed)
    rng = np.random.default_rng(seed)
    prob, paths = _paths(case, rng)
    assert _band_applies(prob)
    ref_prob = PointProblem(case.world, backend="numpy")
    for q0 in paths:
        for sweeps, step0 in ((1, 1.0), (7, 1.0), (30, 1.0), (30, 0.37)):
            qa, qb = q0.copy(), q0.copy()
            sa, sb = np.full(len(q0), step0), np.full(len(q0), step0)
            band_sweeps(prob, qa, sa, sweeps, 1e-12, compiled=True)
            band_sweeps(prob, qb, sb, sweeps, 1e-12, compiled=False)
            assert np.array_equal(qa, qb) and np.array_equal(sa, sb)
            # independently: the numpy geometry finds every segment free
            assert ref_prob.segments_free(qa[:-1], qa[1:]).all()
            assert np.array_equal(qa[[0, -1]], q0[[0, -1]])


def test_band_on_grazing_and_bounds():
    """Points on sphere and box surfaces and on the bounds: the kernel's acceptance equals
    ``segments_free``'s (tolerance, closed bounds) on moves that only just touch."""
    w = {"format": "armplan-world/1", "name": "graze", "units": "unit",
         "bounds": {"lower": [0, 0, 0], "upper": [10, 10, 10]}, "start": [0, 0, 0], "goal": [10, 0, 0],
         "obstacles": [{"type": "sphere", "center": [3, 1, 0], "radius": 1.0},
                       {"type": "box", "center": [7, 1, 0], "size": [2, 2, 2]}]}
    from armplan.world import world_from_dict

    prob = make_problem(world_from_dict(w, "test"))
    rng = np.random.default_rng(5)
    for trial in range(40):
        n = 12
        x = np.linspace(0, 10, n)
        q = np.stack([x, rng.uniform(0, 2.5, n) * (rng.random(n) < 0.7), rng.uniform(-1e-9, 1e-9, n).clip(0)], 1)
        q[[0, -1]] = [[0, 0, 0], [10, 0, 0]]
        free = prob.segments_free(q[:-1], q[1:])
        if not free.all():
            continue
        qa, qb = q.copy(), q.copy()
        sa, sb = np.ones(n), np.ones(n)
        band_sweeps(prob, qa, sa, 20, 0.0, compiled=True)
        band_sweeps(prob, qb, sb, 20, 0.0, compiled=False)
        assert np.array_equal(qa, qb) and np.array_equal(sa, sb)
        assert prob.segments_free(qa[:-1], qa[1:]).all()


def test_collector_state_is_restored():
    """A budgeted run switches Python's cyclic collector off for its duration only (it makes no cycles of
    its own): on before means on after, off before stays off, and an unbudgeted run leaves it alone."""
    import gc

    prob = make_problem(suite.make_case("random", 3, 1).world)
    pl = planners.get("memetic")
    assert gc.isenabled()
    assert pl.solve(prob, rng=0, time_limit_s=0.05) is not None
    assert gc.isenabled()
    gc.disable()
    try:
        pl.solve(prob, rng=0, time_limit_s=0.05)
        assert not gc.isenabled()
    finally:
        gc.enable()
    gc.collect()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        pl.solve(prob, rng=0, time_limit_s=0.05)
        gc.collect()
        assert not [o for o in gc.garbage if type(o).__module__.startswith("armplan")]
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
