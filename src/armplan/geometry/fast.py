"""Numba kernels for the hot path: :func:`path_costs` over a whole population.

Same formulas, same tolerance and the same coordinate order as the numpy reference in
:mod:`armplan.geometry.distance` (tests check that they agree). Explicit loops, no
temporaries per segment; ``fastmath=False`` so IEEE rounding, and with it the safety
argument of the tolerance, is kept. Kernels compile on first call and are cached on disk.
"""
from __future__ import annotations

import math

import numba
import numpy as np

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
        ux = x0 - cx  # relative to the centre: less rounding
        uy = y0 - cy
        uz = z0 - cz
        t = 0.0
        if vv > 0.0:
            t = min(max(-(ux * vx + uy * vy + uz * vz) / vv, 0.0), 1.0)
        wx = ux + t * vx
        wy = uy + t * vy
        wz = uz + t * vz
        d2 = wx * wx + wy * wy + wz * wz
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


@numba.njit(cache=True, fastmath=False)
def _push_rows(q, scx, scy, scz, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi):  # pragma: no cover
    """Repair the points ``q (n, d)`` in place: the numpy reference's sequence of moves (obstacles in
    order, up to ``passes`` rounds), then the clip to the bounds (serial, see armplan.backend)."""
    n, d = q.shape
    S = sr.shape[0]
    B = bh.shape[0]
    for i in range(n):
        for _ in range(passes):
            moved = False
            # coordinates in scalars (z = 0 in 2-D) so the sphere loop stays in registers
            px = q[i, 0]
            py = q[i, 1] if d > 1 else 0.0
            pz = q[i, 2] if d > 2 else 0.0
            pm = max(abs(px), abs(py), abs(pz))
            for s in range(S):
                m = max(smag[s], pm)
                lim = sr[s] + rel * m
                dx = px - scx[s]
                if dx >= lim or -dx >= lim:  # exact early reject on one axis (most pairs)
                    continue
                dy = py - scy[s]
                dz = pz - scz[s]
                dist2 = dx * dx + dy * dy + dz * dz
                if dist2 < lim * lim:  # squared first: the sqrt only for the few points inside
                    dist = math.sqrt(dist2)
                    moved = True
                    target = sr[s] + margin * m
                    if dist > 0.0:
                        f = target / dist
                        px = scx[s] + dx * f
                        py = scy[s] + dy * f
                        pz = scz[s] + dz * f
                    else:
                        px, py, pz = scx[s] + target, scy[s], scz[s]
                    pm = max(abs(px), abs(py), abs(pz))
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
def _fused_kernel(X, k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, do_repair,
                  length, pen, ncol, oob):  # pragma: no cover - compiled
    """Repair (in place, if ``do_repair``), decode and cost a population of flat vultures ``X (N, k * d)``.

    Per vulture: its waypoints repaired as :func:`_push_rows`, the path start -> waypoints -> goal
    costed exactly as :func:`_path_costs_kernel` (``length``, ``pen``, ``ncol``) and whether a
    waypoint leaves the bounds (``oob``). Raw terms only: the problem applies its weights.
    """
    N = X.shape[0]
    d = start.shape[0]
    scx, scy, scz = _columns(sc, d)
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
    _fused_kernel(X, int(k), start, goal, *_push_args(obs), REL_TOL, margin, int(passes), lo, hi, bool(repair),
                  length, pen, ncol, oob)
    return length, pen, ncol, oob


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
