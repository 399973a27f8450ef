"""The dual-loop optimisation of paper sec. 4.5.3: ``F = alpha L + beta C + gamma D``.

The outer loop is any Cartesian planner (CC-AVOA by default). For each candidate flange path the
inner loop runs the joint-space processor: IK with the problem's branch rule (sec. 4.5.1), quintic
time parameterisation from the joint limits (sec. 4.5.2), batched RNEA with the payload and
friction (sec. 4.4.1) and the dynamic penalty ``D(P)`` of sec. 4.4.3 (w = 0.5, 0.3, 0.2). A
candidate that breaks a hard actuator limit gets the prohibitive penalty of
:mod:`armplan.trajectory.actuators`. All candidates of a population are evaluated in one batch.

``gamma`` is in metres per unit of ``D``: the default 0.1 trades one unit of normalised dynamic
load (e.g. a joint's peak torque going from 0 to its limit, weighted 0.5) against 5 cm of path.
QP smoothing inside the loop is available (``smoothing=True``) but off by default: it is one OSQP
solve per candidate and multiplies the plan time (see docs/trajectory.md).

Layering: the inner loop's math (quintic timing, RNEA, actuator figures) is :mod:`armplan.trajectory`,
which sits *below* the problems (it imports only :mod:`armplan.robot`), so this module imports
downwards; see docs/design.md.
"""
from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from ..params import Param, check, extend
from ..trajectory import PROHIBITIVE_PENALTY, dynamic_penalty_batch, evaluate_dynamics_batch
from .arm import ArmProblem
from .base import Problem, Validation


#: the keys the dual loop adds to the arm problem's
DUAL_LOOP_PARAMS: tuple[Param, ...] = (
    Param("gamma", 0.1, "float", "weight of the dynamic penalty D, m per unit of D (paper 4.5.3)", range=(0.0, None)),
    Param("payload_kg", 165.0, "float", "payload at the flange for the inverse dynamics (kg; 0: none)",
          range=(0.0, None)),
    Param("smoothing", False, "bool", "run the QP smoothing for every candidate (one OSQP solve each; slow)"),
)


class DualLoopArmProblem(ArmProblem):
    """An :class:`ArmProblem` whose fitness adds ``gamma * D(P)`` (see the module docstring).

    Parameters
    ----------
    world, robot, margin, ... : as :class:`ArmProblem`
    gamma : weight of the dynamic penalty, m per unit D (default 0.1)
    payload_kg : payload at the flange for RNEA (default 165; 0 for the baseline)
    smoothing : run the QP smoothing for every candidate (slow)
    """

    PARAMS: ClassVar[tuple[Param, ...]] = extend(ArmProblem.PARAMS, *DUAL_LOOP_PARAMS)

    def __init__(self, world: Any, *, gamma: float = 0.1, payload_kg: float = 165.0, smoothing: bool = False,
                 **kw: Any) -> None:
        super().__init__(world, **kw)
        v = check(DUAL_LOOP_PARAMS, dict(gamma=gamma, payload_kg=payload_kg, smoothing=smoothing),
                  owner="dual-loop problem")
        self.gamma, self.payload_kg, self.smoothing = v["gamma"], v["payload_kg"], v["smoothing"]
        self.dynamic_evaluations = 0

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "dual_loop": True, "gamma": self.gamma, "payload_kg": self.payload_kg,
                "smoothing": self.smoothing}

    def dynamic_penalty(self, paths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(D (P,), hard (P,))`` of flange paths ``(P, M, 3)``; unreachable paths get the prohibitive D."""
        paths = np.asarray(paths, dtype=float)
        P, M, _ = paths.shape
        D = np.full(P, PROHIBITIVE_PENALTY)
        hard = np.ones(P, dtype=bool)
        finite = np.isfinite(paths).all(axis=(1, 2))
        if not finite.any():
            return D, hard
        q, code, inf, _ = self.configurations(paths[finite].reshape(-1, 3))
        Q = q.reshape(-1, M, 6)
        ok = (inf.reshape(-1, M) == 0).all(axis=1) & np.isfinite(Q).all(axis=(1, 2))
        idx = np.flatnonzero(finite)[ok]
        if len(idx):
            d, h = dynamic_penalty_batch(self.robot, Q[ok], payload=self.payload_kg or None,
                                         smoothing=self.smoothing)
            D[idx], hard[idx] = d, h
            self.dynamic_evaluations += len(idx)
        return D, hard

    def validate(self, path: np.ndarray, joint_path: np.ndarray | None = None) -> Validation:
        """Geometric validity (as :class:`ArmProblem`) **and** no hard actuator limit broken.

        The hard limits are part of validity here (paper sec. 4.4.3: such paths are eliminated).
        This also guards the redundant-node removal, which only sees geometry: a pruned path with
        fewer waypoints has another joint trajectory, and is refused if that one breaks a limit.
        """
        v = super().validate(path, joint_path) if joint_path is not None else super().validate(path)
        if not v:
            return v

        q = self.configurations(np.asarray(path, dtype=float))[0] if joint_path is None else np.asarray(joint_path)
        r = evaluate_dynamics_batch(self.robot, q[None], payload=self.payload_kg or None, smoothing=self.smoothing)
        if bool(r.hard_violation[0]):
            broken = [k for k, m in r.violations.items() if np.any(m)]
            return Validation(False, f"the joint trajectory breaks a hard actuator limit ({', '.join(broken)})")
        return v

    def fitness(self, paths: np.ndarray) -> np.ndarray:
        f = super().fitness(paths)
        if self.gamma == 0.0:
            return f
        D, _ = self.dynamic_penalty(paths)
        return f + self.gamma * D

    def population_objective(self, k: int, repair: bool = False):
        # a fused fast path of the parent (if any) knows nothing of D: go through fitness()

        return Problem.population_objective(self, k, repair)

    def finalize(self, path: np.ndarray, joint_path: np.ndarray | None = None) -> dict[str, Any]:
        out = super().finalize(path, joint_path) if joint_path is not None else super().finalize(path)
        D, hard = self.dynamic_penalty(np.asarray(path, dtype=float)[None])
        out.update({"dynamic_penalty": float(D[0]), "hard_actuator_violation": bool(hard[0]),
                    "dynamic_evaluations": self.dynamic_evaluations})
        return out
