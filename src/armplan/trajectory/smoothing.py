"""QP smoothing of discrete joint waypoints (paper sec. 4.5.2), solved with OSQP.

Problem, for waypoints ``Q = (q_0 .. q_m)`` (FANUC convention, rad) with fixed ends::

    min  sum_k ||q_{k+1} - 2 q_k + q_{k-1}||^2  +  lam * sum_k ||q_{k+2} - 3 q_{k+1} + 3 q_k - q_{k-1}||^2
    s.t. q_0, q_m fixed,
         joint limits  pos_min <= q_k <= pos_max,  coupled limits (J2 + J3),
         trust region  |q_k - q_k^orig| <= delta   (per joint)

(second differences = discrete acceleration, third differences = discrete jerk, over the waypoint
index). The trust region keeps the result close to the collision-free input path; the QP cannot see
obstacles, so ``collision_check`` (joint path -> bool valid) is re-run on the result. If it
reports a collision, ``delta`` is halved and the QP solved again, up to ``max_halvings`` times; then
the original path is kept. Default ``delta`` = 0.05 rad (2.9 deg) per joint, ``lam`` = 1.
"""
from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from .. import _validate as V
from ..errors import InputError
from .limits import model_limits

__all__ = ["smooth_waypoints", "SmoothingResult", "SmoothingStatus", "smoothness_cost",
           "DEFAULT_DELTA", "DEFAULT_LAMBDA"]

DEFAULT_DELTA = 0.05
DEFAULT_LAMBDA = 1.0


class SmoothingStatus(str, enum.Enum):
    """What :func:`smooth_waypoints` did."""

    SMOOTHED = "smoothed"              #: QP result with the requested delta, collision-free
    SMOOTHED_SHRUNK = "smoothed-shrunk"  #: QP result after halving delta at least once
    COLLIDED = "original-collided"     #: every smoothed candidate collided; original kept
    SOLVER_FAILED = "original-solver-failed"  #: OSQP did not solve; original kept
    NOTHING_TO_DO = "original-no-interior"    #: fewer than 3 waypoints; original kept

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class SmoothingResult:
    """Outcome of :func:`smooth_waypoints`; truthy when a smoothed path is returned.

    path : (m+1, 6) the smoothed path, or the original when smoothing was not applied
    status : SmoothingStatus; message : str, one line
    delta : float or (6,) trust radius actually used (None when not applied)
    attempts : QP solves; collision_checks : calls of ``collision_check``
    cost_before, cost_after : smoothness objective of the original and returned path
    max_deviation : rad, ``max |path - original|``
    """

    path: np.ndarray
    status: SmoothingStatus
    message: str
    delta: Any
    attempts: int
    collision_checks: int
    cost_before: float
    cost_after: float
    max_deviation: float

    @property
    def smoothed(self) -> bool:
        return self.status in (SmoothingStatus.SMOOTHED, SmoothingStatus.SMOOTHED_SHRUNK)

    def __bool__(self) -> bool:
        return self.smoothed


def _diff_matrix(n: int, order: int) -> np.ndarray:
    D = np.eye(n)
    for _ in range(order):
        D = D[1:] - D[:-1]
    return D


def smoothness_cost(Q: Any, lam: float = DEFAULT_LAMBDA) -> float:
    """``sum ||2nd differences||^2 + lam * sum ||3rd differences||^2`` of a waypoint sequence."""
    Q = np.asarray(Q, float)
    d2 = np.diff(Q, 2, axis=0)
    d3 = np.diff(Q, 3, axis=0)
    return float((d2 ** 2).sum() + lam * (d3 ** 2).sum())


def _solve_qp(Q: np.ndarray, lam: float, lo: np.ndarray, hi: np.ndarray, lim, eps: float):
    import osqp

    m1, J = Q.shape
    n_int = m1 - 2
    D2, D3 = _diff_matrix(m1, 2), _diff_matrix(m1, 3)
    Hk = D2[:, 1:-1].T @ D2[:, 1:-1] + lam * D3[:, 1:-1].T @ D3[:, 1:-1]
    fixed = np.zeros((m1, J))
    fixed[0], fixed[-1] = Q[0], Q[-1]
    g = D2[:, 1:-1].T @ (D2 @ fixed) + lam * D3[:, 1:-1].T @ (D3 @ fixed)  # (n_int, J)
    P = sp.kron(sp.csc_matrix(2 * Hk), sp.identity(J), format="csc")
    q = 2 * g.reshape(-1)
    rows = [sp.identity(n_int * J, format="csc")]
    l_, u_ = [lo[1:-1].reshape(-1)], [hi[1:-1].reshape(-1)]
    if len(lim.coupled):
        rows.append(sp.kron(sp.identity(n_int), sp.csc_matrix(lim.coupled), format="csc"))
        l_.append(np.tile(lim.coupled_lower, n_int))
        u_.append(np.tile(lim.coupled_upper, n_int))
    A = sp.vstack(rows, format="csc")
    solver = osqp.OSQP()
    solver.setup(sp.triu(P, format="csc"), q, A, np.concatenate(l_), np.concatenate(u_), verbose=False,
                 eps_abs=eps, eps_rel=eps, polishing=True, max_iter=20000)
    res = solver.solve(raise_error=False)
    status = str(res.info.status).lower()
    if "solved" not in status or "inaccurate" in status or res.x is None or not np.all(np.isfinite(res.x)):
        return None, status
    X = Q.copy()
    X[1:-1] = np.clip(res.x.reshape(n_int, J), lo[1:-1], hi[1:-1])
    return X, status


