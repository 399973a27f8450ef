"""Numba kernels for the hot path: :func:`path_costs` over a whole population.

Same formulas, same tolerance and the same coordinate order as the numpy reference in
:mod:`armplan.geometry.distance` (tests check that they agree). Explicit loops, no
temporaries per segment; ``fastmath=False`` so IEEE rounding, and with it the safety
argument of the tolerance, is kept. Kernels compile on first call and are cached on disk.
"""
from __future__ import annotations

import math
import threading

import numba
import numpy as np
from numba.cpython.unsafe.numbers import trailing_zeros

from . import distance
from .distance import REL_TOL
from .obstacles import Obstacles

_INF = math.inf


@numba.njit(cache=True, fastmath=False, inline="always")
def _box_slab(a, v, bc, bh, j, tol):  # pragma: no cover - compiled
    """Strict slab test of the segment a -> a + v against box j grown by tol."""
    lo_t = 0.0
    hi_t = 1.0
    for k in range(v.shape[0]):
        lo = bc[j, k] - bh[j, k] - tol
        hi = bc[j, k] + bh[j, k] + tol
        ak = a[k]
        vk = v[k]
        if vk == 0.0:
            if not (lo < ak and ak < hi):
                return False
        else:
            t1 = (lo - ak) / vk
            t2 = (hi - ak) / vk
            if t1 > t2:
                t1, t2 = t2, t1
            if t1 > lo_t:
                lo_t = t1
            if t2 < hi_t:
                hi_t = t2
            if not (lo_t < hi_t):
                return False
    return lo_t < hi_t


@numba.njit(cache=True, fastmath=False, inline="always")
def _box_g(a, v, bc, bh, j, t):  # pragma: no cover - compiled
    g = -_INF
    for k in range(v.shape[0]):
        x = abs((a[k] - bc[j, k]) + t * v[k]) - bh[j, k]
        if x > g:
            g = x
    return g


@numba.njit(cache=True, fastmath=False, inline="always")
def _box_gmin(a, v, bc, bh, j):  # pragma: no cover - compiled
    """min over t in [0, 1] of max_k (|a_k + t v_k - c_k| - h_k): ends and line intersections."""
    best = _box_g(a, v, bc, bh, j, 0.0)
    g1 = _box_g(a, v, bc, bh, j, 1.0)
    if g1 < best:
        best = g1
    n = 2 * v.shape[0]
    for i in range(n):
        ki = i // 2
        si = 1.0 if i % 2 == 0 else -1.0
        mi = si * v[ki]
        qi = si * (a[ki] - bc[j, ki]) - bh[j, ki]
        for jj in range(i + 1, n):
            kj = jj // 2
            sj = 1.0 if jj % 2 == 0 else -1.0
            mj = sj * v[kj]
            den = mi - mj
            if den != 0.0:
                qj = sj * (a[kj] - bc[j, kj]) - bh[j, kj]
                t = (qj - qi) / den
                if t > 0.0 and t < 1.0:
                    g = _box_g(a, v, bc, bh, j, t)
                    if g < best:
                        best = g
    return best


@numba.njit(cache=True, fastmath=False, inline="always")
def _sphere_d2(x0, y0, z0, vx, vy, vz, vv, cx, cy, cz):  # pragma: no cover - compiled
    """Squared distance from the centre ``c`` to the segment ``x0 -> x0 + v`` (``vv = |v|^2``)."""
    ux = x0 - cx  # relative to the centre: less rounding
    uy = y0 - cy
    uz = z0 - cz
    t = 0.0
    if vv > 0.0:
        t = min(max(-(ux * vx + uy * vy + uz * vz) / vv, 0.0), 1.0)
    wx = ux + t * vx
    wy = uy + t * vy
    wz = uz + t * vz
    return wx * wx + wy * wy + wz * wz


@numba.njit(cache=True, fastmath=False, inline="always")
def _sphere_d2_2d(x0, y0, vx, vy, vv, cx, cy):  # pragma: no cover - compiled
    """:func:`_sphere_d2` with ``z0 = vz = cz = 0``: the same number (its z terms are exact zeros; a
    ``-0.0`` dot product that they would have made ``+0.0`` only flips the sign of a zero ``t``, and
    ``u + (+-0) v`` squares to the same value)."""
    ux = x0 - cx
    uy = y0 - cy
    t = 0.0
    if vv > 0.0:
        t = min(max(-(ux * vx + uy * vy) / vv, 0.0), 1.0)
    wx = ux + t * vx
    wy = uy + t * vy
    return wx * wx + wy * wy


@numba.njit(cache=True, fastmath=False, inline="always")
def _segment_cost(x0, y0, z0, x1, y1, z1, d, sx, sy, sz, sr, smag, bc, bh, bmag, rel, a, v):  # pragma: no cover
    """(collides, penetration) of one finite segment against all obstacles; ``a``, ``v`` are (d,) scratch.

    Coordinates live in scalars (x, y, z), not small arrays, so that LLVM keeps them in
    registers; in 2-D the z terms are exact zeros, which leave every sum unchanged.
    """
    S = sr.shape[0]
    B = bh.shape[0]
    vx = x1 - x0
    vy = y1 - y0
    vz = z1 - z0
    vv = vx * vx + vy * vy + vz * vz
    amag = max(max(abs(x0), abs(y0), abs(z0)), max(abs(x1), abs(y1), abs(z1)))
    hit = False
    ps = 0.0
    xl, xh = min(x0, x1), max(x0, x1)
    yl, yh = min(y0, y1), max(y0, y1)
    zl, zh = min(z0, z1), max(z0, z1)
    for s in range(S):
        r = sr[s]
        rt = r + rel * max(amag, smag[s])
        # exact early reject: a centre farther than rt from the segment's bounding box along
        # one axis is farther than rt from the segment
        cx, cy, cz = sx[s], sy[s], sz[s]
        if cx - xh > rt or xl - cx > rt or cy - yh > rt or yl - cy > rt or cz - zh > rt or zl - cz > rt:
            continue
        d2 = _sphere_d2(x0, y0, z0, vx, vy, vz, vv, cx, cy, cz)
        if d2 < rt * rt:
            hit = True
            if d2 < r * r:
                ps += r - math.sqrt(d2)
    if B > 0:
        a[0] = x0
        v[0] = vx
        if d > 1:
            a[1] = y0
            v[1] = vy
        if d > 2:
            a[2] = z0
            v[2] = vz
        for j in range(B):
            if _box_slab(a, v, bc, bh, j, rel * max(amag, bmag[j])):
                hit = True
                g = _box_gmin(a, v, bc, bh, j)
                if g < 0.0:
                    ps -= g
    return hit, ps


