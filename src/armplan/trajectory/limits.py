"""Default joint limits of the FANUC R-2000iC/165F (SI, FANUC joint convention).

Values are those of ``/work/shared/reference/fanuc-r2000ic-165f.json``; the robot model's limits
are used instead whenever a model is given (:func:`model_limits`).

* velocities: manual via ROS-I = FANUC's URDF (published);
* accelerations: **estimated** ``nominal`` set (2 x vmax for J1-J3, 3 x vmax for J4-J6), FANUC
  publishes none; :data:`ACC_CONSERVATIVE` is the reference's set for 165 kg at full reach;
* jerks: **estimated** (4 x acceleration), reported only, not enforced by the time scaling.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["JointLimits", "default_limits", "model_limits", "VEL_MAX", "ACC_NOMINAL",
           "ACC_CONSERVATIVE", "JERK_NOMINAL", "POS_MIN", "POS_MAX", "J23_MIN", "J23_MAX"]

VEL_MAX = np.array([2.268928, 2.007129, 2.181662, 3.141593, 3.141593, 4.537856])
ACC_NOMINAL = np.array([4.538, 4.014, 4.363, 9.425, 9.425, 13.614])
ACC_CONSERVATIVE = np.array([2.269, 2.007, 2.182, 4.712, 4.712, 6.807])
JERK_NOMINAL = np.array([18.15, 16.06, 17.45, 37.7, 37.7, 54.46])
POS_MIN = np.array([-3.228859, -1.047198, -2.303835, -6.283185, -2.181662, -6.283185])
POS_MAX = np.array([3.228859, 1.32645, 3.141593, 6.283185, 2.181662, 6.283185])
#: interference limit on J2 + J3 (the URDF elbow joint), FANUC's URDF, enforced as interpreted
J23_MIN, J23_MAX = -1.37881, 3.141593


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits, FANUC convention: rad, rad/s, rad/s^2 (arrays of shape (6,)).

    ``coupled (C, 6)`` with ``coupled_lower <= coupled @ q <= coupled_upper`` holds coupled
    position limits (the J2+J3 interference limit by default).
    """

    pos_min: np.ndarray
    pos_max: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    jerk: np.ndarray
    coupled: np.ndarray
    coupled_lower: np.ndarray
    coupled_upper: np.ndarray

    def position_excess(self, q: np.ndarray) -> np.ndarray:
        """Largest violation (rad, >= 0) of any position or coupled limit per configuration ``(..., 6)``."""
        q = np.asarray(q, dtype=float)
        ex = np.maximum(np.maximum(self.pos_min - q, q - self.pos_max), 0.0).max(axis=-1)
        if len(self.coupled):
            c = q @ self.coupled.T
            ex = np.maximum(ex, np.maximum(np.maximum(self.coupled_lower - c, c - self.coupled_upper),
                                           0.0).max(axis=-1))
        return ex


def default_limits() -> JointLimits:
    """The reference limits (velocities published, accelerations/jerks estimated ``nominal``)."""
    return JointLimits(POS_MIN.copy(), POS_MAX.copy(), VEL_MAX.copy(), ACC_NOMINAL.copy(),
                       JERK_NOMINAL.copy(), np.array([[0.0, 1.0, 1.0, 0.0, 0.0, 0.0]]),
                       np.array([J23_MIN]), np.array([J23_MAX]))


def model_limits(model: Any | None) -> JointLimits:
    """Limits of a robot model (``armplan.robot.model.RobotModel``: ``lower``, ``upper``,
    ``velocity``, ``acceleration``, ``coupled``, ``coupled_lower``, ``coupled_upper``);
    reference values for whatever the model lacks (and for ``model=None``). A
    :class:`JointLimits` is returned unchanged.
    """
    d = default_limits()
    if model is None:
        return d
    if isinstance(model, JointLimits):
        return model

    lower = getattr(model, "lower", None)
    n = 6 if lower is None else int(np.size(lower))  # any dof; the reference values only fill 6-joint models

    def arr(name, default, shape=(n,)):
        x = getattr(model, name, None)
        if x is None:
            if n != 6:
                raise InputError(f"model.{name}: a {n}-joint model must give it (the defaults are for 6 joints)")
            return default
        a = np.asarray(x, float)
        if a.shape != shape or not np.all(np.isfinite(a)):
            raise InputError(f"model.{name}: must be {shape} finite numbers, got shape {a.shape}")
        return a

    coupled = getattr(model, "coupled", None)
    if coupled is None:
        cp, cl, cu = d.coupled, d.coupled_lower, d.coupled_upper
    else:
        cp = np.asarray(coupled, float).reshape(-1, n)
        cl = np.asarray(model.coupled_lower, float).reshape(-1)
        cu = np.asarray(model.coupled_upper, float).reshape(-1)
    return JointLimits(arr("lower", d.pos_min), arr("upper", d.pos_max), arr("velocity", d.vel),
                       arr("acceleration", d.acc), arr("jerk", d.jerk), cp, cl, cu)


def check_limit_vector(name: str, x: Any, n: int = 6) -> np.ndarray:
    """Validate a per-joint limit vector: ``n`` finite numbers > 0."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise InputError(f"{name}: must have {n} values, got shape {a.shape}")
    for j in range(n):
        if not np.isfinite(a[j]) or a[j] <= 0:
            raise InputError(f"{name}[{j}]: must be a finite number > 0, got {a[j]}")
    return a
