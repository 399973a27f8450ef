"""The fused AVOA / CC-AVOA loop: blocks of iterations in two compiled calls, same numbers.

The reference loop (:meth:`armplan.planners.base.PopulationPlanner._iterate`) makes about twenty
Python-level calls per iteration (draws, Levy steps, moves, two fitness calls, mutation, selection,
archive, bookkeeping); at the paper's N = 50 their overhead was about half of a run's time. Here a
block of up to :data:`BLOCK` iterations costs two compiled calls and two numpy calls:

1. ``draw_block``: every random number of the block, in the documented draw order (the same stream
   as iteration-by-iteration drawing, since no draw depends on the population, except item 4);
2. numpy: the Levy powers ``|m|^(1/beta)`` and the Cauchy variates ``tan((xi - 1/2) pi)``, with the
   same numpy functions as the reference (numpy's SIMD ``power``/``tan`` differ from libm's by an
   ulp, so computing them in numba would change the trajectory), in place on the ``|m|`` and the
   angles ``(xi - 1/2) pi`` that ``draw_block`` already wrote (plain IEEE arithmetic, the same bits);
3. ``run_block``: moves, fitness (repair fused), mutation, greedy selection, guide archive and the
   best-so-far for each iteration of the block.

Draw item 4 (the S12 NaN guard) depends on the population, so a block stops at an iteration whose
move produced NaN. With numpy's PCG64 (``default_rng``), ``draw_block`` generates the stream inline
(the same numbers, faster) and records its state after each iteration's draws: the generator is set
to the state after that iteration's draws (through numpy's ``state`` setter), the guard draws as in
:meth:`AVOA.move`, the iteration finishes in one more compiled call, and the next block is drawn from
there; the draws of the block's later iterations are dropped, so after a NaN block the next one is
shorter (:func:`_next_block`). Session 8:
before, every NaN iteration replayed the block's draws and ran the reference :meth:`step` in Python,
about 0.5 ms each, and runs whose guide sits on a bound at 0 (every X3 move divides 0 by 0) took
4-6x as long as the others (seeds 24 and 27 of 2d-dense: 308 and 423 NaN iterations of 500). Any
other bit generator takes that old path. The result is the same as the reference loop's, bit for
bit (``tests/planners/test_avoa_fused.py``); with a wall-time budget the deadline is checked once per
block (at most :data:`BLOCK` iterations, about a millisecond).
"""
from __future__ import annotations

import time
from typing import Any, Callable

import numpy as np

from ..geometry.fast import lanes_workspace
from . import _avoa_kernels as _K

#: iterations per compiled call
BLOCK = 16


def _next_block(m: int, done: int, nan: bool) -> int:
    """The length of the block after one of ``m`` that stopped at a NaN move after ``done`` clean
    iterations (``nan``), or ran through: after a NaN the draws of the rest of the block are lost, so
    runs that meet NaN often draw short blocks; they grow back by doubling."""
    return max(1, min(BLOCK, 2 * (done + 1))) if nan else min(BLOCK, 2 * m)


def _pcg64_address(rng: np.random.Generator) -> tuple[int, int]:
    """``(state address, increment)`` of ``rng``'s PCG64 if its state can be read by
    :func:`armplan.planners._avoa_kernels.rng_words` (checked against numpy's ``state``), else ``(0, 0)``."""
    bg = rng.bit_generator
    if type(bg) is not np.random.PCG64 or int(np.__version__.split(".")[0]) not in (1, 2):
        return 0, 0  # the struct layout is numpy's (stable since 1.17); anything else takes the replay path
    st = bg.state
    addr = int(bg.ctypes.state_address)
    w = np.empty(3, dtype=np.uint64)
    _K.rng_words(np.uint64(addr), w)
    same = (int(w[0]) | int(w[1]) << 64) == st["state"]["state"] and (int(w[2]) & 0xFFFFFFFF) == st["has_uint32"] \
        and int(w[2]) >> 32 == st["uinteger"]
    return (addr, int(st["state"]["inc"])) if same else (0, 0)


def _pcg64_state(w: np.ndarray, inc: int) -> dict[str, Any]:
    """numpy's ``PCG64.state`` dict of the words :func:`~armplan.planners._avoa_kernels.rng_words` read."""
    return {"bit_generator": "PCG64", "state": {"state": int(w[0]) | int(w[1]) << 64, "inc": inc},
            "has_uint32": int(w[2]) & 0xFFFFFFFF, "uinteger": int(w[2]) >> 32}


