"""Grid A*: the paper's graph-search baseline on a regular grid over the planning bounds.

The bounds are split into cells of (about) ``resolution`` world units per axis; the graph's
vertices are the free cell centres, joined to their 8 (2-D) or 26 (3-D) neighbours (``3**dim - 1``
in general), plus the start and the goal themselves. All checks are exact:

* every cell centre is tested once, in one batched ``points_free`` call;
* each edge is tested with ``segments_free`` when it is first relaxed, one batched call per
  expansion (an edge is tested at most once: its other end is closed by then);
* the start and the goal are joined to every free cell centre they see in the 3**dim block around
  their own cell (so a point on a cell centre is joined like that cell); a point that sees none
  of those is joined to the nearest free centres it sees, searched in growing batches; start and
  goal are joined to each other when the straight segment is free (then that is the answer).

Edge costs are Euclidean lengths and the heuristic is the Euclidean distance to the goal, which is
admissible and consistent, so the path is the shortest one in this graph. Counts: ``iterations``
is the number of expansions, ``evaluations`` the number of points plus segments checked.
"""
from __future__ import annotations

import heapq
import itertools
import time
from typing import Any

import numpy as np

from ..errors import InputError
from ..params import Param
from ..problems import Problem
from ..result import Status
from .base import TIME_LIMIT, Outcome, Planner, register

#: default number of cells along an axis of geometric-mean extent: 1-unit cells on 50 x 50 (x 50)
CELLS_PER_AXIS = 50


