"""RRT: a rapidly-exploring random tree with goal bias (LaValle 1998), the paper's sampling baseline.

The tree grows in the problem's own planning space (any ``problem.dim``) by steering from the
nearest node towards a uniform sample (or, with probability ``goal_bias``, the goal) by at most
``step_size``. Every edge is checked exactly with ``problem.segments_free``; when a new node is
within one step of the goal, the new edge and the edge to the goal are checked in one batched
call and the search ends as soon as both are free. The raw path is the tree branch from start to
goal, with its many short edges (the paper compares raw node counts); the base class prunes it.

Counts: ``iterations`` is the number of samples drawn, ``evaluations`` the number of segments
checked.
"""
from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from ..params import Param
from ..problems import Problem
from ..result import Status
from ._tree import Tree
from .base import TIME_LIMIT, Outcome, Planner, register

#: default step as a fraction of the bounds diagonal: 1.41 units on the paper's 50 x 50 grids,
#: 1.73 on 50 x 50 x 50; small enough to slip between the bundled worlds' obstacles
STEP_FRACTION = 0.02
#: rebuild the k-d tree after this many new nodes; newer nodes are searched by brute force
_REBUILD_EVERY = 256
#: random numbers are drawn in chunks (one Generator call per chunk, same stream for a seed)
_CHUNK = 1024


class _Nearest:
    """Nearest neighbour over a growing tree: a k-d tree of the old nodes + brute force over the new."""

    def __init__(self, tree: Tree) -> None:
        self.source = tree
        self.tree: cKDTree | None = None
        self.built = 0  # nodes[:built] are in the tree

    def query(self, x: np.ndarray, n: int) -> int:
        nodes = self.source.nodes  # read each time: the tree's array grows
        if n - self.built >= _REBUILD_EVERY:
            self.tree = cKDTree(nodes[:n])
            self.built = n
        best_i, best_d = -1, np.inf
        if self.tree is not None:
            d, i = self.tree.query(x)
            best_i, best_d = int(i), float(d) ** 2
        if n > self.built:
            tail = nodes[self.built:n] - x
            d2 = np.einsum("ij,ij->i", tail, tail)
            j = int(np.argmin(d2))
            if d2[j] < best_d:  # ties keep the older (tree) node: deterministic either way
                best_i = self.built + j
        return best_i


@register
class RRT(Planner):
    """Rapidly-exploring random tree with goal bias; exact edge checks, raw path = tree branch (many
    short edges)

    Budgets that run out end with status ``budget-exhausted``.

    References
    ----------
    S. M. LaValle, Rapidly-exploring random trees: a new tool for path planning, Tech. Rep. TR 98-11,
    Iowa State University, 1998
    """

    name = "rrt"
    PARAMS = (
        Param("step_size", None, "float", "maximum edge length in world units; null: 2 % of the bounds diagonal "
              "(1.41 on a 50 x 50 world, 1.73 on 50 x 50 x 50)", range=(0.0, None), open=(True, False)),
        Param("goal_bias", 0.05, "float", "probability of sampling the goal instead of a uniform point",
              range=(0.0, 1.0)),
        Param("max_iterations", 20000, "int", "samples to draw before giving up", range=(1, None)),
        Param("max_nodes", 20000, "int", "tree size at which to give up (the start and at least one more)",
              range=(2, None)),
        TIME_LIMIT,
    )

    def step_size(self, problem: Problem) -> float:
        """The step size used on ``problem`` (the parameter, or 2 % of its bounds diagonal)."""
        s = self.params["step_size"]
        if s is not None:
            return float(s)
        return STEP_FRACTION * float(np.linalg.norm(problem.upper - problem.lower))

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        p = self.params
        lower = np.asarray(problem.lower, dtype=float)
        span = np.asarray(problem.upper, dtype=float) - lower
        start = np.array(problem.start, dtype=float)
        goal = np.array(problem.goal, dtype=float)
        d = len(start)
        step = self.step_size(problem)
        bias = float(p["goal_bias"])
        max_it, max_nodes = int(p["max_iterations"]), int(p["max_nodes"])

        tree = Tree(start, max_nodes)  # grows with the search, not with max_nodes
        evals = 0
        nn = _Nearest(tree)

        def done(path: np.ndarray, it: int) -> Outcome:
            return Outcome(path, Status.EXACT, "", it, evals, extras={"tree_nodes": len(tree), "step_size": step})

        # the start is a node too: try the goal from it when it is within one step
        if np.linalg.norm(goal - start) <= step:
            evals += 1
            if problem.segments_free(start[None], goal[None])[0]:
                return done(np.stack([start, goal]), 0)

        U = B = None
        why = "max_iterations reached"
        it = 0
        for it in range(1, max_it + 1):
            if deadline is not None and time.perf_counter() >= deadline:
                why = "time limit reached"
                it -= 1
                break
            k = (it - 1) % _CHUNK
            if k == 0:
                U = rng.random((_CHUNK, d))
                B = rng.random(_CHUNK)
            x = goal if B[k] < bias else lower + U[k] * span
            i = nn.query(x, len(tree))
            near = tree.nodes[i]
            v = x - near
            dist = float(np.sqrt(v @ v))
            if dist == 0.0:  # the sample is already a node (e.g. the goal sampled twice)
                continue
            new = x.copy() if dist <= step else near + v * (step / dist)
            dg = float(np.linalg.norm(goal - new))
            try_goal = 0.0 < dg <= step
            if try_goal:
                # one batched call for the new edge and the edge on to the goal
                free = problem.segments_free(np.stack([near, new]), np.stack([new, goal]))
                evals += 2
            else:
                free = problem.segments_free(near[None], new[None])
                evals += 1
            if not free[0]:
                continue
            j = tree.add(new, i)
            if dg == 0.0:
                return done(tree.path_to(j), it)
            if try_goal and free[1]:
                if not tree.full:
                    return done(tree.path_to(tree.add(goal, j)), it)
                return done(np.vstack([tree.path_to(j), goal]), it)
            if tree.full:
                why = "max_nodes reached"
                break
        return Outcome(None, Status.BUDGET_EXHAUSTED,
                       f"no path after {it} iterations ({len(tree)} tree nodes, step {step:g}): {why}",
                       it, evals, extras={"tree_nodes": len(tree), "step_size": step})
