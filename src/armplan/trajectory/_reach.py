"""O(N) reachability pass of the jerk-limited phase-plane profile (compiled with numba when it imports).

Units: whatever the caller's grid uses (here rad of ``s``, ``x = sdot^2`` in rad^2/s^2, ``u = sddot`` in
rad/s^2); nothing here knows the robot. See :mod:`armplan.trajectory.topp` for the model.

The profile's state at grid node ``i`` is ``(x_i, u_i)``; ``u`` is piecewise linear in ``s`` (finite
jerk), so one interval is ``x_{i+1} = x_i + ds_i (u_i + u_{i+1})`` with the control ``u' = u_{i+1}``.
Every constraint of one interval is linear in ``(x_i, u_i, u')``: the node rows (acceleration,
torque: linear in ``(x, u)`` as in TOPP-RA), ``x <= xcap``, and, with the speed ``sdot`` frozen at
each end (the caller's linearisation), the jerk at both ends of the interval.

1. **Backward (controllable sets).** ``K_N`` is the end state (a box of relative size ``END_TOL``).
   ``K_i`` = the node set at ``i`` intersected with the states from which some ``u'`` keeps every
   row of interval ``i`` and lands in ``K_{i+1}``: a convex polygon in ``(x, u)``, the projection of
   the 3-D polytope in ``(x, u, u')`` along ``u'``, computed exactly by Fourier-Motzkin (every upper
   bound on ``u'`` paired with every lower bound gives one half-plane) and clipped out of a box
   (Sutherland-Hodgman). A polygon with more than ``MAXV`` vertices loses its flattest vertices: a
   subset, so every stored set is still controllable (conservative, never infeasible later).
2. **Forward (greedy).** From the start state, each ``u'`` is the largest the interval's rows and
   ``K_{i+1}`` allow: the fastest ``x_{i+1}`` that can still stop in time. With a 2-D state this is
   not proven optimal (TOPP-RA's proof is for the 1-D state ``x``); the tests compare the result with
   the LP optimum of the same rows and with ``toppra``.

Each interval costs a few hundred 2-D clips of a polygon of ~10 vertices: a few microseconds, so a
piece of 300 nodes is about a millisecond per pass (the HiGHS LP of the same rows took 5-15 ms).
"""
from __future__ import annotations

import numpy as np

try:
    import numba as nb
except Exception:  # pragma: no cover - numba is a core dependency; the LP method stays available
    nb = None

MAXV = 16        #: most vertices kept per controllable set
FLAT = 1e-6      #: a vertex whose triangle with its neighbours is below this share of the set's area is dropped
END_TOL = 1e-7   #: relative size of the end-state box (a point set is numerically empty after clipping)
SLACK = 1e-9     #: relative gap between the bounds on ``u'`` the forward pass tolerates (rounding)


def _jit(f):
    return nb.njit(cache=True)(f) if nb is not None else f


@_jit
def _clip(px, pu, n, a, b, d, ox, ou):  # pragma: no cover - compiled
    """Convex polygon ``(px, pu)[:n]`` (counter-clockwise) cut by ``a x + b u <= d`` into ``ox, ou``; count
    (-1: nothing cut, ``ox`` untouched)."""
    scale = 0.0
    for k in range(n):
        v = abs(a * px[k]) + abs(b * pu[k])
        if v > scale:
            scale = v
    tol = 1e-13 * (scale + abs(d))
    inside = True
    for k in range(n):  # most rows of the projection are redundant: leave the polygon as it is
        if a * px[k] + b * pu[k] - d > tol:
            inside = False
            break
    if inside:
        return -1
    m = 0
    for k in range(n):
        k1 = k + 1 if k + 1 < n else 0
        f0 = a * px[k] + b * pu[k] - d
        f1 = a * px[k1] + b * pu[k1] - d
        if f0 <= tol:
            ox[m] = px[k]
            ou[m] = pu[k]
            m += 1
        if (f0 <= tol) != (f1 <= tol):
            t = f0 / (f0 - f1)
            ox[m] = px[k] + t * (px[k1] - px[k])
            ou[m] = pu[k] + t * (pu[k1] - pu[k])
            m += 1
    return m


@_jit
def _copy(ox, ou, px, pu, n):  # pragma: no cover - compiled
    for k in range(n):
        px[k] = ox[k]
        pu[k] = ou[k]


