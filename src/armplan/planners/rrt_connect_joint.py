"""RRT-Connect in the arm's 6-D joint space (Kuffner & LaValle 2000), the joint-space baseline.

Two trees grow from the IK configurations of the start and the goal (the problem's own IK map,
:meth:`ArmProblem.configurations`); each iteration extends one tree towards a uniform sample of
the joint limits by at most ``step_size`` rad (Euclidean in FANUC joint values) and then greedily
connects the other tree to the new node. Every edge is the joint-space line checked with the
rigorous continuous check (:meth:`ArmProblem._motion`, the displacement-bound bisection), so an
accepted edge is collision-free.

Validation: the planner's result is a **joint path**; re-deriving configurations from its flange
positions (what :meth:`Problem.validate` does for Cartesian planners) would not reproduce the
joint-space edges. :meth:`solve` therefore validates the joint path exactly
(:meth:`ArmProblem.validate_joint_path`) and hands the base class's result machinery a view of the
problem whose ``validate`` / ``segments_free`` / ``finalize`` work on the joint nodes (shortcut
pruning then removes joint nodes whose neighbours see each other in joint space). ``path`` is the
flange positions of the joint nodes, ``extras["joint_path"]`` the joint path (FANUC, rad).
"""
from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np

from ..errors import InputError
from ..problem import PathCosts, Problem, Validation
from ..result import PlanResult, Status
from .base import Outcome, Planner, register


def _is_int(v: Any, lo: int) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= lo


class JointPathView(Problem):
    """The arm problem seen through one joint path: node ``i`` of any flange path is looked up by position.

    Only for the base class's result machinery (validate, prune, finalize); not a planning problem.
    """

    def __init__(self, arm: Any, joint_path: np.ndarray) -> None:
        self.arm = arm
        self.world = arm.world
        self.alpha, self.beta, self.penalty, self.big_m = arm.alpha, arm.beta, arm.penalty, arm.big_m
        self.q = np.asarray(joint_path, dtype=float)
        self.flange = arm.flange_positions(self.q)

    def _lookup(self, p: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p, dtype=float))
        d = np.linalg.norm(p[:, None, :] - self.flange[None, :, :], axis=2)
        i = np.argmin(d, axis=1)
        if (d[np.arange(len(p)), i] > 1e-9).any():
            raise InputError("JointPathView: a point is not a node of the joint path")
        return i

    def path_costs(self, paths: np.ndarray) -> PathCosts:  # pragma: no cover - not used for planning
        return self.arm.path_costs(paths)

    def points_free(self, p: np.ndarray) -> np.ndarray:
        i = self._lookup(p)
        return self.arm.robot_clearance(self.q[i]) >= self.arm.margin

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ia, ib = self._lookup(a), self._lookup(b)
        return np.array([self.arm._motion(self.q[i], self.q[j])[0] for i, j in zip(ia, ib)], dtype=bool)

    def validate(self, path: np.ndarray) -> Validation:
        return self.arm.validate(path, joint_path=self.q[self._lookup(path)])

    def check_endpoints(self) -> tuple[Status, str] | None:
        return self.arm.check_endpoints()

    def finalize(self, path: np.ndarray) -> dict[str, Any]:
        return self.arm.finalize(path, joint_path=self.q[self._lookup(path)])