@numba.njit(cache=True, fastmath=False, inline="always")
def _polyline_cost(pts, sx, sy, sz, sr, smag, bc, bh, bmag, rel, a, v):  # pragma: no cover - compiled
    """(length, penetration, colliding segments) of the polyline ``pts (M, d)``, ``d <= 3`` (missing
    coordinates are 0); a segment with a NaN or inf end adds ``+inf`` to both sums and collides."""
    M, d = pts.shape
    lsum = 0.0
    psum = 0.0
    nc = 0
    x0 = pts[0, 0]
    y0 = pts[0, 1] if d > 1 else 0.0
    z0 = pts[0, 2] if d > 2 else 0.0
    fin0 = x0 - x0 == 0.0 and y0 - y0 == 0.0 and z0 - z0 == 0.0  # False for NaN and inf
    for m in range(M - 1):
        x1 = pts[m + 1, 0]
        y1 = pts[m + 1, 1] if d > 1 else 0.0
        z1 = pts[m + 1, 2] if d > 2 else 0.0
        fin1 = x1 - x1 == 0.0 and y1 - y1 == 0.0 and z1 - z1 == 0.0
        if not (fin0 and fin1):
            lsum += _INF
            psum += _INF
            nc += 1
        else:
            lsum += math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2)
            hit, ps = _segment_cost(x0, y0, z0, x1, y1, z1, d, sx, sy, sz, sr, smag, bc, bh, bmag, rel, a, v)
            psum += ps
            if hit:
                nc += 1
        x0 = x1
        y0 = y1
        z0 = z1
        fin0 = fin1
    return lsum, psum, nc


@numba.njit(cache=True, fastmath=False)
def _path_costs_kernel(paths, sx, sy, sz, sr, smag, bc, bh, bmag, rel,
                       length, pen, ncol):  # pragma: no cover - compiled
    """One pass over all segments of all paths ``(P, M, d)``."""
    P, M, d = paths.shape
    a = np.zeros(d)  # box helpers take small arrays
    v = np.zeros(d)
    for p in range(P):
        length[p], pen[p], ncol[p] = _polyline_cost(paths[p], sx, sy, sz, sr, smag, bc, bh, bmag, rel, a, v)


