"""Exact shortest paths for 2-D worlds of circles, and best-known lengths for the others.

The shortest collision-free path between two points among disjoint or overlapping disks in a box
consists of straight segments tangent to the disks and arcs along their boundaries (a "tangent
visibility graph" with arcs). Every vertex of such a path where it bends is a tangent point:
corners where a disk meets another disk or a wall of the box are never reflex corners of the free
space, so a shortest path never bends there. Hence Dijkstra over

* segments: start-goal, tangents from start/goal to each circle, the four bitangents of each
  circle pair, each kept only if it is clear of every disk and inside the box,
* arcs: between angularly consecutive tangent points of the same circle, kept only if the arc
  does not enter another disk and stays inside the box,

returns the exact optimum (up to floating point). Tangent points inside another disk or outside
the box are dropped.

For worlds where no exact method is implemented (3-D, boxes), :func:`best_known_length` returns the
world file's ``x-best-known-length`` key (see docs/benchmarks.md for how it was computed).
"""
from __future__ import annotations

import heapq
import math

import numpy as np

from .errors import InputError
from .world import World, load_world

#: relative tolerance for "touches" (tangent segments touch their circles exactly)
_EPS = 1e-9


def _as_world(world: World | str) -> World:
    return world if isinstance(world, World) else load_world(world)


def _check_exact(w: World) -> None:
    if w.dim != 2 or w.obstacles.n_boxes or w.is_arm:
        raise InputError(f"world '{w.name}': the exact optimum needs a 2-D point world of circles only "
                         f"(dim={w.dim}, boxes={w.obstacles.n_boxes}); use best_known_length()")


