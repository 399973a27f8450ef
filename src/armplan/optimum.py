"""Exact shortest paths for 2-D worlds of circles and boxes, and best-known lengths for the others.

The shortest collision-free path between two points among (possibly overlapping) disks and
axis-aligned boxes inside the bounds consists of straight segments and arcs along disk
boundaries. It bends only where the free space is locally non-convex: at tangent points on a
disk, or at a box corner. Corners where two obstacles meet, or where an obstacle meets a wall of
the bounds, are convex corners of the free space, and a shortest path never bends there. Hence
Dijkstra over the *tangent visibility graph*

* nodes: start, goal, every box corner that is free, and the tangent points of the segments below;
* segments: start-goal, point-to-point between start, goal and the free box corners, tangents
  from those points to each circle, the four bitangents of each circle pair; each kept only if it
  does not enter any obstacle (touching is allowed) and its ends are inside the bounds (the
  bounds are convex, so the whole segment then is);
* arcs: between angularly consecutive tangent points of the same circle, kept only if the arc does
  not enter another obstacle and stays inside the bounds,

returns the exact optimum (up to floating point, relative tolerance ``1e-9`` of the bounds
diagonal for "touches"). Tangent points and corners inside another obstacle or outside the bounds
are dropped. Candidate segments are generated and tested in compiled loops (numba) through a
uniform grid broad phase (a segment walks its cells and stops at the first obstacle it enters);
arcs are found for all circles in one batch. A 2-D suite world of 100-300 obstacles takes about
10-60 ms on one quiet core (3x faster than the all-pairs numpy version, same graph, same optima);
``deadline`` makes a build stop with :class:`GraphTimeout` so that a planner can fall back.

For worlds where no exact method is implemented (3-D), :func:`best_known_length` returns the world
file's ``x-best-known-length`` key (see docs/benchmarks.md for how it was computed).
"""
from __future__ import annotations

import math
import time

import numpy as np

from .errors import InputError
from .world import World, load_world

#: relative tolerance for "touches" (tangent segments touch their circles exactly)
_EPS = 1e-9

try:
    import numba as _nb
except Exception:  # pragma: no cover - numba is a dependency
    _nb = None


def _points_free_py(p, own, C, R, blo, bhi, lo, hi, eps, out):  # pragma: no cover - numba's source
    """``out[i]``: point inside the bounds (+eps) and not inside any obstacle by more than eps
    (the disk ``own[i]`` is skipped: a tangent point lies on its own disk by construction)."""
    for i in range(p.shape[0]):
        x, y = p[i, 0], p[i, 1]
        ok = lo[0] - eps <= x <= hi[0] + eps and lo[1] - eps <= y <= hi[1] + eps
        if ok:
            for k in range(C.shape[0]):
                if k == own[i]:
                    continue
                dx, dy = x - C[k, 0], y - C[k, 1]
                r = R[k] - eps
                if r > 0.0 and dx * dx + dy * dy < r * r:
                    ok = False
                    break
        if ok:
            for k in range(blo.shape[0]):
                if blo[k, 0] + eps < x < bhi[k, 0] - eps and blo[k, 1] + eps < y < bhi[k, 1] - eps:
                    ok = False
                    break
        out[i] = ok


def _grid_build_py(C, R, blo, bhi, glo, h, G, pad):  # pragma: no cover - numba's source
    """A uniform ``G x G`` grid of cell size ``h`` from ``glo``: CSR lists (``start``, ``items``) of the
    obstacles (disks ``0..nc-1``, then boxes) whose bounding box, grown by ``pad``, meets each cell."""
    nc, nb = C.shape[0], blo.shape[0]
    lo = np.empty((nc + nb, 2))
    hi = np.empty((nc + nb, 2))
    for k in range(nc):
        for d in range(2):
            lo[k, d] = C[k, d] - R[k] - pad
            hi[k, d] = C[k, d] + R[k] + pad
    for k in range(nb):
        for d in range(2):
            lo[nc + k, d] = blo[k, d] - pad
            hi[nc + k, d] = bhi[k, d] + pad
    cnt = np.zeros(G * G + 1, dtype=np.int64)
    span = np.empty((nc + nb, 4), dtype=np.int64)
    for k in range(nc + nb):
        for d in range(2):
            a = int(math.floor((lo[k, d] - glo[d]) / h))
            b = int(math.floor((hi[k, d] - glo[d]) / h))
            span[k, 2 * d] = min(max(a, 0), G - 1)
            span[k, 2 * d + 1] = min(max(b, 0), G - 1)
        if hi[k, 0] < glo[0] or hi[k, 1] < glo[1] or lo[k, 0] > glo[0] + G * h or lo[k, 1] > glo[1] + G * h:
            span[k, 1] = span[k, 0] - 1  # outside the grid: in no cell
        for i in range(span[k, 0], span[k, 1] + 1):
            for j in range(span[k, 2], span[k, 3] + 1):
                cnt[i * G + j + 1] += 1
    for c in range(G * G):
        cnt[c + 1] += cnt[c]
    items = np.empty(cnt[G * G], dtype=np.int64)
    fill = cnt[:-1].copy()
    for k in range(nc + nb):
        for i in range(span[k, 0], span[k, 1] + 1):
            for j in range(span[k, 2], span[k, 3] + 1):
                items[fill[i * G + j]] = k
                fill[i * G + j] += 1
    return cnt, items


