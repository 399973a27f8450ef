"""The arm in Cartesian space with the flange attitude of every waypoint free (paper sec. 4.5.4).

Paper sec. 4.5.4: "for tasks where the attitude can be freely planned, the end-effector attitude can be
treated as an optimization variable ... the encoding of each waypoint can be extended to (x, y, z, alpha,
beta, gamma)". :class:`PoseProblem` is that encoding for the arm's planning IK: a waypoint is
``(x, y, z, pitch, yaw)`` (m, rad): the flange position and its approach direction (flange x axis;
pitch above the horizontal, yaw out of the arm's vertical plane through J1, both in [-90, 90] deg, the
range :class:`~armplan.problems.arm.ArmProblem` chooses its fixed approach from). The roll about the
approach is not a variable: the IK family fixes J6 = 0 (for the bare flange's capsules it does not change
the geometry). Start and goal keep the arm problem's chosen approaches.

**IK branch continuity.** Every waypoint is solved in closed form on one and the same branch
(:class:`~armplan.robot.ik.ApproachIK`: shoulder in front, elbow up, wrist not flipped, J6 = 0), so the
configuration is a continuous function of the decision vector and the path never switches branch between
waypoints; the joint motion between consecutive waypoints is the joint-space line (a FANUC ``J`` move),
checked with the rigorous continuous whole-arm check like the arm problem's.

Choose it with ``make_problem(world, orientation="waypoint")`` (``--set orientation=waypoint``); the
population planners (CC-AVOA, AVOA, mealpy) then search positions and approaches together. The paper
preset keeps the fixed approach (today's formulation). The length term is the flange polyline length (the
paper's) or, with ``objective`` ``time``/``joint``, the measure of the joint path, which is where a
free attitude pays (joint travel and cycle time; with ``length`` it only buys clearance).
:meth:`PoseProblem.to_arm_result` turns a result into the arm problem's form (flange path + joint path).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..errors import InputError
from ..result import PlanResult, Status
from .arm import ArmProblem, ConfigurationStates, waypoint_failure
from .base import BoxSpace, PathCosts, Problem, Validation

#: rad, the range of the approach angles (pitch, yaw) of a waypoint
ANGLE_RANGE = (-math.pi / 2, math.pi / 2)
END_TOL = 1e-9


class PoseProblem(BoxSpace, ConfigurationStates, Problem):
    """Cartesian arm planning with a free approach per waypoint (module docstring).

    Parameters
    ----------
    arm : ArmProblem with ``orientation="fixed"`` (or a fixed approach), or a world to build one from
        with ``arm_kw``
    alpha, beta, penalty, big_m : fitness weights as for :class:`Problem` (``beta`` default: 10 x the
        diagonal of the world's bounds, m)
    """

    default_waypoints = 4

    def __init__(self, arm: ArmProblem | Any, *, alpha: float = 1.0, beta: float | None = None,
                 penalty: str = "graded", big_m: float = 1.0, **arm_kw: Any) -> None:
        if not isinstance(arm, ArmProblem):
            arm = ArmProblem(arm, **arm_kw)
        elif arm_kw:
            raise InputError(f"{next(iter(arm_kw))}: give the arm keys to the ArmProblem, not to PoseProblem")
        if arm.orientation != "fixed":
            raise InputError("orientation: a free approach per waypoint builds on the closed-form IK "
                             f"(orientation 'fixed'), got {arm.orientation!r}")
        if arm.shortcut:
            raise InputError("shortcut: not available with orientation 'waypoint' (the joint-space shortcut "
                             "leaves the approach family); plan in joint space (space=joint) for it")
        super().__init__(arm.world, alpha=alpha, beta=beta, penalty=penalty, big_m=big_m)
        self.arm = arm
        self.robot = arm.robot
        self.margin = arm.margin
        self.objective = arm.objective
        lo, hi = ANGLE_RANGE
        self._lo = np.concatenate([arm.lower, [lo, lo]])
        self._hi = np.concatenate([arm.upper, [hi, hi]])
        self._ends = np.stack([np.concatenate([arm.start, arm.approach["start"]]),
                               np.concatenate([arm.goal, arm.approach["goal"]])])
        self._char = float(np.linalg.norm(arm.upper - arm.lower))

    def describe(self) -> dict[str, Any]:
        return {**self.arm.describe(), "orientation": "waypoint", "alpha": self.alpha, "beta": self.beta,
                "penalty": self.penalty, "big_m": self.big_m}

    def length(self, path: np.ndarray) -> float:
        """Flange polyline length (m) of waypoints ``(n, 5)`` (the position part)."""
        return self.arm.length(np.asarray(path, dtype=float)[:, :3])

    def flange_positions(self, q: np.ndarray) -> np.ndarray:
        """Flange positions ``(n, 3)`` (planning frame, m) of configurations ``(n, 6)``."""
        return self.arm.flange_positions(q)

    # -- IK -----------------------------------------------------------------------------------------
    def _solve_urdf(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = np.ascontiguousarray(np.asarray(X, dtype=float).reshape(-1, 5))
        return self.arm.ik.solve_urdf(X[:, :3], X[:, 3:])

    def configurations(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """IK of waypoints ``(n, 5)``: ``q`` (FANUC), ``code`` (0 free, 1 arm collides, 2 unreachable),
        ``infeasibility`` (m + rad), ``clearance`` (m, bare capsules)."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != 5 or not np.all(np.isfinite(X)):
            raise InputError(f"waypoints: must be a finite (n, 5) array (x, y, z, pitch, yaw), got shape {X.shape}")
        qu, inf = self._solve_urdf(X)
        clr = self.arm._clearance_urdf(qu)
        code = np.where(inf > 0.0, 2, np.where(clr < self.margin, 1, 0))
        return self.robot.from_urdf(qu), code, np.where(inf > 0.0, inf, 0.0), clr

    def _inb(self, X: np.ndarray) -> np.ndarray:
        return np.all((X >= self._lo) & (X <= self._hi), axis=-1)

    # -- batched questions ---------------------------------------------------------------------
    def path_costs(self, paths: np.ndarray) -> PathCosts:
        paths = np.asarray(paths, dtype=float)
        if paths.ndim != 3 or paths.shape[2] != 5:
            raise InputError(f"paths: must have shape (P, M, 5), got {paths.shape}")
        npth, m, _ = paths.shape
        qu, infeas = self._solve_urdf(paths.reshape(-1, 5))
        infeas = infeas.reshape(npth, m)
        unreach = infeas > 0.0
        out = ~self._inb(paths)
        known = unreach.any(axis=1) | out.any(axis=1)
        pen, nbad, col = self.arm.joint_path_costs(qu.reshape(npth, m, 6), known)
        if self.objective == "length":
            length = np.linalg.norm(np.diff(paths[..., :3], axis=1), axis=2).sum(axis=1)
        else:
            length = self.arm.timing.measure(self.objective, self.robot.from_urdf(qu).reshape(npth, m, 6))
        colliding = col | known
        violation = pen / self._char + unreach.sum(axis=1) + infeas.sum(axis=1) + out.sum(axis=1) + 0.001 * nbad
        return PathCosts(length=length, violation=violation, colliding=colliding)

    def motion(self, qa: np.ndarray, qb: np.ndarray, clearance: bool = False) -> Any:
        """The arm problem's rigorous continuous check of the joint line ``qa -> qb`` (FANUC)."""
        return self.arm.motion(qa, qb, clearance)

    def validate(self, path: np.ndarray) -> Validation:
        """Exact check of waypoints ``(n, 5)``: they start and end at :attr:`start` / :attr:`goal`, lie in the
        box, are reachable on the branch, and :meth:`ArmProblem.validate_joint_path` accepts their IK."""
        X = np.asarray(path, dtype=float)
        if X.ndim != 2 or X.shape[1] != 5 or len(X) < 2 or not np.all(np.isfinite(X)):
            return Validation(False, "path must be a finite (n >= 2, 5) array (x, y, z, pitch, yaw)")
        if np.abs(X[0] - self.start).max() > END_TOL or np.abs(X[-1] - self.goal).max() > END_TOL:
            return Validation(False, "path does not start at the start and end at the goal (position and approach)")
        for i in np.flatnonzero(~self._inb(X))[:1]:
            return Validation(False, f"waypoint {i} {self._fmt(X[i])} lies outside the bounds", max(i - 1, 0))
        q, code, _, clr = self.configurations(X)
        bad = waypoint_failure(code, clr, self.margin,
                               lambda i: f"waypoint {i} {self._fmt(X[i])} is out of reach with its approach")
        return bad if bad is not None else self.arm.validate_joint_path(q)

    def check_endpoints(self) -> tuple[Status, str] | None:
        return self.arm.check_endpoints()

    def finalize(self, path: np.ndarray) -> dict[str, Any]:
        """The arm's outputs (``joint_path``, clearance, ...) plus ``approach_deg`` (n, 2) per waypoint."""
        X = np.asarray(path, dtype=float)
        q = self.configurations(X)[0]
        return {**self.arm.finalize(X[:, :3], joint_path=q), "orientation": "waypoint",
                "approach_deg": np.degrees(X[:, 3:]).tolist()}

    def _fmt(self, p: np.ndarray) -> str:
        xyz = ", ".join(f"{x:g}" for x in self.world.to_file_units(p[:3]))
        return f"({xyz}; pitch {math.degrees(p[3]):.1f} deg, yaw {math.degrees(p[4]):.1f} deg)"

    # -- back to the Cartesian form ------------------------------------------------------------
    def to_arm_result(self, result: PlanResult) -> PlanResult:
        """A result planned here in the arm problem's form: ``path`` / ``raw_path`` the flange positions
        (m), ``length`` their polyline length, ``joint_path`` the IK of the waypoints (``finalize``'s),
        ``extras["approach_deg"]`` the approach of every waypoint."""
        raw = None if result.raw_path is None else np.asarray(result.raw_path, dtype=float)[:, :3]
        if not result.success or result.path is None:
            return dataclasses.replace(result, raw_path=raw)
        X = np.asarray(result.path, dtype=float)
        return dataclasses.replace(result, path=X[:, :3].copy(), raw_path=raw, length=self.length(X),
                                   extras=dict(result.extras))
