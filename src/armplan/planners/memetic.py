"""Memetic planner: a global seed path, then an exact-collision-aware local refinement.

Two stages, both inside the wall-time budget (``time_limit_s``, default 1 s: an anytime planner
needs one; a world without a path ends with a clean ``budget-exhausted`` failure within it, and the
roadmap's memory is bounded by ``_seeding.MAX_SAMPLES`` points whatever the budget):

1. **Seed** (global search, picks the homotopy class). ``seed="auto"`` (default), in a 2-D point
   world: the exact tangent visibility graph (:mod:`armplan.optimum`), built until ``exact_share``
   of the budget (a quiet-machine cost estimate skips it when it cannot fit; a build that passes its
   deadline stops cleanly), is the answer (nothing is left to refine; a world without a path is
   then a proven ``no-solution``). When it does not fit: the roadmap below, then the **corridor
   graph**, the exact graph whose nodes are the tangents and corners of the obstacles within
   ``corridor`` (times the bounds diagonal) of the roadmap paths, every obstacle still blocking,
   which picks the class and the exact bends at once (its shortest path is valid, and it is the
   optimum whenever the optimum bends only at those obstacles). In 3-D, ``auto`` is the roadmap.
   ``seed="roadmap"``: a
   random roadmap (uniform free samples, optionally ``bridge`` bridge-test samples for narrow
   passages, k nearest neighbours, every edge checked with the exact
   ``problem.segments_free``; :func:`armplan.planners._seeding.roadmap_paths`) searched with
   Dijkstra, grown until start and goal connect (only new edges are checked, in chunks between
   deadline checks; a round that cannot finish by the deadline is not started). Start and goal are
   also joined to every node they see (``ends``): a shortest path is a few long free chords, which
   short k-nearest-neighbour edges only approximate with detours of 10-20 % in 3-D. The
   ``candidates`` paths to probe are via-node alternatives told apart by the **ladder test**
   (``ladder``: an obstacle blocks a rung between the two paths at equal arc-length fractions, so
   they pass it on different sides). ``seed="ccavoa"``: a short CC-AVOA run on ``seed_share`` of
   the budget.
2. **Refinement** (local search, the "meme"): an elastic band with an exact line search. The
   path is resampled to spacing ``h``; each interior point moves towards the chord of its two
   neighbours (length is convex along that move, so every accepted move shortens the path); a
   move is accepted only if both adjacent segments are free (exact ``segments_free``), else that
   point's step halves (and doubles again after a success, up to the full move). Even and odd points alternate so that
   the moves checked together never share a segment. After each round the redundant nodes are
   removed (optimal pruning over the visibility DAG) and ``h`` shrinks, until the length stops
   improving or the budget ends. In point worlds the sweeps run compiled
   (:mod:`armplan.planners._band_kernel`, the same points bit for bit as :func:`band_sweeps`).
3. **Restarts** (anytime): while budget is left, up to ``restarts`` fresh roadmaps (new samples)
   are drawn and their candidates probed; a class whose probe beats the incumbent is refined and
   kept if shorter. Session 5 (docs/benchmarks.md): in 3-D the tail of the gap was the homotopy
   class (the right class was never among the candidates), not the refinement.

Apart from the 2-D graphs (which read the world's circles and boxes), only the
:class:`~armplan.problems.base.Problem` interface is used (``points_free``, ``segments_free``),
so the planner works in any point world (spheres and boxes, 2-D and 3-D). The final path is
validated exactly by the base class like every other planner's. ``nodes`` of the result is the
pruned path: bends around an obstacle keep their arc samples (several nodes), which is the price
of being within a small fraction of a percent of the optimum.
"""
from __future__ import annotations

import gc
import time
from typing import ClassVar

import numpy as np

from ..params import Param
from ..problems import Problem
from ..result import Status
from ._seeding import _PAIR_WORK, roadmap_paths
from .base import Outcome, Planner, prune, register

SEEDS = ("auto", "roadmap", "ccavoa")


def _resample(path: np.ndarray, h: float) -> np.ndarray:
    """Insert points so that no segment is longer than ``h`` (original vertices kept)."""
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / h)))
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(a + t * (b - a))
    return np.concatenate(out)


