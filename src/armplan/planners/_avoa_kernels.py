"""Compiled (numba) kernels of the AVOA / CC-AVOA update, the fast path of ``backend='auto'``.

The numpy functions in :mod:`armplan.planners.avoa` and :mod:`armplan.planners.ccavoa` are the
reference; these loops compute the same formulas in the same operation order (basic arithmetic is
bit-identical; ``cos`` and ``sin`` may differ from numpy's by an ulp), and
``tests/planners/test_avoa_fast.py`` compares the two. The Levy steps (``pow``) and the Cauchy
variates (``tan``) are computed by the shared numpy functions in both backends: numpy's SIMD
``power``/``tan`` are 3-4x faster than the scalar libm calls a numba loop makes here.

``draw_iteration`` takes the run's ``numpy.random.Generator`` and produces exactly the numbers the
numpy reference draws with ``rng.random`` / ``rng.standard_normal`` (numba implements the same
algorithms on the same bit-generator state), in the order documented in :mod:`armplan.planners.avoa`.

Every name below is ``None`` when numba does not import (``AVAILABLE`` is then false).
Floating-point division follows IEEE (``error_model='numpy'``): ``x / 0`` gives ``+-inf`` or NaN
as in numpy, never ``ZeroDivisionError``.
"""
from __future__ import annotations

import math

import numpy as np

try:
    import numba as nb
except Exception:  # pragma: no cover - numba is a dependency; the numpy code is the fallback
    nb = None

AVAILABLE = nb is not None

#: move codes, in the order of ``armplan.planners.avoa.MOVES``
E1, E2, X1, X2, X3, X4 = range(6)
_TWO_PI = 2.0 * math.pi

plan_moves = draw_iteration = apply_moves = cauchy_mutant = greedy_select = None
archive_matlab = archive_top2 = None