def _seg_hits_py(ax, ay, vx, vy, vv, k, C, R, blo, bhi, eps):  # pragma: no cover - numba's source
    """Does segment ``a + t v`` (t in [0, 1]) enter obstacle ``k`` (disks first, then boxes)?"""
    nc = C.shape[0]
    if k < nc:
        ux, uy = ax - C[k, 0], ay - C[k, 1]
        r = R[k] - eps
        if r <= 0.0:
            return False
        t = 0.0
        if vv > 0.0:
            t = -(ux * vx + uy * vy) / vv
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
        wx, wy = ux + t * vx, uy + t * vy
        return wx * wx + wy * wy < r * r
    k -= nc
    # the box shrunk by eps (touching is allowed): clip t in [0, 1] to both slabs
    tlo, thi = 0.0, 1.0
    for p, v, lo, hi in ((ax, vx, blo[k, 0] + eps, bhi[k, 0] - eps), (ay, vy, blo[k, 1] + eps, bhi[k, 1] - eps)):
        if v == 0.0:
            if p <= lo or p >= hi:
                return False
            continue
        t1, t2 = (lo - p) / v, (hi - p) / v
        tlo, thi = max(tlo, min(t1, t2)), min(thi, max(t1, t2))
    return tlo < thi


def _seg_clear_py(ax, ay, bx, by, C, R, blo, bhi, eps, glo, h, G, start, items, stamp, sid):  # pragma: no cover
    """Segment ``a -> b`` enters no obstacle: it walks its grid cells from ``a`` to ``b``
    (Amanatides-Woo) and tests only the obstacles listed there, each once (``stamp[k] == sid``),
    stopping at the first hit. The obstacles are registered with a pad, so a segment through a
    cell corner meets them too; a segment with an end outside the grid tests every obstacle."""
    vx, vy = bx - ax, by - ay
    vv = vx * vx + vy * vy
    top0, top1 = glo[0] + G * h, glo[1] + G * h
    if not (glo[0] <= min(ax, bx) and max(ax, bx) <= top0 and glo[1] <= min(ay, by) and max(ay, by) <= top1):
        for k in range(C.shape[0] + blo.shape[0]):
            if _seg_hits(ax, ay, vx, vy, vv, k, C, R, blo, bhi, eps):
                return False
        return True
    i = min(max(int(math.floor((ax - glo[0]) / h)), 0), G - 1)
    j = min(max(int(math.floor((ay - glo[1]) / h)), 0), G - 1)
    ie = min(max(int(math.floor((bx - glo[0]) / h)), 0), G - 1)
    je = min(max(int(math.floor((by - glo[1]) / h)), 0), G - 1)
    si = 1 if vx > 0 else -1
    sj = 1 if vy > 0 else -1
    if vx != 0.0:
        tdx = h / abs(vx)
        tmx = (glo[0] + (i + (1 if vx > 0 else 0)) * h - ax) / vx
    else:
        tdx, tmx = 1e300, 1e300
    if vy != 0.0:
        tdy = h / abs(vy)
        tmy = (glo[1] + (j + (1 if vy > 0 else 0)) * h - ay) / vy
    else:
        tdy, tmy = 1e300, 1e300
    steps = 0
    while True:
        c = i * G + j
        for q in range(start[c], start[c + 1]):
            k = items[q]
            if stamp[k] == sid:
                continue
            stamp[k] = sid
            if _seg_hits(ax, ay, vx, vy, vv, k, C, R, blo, bhi, eps):
                return False
        if i == ie and j == je:
            return True
        steps += 1
        if steps > 4 * G:  # pragma: no cover - a safety net against a float-stuck walk
            return True
        if tmx < tmy:
            i += si
            tmx += tdx
        else:
            j += sj
            tmy += tdy
        if i < 0 or i >= G or j < 0 or j >= G:
            return True


def _segments_clear_grid_py(a, b, C, R, blo, bhi, eps, glo, h, G, start, items, out):  # pragma: no cover
    """``out[i]``: segment ``a[i] -> b[i]`` enters no disk (``R - eps``) and no box (shrunk by eps),
    through the grid (:func:`_seg_clear_py` per segment)."""
    stamp = np.full(C.shape[0] + blo.shape[0], -1, dtype=np.int64)
    for s in range(a.shape[0]):
        out[s] = _seg_clear(a[s, 0], a[s, 1], b[s, 0], b[s, 1], C, R, blo, bhi, eps, glo, h, G, start, items,
                            stamp, s)


def _in_box(x, y, lo, hi, eps):  # pragma: no cover - numba's source
    return lo[0] - eps <= x <= hi[0] + eps and lo[1] - eps <= y <= hi[1] + eps


def _point_edges_py(P, Q, C, R, blo, bhi, eps, glo, h, G, start, items, i0, i1):  # pragma: no cover
    """Free segments between the fixed points ``P`` (start, goal, corners), supporting at both
    corner ends (``Q``: see ``_Graph._supporting``): ``(i, j)`` rows, ``i0 <= i < i1``, ``i < j``."""
    n = P.shape[0]
    out = np.empty((max(0, (i1 - i0) * (n - 1)), 2), dtype=np.int64)
    stamp = np.full(C.shape[0] + blo.shape[0], -1, dtype=np.int64)
    m = 0
    sid = 0
    for i in range(i0, i1):
        for j in range(i + 1, n):
            ux, uy = P[j, 0] - P[i, 0], P[j, 1] - P[i, 1]
            tol = 1e-12 * (ux * ux + uy * uy)
            if Q[i] * ux * uy > tol or Q[j] * ux * uy > tol:
                continue
            sid += 1
            if _seg_clear(P[i, 0], P[i, 1], P[j, 0], P[j, 1], C, R, blo, bhi, eps, glo, h, G, start, items,
                          stamp, sid):
                out[m, 0], out[m, 1] = i, j
                m += 1
    return out[:m]


