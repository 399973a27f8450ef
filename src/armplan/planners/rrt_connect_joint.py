"""RRT-Connect in the arm's 6-D joint space (Kuffner & LaValle 2000), the joint-space baseline.

Two trees grow from the IK configurations of the start and the goal (the arm problem's own IK map);
each iteration extends one tree towards a uniform sample of the joint limits by at most ``step_size``
rad (Euclidean in FANUC joint values) and then greedily connects the other tree to the new node.
Every edge is the joint-space line checked by :meth:`JointProblem.segments_free` (the rigorous
continuous whole-arm check, the new node's flange inside the bounds), so an accepted edge is
collision-free.

The planner works on a :class:`~armplan.problems.joint.JointProblem` through the public
:class:`~armplan.problems.base.Problem` interface only; given an :class:`ArmProblem` it wraps it, plans,
validates and prunes the joint path in joint space (the base class's machinery), and returns the result in
the arm's form (:meth:`JointProblem.to_arm_result`): ``path`` = the flange positions of the joint nodes,
``result.joint_path`` = the joint path (FANUC, rad).
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..errors import InputError
from ..params import Param
from ..problems import ArmProblem, JointProblem, Problem
from ..result import PlanResult, Status
from ._tree import Tree
from .base import TIME_LIMIT, Outcome, Planner, register


@register
class RRTConnectJoint(Planner):
    """RRT-Connect in the 6-D joint space; edges checked with the rigorous continuous whole-arm check;
    returns a joint path

    Arm and joint problems only: it joins the IK configurations of start and goal.

    References
    ----------
    J. J. Kuffner, S. M. LaValle, RRT-Connect: an efficient approach to single-query path planning,
    IEEE ICRA 2000
    """

    name = "rrt_connect_joint"
    requires_arm = True  #: joint-space planner: arm and joint problems only
    PARAMS = (
        Param("step_size", 0.3, "float", "maximum edge length in joint space (rad, Euclidean over the 6 joints)",
              range=(0.0, None), open=(True, False)),
        Param("max_iterations", 5000, "int", "extensions before giving up", range=(1, None)),
        Param("max_nodes", 20000, "int", "total tree size at which to give up", range=(2, None)),
        TIME_LIMIT,
    )

    def solve(self, problem: Problem, rng: Any = None, *, time_limit_s: float | None = None) -> PlanResult:
        """As :meth:`Planner.solve` on a :class:`JointProblem`; an :class:`ArmProblem` is planned through its
        joint problem and the result converted back (module docstring)."""
        if isinstance(problem, JointProblem):
            return super().solve(problem, rng, time_limit_s=time_limit_s)
        if not isinstance(problem, ArmProblem):
            raise InputError(f"planner '{self.name}' needs an arm problem (armplan.problems.ArmProblem or "
                             f"JointProblem)")
        jp = JointProblem(problem)
        return jp.to_arm_result(super().solve(jp, rng, time_limit_s=time_limit_s))

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        jp: Any = problem
        p = self.params
        step = float(p["step_size"])
        max_it, max_nodes = int(p["max_iterations"]), int(p["max_nodes"])
        trees = [Tree(jp.start, max_nodes), Tree(jp.goal, max_nodes)]  # they grow with the search
        evals = 0

        def motion_free(a: np.ndarray, b: np.ndarray) -> bool:
            """Edge a -> b free (limits, the new node's flange inside the bounds, the whole-arm motion)."""
            nonlocal evals
            evals += 1
            return bool(jp.segments_free(a[None], b[None])[0])

        def nearest(t: int, x: np.ndarray) -> int:
            d = trees[t].nodes[:len(trees[t])] - x
            return int(np.argmin(np.einsum("ij,ij->i", d, d)))

        def steer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            v = b - a
            d = float(np.linalg.norm(v))
            return b.copy() if d <= step else a + v * (step / d)

        def result(ia: int, ib: int, a: int, it: int) -> Outcome:
            pa, pb = trees[a].path_to(ia), trees[1 - a].path_to(ib)[::-1]  # root..ia, ib..root
            q = np.vstack([pa, pb] if a == 0 else [pb[::-1], pa[::-1]])
            q = np.array([q[0]] + [q[i] for i in range(1, len(q)) if not np.array_equal(q[i], q[i - 1])])
            return Outcome(q, Status.EXACT, "", it, evals,
                           extras={"tree_nodes": len(trees[0]) + len(trees[1]), "step_size_rad": step})

        if motion_free(jp.start, jp.goal):
            return result(0, 0, 0, 0)
        why = "max_iterations reached"
        it = 0
        a = 0
        for it in range(1, max_it + 1):
            if deadline is not None and time.perf_counter() >= deadline:
                why = "time limit reached"
                break
            x = jp.sample(1, rng)[0]
            i = nearest(a, x)
            near = trees[a].nodes[i]
            new = steer(near, x)
            if motion_free(near, new):
                ia = trees[a].add(new, i)
                # connect: extend the other tree towards the new node until blocked or joined
                b = 1 - a
                j = nearest(b, new)
                while not trees[b].full:
                    nxt = steer(trees[b].nodes[j], new)
                    if not motion_free(trees[b].nodes[j], nxt):
                        break
                    j = trees[b].add(nxt, j)
                    if np.array_equal(nxt, new):
                        return result(ia, j, a, it)
            if len(trees[0]) + len(trees[1]) >= max_nodes - 1:
                why = "max_nodes reached"
                break
            a = 1 - a
        return Outcome(None, Status.BUDGET_EXHAUSTED,
                       f"no joint path after {it} iterations ({len(trees[0]) + len(trees[1])} tree nodes): {why}",
                       it, evals, extras={"tree_nodes": len(trees[0]) + len(trees[1]), "step_size_rad": step})
