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
move produced NaN; the generator is reset to its state before the block, advanced past the finished
iterations, and that iteration runs through the reference :meth:`step`. The result is the same as
the reference loop's, bit for bit (``tests/planners/test_avoa_fused.py``); with a wall-time budget
the deadline is checked once per block (at most :data:`BLOCK` iterations, about a millisecond).
"""
from __future__ import annotations

import time
from typing import Any, Callable

import numpy as np

from ..geometry.fast import lanes_workspace
from . import _avoa_kernels as _K

#: iterations per compiled call
BLOCK = 16


def fused_iterate(planner: Any, state: Any, evaluate: Callable[[np.ndarray], np.ndarray], fargs: tuple,
                  t0: int, max_ev: int | None, deadline: float | None, best: dict[str, Any], count: list[int],
                  hist: list[float], cmode: int) -> str:
    """Iterations ``t0 .. T - 1`` of ``planner`` (an AVOA or CC-AVOA) on a fused point objective.

    Same contract as :meth:`~armplan.planners.base.PopulationPlanner._iterate`; ``fargs`` is the
    objective's ``fused_args`` (the raw-term kernel's arguments, and those of the problem's weighing,
    see :func:`armplan.planners._avoa_kernels._evaluate`), ``cmode`` 0 (no Cauchy), 1 (greedy) or 2 (always).
    """
    from .avoa import LEVY_BETA, MOVES, hunger_g, schedule_tau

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
    t = t0
    while t < T:
        m = min(B, T - t)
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
        snap = rng.bit_generator.state
        rows = _K.draw_block(rng, m, tau, g, r.hunger_paper, r.p1, r.pa, r.pb, cauchy, Ub, Fb, Cb,
                             scratch_moves, Gp, Am, XIb, k4b)
        # numpy's power and tan (SVML: libm's differ in the last bits), in place over contiguous rows:
        # the same functions on the same numbers as levy_steps and cauchy_variates
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            Pw = np.power(Am[:rows], 1.0 / LEVY_BETA, out=Am[:rows])
        Cc = np.tan(XIb[:m], out=XIb[:m]) if cauchy else XIb[:m]
        done = _K.run_block(m, X, fit, Xn, f, Xm, fm, Ub, Fb, Cb, Gp, Pw, Cc, k4b, r.levy_c, b1, b2, bf, r.lb, r.ub,
                            r.l1, r.eps, sigma, cmode, amode, best_x, best_f, cnt, hb, kept, L, geo, wts, work)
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
        if done < m:  # iteration t's move produced NaN: replay the stream, run it by the reference step
            rng.bit_generator.state = snap
            if done:
                _K.draw_block(rng, done, tau[:done], g[:done], r.hunger_paper, r.p1, r.pa, r.pb,
                              cauchy, Ub, Fb, Cb, scratch_moves, Gp, Am, XIb, k4b)
            state.t = t
            planner.step(state, evaluate)
            hist.append(best["f"])
            t += 1
    return "iterations"
