"""The fused AVOA / CC-AVOA loop gives the reference loop's numbers bit for bit."""
from __future__ import annotations

import time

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


def _nan_seeds(monkeypatch, replay: bool):
    """Coordinates clamped to a bound at 0 next to a guide at 0 make X3 divide 0 by 0 (S12). Runs
    seeds until one meets NaN moves; returns (guard calls, reference steps) of the fused runs."""
    from armplan.planners import _avoa_fused, avoa

    guards = {"n": 0}
    real = avoa.nan_guard

    def counted(*a):
        guards["n"] += 1
        return real(*a)

    seen = steps = 0
    for seed in range(12):
        with monkeypatch.context() as m:
            m.setattr(avoa, "nan_guard", counted)
            if replay:
                m.setattr(_avoa_fused, "_pcg64_address", lambda rng: (0, 0))
            a, st = _run("ccavoa", {"init": "chaotic"}, "2d-dense", seed, True, monkeypatch, iterations=200)
        b, _ = _run("ccavoa", {"init": "chaotic"}, "2d-dense", seed, False, monkeypatch, iterations=200)
        assert np.array_equal(a.history, b.history) and a.length == b.length
        steps += st
        seen = guards["n"]
        if seen:
            break
    assert seen, "no seed produced a NaN move; pick a world with a bound at 0"
    return seen, steps


def test_nan_guard_in_the_fused_loop(monkeypatch):
    """With numpy's PCG64 the fused loop applies the S12 guard itself (no reference step) and still
    matches the reference loop bit for bit."""
    guards, steps = _nan_seeds(monkeypatch, replay=False)
    assert guards and steps == 0


def test_nan_guard_replay_path(monkeypatch):
    """Without a readable PCG64 state the fused loop replays the block and hands the NaN iteration
    to the reference step: the same numbers."""
    guards, steps = _nan_seeds(monkeypatch, replay=True)
    assert steps == guards > 0


def test_pcg64_words_match_numpy_state():
    """The state words the compiled draws record are numpy's own ``bit_generator.state``."""
    from armplan.planners import _avoa_fused as F
    from armplan.planners import _avoa_kernels as K

    rng = np.random.default_rng(7)
    rng.standard_normal(1001)
    rng.integers(0, 2**32, dtype=np.uint32)  # has_uint32 = 1 and a buffered uinteger
    addr, inc = F._pcg64_address(rng)
    assert addr != 0 and inc == rng.bit_generator.state["state"]["inc"]
    w = np.empty(3, dtype=np.uint64)
    K.rng_words(np.uint64(addr), w)
    assert F._pcg64_state(w, inc) == rng.bit_generator.state
    before = rng.bit_generator.state
    x = rng.random(5)
    rng.bit_generator.state = F._pcg64_state(w, inc)
    assert rng.bit_generator.state == before and np.array_equal(rng.random(5), x)
    assert F._pcg64_address(np.random.Generator(np.random.Philox(1))) == (0, 0)


def test_short_blocks_after_nan():
    from armplan.planners._avoa_fused import BLOCK, _next_block

    assert _next_block(16, 0, True) == 2 and _next_block(16, 3, True) == 8 and _next_block(16, 15, True) == BLOCK
    assert _next_block(2, 2, False) == 4 and _next_block(BLOCK, BLOCK, False) == BLOCK


def test_budgets_keep_their_meaning():
    p = PointProblem("2d-dense")
    r = planners.get("ccavoa", max_evaluations=1000).solve(p, rng=0)
    assert r.evaluations <= 1000 and r.iterations == (1000 - 50) // 100
    # CPU time, not wall time: on a loaded machine the wall clock also counts the waits for a core (the deadline
    # is wall time, so the CPU spent before it can only be less); the chaotic init reaches the first block at once
    c = time.process_time()
    r = planners.get("ccavoa", iterations=10**6, init="chaotic").solve(p, rng=0, time_limit_s=1.0)
    assert time.process_time() - c < 1.0 + 1.0 and 0 < r.iterations < 10**6 and r.extras["stop"] == "time"


def test_inline_stream_is_numpys():
    """The inline PCG64 draws (uniforms, and normals through all three branches of the ziggurat: the
    base layers, the wedges and the tail) are numpy's ``random`` / ``standard_normal``, bit for bit."""
    import numba

    from armplan.planners import _avoa_fused as F
    from armplan.planners import _avoa_kernels as K

    @numba.njit
    def stream(rng, lo, hi, ilo, ihi, out, normal):
        for k in range(out.shape[0]):
            if normal:
                lo, hi, out[k] = K._normal(rng, True, lo, hi, ilo, ihi)
            else:
                lo, hi, out[k] = K._uniform(rng, True, lo, hi, ilo, ihi)
        return lo, hi

    for normal in (False, True):
        rng = np.random.default_rng(11)
        addr, inc = F._pcg64_address(rng)
        w = np.empty(3, dtype=np.uint64)
        K.rng_words(np.uint64(addr), w)
        out = np.empty(1_000_000)
        lo, hi = stream(rng, w[0], w[1], np.uint64(inc & (2**64 - 1)), np.uint64(inc >> 64), out, normal)
        ref = rng.standard_normal(len(out)) if normal else rng.random(len(out))
        assert np.array_equal(out, ref)
        if normal:  # the tail branch ran: some |x| beyond the base layer's edge
            assert (np.abs(ref) > K._ZR).sum() > 50
        assert F._pcg64_state(np.array([lo, hi, w[2]], dtype=np.uint64), inc) == rng.bit_generator.state


def test_generator_left_where_the_reference_leaves_it(monkeypatch):
    """A caller's Generator ends a fused run (inline draws, S12 guards) in the reference loop's state, so
    runs chained on one Generator stay reproducible."""
    gens = []
    for fused in (True, False):
        g = np.random.default_rng(24)  # seed 24 of 2d-dense meets NaN moves early
        with monkeypatch.context() as m:
            if not fused:
                m.setattr(AVOA, "_iterate", PopulationPlanner._iterate)
            r = planners.get("ccavoa", preset="paper", iterations=120).solve(PointProblem("2d-dense"), rng=g)
        gens.append((r.history, g.bit_generator.state, g.random(3)))
    assert np.array_equal(gens[0][0], gens[1][0])
    assert gens[0][1] == gens[1][1] and np.array_equal(gens[0][2], gens[1][2])