class _Graph:
    """Tangent visibility graph of one world (all in the world's SI/dimensionless units)."""

    def __init__(self, w: World, margin: float = 0.0) -> None:
        self.C = np.asarray(w.obstacles.sphere_centers, dtype=float)
        self.R = np.asarray(w.obstacles.sphere_radii, dtype=float) + margin
        self.lo = np.asarray(w.lower, dtype=float)
        self.hi = np.asarray(w.upper, dtype=float)
        self.scale = float(np.linalg.norm(self.hi - self.lo))
        self.eps = _EPS * self.scale
        self.pts: list[np.ndarray] = []       # node coordinates
        self.circle: list[int] = []           # circle of a tangent node, -1 for start/goal
        self.adj: list[list[tuple[int, float, tuple]]] = []
        self.s = self._node(np.asarray(w.start, float), -1)
        self.g = self._node(np.asarray(w.goal, float), -1)
        self._build()

    # -- nodes and edges -------------------------------------------------------------------------
    def _node(self, p: np.ndarray, c: int) -> int:
        self.pts.append(p)
        self.circle.append(c)
        self.adj.append([])
        return len(self.pts) - 1

    def _edge(self, i: int, j: int, length: float, kind: tuple) -> None:
        self.adj[i].append((j, length, kind))
        self.adj[j].append((i, length, kind))

    def _point_ok(self, p: np.ndarray, own: tuple[int, ...]) -> bool:
        if np.any(p < self.lo - self.eps) or np.any(p > self.hi + self.eps):
            return False
        d = np.linalg.norm(self.C - p, axis=1) - self.R
        d[list(own)] = np.inf  # a tangent point lies on its own circle by construction
        return bool(np.all(d >= -self.eps))

    def _segment_ok(self, a: np.ndarray, b: np.ndarray, own: tuple[int, ...]) -> bool:
        # the box is convex: a segment is inside iff its ends are (ends are checked as nodes)
        ab = b - a
        L2 = float(ab @ ab)
        if L2 == 0.0:
            return True
        t = np.clip(((self.C - a) @ ab) / L2, 0.0, 1.0)
        d = np.linalg.norm(a + t[:, None] * ab - self.C, axis=1) - self.R
        d[list(own)] = np.inf
        if not np.all(d >= -self.eps):
            return False
        # a tangent segment touches its own circles only at its ends: check the midpoint side
        for k in own:
            m = 0.5 * (a + b)
            if np.linalg.norm(m - self.C[k]) < self.R[k] - self.eps:
                return False
        return True

    def _tangents_from_point(self, p: np.ndarray, k: int) -> list[np.ndarray]:
        c, r = self.C[k], self.R[k]
        v = p - c
        d = float(np.linalg.norm(v))
        if d < r - self.eps:
            return []
        if d <= r + self.eps:  # the point is on the circle: it is its own tangent point
            return [p.copy()]
        base = math.atan2(v[1], v[0])
        off = math.acos(r / d)
        return [c + r * np.array([math.cos(base + s * off), math.sin(base + s * off)]) for s in (1.0, -1.0)]

    def _bitangents(self, i: int, j: int) -> list[tuple[np.ndarray, np.ndarray]]:
        c1, r1, c2, r2 = self.C[i], self.R[i], self.C[j], self.R[j]
        v = c2 - c1
        d = float(np.linalg.norm(v))
        out = []
        base = math.atan2(v[1], v[0])
        # outer tangents (same side): exist unless one circle contains the other
        if d > abs(r1 - r2) + self.eps:
            off = math.acos((r1 - r2) / d)
            for s in (1.0, -1.0):
                n = np.array([math.cos(base + s * off), math.sin(base + s * off)])
                out.append((c1 + r1 * n, c2 + r2 * n))
        # inner (crossing) tangents: exist only for disjoint circles
        if d > r1 + r2 + self.eps:
            off = math.acos((r1 + r2) / d)
            for s in (1.0, -1.0):
                n = np.array([math.cos(base + s * off), math.sin(base + s * off)])
                out.append((c1 + r1 * n, c2 - r2 * n))
        return out

    def _arc_ok(self, k: int, a0: float, a1: float) -> bool:
        """Is the counter-clockwise arc of circle ``k`` from angle a0 to a1 (a1 > a0) free?"""
        c, r = self.C[k], self.R[k]
        # inside the box: the arc's extent is set by its ends and the axis extremes it contains
        for q in range(-4, 9):
            ang = q * math.pi / 2
            if a0 < ang < a1:
                p = c + r * np.array([math.cos(ang), math.sin(ang)])
                if np.any(p < self.lo - self.eps) or np.any(p > self.hi + self.eps):
                    return False
        for m in range(len(self.R)):
            if m == k:
                continue
            dv = self.C[m] - c
            d = float(np.linalg.norm(dv))
            rm = self.R[m]
            if d >= r + rm - self.eps:  # disjoint or touching from outside
                continue
            if d + r <= rm + self.eps:  # circle k inside circle m: the whole arc is covered
                return False
            if d + rm <= r + self.eps:  # circle m inside circle k: it never reaches k's boundary
                continue
            # the part of circle k inside circle m is an angular window around the direction to m
            phi = math.atan2(dv[1], dv[0])
            half = math.acos(np.clip((r * r + d * d - rm * rm) / (2 * r * d), -1.0, 1.0))
            lo_w, hi_w = phi - half, phi + half
            for sh in (-2 * math.pi, 0.0, 2 * math.pi, 4 * math.pi):
                if a0 < hi_w + sh - 1e-12 and lo_w + sh + 1e-12 < a1:
                    return False
        return True

    def _build(self) -> None:
        n = len(self.R)
        s, g = self.s, self.g
        ps, pg = self.pts[s], self.pts[g]
        on_circle: list[list[int]] = [[] for _ in range(n)]

        def tangent_node(p: np.ndarray, k: int) -> int | None:
            if not self._point_ok(p, (k,)):
                return None
            i = self._node(p, k)
            on_circle[k].append(i)
            return i

        if self._segment_ok(ps, pg, ()):
            self._edge(s, g, float(np.linalg.norm(pg - ps)), ("line",))
        for src in (s, g):
            p = self.pts[src]
            for k in range(n):
                for t in self._tangents_from_point(p, k):
                    if self._segment_ok(p, t, (k,)) and self._point_ok(t, (k,)):
                        i = tangent_node(t, k)
                        if i is not None:
                            self._edge(src, i, float(np.linalg.norm(t - p)), ("line",))
        for i in range(n):
            for j in range(i + 1, n):
                for a, b in self._bitangents(i, j):
                    if not (self._point_ok(a, (i,)) and self._point_ok(b, (j,))):
                        continue
                    if not self._segment_ok(a, b, (i, j)):
                        continue
                    ia, ib = tangent_node(a, i), tangent_node(b, j)
                    if ia is not None and ib is not None:
                        self._edge(ia, ib, float(np.linalg.norm(b - a)), ("line",))
        # arcs between angularly consecutive tangent points of each circle
        for k in range(n):
            nodes = on_circle[k]
            if len(nodes) < 2:
                continue
            c, r = self.C[k], self.R[k]
            ang = np.array([math.atan2(*(self.pts[i] - c)[::-1]) for i in nodes])
            order = np.argsort(ang)
            for q in range(len(order)):
                i0, i1 = order[q], order[(q + 1) % len(order)]
                a0, a1 = float(ang[i0]), float(ang[i1])
                if q == len(order) - 1:
                    a1 += 2 * math.pi
                if a1 - a0 < 1e-15:  # coincident tangent points: zero-length link
                    self._edge(nodes[i0], nodes[i1], 0.0, ("line",))
                    continue
                if self._arc_ok(k, a0, a1):
                    self._edge(nodes[i0], nodes[i1], r * (a1 - a0), ("arc", k, a0, a1, nodes[i0]))

    # -- search ------------------------------------------------------------------------------------
    def dijkstra(self) -> tuple[float, list[tuple[int, int, tuple]]]:
        dist = [math.inf] * len(self.pts)
        prev: list[tuple[int, tuple] | None] = [None] * len(self.pts)
        dist[self.s] = 0.0
        heap = [(0.0, self.s)]
        while heap:
            d, u = heapq.heappop(heap)
            if d > dist[u]:
                continue
            if u == self.g:
                break
            for v, w, kind in self.adj[u]:
                nd = d + w
                if nd < dist[v]:
                    dist[v] = nd
                    prev[v] = (u, kind)
                    heapq.heappush(heap, (nd, v))
        if not math.isfinite(dist[self.g]):
            return math.inf, []
        steps = []
        v = self.g
        while v != self.s:
            u, kind = prev[v]  # type: ignore[misc]
            steps.append((u, v, kind))
            v = u
        return dist[self.g], steps[::-1]