if nb is not None:
    def _jit(f=None, **kw):
        opts = dict(cache=True, error_model="numpy", **kw)
        return nb.njit(**opts)(f) if f is not None else nb.njit(**opts)

    @_jit
    def plan_moves(U, h, r1, tau, g, hunger_paper, p1, pa, pb, F, code, moves):  # pragma: no cover
        """Hunger rate ``F`` (S3-S4) and move code of every vulture from the uniform block ``U``.

        Writes ``F`` and ``code``, adds the move counts to ``moves``; returns the number of X4
        vultures (the rows of Levy normals the iteration needs).
        """
        n = U.shape[0]
        s = (2.0 * r1 + 1.0) * (1.0 - tau) + h * g  # code form: F = s z
        a0 = 2.0 * r1 + 1.0
        hg = h * g
        k4 = 0
        for i in range(n):
            z = -1.0 + 2.0 * U[i, 0]
            if hunger_paper:
                f = a0 * z * (1.0 - tau) + hg
            else:
                f = s * z
            F[i] = f
            a = abs(f)
            b = U[i, 2]
            if a >= 1.0:
                c = E1 if b < p1 else E2
            elif a >= 0.5:
                c = X1 if b < pa else X2
            else:
                c = X3 if b < pb else X4
            code[i] = c
            moves[c] += 1
            if c == X4:
                k4 += 1
        return k4

    # -- the draws: numba's Generator methods, or the same PCG64 stream inline (session 8) ---------------
    from llvmlite import ir as _ir
    from numba.core import types as _nbt
    from numba.extending import intrinsic as _intrinsic
    from numba.np.random._constants import fi_double as _FI, ki_double as _KI, wi_double as _WI
    from numba.np.random._constants import ziggurat_nor_inv_r as _ZINV, ziggurat_nor_r as _ZR

    #: PCG64's 128-bit multiplier (O'Neill's PCG_DEFAULT_MULTIPLIER_128, numpy's pcg64.h)
    _PCG_MULT = 0x2360ED051FC65DA44385DF649FCCF645
    _U53 = 1.0 / 9007199254740992.0

    @_intrinsic
    def _pcg_step(typingctx, lo, hi, ilo, ihi):  # pragma: no cover - compiled
        """PCG64's state step ``s <- s * MULT + inc`` in 128-bit arithmetic; returns the new (lo, hi)."""
        u64 = _nbt.uint64
        if not all(a == u64 for a in (lo, hi, ilo, ihi)):
            return None

        def codegen(context, builder, sig, args):
            i128 = _ir.IntType(128)

            def wide(a, b):
                return builder.or_(builder.zext(a, i128), builder.shl(builder.zext(b, i128), _ir.Constant(i128, 64)))
            st = builder.add(builder.mul(wide(args[0], args[1]), _ir.Constant(i128, _PCG_MULT)), wide(args[2], args[3]))
            nlo = builder.trunc(st, _ir.IntType(64))
            nhi = builder.trunc(builder.lshr(st, _ir.Constant(i128, 64)), _ir.IntType(64))
            return context.make_tuple(builder, sig.return_type, (nlo, nhi))
        return _nbt.UniTuple(u64, 2)(u64, u64, u64, u64), codegen

    @_jit(inline="always")
    def _pcg_next(lo, hi, ilo, ihi):  # pragma: no cover
        """One ``next_uint64`` of numpy's PCG64 (step, then the XSL-RR output of the new state)."""
        lo, hi = _pcg_step(lo, hi, ilo, ihi)
        x = hi ^ lo
        r = hi >> np.uint64(58)
        return lo, hi, (x >> r) | (x << ((np.uint64(64) - r) & np.uint64(63)))

    @_jit(inline="always")
    def _uniform(rng, inline, lo, hi, ilo, ihi):  # pragma: no cover
        """``rng.random()``: numba's Generator call, or (``inline``) the same double from the state
        ``(lo, hi)`` carried in registers (numpy's ``next_double``: the top 53 bits)."""
        if inline:
            lo, hi, r = _pcg_next(lo, hi, ilo, ihi)
            return lo, hi, (r >> np.uint64(11)) * _U53
        return lo, hi, rng.random()

    @_jit(inline="always")
    def _normal(rng, inline, lo, hi, ilo, ihi):  # pragma: no cover
        """``rng.standard_normal()``: numba's Generator call, or (``inline``) numpy's 256-layer
        ziggurat (``random_standard_normal`` in numpy's distributions.c, numba's tables and libm's
        ``log1p``/``exp`` as numba's own port uses) on the inline stream: the same numbers, without a
        call through the bit generator's function pointer per draw (~30 % of a normal's cost)."""
        if not inline:
            return lo, hi, rng.standard_normal()
        while True:
            lo, hi, r = _pcg_next(lo, hi, ilo, ihi)
            idx = r & np.uint64(0xFF)
            r >>= np.uint64(8)
            rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
            x = rabs * _WI[idx]
            if r & np.uint64(1):
                x = -x
            if rabs < _KI[idx]:
                return lo, hi, x
            if idx == 0:  # the tail beyond the base layer
                while True:
                    lo, hi, r1 = _pcg_next(lo, hi, ilo, ihi)
                    xx = -_ZINV * np.log1p(-((r1 >> np.uint64(11)) * _U53))
                    lo, hi, r2 = _pcg_next(lo, hi, ilo, ihi)
                    yy = -np.log1p(-((r2 >> np.uint64(11)) * _U53))
                    if yy + yy > xx * xx:
                        return lo, hi, (-(_ZR + xx) if (rabs >> np.uint64(8)) & np.uint64(1) else _ZR + xx)
            else:
                lo, hi, r1 = _pcg_next(lo, hi, ilo, ihi)
                if (_FI[idx - 1] - _FI[idx]) * ((r1 >> np.uint64(11)) * _U53) + _FI[idx] < np.exp(-0.5 * x * x):
                    return lo, hi, x

    @_jit(inline="always")
    def _draws(rng, inline, lo, hi, ilo, ihi, u, tau, g, hunger_paper, p1, pa, pb, cauchy, F, code, moves, G,
               XI, Am, fused):  # pragma: no cover
        """:func:`draw_iteration` from either source (:func:`_uniform`); returns ``(k4, lo, hi)``. ``fused``
        (the fused loop's form, :func:`draw_block`): ``Am[r] = |G[r, D:]|`` as the normals are drawn, and ``XI``
        receives the Cauchy angles ``pi (xi - 1/2)`` instead of the uniforms (one pass over them, not two)."""
        for k in range(u.shape[0]):
            lo, hi, u[k] = _uniform(rng, inline, lo, hi, ilo, ihi)
        n = F.shape[0]
        U = u[2:].reshape((n, 5))
        k4 = plan_moves(U, -2.0 + 4.0 * u[0], u[1], tau, g, hunger_paper, p1, pa, pb, F, code, moves)
        D = Am.shape[1] if fused else 0
        for r in range(k4):
            for j in range(G.shape[1]):
                lo, hi, v = _normal(rng, inline, lo, hi, ilo, ihi)
                G[r, j] = v
                if fused and j >= D:
                    Am[r, j - D] = abs(v)
        if cauchy:
            for i in range(XI.shape[0]):
                for j in range(XI.shape[1]):
                    lo, hi, v = _uniform(rng, inline, lo, hi, ilo, ihi)
                    XI[i, j] = math.pi * (v - 0.5) if fused else v  # math.pi == np.pi
        return k4, lo, hi

    @_jit
    def draw_iteration(rng, u, tau, g, hunger_paper, p1, pa, pb, cauchy, F, code, moves, G, XI):  # pragma: no cover
        """All random numbers of one iteration, in the documented order; returns ``k4``.

        ``u`` (length ``2 + 5 N``) receives the uniform block, ``G[:k4]`` the Levy normals and,
        if ``cauchy``, ``XI`` (N, D) the Cauchy uniforms. ``F``, ``code``, ``moves`` as in
        :func:`plan_moves`.
        """
        z = np.uint64(0)
        return _draws(rng, False, z, z, z, z, u, tau, g, hunger_paper, p1, pa, pb, cauchy, F, code, moves, G, XI, G,
                      False)[0]

    @_jit(inline="always")
    def _clamp(v, lo, hi):  # pragma: no cover - np.clip for one value; NaN passes through
        w = lo if v < lo else v
        return hi if w > hi else w

    @_jit
    def apply_moves(X, F, code, U, L, b1, b2, lb, ub, l1, eps, out):  # pragma: no cover
        """S4-S9 for every vulture into ``out`` (clamped; NaN left in place); returns the NaN count.

        ``L`` holds the Levy steps of the X4 vultures in index order. One loop over the
        coordinates per move, without branches inside, so that LLVM can vectorise it.
        """
        n, d = X.shape
        n_nan = 0
        k = 0  # next row of L
        for i in range(n):
            R = b1 if U[i, 1] <= l1 else b2
            f = F[i]
            q1 = U[i, 3]
            q2 = U[i, 4]
            c = code[i]
            nn = 0
            if c == E1:
                for j in range(d):
                    v = R[j] - abs(2.0 * q1 * R[j] - X[i, j]) * f
                    nn += v != v
                    out[i, j] = _clamp(v, lb[j], ub[j])
            elif c == E2:  # the scalar F is subtracted from every coordinate
                for j in range(d):
                    v = R[j] - f + q1 * (lb[j] + q2 * (ub[j] - lb[j]))
                    nn += v != v
                    out[i, j] = _clamp(v, lb[j], ub[j])
            elif c == X1:
                for j in range(d):
                    x = X[i, j]
                    v = abs(2.0 * q1 * R[j] - x) * (f + q2) - (R[j] - x)
                    nn += v != v
                    out[i, j] = _clamp(v, lb[j], ub[j])
            elif c == X2:
                for j in range(d):
                    x = X[i, j]
                    s1 = R[j] * (q1 * x / _TWO_PI) * math.cos(x)
                    s2 = R[j] * (q2 * x / _TWO_PI) * math.sin(x)
                    v = R[j] - (s1 + s2)
                    nn += v != v
                    out[i, j] = _clamp(v, lb[j], ub[j])
            elif c == X3:
                for j in range(d):
                    x = X[i, j]
                    a1 = b1[j] - (b1[j] * x) / (b1[j] - x * x + eps) * f
                    a2 = b2[j] - (b2[j] * x) / (b2[j] - x * x + eps) * f
                    v = (a1 + a2) / 2.0
                    nn += v != v
                    out[i, j] = _clamp(v, lb[j], ub[j])
            else:
                for j in range(d):
                    v = R[j] - abs(R[j] - X[i, j]) * L[k, j] * f
                    nn += v != v
                    out[i, j] = _clamp(v, lb[j], ub[j])
                k += 1
            n_nan += nn
        return n_nan

    @_jit
    def cauchy_mutant(X, C, sigma, lb, ub, out):  # pragma: no cover
        """``out = clamp(X + sigma * C)`` (avoa-spec 5.2; ``C`` the Cauchy variates)."""
        n, d = X.shape
        for i in range(n):
            for j in range(d):
                out[i, j] = _clamp(X[i, j] + sigma[j] * C[i, j], lb[j], ub[j])

    @_jit
    def greedy_select(Xn, f, Xm, fm):  # pragma: no cover
        """In place: rows of ``Xn``/``f`` replaced by the mutant where strictly better; returns the count."""
        kept = 0
        for i in range(f.shape[0]):
            if fm[i] < f[i]:
                f[i] = fm[i]
                for j in range(Xn.shape[1]):
                    Xn[i, j] = Xm[i, j]
                kept += 1
        return kept

    @_jit
    def archive_matlab(f, f1, f2):  # pragma: no cover
        """[M]'s S2 scan in index order; returns the rows that become Best1 / Best2 (-1: unchanged)."""
        i1 = -1
        i2 = -1
        for i in range(f.shape[0]):
            fi = f[i]
            if fi < f1:
                f1 = fi
                i1 = i
            elif f1 < fi and fi < f2:
                f2 = fi
                i2 = i
        return i1, i2

    @_jit
    def archive_top2(f, f1, f2, elitist):  # pragma: no cover
        """The two smallest of a pool in (value, index) order, as a stable argsort would pick them.

        ``elitist``: the pool is (old Best1, old Best2, f...), else f alone. Returns two codes:
        ``>= 0`` a row of f, ``-1`` the old Best1, ``-2`` the old Best2.
        """
        n = f.shape[0]
        m = n + 2 if elitist else n
        i1 = -3
        i2 = -3
        v1 = 0.0
        v2 = 0.0
        for k in range(m):
            if elitist:
                if k == 0:
                    idx, v = -1, f1
                elif k == 1:
                    idx, v = -2, f2
                else:
                    idx, v = k - 2, f[k - 2]
            else:
                idx, v = k, f[k]
            if i1 == -3:
                i1, v1 = idx, v
            elif v < v1:
                i2, v2 = i1, v1
                i1, v1 = idx, v
            elif i2 == -3 or v < v2:
                i2, v2 = idx, v
        return i1, i2


