"""The arm planned in its joint space: states are configurations (FANUC convention, rad).

:class:`JointProblem` wraps an :class:`~armplan.problems.arm.ArmProblem` and answers the
:class:`~armplan.problems.base.Problem` questions for joint paths, so that any planner that works on a
box of real vectors (RRT, RRT-Connect, the OMPL adapters, the population planners) plans in the
robot's joint space through the public interface alone:

* the box is the joint limits (``lower``/``upper``, the robot's convention: FANUC for the bundled JSON
  models, URDF for URDF robots; rad, m for prismatic joints); ``dim`` = the robot's dof (any serial chain);
* ``start`` / ``goal`` are the arm problem's joint-space ends where given (``start_q``/``goal_q``), else
  its IK configurations of the flange start and goal; with
  ``ends="free"`` a path may instead begin and end at **any** free configuration that puts the flange at
  the start and goal points (any orientation and IK branch, :mod:`armplan.problems.ends`), as the
  obstacle-free duration bound assumes; ``start`` / ``goal`` stay the preferred pair;
* a *state* is valid when it is within every joint limit (box and coupled J2+J3), its flange lies
  inside the world's bounds and the whole arm keeps the margin;
* a *motion* is the joint-space line between two states (a FANUC ``J`` move), checked with the
  rigorous continuous whole-arm check; the limits are convex, so the line stays within them when
  its ends do. As for the Cartesian problem, the world's bounds apply to the flange at the nodes;
* ``path_costs`` grades a batch of joint paths with the arm's population kernel (every motion
  bisected with the displacement bound) plus limit excess and out-of-bounds nodes; its length is
  the joint-space length (rad, Euclidean over the six joints).

:meth:`JointProblem.to_arm_result` turns a result planned here into the arm problem's form
(``path`` = flange positions of the joint nodes, ``result.joint_path`` = the joint path).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..errors import InputError
from ..result import PlanResult, Status
from ..robot.fastcheck import NEAR, as_q, fast_motion_kernel_t
from ..world import World
from .arm import ArmProblem
from .base import BoxSpace, PathCosts, Problem, Validation
from .ends import EndSets, end_configurations
from .objectives import check_objective
from .shortcut import polish_result, replace_path

NODE_TOL = 1e-9  #: rad, how close a path's first/last node must be to the start/goal configuration
ENDS = ("ik", "free")


class JointProblem(BoxSpace, Problem):
    """Plan an arm world in joint space (module docstring).

    Parameters
    ----------
    arm : ArmProblem, or a world (name, path or :class:`World`) to build one from with ``arm_kw``
    alpha, beta, penalty, big_m : fitness weights as for :class:`Problem`; ``beta`` defaults to 10 x the
        diagonal of the joint box (rad), so that any invalid path costs more than any valid one
    objective : ``"length"`` (Euclidean joint-space length, rad), ``"time"`` (stop-to-stop cycle time, s) or
        ``"joint"`` (weighted joint travel, s), see :mod:`armplan.problems.objectives`; default: the arm's
    shortcut : joint-space shortcut pass after the planner (:mod:`armplan.problems.shortcut`); default: the arm's
    ends : ``"ik"`` (default: a path starts and ends at :attr:`start` / :attr:`goal`) or ``"free"`` (at any free
        configuration with the flange at the start / goal point, module docstring)
    **arm_kw : :class:`ArmProblem` keys (``margin``, ``orientation``, ``depth``, ...) when ``arm`` is a world
    """

    default_waypoints = 4  #: intermediate configurations population planners use (as the Cartesian problem)

    def __init__(self, arm: ArmProblem | World | str, *, alpha: float = 1.0, beta: float | None = None,
                 penalty: str = "graded", big_m: float = 1.0, objective: str | None = None,
                 shortcut: bool | None = None, ends: str = "ik", **arm_kw: Any) -> None:
        if not isinstance(arm, ArmProblem):
            arm = ArmProblem(arm, **arm_kw)
        elif arm_kw:
            raise InputError(f"{next(iter(arm_kw))}: give the arm keys to the ArmProblem, not to JointProblem")
        self.arm = arm
        self.robot = arm.robot
        lo, hi = np.asarray(self.robot.lower, dtype=float), np.asarray(self.robot.upper, dtype=float)
        jdiag = float(np.linalg.norm(hi - lo))
        super().__init__(arm.world, alpha=alpha, beta=10.0 * jdiag if beta is None else beta, penalty=penalty,
                         big_m=big_m)
        self._lo, self._hi = lo, hi
        q, code = arm.end_configurations()
        self._ends = q
        self._n = self.robot.dof
        self._bounds_lo = np.ascontiguousarray(arm.lower, dtype=float)
        self._bounds_hi = np.ascontiguousarray(arm.upper, dtype=float)
        self._ends_ok = code == 0
        self._char = float(np.linalg.norm(arm.upper - arm.lower))
        self.objective = check_objective(arm.objective if objective is None else objective)
        self.shortcut = arm.shortcut if shortcut is None else bool(shortcut)
        self.shortcut_iterations = arm.shortcut_iterations
        if ends not in ENDS:
            raise InputError(f"ends: must be one of {', '.join(ENDS)}, got {ends!r}")
        self.ends = ends

    def describe(self) -> dict[str, Any]:
        return {**self.arm.describe(), "space": "joint", "objective": self.objective, "shortcut": self.shortcut,
                "ends": self.ends,
                "alpha": self.alpha, "beta": self.beta, "penalty": self.penalty, "big_m": self.big_m}

    def flange_positions(self, q: np.ndarray) -> np.ndarray:
        """Flange positions ``(n, 3)`` (planning frame, m) of configurations ``(n, dof)``."""
        return self.arm.flange_positions(q)

    def end_sets(self, n_orientations: int = 128, rng: np.random.Generator | int = 0) -> EndSets:
        """Free configurations at the start and at the goal a path may begin / end at: with ``ends="free"``
        :func:`~armplan.problems.ends.end_configurations` (:attr:`start` / :attr:`goal` first when they are
        free), with ``"ik"`` just :attr:`start` and :attr:`goal`."""
        own = [self.start[None], self.goal[None]]
        if self.ends == "ik" or all(e is not None for e in self.arm.joint_ends):  # nothing left to choose
            return EndSets(*own)
        sets = end_configurations(self.arm, n_orientations, rng)
        out = []
        for k, (mine, q) in enumerate(zip(own, sets)):
            if self.arm.joint_ends[k] is not None:  # given as a configuration: that one only
                out.append(mine)
                continue
            rest = q[np.abs(q - mine).max(axis=1) > NODE_TOL] if len(q) else q
            out.append(np.concatenate([mine, rest]) if self._ends_ok[k] else rest)
        return EndSets(*out)

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``(n, 6)`` configurations uniform inside every joint limit (box and coupled)."""
        return self.robot.random_configurations(n, rng)

    # -- batched questions ---------------------------------------------------------------------
    def _limit_excess(self, q: np.ndarray) -> np.ndarray:
        return self.robot.limit_excess(q.reshape(-1, self._n)).reshape(q.shape[:-1])

    def _flange_out(self, q: np.ndarray) -> np.ndarray:
        f = self.flange_positions(q.reshape(-1, self._n)).reshape(q.shape[:-1] + (3,))
        return ~np.all((f >= self.arm.lower) & (f <= self.arm.upper), axis=-1)

    def path_costs(self, paths: np.ndarray) -> PathCosts:
        paths = np.asarray(paths, dtype=float)
        if paths.ndim != 3 or paths.shape[2] != self._n:
            raise InputError(f"paths: must have shape (P, M, {self._n}), got {paths.shape}")
        if self.objective == "length":
            length = np.linalg.norm(np.diff(paths, axis=1), axis=2).sum(axis=1)
        else:
            length = self.arm.timing.measure(self.objective, paths)
        excess = self._limit_excess(paths)
        out = self._flange_out(paths)
        bad_node = (excess > 1e-12) | out
        known = bad_node.any(axis=1)
        pen, nbad, col = self.arm.joint_path_costs(self.robot.to_urdf(paths.reshape(-1, self._n)).reshape(paths.shape),
                                                   known)
        colliding = col | known
        violation = pen / self._char + excess.sum(axis=1) + out.sum(axis=1) + 0.001 * nbad
        return PathCosts(length=length, violation=violation, colliding=colliding)

    def points_free(self, p: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(np.asarray(p, dtype=float))
        if q.ndim != 2 or q.shape[1] != self._n or not np.all(np.isfinite(q)):
            raise InputError(f"states: must be a finite (n, {self._n}) array, got shape {q.shape}")
        ok = self.robot.within_limits(q) & ~self._flange_out(q)
        if ok.any():
            ok[ok] = self.arm.robot_clearance(q[ok]) >= self.arm.margin
        return ok

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        a = np.atleast_2d(np.asarray(a, dtype=float))
        b = np.atleast_2d(np.asarray(b, dtype=float))
        if a.shape != b.shape or a.shape[-1] != self._n:
            raise InputError(f"a and b: must have the same shape (n, {self._n}), got {a.shape} and {b.shape}")
        ok = self.robot.within_limits(a) & self.robot.within_limits(b)
        for i in np.flatnonzero(ok):
            ok[i] = self.motion_free(a[i], b[i])
        return ok

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """One motion of :meth:`segments_free` without the limit check: the flange of both ends inside the
        world's bounds and the whole-arm joint line free (the fast verdict kernel, one compiled call)."""
        c = self.arm.collision
        rb = self.robot
        ua = a if rb._map_identity else rb.to_urdf(a)
        ub = b if rb._map_identity else rb.to_urdf(b)
        return bool(fast_motion_kernel_t(as_q(ua), as_q(ub),
                                         *c.plain, c.reach, c.margin, c.margin + NEAR, False, 1e-4, as_q(self._bounds_lo),
                                         as_q(self._bounds_hi))[0])

    def checker_arrays(self) -> tuple[tuple, tuple]:
        """The arrays of :meth:`segments_free` for compiled planners (:mod:`armplan.planners._rrtc_kernel`):
        ``(limits, checker)`` with ``limits = (lower, upper, coupled, coupled_lower, coupled_upper, joint_map,
        map_identity)`` (public convention) and ``checker`` = the verdict kernel's arrays ``(chain, capsules,
        groups, obstacles, reach, margin, near, flange_lo, flange_hi)`` (chain convention, m)."""
        c, rb = self.arm.collision, self.robot

        def f(x: Any) -> np.ndarray:
            return np.ascontiguousarray(x, dtype=float)

        lim = (f(rb.lower), f(rb.upper), f(np.reshape(rb.coupled, (-1, self._n))), f(rb.coupled_lower),
               f(rb.coupled_upper), f(rb.joint_map), bool(rb._map_identity))
        chk = (c.chain, c.capsules, c.groups, c.obstacle_arrays, c.reach, float(c.margin), float(c.margin + NEAR),
               self._bounds_lo, self._bounds_hi)
        return lim, chk

    def validate(self, path: np.ndarray, motions: bool = True) -> Validation:
        """Exact check of a joint path ``(n, dof)``: it starts at :attr:`start`, ends at :attr:`goal` (``ends="free"``:
        its end nodes put the flange at the start and goal points), every node's flange is inside the bounds,
        and :meth:`ArmProblem.validate_joint_path` accepts it (which checks the flange at both ends).
        ``motions=False``: everything but the continuous check of the joint lines, for a path whose every line a
        planner has proven with the same check (``Outcome.proven``)."""
        q = np.asarray(path, dtype=float)
        if q.ndim != 2 or q.shape[1] != self._n or len(q) < 2 or not np.all(np.isfinite(q)):
            return Validation(False, f"joint path must be a finite (n >= 2, {self._n}) array")
        fixed = [self.ends == "ik" or self.arm.joint_ends[k] is not None for k in (0, 1)]  # joint-given ends stay
        if (fixed[0] and np.abs(q[0] - self.start).max() > NODE_TOL) or \
                (fixed[1] and np.abs(q[-1] - self.goal).max() > NODE_TOL):
            return Validation(False, "joint path does not start at the start and end at the goal configuration")
        out = self._flange_out(q)
        for i in np.flatnonzero(out)[:1]:
            return Validation(False, f"node {i}: the flange lies outside the bounds", max(i - 1, 0))
        return self.arm.validate_joint_path(q, motions)

    def check_endpoints(self) -> tuple[Status, str] | None:
        """The arm's check; with ``ends="free"`` an end where the arm IK's configuration collides is still valid
        when another free configuration puts the flange there."""
        bad = self.arm.check_endpoints()
        if bad is None or self.ends != "free" or "the arm collides" not in bad[1]:
            return bad
        if self.arm.joint_ends[0 if bad[0] == Status.INVALID_START else 1] is not None:
            return bad  # an end given as a configuration is that configuration: no other one may replace it
        sets = end_configurations(self.arm, 64, 0)
        for k, status in enumerate((Status.INVALID_START, Status.INVALID_GOAL)):
            if not len(sets[k]):
                return bad if bad[0] == status else (status, f"{('start', 'goal')[k]}: no free configuration "
                                                             f"puts the flange there")
        return None

    def finalize(self, path: np.ndarray) -> dict[str, Any]:
        """The arm's outputs of the joint path (``joint_path``, clearance, ...) and ``flange_path`` (m)."""
        q = np.asarray(path, dtype=float)
        fl = self.flange_positions(q)
        return {**self.arm.finalize(fl, joint_path=q), "flange_path": fl.tolist(),
                "flange_length_m": self.arm.length(fl)}

    def _fmt(self, p: np.ndarray) -> str:
        return "(" + ", ".join(f"{math.degrees(x):.2f}" for x in p) + ") deg"

    # -- after the planner ------------------------------------------------------------------------
    def joint_problem(self) -> JointProblem:
        return self

    def joint_cost(self, q: np.ndarray) -> float:
        """The objective's measure of one joint path ``(n, dof)`` (joint-space length in rad for ``length``)."""
        if self.objective == "length":
            return self.length(q)
        return float(self.arm.timing.measure(self.objective, np.asarray(q, dtype=float)))

    def polish(self, result: PlanResult) -> PlanResult:
        """With ``shortcut``: the joint-space shortcut pass (:mod:`armplan.problems.shortcut`)."""
        if not (self.shortcut and result.success):
            return result
        q, info = polish_result(self, result, np.asarray(result.path, dtype=float), self.shortcut_iterations)
        return replace_path(result, q, self.length(q), {**result.extras, **self.finalize(q), "shortcut": info})

    # -- back to the Cartesian form ------------------------------------------------------------
    def to_arm_result(self, result: PlanResult) -> PlanResult:
        """A result planned on this problem in the arm problem's form: ``path`` / ``raw_path`` are the flange
        positions of the joint nodes, ``length`` the flange polyline length (m), ``joint_path``
        the joint path (FANUC rad, as :meth:`ArmProblem.finalize` gives it) and ``extras["joint_length_rad"]`` its joint-space length."""
        extras = dict(result.extras)
        raw = None if result.raw_path is None else self.flange_positions(result.raw_path)
        if not result.success or result.path is None:
            return dataclasses.replace(result, raw_path=raw, extras=extras)
        q = np.asarray(result.path, dtype=float)
        fl = self.flange_positions(q)
        extras.pop("flange_path", None)
        extras.pop("flange_length_m", None)
        extras.setdefault("joint_path", q.tolist())
        extras["joint_length_rad"] = result.length
        return dataclasses.replace(result, path=fl, raw_path=raw, length=self.arm.length(fl), extras=extras)
