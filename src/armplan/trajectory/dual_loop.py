"""Inner loop of the dual-loop optimisation (paper sec. 4.5.3): joint paths -> D(P), batched.

For ``P`` candidate joint paths of equal length ``(P, m+1, 6)`` (FANUC convention):

1. optional QP smoothing (:func:`armplan.trajectory.smoothing.smooth_waypoints`, one OSQP solve per
   candidate — the only per-candidate Python step, off by default);
2. time allocation + C4 quintic spline for all candidates at once
   (:func:`armplan.trajectory.quintic.time_parameterize_batch`);
3. ``samples_per_segment * m + 1`` uniform samples per candidate;
4. one RNEA call over all ``P * K`` samples (:func:`armplan.robot.dynamics.rnea_fanuc`, payload and
   friction included);
5. actuator figures and D(P) (:mod:`armplan.trajectory.actuators`); hard violations (peak/RMS
   torque, velocity, acceleration, and position/J2+J3 limits broken by spline overshoot) add
   :data:`~armplan.trajectory.actuators.PROHIBITIVE_PENALTY`.

Candidates of different lengths must be evaluated in separate calls (or padded by repeating the
last waypoint, which adds ``min_segment`` of rest).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _validate as V
from ..errors import InputError
from ..robot.dynamics import DEFAULT_FRICTION, DEFAULT_PAYLOAD_KG, Friction, Payload, rnea_fanuc
from .actuators import ActuatorLimits, PROHIBITIVE_PENALTY, WEIGHTS, default_actuator_limits, penalty_terms
from .limits import model_limits
from .quintic import sample_batch, time_parameterize_batch
from .smoothing import DEFAULT_DELTA, DEFAULT_LAMBDA, smooth_waypoints

__all__ = ["dynamic_penalty_batch", "evaluate_dynamics_batch", "DualLoopResult"]


@dataclass(frozen=True)
class DualLoopResult:
    """Per-candidate results of :func:`evaluate_dynamics_batch` (arrays over ``P`` candidates).

    D : (P,) dynamic penalty incl. the prohibitive term; D_raw : (P,) without it;
    hard_violation : (P,) bool; duration : (P,) s; peak, rms, energy : (P, 6);
    violations : dict kind -> (P, 6) bool (``position`` is (P,)); paths : (P, m+1, 6) the joint
    paths actually timed (smoothed where smoothing was applied); smoothed : (P,) bool;
    durations : (P, m) s per segment.
    """

    D: np.ndarray
    D_raw: np.ndarray
    hard_violation: np.ndarray
    duration: np.ndarray
    peak: np.ndarray
    rms: np.ndarray
    energy: np.ndarray
    violations: dict[str, np.ndarray] = field(repr=False)
    paths: np.ndarray = field(repr=False)
    smoothed: np.ndarray = field(repr=False)
    durations: np.ndarray = field(repr=False)


def evaluate_dynamics_batch(
    model: Any,
    joint_paths: Any,
    *,
    payload: float | Payload | None = DEFAULT_PAYLOAD_KG,
    friction: Friction | None = DEFAULT_FRICTION,
    actuator_limits: ActuatorLimits | None = None,
    weights: tuple[float, float, float] = WEIGHTS,
    e_ref: Any = None,
    samples_per_segment: int = 6,
    time_scaling: str = "per-segment",
    iterations: int = 3,
    smoothing: bool = False,
    smoothing_lambda: float = DEFAULT_LAMBDA,
    smoothing_delta: Any = DEFAULT_DELTA,
    collision_check: Callable[[np.ndarray], bool] | None = None,
    backend: str = "auto",
) -> DualLoopResult:
    """Dynamic evaluation of ``P`` candidate joint paths ``(P, m+1, 6)`` (FANUC, rad) in one batch.

    ``model`` is a robot model with ``.chain`` and joint limits (``None``: the default robot).
    Velocity/acceleration limits for the timing come from ``actuator_limits`` (default: the
    model's via :func:`default_actuator_limits`). ``backend``: ``"auto"``/``"numba"`` (compiled
    kernels) or ``"numpy"`` (reference). See the module docstring for the steps.
    """
    if model is None:
        from ..robot.model import load_robot
        model = load_robot()
    Q = np.asarray(joint_paths, dtype=float)
    if Q.ndim == 2:
        Q = Q[None]
    if Q.ndim != 3 or Q.shape[2] != 6 or Q.shape[1] < 2 or Q.shape[0] < 1:
        raise InputError(f"joint_paths: must have shape (P, m+1, 6) with m >= 1, got {np.shape(joint_paths)}")
    V.require_finite(Q, "joint_paths")
    if int(samples_per_segment) < 1:
        raise InputError(f"samples_per_segment: must be >= 1, got {samples_per_segment}")
    P, m1, _ = Q.shape
    m = m1 - 1
    lim = model_limits(model)
    act = actuator_limits or default_actuator_limits(model)

    smoothed = np.zeros(P, bool)
    if smoothing:
        Q = Q.copy()
        for p in range(P):
            r = smooth_waypoints(Q[p], lam=smoothing_lambda, delta=smoothing_delta, model=model,
                                 collision_check=collision_check)
            Q[p] = r.path
            smoothed[p] = r.smoothed

    h, c = time_parameterize_batch(Q, act.vel, act.acc, time_scaling=time_scaling, iterations=iterations,
                                  backend=backend)
    K = int(samples_per_segment) * m + 1
    t, q, qd, qdd = sample_batch(h, c, K, backend=backend)
    tau = rnea_fanuc(model.chain, q.reshape(-1, 6), qd.reshape(-1, 6), qdd.reshape(-1, 6),
                     payload=payload, friction=friction, backend=backend).reshape(P, K, 6)
    dt = t[:, -1] / (K - 1)
    r = penalty_terms(dt, qd, qdd, tau, act, weights, e_ref)
    pos_bad = lim.position_excess(q).max(axis=1) > 1e-9
    hard = r["hard"] | pos_bad
    D = r["D_raw"] + PROHIBITIVE_PENALTY * hard
    viol = dict(r["violations"])
    viol["position"] = pos_bad
    return DualLoopResult(D=D, D_raw=r["D_raw"], hard_violation=hard, duration=h.sum(axis=1),
                          peak=r["peak"], rms=r["rms"], energy=r["energy"], violations=viol,
                          paths=Q, smoothed=smoothed, durations=h)


def dynamic_penalty_batch(model: Any, joint_paths: Any, **kwargs: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(D (P,), hard_violation (P,) bool)`` for candidate joint paths ``(P, m+1, 6)``.

    Keyword arguments are those of :func:`evaluate_dynamics_batch`. ``D`` already contains the
    prohibitive penalty for candidates with a hard violation, so it can be added to the fitness
    directly (``F = alpha L + beta C + gamma D``).
    """
    r = evaluate_dynamics_batch(model, joint_paths, **kwargs)
    return r.D, r.hard_violation