def _resample_bends(path: np.ndarray, h: float, width: int = 4) -> np.ndarray:
    """Insert points at spacing ``h`` within ``width * h`` of every interior vertex only.

    After pruning, a path is long free chords meeting at bends near obstacles; only the bends
    need resolution, so the straight middles of long segments get no points.
    """
    out = [path[:1]]
    n = len(path)
    for s, (a, b) in enumerate(zip(path[:-1], path[1:])):
        L = float(np.linalg.norm(b - a))
        u = (b - a) / L if L > 0 else b - a
        ts: list[float] = []
        w = width * h
        near_a = s > 0          # a is a bend
        near_b = s + 1 < n - 1  # b is a bend
        if near_a:
            ts += list(np.arange(h, min(w, L) + 1e-12, h))
        if near_b:
            ts += list(L - np.arange(h, min(w, L) + 1e-12, h))
        ts = sorted(t for t in set(np.round(ts, 12)) if 0 < t < L)
        if ts:
            out.append(a + np.array(ts)[:, None] * u)
        out.append(b[None])
    return np.concatenate(out)


def _length(p: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def band_sweeps(problem: Problem, q: np.ndarray, step: np.ndarray, sweeps: int, tiny: float,
                deadline: float | None = None, compiled: bool | None = None) -> int:
    """Elastic-band sweeps on the points ``q`` and their steps ``step`` (both changed in place).

    In one sweep every interior point, odd ones first and then even ones (so that the moves
    checked together never share a segment), moves towards the chord of its two neighbours
    (target: half its projection on the chord, half the chord's midpoint, which evens the
    spacing) by its ``step``; the move is kept only if both adjacent segments are free
    (``problem.segments_free``), and then the step doubles (up to 1), else it halves (an exact line
    search spread over the sweeps). Stops after ``sweeps`` sweeps, after a sweep that moved the
    points by less than ``tiny`` in total, or at ``deadline``.

    Parameters
    ----------
    problem : the point problem
    q : (n, d) float array, the path's points (ends fixed)
    step : (n,) float array, the points' current steps in (0, 1]
    sweeps, tiny, deadline : as above
    compiled : use the compiled kernel (``_band_kernel``; the same points bit for bit); ``None``: when
        the problem is a point world of spheres and boxes on the numba backend

    Returns
    -------
    the number of segment checks made
    """
    if compiled is None:
        compiled = _band_applies(problem)
    n = len(q)
    if compiled:
        from ._band_kernel import band_sweeps_compiled

        obs = problem.obstacles
        # sweeps per call: about _PAIR_WORK segment-obstacle tests between two deadline checks
        per = max(1, _PAIR_WORK // max(1, 2 * n * max(1, len(obs))))
        done = 0
        while done < sweeps:
            if deadline is not None and time.perf_counter() >= deadline:
                break
            k, stopped = band_sweeps_compiled(q, step, min(per, sweeps - done), tiny, problem.lower,
                                              problem.upper, obs)
            done += k
            if stopped:
                break
        return 2 * max(0, n - 2) * done
    checks = 0
    for _sweep in range(sweeps):
        if deadline is not None and time.perf_counter() >= deadline:
            break
        moved = 0.0
        for parity in (1, 2):
            ii = np.arange(parity, n - 1, 2)
            if not len(ii):
                continue
            a, b, x = q[ii - 1], q[ii + 1], q[ii]
            ab = b - a
            L2 = np.maximum((ab * ab).sum(1), 1e-300)
            t = np.clip(((x - a) * ab).sum(1) / L2, 0.0, 1.0)
            proj = a + t[:, None] * ab
            target = 0.5 * proj + 0.25 * (a + b)
            cand = x + step[ii, None] * (target - x)
            ok = problem.segments_free(np.concatenate([a, cand]), np.concatenate([cand, b]))
            checks += 2 * len(ii)
            ok = ok[: len(ii)] & ok[len(ii):]
            for v in np.abs(cand[ok] - x[ok]).ravel():  # the kernel's summation order
                moved += float(v)
            q[ii[ok]] = cand[ok]
            step[ii[ok]] = np.minimum(1.0, 2.0 * step[ii[ok]])
            step[ii[~ok]] *= 0.5
        if moved < tiny:
            break
    return checks


def _band_applies(problem: Problem) -> bool:
    """The compiled band answers exactly what ``problem.segments_free`` would: a point problem of
    spheres and axis-aligned boxes, on the numba backend, with its own ``segments_free``."""
    from ..backend import resolve
    from ..problems.point import PointProblem

    return (isinstance(problem, PointProblem) and resolve(problem.backend) == "numba"
            and "segments_free" not in vars(problem) and problem.dim <= 3)


def _band_warm_up() -> None:
    """Compile the band kernel on a tiny batch (before a planner's clock starts)."""
    from ..geometry.obstacles import Obstacles
    from ._band_kernel import band_sweeps_compiled

    obs = Obstacles(2, np.array([[1.0, 1.0]]), np.array([0.5]), np.array([[3.0, 3.0]]), np.array([[0.5, 0.5]]))
    band_sweeps_compiled(np.array([[0.0, 0.0], [2.0, 0.5], [4.0, 0.0]]), np.ones(3), 2, 0.0, np.zeros(2),
                         np.full(2, 5.0), obs)


@register
class Memetic(Planner):
    """Roadmap (or CC-AVOA) seed + elastic-band refinement with exact collision checks."""

    name: ClassVar[str] = "memetic"
    description: ClassVar[str] = ("global seed (random roadmap or CC-AVOA) + exact-collision-aware "
                                  "elastic-band refinement; anytime")
    reference: ClassVar[str] = "armplan (memetic: global metaheuristic/roadmap + local refinement)"
    PARAMS: ClassVar[tuple[Param, ...]] = (
        # an anytime planner needs a budget: without one a world with no path would grow the roadmap
        # to its memory bound (issue 11: runs of 5-17 s with the old default of none)
        Param("time_limit_s", 1.0, "float", "wall-time budget in seconds (kept within a chunk of checks); "
              "null: none (the roadmap stops at its memory bound)", range=(0, None), open=(True, False)),
        Param("seed", "auto", "str", "global stage: 'auto' (the exact 2-D graph when it fits in seed_share of "
              "the budget, else the roadmap), a random roadmap searched with Dijkstra, or a short CC-AVOA run",
              choices=SEEDS),
        Param("samples", None, "int", "roadmap samples per growth round; null: 400 in 2-D, 1200 in 3-D",
              range=(10, None)),
        Param("neighbors", 12, "int", "roadmap neighbours k per node", range=(2, None)),
        # off by default: in cluttered worlds bridge nodes crowd the k nearest neighbours and the roadmap
        # connects later (tuning seeds, 2-D dense at 0.1 s); the best-known runs use 4
        Param("bridge", 0.0, "float", "roadmap bridge tests per round as a multiple of samples (nodes in narrow "
              "passages, point tests only); 0: uniform samples only", range=(0.0, None)),
        Param("seed_share", 0.5, "float", "share of the time budget the seed (exact graph, CC-AVOA) may use",
              range=(0.0, 1.0), open=(True, True)),
        # tuning seeds, 2-D dense at 0.1 s: when the whole graph does not fit, the roadmap rarely
        # finds the optimum's class in what is left, so the exact graph gets most of the budget
        Param("exact_share", 0.7, "float", "2-D, seed='auto': share of the budget the whole exact graph may use",
              range=(0.0, 1.0), open=(True, True)),
        Param("corridor", 0.1, "float", "2-D, when the whole exact graph does not fit: the exact graph of the "
              "obstacles within this fraction of the bounds diagonal of the roadmap paths; 0: off",
              range=(0.0, None)),
        Param("sweeps", 30, "int", "elastic-band sweeps per refinement round", range=(1, None)),
        Param("tol", 1e-7, "float", "stop refining when a round gains less than this fraction of the length",
              range=(0.0, None)),
        Param("max_rounds", 12, "int", "refinement rounds of the chosen candidate", range=(0, None)),
        Param("candidates", 6, "int", "roadmap candidate paths in distinct homotopy classes to probe",
              range=(1, None)),
        Param("class_sep", 0.03, "float", "roadmap candidates: a via node starts a new candidate when it is farther "
              "than this fraction of the bounds diagonal from every candidate so far", range=(0.0, None)),
        Param("ladder", True, "bool", "tell roadmap candidates apart by the ladder test (an obstacle between "
              "the two paths) instead of by distance alone"),
        Param("alt_share", 0.25, "float", "ladder test: share of the time left it may use", range=(0.0, 1.0)),
        Param("ends", True, "bool", "roadmap: also connect start and goal to every node they see (one- and "
              "two-bend paths directly)"),
        Param("restarts", 8, "int", "with budget left after refining, up to this many fresh roadmaps (new "
              "samples, their candidates probed; the shorter class is kept)", range=(0, None)),
        Param("probe_rounds", 2, "int", "coarse refinement rounds per candidate before choosing one",
              range=(0, None)),
    )

    def warm_up(self, problem: Problem) -> None:
        from .. import _jit
        from ..optimum import exact_applies, warm_up

        if exact_applies(problem.world):
            _jit.warm_up(("optimum",), warm_up)
        if _band_applies(problem):
            _jit.warm_up(("memetic-band",), _band_warm_up)

    # -- stage 1 ---------------------------------------------------------------------------------
    def _roadmap(self, problem: Problem, rng: np.random.Generator, deadline: float | None
                 ) -> tuple[list[np.ndarray] | None, int]:
        # 3-D: 1200 samples pick the right side of the spheres more often (measured over 24 seeds at
        # 0.1 s: median gap 0.11 % with 1200, 0.16 % with 800; docs/benchmarks.md)
        n = self.params["samples"] or (400 if problem.dim == 2 else 1200)
        return roadmap_paths(problem, rng, deadline, int(n), int(self.params["neighbors"]),
                             int(self.params["candidates"]), bridge=int(round(float(self.params["bridge"]) * n)),
                             sep=float(self.params["class_sep"]), ladder=bool(self.params["ladder"]), ends=bool(self.params["ends"]),
                             alt_share=float(self.params["alt_share"]))

    def _exact_seed(self, problem: Problem, deadline: float | None) -> list[np.ndarray] | None:
        """The exact 2-D optimum as the seed (``seed="auto"`` in 2-D point worlds), built until
        ``deadline``; ``None`` when it does not apply, when its cost estimate already exceeds the
        time left, or when the deadline passes first (the roadmap then has the rest of the budget)."""
        from ..optimum import GraphTimeout, exact_applies, shortest_polyline

        w = problem.world
        if not exact_applies(w) or not hasattr(problem, "obstacles"):
            return None
        if deadline is not None:
            o = w.obstacles
            m = 2 + 4 * o.n_boxes
            # quiet-machine cost, about 0.1 us per candidate segment (point pairs, point tangents,
            # bitangents; grid broad phase), measured on suite tuning worlds: skip hopeless graphs
            est = 1e-7 * (m * m / 2 + 2 * m * o.n_spheres + 2 * o.n_spheres ** 2)
            if est > deadline - time.perf_counter():
                return None
        try:
            _, poly = shortest_polyline(w, deadline=deadline)
        except GraphTimeout:
            return None
        return [poly] if len(poly) else []

    def _corridor(self, problem: Problem, paths: list[np.ndarray], deadline: float | None) -> np.ndarray | None:
        """The shortest path that bends only at obstacles within ``corridor`` (times the bounds
        diagonal) of the candidate ``paths``: the exact tangent graph of those obstacles, every
        obstacle still blocking (2-D point worlds; ``None`` when it does not apply, finds nothing or
        does not finish by ``deadline``)."""
        from ..optimum import GraphTimeout, exact_applies, shortest_polyline

        w = problem.world
        if not exact_applies(w) or not self.params["corridor"] or not hasattr(problem, "obstacles"):
            return None
        o = w.obstacles
        reach = float(self.params["corridor"]) * float(np.linalg.norm(problem.upper - problem.lower))
        a = np.concatenate([np.asarray(q[:-1], float) for q in paths])
        b = np.concatenate([np.asarray(q[1:], float) for q in paths])

        def near(c: np.ndarray, r: np.ndarray) -> np.ndarray:
            if not len(c):
                return np.zeros(0, dtype=np.int64)
            v = b - a
            out = []
            # obstacles in blocks (bounded memory and work between deadline checks)
            step = max(1, (1 << 17) // max(1, len(a)))
            for c0 in range(0, len(c), step):
                if deadline is not None and time.perf_counter() >= deadline:
                    raise GraphTimeout
                cc, rr = c[c0:c0 + step], r[c0:c0 + step]
                t = np.clip(((cc[:, None, :] - a[None]) * v[None]).sum(-1) / np.maximum((v * v).sum(-1), 1e-300), 0, 1)
                d = np.linalg.norm(a[None] + t[..., None] * v[None] - cc[:, None, :], axis=-1).min(1)
                out.append(c0 + np.nonzero(d - rr < reach)[0])
            return np.concatenate(out)

        try:
            sub = (near(np.asarray(o.sphere_centers), np.asarray(o.sphere_radii)),
                   near(np.asarray(o.box_centers), np.linalg.norm(o.box_half, axis=1)))
            L, poly = shortest_polyline(w, deadline=deadline, subset=sub)
        except GraphTimeout:
            return None
        return poly if len(poly) and np.isfinite(L) else None

    def _ccavoa_seed(self, problem: Problem, rng: np.random.Generator, deadline: float | None
                     ) -> tuple[np.ndarray | None, int]:
        from . import get

        sub = None if deadline is None else deadline - (1 - self.params["seed_share"]) * \
            max(0.0, deadline - time.perf_counter())
        res = get("ccavoa").solve(problem, rng=rng, time_limit_s=None if sub is None else
                                  max(1e-3, sub - time.perf_counter()))
        return ([res.path] if res else None), res.evaluations

    # -- stage 2 ---------------------------------------------------------------------------------
    def _refine(self, problem: Problem, path: np.ndarray, deadline: float | None, rounds: int,
                h: float | None = None) -> tuple[np.ndarray, int, list, float]:
        p = self.params
        diag = float(np.linalg.norm(problem.upper - problem.lower))
        h = _length(path) / 16.0 if h is None else h
        best = prune(problem, path, deadline=deadline)
        best_len = _length(best)
        hist = [best_len]
        checks = 0
        for _ in range(rounds):
            if deadline is not None and time.perf_counter() >= deadline:
                break
            q = _resample_bends(best, h)
            step = np.ones(len(q))
            checks += band_sweeps(problem, q, step, int(p["sweeps"]), 1e-12 * diag, deadline)
            # a round cut short by the deadline is still pruned and kept if shorter, but the prune
            # stops at the deadline too (a long resampled path costs O(n^2) checks otherwise)
            cur = prune(problem, q, deadline=deadline)
            cur_len = _length(cur)
            if cur_len < best_len and problem.validate(cur).valid:
                gain = best_len - cur_len
                best, best_len = cur, cur_len
                hist.append(best_len)
                if gain < p["tol"] * best_len and h < 1e-3 * diag:
                    break
            h = max(h * 0.5, 2e-4 * diag)
        return best, checks, hist, h

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        if deadline is None or not gc.isenabled():
            return self._plan_budgeted(problem, rng, deadline)
        # Python's cyclic collector, triggered by this run's allocations, walks the caller's whole heap:
        # in the suite harness such full collections paused 0.1 s runs for 30-100 ms (max 1.7-2.2x the
        # budget; 1.17x with the collector off, same runs, docs/benchmarks.md "Session 5"). The run makes
        # no reference cycles of its own (checked with gc.DEBUG_SAVEALL), so nothing is left uncollected.
        gc.disable()
        try:
            return self._plan_budgeted(problem, rng, deadline)
        finally:
            gc.enable()

    def _plan_budgeted(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        t0 = time.perf_counter()
        share = self.params["seed_share"]
        seed_deadline = None if deadline is None else t0 + share * (deadline - t0)
        t_ex = 0.0
        if self.params["seed"] == "auto":
            t_ex = time.perf_counter()
            exact = self._exact_seed(problem, None if deadline is None else
                                     t0 + self.params["exact_share"] * (deadline - t0))
            t_ex = time.perf_counter() - t_ex
            if exact == []:  # the exact graph proves that no path exists
                return Outcome(None, Status.NO_SOLUTION, "memetic: no path exists (exact 2-D visibility graph)")
            if exact is not None:  # the optimum itself: nothing left to refine
                return Outcome(exact[0], Status.EXACT, "exact seed (2-D visibility graph)", iterations=1,
                               extras={"seed": "exact", "seed_s": time.perf_counter() - t0})
        if self.params["seed"] == "ccavoa":
            paths, n0 = self._ccavoa_seed(problem, rng, seed_deadline)
        else:
            # the roadmap stops when connected; its deadline is the whole budget
            paths, n0 = self._roadmap(problem, rng, deadline)
        if not paths:
            st = Status.BUDGET_EXHAUSTED if deadline is not None else Status.NO_SOLUTION
            return Outcome(None, st, f"memetic: {self.params['seed']} seed found no path", evaluations=n0)
        seed_len = _length(paths[0])
        t_seed = time.perf_counter() - t0
        extras = {"seed_length": seed_len, "seed_s": t_seed, "candidates": len(paths)}
        if self.params["seed"] == "auto":
            extras["exact_s"] = t_ex
        if self.params["seed"] == "auto" and (deadline is None or time.perf_counter() < deadline):
            # 2-D, the whole graph did not fit: the exact graph of the obstacles near the roadmap paths,
            # which picks the homotopy class and the exact bends at once (the band refines only locally)
            t = time.perf_counter()
            cd = None if deadline is None else t + share * (deadline - t)
            poly = self._corridor(problem, paths, cd)
            if poly is not None and _length(poly) < seed_len and problem.validate(poly).valid:
                return Outcome(poly, Status.EXACT, "corridor graph (exact 2-D graph of the obstacles near the "
                               "roadmap paths)", iterations=1, evaluations=n0,
                               history=np.asarray([seed_len, _length(poly)]),
                               extras={**extras, "seed": "corridor", "corridor_s": time.perf_counter() - t})
        checks = 0
        restarts = 0

        def late() -> bool:
            return deadline is not None and time.perf_counter() >= deadline

        inc = None  # the incumbent: (length, path, history, chosen candidate, restart)
        while True:
            # probe each candidate class with a few coarse rounds, then refine the best one fully
            probed = []
            for k, path in enumerate(paths):
                if (k or inc is not None) and late():
                    break
                best, c, hist, h = self._refine(problem, np.asarray(path, float), deadline,
                                                int(self.params["probe_rounds"]) if len(paths) > 1 else 0)
                checks += c
                probed.append((_length(best), k, best, hist, h))
            if probed:
                probed.sort(key=lambda x: x[0])
                L, k, best, hist, h = probed[0]
                if inc is None or L < inc[0]:
                    best, c, hist2, _ = self._refine(problem, best, deadline, int(self.params["max_rounds"]), h)
                    checks += c
                    if inc is None or _length(best) < inc[0]:
                        inc = (_length(best), best, hist + hist2[1:], k, restarts)
            # anytime: while budget is left, a fresh roadmap (new samples) may find a shorter class (the
            # straight line needs none); only with a budget, or the loop would never end
            if deadline is None or restarts >= int(self.params["restarts"]) or len(inc[1]) == 2 or late():
                break
            more, n1 = self._roadmap(problem, rng, deadline)
            n0 += n1
            if not more:
                break
            restarts += 1
            paths = more
        _, best, hist, k, r = inc
        # refined + polished: the band's own prune is final, so the base class only validates it (its
        # full prune of a round cut short by the deadline ran 20-30 ms past the budget in 3-D)
        return Outcome(best, Status.EXACT, "", iterations=len(hist), evaluations=n0 + checks,
                       refined=best, polished=True,
                       history=np.asarray(hist), extras={**extras, "chosen": k, "restarts": restarts,
                                                         "chosen_restart": r})