@register
class AStar(Planner):
    """A* on a regular grid (8-/26-connected), exact cell and edge checks, Euclidean heuristic; optimal on
    its grid

    Each axis gets ``round(extent / resolution)`` cells (at least 1), so the cells tile the bounds
    exactly; budgets that run out end with status ``budget-exhausted``.

    References
    ----------
    P. E. Hart, N. J. Nilsson, B. Raphael, A formal basis for the heuristic determination of minimum
    cost paths, IEEE Trans. SSC 4(2):100-107, 1968
    """

    name = "astar"
    PARAMS = (
        Param("resolution", None, "float", "cell size in world units; null: geometric mean of the bound extents / 50 "
              "(1.0 on the 50 x 50 and 50 x 50 x 50 worlds)", range=(0.0, None), open=(True, False)),
        Param("max_expansions", None, "int", "expansion budget; null: the grid size bounds the search",
              range=(1, None)),
        Param("max_cells", 4_000_000, "int", "refuse grids with more cells than this (InputError, a memory guard)",
              range=(1, None)),
        TIME_LIMIT,
    )

    def grid(self, problem: Problem) -> tuple[tuple[int, ...], np.ndarray]:
        """The grid used on ``problem``: cells per axis and the cell size per axis (world units)."""
        lower = np.asarray(problem.lower, dtype=float)
        ext = np.asarray(problem.upper, dtype=float) - lower
        r = self.params["resolution"]
        res = float(r) if r is not None else float(np.exp(np.log(ext).mean())) / CELLS_PER_AXIS
        shape = tuple(int(max(1, round(e / res))) for e in ext)
        ncells = int(np.prod(np.array(shape, dtype=float)))
        if ncells > self.params["max_cells"]:
            raise InputError(f"resolution: {res:g} gives a grid of {' x '.join(map(str, shape))} = {ncells} "
                             f"cells, more than max_cells = {self.params['max_cells']}; use a coarser "
                             f"resolution or raise max_cells")
        return shape, ext / np.array(shape, dtype=float)

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        p = self.params
        start = np.array(problem.start, dtype=float)
        goal = np.array(problem.goal, dtype=float)
        lower = np.asarray(problem.lower, dtype=float)
        d = len(start)
        shape, h = self.grid(problem)
        extras: dict[str, Any] = {"grid_shape": shape, "cell_size": h.tolist()}
        evals = 0

        # the straight segment, when free, is the shortest path of all: no search needed
        evals += 1
        if problem.segments_free(start[None], goal[None])[0]:
            return Outcome(np.stack([start, goal]), Status.EXACT, "straight segment is free", 0, evals,
                           extras={**extras, "free_cells": None})

        coords = np.indices(shape).reshape(d, -1).T  # C order, matches the flat index
        centres = lower + (coords + 0.5) * h
        N = len(centres)
        free = np.asarray(problem.points_free(centres), dtype=bool)
        evals += N
        extras["free_cells"] = int(free.sum())

        offs = np.array([o for o in itertools.product((-1, 0, 1), repeat=d) if any(o)], dtype=np.int64)
        strides = np.array([int(np.prod(shape[k + 1:])) for k in range(d)], dtype=np.int64)
        shape_a = np.array(shape, dtype=np.int64)

        def attach(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """Free cells ``q`` sees: first in its own cell's 3**dim block, else the nearest ones.

            A point on a cell centre is so joined exactly like that cell, to its grid neighbours.
            """
            nonlocal evals
            home = np.clip(np.floor((q - lower) / h).astype(np.int64), 0, shape_a - 1)
            blk = np.vstack([home, home + offs])
            blk = blk[np.all((blk >= 0) & (blk < shape_a), axis=1)] @ strides
            tried = blk[free[blk]]
            if len(tried):
                ok = problem.segments_free(np.repeat(q[None], len(tried), 0), centres[tried])
                evals += len(tried)
                if ok.any():
                    c = tried[ok]
                    return c, np.linalg.norm(centres[c] - q, axis=1)
            # fall back to ever larger sets of the nearest free cells (a point in a pocket)
            cand = np.setdiff1d(np.flatnonzero(free), tried)
            dist = np.linalg.norm(centres[cand] - q, axis=1)
            order = np.argsort(dist, kind="stable")
            lo, k = 0, 3 ** d
            while lo < len(order):
                sel = order[lo:lo + k]
                ok = problem.segments_free(np.repeat(q[None], len(sel), 0), centres[cand[sel]])
                evals += len(sel)
                if ok.any():
                    return cand[sel[ok]], dist[sel[ok]]
                lo, k = lo + k, 4 * k
            return np.zeros(0, dtype=np.int64), np.zeros(0)

        src, src_d = attach(start)
        if len(src) == 0:
            return Outcome(None, Status.NO_SOLUTION, f"start sees no free grid cell centre at cell size "
                           f"{_fmt(h)}; try a finer resolution", 0, evals, extras=extras)
        dst, dst_d = attach(goal)
        if len(dst) == 0:
            return Outcome(None, Status.NO_SOLUTION, f"goal sees no free grid cell centre at cell size "
                           f"{_fmt(h)}; try a finer resolution", 0, evals, extras=extras)
        to_goal = dict(zip(dst.tolist(), dst_d.tolist()))

        flat_off = offs @ strides
        off_len = np.linalg.norm(offs * h, axis=1)
        hgoal = np.linalg.norm(centres - goal, axis=1)

        GOAL = N  # the goal is vertex N; the start is parent -1
        g = np.full(N + 1, np.inf)
        parent = np.full(N + 1, -2, dtype=np.int64)
        closed = np.zeros(N + 1, dtype=bool)
        tie = itertools.count()  # FIFO among equal (f, h): deterministic
        heap: list[tuple[float, float, int, int]] = []
        for c, dc in zip(src.tolist(), src_d.tolist()):
            if dc < g[c]:
                g[c], parent[c] = dc, -1
                heapq.heappush(heap, (dc + hgoal[c], hgoal[c], next(tie), c))

        max_exp = p["max_expansions"]
        expansions = 0
        while heap:
            _, _, _, u = heapq.heappop(heap)
            if closed[u]:
                continue
            if u == GOAL:
                idx = [int(parent[GOAL])]
                while parent[idx[-1]] >= 0:
                    idx.append(int(parent[idx[-1]]))
                path = np.vstack([start, centres[idx[::-1]], goal])
                return Outcome(path, Status.EXACT, "", expansions, evals,
                               extras={**extras, "expansions": expansions, "grid_length": float(g[GOAL])})
            if max_exp is not None and expansions >= max_exp:
                return Outcome(None, Status.BUDGET_EXHAUSTED, f"no path after {expansions} expansions: "
                               f"max_expansions reached", expansions, evals, extras=extras)
            if deadline is not None and time.perf_counter() >= deadline:
                return Outcome(None, Status.BUDGET_EXHAUSTED, f"no path after {expansions} expansions: "
                               f"time limit reached", expansions, evals, extras=extras)
            closed[u] = True
            expansions += 1
            gu = g[u]
            if u in to_goal:
                gg = gu + to_goal[u]
                if gg < g[GOAL]:
                    g[GOAL], parent[GOAL] = gg, u
                    heapq.heappush(heap, (gg, 0.0, next(tie), GOAL))
            nc = coords[u] + offs
            inside = np.all((nc >= 0) & (nc < shape_a), axis=1)
            nb = u + flat_off[inside]
            tent = gu + off_len[inside]
            m = free[nb] & ~closed[nb]
            nb, tent = nb[m], tent[m]
            m = tent < g[nb]  # only edges that would improve a vertex are worth an exact check
            nb, tent = nb[m], tent[m]
            if len(nb) == 0:
                continue
            ok = problem.segments_free(np.repeat(centres[u][None], len(nb), 0), centres[nb])
            evals += len(nb)
            for v, tv in zip(nb[ok].tolist(), tent[ok].tolist()):
                g[v], parent[v] = tv, u
                heapq.heappush(heap, (tv + hgoal[v], hgoal[v], next(tie), v))
        return Outcome(None, Status.NO_SOLUTION,
                       f"goal unreachable on the grid ({extras['free_cells']} of {N} cells free, cell size "
                       f"{_fmt(h)}) after {expansions} expansions; a finer resolution may find a passage",
                       expansions, evals, extras=extras)


def _fmt(h: np.ndarray) -> str:
    return " x ".join(f"{x:g}" for x in h)