# ------------------------------------------------------------------------------------------------
# the fused run (armplan.planners._avoa_fused): whole blocks of iterations in one call each

draw_block = run_block = rng_words = None

if nb is not None:
    @_intrinsic
    def _peek_u64(typingctx, addr):  # pragma: no cover - compiled
        """The uint64 stored at the address ``addr`` (a uint64): a plain load, read-only."""
        if addr != _nbt.uint64:
            return None

        def codegen(context, builder, sig, args):
            return builder.load(builder.inttoptr(args[0], _ir.IntType(64).as_pointer()))
        return _nbt.uint64(_nbt.uint64), codegen

    @_jit(inline="always")
    def rng_words(addr, out):  # pragma: no cover
        """Read the state of numpy's PCG64 at ``addr`` (its ``ctypes.state_address``) into ``out[:3]``.

        numpy's ``pcg64_state`` is ``{pcg64_random_t *pcg_state; int has_uint32; uint32_t uinteger}``
        and ``pcg64_random_t`` starts with the 128-bit state, low word first: ``out = [state_lo,
        state_hi, has_uint32 | uinteger << 32]`` (the increment never changes). Read-only; the caller
        checks the layout against ``bit_generator.state`` once per run (:mod:`armplan.planners._avoa_fused`)
        and writes a state back only through numpy's own ``state`` setter.
        """
        p = _peek_u64(addr)
        out[0] = _peek_u64(p)
        out[1] = _peek_u64(p + np.uint64(8))
        out[2] = _peek_u64(addr + np.uint64(8))

    # repair + decode + raw cost terms, one population. Numba's disk cache of the kernels below holds a
    # copy of this callee and is keyed on THIS file only: after a change to geometry/fast.py, edit this
    # file too (or delete src/**/__pycache__/*.nb[ic]), else run_block keeps the old code (session 5:
    # the population-in-lanes kernel, _fused_lanes; session 6: its workspace, _fused_lanes_ws; session 7:
    # four-sphere float32 pre-filters, the pair tests where the masks are read, _sphere_move; session 8:
    # 2-D pair loop and float32 boxes in the geometry loop, float32 repair pre-filter, rows without work skipped).
    from ..geometry.fast import _fused_kernel_ws as _raw_costs
    from ..problems.base import weigh_terms
    from ..problems.point import point_terms

    # the problems' own formulas, compiled from the same source (the weights are applied there only)
    _point_terms = _jit(point_terms)
    _weigh_terms = _jit(weigh_terms)

    @_jit
    def draw_block(rng, m, tau, g, hunger_paper, p1, pa, pb, cauchy, Ub, Fb, Cb, moves, Gp, Am, XIb, k4b,
                   addr, inc, snaps, fin):  # pragma: no cover
        """:func:`draw_iteration` for ``m`` iterations in a row (the same stream, in the same order),
        into row ``j`` of the block arrays; ``tau[j]``, ``g[j]`` are iteration j's schedule. The Levy
        normals of the block are packed: iteration j's ``k4b[j]`` rows follow those of iteration j - 1 in
        ``Gp``, so that the caller's ``|m|^(1/beta)`` runs once over exactly the rows in use; ``Am``
        receives those ``|m|`` (contiguous, for numpy's power). If ``cauchy``, ``XIb`` receives the
        Cauchy angles ``pi (xi - 1/2)`` of the uniforms (the arithmetic of
        :func:`armplan.planners.ccavoa.cauchy_variates` before its ``tan``, which stays numpy's). Returns
        the number of rows.

        Session 7: the two elementwise steps here instead of in numpy save two passes and two 256 kB
        temporaries per block (numpy maps and faults in a fresh page run for each).

        Session 8: with ``addr`` (the address of numpy's PCG64 state, 0: none; ``inc`` its increment
        words), the stream is generated inline from the state read there (:func:`rng_words`), and the
        generator itself is NOT advanced: ``fin`` receives the state words after the block and
        ``snaps[j]`` those after iteration j's draws (where that iteration's S12 guard, draw item 4,
        would draw), for the caller to hand to numpy's ``state`` setter. Without ``addr``, numba's
        Generator calls advance ``rng`` itself."""
        inline = addr != 0
        z = np.uint64(0)
        lo = hi = w2 = z
        if inline:
            rng_words(addr, fin)
            lo, hi, w2 = fin[0], fin[1], fin[2]
        off = 0
        for j in range(m):
            k4, lo, hi = _draws(rng, inline, lo, hi, inc[0], inc[1], Ub[j], tau[j], g[j], hunger_paper, p1, pa, pb,
                                cauchy, Fb[j], Cb[j], moves, Gp[off:], XIb[j], Am[off:], True)
            k4b[j] = k4
            if inline:
                snaps[j, 0], snaps[j, 1], snaps[j, 2] = lo, hi, w2
            off += k4
        fin[0], fin[1], fin[2] = lo, hi, w2
        return off

    @_jit
    def _evaluate(Xe, fe, geo, wts, work, best_x, best_f, count):  # pragma: no cover
        """One evaluation of the population ``Xe`` into ``fe``, as the base loop's ``evaluate``.

        The point objective (``PointProblem.population_objective``): the geometry's raw terms
        (``geo``: the kernel's arguments; ``work``: its four output arrays and its workspace
        ``Fw, Iw``, :func:`armplan.geometry.fast.lanes_workspace`), then ``point_terms`` and
        ``weigh_terms`` (``wts = (char, alpha, beta, binary, big_m)``). Then the bookkeeping: NaN ->
        inf, the first minimiser, a strict improvement of the best so far, the evaluation count.
        """
        length, pen, ncol, oob, Fw, Iw = work
        _raw_costs(Xe, *geo, length, pen, ncol, oob, Fw, Iw)
        lt, viol, col = _point_terms(length, pen, ncol, oob, wts[0])
        fe[:] = _weigh_terms(lt, viol, col, wts[1], wts[2], wts[3], wts[4])
        i = 0
        for q in range(fe.shape[0]):
            if fe[q] != fe[q]:
                fe[q] = math.inf
            if fe[q] < fe[i]:
                i = q
        if fe[i] < best_f[0]:
            best_f[0] = fe[i]
            for c in range(Xe.shape[1]):
                best_x[c] = Xe[i, c]
        count[0] += fe.shape[0]

    @_jit
    def _set_guide(b, bf, slot, i, X, fit, o1, o2, f1, f2):  # pragma: no cover
        """Guide ``slot`` from an :func:`archive_top2` code: a row of X, or the old Best1 / Best2."""
        if i >= 0:
            b[:] = X[i]
            bf[slot] = fit[i]
        elif i == -1:
            b[:] = o1
            bf[slot] = f1
        else:
            b[:] = o2
            bf[slot] = f2

    @_jit
    def run_block(m, X, fit, Xn, f, Xm, fm, Ub, Fb, Cb, Gp, Pw, Cc, k4b, levy_c, b1, b2, bf, lb, ub, l1, eps,
                  sigma, cmode, amode, best_x, best_f, count, hist, kept, L, geo, wts, work, resume):  # pragma: no cover
        """Run up to ``m`` AVOA / CC-AVOA iterations on the pre-drawn block; returns how many finished.

        Stops early (before evaluating) at an iteration whose move produced NaN, with the moved
        population in ``Xn``: the caller applies the S12 guard (it draws from the rng) and calls again
        with ``resume`` (iteration 0's ``x'`` is then ``Xn`` as it is: no move), or runs that iteration
        through the reference step. ``cmode``: 0 no Cauchy,
        1 greedy, 2 always; ``amode``: the guide archive rule (0 matlab, 1 current_top2, 2 elitist).
        ``X``/``fit``, the archive ``b1, b2, bf``, ``best_x, best_f``, ``count``, ``hist[j]`` and
        ``kept`` are updated in place, in exactly the order of the reference loop. ``geo``, ``wts``,
        ``work``: the objective, see :func:`_evaluate`.
        """
        n, D = X.shape
        off = 0  # first row of iteration j in the packed Levy normals Gp and powers Pw
        for j in range(m):
            k4 = k4b[j]
            if j > 0 or not resume:
                for r in range(k4):  # the Levy steps from numpy's power (see levy_steps)
                    for c in range(D):
                        L[r, c] = levy_c * Gp[off + r, c] / Pw[off + r, c]
                if apply_moves(X, Fb[j], Cb[j], Ub[j, 2:].reshape((n, 5)), L, b1, b2, lb, ub, l1, eps, Xn) > 0:
                    return j
            off += k4
            if cmode == 2:  # 'always': the mutant replaces x' unevaluated
                cauchy_mutant(Xn, Cc[j], sigma, lb, ub, Xm)
                _evaluate(Xm, fm, geo, wts, work, best_x, best_f, count)
                kept[0] += n
                X[:, :] = Xm
                fit[:] = fm
            else:
                _evaluate(Xn, f, geo, wts, work, best_x, best_f, count)
                if cmode == 1:  # greedy: the mutant of the evaluated (repaired) x', kept if strictly better
                    cauchy_mutant(Xn, Cc[j], sigma, lb, ub, Xm)
                    _evaluate(Xm, fm, geo, wts, work, best_x, best_f, count)
                    kept[0] += greedy_select(Xn, f, Xm, fm)
                X[:, :] = Xn
                fit[:] = f
            # S2: the guide archive from the kept population
            if amode == 0:
                i1, i2 = archive_matlab(fit, bf[0], bf[1])
                if i2 >= 0:
                    b2[:] = X[i2]
                    bf[1] = fit[i2]
                if i1 >= 0:
                    b1[:] = X[i1]
                    bf[0] = fit[i1]
            else:
                i1, i2 = archive_top2(fit, bf[0], bf[1], amode == 2)
                o1 = b1.copy()
                o2 = b2.copy()
                f1, f2 = bf[0], bf[1]
                _set_guide(b1, bf, 0, i1, X, fit, o1, o2, f1, f2)
                _set_guide(b2, bf, 1, i2, X, fit, o1, o2, f1, f2)
            hist[j] = best_f[0]
        return m