def fused_iterate(planner: Any, state: Any, evaluate: Callable[[np.ndarray], np.ndarray], fargs: tuple,
                  t0: int, max_ev: int | None, deadline: float | None, best: dict[str, Any], count: list[int],
                  hist: list[float], cmode: int) -> str:
    """Iterations ``t0 .. T - 1`` of ``planner`` (an AVOA or CC-AVOA) on a fused point objective.

    Same contract as :meth:`~armplan.planners.base.PopulationPlanner._iterate`; ``fargs`` is the
    objective's ``fused_args`` (the raw-term kernel's arguments, and those of the problem's weighing,
    see :func:`armplan.planners._avoa_kernels._evaluate`), ``cmode`` 0 (no Cauchy), 1 (greedy) or 2 (always).
    """
    from .avoa import LEVY_BETA, MOVES, hunger_g, nan_guard, schedule_tau

    r = planner._run(state)
    rng = state.rng
    n, D = state.X.shape
    T = state.T
    cauchy = bool(r.cauchy)
    B = BLOCK
    Ub = np.empty((B, 2 + 5 * n))
    Fb = np.empty((B, n))
    Cb = np.empty((B, n), dtype=np.int64)
    Gp = np.empty((B * n, 2 * D))  # packed Levy normals (draw_block)
    Am = np.empty((B * n, D))  # their |m| (draw_block), and in place the powers |m|^(1/beta)
    XIb = np.empty((B, n, D)) if cauchy else np.empty((B, 1, 1))
    k4b = np.empty(B, dtype=np.int64)
    scratch_moves = np.zeros(len(MOVES), dtype=np.int64)
    Xn, Xm = np.empty((n, D)), np.empty((n, D))
    f, fm = np.empty(n), np.empty(n)
    L = np.empty((n, D))
    hb = np.empty(B)
    geo, wts = fargs
    # the kernel's outputs and its workspace, allocated once per run (geo: k, start, goal, sc, sr, ...)
    work = (np.empty(n), np.empty(n), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.bool_),
            *lanes_workspace(n, geo[0]))
    kept = np.zeros(1, dtype=np.int64)
    cnt = np.zeros(1, dtype=np.int64)
    best_f = np.empty(1)
    sigma = r.sigma if r.sigma is not None else np.zeros(D)
    amode = int(r.mode)
    per = planner.evals_per_iteration(n)
    data = state.data
    addr, inc = _pcg64_address(rng)
    uaddr = np.uint64(addr)
    inc2 = np.array([inc & 0xFFFFFFFFFFFFFFFF, inc >> 64], dtype=np.uint64)
    snaps = np.zeros((B, 3), dtype=np.uint64)
    fin = np.zeros(3, dtype=np.uint64)
    t = t0
    bsize = B
    while t < T:
        m = min(bsize, T - t)
        if max_ev is not None:
            m = min(m, (max_ev - count[0]) // per)
            if m <= 0:
                return "evaluations"
        if deadline is not None and time.perf_counter() >= deadline:
            return "time"
        # the kernels edit these in place: make sure each is an own, contiguous float array
        X = state.X = np.ascontiguousarray(state.X, dtype=float)
        fit = state.fit = np.array(state.fit, dtype=float)
        b1 = data["best1_x"] = np.array(data["best1_x"], dtype=float)
        b2 = data["best2_x"] = np.array(data["best2_x"], dtype=float)
        bf = np.array([data["best1_f"], data["best2_f"]], dtype=float)
        best_x = np.array(best["x"], dtype=float)
        best_f[0] = best["f"]
        cnt[0] = count[0]
        tau, g = r.tau[t:t + m], r.g[t:t + m]
        if len(tau) < m:  # past the precomputed schedule (avoa.SCHEDULE_CAP)
            tau = schedule_tau(t, t + m, T, planner.params["t_index"] == "one_based")
            g = np.asarray(hunger_g(tau, float(planner.params["w"])), dtype=float)
        snap = None if addr else rng.bit_generator.state
        rows = _K.draw_block(rng, m, tau, g, r.hunger_paper, r.p1, r.pa, r.pb, cauchy, Ub, Fb, Cb,
                             scratch_moves, Gp, Am, XIb, k4b, uaddr, inc2, snaps, fin)
        if addr:  # the block's draws were generated inline: advance the generator past them
            rng.bit_generator.state = _pcg64_state(fin, inc)
        # numpy's power and tan (SVML: libm's differ in the last bits), in place over contiguous rows:
        # the same functions on the same numbers as levy_steps and cauchy_variates
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            Pw = np.power(Am[:rows], 1.0 / LEVY_BETA, out=Am[:rows])
        Cc = np.tan(XIb[:m], out=XIb[:m]) if cauchy else XIb[:m]
        args = (r.levy_c, b1, b2, bf, r.lb, r.ub, r.l1, r.eps, sigma, cmode, amode, best_x, best_f, cnt)
        done = _K.run_block(m, X, fit, Xn, f, Xm, fm, Ub, Fb, Cb, Gp, Pw, Cc, k4b, *args, hb, kept, L, geo, wts,
                            work, False)
        nan = done < m
        if nan and addr:  # iteration t + done moved to NaN: the S12 guard from the state after its draws
            rng.bit_generator.state = _pcg64_state(snaps[done], inc)
            data["nan_repairs"] += nan_guard(Xn, rng, r.lb, r.ub)
            o = int(k4b[:done].sum())
            _K.run_block(1, X, fit, Xn, f, Xm, fm, Ub[done:], Fb[done:], Cb[done:], Gp[o:], Pw[o:], Cc[done:],
                         k4b[done:], *args, hb[done:], kept, L, geo, wts, work, True)
            done += 1
        bsize = _next_block(m, done, nan)
        # hand the state back in the reference loop's form
        data["best1_f"], data["best2_f"] = float(bf[0]), float(bf[1])
        data["moves"] += np.bincount(Cb[:done].ravel(), minlength=len(MOVES))
        if "cauchy_kept" in data:
            data["cauchy_kept"] += int(kept[0])
            kept[0] = 0
        if done and best_f[0] < best["f"]:
            best["f"], best["x"] = float(best_f[0]), best_x.copy()
        count[0] = int(cnt[0])
        hist.extend(hb[:done].tolist())
        t += done
        if nan and not addr:  # iteration t's move produced NaN: replay the stream, run it by the reference step
            rng.bit_generator.state = snap
            if done:
                _K.draw_block(rng, done, tau[:done], g[:done], r.hunger_paper, r.p1, r.pa, r.pb,
                              cauchy, Ub, Fb, Cb, scratch_moves, Gp, Am, XIb, k4b, uaddr, inc2, snaps, fin)
            state.t = t
            planner.step(state, evaluate)
            hist.append(best["f"])
            t += 1
    return "iterations"