@_jit
def _cut(px, pu, n, a, b, d, ox, ou, X, U):  # pragma: no cover - compiled
    """:func:`_clip` in place; a polygon grown past ``4 MAXV`` vertices is tidied (buffers hold ``8 MAXV``)."""
    m = _clip(px, pu, n, a, b, d, ox, ou)
    if m < 0:
        return n
    n = m
    _copy(ox, ou, px, pu, n)
    if n >= 4 * MAXV:
        n = _tidy(px, pu, n, X, U)
    return n


@_jit
def _tidy(px, pu, n, X, U):  # pragma: no cover - compiled
    """Drop repeated and collinear vertices (in place), then the flattest ones down to ``MAXV``; count.

    Dropping a vertex of a convex polygon leaves a subset of it, so the result stays controllable."""
    if n == 0:
        return 0
    m = 0
    for k in range(n):  # repeated points
        if m > 0 and abs(px[k] - px[m - 1]) <= 1e-14 * X and abs(pu[k] - pu[m - 1]) <= 1e-14 * U:
            continue
        px[m] = px[k]
        pu[m] = pu[k]
        m += 1
    while m > 1 and abs(px[m - 1] - px[0]) <= 1e-14 * X and abs(pu[m - 1] - pu[0]) <= 1e-14 * U:
        m -= 1
    area = 0.0  # twice the polygon's area (shoelace), in units of the box
    for k in range(m):
        k1 = k + 1 if k + 1 < m else 0
        area += (px[k] * pu[k1] - px[k1] * pu[k]) / (X * U)
    flat = max(FLAT * abs(area), 1e-15)
    while m > 3:
        # area of the triangle each vertex spans with its neighbours, in units of the box
        worst, wa = -1, np.inf
        for k in range(m):
            k0 = k - 1 if k > 0 else m - 1
            k1 = k + 1 if k + 1 < m else 0
            ar = abs((px[k] - px[k0]) * (pu[k1] - pu[k0]) - (px[k1] - px[k0]) * (pu[k] - pu[k0])) / (X * U)
            if ar < wa:
                wa, worst = ar, k
        if wa > flat and m <= MAXV:
            break
        for k in range(worst, m - 1):
            px[k] = px[k + 1]
            pu[k] = pu[k + 1]
        m -= 1
    return m


@_jit
def _rows_on_next(i, ds, jerk, sqL, sqR, q1L, q2L, q3L, q1R, q2R, q3R, jl, keepL, keepR,
                  kx, ku, kn, A, B, C, D):  # pragma: no cover - compiled
    """One-sided rows ``A x + B u + C u' <= D`` of interval ``i``: ``(x_{i+1}, u') in K_{i+1}`` and the
    jerk at both ends; count."""
    h = ds[i]
    r = 0
    n = kn[i + 1]
    for k in range(n):  # K_{i+1} edges, outward normal (du, -dx) of a counter-clockwise polygon
        k1 = k + 1 if k + 1 < n else 0
        nx = ku[i + 1, k1] - ku[i + 1, k]
        nu = -(kx[i + 1, k1] - kx[i + 1, k])
        if nx == 0.0 and nu == 0.0:
            continue
        # x_{i+1} = x + h u + h u'
        A[r] = nx
        B[r] = nx * h
        C[r] = nx * h + nu
        D[r] = nx * kx[i + 1, k] + nu * ku[i + 1, k]
        r += 1
    if jerk:
        for j in range(q1L.shape[1]):
            if keepL[i, j]:
                # sdot_i (q3 x + 3 q2 u + q1 (u' - u) / h)
                a, b, c = sqL[i] * q3L[i, j], sqL[i] * (3.0 * q2L[i, j] - q1L[i, j] / h), sqL[i] * q1L[i, j] / h
                A[r], B[r], C[r], D[r] = a, b, c, jl[j]
                A[r + 1], B[r + 1], C[r + 1], D[r + 1] = -a, -b, -c, jl[j]
                r += 2
            if keepR[i, j]:
                # sdot_{i+1} (q3 x' + 3 q2 u' + q1 (u' - u) / h), x' = x + h u + h u'
                a = sqR[i] * q3R[i, j]
                b = sqR[i] * (q3R[i, j] * h - q1R[i, j] / h)
                c = sqR[i] * (q3R[i, j] * h + 3.0 * q2R[i, j] + q1R[i, j] / h)
                A[r], B[r], C[r], D[r] = a, b, c, jl[j]
                A[r + 1], B[r + 1], C[r + 1], D[r + 1] = -a, -b, -c, jl[j]
                r += 2
    return r