def _tangent_edges_py(P, Q, cand, C, R, blo, bhi, lo, hi, eps, glo, h, G, start, items, i0, i1):  # pragma: no cover
    """Free tangents from the fixed points ``P[i0:i1]`` to the disks ``cand``, inside the bounds and
    supporting at a corner: ``(point, disk)`` rows and the tangent points."""
    n = cand.shape[0]
    idx = np.empty((2 * max(0, i1 - i0) * n, 2), dtype=np.int64)
    T = np.empty((2 * max(0, i1 - i0) * n, 2))
    stamp = np.full(C.shape[0] + blo.shape[0], -1, dtype=np.int64)
    c = 0
    sid = 0
    for i in range(i0, i1):
        for side in range(2):
            s = 1.0 if side == 0 else -1.0
            for kk in range(n):
                k = cand[kk]
                vx, vy = P[i, 0] - C[k, 0], P[i, 1] - C[k, 1]
                d = math.sqrt(vx * vx + vy * vy)
                r = R[k]
                if d < r - eps:
                    continue
                on = abs(d - r) <= eps
                if on:
                    if side == 1:
                        continue  # a point on the circle has one tangent point, itself
                    tx, ty = P[i, 0], P[i, 1]
                else:
                    base = math.atan2(vy, vx)
                    off = math.acos(min(1.0, max(-1.0, r / max(d, 1e-300))))
                    ang = base + s * off
                    tx, ty = C[k, 0] + r * math.cos(ang), C[k, 1] + r * math.sin(ang)
                if not _in_box(tx, ty, lo, hi, eps):
                    continue
                ux, uy = tx - P[i, 0], ty - P[i, 1]
                if Q[i] * ux * uy > 1e-12 * (ux * ux + uy * uy):
                    continue
                sid += 1
                if _seg_clear(P[i, 0], P[i, 1], tx, ty, C, R, blo, bhi, eps, glo, h, G, start, items, stamp, sid):
                    idx[c, 0], idx[c, 1] = i, k
                    T[c, 0], T[c, 1] = tx, ty
                    c += 1
    return idx[:c], T[:c]


def _bitangent_edges_py(cand, C, R, blo, bhi, lo, hi, eps, glo, h, G, start, items, i0, i1):  # pragma: no cover
    """Free bitangents of the disk pairs ``cand[ii], cand[jj]``, ``i0 <= ii < i1``, ``ii < jj``, inside the
    bounds: ``(i, j)`` rows and their ends on ``i`` and on ``j`` (outer +, outer -, inner +, inner -)."""
    n = cand.shape[0]
    cap = 4 * max(0, i1 - i0) * n
    idx = np.empty((cap, 2), dtype=np.int64)
    A = np.empty((cap, 2))
    B = np.empty((cap, 2))
    stamp = np.full(C.shape[0] + blo.shape[0], -1, dtype=np.int64)
    c = 0
    sid = 0
    for ii in range(i0, i1):
        i = cand[ii]
        for jj in range(ii + 1, n):
            j = cand[jj]
            for grp in range(4):
                inner = grp >= 2
                s = 1.0 if grp % 2 == 0 else -1.0
                sgn = -1.0 if inner else 1.0
                vx, vy = C[j, 0] - C[i, 0], C[j, 1] - C[i, 1]
                d = math.sqrt(vx * vx + vy * vy)
                r1, r2 = R[i], R[j]
                if inner:
                    if not d > r1 + r2 + eps:
                        continue
                    off = math.acos(min(1.0, max(-1.0, (r1 + r2) / max(d, 1e-300))))
                else:
                    if not d > abs(r1 - r2) + eps:
                        continue
                    off = math.acos(min(1.0, max(-1.0, (r1 - r2) / max(d, 1e-300))))
                ang = math.atan2(vy, vx) + s * off
                nx, ny = math.cos(ang), math.sin(ang)
                ax, ay = C[i, 0] + r1 * nx, C[i, 1] + r1 * ny
                bx, by = C[j, 0] + sgn * r2 * nx, C[j, 1] + sgn * r2 * ny
                if not (_in_box(ax, ay, lo, hi, eps) and _in_box(bx, by, lo, hi, eps)):
                    continue
                sid += 1
                if _seg_clear(ax, ay, bx, by, C, R, blo, bhi, eps, glo, h, G, start, items, stamp, sid):
                    idx[c, 0], idx[c, 1] = i, j
                    A[c, 0], A[c, 1], B[c, 0], B[c, 1] = ax, ay, bx, by
                    c += 1
    return idx[:c], A[:c], B[:c]


if _nb is not None:
    _points_free = _nb.njit(cache=True)(_points_free_py)
    _grid_build = _nb.njit(cache=True)(_grid_build_py)
    _seg_hits = _nb.njit(cache=True)(_seg_hits_py)
    _in_box = _nb.njit(cache=True)(_in_box)
    _seg_clear = _nb.njit(cache=True)(_seg_clear_py)
    _segments_clear_grid = _nb.njit(cache=True)(_segments_clear_grid_py)
    _point_edges = _nb.njit(cache=True)(_point_edges_py)
    _tangent_edges = _nb.njit(cache=True)(_tangent_edges_py)
    _bitangent_edges = _nb.njit(cache=True)(_bitangent_edges_py)