def shortest_path(world: World | str, arc_step: float = 0.05, margin: float = 1e-6) -> tuple[float, np.ndarray]:
    """Exact shortest path length and a polyline approximation of the path.

    Parameters
    ----------
    world : World or bundled name; a 2-D point world whose obstacles are all circles
    arc_step : maximal angle (radians) of one polyline chord along an arc
    margin : clearance of the polyline, relative to the bounds diagonal

    Returns
    -------
    (length, polyline)
        ``length`` is exact (``inf`` if start and goal are not connected). The polyline is the
        shortest path around the circles grown by ``margin`` (exact tangents touch their circle,
        which a conservative validator rejects), along the circumscribed polygon of each arc
        (vertices at radius ``r / cos(step / 2)``) so that its chords stay outside; it is a valid
        path a little longer than ``length``.
    """
    w = _as_world(world)
    _check_exact(w)
    length, steps = _Graph(w).dijkstra()
    if not steps:
        return length, np.zeros((0, 2))
    g = _Graph(w, margin * float(np.linalg.norm(w.upper - w.lower)))
    grown, steps_g = g.dijkstra()
    if steps_g and grown <= length * (1 + 1e-4):  # the grown circles may close a gap that was open
        steps = steps_g
    else:
        g = _Graph(w)
    pts = [g.pts[g.s]]
    for u, v, kind in steps:
        if kind[0] == "arc":
            _, k, a0, a1, first = kind
            m = max(1, int(math.ceil((a1 - a0) / arc_step)))
            h = (a1 - a0) / m
            rr = g.R[k] / math.cos(h / 2) * (1 + 1e-9)
            mids = a0 + h * (np.arange(m) + 0.5)
            if first != u:  # traversed clockwise
                mids = mids[::-1]
            for a in mids:
                pts.append(g.C[k] + rr * np.array([math.cos(a), math.sin(a)]))
        pts.append(g.pts[v])
    poly = np.array(pts)
    keep = np.r_[True, np.linalg.norm(np.diff(poly, axis=0), axis=1) > 1e-12]
    return float(length), poly[keep]


def shortest_path_length(world: World | str) -> float:
    """Exact shortest path length of a 2-D world of circles (see :func:`shortest_path`)."""
    w = _as_world(world)
    _check_exact(w)
    return _Graph(w).dijkstra()[0]


def best_known_length(world: World | str) -> float | None:
    """The optimum to measure gaps against: exact for 2-D circle worlds, else ``x-best-known-length``.

    Returns ``None`` when neither is available (e.g. arm worlds).
    """
    w = _as_world(world)
    if w.dim == 2 and not w.obstacles.n_boxes and not w.is_arm:
        return shortest_path_length(w)
    v = w.extras.get("x-best-known-length")
    return float(v) if v is not None else None


__all__ = ["best_known_length", "shortest_path", "shortest_path_length"]
