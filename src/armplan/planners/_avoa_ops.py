"""The AVOA / CC-AVOA operators behind one dispatch (the convention of :mod:`armplan.backend`).

:class:`Ops` lists every operator the two planners call; :func:`implementation` returns the numpy
reference (the vectorised functions of :mod:`armplan.planners.avoa` and :mod:`armplan.planners.ccavoa`)
or the numba implementation (Python wrappers here around the compiled loops of
:mod:`armplan.planners._avoa_kernels`), **with the same signatures** (``tests/test_backends.py``
checks it). The planners call ``ops.<name>`` and never branch on the backend.

The numba implementation falls back to the reference where its kernels do not apply: an rng that
is not a ``numpy.random.Generator`` (the compiled draws need its bit generator), a population array
it may not edit in place, and an objective the fused loop does not know (:func:`iterate`).
"""
from __future__ import annotations

from typing import Any, Callable, NamedTuple

import numpy as np

from ..backend import resolve


class Ops(NamedTuple):
    """One implementation of the AVOA / CC-AVOA operators (see the reference functions' docstrings)."""

    #: ``(rng, n, d, tau, g, hunger_paper, p1, pa, pb, cauchy) -> Draws``: draw items 1-3
    draw: Callable[..., Any]
    #: ``(X, F, code, U, L, b1, b2, lb, ub, l1, eps) -> (Xn, n_nan)``: S4-S9
    apply_moves: Callable[..., Any]
    #: ``(X, f, best1, best2, mode) -> (best1, best2)``: S2, each best an ``(x, f)`` pair
    archive_update: Callable[..., Any]
    #: ``(X, C, sigma, lb, ub) -> Xm``: the clamped Cauchy mutant
    cauchy_mutant: Callable[..., Any]
    #: ``(Xn, f, Xm, fm) -> (X, f, kept)``: greedy selection (may edit ``Xn`` in place)
    greedy_select: Callable[..., Any]
    #: ``(planner, state, evaluate, objective, t0, max_ev, deadline, best, count, hist) -> str``: the loop
    iterate: Callable[..., Any]


def _reference_iterate(planner: Any, state: Any, evaluate: Callable[[np.ndarray], np.ndarray], objective: Any,
                       t0: int, max_ev: int | None, deadline: float | None, best: dict[str, Any],
                       count: list[int], hist: list[float]) -> str:
    """The base loop, one :meth:`step` per iteration."""
    from .base import PopulationPlanner

    return PopulationPlanner._iterate(planner, state, evaluate, objective, t0, max_ev, deadline, best, count, hist)


_CACHE: dict[str, Ops] = {}


def implementation(backend: str = "auto", field: str = "backend") -> Ops:
    """The operators that ``backend`` selects (resolved by :func:`armplan.backend.resolve`)."""
    kind = resolve(backend, field)
    ops = _CACHE.get(kind)
    if ops is None:
        ops = _CACHE[kind] = _numpy_ops() if kind == "numpy" else _numba_ops()
    return ops


def _numpy_ops() -> Ops:
    from . import avoa as A
    from . import ccavoa as C

    return Ops(draw=A.draw, apply_moves=A.apply_moves, archive_update=A.archive_update,
               cauchy_mutant=C.cauchy_mutant, greedy_select=C.greedy_select, iterate=_reference_iterate)


