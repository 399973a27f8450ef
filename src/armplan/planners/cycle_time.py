"""The cycle-time planner: the default arm plan (``--preset cycle-time``), built for the shortest motion.

Units: rad (FANUC joint values), s. What a robot programmer wants from a pick-to-place move is the
shortest cycle time; every step below ranks candidates by the **jerk-limited** duration of the joint path
run stop-to-stop (:func:`armplan.trajectory.bounds.line_time` per joint line, closed form: exact for a path
that stops at its corners, an upper bound for the blended execution), and every motion it keeps is proven
free by the rigorous continuous whole-arm check (:meth:`JointProblem.segments_free`).

1. **Ends.** The flange orientation at the start and goal is free: the candidates are every free
   configuration over ``orientations`` random flange orientations x 8 IK branches x the joint turns
   (:mod:`armplan.problems.ends`), the arm IK's own pair included. Pairs are ranked by the duration of their
   straight joint line (obstacles ignored: the obstacle-free bound's own argmin, restricted to free ends
   and with the jerk limit).
2. **Direct move.** The best-ranked pairs' straight joint lines are checked in that order (``direct_checks``);
   the first free one is the best direct move. When it is within ``stop_ratio`` of the best line of any pair,
   nothing can be much faster and the planner stops.
3. **RRT-Connect in a time metric.** Otherwise (and to beat a slow direct move) each restart grows two
   RRT-Connect trees (Kuffner & LaValle 2000), rooted at the ``roots`` best start and goal configurations,
   in joint coordinates scaled by each joint's top speed (distances are seconds at full speed, so a fast
   wrist joint is cheap and a slow base joint expensive).
4. **Shortcut and smooth in the time metric.** The connected path is cut to its farthest visible nodes,
   then its end nodes are swapped for other free end configurations, random shortcuts and corner cuts are
   tried (Geraerts & Overmars 2007), and interior nodes are moved by shrinking random steps; a change is
   kept only when it is faster and its new joint lines are proven free.
5. **Restarts.** ``restarts`` seeded restarts (more, up to ``max_restarts``, while none has found a path; the
   first of those more is the compiled RRT-Connect of ``rrt_connect_compiled`` with its large budgets, for
   robots whose free space is too narrow for the restarts' 2,000 extensions, e.g. MotionBenchMaker's Fetch);
   the fastest path is kept (a path with corners replaces the direct move of step 2 only when it is faster even
   stopping at every corner: the ranking's blend credit is not a proven blend). The time-optimal, jerk-limited timing of the kept path
   (``armplan.trajectory.execute``) is the last step.

Candidate paths of the two-segment and local searches are proven line by line by the same rigorous check, fastest
first (``candidate_check``; :meth:`JointProblem.motion_free`, one compiled verdict-kernel call per line).

Every budget is a count of work (checks, samples, restarts), not of wall time, so that the same seed gives
the same path on a loaded machine; ``time_limit_s`` (default none) is an optional wall-time cap. ``work`` caps
the total (motion checks: rigorous joint lines plus the population kernel's lines, each line checked once per
solve): once it is spent no restart begins and the improvement rounds stop, and the fastest path found so far is
returned (anytime); the search for a first path is never cut. The default (2500) keeps the slowest generated
worlds (pillars, tight cells: 4-5-node paths) near 0.5 s CPU and costs them 5-10 % of duration
(docs/arm-motions.md).
"""
from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from ..backend import BACKEND, resolve
from ..errors import InputError
from ..params import Param
from ..problems import ArmProblem, JointProblem, Problem
from ..result import PlanResult, Status
from ..trajectory.limits import model_limits
from . import _cycle_kernels as ck
from .base import TIME_LIMIT, Outcome, Planner, register

HEADROOM = 0.01  #: the time-optimal timing keeps 1 % of every limit (trajectory.topp.DEFAULT_HEADROOM)
RANKED_PAIRS = 4000  #: end pairs whose line time is computed (preselected by the cheaper speed-only time)
#: two-segment candidates per batched check (growing: a hit among the fastest spares the rest)
VIA_CHUNKS = (128, 256)
#: share of the most blending could save that the ranking credits (``_Search.path_times``); measured on the
#: bundled worlds the time-optimal blended timing saved 0-50 % of it (docs/arm-motions.md)
BLEND_GAIN = 0.35