@_jit
def _bounds(m, A, B, C, D, x, u, X, U, U1):  # pragma: no cover - compiled
    """Largest and smallest ``u'`` the rows ``[:m]`` allow at ``(x, u)`` (rows where ``u'`` barely enters
    are skipped: the backward pass kept them for every ``|u'| <= U1``)."""
    hi, low = np.inf, -np.inf
    for r in range(m):
        if abs(C[r]) * U1 <= 1e-12 * (abs(A[r]) * X + abs(B[r]) * U + abs(D[r])):
            continue
        v = D[r] - A[r] * x - B[r] * u
        if C[r] > 0:
            hi = min(hi, v / C[r])
        else:
            low = max(low, v / C[r])
    return hi, low


@_jit
def _jerk_ok(i, up, x, u, ds, q1L, q2L, q3L, q1R, q2R, q3R, jex, keepL, keepR):  # pragma: no cover - compiled
    """The true jerk (speed not frozen) at both ends of interval ``i`` within ``jex`` for ``u_{i+1} = up``."""
    h = ds[i]
    k = (up - u) / h
    x1 = max(x + h * (u + up), 0.0)
    vl, vr = np.sqrt(x), np.sqrt(x1)
    for j in range(q1L.shape[1]):
        lim = jex[j] * (1.0 + 1e-12)
        if keepL[i, j] and vl * abs(q3L[i, j] * x + 3.0 * q2L[i, j] * u + q1L[i, j] * k) > lim:
            return False
        if keepR[i, j] and vr * abs(q3R[i, j] * x1 + 3.0 * q2R[i, j] * up + q1R[i, j] * k) > lim:
            return False
    return True