@register
class RRTConnectJoint(Planner):
    """RRT-Connect in joint space between the IK configurations of start and goal (arm problems only).

    Parameters
    ----------
    step_size : float, maximum edge length in joint space (rad, Euclidean over the 6 FANUC joints)
    max_iterations : int, extensions before giving up (status ``budget-exhausted``)
    max_nodes : int, total tree size at which to give up
    time_limit_s : float or None, wall-time budget
    """

    name: ClassVar[str] = "rrt_connect_joint"
    requires_arm: ClassVar[bool] = True  #: joint-space planner: ArmProblem only (conformance suite skips it)
    description: ClassVar[str] = ("RRT-Connect in the 6-D joint space; edges checked with the rigorous "
                                  "continuous whole-arm check; returns a joint path")
    reference: ClassVar[str] = ("J. J. Kuffner, S. M. LaValle, RRT-Connect: an efficient approach to single-query "
                                "path planning, IEEE ICRA 2000")
    defaults: ClassVar[dict[str, Any]] = {"step_size": 0.3, "max_iterations": 5000, "max_nodes": 20000,
                                          "time_limit_s": None}

    def _check_params(self, p: dict[str, Any]) -> None:
        s = p["step_size"]
        if not (isinstance(s, (int, float, np.floating)) and not isinstance(s, bool) and np.isfinite(s) and s > 0):
            raise InputError(f"step_size: must be a finite number > 0 (rad), got {s!r}")
        if not _is_int(p["max_iterations"], 1):
            raise InputError(f"max_iterations: must be an integer >= 1, got {p['max_iterations']!r}")
        if not _is_int(p["max_nodes"], 2):
            raise InputError(f"max_nodes: must be an integer >= 2, got {p['max_nodes']!r}")

    def solve(self, problem: Problem, rng: Any = None, *, time_limit_s: float | None = None) -> PlanResult:
        """As :meth:`Planner.solve`, but the result is validated as a joint path (module docstring)."""
        if not hasattr(problem, "validate_joint_path"):
            raise InputError(f"planner '{self.name}' needs an arm problem (armplan.robot.problem.ArmProblem)")
        t0, gen, seed, deadline, early = self._begin(problem, rng, time_limit_s)
        if early is not None:
            return early
        out = self._plan(problem, gen, deadline)
        qpath = out.extras.get("joint_path")
        if out.path is not None:
            check = problem.validate_joint_path(qpath)  # exact, before anything else sees the path
            if not check:
                out = Outcome(None, Status.NO_SOLUTION, f"joint path failed the exact check: {check.reason}",
                              out.iterations, out.evaluations, extras={k: v for k, v in out.extras.items()
                                                                      if k != "joint_path"})
        view = JointPathView(problem, qpath) if out.path is not None else problem
        return self._finish(view, out, seed, t0)

    def _plan(self, problem: Problem, rng: np.random.Generator, deadline: float | None) -> Outcome:
        arm: Any = problem
        p = self.params
        step = float(p["step_size"])
        max_it, max_nodes = int(p["max_iterations"]), int(p["max_nodes"])
        q_end = arm.configurations(np.stack([arm.start, arm.goal]))[0]
        robot = arm.robot
        trees = [np.empty((max_nodes, 6)), np.empty((max_nodes, 6))]
        parents = [np.full(max_nodes, -1, dtype=np.int64), np.full(max_nodes, -1, dtype=np.int64)]
        size = [1, 1]
        trees[0][0], trees[1][0] = q_end[0], q_end[1]
        evals = 0

        lo, hi = np.asarray(arm.lower), np.asarray(arm.upper)

        def motion_free(a: np.ndarray, b: np.ndarray) -> bool:
            """Edge a -> b free, and the flange of the new node b inside the world's bounds."""
            nonlocal evals
            f = arm.flange_positions(b)[0]
            if np.any(f < lo) or np.any(f > hi):
                return False
            evals += 1
            return arm._motion(a, b)[0]

        def nearest(t: int, x: np.ndarray) -> int:
            d = trees[t][:size[t]] - x
            return int(np.argmin(np.einsum("ij,ij->i", d, d)))

        def add(t: int, q: np.ndarray, par: int) -> int:
            trees[t][size[t]], parents[t][size[t]] = q, par
            size[t] += 1
            return size[t] - 1

        def steer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            v = b - a
            d = float(np.linalg.norm(v))
            return b.copy() if d <= step else a + v * (step / d)

        def branch(t: int, i: int) -> list[np.ndarray]:
            out = [trees[t][i]]
            while parents[t][i] >= 0:
                i = int(parents[t][i])
                out.append(trees[t][i])
            return out

        def result(ia: int, ib: int, a: int, it: int) -> Outcome:
            pa, pb = branch(a, ia)[::-1], branch(1 - a, ib)
            q = np.array(pa + pb if a == 0 else pb[::-1] + pa[::-1])
            q = np.array([q[0]] + [q[i] for i in range(1, len(q)) if not np.array_equal(q[i], q[i - 1])])
            return Outcome(arm.flange_positions(q), Status.EXACT, "", it, evals,
                           extras={"joint_path": q, "tree_nodes": size[0] + size[1], "step_size_rad": step})

        if motion_free(q_end[0], q_end[1]):
            return result(0, 0, 0, 0)
        why = "max_iterations reached"
        it = 0
        a = 0
        for it in range(1, max_it + 1):
            if deadline is not None and time.perf_counter() >= deadline:
                why = "time limit reached"
                break
            x = robot.random_configurations(1, rng)[0]
            i = nearest(a, x)
            new = steer(trees[a][i], x)
            if motion_free(trees[a][i], new):
                ia = add(a, new, i)
                # connect: extend the other tree towards the new node until blocked or joined
                b = 1 - a
                j = nearest(b, new)
                while size[b] < max_nodes:
                    nxt = steer(trees[b][j], new)
                    if not motion_free(trees[b][j], nxt):
                        break
                    j = add(b, nxt, j)
                    if np.array_equal(nxt, new):
                        return result(ia, j, a, it)
            if size[0] + size[1] >= max_nodes - 1:
                why = "max_nodes reached"
                break
            a = 1 - a
        return Outcome(None, Status.BUDGET_EXHAUSTED,
                       f"no joint path after {it} iterations ({size[0] + size[1]} tree nodes): {why}", it, evals,
                       extras={"tree_nodes": size[0] + size[1], "step_size_rad": step})
