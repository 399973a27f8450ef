"""Conservative capsule covers of collision shapes (URDF ``<collision>`` geometry), SI metres.

Every function returns capsules ``(p0 (k, 3), p1 (k, 3), radius (k,))`` in the shape's own frame
whose union **contains the whole shape** (so a clearance measured on the capsules never exceeds
the shape's); the collision checker then adds its safety margin. Rules (each proved by the
convexity argument: a capsule is convex, so it contains a convex set as soon as it contains the
set's extreme points; ``tests/robot/test_fit.py`` checks every rule on sampled surface points):

* sphere ``r``: the capsule of length 0 and radius ``r`` (exact).
* capsule ``r, l`` (z axis; a URDF extension some parsers accept): exact.
* cylinder ``r, l`` (z axis): one capsule on the axis, segment ``+-(l/2 - a)``, radius
  ``sqrt(r^2 + a^2)`` (the rim circles, whose hull is the cylinder, are then inside), with ``a`` in
  ``[0, l/2]`` chosen to minimise the capsule volume.
* box ``h`` (half sizes): sort the axes long ``u``, middle ``v``, short ``w``; split the box along
  ``v`` into ``k = min(max_pieces, ceil(h_v / h_w))`` equal slabs (so a plate is not covered by one
  fat capsule), each covered by a capsule along ``u`` through the slab centre, segment
  ``+-(h_u - a)``, radius ``sqrt((h_v/k)^2 + h_w^2 + a^2)`` (the slab's 8 corners inside), ``a``
  minimising the volume.
* mesh (vertices): one capsule around the convex hull of the vertices: axis = principal axis of
  the hull vertices (PCA), axis line through their centroid, segment end points chosen on a grid
  of the projections (volume minimised), radius = the largest vertex distance from that segment
  (rounded up), so every vertex, hence the hull, hence every surface point, is inside.
"""
from __future__ import annotations

import math

import numpy as np

Caps = tuple[np.ndarray, np.ndarray, np.ndarray]
_ROUND = 1e-12  #: m added to fitted radii against rounding


def _volume(length: float, radius: float) -> float:
    return math.pi * radius * radius * length + 4.0 / 3.0 * math.pi * radius ** 3


def _best_trim(half: float, r_perp: float, n: int = 201) -> tuple[float, float]:
    """``(a, R)`` minimising the volume of the capsule ``+-(half - a)``, ``R = sqrt(r_perp^2 + a^2)``."""
    a = np.linspace(0.0, half, n)
    rr = np.sqrt(r_perp * r_perp + a * a)
    v = math.pi * rr * rr * 2.0 * (half - a) + 4.0 / 3.0 * math.pi * rr ** 3
    i = int(np.argmin(v))
    return float(a[i]), float(rr[i]) + _ROUND


def sphere(radius: float) -> Caps:
    """Exact capsule of a sphere of ``radius`` at the origin."""
    z = np.zeros((1, 3))
    return z, z.copy(), np.array([float(radius)])


def capsule(radius: float, length: float) -> Caps:
    """Exact capsule: segment of ``length`` along z, centred."""
    h = 0.5 * float(length)
    return np.array([[0.0, 0.0, -h]]), np.array([[0.0, 0.0, h]]), np.array([float(radius)])


def cylinder(radius: float, length: float) -> Caps:
    """Covering capsule of a cylinder of ``radius`` and ``length`` along z, centred."""
    a, r = _best_trim(0.5 * float(length), float(radius))
    h = 0.5 * float(length) - a
    return np.array([[0.0, 0.0, -h]]), np.array([[0.0, 0.0, h]]), np.array([r])


def box(size: np.ndarray, max_pieces: int = 4) -> Caps:
    """Covering capsules of a box of full ``size (3,)``, centred and axis-aligned (see module docstring)."""
    h = 0.5 * np.asarray(size, dtype=float)
    u, v, w = (int(i) for i in np.argsort(-h, kind="stable"))
    hw = max(h[w], 1e-12)
    k = int(min(max_pieces, max(1, math.ceil(h[v] / hw - 1e-9))))
    hv = h[v] / k
    a, r = _best_trim(h[u], math.hypot(hv, h[w]))
    p0, p1 = np.zeros((k, 3)), np.zeros((k, 3))
    for i in range(k):
        cv = -h[v] + (2 * i + 1) * hv
        p0[i, v] = p1[i, v] = cv
        p0[i, u], p1[i, u] = -(h[u] - a), h[u] - a
    return p0, p1, np.full(k, r)


def _seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    dd = float(d @ d)
    t = np.zeros(len(p)) if dd == 0.0 else np.clip((p - a) @ d / dd, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def points(vertices: np.ndarray, grid: int = 24) -> Caps:
    """One covering capsule of the convex hull of ``vertices (m, 3)`` (see module docstring)."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    try:
        from scipy.spatial import ConvexHull

        v = v[ConvexHull(v).vertices] if len(v) > 4 else v
    except Exception:  # degenerate (flat) point sets: keep all points, the cover stays valid
        pass
    c = v.mean(axis=0)
    x = v - c
    if len(v) > 1 and np.ptp(x, axis=0).max() > 0:
        _, _, vt = np.linalg.svd(x, full_matrices=False)
        axis = vt[0]
    else:
        axis = np.array([0.0, 0.0, 1.0])
    t = x @ axis
    qs = np.quantile(t, np.linspace(0.0, 0.5, grid))
    qe = np.quantile(t, np.linspace(0.5, 1.0, grid))
    best = (np.inf, c, c, 0.0)
    for t0 in qs:
        for t1 in qe:
            a, b = c + t0 * axis, c + t1 * axis
            r = float(_seg_dist(v, a, b).max())
            vol = _volume(float(t1 - t0), r)
            if vol < best[0]:
                best = (vol, a, b, r)
    _, a, b, r = best
    r = float(_seg_dist(v, a, b).max()) * (1.0 + 1e-12) + _ROUND
    return a[None, :].copy(), b[None, :].copy(), np.array([r])


def transform_caps(caps: Caps, t: np.ndarray) -> Caps:
    """Capsules moved by the rigid transform ``t (4, 4)`` (radii unchanged)."""
    p0, p1, r = caps
    rot, tr = t[:3, :3], t[:3, 3]
    return p0 @ rot.T + tr, p1 @ rot.T + tr, r


def covers(caps: Caps, pts: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Boolean mask: each point ``(m, 3)`` is inside the union of the capsules (within ``tol``)."""
    p0, p1, r = caps
    inside = np.zeros(len(pts), dtype=bool)
    for a, b, rad in zip(p0, p1, r):
        inside |= _seg_dist(pts, a, b) <= rad + tol
    return inside