def _numba_ops() -> Ops:
    from . import _avoa_kernels as K
    from . import avoa as A
    from . import ccavoa as C

    def _c(a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a, dtype=float)

    def draw(rng: np.random.Generator, n: int, d: int, tau: float, g: float, hunger_paper: bool, p1: float,
             pa: float, pb: float, cauchy: bool = False) -> A.Draws:
        if type(rng) is not np.random.Generator:  # the compiled draws need a real Generator
            return A.draw(rng, n, d, tau, g, hunger_paper, p1, pa, pb, cauchy)
        u = np.empty(2 + A.N_UNIFORM * n)
        F, code = np.empty(n), np.empty(n, dtype=np.int64)
        G = np.empty((n, 2 * d))
        xi = np.empty((n, d) if cauchy else (0, 0))
        k4 = K.draw_iteration(rng, u, tau, g, hunger_paper, p1, pa, pb, cauchy, F, code,
                              np.zeros(len(A.MOVES), dtype=np.int64), G, xi)
        return A.Draws(-2.0 + 4.0 * float(u[0]), float(u[1]), u[2:].reshape(n, A.N_UNIFORM), F, code, G[:k4],
                       xi if cauchy else None)

    def apply_moves(X: np.ndarray, F: np.ndarray, code: np.ndarray, U: np.ndarray, L: np.ndarray,
                    b1: np.ndarray, b2: np.ndarray, lb: np.ndarray, ub: np.ndarray, l1: float,
                    eps: float) -> tuple[np.ndarray, int]:
        Xn = np.empty(np.shape(X))
        n_nan = K.apply_moves(_c(X), F, code, np.ascontiguousarray(U), L, _c(b1), _c(b2), _c(lb), _c(ub), l1, eps, Xn)
        return Xn, int(n_nan)

    def archive_update(X: np.ndarray, f: np.ndarray, best1: tuple[np.ndarray, float],
                       best2: tuple[np.ndarray, float], mode: str) -> tuple[tuple[np.ndarray, float],
                                                                             tuple[np.ndarray, float]]:
        f = _c(f)
        if mode == "matlab":  # [M]'s sequential scan
            i1, i2 = K.archive_matlab(f, float(best1[1]), float(best2[1]))
            if i2 >= 0:
                best2 = (X[i2].copy(), float(f[i2]))
            if i1 >= 0:
                best1 = (X[i1].copy(), float(f[i1]))
            return best1, best2
        codes = K.archive_top2(f, float(best1[1]), float(best2[1]), mode == "top2_elitist")
        old = {-1: best1, -2: best2}
        new1, new2 = (old[i] if i < 0 else (X[i].copy(), float(f[i])) for i in codes)
        return new1, new2

    def cauchy_mutant(X: np.ndarray, C: np.ndarray, sigma: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
        out = np.empty(np.shape(X))
        K.cauchy_mutant(_c(X), _c(C), _c(sigma), _c(lb), _c(ub), out)
        return out

    def greedy_select(Xn: np.ndarray, f: np.ndarray, Xm: np.ndarray, fm: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, int]:
        if not (Xn.dtype == np.float64 and Xn.flags.c_contiguous and Xn.flags.writeable):
            return C.greedy_select(Xn, f, Xm, fm)  # selected in place: needs an own, contiguous array
        f = np.array(f, dtype=float)
        kept = K.greedy_select(Xn, f, _c(Xm), _c(fm))
        return Xn, f, int(kept)

    def iterate(planner: Any, state: Any, evaluate: Callable[[np.ndarray], np.ndarray], objective: Any,
                t0: int, max_ev: int | None, deadline: float | None, best: dict[str, Any], count: list[int],
                hist: list[float]) -> str:
        """The fused loop (:mod:`armplan.planners._avoa_fused`, same numbers) when the objective is a
        compiled point objective and no subclass changed a step; else the reference loop."""
        fargs = getattr(objective, "fused_args", None)
        cmode = planner._fused_mode()
        if fargs is None or cmode is None or type(state.rng) is not np.random.Generator or best["x"] is None:
            return _reference_iterate(planner, state, evaluate, objective, t0, max_ev, deadline, best, count, hist)
        from ._avoa_fused import fused_iterate

        return fused_iterate(planner, state, evaluate, fargs, t0, max_ev, deadline, best, count, hist, cmode)

    return Ops(draw=draw, apply_moves=apply_moves, archive_update=archive_update, cauchy_mutant=cauchy_mutant,
               greedy_select=greedy_select, iterate=iterate)


__all__ = ["Ops", "implementation"]
