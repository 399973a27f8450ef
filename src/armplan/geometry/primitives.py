"""Compiled distance primitives between segments, points, spheres and axis-aligned boxes (3-D, any unit).

The one numba implementation of these distances: the whole-arm capsule checks of
:mod:`armplan.robot.collision` (a capsule is a segment with a radius) and the IK's quick reject are
built on them. The numpy reference for the point-robot paths, with its own conservative
tolerance, is :mod:`armplan.geometry.distance` (``_box_outside``), and tests compare the two
(tests/robot/test_collision.py, tests/geometry).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True)
def seg_point_dist(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float,
                   c0: float, c1: float, c2: float) -> float:
    """Distance from point c to segment a-b (project, clamp, measure)."""
    d0, d1, d2 = b0 - a0, b1 - a1, b2 - a2
    dd = d0 * d0 + d1 * d1 + d2 * d2
    t = 0.0
    if dd > 0.0:
        t = ((c0 - a0) * d0 + (c1 - a1) * d1 + (c2 - a2) * d2) / dd
        t = min(1.0, max(0.0, t))
    x, y, z = a0 + t * d0 - c0, a1 + t * d1 - c1, a2 + t * d2 - c2
    return math.sqrt(x * x + y * y + z * z)


@nb.njit(cache=True)
def point_box_sd(p0: float, p1: float, p2: float, c: np.ndarray, h: np.ndarray) -> float:
    """Signed distance of a point to a box (negative inside)."""
    q0, q1, q2 = abs(p0 - c[0]) - h[0], abs(p1 - c[1]) - h[1], abs(p2 - c[2]) - h[2]
    o0, o1, o2 = max(q0, 0.0), max(q1, 0.0), max(q2, 0.0)
    return math.sqrt(o0 * o0 + o1 * o1 + o2 * o2) + min(max(q0, max(q1, q2)), 0.0)


@nb.njit(cache=True)
def seg_box_dist(a: np.ndarray, b: np.ndarray, c: np.ndarray, h: np.ndarray) -> float:
    """Signed distance from segment a-b to an axis-aligned box (centre c, half sizes h).

    Outside: exact. The squared distance along the segment is a convex piecewise quadratic in
    the segment parameter, with breaks where a coordinate crosses a face plane; each piece is
    minimised in closed form. Inside (the segment enters the box): minus the deepest
    penetration found among the end points, the face-plane crossings, the crossings of the
    centre planes and the projection of the centre (a lower bound of the true depth).
    """
    d = b - a
    ts = np.empty(10)
    nt = 0
    ts[nt] = 0.0
    nt += 1
    ts[nt] = 1.0
    nt += 1
    for k in range(3):
        if d[k] != 0.0:
            for bound in (c[k] - h[k], c[k] + h[k]):
                t = (bound - a[k]) / d[k]
                if 0.0 < t < 1.0:
                    ts[nt] = t
                    nt += 1
    # sort the break points (insertion sort, <= 8 values)
    for i in range(1, nt):
        v = ts[i]
        j = i - 1
        while j >= 0 and ts[j] > v:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = v
    best = 1e300
    for i in range(nt - 1):
        t0, t1 = ts[i], ts[i + 1]
        tm = 0.5 * (t0 + t1)
        qa = 0.0
        qb = 0.0
        qc = 0.0
        for k in range(3):
            pk = a[k] + tm * d[k]
            lo, hi = c[k] - h[k], c[k] + h[k]
            if pk < lo:
                al, be = a[k] - lo, d[k]
            elif pk > hi:
                al, be = a[k] - hi, d[k]
            else:
                continue
            qa += be * be
            qb += 2.0 * al * be
            qc += al * al
        t = t0
        if qa > 0.0:
            t = min(t1, max(t0, -qb / (2.0 * qa)))
        v = qa * t * t + qb * t + qc
        if v < best:
            best = v
    if nt == 1:
        best = 0.0
        for k in range(3):
            e = max(c[k] - h[k] - a[k], 0.0, a[k] - c[k] - h[k])
            best += e * e
    if best > 0.0:
        return math.sqrt(best)
    # the segment touches or enters the box: estimate the penetration depth
    sd = 0.0
    for i in range(nt):
        t = ts[i]
        sd = min(sd, point_box_sd(a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2], c, h))
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    for k in range(3):
        if d[k] != 0.0:
            t = (c[k] - a[k]) / d[k]
            if 0.0 < t < 1.0:
                sd = min(sd, point_box_sd(a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2], c, h))
    if dd > 0.0:
        t = ((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1] + (c[2] - a[2]) * d[2]) / dd
        t = min(1.0, max(0.0, t))
        sd = min(sd, point_box_sd(a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2], c, h))
    return sd


@nb.njit(cache=True)
def seg_seg_dist(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> float:
    """Distance between segments ``p0-p1`` and ``q0-q1`` (closest points, clamped; Ericson 5.1.9)."""
    d1x, d1y, d1z = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
    d2x, d2y, d2z = q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]
    rx, ry, rz = p0[0] - q0[0], p0[1] - q0[1], p0[2] - q0[2]
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    s = 0.0
    t = 0.0
    if a <= 1e-300 and e <= 1e-300:
        pass
    elif a <= 1e-300:
        t = min(1.0, max(0.0, f / e))
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= 1e-300:
            s = min(1.0, max(0.0, -c / a))
        else:
            b = d1x * d2x + d1y * d2y + d1z * d2z
            den = a * e - b * b
            if den > 1e-300 * a * e:
                s = min(1.0, max(0.0, (b * f - c * e) / den))
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(1.0, max(0.0, -c / a))
            elif t > 1.0:
                t = 1.0
                s = min(1.0, max(0.0, (b - c) / a))
    x = rx + d1x * s - d2x * t
    y = ry + d1y * s - d2y * t
    z = rz + d1z * s - d2z * t
    return math.sqrt(x * x + y * y + z * z)