@register
class CycleTime(Planner):
    """Shortest-cycle-time joint path between free end configurations (module docstring)."""

    name: ClassVar[str] = "cycle_time"
    requires_arm: ClassVar[bool] = True
    description: ClassVar[str] = ("cycle-time planner: free end configurations ranked by line time, direct move, "
                                  "time-metric RRT-Connect, time shortcuts, restarts (the default arm plan)")
    reference: ClassVar[str] = ("J. J. Kuffner, S. M. LaValle, RRT-Connect, ICRA 2000; R. Geraerts, M. Overmars, "
                                "Creating high-quality paths for motion planning, IJRR 2007")
    PARAMS: ClassVar[tuple[Param, ...]] = (
        Param("orientations", 64, "int", "random flange orientations per end (x 8 IK branches x joint turns)",
              range=(0, 100_000)),
        Param("direct_checks", 200, "int", "best-ranked end pairs whose straight joint line is checked",
              range=(0, 1_000_000)),
        Param("stop_ratio", 1.03, "float", "stop at a direct move within this factor of the best line of any pair",
              range=(1.0, None)),
        Param("vias", 1000, "int", "candidate via configurations of the two-segment search", range=(0, 1_000_000)),
        Param("via_checks", 1024, "int", "two-segment candidates (fastest first) the batched check may spend",
              range=(0, 1_000_000)),
        Param("roots", 6, "int", "start and goal configurations each RRT-Connect tree is rooted at", range=(1, 1000)),
        Param("step_s", 0.2, "float", "RRT-Connect step (s at full joint speed, Euclidean over the joints)",
              range=(0.0, None), open=(True, False)),
        Param("extensions", 2000, "int", "RRT-Connect extensions per restart", range=(1, None)),
        Param("restarts", 3, "int", "seeded RRT-Connect restarts (each shortcut and smoothed) after the "
              "two-segment search", range=(0, 1000)),
        Param("max_restarts", 30, "int", "restarts allowed while no path has been found", range=(1, 100_000)),
        Param("shortcuts", 60, "int", "random shortcut candidates per restart", range=(0, 100_000)),
        Param("smoothing", 40, "int", "rounds of the batched local search (32 candidates each) per path",
              range=(0, 100_000)),
        Param("work", 2500, "int", "work budget in motion checks (rigorous lines + population-kernel lines): "
              "once spent, no new restart and no more improvement rounds; the best path so far is returned",
              range=(1, None)),
        Param("end_swaps", 24, "int", "other end configurations tried per end and pass", range=(0, 100_000)),
        Param("candidate_check", "rigorous", "str", "how the two-segment and local-search candidates are proven: "
              "'rigorous' (each joint line by the continuous verdict kernel, fastest candidate first, stop at the "
              "first free one) or 'kernel' (batched population kernel, session 5's behaviour)",
              choices=("rigorous", "kernel")),
        BACKEND,
        TIME_LIMIT,
    )

    def solve(self, problem: Problem, rng: Any = None, *, time_limit_s: float | None = None) -> PlanResult:
        """As :meth:`Planner.solve` on a :class:`JointProblem`; an :class:`ArmProblem` is planned through its joint
        problem with free ends and the result converted back to the arm's form."""
        if isinstance(problem, JointProblem):
            return super().solve(problem, rng, time_limit_s=time_limit_s)
        if not isinstance(problem, ArmProblem):
            raise InputError(f"planner '{self.name}' needs an arm problem (armplan.problems.ArmProblem or "
                             f"JointProblem)")
        jp = JointProblem(problem, ends="free")
        return jp.to_arm_result(super().solve(jp, rng, time_limit_s=time_limit_s))

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        jp: Any = problem
        return _Search(jp, self.params, rng, deadline).run()