else:  # pragma: no cover
    _points_free = _points_free_py
    _grid_build, _seg_hits, _seg_clear = _grid_build_py, _seg_hits_py, _seg_clear_py
    _segments_clear_grid, _point_edges = _segments_clear_grid_py, _point_edges_py
    _tangent_edges, _bitangent_edges = _tangent_edges_py, _bitangent_edges_py


def _as_world(world: World | str) -> World:
    return world if isinstance(world, World) else load_world(world)


def exact_applies(w: World) -> bool:
    """Does the exact method apply (a 2-D point world)?"""
    return w.dim == 2 and not w.is_arm


def _check_exact(w: World) -> None:
    if not exact_applies(w):
        raise InputError(f"world '{w.name}': the exact optimum needs a 2-D point world "
                         f"(dim={w.dim}{', arm world' if w.is_arm else ''}); use best_known_length()")


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles into [-pi, pi)."""
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


class GraphTimeout(Exception):
    """The graph was not finished by its ``deadline`` (:func:`shortest_polyline` with a deadline)."""


#: segments tested between two deadline checks
_CHUNK = 8192
#: point-obstacle or circle-obstacle pairs handled in numpy/numba between two deadline checks (a few ms)
_PAIRS = 1 << 19


class _Graph:
    """Tangent visibility graph of one world (all in the world's SI/dimensionless units).

    ``margin`` grows every obstacle (disks by ``margin``, boxes by ``margin`` on every side): the
    optimum around the grown obstacles is a valid path for a conservative validator.
    """

    def __init__(self, w: World, margin: float = 0.0, deadline: float | None = None,
                 subset: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        self.deadline = deadline
        # (disks, boxes) whose tangents and corners are nodes; every obstacle still blocks segments
        self.subset = subset
        ob = w.obstacles
        self.C = np.ascontiguousarray(ob.sphere_centers, dtype=float).reshape(-1, 2)
        self.R = np.ascontiguousarray(ob.sphere_radii, dtype=float) + margin
        self.blo = np.ascontiguousarray(ob.box_centers - ob.box_half - margin, dtype=float).reshape(-1, 2)
        self.bhi = np.ascontiguousarray(ob.box_centers + ob.box_half + margin, dtype=float).reshape(-1, 2)
        self.lo = np.asarray(w.lower, dtype=float)
        self.hi = np.asarray(w.upper, dtype=float)
        self.scale = float(np.linalg.norm(self.hi - self.lo))
        self.eps = _EPS * self.scale
        self.start = np.asarray(w.start, float)
        self.goal = np.asarray(w.goal, float)
        self._grid()
        self._build()

    def _grid(self) -> None:
        """The broad phase of the segment test: a uniform grid over the bounds (about two cells per
        obstacle along each axis, at most 64), each cell listing the obstacles that meet it."""
        n = len(self.R) + len(self.blo)
        self.G = int(min(64, max(1, round(2 * math.sqrt(n)))))
        pad = 1e-7 * self.scale
        self.glo = self.lo - pad
        self.h = float(np.max(self.hi - self.lo) + 2 * pad) / self.G
        self.gstart, self.gitems = _grid_build(self.C, self.R, self.blo, self.bhi, self.glo, self.h, self.G, pad)

    # -- batched predicates ----------------------------------------------------------------------
    def _free(self, p: np.ndarray, own: np.ndarray | None = None) -> np.ndarray:
        p = np.ascontiguousarray(p, dtype=float).reshape(-1, 2)
        own = np.full(len(p), -1, dtype=np.int64) if own is None else np.ascontiguousarray(own, dtype=np.int64)
        out = np.zeros(len(p), dtype=np.bool_)
        # every point meets every obstacle here (no grid): chunks of bounded pair work between deadline checks
        step = max(1, _PAIRS // max(1, len(self.R) + len(self.blo)))
        for c in range(0, len(p), step):
            self._tick()
            _points_free(p[c:c + step], own[c:c + step], self.C, self.R, self.blo, self.bhi, self.lo, self.hi,
                         self.eps, out[c:c + step])
        return out

    def _clear(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a, dtype=float).reshape(-1, 2)
        b = np.ascontiguousarray(b, dtype=float).reshape(-1, 2)
        out = np.zeros(len(a), dtype=np.bool_)
        for c in range(0, len(a), _CHUNK):
            self._tick()
            _segments_clear_grid(a[c:c + _CHUNK], b[c:c + _CHUNK], self.C, self.R, self.blo, self.bhi, self.eps,
                                 self.glo, self.h, self.G, self.gstart, self.gitems, out[c:c + _CHUNK])
        return out

    def _rows(self, n: int, per_row: int):
        """Row ranges ``[i0, i1)`` of about :data:`_CHUNK` candidates each, with a deadline check before each."""
        step = max(1, _CHUNK // max(1, per_row))
        for i0 in range(0, n, step):
            self._tick()
            yield i0, min(n, i0 + step)

    def _tick(self) -> None:
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise GraphTimeout

    # -- candidate edges -------------------------------------------------------------------------
    def _point_tangents(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tangents from points ``P (m, 2)`` to every disk: (point index, disk, tangent point)."""
        m, n = len(P), len(self.R)
        if not (m and n):
            z = np.zeros(0, dtype=np.int64)
            return z, z, np.zeros((0, 2))
        v = P[:, None, :] - self.C[None, :, :]                  # (m, n, 2)
        d = np.linalg.norm(v, axis=-1)
        r = np.broadcast_to(self.R[None, :], d.shape)
        base = np.arctan2(v[..., 1], v[..., 0])
        on = np.abs(d - r) <= self.eps                          # the point is on the circle: its own tangent point
        off = np.arccos(np.clip(r / np.maximum(d, 1e-300), -1.0, 1.0))
        ok = d >= r - self.eps
        pi_, ki, pts, oks = [], [], [], []
        for s in (1.0, -1.0):
            ang = base + s * np.where(on, 0.0, off)
            t = self.C[None, :, :] + r[..., None] * np.stack([np.cos(ang), np.sin(ang)], -1)
            t = np.where(on[..., None], P[:, None, :], t)
            keep = ok & ~on if s < 0 else ok  # a point on the circle has one tangent point, itself
            ii, kk = np.nonzero(keep)
            pi_.append(ii)
            ki.append(kk)
            pts.append(t[ii, kk])
        return np.concatenate(pi_), np.concatenate(ki), np.concatenate(pts)

    def _bitangents(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Bitangents of all disk pairs: (disk i, disk j, point on i, point on j)."""
        n = len(self.R)
        if n < 2:
            z = np.zeros(0, dtype=np.int64)
            return z, z, np.zeros((0, 2)), np.zeros((0, 2))
        I, J = np.triu_indices(n, 1)
        c1, c2, r1, r2 = self.C[I], self.C[J], self.R[I], self.R[J]
        v = c2 - c1
        d = np.linalg.norm(v, axis=1)
        base = np.arctan2(v[:, 1], v[:, 0])
        out_i, out_j, pa, pb = [], [], [], []
        outer = d > np.abs(r1 - r2) + self.eps                  # unless one disk contains the other
        inner = d > r1 + r2 + self.eps                          # only for disjoint disks
        with np.errstate(invalid="ignore", divide="ignore"):
            off_o = np.arccos(np.clip((r1 - r2) / np.maximum(d, 1e-300), -1, 1))
            off_i = np.arccos(np.clip((r1 + r2) / np.maximum(d, 1e-300), -1, 1))
        for mask, off, sgn in ((outer, off_o, 1.0), (inner, off_i, -1.0)):
            for s in (1.0, -1.0):
                m = np.nonzero(mask)[0]
                ang = base[m] + s * off[m]
                nvec = np.stack([np.cos(ang), np.sin(ang)], 1)
                out_i.append(I[m])
                out_j.append(J[m])
                pa.append(c1[m] + r1[m, None] * nvec)
                pb.append(c2[m] + sgn * r2[m, None] * nvec)
        return np.concatenate(out_i), np.concatenate(out_j), np.concatenate(pa), np.concatenate(pb)

    def _in_bounds(self, p: np.ndarray) -> np.ndarray:
        return np.all((p >= self.lo - self.eps) & (p <= self.hi + self.eps), axis=-1)

    @staticmethod
    def _supporting(q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Is the line through a corner with direction ``u`` a supporting line of its box? ``q`` is
        ``sx * sy`` of the corner's edge directions (``0`` for start and goal: always true). Shortest
        paths only bend at a corner along supporting lines (the reduced visibility graph)."""
        return q * u[:, 0] * u[:, 1] <= 1e-12 * (u * u).sum(1)

    def _build(self) -> None:
        if self.subset is None:
            self.cand = np.arange(len(self.R), dtype=np.int64)
            lo, hi = self.blo, self.bhi
        else:
            self.cand = np.ascontiguousarray(np.unique(self.subset[0]), dtype=np.int64)
            bsel = np.unique(self.subset[1]).astype(np.int64)
            lo, hi = self.blo[bsel].reshape(-1, 2), self.bhi[bsel].reshape(-1, 2)
        corners = np.concatenate([np.stack([lo[:, 0], lo[:, 1]], 1), np.stack([hi[:, 0], lo[:, 1]], 1),
                                  np.stack([hi[:, 0], hi[:, 1]], 1), np.stack([lo[:, 0], hi[:, 1]], 1)])
        # sx * sy of the two box edges leaving each corner: (+,+), (-,+), (-,-), (+,-)
        cq = np.repeat([1.0, -1.0, 1.0, -1.0], len(lo))
        if len(corners):
            keep = self._free(corners)
            corners, cq = corners[keep], cq[keep]
        # fixed nodes: start, goal, free corners (circle = -1)
        P = np.concatenate([self.start[None], self.goal[None], corners.reshape(-1, 2)])
        Q = np.concatenate([[0.0, 0.0], cq])
        nodes = [P]
        circle = [np.full(len(P), -1, dtype=np.int64)]
        ea, eb, el = [], [], []  # edges: node index a, node index b, length
        nP = len(P)

        gr = (self.C, self.R, self.blo, self.bhi)
        grid = (self.glo, self.h, self.G, self.gstart, self.gitems)
        # point-to-point segments (start, goal, corners), supporting at both corner ends
        for i0, i1 in self._rows(nP, nP):
            e = _point_edges(P, Q, *gr, self.eps, *grid, i0, i1)
            ea.append(e[:, 0])
            eb.append(e[:, 1])
            el.append(np.linalg.norm(P[e[:, 1]] - P[e[:, 0]], axis=1))
        count = nP
        # tangents from the fixed points to each disk, inside the bounds, supporting at a corner
        for i0, i1 in self._rows(nP, 2 * len(self.cand)):
            e, T = _tangent_edges(P, Q, self.cand, *gr, self.lo, self.hi, self.eps, *grid, i0, i1)
            idx = count + np.arange(len(T))
            count += len(T)
            nodes.append(T)
            circle.append(e[:, 1])
            ea.append(e[:, 0])
            eb.append(idx)
            el.append(np.linalg.norm(T - P[e[:, 0]], axis=1))
        # bitangents of disk pairs
        n = len(self.cand)
        for i0, i1 in self._rows(n, 2 * n):
            e, A, B = _bitangent_edges(self.cand, *gr, self.lo, self.hi, self.eps, *grid, i0, i1)
            ia = count + np.arange(len(A))
            ib = ia + len(A)
            count += 2 * len(A)
            nodes += [A, B]
            circle += [e[:, 0], e[:, 1]]
            ea.append(ia)
            eb.append(ib)
            el.append(np.linalg.norm(B - A, axis=1))
        self._tick()
        self.pts = np.concatenate(nodes)
        self.circle = np.concatenate(circle)
        self.n_nodes = len(self.pts)
        self._arcs(ea, eb, el)
        self.ea = np.concatenate(ea) if ea else np.zeros(0, dtype=np.int64)
        self.eb = np.concatenate(eb) if eb else np.zeros(0, dtype=np.int64)
        self.el = np.concatenate(el) if el else np.zeros(0)

    # -- arcs ----------------------------------------------------------------------------------
    def _critical_angles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Critical angles of every circle, in one batch: ``(ck, ang, blocked, first)``.

        ``ck, ang`` are sorted by circle then angle (``ang`` in [-pi, pi), ``-pi`` always present,
        duplicates removed); the interval from one critical angle to the next of the same circle
        (cyclically) is ``blocked`` when its midpoint is inside another obstacle or outside the
        bounds. ``first[k]`` is where circle ``k``'s angles begin (``first[n]`` = their total).
        Critical angles: where another disk, a box edge (shrunk by eps, as in the segment test)
        or a side of the bounds cuts the circle.
        """
        C, R, n = self.C, self.R, len(self.R)
        cand = self.cand
        ks = [cand]
        angs = [np.full(len(cand), -math.pi)]
        kbs, bbs = [], []
        # candidate circles in blocks (bounded memory and work between deadline checks): the circles
        # cut by another disk, and the boxes whose bounding box meets each circle's
        step = max(1, _PAIRS // max(1, n + len(self.blo)))
        for c0 in range(0, len(cand), step):
            self._tick()
            blk = cand[c0:c0 + step]
            if n >= 2:
                # circle a (a candidate) cut by disk b (any other)
                I, J = np.repeat(blk, n), np.tile(np.arange(n), len(blk))
                dv = C[J] - C[I]
                d = np.linalg.norm(dv, axis=1)
                m = (d < R[I] + R[J]) & (d > np.abs(R[I] - R[J])) & (I != J)
                a, b, dv, d = I[m], J[m], dv[m], d[m]
                phi = np.arctan2(dv[:, 1], dv[:, 0])
                half = np.arccos(np.clip((R[a] ** 2 + d ** 2 - R[b] ** 2) / (2 * R[a] * d), -1, 1))
                ks += [a, a]
                angs += [phi - half, phi + half]
            Cc, Rc = C[blk], R[blk]
            near = ((self.blo[None, :, 0] < (Cc[:, 0] + Rc)[:, None]) & (self.bhi[None, :, 0] > (Cc[:, 0] - Rc)[:, None]) &
                    (self.blo[None, :, 1] < (Cc[:, 1] + Rc)[:, None]) & (self.bhi[None, :, 1] > (Cc[:, 1] - Rc)[:, None]))
            kb, bb = np.nonzero(near)
            kbs.append(blk[kb])
            bbs.append(bb)
        kb = np.concatenate(kbs) if kbs else np.zeros(0, dtype=np.int64)
        bb = np.concatenate(bbs) if bbs else np.zeros(0, dtype=np.int64)
        for axis in (0, 1):
            lines = [np.repeat(cand, 2), np.tile([self.lo[axis], self.hi[axis]], len(cand))]
            kk = np.concatenate([lines[0], kb, kb])
            X = np.concatenate([lines[1], self.blo[bb, axis] + self.eps, self.bhi[bb, axis] - self.eps])
            u = (X - C[kk, axis]) / R[kk]
            cut = np.abs(u) < 1
            kk, u = kk[cut], u[cut]
            if axis == 0:
                a = np.arccos(u)
                ks += [kk, kk]
                angs += [a, -a]
            else:
                a = np.arcsin(u)
                ks += [kk, kk]
                angs += [a, math.pi - a]
        ck = np.concatenate(ks)
        ang = _wrap(np.concatenate(angs))
        o = np.lexsort((ang, ck))
        ck, ang = ck[o], ang[o]
        keep = np.r_[True, (ck[1:] != ck[:-1]) | (ang[1:] != ang[:-1])]
        ck, ang = ck[keep], ang[keep]
        first = np.searchsorted(ck, np.arange(n + 1))
        nxt = np.append(ang[1:], 0.0)
        last = np.r_[ck[1:] != ck[:-1], True]       # the last angle of its circle: wraps to the first
        nxt[last] = ang[first[ck[last]]] + 2 * math.pi
        mid = 0.5 * (ang + nxt)
        pm = C[ck] + R[ck, None] * np.stack([np.cos(mid), np.sin(mid)], 1)
        return ck, ang, ~self._free(pm, ck), first

    def _arcs(self, ea: list, eb: list, el: list) -> None:
        """Arcs between angularly consecutive tangent points of each circle, free of every other
        obstacle and inside the bounds (all circles in one batch)."""
        on = np.nonzero(self.circle >= 0)[0]
        self._arc_keys = np.zeros(0, dtype=np.int64)
        self._arc_data = np.zeros((0, 4))
        if not len(on) or not len(self.R):
            return
        k = self.circle[on]
        v = self.pts[on] - self.C[k]
        a = _wrap(np.arctan2(v[:, 1], v[:, 0]))  # [-pi, pi): the critical angles' range
        o = np.lexsort((a, k))
        idx, k, a = on[o], k[o], a[o]
        gstart = np.r_[True, k[1:] != k[:-1]]
        gid = np.cumsum(gstart) - 1
        gfirst = np.nonzero(gstart)[0]
        gsize = np.diff(np.append(gfirst, len(k)))
        multi = gsize[gid] >= 2
        # the next point of the same circle, the last one wrapping to the first
        nxt = np.arange(1, len(k) + 1)
        wrap = np.r_[k[1:] != k[:-1], True]
        nxt[wrap] = gfirst[gid[wrap]]
        idx_j = idx[nxt]
        a0 = a
        a1 = np.where(wrap, a[nxt] + 2 * math.pi, a[nxt])
        ck, cang, blocked, first = self._critical_angles()
        cum = np.concatenate([[0], np.cumsum(blocked)])
        # interval (global index) holding a0, and the one holding a1 (in the same turn or the next)
        enc = ck * 8.0 + cang                     # 8 > 2 pi: one key range per circle
        i0 = np.searchsorted(enc, k * 8.0 + a0, side="right") - 1
        a1w = np.where(a1 >= math.pi, a1 - 2 * math.pi, a1)
        i1 = np.searchsorted(enc, k * 8.0 + a1w, side="left") - 1
        turn = a1 >= math.pi
        lo_k, hi_k = first[k], first[k + 1]
        i1 = np.where(turn, i1, np.maximum(i1, i0))
        nblk = np.where(turn, cum[hi_k] - cum[i0] + cum[np.maximum(i1 + 1, lo_k)] - cum[lo_k],
                        cum[i1 + 1] - cum[i0])
        r = self.R[k]
        same = (a1 - a0) < 1e-15                 # coincident tangent points: zero-length link
        free = multi & (same | (nblk == 0))
        L = np.where(same, 0.0, r * (a1 - a0))
        ea.append(idx[free])
        eb.append(idx_j[free])
        el.append(L[free])
        arc = free & ~same
        i, j = idx[arc], idx_j[arc]
        keys = np.minimum(i, j).astype(np.int64) * self.n_nodes + np.maximum(i, j)
        data = np.stack([k[arc].astype(float), a0[arc], a1[arc], i.astype(float)], 1)
        # one arc per node pair, the shorter (two points on a circle have two arcs between them)
        o = np.lexsort((data[:, 2] - data[:, 1], keys))
        keys, data = keys[o], data[o]
        firsts = np.r_[True, keys[1:] != keys[:-1]][: len(keys)]
        self._arc_keys, self._arc_data = keys[firsts], data[firsts]

    def _arc(self, u: int, v: int) -> tuple[int, float, float, int] | None:
        key = min(u, v) * self.n_nodes + max(u, v)
        p = int(np.searchsorted(self._arc_keys, key))
        if p < len(self._arc_keys) and self._arc_keys[p] == key:
            k, a0, a1, first = self._arc_data[p]
            return int(k), float(a0), float(a1), int(first)
        return None

    # -- search ------------------------------------------------------------------------------------
    def dijkstra(self) -> tuple[float, list[int]]:
        """Length of the shortest path and its node sequence (``inf, []`` when there is none)."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        n = self.n_nodes
        a, b, w = self.ea, self.eb, self.el
        if not len(a):
            return math.inf, []
        self._tick()
        lo_, hi_ = np.minimum(a, b), np.maximum(a, b)
        # one edge per node pair, the shortest (a coo matrix would add duplicates up)
        key = lo_ * n + hi_
        o = np.lexsort((w, key))
        key, lo_, hi_, w = key[o], lo_[o], hi_[o], w[o]
        first = np.r_[True, key[1:] != key[:-1]]
        lo_, hi_, w = lo_[first], hi_[first], np.maximum(w[first], 1e-300)  # explicit zeros are no edge
        g = coo_matrix((w, (lo_, hi_)), shape=(n, n)).tocsr()
        dist, pred = dijkstra(g, directed=False, indices=0, return_predecessors=True)
        if not math.isfinite(dist[1]):
            return math.inf, []
        seq = [1]
        while seq[-1] != 0:
            seq.append(int(pred[seq[-1]]))
        self._wkey, self._wval = key[first], w
        return float(dist[1]), seq[::-1]

    def polyline(self, seq: list[int], arc_step: float) -> np.ndarray:
        """The node sequence as a polyline; arcs along the circumscribed polygon of each arc (vertices
        at radius ``r / cos(step / 2)``, so that the chords stay outside the disk)."""
        pts = [self.pts[seq[0]]]
        for u, v in zip(seq[:-1], seq[1:]):
            arc = self._arc(u, v)
            line_len = float(np.linalg.norm(self.pts[v] - self.pts[u]))
            key = min(u, v) * self.n_nodes + max(u, v)
            p = int(np.searchsorted(self._wkey, key))
            weight = float(self._wval[p]) if p < len(self._wkey) and self._wkey[p] == key else math.inf
            if arc is not None and weight > line_len + 1e-12 * self.scale \
                    and self.circle[u] == self.circle[v] == arc[0]:
                k, a0, a1, first = arc
                m = max(1, int(math.ceil((a1 - a0) / arc_step)))
                h = (a1 - a0) / m
                rr = self.R[k] / math.cos(h / 2) * (1 + 1e-9)
                mids = a0 + h * (np.arange(m) + 0.5)
                if first != u:  # traversed clockwise
                    mids = mids[::-1]
                for a in mids:
                    pts.append(self.C[k] + rr * np.array([math.cos(a), math.sin(a)]))
            pts.append(self.pts[v])
        poly = np.array(pts)
        keep = np.r_[True, np.linalg.norm(np.diff(poly, axis=0), axis=1) > 1e-12]
        return poly[keep]


def shortest_path(world: World | str, arc_step: float = 0.05, margin: float = 1e-6) -> tuple[float, np.ndarray]:
    """Exact shortest path length and a polyline approximation of the path.

    Parameters
    ----------
    world : World or bundled name; a 2-D point world of circles and boxes
    arc_step : maximal angle (radians) of one polyline chord along an arc
    margin : clearance of the polyline, relative to the bounds diagonal

    Returns
    -------
    (length, polyline)
        ``length`` is exact (``inf`` if start and goal are not connected). The polyline is the
        shortest path around the obstacles grown by ``margin`` (exact tangents touch their
        obstacle, which a conservative validator rejects), along the circumscribed polygon of each
        arc so that its chords stay outside; it is a valid path a little longer than ``length``.
    """
    w = _as_world(world)
    _check_exact(w)
    length, seq = _Graph(w).dijkstra()
    if not seq:
        return length, np.zeros((0, 2))
    return float(length), shortest_polyline(w, arc_step, margin, length)[1]


def shortest_polyline(world: World | str, arc_step: float = 0.05, margin: float = 1e-6,
                      exact: float | None = None, deadline: float | None = None,
                      subset: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float, np.ndarray]:
    """The valid polyline of :func:`shortest_path` alone (one graph instead of two when the grown
    obstacles leave the optimum's gaps open): ``(length of the grown optimum, polyline)``.

    ``exact``: the exact length when known; it tells whether growing closed a gap (then the polyline
    follows the exact graph instead). ``(inf, empty)`` when no path exists. ``deadline``
    (``time.perf_counter()`` value): raise :class:`GraphTimeout` once it passes (checked between
    chunks of segment tests, so the overrun is one chunk). ``subset`` ``(disk indices, box indices)``:
    only these obstacles' tangents and corners are graph nodes (every obstacle still blocks), so the
    result is the shortest path that bends only at them: valid, and the optimum whenever the
    optimum bends only there (a corridor graph around a seed path).
    """
    w = _as_world(world)
    _check_exact(w)
    g = _Graph(w, margin * float(np.linalg.norm(w.upper - w.lower)), deadline, subset)
    grown, seq = g.dijkstra()
    if exact is None and not seq:
        exact = _Graph(w, 0.0, deadline, subset).dijkstra()[0]
    if exact is not None and math.isfinite(exact) and not (seq and grown <= exact * (1 + 1e-4)):
        g = _Graph(w, 0.0, deadline, subset)  # the grown obstacles closed a gap that was open
        grown, seq = g.dijkstra()
    if not seq:
        return math.inf, np.zeros((0, 2))
    return float(grown), g.polyline(seq, arc_step)


def shortest_path_length(world: World | str) -> float:
    """Exact shortest path length of a 2-D point world (see :func:`shortest_path`)."""
    w = _as_world(world)
    _check_exact(w)
    return _Graph(w).dijkstra()[0]


def warm_up() -> None:
    """Compile the graph's kernels on a tiny world (planners call it before their clock starts)."""
    from .world import world_from_dict

    w = world_from_dict({"format": "armplan-world/1", "name": "warm-up", "bounds": {"lower": [0, 0], "upper": [10, 10]},
                         "start": [1, 1], "goal": [9, 9],
                         "obstacles": [{"type": "sphere", "center": [5, 5], "radius": 1},
                                       {"type": "sphere", "center": [7, 3], "radius": 1},
                                       {"type": "box", "center": [3, 7], "size": [1, 1]}]}, "warm-up")
    shortest_polyline(w)


def best_known_length(world: World | str) -> float | None:
    """The optimum to measure gaps against: exact for 2-D point worlds, else ``x-best-known-length``.

    Returns ``None`` when neither is available (e.g. arm worlds).
    """
    w = _as_world(world)
    if exact_applies(w):
        return shortest_path_length(w)
    v = w.extras.get("x-best-known-length")
    return float(v) if v is not None else None


__all__ = ["GraphTimeout", "best_known_length", "warm_up", "exact_applies", "shortest_path", "shortest_path_length", "shortest_polyline"]