def smooth_waypoints(
    waypoints: Any,
    *,
    lam: float = DEFAULT_LAMBDA,
    delta: Any = DEFAULT_DELTA,
    model: Any = None,
    collision_check: Callable[[np.ndarray], bool] | None = None,
    max_halvings: int = 4,
    eps: float = 1e-8,
) -> SmoothingResult:
    """Smooth a collision-free joint path by the QP of the module docstring.

    Parameters
    ----------
    waypoints : (m+1, dof) joint path, the model's convention (rad), inside the joint limits
    lam : weight of the jerk (third-difference) term, >= 0
    delta : trust radius (rad), scalar or per joint (6,), > 0
    model : robot model for the joint limits (reference limits when None)
    collision_check : callable ``(m+1, 6) -> bool`` (True = valid), re-run on the smoothed path
    max_halvings : how many times ``delta`` is halved after a colliding result before giving up

    Returns
    -------
    SmoothingResult (never raises for a collision or a solver failure; the original is kept).
    """
    Q = np.asarray(waypoints, dtype=float)
    nj = 6 if model is None else int(np.size(model_limits(model).pos_min))  # any dof: the model's joints
    if Q.ndim != 2 or Q.shape[1] != nj or Q.shape[0] < 2:
        raise InputError(f"waypoints: must have shape (m+1, {nj}) with m >= 1, got {np.shape(waypoints)}")
    V.require_finite(Q, "waypoints")
    if not (np.isfinite(lam) and lam >= 0):
        raise InputError(f"lam: must be a finite number >= 0, got {lam}")
    d = np.broadcast_to(np.asarray(delta, float), (nj,)).copy() if np.ndim(delta) <= 1 else None
    if d is None or not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise InputError(f"delta: must be a number or {nj} numbers > 0, got {delta!r}")
    lim = model_limits(model)
    tol = 1e-9
    for k in range(len(Q)):
        for j in range(nj):
            if not (lim.pos_min[j] - tol <= Q[k, j] <= lim.pos_max[j] + tol):
                raise InputError(f"waypoints[{k}][{j}]: {Q[k, j]:.6g} rad is outside the joint limits "
                                 f"[{lim.pos_min[j]:.6g}, {lim.pos_max[j]:.6g}]")
        if len(lim.coupled):
            c = lim.coupled @ Q[k]
            bad = (c < lim.coupled_lower - tol) | (c > lim.coupled_upper + tol)
            if bad.any():
                raise InputError(f"waypoints[{k}]: coupled joint limit (J2+J3) violated, value {c[bad][0]:.6g} rad")
    cost0 = smoothness_cost(Q, lam)
    if len(Q) < 3:
        return SmoothingResult(Q.copy(), SmoothingStatus.NOTHING_TO_DO, "fewer than 3 waypoints: nothing to smooth",
                               None, 0, 0, cost0, cost0, 0.0)
    attempts = checks = 0
    for halving in range(int(max_halvings) + 1):
        lo = np.maximum(lim.pos_min, Q - d)
        hi = np.minimum(lim.pos_max, Q + d)
        lo, hi = np.minimum(lo, Q), np.maximum(hi, Q)
        X, st = _solve_qp(Q, lam, lo, hi, lim, eps)
        attempts += 1
        if X is None:
            return SmoothingResult(Q.copy(), SmoothingStatus.SOLVER_FAILED, f"OSQP status '{st}': original kept",
                                   None, attempts, checks, cost0, cost0, 0.0)
        ok = True
        if collision_check is not None:
            checks += 1
            ok = bool(collision_check(X.copy()))
        if ok:
            status = SmoothingStatus.SMOOTHED if halving == 0 else SmoothingStatus.SMOOTHED_SHRUNK
            dev = float(np.abs(X - Q).max())
            c1 = smoothness_cost(X, lam)
            msg = (f"smoothness cost {cost0:.4g} -> {c1:.4g}, max deviation {dev:.4g} rad"
                   + (f" (delta halved {halving}x after collisions)" if halving else ""))
            return SmoothingResult(X, status, msg, d.copy(), attempts, checks, cost0, c1, dev)
        d = d / 2
    return SmoothingResult(Q.copy(), SmoothingStatus.COLLIDED,
                           f"smoothed path collided {attempts}x (delta down to {d.max() * 2:.3g} rad): original kept",
                           None, attempts, checks, cost0, cost0, 0.0)
