"""Global seeds shared by the planners: a random roadmap, and paths turned into vultures.

* :func:`roadmap_paths` builds a random roadmap (uniform free samples, k nearest neighbours, every
  edge checked with the exact ``problem.segments_free``), grows it until start and goal connect,
  and returns the shortest roadmap path plus via-node alternatives in other homotopy classes.
  Memetic uses it as its global stage; CC-AVOA's ``init="roadmap"`` uses it to seed vultures.
* :func:`bridge_samples` draws free points in narrow passages (the bridge test: the midpoint of
  two nearby points that both lie inside obstacles), which uniform sampling almost never hits
  (the suite's 3-D ``narrow`` worlds: a hole of 0.6-1.5 in a 50 x 50 wall, 1e-5 of the volume).
* :func:`waypoints_on_path` places ``k`` waypoints on a path so that the polyline start ->
  waypoints -> goal **is** that path (every vertex kept, the spare waypoints spread along the
  longest segments): a valid path stays valid when encoded as a vulture.

Both use only the :class:`~armplan.problem.Problem` interface, so they work in any point world.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ..problems.base import Problem

#: the roadmap stops growing here (memory bound, independent of any iteration budget)
MAX_SAMPLES = 200_000
#: segment checks between two deadline checks in a world of about 1000 obstacles (scaled by the
#: obstacle count, so that the work between two checks is about the same in every world)
_CHUNK = 1024
#: point or segment tests times obstacles between two deadline checks (about 2 ms of compiled tests)
_PAIR_WORK = 1 << 20


def check_chunk(problem: Problem) -> int:
    """Segments (or points) per ``problem`` call between two deadline checks: bounded work per chunk,
    whatever the number of obstacles (:data:`_PAIR_WORK` segment-obstacle tests, 64 to 8192 segments)."""
    obs = getattr(problem, "obstacles", None)
    n = len(obs) if obs is not None else 1000
    return int(min(8192, max(64, _PAIR_WORK // max(1, n))))


class _Late(Exception):
    """The deadline passed between two steps of a roadmap round."""


def _points_free(problem: Problem, p: np.ndarray, tick: Callable[[], None] | None) -> np.ndarray:
    """``problem.points_free(p)``, in chunks of bounded work with ``tick()`` (a deadline check) before each."""
    if tick is None:
        return problem.points_free(p)
    chunk = check_chunk(problem)
    out = np.zeros(len(p), dtype=bool)
    for c in range(0, len(p), chunk):
        tick()
        out[c:c + chunk] = problem.points_free(p[c:c + chunk])
    return out


def bridge_samples(problem: Problem, rng: np.random.Generator, n: int, sigma: float,
                   tick: Callable[[], None] | None = None) -> np.ndarray:
    """Free points from ``n`` bridge tests (Hsu, Jiang, Reif, Sun 2003, "The bridge test for
    sampling narrow passages"): ``p`` inside an obstacle, ``q = p + N(0, sigma^2 I)``; the midpoint
    is kept when ``q`` is not free and the midpoint is.

    In a point world ``p`` is drawn inside the spheres and boxes directly (an obstacle with
    probability proportional to its volume, then uniformly inside it), so no draw is wasted on
    free space; otherwise ``p`` is a uniform draw in the bounds that is not free. ``tick``: called
    between chunks of the point tests (a deadline check that raises); the draws do not depend on it.
    """
    d = problem.dim
    lo, hi = problem.lower, problem.upper
    obs = getattr(problem, "obstacles", None)
    S = getattr(obs, "n_spheres", 0) if obs is not None else 0
    B = getattr(obs, "n_boxes", 0) if obs is not None else 0
    if S + B:
        r, half = np.asarray(obs.sphere_radii), np.asarray(obs.box_half)
        unit = np.pi if d == 2 else 4.0 * np.pi / 3.0
        vol = np.concatenate([unit * r ** d, np.prod(2 * half, axis=1)])
        k = rng.choice(S + B, size=n, p=vol / vol.sum())
        u = rng.random((n, d))
        p = np.empty((n, d))
        sph = k < S
        if sph.any():  # uniform in the ball: a Gaussian direction, radius r * U^(1/d)
            g = rng.standard_normal((int(sph.sum()), d))
            g /= np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-300)
            ks = k[sph]
            p[sph] = obs.sphere_centers[ks] + g * (r[ks] * u[sph, 0] ** (1.0 / d))[:, None]
        bx = ~sph
        if bx.any():
            kb = k[bx] - S
            p[bx] = obs.box_centers[kb] + (2 * u[bx] - 1) * half[kb]
    else:
        p = lo + rng.random((n, d)) * (hi - lo)
        p = p[~_points_free(problem, p, tick)]
    q = p + rng.normal(0.0, sigma, p.shape)
    q_in = (q >= lo).all(1) & (q <= hi).all(1)
    blocked = ~_points_free(problem, q, tick)
    m = 0.5 * (p + q)
    keep = blocked & q_in
    m = m[keep]
    return m[_points_free(problem, m, tick)] if len(m) else m


def roadmap_paths(problem: Problem, rng: np.random.Generator, deadline: float | None, samples: int,
                  neighbors: int, candidates: int = 1, max_rounds: int | None = None,
                  bridge: int = 0, bridge_sigma: float = 0.02, sep: float = 0.1, ladder: bool = False,
                  ends: bool = False, alt_share: float = 0.25) -> tuple[list[np.ndarray] | None, int]:
    """Roadmap paths from start to goal, shortest first, and the number of segment checks.

    ``samples`` free-space candidates are drawn per round until start and goal connect; ``None``
    when the deadline passes first, after ``max_rounds`` rounds, or when the roadmap reaches
    :data:`MAX_SAMPLES` points (a world whose start and goal are not connected ends there, with a
    clean failure). ``bridge`` bridge tests per round (:func:`bridge_samples`, spread ``sigma =
    bridge_sigma`` times the bounds diagonal; scaled with the rounds like ``samples``) add nodes in
    narrow passages: point tests only, so they cost far less than the segment checks of the edges.
    ``ends``: also an edge from start and from goal to every node (2 checks per node, once).
    ``sep``, ``ladder``: how alternatives are told apart (:func:`alternatives`; ``ladder``: by the
    ladder test on ``problem``, stopped after ``alt_share`` of the time left with the candidates
    found so far).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra
    from scipy.spatial import cKDTree

    d = problem.dim
    lo, hi = problem.lower, problem.upper
    # the straight line first: when it is free it is the shortest path, and a kNN roadmap would only
    # find it if start and goal happened to be neighbours (3-D dense suite worlds: most lines are free)
    s0, g0 = np.asarray(problem.start, float)[None], np.asarray(problem.goal, float)[None]
    if problem.segments_free(s0, g0)[0]:
        return [np.concatenate([s0, g0])], 1
    pts = np.empty((0, d))
    checks = 1
    rounds = 0
    M = np.int64(MAX_SAMPLES + 2)
    known = np.zeros(0, dtype=np.int64)      # sorted keys i * M + j of the pairs checked so far
    known_free = np.zeros(0, dtype=bool)
    chunk = check_chunk(problem)

    def tick() -> None:
        # every step of a round is bounded work (chunks of tests, a tree over the points), and the
        # deadline is checked between any two of them
        if deadline is not None and time.perf_counter() >= deadline:
            raise _Late

    while True:
        rounds += 1
        # constant rounds first, then doubling: the total work stays linear in the final size
        grow = max(1, 2 ** (rounds - 3))
        try:
            cand = lo + rng.random((samples * grow, d)) * (hi - lo)
            ok = np.zeros(len(cand), dtype=bool)
            for c in range(0, len(cand), chunk):
                tick()
                ok[c:c + chunk] = problem.points_free(cand[c:c + chunk])
            pts = np.concatenate([pts, cand[ok]])
            if bridge:
                diag = float(np.linalg.norm(hi - lo))
                pts = np.concatenate([pts, bridge_samples(problem, rng, int(bridge) * grow, bridge_sigma * diag,
                                                          tick=tick)])
            tick()
            allp = np.concatenate([problem.start[None], problem.goal[None], pts])
            m = len(allp)
            kk = min(neighbors + 1, m)
            tree = cKDTree(allp)
            idx = np.empty((m, kk), dtype=np.int64)
            for c in range(0, m, chunk):
                tick()
                idx[c:c + chunk] = tree.query(allp[c:c + chunk], kk)[1].reshape(-1, kk)
            i = np.repeat(np.arange(m), kk - 1)
            j = idx[:, 1:].ravel()
            tick()
            # symmetric kNN graph: an edge once, whichever end found it (unique int64 keys i * M + j sort
            # exactly as the (i, j) rows would, and many times faster than a row-wise unique)
            if ends:
                # start and goal to every node: a shortest path is a few long free chords between bends,
                # which k nearest neighbours (short edges) approximate only with detours
                i = np.concatenate([i, np.zeros(m, np.int64), np.ones(m, np.int64)])
                j = np.concatenate([j, np.arange(m), np.arange(m)])
            keys = np.unique(np.minimum(i, j).astype(np.int64) * M + np.maximum(i, j))
            pairs = np.stack([keys // M, keys % M], 1)
            keep = pairs[:, 0] != pairs[:, 1]
            pairs, keys = pairs[keep], keys[keep]
            tick()
            pos = np.searchsorted(known, keys)
            seen = (pos < len(known)) & (known[np.minimum(pos, len(known) - 1)] == keys) if len(known) else \
                np.zeros(len(keys), dtype=bool)
            free = np.zeros(len(keys), dtype=bool)
            free[seen] = known_free[pos[seen]]
            new = np.nonzero(~seen)[0]
            # only the new pairs are checked, in chunks, so that a deadline is never overrun by much
            for c in range(0, len(new), chunk):
                tick()
                q = new[c:c + chunk]
                free[q] = problem.segments_free(allp[pairs[q, 0]], allp[pairs[q, 1]])
                checks += len(q)
            tick()
            # keys are sorted already (np.unique): the memo of checked pairs needs no sort
            known, known_free = keys, free
            e = pairs[free]
            w = np.linalg.norm(allp[e[:, 0]] - allp[e[:, 1]], axis=1)
            g = coo_matrix((w, (e[:, 0], e[:, 1])), shape=(m, m)).tocsr()
            tick()
            dist, pred = dijkstra(g, directed=False, indices=[0, 1], return_predecessors=True)
        except _Late:
            return None, checks
        if np.isfinite(dist[0, 1]):
            break
        if deadline is not None and time.perf_counter() >= deadline:
            return None, checks
        if len(pts) >= MAX_SAMPLES or (max_rounds is not None and rounds >= max_rounds):
            return None, checks
    if not ladder:
        return alternatives(allp, dist, pred, candidates, sep), checks
    # a share of the time left at most: the candidates still have to be refined
    t_alt = None if deadline is None else time.perf_counter() + alt_share * max(0.0, deadline - time.perf_counter())
    late = (lambda: False) if t_alt is None else (lambda: time.perf_counter() >= t_alt)
    return alternatives(allp, dist, pred, candidates, sep, problem=problem, late=late), checks


def _at_fractions(path: np.ndarray, k: int) -> np.ndarray:
    """``k`` points of ``path`` at the arc-length fractions ``1/(k+1) .. k/(k+1)``, ``(k, d)``."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    f = np.arange(1, k + 1) / (k + 1) * s[-1]
    return np.stack([np.interp(f, s, path[:, c]) for c in range(path.shape[1])], 1)


def alternatives(allp: np.ndarray, dist: np.ndarray, pred: np.ndarray, candidates: int, sep: float = 0.1,
                 problem: Problem | None = None, rungs: int = 8, examine: int = 256,
                 late: Callable[[], bool] | None = None) -> list[np.ndarray]:
    """The shortest roadmap path plus via-node alternatives in other homotopy classes.

    A via node v gives the path start -> v -> goal of length ``d_s(v) + d_g(v)``. Nodes are taken
    in order of that length (up to 1.25 times the shortest). Without ``problem``, a node is a new
    candidate when it lies farther than ``sep`` times the roadmap's diagonal from every candidate
    so far (a cheap proxy for "another class"). With ``problem``, the **ladder test** decides: the
    via path is another class than a candidate when one of ``rungs`` straight segments between
    the two paths at equal arc-length fractions is blocked (``problem.segments_free``), i.e. an
    obstacle lies between them; if every rung is free the two bound a free ruled surface and are
    taken as the same class. Nodes closer than ``sep`` to a candidate are not tested (the first
    ``examine`` nodes beyond are; the search stops with the candidates so far when ``late()``).
    """
    def chain(src: int, v: int) -> list[int]:
        out = [v]
        while out[-1] != src:
            out.append(int(pred[src, out[-1]]))
        return out

    def via_path(v: int) -> np.ndarray:
        return allp[chain(0, v)[::-1] + chain(1, v)[1:]]

    via = dist[0] + dist[1]
    best = via[1]
    sep = float(sep) * float(np.linalg.norm(allp.max(0) - allp.min(0)))
    paths = [allp[chain(0, 1)[::-1]]]
    order = np.argsort(via)
    ok = np.isfinite(via[order]) & (via[order] <= 1.25 * best)
    order = order[: int(np.argmin(ok)) if not ok.all() else len(order)]
    # distance of every via node (in order) to the nearest node of any candidate so far, updated once
    # per new candidate: linear work per candidate (a node-by-node scan was quadratic in big roadmaps)
    near = np.full(len(order), np.inf)

    def update_near(q: np.ndarray) -> None:
        for c in range(0, len(order), 4096):
            P = allp[order[c:c + 4096]]
            d = np.linalg.norm(q[None, :, :] - P[:, None, :], axis=2).min(1)
            near[c:c + 4096] = np.minimum(near[c:c + 4096], d)

    pos = 0
    if problem is None:
        while len(paths) < int(candidates):
            update_near(paths[-1])
            far = np.nonzero(near[pos:] > sep)[0]
            if not len(far):
                break
            pos += int(far[0])
            paths.append(via_path(int(order[pos])))
            pos += 1
        return paths
    rung_pts = [_at_fractions(paths[0], rungs)]
    update_near(paths[0])
    d = allp.shape[1]

    def same(R: np.ndarray, c: int) -> np.ndarray:
        """Per via path (rung points ``R (b, rungs, d)``): every rung to candidate ``c`` is free."""
        a = R.reshape(-1, d)
        b = np.broadcast_to(rung_pts[c][None], R.shape).reshape(-1, d)
        return problem.segments_free(a, b).reshape(len(R), rungs).all(1)

    tested = 0
    n_known = len(paths)
    while len(paths) < int(candidates) and tested < examine:
        far = pos + np.nonzero(near[pos:] > sep)[0][:32]
        if not len(far) or (late is not None and late()):
            break
        tested += len(far)
        pos = int(far[-1]) + 1
        cand = [via_path(int(order[f])) for f in far]
        R = np.stack([_at_fractions(q, rungs) for q in cand])     # (b, rungs, d)
        # each undecided via path against one candidate at a time, in the candidates' order: most are
        # the first candidate's class and drop out after one test (far fewer rungs than all at once)
        undecided = np.arange(len(R))
        checked = np.zeros(len(R), dtype=np.int64)   # candidates it was found distinct from
        while len(undecided) and len(paths) < int(candidates):
            if late is not None and late():
                break
            need = undecided[checked[undecided] < len(paths)]
            if not len(need):
                r = int(undecided[0])   # distinct from every candidate: the next candidate
                paths.append(cand[r])
                rung_pts.append(R[r])
                undecided = undecided[1:]
                continue
            c = int(checked[need].min())
            grp = need[checked[need] == c]
            s_ = same(R[grp], c)
            checked[grp[~s_]] += 1
            undecided = undecided[~np.isin(undecided, grp[s_])]
        for q in paths[n_known:]:
            update_near(q)
        n_known = len(paths)
    return paths


def waypoints_on_path(path: np.ndarray, k: int) -> np.ndarray:
    """``k`` interior waypoints ``(k, dim)`` whose polyline with the path's ends is the path itself.

    Needs ``len(path) - 2 <= k`` interior vertices; the ``k - (len(path) - 2)`` spare waypoints are
    inserted one at a time into the currently longest piece (at its midpoint), so they spread
    along the long straight segments.
    """
    path = np.asarray(path, dtype=float)
    inner = len(path) - 2
    if inner > k:
        raise ValueError(f"waypoints_on_path: the path has {inner} interior vertices, more than k = {k}")
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    parts = np.ones(len(seg), dtype=int)  # pieces each segment is cut into
    for _ in range(k - inner):
        parts[int(np.argmax(seg / parts))] += 1
    out = []
    for s in range(len(seg)):
        a, b = path[s], path[s + 1]
        if s > 0:
            out.append(a)
        for q in range(1, parts[s]):
            out.append(a + (q / parts[s]) * (b - a))
    return np.array(out).reshape(k, path.shape[1])