def path_costs(paths: np.ndarray, obs: Obstacles) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Numba implementation of :func:`armplan.geometry.path_costs` (arguments already checked)."""
    P, M, d = paths.shape
    if M < 2 or d > 3:  # trivial, or a dimension the kernel has no slots for: the reference
        return distance.path_costs(paths, obs)
    paths = np.ascontiguousarray(paths, dtype=np.float64)
    if not paths.flags.writeable:
        paths = paths.copy()  # a read-only array is another numba type: one more compilation
    length = np.empty(P)
    pen = np.empty(P)
    ncol = np.empty(P, dtype=np.int64)
    ka = obs.kernel_arrays
    sx, sy, sz, sr, smag, bc, bh, bmag = ka.sx, ka.sy, ka.sz, ka.sr, ka.smag, ka.bc, ka.bh, ka.bmag
    _path_costs_kernel(paths, sx, sy, sz, sr, smag, bc, bh, bmag, REL_TOL, length, pen, ncol)
    return length, pen, ncol


@numba.njit(cache=True, fastmath=False)
def _columns(sc, d):  # pragma: no cover - compiled
    S = sc.shape[0]
    scx = np.zeros(S)
    scy = np.zeros(S)
    scz = np.zeros(S)
    for s in range(S):
        scx[s] = sc[s, 0]
        if d > 1:
            scy[s] = sc[s, 1]
        if d > 2:
            scz[s] = sc[s, 2]
    return scx, scy, scz


@numba.njit(cache=True, fastmath=False, inline="always")
def _sphere_move(dx, dy, dz, dist2, cx, cy, cz, target):  # pragma: no cover - compiled
    """The push-out of a point at ``c + (dx, dy, dz)`` (``dist2`` its squared distance) to distance
    ``target`` from the centre ``c`` along the same direction (+x from the centre itself)."""
    dist = math.sqrt(dist2)
    if dist > 0.0:
        f = target / dist
        return cx + dx * f, cy + dy * f, cz + dz * f
    return cx + target, cy, cz


@numba.njit(cache=True, fastmath=False, inline="always")
def _sphere_pass(px, py, pz, scx, scy, scz, sr, smag, rel, margin):  # pragma: no cover - compiled
    """One round of the push-out over the spheres, in order: returns the moved point and whether it moved."""
    moved = False
    pm = max(abs(px), abs(py), abs(pz))
    for s in range(sr.shape[0]):
        m = max(smag[s], pm)
        lim = sr[s] + rel * m
        dx = px - scx[s]
        if dx >= lim or -dx >= lim:  # exact early reject on one axis (most pairs)
            continue
        dy = py - scy[s]
        dz = pz - scz[s]
        dist2 = dx * dx + dy * dy + dz * dz
        if dist2 < lim * lim:  # squared first: the sqrt only for the few points inside
            moved = True
            px, py, pz = _sphere_move(dx, dy, dz, dist2, scx[s], scy[s], scz[s], sr[s] + margin * m)
            pm = max(abs(px), abs(py), abs(pz))
    return px, py, pz, moved


@numba.njit(cache=True, fastmath=False, inline="always")
def _sphere_pass_bf(px, py, pz, scx, scy, scz, sr, smag, rel, margin):  # pragma: no cover - compiled
    """:func:`_sphere_pass` with its reject folded into one test, for the lanes kernel (session 7).

    Same moves, same order, same arithmetic: there, sphere ``s`` moves the point iff
    ``not (|dx| >= lim) and dist2 < lim^2``. If ``lim > 0`` and ``|dx| >= lim`` then, rounding being
    monotone, ``fl(dx^2) >= fl(lim^2)`` and adding the other (non-negative) squares cannot lower it, so
    ``dist2 < lim^2`` is false: the first test only saved work. If ``lim <= 0`` the first test always
    rejects, and NaN fails every comparison in both forms. So the condition is
    ``dist2 < lim^2 and lim > 0``, computed without a branch; the one branch left is taken only where a
    point moves (the early reject was an unpredictable branch per sphere)."""
    moved = False
    pm = max(abs(px), abs(py), abs(pz))
    for s in range(sr.shape[0]):
        dx, dy, dz = px - scx[s], py - scy[s], pz - scz[s]
        dist2 = dx * dx + dy * dy + dz * dz
        m = max(smag[s], pm)
        lim = sr[s] + rel * m
        if (dist2 < lim * lim) & (lim > 0.0):  # & (not and): no branch but this one
            moved = True
            px, py, pz = _sphere_move(dx, dy, dz, dist2, scx[s], scy[s], scz[s], sr[s] + margin * m)
            pm = max(abs(px), abs(py), abs(pz))
    return px, py, pz, moved


@numba.njit(cache=True, fastmath=False)
def _push_rows(q, scx, scy, scz, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi):  # pragma: no cover
    """Repair the points ``q (n, d)`` in place: the numpy reference's sequence of moves (obstacles in
    order, up to ``passes`` rounds), then the clip to the bounds (serial, see armplan.backend)."""
    n, d = q.shape
    B = bh.shape[0]
    for i in range(n):
        for _ in range(passes):
            # coordinates in scalars (z = 0 in 2-D) so the sphere loop stays in registers
            px = q[i, 0]
            py = q[i, 1] if d > 1 else 0.0
            pz = q[i, 2] if d > 2 else 0.0
            px, py, pz, moved = _sphere_pass(px, py, pz, scx, scy, scz, sr, smag, rel, margin)
            q[i, 0] = px
            if d > 1:
                q[i, 1] = py
            if d > 2:
                q[i, 2] = pz
            for j in range(B):
                m = bmag[j]
                for k in range(d):
                    m = max(m, abs(q[i, k]))
                inside = True
                for k in range(d):
                    if not abs(q[i, k] - bc[j, k]) < bh[j, k] + rel * m:
                        inside = False
                        break
                if inside:
                    moved = True
                    kk = 0
                    best = np.inf
                    for k in range(d):
                        depth = bh[j, k] - abs(q[i, k] - bc[j, k])
                        if depth < best:
                            best = depth
                            kk = k
                    sign = 1.0 if q[i, kk] - bc[j, kk] >= 0.0 else -1.0
                    q[i, kk] = bc[j, kk] + sign * (bh[j, kk] + margin * m)
            if not moved:
                break
        for k in range(d):
            q[i, k] = min(max(q[i, k], lo[k]), hi[k])


@numba.njit(cache=True, fastmath=False)
def _push_out_kernel(q, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi):  # pragma: no cover
    _push_rows(q, *_columns(sc, q.shape[1]), sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi)


@numba.njit(cache=True, fastmath=False)
def _fused_kernel_ws(X, k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, do_repair,
                     length, pen, ncol, oob, Fw, Iw):  # pragma: no cover - compiled
    """Repair (in place, if ``do_repair``), decode and cost a population of flat vultures ``X (N, k * d)``.

    Per vulture: its waypoints repaired as :func:`_push_rows`, the path start -> waypoints -> goal
    costed exactly as :func:`_path_costs_kernel` (``length``, ``pen``, ``ncol``) and whether a
    waypoint leaves the bounds (``oob``). Raw terms only: the problem applies its weights.

    Worlds of spheres only (the paper's) go to :func:`_fused_lanes`, which computes the same numbers
    with the population in the vector lanes; boxes to :func:`_fused_rows`, one vulture at a time.
    ``Fw``, ``Iw``: the lanes kernel's workspace (:func:`lanes_workspace`; unused for boxes).
    """
    d = start.shape[0]
    scx, scy, scz = _columns(sc, d)
    if bh.shape[0] == 0 and d <= 3:
        _fused_lanes_ws(X, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, do_repair,
                        length, pen, ncol, oob, Fw, Iw)
    else:
        _fused_rows(X, k, start, goal, scx, scy, scz, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi,
                    do_repair, length, pen, ncol, oob)


@numba.njit(cache=True, fastmath=False)
def _fused_kernel(X, k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, do_repair,
                  length, pen, ncol, oob):  # pragma: no cover - compiled
    """:func:`_fused_kernel_ws` with a workspace of its own (one call)."""
    if bh.shape[0] == 0 and start.shape[0] <= 3:
        nf, ni = _lanes_sizes(X.shape[0], k)
    else:
        nf, ni = 0, 0
    _fused_kernel_ws(X, k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, do_repair,
                     length, pen, ncol, oob, np.empty(nf), np.empty(ni, dtype=np.int64))


@numba.njit(cache=True, fastmath=False)
def _fused_rows(X, k, start, goal, scx, scy, scz, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, do_repair,
                length, pen, ncol, oob):  # pragma: no cover - compiled
    """:func:`_fused_kernel` one vulture after the other (any world; the reference of :func:`_fused_lanes`)."""
    N = X.shape[0]
    d = start.shape[0]
    # serial: the threading policy of armplan.backend
    a = np.zeros(d)  # box scratch
    v = np.zeros(d)
    path = np.empty((k + 2, d))  # start, the vulture's waypoints, goal
    path[0] = start
    path[k + 1] = goal
    for p in range(N):
        if do_repair:
            W = X[p].reshape((k, d))
            fin = True
            for c in range(k * d):
                if not (X[p, c] - X[p, c] == 0.0):
                    fin = False
            if fin:  # a vulture with NaN is left as it is and scores +inf below
                _push_rows(W, scx, scy, scz, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi)
        finite = True
        inb = True
        for j in range(k):
            base = j * d
            for c in range(d):
                x = X[p, base + c]
                path[j + 1, c] = x
                if not (x - x == 0.0):
                    finite = False
                elif x < lo[c] or x > hi[c]:
                    inb = False
        if not finite:  # as the reference: infinite length and penetration, colliding, not in bounds
            length[p] = _INF
            pen[p] = _INF
            ncol[p] = k + 1
            oob[p] = True
            continue
        length[p], pen[p], ncol[p] = _polyline_cost(path, scx, scy, scz, sr, smag, bc, bh, bmag, rel, a, v)
        oob[p] = not inb


#: spheres per candidate bit mask in :func:`_fused_lanes` (an int64 holds 32 bits without sign trouble)
_CHUNK = 32


@numba.njit(cache=True, fastmath=False, inline="always")
def _clip_point(P, q, d, lo, hi):  # pragma: no cover - compiled
    """The push-out's final clip of point ``q`` of :func:`_fused_lanes` (``np.clip`` order: max, then min)."""
    for c in range(d):
        P[c, q] = min(max(P[c, q], lo[c]), hi[c])


@numba.njit(cache=True, fastmath=False, inline="always")
def _finite_lanes_max(ax, ay, az, m, N, bad, acc):  # pragma: no cover - compiled
    """max over the finite vultures i (``bad[i] == 0``) of ``max(|ax[q]|, |ay[q]|, |az[q]|)`` over their
    points ``q = j * N + i``, ``j < m``; 0 if none. ``acc``: (N,) scratch.

    One accumulator per lane, so that the loop vectorises (a single running maximum is a serial chain:
    1.3 ms of a paper run in session 7's profile). A NaN never replaces an accumulator (``v > a`` is
    false), and the rows that hold one are left out at the end, so the value is the scalar loop's
    ``max`` over the same finite numbers."""
    uN = numba.uint64(N)
    for i in range(uN):
        acc[i] = 0.0
    o = numba.uint64(0)
    for _ in range(m):
        for i in range(uN):
            v = max(abs(ax[o + i]), abs(ay[o + i]), abs(az[o + i]))
            acc[i] = v if v > acc[i] else acc[i]
        o += uN
    best = 0.0
    for i in range(N):
        if bad[i] == 0 and acc[i] > best:
            best = acc[i]
    return best


@numba.njit(cache=True, fastmath=False, inline="always")
def _slabs32(cx, cy, cz, r, smag, rel, amax):  # pragma: no cover - compiled
    """The float32 slabs of one sphere for the pre-filter of :func:`_fused_lanes_ws` (its proof there):
    per axis ``(f32(c - rc - dl), f32(c + rc + dl))``."""
    rc = r + rel * max(amax, smag)
    dl = _DL32 * (amax + abs(cx) + abs(cy) + abs(cz) + abs(rc)) + 1e-37
    return (np.float32(cx - rc - dl), np.float32(cx + rc + dl), np.float32(cy - rc - dl), np.float32(cy + rc + dl),
            np.float32(cz - rc - dl), np.float32(cz + rc + dl))


@numba.njit(cache=True, fastmath=False, inline="always")
def _slabs32p(s, s1, scx, scy, scz, sr, smag, rel, amax):  # pragma: no cover - compiled
    """:func:`_slabs32` of sphere ``s``, or empty slabs ``(+inf, -inf)`` (no finite box meets them) for
    a padding slot ``s >= s1``."""
    if s < s1:
        return _slabs32(scx[s], scy[s], scz[s], sr[s], smag[s], rel, amax)
    e, f = np.float32(_INF), np.float32(-_INF)
    return e, f, e, f, e, f


@numba.njit(cache=True, fastmath=False, inline="always")
def _small32(pmax, sr, smag):  # pragma: no cover - compiled
    """Whether the float32 repair pre-filter's proof holds here (no overflow, no float32 underflow of its
    threshold): every coordinate and sphere within 1e18, every radius at least 1e-9."""
    ok = pmax <= 1e18
    for s in range(sr.shape[0]):
        ok &= (smag[s] <= 1e18) & (sr[s] >= 1e-9)
    return ok


@numba.njit(cache=True, fastmath=False, inline="always")
def _circle32p(s, S, scx, scy, scz, sr, smag, rel, pmax):  # pragma: no cover - compiled
    """``(f32(cx), f32(cy), L)`` of sphere ``s`` for the float32 repair pre-filter of :func:`_fused_lanes_ws`
    (1-D and 2-D, under :func:`_small32`), or ``(0, 0, -inf)`` (nothing passes) for a padding slot ``s >= S``.

    The exact test it stands for (:func:`_sphere_pass_bf` on the waypoint ``p`` as it is): ``fl(dx^2 + dy^2)
    < fl(lim_p^2)``, ``lim_p = r + rel max(smag, max|p|) <= lim = r + rel max(smag, pmax)``; it implies
    ``rho = |p - c| < lim (1 + 2^-50)`` in real numbers (u = 2^-53 per rounding). In float32 (v = 2^-24 per
    rounding, normal range: |p|, |c| <= 1e18 and the squares below 4e36; every absolute underflow error
    < 2^-147): ``DX = f32(f32(px) - f32(cx))`` is within ``(1 + v)(|px - cx| + v (|px| + |cx|) + 2^-149)``,
    so ``sqrt(f32(f32(DX^2) + f32(DY^2))) <= (1 + v)^3 (rho + v (2 pmax + |c|_1) + 2^-148) < lim + dl / 2``
    with ``dl = 2^-20 (pmax + |c|_1 + lim) + 1e-37``. The threshold ``L = f32((lim + dl)^2 (1 + 2^-22))`` is
    above ``fl((lim + dl)^2) >= (lim + dl)^2 (1 - 4u) > (lim + dl / 2)^2`` (as ``dl >= 2^-20 lim`` and
    ``lim >= 1e-9`` keeps it normal), so every waypoint the exact test moves passes ``D < L``; NaN fails
    (a vulture with NaN is not repaired anyway)."""
    if s >= S:
        return np.float32(0.0), np.float32(0.0), np.float32(-_INF)
    cx, cy = scx[s], scy[s]
    lim = sr[s] + rel * max(smag[s], pmax)
    dl = _DL32 * (pmax + abs(cx) + abs(cy) + abs(scz[s]) + lim) + 1e-37
    t = lim + dl
    return np.float32(cx), np.float32(cy), np.float32(t * t * (1.0 + 2.0 ** -22))


@numba.njit(cache=True, fastmath=False, inline="always")
def _slabs2p(s, s1, scx, scy, scz, sr, smag, rel, amax):  # pragma: no cover - compiled
    """The x and y slabs of :func:`_slabs32p` (1-D and 2-D)."""
    xa, xb, ya, yb, _, _ = _slabs32p(s, s1, scx, scy, scz, sr, smag, rel, amax)
    return xa, xb, ya, yb


#: relative margin of the float32 pre-filter (2^-20: four times the two float32 roundings it covers)
_DL32 = 2.0 ** -20


@numba.njit(cache=True, fastmath=False)
def _lanes_sizes(N, k):  # pragma: no cover - compiled
    """Workspace lengths (float64, int64) of :func:`_fused_lanes_ws` for ``N`` paths of ``k`` waypoints
    (session 7: no room for candidate pairs any more, they are tested where they are found)."""
    M = k + 2
    Q = (M - 1) * N
    return 3 * M * N + 12 * Q + 2 * N, 3 * N + k * N + 2 * Q


def lanes_workspace(n: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """A workspace ``(Fw, Iw)`` of :func:`_fused_kernel_ws`, reused call after call.

    Parameters
    ----------
    n, k : int
        Vultures per population, waypoints per vulture.
    """
    nf, ni = _lanes_sizes(int(n), int(k))
    return np.empty(nf), np.empty(ni, dtype=np.int64)


@numba.njit(cache=True, fastmath=False)
def _fused_lanes(X, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, do_repair,
                 length, pen, ncol, oob):  # pragma: no cover - compiled
    """:func:`_fused_rows` for worlds of spheres only, with the population in the vector lanes
    (:func:`_fused_lanes_ws` in a workspace of its own: one call)."""
    nf, ni = _lanes_sizes(X.shape[0], k)
    _fused_lanes_ws(X, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, do_repair,
                    length, pen, ncol, oob, np.empty(nf), np.empty(ni, dtype=np.int64))


@numba.njit(cache=True, fastmath=False)
def _fused_lanes_ws(X, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, do_repair,
                    length, pen, ncol, oob, Fw, Iw):  # pragma: no cover - compiled
    """:func:`_fused_lanes` in the workspace ``Fw`` (float64), ``Iw`` (int64) of :func:`lanes_workspace`.

    Session 6: every array of a call lives in the workspace, which a run allocates once (the fused
    AVOA loop calls this ~1 000 times per run), and the loops index the flat arrays with unsigned
    offsets instead of taking per-row views: a view costs a reference-count round trip (~7 ns, about
    200 of them per call), and an unsigned index has no negative-index wraparound, so the loops still
    vectorise. Nothing is read from the workspace before it is written in the same call.

    Session 7 (docs/avoa.md "Session 7"): the vector loops test four spheres per pass over the points
    (one load of a point for four tests) with one tolerance per sphere, grown to the population's
    largest coordinate, so they only pre-filter: every pair they keep goes through the exact bounding
    box reject, then the exact distance test and penetration term right where the mask is read (no
    pair columns: the stores cost more than the pair loop they fed); the population maxima use one
    accumulator per lane.

    Why: about 96 % of the (segment, sphere) pairs and 88 % of the (waypoint, sphere) pairs of a
    CC-AVOA run are settled by the exact early rejects, and one vulture at a time those rejects are
    unpredictable branches. Here the paths live as flat coordinate arrays ``P[c]``, point ``j`` of
    vulture ``i`` at ``j * N + i``, so that for each sphere ONE branch-free loop over every waypoint
    (or segment) of the whole population, which LLVM vectorises, answers "can this sphere matter
    here?" with a test that keeps every pair the exact test could keep (the tolerance grown to the
    population's largest coordinate, and fewer conditions). Only the pairs it keeps run the exact
    scalar code of :func:`_fused_rows`, in the same order, so the results are the same bits
    (``tests/geometry/test_fast_lanes.py``):

    - push-out: a waypoint that no sphere can move in the first round is left as it is (the rounds
      after an unmoved one repeat it; the clip changes only coordinates outside the bounds); any other
      runs :func:`_sphere_pass` (as :func:`_sphere_pass_bf`) from its start and the clip, exactly as one
      vulture at a time;
    - costs: a segment's candidate spheres are taken in increasing order (the bits of a mask) through
      :func:`_segment_cost`'s own bounding-box reject and distance test, so penetration sums add the
      same terms in the same order; a pair left out would have added nothing (the pre-filter drops a
      pair only if the exact reject drops it: see the proof at the loops).

    Vultures with a NaN or inf coordinate are not repaired and score as in :func:`_fused_rows`; they
    are left out of the population-wide bounds (their numbers are overwritten anyway).
    """
    N = X.shape[0]
    uN = numba.uint64(N)
    d = start.shape[0]
    S = sr.shape[0]
    M = k + 2
    n = k * N  # waypoints
    Q = (M - 1) * N  # segments: point q -> point q + N
    MN = M * N
    P = Fw[:3 * MN].reshape((3, MN))  # z (and y) stay 0 in lower dimensions, as in the scalar code
    px, py, pz = P[0], P[1], P[2]
    G = Fw[3 * MN:3 * MN + 8 * Q].reshape((8, Q))  # per segment: length, |end|_inf, bounding box
    ps = Fw[3 * MN + 8 * Q:3 * MN + 9 * Q]
    sums = Fw[3 * MN + 9 * Q:3 * MN + 9 * Q + 2 * N]
    bad = Iw[:N]  # vulture has a NaN or inf coordinate
    need = Iw[N:N + n].view(np.int32)[:n]  # int, not bool: a bool |= does not vectorise
    bits = Iw[N + n:N + n + Q]
    hit = Iw[N + n + Q:N + n + 2 * Q]
    out = Iw[N + n + 2 * Q:2 * N + n + 2 * Q]
    nc = Iw[2 * N + n + 2 * Q:3 * N + n + 2 * Q]
    for c in range(d, 3):
        Pc = P[c]
        for q in range(MN):
            Pc[q] = 0.0
    for i in range(N):
        bad[i] = 0
    for j in range(k):
        for c in range(d):
            o = numba.uint64((j + 1) * N)
            col = j * d + c
            Pc = P[c]
            for i in range(uN):
                x = X[i, col]
                Pc[o + i] = x
                bad[i] |= np.int64(not (x - x == 0.0))  # x - x is NaN for NaN and inf
    for c in range(d):
        Pc = P[c]
        a, b = start[c], goal[c]
        o = numba.uint64((M - 1) * N)
        for i in range(uN):
            Pc[i] = a
            Pc[o + i] = b
    three = d > 2
    if do_repair:  # a vulture with NaN is left as it is and scores +inf below
        # views from 0: loops from 0 over views are what LLVM vectorises (a loop from an offset keeps
        # numba's negative-index wraparound branch)
        wx, wy, wz = px[N:N + n], py[N:N + n], pz[N:N + n]
        # (in 1-D/2-D without the zero z: max(a, 0) == a for a >= 0, and rows with NaN are left out)
        pmax = _finite_lanes_max(wx, wy, wz if three else wy, k, N, bad, sums[:N])
        if not three and _small32(pmax, sr, smag):
            # session 8: in 1-D and 2-D the test runs in float32 (8 lanes) against a threshold with a
            # proven margin (_circle32p), eight spheres per pass (padded)
            W32 = Fw[3 * MN + 9 * Q + 2 * N:3 * MN + 9 * Q + 2 * N + n].view(np.float32)
            vx32, vy32 = W32[:n], W32[n:]
            for q in range(n):
                vx32[q], vy32[q] = np.float32(wx[q]), np.float32(wy[q])
                need[q] = 0
            for s in range(0, S, 8):
                cx0, cy0, l0 = _circle32p(s, S, scx, scy, scz, sr, smag, rel, pmax)
                cx1, cy1, l1 = _circle32p(s + 1, S, scx, scy, scz, sr, smag, rel, pmax)
                cx2, cy2, l2 = _circle32p(s + 2, S, scx, scy, scz, sr, smag, rel, pmax)
                cx3, cy3, l3 = _circle32p(s + 3, S, scx, scy, scz, sr, smag, rel, pmax)
                cx4, cy4, l4 = _circle32p(s + 4, S, scx, scy, scz, sr, smag, rel, pmax)
                cx5, cy5, l5 = _circle32p(s + 5, S, scx, scy, scz, sr, smag, rel, pmax)
                cx6, cy6, l6 = _circle32p(s + 6, S, scx, scy, scz, sr, smag, rel, pmax)
                cx7, cy7, l7 = _circle32p(s + 7, S, scx, scy, scz, sr, smag, rel, pmax)
                for q in range(n):
                    x, y = vx32[q], vy32[q]
                    e0, f0, e1, f1 = x - cx0, y - cy0, x - cx1, y - cy1
                    e2, f2, e3, f3 = x - cx2, y - cy2, x - cx3, y - cy3
                    e4, f4, e5, f5 = x - cx4, y - cy4, x - cx5, y - cy5
                    e6, f6, e7, f7 = x - cx6, y - cy6, x - cx7, y - cy7
                    need[q] |= np.int32((e0 * e0 + f0 * f0 < l0) | (e1 * e1 + f1 * f1 < l1)
                                        | (e2 * e2 + f2 * f2 < l2) | (e3 * e3 + f3 * f3 < l3)
                                        | (e4 * e4 + f4 * f4 < l4) | (e5 * e5 + f5 * f5 < l5)
                                        | (e6 * e6 + f6 * f6 < l6) | (e7 * e7 + f7 * f7 < l7))
        else:
            for q in range(n):
                need[q] = 0
            s4 = S - S % 4
            for s in range(0, s4, 4):  # four spheres per pass: a waypoint is loaded once for four tests
                cx0, cx1, cx2, cx3 = scx[s], scx[s + 1], scx[s + 2], scx[s + 3]
                cy0, cy1, cy2, cy3 = scy[s], scy[s + 1], scy[s + 2], scy[s + 3]
                cz0, cz1, cz2, cz3 = scz[s], scz[s + 1], scz[s + 2], scz[s + 3]
                l0 = sr[s] + rel * max(smag[s], pmax)  # as below, per sphere
                l1 = sr[s + 1] + rel * max(smag[s + 1], pmax)
                l2 = sr[s + 2] + rel * max(smag[s + 2], pmax)
                l3 = sr[s + 3] + rel * max(smag[s + 3], pmax)
                l0, l1, l2, l3 = l0 * l0, l1 * l1, l2 * l2, l3 * l3
                if three:
                    for q in range(n):
                        x, y, z = wx[q], wy[q], wz[q]
                        dx0, dy0, dz0 = x - cx0, y - cy0, z - cz0
                        dx1, dy1, dz1 = x - cx1, y - cy1, z - cz1
                        dx2, dy2, dz2 = x - cx2, y - cy2, z - cz2
                        dx3, dy3, dz3 = x - cx3, y - cy3, z - cz3
                        need[q] |= np.int32((dx0 * dx0 + dy0 * dy0 + dz0 * dz0 < l0)
                                            | (dx1 * dx1 + dy1 * dy1 + dz1 * dz1 < l1)
                                            | (dx2 * dx2 + dy2 * dy2 + dz2 * dz2 < l2)
                                            | (dx3 * dx3 + dy3 * dy3 + dz3 * dz3 < l3))
                else:
                    for q in range(n):
                        x, y = wx[q], wy[q]
                        dx0, dy0 = x - cx0, y - cy0
                        dx1, dy1 = x - cx1, y - cy1
                        dx2, dy2 = x - cx2, y - cy2
                        dx3, dy3 = x - cx3, y - cy3
                        need[q] |= np.int32((dx0 * dx0 + dy0 * dy0 < l0) | (dx1 * dx1 + dy1 * dy1 < l1)
                                            | (dx2 * dx2 + dy2 * dy2 < l2) | (dx3 * dx3 + dy3 * dy3 < l3))
            for s in range(s4, S):
                cx, cy, cz = scx[s], scy[s], scz[s]
                lim = sr[s] + rel * max(smag[s], pmax)  # >= _sphere_pass's lim for every repaired point
                lim2 = lim * lim
                if three:
                    for q in range(n):
                        dx, dy, dz = wx[q] - cx, wy[q] - cy, wz[q] - cz
                        need[q] |= np.int32(dx * dx + dy * dy + dz * dz < lim2)
                else:  # dz = 0: the same sum without the zero term
                    for q in range(n):
                        dx, dy = wx[q] - cx, wy[q] - cy
                        need[q] |= np.int32(dx * dx + dy * dy < lim2)
        wk = out  # per waypoint row: 1 where a finite vulture's waypoint needs a pass or the clip
        for j in range(k):
            o = numba.uint64((j + 1) * N)
            for i in range(uN):
                wk[i] = np.int64(need[o - uN + i]) & np.int64(bad[i] == 0)
            for c in range(d):
                Pc = P[c]
                a, b = lo[c], hi[c]
                for i in range(uN):
                    x = Pc[o + i]
                    wk[i] |= np.int64((x < a) | (x > b)) & np.int64(bad[i] == 0)
            anyw = 0
            for i in range(uN):
                anyw |= wk[i]
            if anyw == 0:  # session 8: a row without work is skipped (7 of 20 in a paper run)
                continue
            for i in range(N):
                if wk[i] == 0:
                    continue
                q = (j + 1) * N + i
                if need[q - N] != 0:
                    x, y, z = px[q], py[q], pz[q]
                    for _ in range(passes):
                        x, y, z, moved = _sphere_pass_bf(x, y, z, scx, scy, scz, sr, smag, rel, margin)
                        if not moved:
                            break
                    px[q], py[q], pz[q] = x, y, z
                _clip_point(P, q, d, lo, hi)
                for c in range(d):
                    X[i, j * d + c] = P[c, q]
    seg, amag = G[0], G[1]
    ax, ay, az = px[:Q], py[:Q], pz[:Q]
    bx, by, bz = px[N:], py[N:], pz[N:]
    F32 = Fw[3 * MN + 9 * Q + 2 * N:3 * MN + 12 * Q + 2 * N].view(np.float32)
    fxl, fxh, fyl, fyh, fzl, fzh = F32[:Q], F32[Q:2 * Q], F32[2 * Q:3 * Q], F32[3 * Q:4 * Q], F32[4 * Q:5 * Q], F32[5 * Q:]
    # Session 8: one loop writes the segments' lengths, |end|_inf and their float32 boxes (the float64 boxes
    # are recomputed where the pairs read them: min/max of the same two numbers); in 1-D and 2-D without
    # the z terms, which are exact zeros there: s + 0.0 == s for every s >= 0 (and NaN stays NaN), and
    # max(a, 0.0) == a for a >= 0 (a NaN vulture's numbers are overwritten at the end anyway)
    if three:
        for q in range(Q):
            x0, y0, z0, x1, y1, z1 = ax[q], ay[q], az[q], bx[q], by[q], bz[q]
            seg[q] = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2)
            amag[q] = max(max(abs(x0), abs(y0), abs(z0)), max(abs(x1), abs(y1), abs(z1)))
            fxl[q], fxh[q] = np.float32(min(x0, x1)), np.float32(max(x0, x1))
            fyl[q], fyh[q] = np.float32(min(y0, y1)), np.float32(max(y0, y1))
            fzl[q], fzh[q] = np.float32(min(z0, z1)), np.float32(max(z0, z1))
            ps[q] = 0.0
            hit[q] = 0
    else:
        for q in range(Q):
            x0, y0, x1, y1 = ax[q], ay[q], bx[q], by[q]
            seg[q] = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2)
            amag[q] = max(max(abs(x0), abs(y0)), max(abs(x1), abs(y1)))
            fxl[q], fxh[q] = np.float32(min(x0, x1)), np.float32(max(x0, x1))
            fyl[q], fyh[q] = np.float32(min(y0, y1)), np.float32(max(y0, y1))
            ps[q] = 0.0
            hit[q] = 0
    # Session 7: the vector loops below only PRE-filter; the exact bounding-box reject of _segment_cost
    # runs on every pair they keep (in the compaction). They work in float32 (8 lanes instead of 4) on
    # the segments' boxes rounded to nearest, against one slab per sphere and axis,
    # [f32(c - rc - dl), f32(c + rc + dl)] with rc = r + rel max(amax, smag) >= rt = r + rel max(amag[q],
    # smag) (amax: the largest amag of the finite vultures' finite segments; rel >= 0, as the repair's
    # pre-filter assumes) and the margin dl = 2^-20 (amax + |c|_1 + |rc|) + 1e-37. Proof that a pair they
    # drop, the exact reject drops too (say f32(xh) < f32(c - rc - dl)): |xh| <= amax, so the two roundings
    # to float32 move each side by at most 2^-24 of its size (plus 2^-149 below the normal range) and the
    # float64 sum by 2^-52, together less than dl / 4; hence xh < c - rc - dl/2 in real numbers, and
    # fl(c - xh) > rc >= rt. Overflow to +-inf keeps the direction; NaN fails every comparison (kept). In
    # 2-D the z terms are dropped (fewer conditions only keep more); four spheres per pass.
    amax = _finite_lanes_max(amag, amag, amag, M - 1, N, bad, sums[:N])
    bits32 = bits.view(np.int32)[:Q]  # a 32-sphere chunk's mask (bit 31 is the int32 sign: read as unsigned)
    lst = bits.view(np.int32)[Q:2 * Q]  # the segments with a candidate (2-D pair loop)
    for s0 in range(0, S, _CHUNK):
        for q in range(Q):
            bits32[q] = 0
        s1 = min(S, s0 + _CHUNK)
        # session 8: whole groups (4 spheres per pass in 3-D, 8 in 2-D), the last one padded with empty
        # slabs; a padded slot's bit is masked off where the masks are read (a NaN box keeps it)
        if three:
            for s in range(s0, s1, 4):
                b = s - s0
                xa0, xb0, ya0, yb0, za0, zb0 = _slabs32p(s, s1, scx, scy, scz, sr, smag, rel, amax)
                xa1, xb1, ya1, yb1, za1, zb1 = _slabs32p(s + 1, s1, scx, scy, scz, sr, smag, rel, amax)
                xa2, xb2, ya2, yb2, za2, zb2 = _slabs32p(s + 2, s1, scx, scy, scz, sr, smag, rel, amax)
                xa3, xb3, ya3, yb3, za3, zb3 = _slabs32p(s + 3, s1, scx, scy, scz, sr, smag, rel, amax)
                for q in range(Q):
                    a0, a1, a2, a3, a4, a5 = fxl[q], fxh[q], fyl[q], fyh[q], fzl[q], fzh[q]
                    k0 = not ((a1 < xa0) | (a0 > xb0) | (a3 < ya0) | (a2 > yb0) | (a5 < za0) | (a4 > zb0))
                    k1 = not ((a1 < xa1) | (a0 > xb1) | (a3 < ya1) | (a2 > yb1) | (a5 < za1) | (a4 > zb1))
                    k2 = not ((a1 < xa2) | (a0 > xb2) | (a3 < ya2) | (a2 > yb2) | (a5 < za2) | (a4 > zb2))
                    k3 = not ((a1 < xa3) | (a0 > xb3) | (a3 < ya3) | (a2 > yb3) | (a5 < za3) | (a4 > zb3))
                    bits32[q] |= (np.int32(k0) | (np.int32(k1) << 1) | (np.int32(k2) << 2) | (np.int32(k3) << 3)) << b
        else:
            for s in range(s0, s1, 8):
                b = s - s0
                xa0, xb0, ya0, yb0 = _slabs2p(s, s1, scx, scy, scz, sr, smag, rel, amax)
                xa1, xb1, ya1, yb1 = _slabs2p(s + 1, s1, scx, scy, scz, sr, smag, rel, amax)
                xa2, xb2, ya2, yb2 = _slabs2p(s + 2, s1, scx, scy, scz, sr, smag, rel, amax)
                xa3, xb3, ya3, yb3 = _slabs2p(s + 3, s1, scx, scy, scz, sr, smag, rel, amax)
                xa4, xb4, ya4, yb4 = _slabs2p(s + 4, s1, scx, scy, scz, sr, smag, rel, amax)
                xa5, xb5, ya5, yb5 = _slabs2p(s + 5, s1, scx, scy, scz, sr, smag, rel, amax)
                xa6, xb6, ya6, yb6 = _slabs2p(s + 6, s1, scx, scy, scz, sr, smag, rel, amax)
                xa7, xb7, ya7, yb7 = _slabs2p(s + 7, s1, scx, scy, scz, sr, smag, rel, amax)
                for q in range(Q):
                    a0, a1, a2, a3 = fxl[q], fxh[q], fyl[q], fyh[q]
                    k0 = not ((a1 < xa0) | (a0 > xb0) | (a3 < ya0) | (a2 > yb0))
                    k1 = not ((a1 < xa1) | (a0 > xb1) | (a3 < ya1) | (a2 > yb1))
                    k2 = not ((a1 < xa2) | (a0 > xb2) | (a3 < ya2) | (a2 > yb2))
                    k3 = not ((a1 < xa3) | (a0 > xb3) | (a3 < ya3) | (a2 > yb3))
                    k4 = not ((a1 < xa4) | (a0 > xb4) | (a3 < ya4) | (a2 > yb4))
                    k5 = not ((a1 < xa5) | (a0 > xb5) | (a3 < ya5) | (a2 > yb5))
                    k6 = not ((a1 < xa6) | (a0 > xb6) | (a3 < ya6) | (a2 > yb6))
                    k7 = not ((a1 < xa7) | (a0 > xb7) | (a3 < ya7) | (a2 > yb7))
                    lo4 = np.int32(k0) | (np.int32(k1) << 1) | (np.int32(k2) << 2) | (np.int32(k3) << 3)
                    hi4 = np.int32(k4) | (np.int32(k5) << 1) | (np.int32(k6) << 2) | (np.int32(k7) << 3)
                    bits32[q] |= (lo4 | (hi4 << 4)) << b
        vm = (np.int64(1) << (s1 - s0)) - 1  # this chunk's real spheres
        # the pairs the pre-filter keeps, sphere by sphere in increasing order for each segment:
        # _segment_cost's exact reject, then its distance test and penetration term, added in its order
        if three:
            for q in range(Q):
                m = np.int64(bits32[q]) & vm
                if m == 0:
                    continue
                x0, y0, z0, x1, y1, z1 = ax[q], ay[q], az[q], bx[q], by[q], bz[q]
                vx, vy, vz = x1 - x0, y1 - y0, z1 - z0
                vv = vx * vx + vy * vy + vz * vz
                am = amag[q]
                gxl, gxh, gyl, gyh = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
                gzl, gzh = min(z0, z1), max(z0, z1)
                h = hit[q]
                acc = ps[q]
                while m != 0:
                    s = s0 + trailing_zeros(m)
                    m &= m - 1
                    cx, cy, cz, r = scx[s], scy[s], scz[s], sr[s]
                    rt = r + rel * max(am, smag[s])
                    # the exact reject (the pre-filter's tolerance is larger: nearly always passed)
                    if (cx - gxh > rt or gxl - cx > rt or cy - gyh > rt or gyl - cy > rt or cz - gzh > rt
                            or gzl - cz > rt):
                        continue
                    d2 = _sphere_d2(x0, y0, z0, vx, vy, vz, vv, cx, cy, cz)
                    h |= np.int64(d2 < rt * rt)
                    acc += r - math.sqrt(d2) if d2 < r * r else 0.0  # adding 0.0 leaves a sum >= 0 as it is
                hit[q] = h
                ps[q] = acc
        else:  # z = 0: the reject's z terms are 0 > rt (false: r > 0), _sphere_d2's add exact zeros
            nq = 0
            for q in range(Q):  # the segments with a candidate, in order, without a branch
                lst[nq] = q
                nq += np.int64((bits32[q] & vm) != 0)
            for t in range(nq):
                q = lst[t]
                m = np.int64(bits32[q]) & vm
                x0, y0, x1, y1 = ax[q], ay[q], bx[q], by[q]
                vx, vy = x1 - x0, y1 - y0
                vv = vx * vx + vy * vy
                am = amag[q]
                gxl, gxh, gyl, gyh = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
                h = hit[q]
                acc = ps[q]
                while m != 0:
                    s = s0 + trailing_zeros(m)
                    m &= m - 1
                    cx, cy, r = scx[s], scy[s], sr[s]
                    rt = r + rel * max(am, smag[s])
                    if cx - gxh > rt or gxl - cx > rt or cy - gyh > rt or gyl - cy > rt:
                        continue
                    d2 = _sphere_d2_2d(x0, y0, vx, vy, vv, cx, cy)
                    h |= np.int64(d2 < rt * rt)
                    acc += r - math.sqrt(d2) if d2 < r * r else 0.0
                hit[q] = h
                ps[q] = acc
    lsum, psum = sums[:N], sums[N:]
    for i in range(N):
        lsum[i] = 0.0
        psum[i] = 0.0
        nc[i] = 0
        out[i] = 0
    for j in range(M - 1):  # in segment order, as _polyline_cost adds them
        o = numba.uint64(j * N)
        for i in range(uN):
            lsum[i] += seg[o + i]
            psum[i] += ps[o + i]
            nc[i] += hit[o + i]
    for j in range(k):
        o = numba.uint64((j + 1) * N)
        for c in range(d):
            Pc = P[c]
            a, b = lo[c], hi[c]
            for i in range(uN):
                x = Pc[o + i]
                bad[i] |= np.int64(not (x - x == 0.0))
                out[i] |= np.int64((x < a) | (x > b))
    for i in range(N):
        if bad[i] != 0:  # as the reference: infinite length and penetration, colliding, not in bounds
            length[i] = _INF
            pen[i] = _INF
            ncol[i] = k + 1
            oob[i] = True
        else:
            length[i] = lsum[i]
            pen[i] = psum[i]
            ncol[i] = nc[i]
            oob[i] = out[i] != 0

