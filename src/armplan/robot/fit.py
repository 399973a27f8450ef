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
* mesh (vertices): capsules around the convex hull of the vertices. One capsule (:func:`_one`): axis =
  principal axis of the hull vertices (PCA), axis line through their centroid, segment end points chosen
  on a grid of the projections (volume minimised), radius = the largest vertex distance from that segment
  (rounded up), so every vertex, hence the hull, hence every surface point, is inside. Up to
  ``max_pieces`` capsules (:func:`points`, session 7): the hull is also cut by planes normal to each of its
  three principal axes into ``k = 2 .. max_pieces`` equal slabs; each slab's part of the hull is convex, its
  extreme points are the hull vertices inside the slab and the crossings of the hull's edges with the two
  planes, and one capsule over those points contains it; the slabs together are the hull. The cover with the
  smallest union volume wins (counted on a 16^3 grid; one capsule when nothing is smaller), so a flat plate or a squat
  casting is no longer one fat sphere (a new-user robot's turret capsule reached 5 mm from the floor its
  real casting clears by 285 mm, and every start was refused at the default 20 mm margin).
* mesh with faces (:func:`mesh`): each connected component (CAD files often hold several bodies) is
  covered on its own by :func:`points`: the components together are the mesh.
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


def _hull(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of the convex hull of ``v`` and its edges ``(E, 2)`` (indices into them); a flat or tiny point
    set: all points and no edges (its covers then fall back to one capsule over all points, still valid)."""
    try:
        from scipy.spatial import ConvexHull

        if len(v) > 4:
            h = ConvexHull(v)
            keep = h.vertices
            remap = -np.ones(len(v), np.int64)
            remap[keep] = np.arange(len(keep))
            tri = remap[h.simplices]
            e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
            e = np.unique(np.sort(e, axis=1), axis=0)
            return v[keep], e
    except Exception:  # degenerate (flat) point sets: keep all points, the cover stays valid
        pass
    return v, np.zeros((0, 2), np.int64)


def _one(v: np.ndarray, grid: int = 24) -> tuple[float, np.ndarray, np.ndarray, float]:
    """``(volume, p0, p1, radius)`` of one capsule containing the points ``v`` (see the module docstring)."""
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
    # every (start, end) pair at once: a point's distance from the segment [t0, t1] of the axis line is the
    # hypot of its distance from the line and its overshoot beyond the nearer end
    d_line2 = np.maximum((x * x).sum(axis=1) - t * t, 0.0)
    over = np.maximum(qs[:, None, None] - t[None, None, :], 0.0) + np.maximum(t[None, None, :] - qe[None, :, None], 0.0)
    r_all = np.sqrt(d_line2[None, None, :] + over * over).max(axis=2)  # (grid, grid)
    vol = math.pi * r_all * r_all * (qe[None, :] - qs[:, None]) + 4.0 / 3.0 * math.pi * r_all ** 3
    i, j = np.unravel_index(int(np.argmin(vol)), vol.shape)
    a, b = c + qs[i] * axis, c + qe[j] * axis
    r = float(_seg_dist(v, a, b).max()) * (1.0 + 1e-12) + _ROUND  # the exact distances, rounded up
    return _volume(float(np.linalg.norm(b - a)), r), a, b, r


def _slab_points(h: np.ndarray, edges: np.ndarray, t: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Extreme points of (hull of ``h``) cut to ``lo <= t <= hi`` (``t``: the vertices' coordinate along the cut
    axis): the vertices inside and the edges' crossings of both planes."""
    pts = [h[(t >= lo) & (t <= hi)]]
    a, b = h[edges[:, 0]], h[edges[:, 1]]
    ta, tb = t[edges[:, 0]], t[edges[:, 1]]
    for s in (lo, hi):
        m = (np.minimum(ta, tb) < s) & (np.maximum(ta, tb) > s)
        if m.any():
            f = ((s - ta[m]) / (tb[m] - ta[m]))[:, None]
            pts.append(a[m] + f * (b[m] - a[m]))
    return np.concatenate(pts)


def _union_volume(caps: list, n: int = 16) -> float:
    """Volume of a union of capsules ``[(p0, p1, r), ...]``, counted on a regular ``n^3`` grid of cell centres
    over their bounding box (deterministic; a few per cent: enough to rank covers)."""
    lo = np.min([np.minimum(a, b) - r for a, b, r in caps], axis=0)
    hi = np.max([np.maximum(a, b) + r for a, b, r in caps], axis=0)
    g = [lo[k] + (np.arange(n) + 0.5) * (hi[k] - lo[k]) / n for k in range(3)]
    pts = np.stack(np.meshgrid(*g, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = np.zeros(len(pts), dtype=bool)
    for a, b, r in caps:
        inside |= _seg_dist(pts, a, b) <= r
    return float(inside.mean() * np.prod(hi - lo))


def points(vertices: np.ndarray, grid: int = 24, max_pieces: int = 4) -> Caps:
    """Covering capsules (1 to ``max_pieces``) of the convex hull of ``vertices (m, 3)`` (module docstring):
    among one capsule and the slab cuts, the cover of the smallest union volume (:func:`_union_volume`)."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    h, edges = _hull(v)
    _, a, b, r = _one(h, grid)
    cands = [[(a, b, r)]]
    if len(edges) and max_pieces > 1:
        _, _, vt = np.linalg.svd(h - h.mean(axis=0), full_matrices=False)
        for d in vt:
            t = h @ d
            t0, t1 = float(t.min()), float(t.max())
            if not t1 - t0 > 1e-9:
                continue
            for k in range(2, int(max_pieces) + 1):
                cuts = np.linspace(t0, t1, k + 1)
                cuts[0], cuts[-1] = -np.inf, np.inf  # every vertex in some slab, whatever the rounding
                cands.append([_one(_slab_points(h, edges, t, lo, hi), max(8, grid // 2))[1:]
                              for lo, hi in zip(cuts[:-1], cuts[1:])])
    caps = cands[int(np.argmin([_union_volume(c) for c in cands]))] if len(cands) > 1 else cands[0]
    return (np.array([c[0] for c in caps]), np.array([c[1] for c in caps]), np.array([c[2] for c in caps]))


def mesh(vertices: np.ndarray, faces: np.ndarray | None = None, max_pieces: int = 4) -> Caps:
    """Covering capsules of a triangle mesh: :func:`points` on each connected component of ``faces``
    (``(F, 3)`` vertex indices; None: the vertices as one point set). Vertices no face uses are covered too."""
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    if faces is None or len(faces) == 0:
        return points(v, max_pieces=max_pieces)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    g = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(v), len(v)))
    _, label = connected_components(g, directed=False)
    parts = [points(v[label == c], max_pieces=max_pieces) for c in np.unique(label)
             if np.count_nonzero(label == c) > 0]
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
            np.concatenate([p[2] for p in parts]))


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