@_jit
def reach_profile(ds, cx, cu, clo, chi, xcap, umax, jerk, sqL, sqR, q1L, q2L, q3L, q1R, q2R, q3R, jl,
                  keepL, keepR, xa, ua, xb, ub, exact, jex):  # pragma: no cover - compiled
    """Backward controllable sets, then the greedy forward pass (module docstring).

    ds (N,) grid intervals; cx, cu, clo, chi (N+1, R) node rows ``clo <= cx x + cu u <= chi`` (an infinite
    bound is no row); xcap, umax (N+1,) ``0 <= x <= xcap``, ``|u| <= umax`` (a bound the rows imply);
    jerk: use the jerk rows; sqL, sqR (N,) frozen ``sdot`` at the interval ends; q1L..q3R (N, J) the
    path derivatives there (one-sided); jl (J,) jerk limits; keepL, keepR (N, J) rows kept;
    ``(xa, ua)``, ``(xb, ub)`` the fixed start and end states; exact: the forward pass may go beyond the
    frozen jerk rows up to the true jerk limits ``jex`` (J,) at its actual speed, inside ``K_{i+1}``.

    Returns ``(status, x, u)``: status 0 = done, ``i + 1`` = ``K_i`` empty (no feasible profile), ``-1`` =
    the forward pass met an empty bound (rounding beyond ``SLACK``)."""
    N = ds.shape[0]
    n1 = N + 1
    R = cx.shape[1]
    kx = np.zeros((n1, MAXV))
    ku = np.zeros((n1, MAXV))
    kn = np.zeros(n1, np.int64)
    W = 8 * MAXV  # each clip adds at most one vertex; _cut tidies at 4 MAXV
    MAXC = MAXV + 4 * q1L.shape[1]
    px = np.empty(W)
    pu = np.empty(W)
    ox = np.empty(W)
    ou = np.empty(W)
    A = np.empty(MAXC)
    B = np.empty(MAXC)
    C = np.empty(MAXC)
    D = np.empty(MAXC)
    up = np.empty(MAXC, np.int64)
    lo = np.empty(MAXC, np.int64)
    x = np.zeros(n1)
    u = np.zeros(n1)
    # end state: a tiny box around (xb, ub)
    ex = END_TOL * max(xb, 1e-6 * xcap[N]) + 1e-300
    eu = END_TOL * max(abs(ub), 1e-6 * umax[N]) + 1e-300
    kx[N, 0], ku[N, 0] = xb - ex, ub - eu
    kx[N, 1], ku[N, 1] = xb + ex, ub - eu
    kx[N, 2], ku[N, 2] = xb + ex, ub + eu
    kx[N, 3], ku[N, 3] = xb - ex, ub + eu
    kn[N] = 4
    for i in range(N - 1, -1, -1):
        X, U, U1 = xcap[i], umax[i], umax[i + 1]
        if X <= 0.0:
            return i + 1, x, u
        px[0], pu[0] = 0.0, -U
        px[1], pu[1] = X, -U
        px[2], pu[2] = X, U
        px[3], pu[3] = 0.0, U
        n = 4
        for r in range(R):  # node rows at i
            if np.isfinite(chi[i, r]):
                n = _cut(px, pu, n, cx[i, r], cu[i, r], chi[i, r], ox, ou, X, U)
            if np.isfinite(clo[i, r]) and n:
                n = _cut(px, pu, n, -cx[i, r], -cu[i, r], -clo[i, r], ox, ou, X, U)
        m = _rows_on_next(i, ds, jerk, sqL, sqR, q1L, q2L, q3L, q1R, q2R, q3R, jl, keepL, keepR, kx, ku, kn,
                          A, B, C, D)
        nu_, nl_ = 0, 0
        for r in range(m):
            scale = abs(A[r]) * X + abs(B[r]) * U + abs(D[r])
            if abs(C[r]) * U1 <= 1e-12 * scale:
                # u' barely enters: keep the row for the worst u' (conservative)
                if n:
                    n = _cut(px, pu, n, A[r], B[r], D[r] - abs(C[r]) * U1, ox, ou, X, U)
                continue
            c = abs(C[r])
            A[r] /= c
            B[r] /= c
            D[r] /= c
            if C[r] > 0:
                up[nu_] = r
                nu_ += 1
            else:
                lo[nl_] = r
                nl_ += 1
        for a in range(nu_):  # Fourier-Motzkin: every upper bound on u' above every lower bound
            ra = up[a]
            for b in range(nl_):
                if n == 0:
                    break
                rb = lo[b]
                n = _cut(px, pu, n, A[ra] + A[rb], B[ra] + B[rb], D[ra] + D[rb], ox, ou, X, U)
        n = _tidy(px, pu, n, X, U)
        if n == 0:
            return i + 1, x, u
        kx[i, :n] = px[:n]
        ku[i, :n] = pu[:n]
        kn[i] = n
    # the start state must be controllable
    n = kn[0]
    for k in range(n):
        k1 = k + 1 if k + 1 < n else 0
        nx = ku[0, k1] - ku[0, k]
        nu = -(kx[0, k1] - kx[0, k])
        f = nx * (xa - kx[0, k]) + nu * (ua - ku[0, k])
        if f > 1e-9 * (abs(nx) * xcap[0] + abs(nu) * umax[0]):
            return 1, x, u
    x[0], u[0] = xa, ua
    for i in range(N):
        X, U, U1 = xcap[i], umax[i], umax[i + 1]
        # bounds on u' from K_{i+1} alone, then with the frozen jerk rows as well (non-empty: K_i says so)
        hiK, lowK = _bounds(_rows_on_next(i, ds, False, sqL, sqR, q1L, q2L, q3L, q1R, q2R, q3R, jl, keepL, keepR,
                                          kx, ku, kn, A, B, C, D), A, B, C, D, x[i], u[i], X, U, U1)
        hi, low = _bounds(_rows_on_next(i, ds, jerk, sqL, sqR, q1L, q2L, q3L, q1R, q2R, q3R, jl, keepL, keepR,
                                        kx, ku, kn, A, B, C, D), A, B, C, D, x[i], u[i], X, U, U1)
        if hi < low:
            if low - hi > SLACK * U1 + 1e-9 * (abs(hi) + abs(low)):
                return -1, x, u
            hi = 0.5 * (hi + low)
        if not np.isfinite(hi):
            return -1, x, u
        if jerk and exact and hiK > hi:
            # the frozen rows assume the fastest speed x may reach; the true jerk at this state may allow a
            # larger u' inside K_{i+1} (still controllable): the largest found by bisection that keeps it
            if _jerk_ok(i, hiK, x[i], u[i], ds, q1L, q2L, q3L, q1R, q2R, q3R, jex, keepL, keepR):
                hi = hiK
            else:
                a, b = hi, hiK
                for _ in range(40):
                    c = 0.5 * (a + b)
                    if _jerk_ok(i, c, x[i], u[i], ds, q1L, q2L, q3L, q1R, q2R, q3R, jex, keepL, keepR):
                        a = c
                    else:
                        b = c
                    if b - a <= 1e-12 * (abs(a) + U1):
                        break
                hi = a
        u[i + 1] = hi
        x[i + 1] = max(x[i] + ds[i] * (u[i] + hi), 0.0)
    x[N], u[N] = xb, ub
    return 0, x, u
