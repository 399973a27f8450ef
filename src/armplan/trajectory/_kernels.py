"""Compiled (numba) kernels for the batched quintic time scaling and sampling.

The numpy implementations in :mod:`armplan.trajectory.quintic` are the reference; these give the
same numbers (tests compare them) and are used when numba imports. ``None`` when it does not.
"""
from __future__ import annotations

import numpy as np

try:
    import numba as nb
except Exception:  # pragma: no cover
    nb = None

if nb is not None:
    @nb.njit(cache=True)
    def _horner(c, t):  # pragma: no cover - compiled
        """``sum_i c[i] t^i`` (Horner, highest power first)."""
        v = c[c.shape[0] - 1]
        for i in range(c.shape[0] - 2, -1, -1):
            v = v * t + c[i]
        return v

    @nb.njit(cache=True)
    def _load_quintic(coeffs, b, k, j, pc, vc, ac):  # pragma: no cover
        """Joint ``j``'s quintic of segment ``k`` and its derivatives: power coefficients of the
        position (6), velocity (5) and acceleration (4) into ``pc``, ``vc``, ``ac``."""
        for i in range(6):
            pc[i] = coeffs[b, k, i, j]
        for i in range(5):
            vc[i] = (i + 1) * pc[i + 1]
        for i in range(4):
            ac[i] = ((i + 1) * (i + 2)) * pc[i + 2]

    @nb.njit(cache=True)
    def _quad_roots(a, b, c, h, out):  # pragma: no cover
        """Real roots of a t^2 + b t + c in (0, h) into out; returns count."""
        n = 0
        scale = abs(a) * h * h + abs(b) * h + abs(c) + 1e-300
        if abs(a) * h * h <= 1e-13 * scale:
            if abs(b) * h > 1e-13 * scale:
                r = -c / b
                if 0.0 < r < h:
                    out[n] = r
                    n += 1
            return n
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            disc = 0.0
        sq = np.sqrt(disc)
        qq = -0.5 * (b + sq) if b >= 0 else -0.5 * (b - sq)
        r1 = qq / a
        r2 = c / qq if qq != 0.0 else r1
        if 0.0 < r1 < h:
            out[n] = r1
            n += 1
        if 0.0 < r2 < h:
            out[n] = r2
            n += 1
        return n

    @nb.njit(cache=True)
    def peak_ratios(coeffs, h, vmax, amax):  # pragma: no cover
        """r (B, m) = max_j max(max|qd|/vmax, sqrt(max|qdd|/amax)) per segment, exact stationary points."""
        B, m, _, J = coeffs.shape
        r = np.zeros((B, m))
        pts = np.empty(8)
        jr = np.empty(2)
        pc = np.empty(6)
        vc = np.empty(5)
        ac = np.empty(4)
        for b in range(B):
            for k in range(m):
                H = h[b, k]
                best = 0.0
                for j in range(J):
                    # velocity quartic, acceleration cubic, jerk quadratic
                    _load_quintic(coeffs, b, k, j, pc, vc, ac)
                    e1, e2, e3 = ac[1], ac[2], ac[3]
                    nj = _quad_roots(3 * e3, 2 * e2, e1, H, jr)
                    if nj == 2 and jr[0] > jr[1]:
                        tmp = jr[0]
                        jr[0] = jr[1]
                        jr[1] = tmp
                    # acceleration peak: ends and jerk roots
                    amx = max(abs(ac[0]), abs(_horner(ac, H)))
                    for i in range(nj):
                        amx = max(amx, abs(_horner(ac, jr[i])))
                    # velocity peak: ends and acceleration roots (monotone pieces between jerk roots)
                    np_ = 0
                    pts[np_] = 0.0
                    np_ += 1
                    for i in range(nj):
                        pts[np_] = jr[i]
                        np_ += 1
                    pts[np_] = H
                    np_ += 1
                    vmx = max(abs(vc[0]), abs(_horner(vc, H)))
                    for i in range(np_ - 1):
                        lo = pts[i]
                        hi = pts[i + 1]
                        flo = _horner(ac, lo)
                        fhi = _horner(ac, hi)
                        if flo == 0.0:
                            vmx = max(vmx, abs(_horner(vc, lo)))
                            continue
                        if flo * fhi > 0.0:
                            continue
                        # safeguarded Newton (rtsafe): f is monotone on [lo, hi] with a sign change
                        if flo > 0.0:  # orient so that f(lo) < 0 < f(hi)
                            tmp = lo
                            lo = hi
                            hi = tmp
                        x = 0.5 * (lo + hi)
                        for _ in range(50):
                            fx = _horner(ac, x)
                            if fx < 0.0:
                                lo = x
                            else:
                                hi = x
                            dfx = (3.0 * e3 * x + 2.0 * e2) * x + e1
                            xn = x - fx / dfx if dfx != 0.0 else 0.5 * (lo + hi)
                            if not ((xn - lo) * (xn - hi) <= 0.0):
                                xn = 0.5 * (lo + hi)
                            if abs(xn - x) <= 1e-14 * H:
                                x = xn
                                break
                            x = xn
                        vmx = max(vmx, abs(_horner(vc, x)))
                    rv = vmx / vmax[j]
                    ra = np.sqrt(amx / amax[j])
                    if rv > best:
                        best = rv
                    if ra > best:
                        best = ra
                r[b, k] = best
        return r

    @nb.njit(cache=True)
    def sample(h, coeffs, K):  # pragma: no cover
        """Uniform samples: t (B, K), q, qd, qdd (B, K, J)."""
        B, m, _, J = coeffs.shape
        t = np.empty((B, K))
        q = np.empty((B, K, J))
        qd = np.empty((B, K, J))
        qdd = np.empty((B, K, J))
        pc = np.empty(6)
        vc = np.empty(5)
        ac = np.empty(4)
        for b in range(B):
            T = 0.0
            for k in range(m):
                T += h[b, k]
            seg = 0
            start = 0.0
            for s in range(K):
                ts = T * s / (K - 1)
                t[b, s] = ts
                while seg < m - 1 and ts >= start + h[b, seg]:
                    start += h[b, seg]
                    seg += 1
                x = ts - start
                for j in range(J):
                    _load_quintic(coeffs, b, seg, j, pc, vc, ac)
                    q[b, s, j] = _horner(pc, x)
                    qd[b, s, j] = _horner(vc, x)
                    qdd[b, s, j] = _horner(ac, x)
        return t, q, qd, qdd
else:  # pragma: no cover
    peak_ratios = None
    sample = None