def _push_args(obs: Obstacles) -> tuple[np.ndarray, ...]:
    ka = obs.kernel_arrays
    return ka.sc, ka.sr, ka.smag, ka.bc, ka.bh, ka.bmag


def push_out_points(q: np.ndarray, obs: Obstacles, lo: np.ndarray, hi: np.ndarray, passes: int,
                    margin: float) -> np.ndarray:
    """Numba implementation of :func:`armplan.geometry.push_out` on points ``q (n, d)`` (checked; edited
    in place). Points with a NaN or inf coordinate go to the reference, which the kernel does not cover."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    if not np.isfinite(q).all():
        return distance.push_out_points(q, obs, lo, hi, passes, margin)
    _push_out_kernel(q, *_push_args(obs), REL_TOL, margin, int(passes), np.array(lo, dtype=np.float64),
                     np.array(hi, dtype=np.float64))
    return q


def fused_costs(X: np.ndarray, k: int, start: np.ndarray, goal: np.ndarray, obs: Obstacles, lo: np.ndarray,
                hi: np.ndarray, repair: bool, passes: int, margin: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Repair ``X (N, k * d)`` in place (if ``repair``) and cost its paths in one kernel call.

    Returns ``(length, penetration, n_colliding, out_of_bounds)``, each ``(N,)``: the terms of
    :func:`path_costs` for the paths start -> waypoints -> goal plus whether a waypoint leaves
    ``[lo, hi]``; :class:`~armplan.problems.point.PointProblem` turns them into its fitness.
    ``X`` must be a C-contiguous float64 array (it is edited in place); ``lo``, ``hi``, ``start``,
    ``goal`` float64 ``(d,)``.
    """
    n = len(X)
    length, pen, ncol, oob = np.empty(n), np.empty(n), np.empty(n, dtype=np.int64), np.empty(n, dtype=np.bool_)
    pa = _push_args(obs)
    if len(pa[4]) == 0 and len(start) <= 3:  # the lanes kernel (spheres only): this thread's workspace
        Fw, Iw = _thread_workspace(n, int(k))
    else:
        Fw, Iw = np.empty(0), np.empty(0, dtype=np.int64)
    _fused_kernel_ws(X, int(k), start, goal, *pa, REL_TOL, margin, int(passes), lo, hi, bool(repair),
                     length, pen, ncol, oob, Fw, Iw)
    return length, pen, ncol, oob