class _Search:
    """One solve's state: the end sets, the limits, the counters."""

    def __init__(self, jp: Any, p: Any, rng: np.random.Generator, deadline: float | None) -> None:
        self.jp, self.p, self.rng, self.deadline = jp, p, rng, deadline
        lim = model_limits(jp.robot)
        self.vel, self.acc, self.jerk = (np.asarray(x, float) for x in (lim.vel, lim.acc, lim.jerk))
        self.dof = int(jp.robot.dof)  # any serial chain (the bundled FANUC has 6)
        self.evals = 0
        self.cache: dict[bytes, bool] = {}   # joint line -> verdict of the rigorous continuous check
        self.kcache: dict[bytes, bool] = {}  # joint line -> verdict of the population kernel
        self.nodes: dict[bytes, bool] = {}
        numba = resolve(str(p["backend"])) == "numba"
        self._lines = ck.line_times_numba if numba else ck.line_times_numpy
        self._paths = ck.path_times_numba if numba else ck.path_times_numpy

    # -- measures ---------------------------------------------------------------------------------
    def seg_times(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Line times (s) of the joint lines ``a -> b`` (broadcast, ``(..., dof) -> (...)``)."""
        a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        shape = a.shape[:-1]
        fa, fb = (np.ascontiguousarray(x.reshape(-1, self.dof)) for x in (a, b))
        return self._lines(fa, fb, self.vel, self.acc, self.jerk, HEADROOM).reshape(shape)

    def path_times(self, q: np.ndarray) -> np.ndarray:
        """The ranking measure of joint paths ``(..., M, dof)`` (s): the stop-to-stop duration less ``BLEND_GAIN``
        of what blending the corners could save at most (:func:`~armplan.planners._cycle_kernels.path_times_numpy`);
        the time-optimal timing of a blended path lands between the two."""
        q = np.asarray(q, dtype=float)
        shape = q.shape[:-2]
        flat = np.ascontiguousarray(q.reshape((-1,) + q.shape[-2:]))
        return self._paths(flat, self.vel, self.acc, self.jerk, HEADROOM, BLEND_GAIN).reshape(shape)

    def cost(self, q: np.ndarray) -> float:
        return float(self.path_times(q))

    def node_ok(self, q: np.ndarray) -> bool:
        """Within the joint limits (cached per node; the motion check tests the flange against the bounds)."""
        key = q.tobytes()
        hit = self.nodes.get(key)
        if hit is None:
            hit = self.nodes[key] = bool(self.jp.robot.within_limits(q[None])[0])
        return hit

    def limits_known(self, C: np.ndarray) -> None:
        """Fill :meth:`node_ok`'s cache for the nodes of the paths ``C (P, M, dof)`` in one batched limit check (the
        same function, so the same verdicts; one call per node costs ~50 us of numpy overhead)."""
        flat = C.reshape(-1, C.shape[-1])
        keys = [x.tobytes() for x in flat]
        todo = [i for i, k in enumerate(keys) if k not in self.nodes]
        if todo:
            for i, v in zip(todo, self.jp.robot.within_limits(flat[todo])):
                self.nodes[keys[i]] = bool(v)

    def free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """The joint line ``a -> b`` is free: what :meth:`JointProblem.segments_free` checks, with the node checks
        cached (the rigorous continuous whole-arm check runs once per line)."""
        key = a.tobytes() + b.tobytes()
        hit = self.cache.get(key)
        if hit is None:
            self.evals += 1
            hit = self.node_ok(a) and self.node_ok(b) and self.jp.motion_free(a, b)
            self.cache[key] = hit
        return hit

    def late(self) -> bool:
        return self.deadline is not None and time.perf_counter() >= self.deadline

    def spent(self) -> bool:
        """The work budget is used up (``work``: motion checks, counted, so the same on a loaded machine): the
        improvement steps stop and no further restart begins; the search for a first path is never cut."""
        return self.evals >= int(self.p["work"])

    # -- the steps ---------------------------------------------------------------------------------
    def run(self) -> Outcome:
        p, jp = self.p, self.jp
        S, G = jp.end_sets(int(p["orientations"]), self.rng)
        if not len(S) or not len(G):
            which = "start" if not len(S) else "goal"
            return Outcome(None, Status.NO_SOLUTION, f"no free configuration puts the flange at the {which}")
        pairs, ptime = self.rank_pairs(S, G)
        t_line = float(ptime[0])
        extras: dict[str, Any] = {"end_configurations": [len(S), len(G)], "best_line_s": t_line}
        best, best_c, how = None, np.inf, ""
        for k in range(min(int(p["direct_checks"]), len(pairs))):
            i, j = pairs[k]
            if self.free(S[i], G[j]):
                best, best_c, how = np.stack([S[i], G[j]]), float(ptime[k]), "direct"
                extras["direct_rank"] = k
                break
            if self.late():
                break
        if best is not None and best_c <= float(p["stop_ratio"]) * t_line:
            return self.outcome(best, best_c, how, 0, extras)
        direct = best
        via = self.via_search(S, G, pairs, best_c)
        if via is not None:
            q = self.improve(via, S, G)
            best, best_c, how = q, self.cost(q), "two-segment search"
        # roots: the configurations of the best-ranked pairs, each once
        roots_s = _first_unique(pairs[:, 0], int(p["roots"]))
        roots_g = _first_unique(pairs[:, 1], int(p["roots"]))
        done = 0
        compiled = False
        for r in range(int(p["max_restarts"])):
            if self.late() or (best is not None and (r >= int(p["restarts"]) or self.spent())):
                break
            if best is None and r >= int(p["restarts"]) and not compiled:
                # hard robots (MotionBenchMaker's Fetch needs up to ~10^5-10^6 extensions): once the seeded
                # restarts found nothing, the compiled RRT-Connect of rrt_connect_compiled from the best-ranked
                # pair, its path then improved in the time metric as any other
                compiled = True
                q = self.compiled_rrt_connect(S[pairs[0, 0]], G[pairs[0, 1]])
                if q is not None:
                    q = self.improve(q, S, G)
                    best, best_c, how = q, self.cost(q), "compiled rrt-connect"
                    break
            q = self.rrt_connect(S[roots_s], G[roots_g])
            done += 1
            if q is None:
                continue
            q = self.improve(q, S, G)
            c = self.cost(q)
            if c < best_c:
                best, best_c, how = q, c, f"rrt-connect restart {r}"
        if best is None:
            return Outcome(None, Status.BUDGET_EXHAUSTED, f"no joint path after {done} RRT-Connect restarts "
                           "and the compiled RRT-Connect's budget", done, self.evals, extras=extras)
        if direct is not None and best is not direct and \
                float(self.seg_times(best[:-1], best[1:]).sum()) >= float(self.seg_times(direct[0], direct[1])):
            # the ranking credits blends that the execution may not prove (CNT regions near obstacles) or that
            # are slower than stopping under the jerk limit; a path with corners replaces the direct move only
            # when it is faster even stopping at every corner (the direct move has no corner, so its executed
            # time is its line time)
            best, best_c, how = direct, float(self.seg_times(direct[0], direct[1])), "direct"
        return self.outcome(best, best_c, how, done, extras)

    def outcome(self, q: np.ndarray, c: float, how: str, restarts: int, extras: dict) -> Outcome:
        extras.update(stop_to_stop_s=float(self.seg_times(q[:-1], q[1:]).sum()), rank_s=c, found_by=how,
                      restarts=restarts, motion_checks=self.evals)
        return Outcome(q, Status.EXACT, "", restarts, self.evals, extras=extras)

    def rank_pairs(self, S: np.ndarray, G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End pairs ``(k, 2)`` sorted by their line time (s), best first."""
        # preselect by the speed-only time max_j |d_j| / v_j (a lower bound of the line time), in chunks
        xs, xg = S / self.vel, G / self.vel
        cand_i, cand_j, cand_t = [], [], []
        for c in range(0, len(S), 256):
            t = np.abs(xs[c:c + 256, None, :] - xg[None]).max(axis=-1)
            keep = min(RANKED_PAIRS, t.size)
            flat = np.argpartition(t, keep - 1, axis=None)[:keep] if keep < t.size else np.arange(t.size)
            ii, jj = np.unravel_index(flat, t.shape)
            cand_i.append(ii + c)
            cand_j.append(jj)
            cand_t.append(t[ii, jj])
        ii, jj, tt = (np.concatenate(x) for x in (cand_i, cand_j, cand_t))
        if len(tt) > RANKED_PAIRS:
            sel = np.argpartition(tt, RANKED_PAIRS - 1)[:RANKED_PAIRS]
            ii, jj = ii[sel], jj[sel]
        lt = self.seg_times(S[ii], G[jj])
        order = np.argsort(lt, kind="stable")
        return np.stack([ii[order], jj[order]], 1), lt[order]

    def valid_batch(self, C: np.ndarray) -> np.ndarray:
        """Which joint paths ``(P, M, dof)`` are proven free, segment by segment (a path is free when each of its
        joint lines is). A line already proven by the rigorous check (:meth:`free`) or decided by the population
        kernel is not checked again; the others go to the kernel in one batched call as two-node paths. The kernel
        decides each line of a path on its own (its verdict ``nbad == 0`` is per motion and node), so this gives
        the kernel's verdict on the whole path; it is conservative (a line it passes is free, with the margin
        and the flange in bounds; it may refuse a free one)."""
        P, M = C.shape[:2]
        if not P:
            return np.zeros(0, dtype=bool)
        keys = [[C[i, k].tobytes() + C[i, k + 1].tobytes() for k in range(M - 1)] for i in range(P)]
        todo: dict[bytes, tuple[int, int]] = {}
        for i in range(P):
            for k, key in enumerate(keys[i]):
                if key not in self.kcache and not self.cache.get(key, False) and key not in todo:
                    todo[key] = (i, k)
        if todo:
            idx = np.array(list(todo.values()))
            seg = np.stack([C[idx[:, 0], idx[:, 1]], C[idx[:, 0], idx[:, 1] + 1]], 1)
            self.evals += len(seg)
            ok = ~self.jp.path_costs(seg).colliding
            for key, v in zip(todo, ok):
                self.kcache[key] = bool(v)
        return np.array([all(self.cache.get(key, False) or self.kcache.get(key, False) for key in row)
                         for row in keys], dtype=bool)

    def first_valid(self, C: np.ndarray, chunks: tuple[int, ...]) -> int:
        """Index of the first path of ``C`` (in order) that is proven free, or -1. ``candidate_check="rigorous"``:
        path by path, each line by :meth:`free` (the rigorous check, cached; a path stops at its first refused
        line); ``"kernel"``: :meth:`valid_batch` lazily in chunks of the given sizes (the last one repeated), so
        an early hit spares the later checks.

        Why rigorous by default: without numba's per-call argument typing (``fast_motion_kernel_t``) the verdict
        kernel proves a joint line in ~30 us of work, the batched population kernel costs ~150 us per line
        (gen-gate-8, docs/arm-motions.md "Session 6") and is conservative (it may refuse a free line), so checking
        the fastest candidates one by one is both cheaper and exact."""
        if self.p["candidate_check"] == "rigorous":
            for i, path in enumerate(C):
                if i % 64 == 0:
                    self.limits_known(C[i:i + 64])
                if all(self.free(path[k], path[k + 1]) for k in range(len(path) - 1)):
                    return i
            return -1
        c, n = 0, 0
        while c < len(C):
            size = chunks[min(n, len(chunks) - 1)]
            ok = np.flatnonzero(self.valid_batch(C[c:c + size]))
            if len(ok):
                return c + int(ok[0])
            c += size
            n += 1
        return -1

    def via_search(self, S: np.ndarray, G: np.ndarray, pairs: np.ndarray, bound: float) -> np.ndarray | None:
        """The fastest free two-segment path ``s -> v -> g`` over sampled vias ``v`` and the best end
        configurations for each (the batched population kernel decides); ``None`` when none is found faster
        than ``bound``."""
        p, jp, rng = self.p, self.jp, self.rng
        n = int(p["vias"])
        if n == 0:
            return None
        Si, Gi = _first_unique(pairs[:, 0], 64), _first_unique(pairs[:, 1], 64)
        Ss, Gs = S[Si], G[Gi]
        top = pairs[:40]
        # vias near the lines of the best pairs (at several distances, in speed-scaled joint units), some uniform
        r = rng.integers(0, len(top), n)
        t = rng.uniform(0.15, 0.85, n)[:, None]
        sig = np.array([0.05, 0.15, 0.3, 0.6])[rng.integers(0, 4, n)][:, None]
        qa, qb = S[top[r, 0]], G[top[r, 1]]
        V = qa + t * (qb - qa) + sig * self.vel * rng.standard_normal((n, self.dof))
        V[: n // 5] = jp.sample(n // 5, rng)
        V = V[jp.robot.within_limits(V)]
        if not len(V):
            return None
        TA = self.seg_times(Ss[:, None], V[None])  # (|Ss|, |V|)
        TB = self.seg_times(V[:, None], Gs[None])  # (|V|, |Gs|)
        k = min(3, len(Ss), len(Gs))
        ia = np.argsort(TA, axis=0, kind="stable")[:k].T  # (|V|, k) best starts per via
        ib = np.argsort(TB, axis=1, kind="stable")[:, :k]  # (|V|, k) best goals per via
        tot = np.take_along_axis(TA.T, ia, 1)[:, :, None] + np.take_along_axis(TB, ib, 1)[:, None, :]  # (|V|,k,k)
        order = np.argsort(tot, axis=None, kind="stable")
        order = order[tot.ravel()[order] < bound][: int(p["via_checks"])]
        if not len(order):
            return None
        v, a, b = np.unravel_index(order, tot.shape)
        C = np.stack([Ss[ia[v, a]], V[v], Gs[ib[v, b]]], 1)
        C = C[np.argsort(self.path_times(C), kind="stable")]
        i = self.first_valid(C, VIA_CHUNKS)  # in cost order: the first valid one is the fastest
        return None if i < 0 else C[i]

    def refine(self, q: np.ndarray, S: np.ndarray, G: np.ndarray) -> np.ndarray:
        """Batched local search in the time metric: each round moves the interior nodes by random steps
        (speed-scaled, the step grows on success and shrinks otherwise) and swaps the end nodes for nearby free
        end configurations; the fastest candidate the population kernel proves free is kept."""
        rounds, lam = int(self.p["smoothing"]), 32
        if rounds == 0:
            return q
        m = len(q)
        best = self.cost(q)
        sigma = 0.15
        near = 24
        for _ in range(rounds):
            if self.late() or self.spent():
                break
            C = np.repeat(q[None], lam, 0)
            if m > 2:
                pick = self.rng.random((lam, m - 2)) < 0.7
                C[:, 1:-1] += pick[..., None] * sigma * self.vel * self.rng.standard_normal((lam, m - 2, self.dof))
            for end, E in ((0, S), (-1, G)):
                d = np.abs((E - q[end]) / self.vel).max(axis=1)
                cand = np.argsort(d, kind="stable")[:near]
                swap = self.rng.random(lam) < 0.3
                C[swap, end] = E[cand[self.rng.integers(0, len(cand), int(swap.sum()))]]
            inl = self.jp.robot.within_limits(C.reshape(-1, self.dof)).reshape(lam, m).all(axis=1)
            c = self.path_times(C)
            better = np.flatnonzero(inl & (c < best - 1e-9))
            if not len(better):
                sigma *= 0.8
                continue
            better = better[np.argsort(c[better], kind="stable")][:8]
            k = self.first_valid(C[better], (8,))  # one call: the kernel call's fixed cost beats laziness here
            if k >= 0:
                i = better[k]
                q, best = C[i], float(c[i])
                sigma = min(sigma * 1.3, 0.6)
            else:
                sigma *= 0.8
        return q

    def rrt_connect(self, roots_a: np.ndarray, roots_b: np.ndarray) -> np.ndarray | None:
        """A joint path from one of ``roots_a`` to one of ``roots_b`` (RRT-Connect, scaled coordinates)."""
        p, jp = self.p, self.jp
        scale = self.vel
        step = float(p["step_s"])
        n_max = int(p["extensions"]) * 4 + len(roots_a) + len(roots_b) + 8
        X = [np.empty((n_max, self.dof)), np.empty((n_max, self.dof))]  # scaled (q / v)
        Q = [np.empty((n_max, self.dof)), np.empty((n_max, self.dof))]
        par = [np.full(n_max, -1, dtype=np.int64), np.full(n_max, -1, dtype=np.int64)]
        size = [0, 0]

        def add(t: int, q: np.ndarray, parent: int) -> int:
            k = size[t]
            Q[t][k], X[t][k], par[t][k] = q, q / scale, parent
            size[t] += 1
            return k

        for q in roots_a:
            add(0, q, -1)
        for q in roots_b:
            add(1, q, -1)

        def nearest(t: int, x: np.ndarray) -> int:
            d = X[t][:size[t]] - x
            return int(np.argmin(np.einsum("ij,ij->i", d, d)))

        def steer(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
            dx = (qb - qa) / scale
            n = float(np.linalg.norm(dx))
            return qb.copy() if n <= step else qa + (qb - qa) * (step / n)

        def branch(t: int, i: int) -> list[np.ndarray]:
            """Node ``i`` of tree ``t`` back to its root."""
            chain = [i]
            while par[t][chain[-1]] >= 0:
                chain.append(int(par[t][chain[-1]]))
            return [Q[t][k] for k in chain]

        a = 0
        for _ in range(int(p["extensions"])):
            if self.late():
                return None
            x = jp.sample(1, self.rng)[0]
            i = nearest(a, x / scale)
            new = steer(Q[a][i], x)
            if self.free(Q[a][i], new):
                ia = add(a, new, i)
                b = 1 - a
                j = nearest(b, new / scale)
                while size[b] < n_max - 1:
                    nxt = steer(Q[b][j], new)
                    if not self.free(Q[b][j], nxt):
                        break
                    j = add(b, nxt, j)
                    if np.array_equal(nxt, new):
                        pa, pb = branch(a, ia)[::-1], branch(b, j)
                        path = pa + pb[1:] if a == 0 else (pb[::-1] + pa[::-1][1:])
                        return np.array(path)
            if max(size) >= n_max - 2:
                return None
            a = 1 - a
        return None

    def compiled_rrt_connect(self, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        """A joint path ``a -> b`` by :mod:`~armplan.planners._rrtc_kernel` with ``rrt_connect_compiled``'s default
        budgets (no shortcutting there: :meth:`improve` follows), or None; its motion checks count as work."""
        from ..params import by_name
        from . import _rrtc_kernel as K
        from .rrt_connect_compiled import RRTConnectCompiled, seed_state

        d = {k: v.default for k, v in by_name(RRTConnectCompiled.PARAMS).items()}
        lim, chk = self.jp.checker_arrays()
        out = K.rrtc_plan(np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float), lim, chk,
                          seed_state(self.rng), float(d["step_size"]), int(d["max_iterations"]), int(d["max_nodes"]),
                          int(d["max_checks"]), -1.0 if self.deadline is None else float(self.deadline), 0,
                          float(d["shortcut_floor"]), int(d["shortcut_patience"]), bool(d["coarse_axes"]),
                          bool(d["prune_entries"]))  # every argument: the planner's one compiled signature
        self.evals += int(out[4])
        return np.array(out[2]) if out[0] == K.FOUND else None

    # -- local improvement in the time metric ----------------------------------------------------------
    def improve(self, q: np.ndarray, S: np.ndarray, G: np.ndarray) -> np.ndarray:
        q = self.farthest_visible(q)
        q = self.swap_ends(q, S, G)
        q = self.shortcut(q)
        q = self.farthest_visible(q)
        q = self.refine(q, S, G)
        return self.farthest_visible(q)

    def farthest_visible(self, q: np.ndarray) -> np.ndarray:
        """Greedy pruning: from each kept node jump to the farthest node it sees (fewer stops, never slower:
        the line time is subadditive along a line, and a free chord replaces a detour)."""
        keep, i, n = [0], 0, len(q)
        while i < n - 1:
            j = n - 1
            while j > i + 1 and not (self.seg_times(q[i], q[j]) <= self.cost(q[i:j + 1]) and self.free(q[i], q[j])):
                j -= 1
            keep.append(j)
            i = j
        return q[keep]

    def swap_ends(self, q: np.ndarray, S: np.ndarray, G: np.ndarray) -> np.ndarray:
        """Replace the first / last node by the free end configuration whose line to its neighbour is fastest."""
        k = int(self.p["end_swaps"])
        if k == 0:
            return q
        for end, E in ((0, S), (-1, G)):
            nb = q[1] if end == 0 else q[-2]
            t = self.seg_times(E, nb)
            cur = float(self.seg_times(q[end], nb))
            for i in np.argsort(t, kind="stable")[:k]:
                if t[i] >= cur - 1e-9:
                    break
                a, b = (E[i], nb) if end == 0 else (nb, E[i])
                if self.free(a, b):
                    q = q.copy()
                    q[end] = E[i]
                    break
        return q

    def shortcut(self, q: np.ndarray) -> np.ndarray:
        """Random shortcuts between points of two segments (Geraerts & Overmars), time metric."""
        best = self.cost(q)
        for _ in range(int(self.p["shortcuts"])):
            n = len(q)
            if n < 3 or self.late() or self.spent():
                break
            i, j = np.sort(self.rng.choice(n - 1, size=2, replace=False))
            ta, tb = self.rng.random(2)
            a = q[i] + ta * (q[i + 1] - q[i])
            b = q[j] + tb * (q[j + 1] - q[j])
            cand = np.concatenate([q[:i + 1], a[None], b[None], q[j + 1:]])
            c = self.cost(cand)
            if c < best - 1e-9 and self.free(a, b):
                q, best = cand, c
        return q


def _first_unique(idx: np.ndarray, k: int) -> np.ndarray:
    """The first ``k`` distinct values of ``idx`` in their order."""
    _, first = np.unique(idx, return_index=True)
    return idx[np.sort(first)][:k]
