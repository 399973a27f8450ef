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
are dropped. The segment tests run in one compiled batch (numba), so worlds of a few hundred
obstacles take about a second.

For worlds where no exact method is implemented (3-D), :func:`best_known_length` returns the world
file's ``x-best-known-length`` key (see docs/benchmarks.md for how it was computed).
"""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .world import World, load_world

#: relative tolerance for "touches" (tangent segments touch their circles exactly)
_EPS = 1e-9

try:
    import numba as _nb
except Exception:  # pragma: no cover - numba is a dependency
    _nb = None


def _segments_clear_py(a, b, C, R, blo, bhi, eps, out):  # pragma: no cover - numba's source
    """``out[i]``: segment ``a[i] -> b[i]`` enters no disk (``R - eps``) and no box (shrunk by eps)."""
    n = a.shape[0]
    for i in range(n):
        ax, ay, bx, by = a[i, 0], a[i, 1], b[i, 0], b[i, 1]
        vx, vy = bx - ax, by - ay
        vv = vx * vx + vy * vy
        ok = True
        for k in range(C.shape[0]):
            ux, uy = ax - C[k, 0], ay - C[k, 1]
            r = R[k] - eps
            if r <= 0.0:
                continue
            t = 0.0
            if vv > 0.0:
                t = -(ux * vx + uy * vy) / vv
                t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            wx, wy = ux + t * vx, uy + t * vy
            if wx * wx + wy * wy < r * r:
                ok = False
                break
        if ok:
            for k in range(blo.shape[0]):
                tlo, thi = 0.0, 1.0
                hit = True
                for d in range(2):
                    lo = blo[k, d] + eps
                    hi = bhi[k, d] - eps
                    p = a[i, d]
                    v = vx if d == 0 else vy
                    if v == 0.0:
                        if not (lo < p < hi):
                            hit = False
                            break
                    else:
                        t1 = (lo - p) / v
                        t2 = (hi - p) / v
                        if t1 > t2:
                            t1, t2 = t2, t1
                        tlo = max(tlo, t1)
                        thi = min(thi, t2)
                        if not tlo < thi:
                            hit = False
                            break
                if hit and tlo < thi:
                    ok = False
                    break
        out[i] = ok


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


if _nb is not None:
    _segments_clear = _nb.njit(cache=True)(_segments_clear_py)
    _points_free = _nb.njit(cache=True)(_points_free_py)
else:  # pragma: no cover
    _segments_clear, _points_free = _segments_clear_py, _points_free_py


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


class _Graph:
    """Tangent visibility graph of one world (all in the world's SI/dimensionless units).

    ``margin`` grows every obstacle (disks by ``margin``, boxes by ``margin`` on every side): the
    optimum around the grown obstacles is a valid path for a conservative validator.
    """

    def __init__(self, w: World, margin: float = 0.0) -> None:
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
        self._build()

    # -- batched predicates ----------------------------------------------------------------------
    def _free(self, p: np.ndarray, own: np.ndarray | None = None) -> np.ndarray:
        p = np.ascontiguousarray(p, dtype=float).reshape(-1, 2)
        own = np.full(len(p), -1, dtype=np.int64) if own is None else np.ascontiguousarray(own, dtype=np.int64)
        out = np.zeros(len(p), dtype=np.bool_)
        _points_free(p, own, self.C, self.R, self.blo, self.bhi, self.lo, self.hi, self.eps, out)
        return out

    def _clear(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a, dtype=float).reshape(-1, 2)
        b = np.ascontiguousarray(b, dtype=float).reshape(-1, 2)
        out = np.zeros(len(a), dtype=np.bool_)
        if len(a):
            _segments_clear(a, b, self.C, self.R, self.blo, self.bhi, self.eps, out)
        return out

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
        lo, hi = self.blo, self.bhi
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

        # point-to-point segments (start, goal, corners), supporting at both corner ends
        I, J = np.triu_indices(nP, 1)
        if len(I):
            u = P[J] - P[I]
            m = self._supporting(Q[I], u) & self._supporting(Q[J], u)
            I, J = I[m], J[m]
            clear = self._clear(P[I], P[J])
            ea.append(I[clear])
            eb.append(J[clear])
            el.append(np.linalg.norm(P[J[clear]] - P[I[clear]], axis=1))
        count = nP
        # tangents from the fixed points to each disk (a tangent point inside another obstacle makes
        # its segment end inside it, which the segment test rejects: only the bounds are checked here)
        pi_, ki, T = self._point_tangents(P)
        if len(pi_):
            ok = self._in_bounds(T) & self._supporting(Q[pi_], T - P[pi_])
            pi_, ki, T = pi_[ok], ki[ok], T[ok]
            ok = self._clear(P[pi_], T)
            pi_, ki, T = pi_[ok], ki[ok], T[ok]
            idx = count + np.arange(len(T))
            count += len(T)
            nodes.append(T)
            circle.append(ki)
            ea.append(pi_)
            eb.append(idx)
            el.append(np.linalg.norm(T - P[pi_], axis=1))
        # bitangents of disk pairs
        bi, bj, A, B = self._bitangents()
        if len(bi):
            ok = self._in_bounds(A) & self._in_bounds(B)
            bi, bj, A, B = bi[ok], bj[ok], A[ok], B[ok]
            ok = self._clear(A, B)
            bi, bj, A, B = bi[ok], bj[ok], A[ok], B[ok]
            ia = count + np.arange(len(A))
            ib = ia + len(A)
            count += 2 * len(A)
            nodes += [A, B]
            circle += [bi, bj]
            ea.append(ia)
            eb.append(ib)
            el.append(np.linalg.norm(B - A, axis=1))
        self.pts = np.concatenate(nodes)
        self.circle = np.concatenate(circle)
        self.n_nodes = len(self.pts)
        self.arcs: dict[tuple[int, int], tuple[int, float, float, int]] = {}
        self._arcs(ea, eb, el)
        self.ea = np.concatenate(ea) if ea else np.zeros(0, dtype=np.int64)
        self.eb = np.concatenate(eb) if eb else np.zeros(0, dtype=np.int64)
        self.el = np.concatenate(el) if el else np.zeros(0)

    # -- arcs ----------------------------------------------------------------------------------
    def _blocked_angles(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Critical angles of circle ``k`` (sorted, in [-pi, pi)) and, for each interval from one to the
        next (cyclically), whether it is blocked (inside another obstacle or outside the bounds)."""
        c, r = self.C[k], self.R[k]
        crit = [-math.pi]
        # other disks that cut circle k
        dv = self.C - c
        d = np.linalg.norm(dv, axis=1)
        m = (d < r + self.R) & (d > np.abs(r - self.R)) & (np.arange(len(self.R)) != k)
        if m.any():
            phi = np.arctan2(dv[m, 1], dv[m, 0])
            half = np.arccos(np.clip((r * r + d[m] ** 2 - self.R[m] ** 2) / (2 * r * d[m]), -1, 1))
            crit += list(phi - half) + list(phi + half)
        # lines: box edges (shrunk by eps, as in the segment test) and the bounds
        xs = [self.lo[0], self.hi[0]]
        ys = [self.lo[1], self.hi[1]]
        near = ((self.blo[:, 0] < c[0] + r) & (self.bhi[:, 0] > c[0] - r) &
                (self.blo[:, 1] < c[1] + r) & (self.bhi[:, 1] > c[1] - r))
        xs += list(self.blo[near, 0] + self.eps) + list(self.bhi[near, 0] - self.eps)
        ys += list(self.blo[near, 1] + self.eps) + list(self.bhi[near, 1] - self.eps)
        for X in xs:
            u = (X - c[0]) / r
            if abs(u) < 1:
                a = math.acos(u)
                crit += [a, -a]
        for Y in ys:
            u = (Y - c[1]) / r
            if abs(u) < 1:
                a = math.asin(u)
                crit += [a, math.pi - a]
        crit_a = np.unique(_wrap(np.array(crit)))
        nxt = np.append(crit_a[1:], crit_a[0] + 2 * math.pi)
        mid = 0.5 * (crit_a + nxt)
        pm = c + r * np.stack([np.cos(mid), np.sin(mid)], 1)
        own = np.full(len(mid), k, dtype=np.int64)
        return crit_a, ~self._free(pm, own)

    def _arcs(self, ea: list, eb: list, el: list) -> None:
        order = np.argsort(self.circle, kind="stable")
        circ = self.circle[order]
        starts = np.searchsorted(circ, np.arange(len(self.R)))
        ends = np.searchsorted(circ, np.arange(len(self.R)), side="right")
        for k in range(len(self.R)):
            idx = order[starts[k]:ends[k]]
            if len(idx) < 2:
                continue
            c, r = self.C[k], self.R[k]
            v = self.pts[idx] - c
            ang = np.arctan2(v[:, 1], v[:, 0])
            o = np.argsort(ang)
            idx, ang = idx[o], ang[o]
            crit, blocked = self._blocked_angles(k)
            nb = len(crit)
            # cumulative count of blocked intervals over two turns, for O(1) range queries
            cum = np.concatenate([[0], np.cumsum(np.concatenate([blocked, blocked]))])
            crit2 = np.concatenate([crit, crit + 2 * math.pi])
            m = len(idx)
            a0s = ang
            a1s = np.append(ang[1:], ang[0] + 2 * math.pi)
            # interval containing a0 (the last critical angle <= a0), and the one containing a1
            i0 = np.searchsorted(crit2, a0s, side="right") - 1
            i1 = np.searchsorted(crit2, a1s, side="left") - 1
            i1 = np.maximum(i1, i0)
            nblk = cum[np.minimum(i1 + 1, 2 * nb)] - cum[i0]
            for q in range(m):
                i, j = int(idx[q]), int(idx[(q + 1) % m])
                a0, a1 = float(a0s[q]), float(a1s[q])
                if a1 - a0 < 1e-15:  # coincident tangent points: zero-length link
                    ea.append(np.array([i]))
                    eb.append(np.array([j]))
                    el.append(np.array([0.0]))
                    continue
                if nblk[q] == 0:
                    ea.append(np.array([i]))
                    eb.append(np.array([j]))
                    el.append(np.array([r * (a1 - a0)]))
                    key = (min(i, j), max(i, j))
                    cand = (k, a0, a1, i)
                    if key not in self.arcs or r * (a1 - a0) < r * (self.arcs[key][2] - self.arcs[key][1]):
                        self.arcs[key] = cand

    # -- search ------------------------------------------------------------------------------------
    def dijkstra(self) -> tuple[float, list[int]]:
        """Length of the shortest path and its node sequence (``inf, []`` when there is none)."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        n = self.n_nodes
        a, b, w = self.ea, self.eb, self.el
        if not len(a):
            return math.inf, []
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
        self._w = dict(zip(zip(lo_.tolist(), hi_.tolist()), w.tolist()))
        return float(dist[1]), seq[::-1]

    def polyline(self, seq: list[int], arc_step: float) -> np.ndarray:
        """The node sequence as a polyline; arcs along the circumscribed polygon of each arc (vertices
        at radius ``r / cos(step / 2)``, so that the chords stay outside the disk)."""
        pts = [self.pts[seq[0]]]
        for u, v in zip(seq[:-1], seq[1:]):
            key = (min(u, v), max(u, v))
            arc = self.arcs.get(key)
            line_len = float(np.linalg.norm(self.pts[v] - self.pts[u]))
            if arc is not None and self._w.get(key, math.inf) > line_len + 1e-12 * self.scale \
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
                      exact: float | None = None) -> tuple[float, np.ndarray]:
    """The valid polyline of :func:`shortest_path` alone (one graph instead of two when the grown
    obstacles leave the optimum's gaps open): ``(length of the grown optimum, polyline)``.

    ``exact``: the exact length when known; it tells whether growing closed a gap (then the polyline
    follows the exact graph instead). ``(inf, empty)`` when no path exists.
    """
    w = _as_world(world)
    _check_exact(w)
    g = _Graph(w, margin * float(np.linalg.norm(w.upper - w.lower)))
    grown, seq = g.dijkstra()
    if exact is None and not seq:
        exact = _Graph(w).dijkstra()[0]
    if exact is not None and math.isfinite(exact) and not (seq and grown <= exact * (1 + 1e-4)):
        g = _Graph(w)  # the grown obstacles closed a gap that was open
        grown, seq = g.dijkstra()
    if not seq:
        return math.inf, np.zeros((0, 2))
    return float(grown), g.polyline(seq, arc_step)


def shortest_path_length(world: World | str) -> float:
    """Exact shortest path length of a 2-D point world (see :func:`shortest_path`)."""
    w = _as_world(world)
    _check_exact(w)
    return _Graph(w).dijkstra()[0]


def best_known_length(world: World | str) -> float | None:
    """The optimum to measure gaps against: exact for 2-D point worlds, else ``x-best-known-length``.

    Returns ``None`` when neither is available (e.g. arm worlds).
    """
    w = _as_world(world)
    if exact_applies(w):
        return shortest_path_length(w)
    v = w.extras.get("x-best-known-length")
    return float(v) if v is not None else None


__all__ = ["best_known_length", "exact_applies", "shortest_path", "shortest_path_length", "shortest_polyline"]