_WORKSPACES = threading.local()


def _thread_workspace(n: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The calling thread's :func:`lanes_workspace` for these sizes (a few kept per thread): a workspace
    allocated per call cost 45 ms per paper run against 33 ms reused (``benchmarks/lanes_replay.py``,
    2026-12-16 14:58, load ~9; 39 ms per call with glibc's trimming and mmap thresholds raised, so part
    of it is the allocator returning and re-mapping the pages call after call)."""
    cache = _WORKSPACES.__dict__.setdefault("cache", {})
    key = (n, k)
    ws = cache.get(key)
    if ws is None:
        if len(cache) >= 4:
            cache.clear()
        ws = cache[key] = lanes_workspace(n, k)
    return ws


@numba.njit(cache=True, fastmath=False)
def _segments_collide_kernel(a, b, sx, sy, sz, sr, smag, bc, bh, bmag, rel, out):  # pragma: no cover - compiled
    """``out[i]``: segment ``a[i] -> b[i]`` (``(n, d)``, finite, ``d <= 3``) enters an obstacle.

    The predicate of :func:`_segment_cost` (same tolerance, same operation order, so the same
    booleans as the reference), without the penetration and stopping at the first hit: a planner's
    free-space question, where most colliding segments are decided by one of the first obstacles.
    """
    n, d = a.shape
    S = sr.shape[0]
    B = bh.shape[0]
    av = np.zeros(d)
    vd = np.zeros(d)
    for i in range(n):
        x0, x1 = a[i, 0], b[i, 0]
        y0 = a[i, 1] if d > 1 else 0.0
        y1 = b[i, 1] if d > 1 else 0.0
        z0 = a[i, 2] if d > 2 else 0.0
        z1 = b[i, 2] if d > 2 else 0.0
        vx, vy, vz = x1 - x0, y1 - y0, z1 - z0
        vv = vx * vx + vy * vy + vz * vz
        amag = max(max(abs(x0), abs(y0), abs(z0)), max(abs(x1), abs(y1), abs(z1)))
        xl, xh, yl, yh, zl, zh = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1), min(z0, z1), max(z0, z1)
        hit = False
        for s in range(S):
            rt = sr[s] + rel * max(amag, smag[s])
            cx, cy, cz = sx[s], sy[s], sz[s]
            # the exact bounding-box reject of _segment_cost
            if cx - xh > rt or xl - cx > rt or cy - yh > rt or yl - cy > rt or cz - zh > rt or zl - cz > rt:
                continue
            ux, uy, uz = x0 - cx, y0 - cy, z0 - cz
            t = 0.0
            if vv > 0.0:
                t = min(max(-(ux * vx + uy * vy + uz * vz) / vv, 0.0), 1.0)
            wx, wy, wz = ux + t * vx, uy + t * vy, uz + t * vz
            if wx * wx + wy * wy + wz * wz < rt * rt:
                hit = True
                break
        if not hit and B > 0:
            for k in range(d):
                av[k] = a[i, k]
                vd[k] = b[i, k] - a[i, k]
            for j in range(B):
                if _box_slab(av, vd, bc, bh, j, rel * max(amag, bmag[j])):
                    hit = True
                    break
        out[i] = hit


def segments_collide(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Numba implementation of :func:`armplan.geometry.segments_collide` (arguments already checked):
    the same booleans; non-finite input or ``d > 3`` goes to the reference."""
    n, d = a.shape
    if d > 3 or not (np.isfinite(a).all() and np.isfinite(b).all()):
        return distance.segments_collide(a, b, obs)
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    if not a.flags.writeable:
        a = a.copy()  # a read-only array is another numba type: one more compilation
    if not b.flags.writeable:
        b = b.copy()
    out = np.empty(n, dtype=np.bool_)
    ka = obs.kernel_arrays
    _segments_collide_kernel(a, b, ka.sx, ka.sy, ka.sz, ka.sr, ka.smag, ka.bc, ka.bh, ka.bmag, REL_TOL, out)
    return out


def points_collide(p: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Numba implementation of :func:`armplan.geometry.points_collide`: a point is the segment
    ``p -> p`` (as in the reference, whose point test is its segment test with ``v = 0``)."""
    return segments_collide(p, p, obs)
