"""Numeric IK for any chain: Levenberg-Marquardt with seeded random restarts, joint limits respected.

For chains without an analytic solver (a UR5, the 7-axis Panda, a robot loaded from any URDF).
Per target the solver runs rounds of ``batch`` seeds at once (the first round starts from ``q0``,
or mid-range, plus random seeds; later rounds are all random, drawn from ``seed``): each seed takes
Levenberg-Marquardt steps ``dq = (J^T J + lam I)^-1 J^T e`` on the 6-D error
``e = (p_target - p, rotvec(R_target R^T))`` (m, rad; the rotation vector is the exact log map),
projected onto the joint box after every step; ``lam`` is divided by 3 after a step that lowers
``|e|`` and multiplied by 4 (the step rejected) otherwise. A seed converges when the error (position
m + rotation angle rad, as :func:`armplan.robot.ik._pose_error`) is ``<= tol``; the round stops at the
first converged seed with all limits (box and coupled) held. Deterministic for a given ``seed``.
With ``position_only=True`` only the position rows count (redundant for orientation).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from .ik import IKResult, _as_poses, _pose_error
from .kinematics import fk, jacobian
from .model import RobotModel


def _errors(model: RobotModel, q: np.ndarray, pose: np.ndarray, frame: str | None, position_only: bool
            ) -> tuple[np.ndarray, np.ndarray]:
    t = fk(model, q, frame)[:, model.dof]
    dp = pose[:3, 3] - t[:, :3, 3]
    if position_only:
        return dp, np.linalg.norm(dp, axis=1)
    rv = Rotation.from_matrix(pose[None, :3, :3] @ np.swapaxes(t[:, :3, :3], 1, 2)).as_rotvec()
    return np.concatenate([dp, rv], axis=1), np.linalg.norm(dp, axis=1) + np.linalg.norm(rv, axis=1)


def _solve_one(model: RobotModel, pose: np.ndarray, q0: np.ndarray, frame: str | None, rng: np.random.Generator,
               iters: int, restarts: int, batch: int, tol: float, position_only: bool
               ) -> tuple[bool, np.ndarray, float, int, str]:
    lo, hi = model.lower, model.upper
    total = 0
    best_q, best_r = np.clip(q0, lo, hi), np.inf
    rounds = max(1, int(np.ceil((restarts + 1) / batch)))
    rows = 3 if position_only else 6
    for rnd in range(rounds):
        seeds = rng.uniform(lo, hi, size=(batch, model.dof))
        if rnd == 0:
            seeds[0] = np.clip(q0, lo, hi)
        q = seeds
        lam = np.full(batch, 1e-2)
        e, err = _errors(model, q, pose, frame, position_only)
        for it in range(iters):
            total += 1
            ok = (err <= tol) & model.within_limits(q)
            if ok.any():
                i = int(np.flatnonzero(ok)[0])
                return True, q[i], float(err[i]), total, ""
            jac = jacobian(model, q, frame)[:, :rows]
            jt = np.swapaxes(jac, 1, 2)
            a = jt @ jac + lam[:, None, None] * np.eye(model.dof)
            dq = np.linalg.solve(a, (jt @ e[..., None]))[..., 0]
            qn = np.clip(q + dq, lo, hi)
            en, errn = _errors(model, qn, pose, frame, position_only)
            better = errn < err
            q = np.where(better[:, None], qn, q)
            e = np.where(better[:, None], en, e)
            err = np.where(better, errn, err)
            lam = np.where(better, np.maximum(lam / 3.0, 1e-9), np.minimum(lam * 4.0, 1e6))
        i = int(np.argmin(err))
        if err[i] < best_r:
            best_q, best_r = q[i], float(err[i])
    reason = "joint limit" if best_r <= tol else "no convergence"
    return False, best_q, best_r, total, reason


def ik_numeric(model: RobotModel, target: np.ndarray, q0: np.ndarray | None = None, frame: str | None = None,
               seed: int = 0, iters: int = 100, restarts: int = 31, batch: int = 8, tol: float = 1e-9,
               position_only: bool = False) -> IKResult:
    """Numeric IK of flange poses ``(n, 4, 4)`` or ``(4, 4)`` for any chain (see module docstring).

    Parameters
    ----------
    target : flange poses in ``frame`` (with ``position_only`` only the translation is used)
    q0 : (n, dof) or (dof,) first seed (default: mid-range)
    seed : random seed of the restarts
    iters : Levenberg-Marquardt steps per round; restarts : random seeds beyond ``q0``;
    batch : seeds run together per round
    tol : converged when position error (m) + rotation angle (rad) <= ``tol``

    Returns
    -------
    IKResult with ``iterations`` (LM steps over all rounds) and ``reason`` ``""``, ``"no convergence"``
    (best error above ``tol``) or ``"joint limit"`` (converged only outside a coupled limit).
    """
    poses, single = _as_poses(target)
    n = len(poses)
    for k, v in (("iters", iters), ("batch", batch)):
        if int(v) < 1:
            raise InputError(f"{k}: must be >= 1, got {v}")
    if int(restarts) < 0:
        raise InputError(f"restarts: must be >= 0, got {restarts}")
    q0a = np.broadcast_to(model.mid if q0 is None else np.asarray(q0, dtype=float), (n, model.dof))
    if not np.all(np.isfinite(q0a)):
        raise InputError("q0: must be finite")
    rng = np.random.default_rng(seed)
    succ = np.zeros(n, dtype=bool)
    q = np.empty((n, model.dof))
    res = np.empty(n)
    its = np.zeros(n, dtype=np.int64)
    reason = np.full(n, "", dtype=object)
    for i in range(n):
        succ[i], q[i], res[i], its[i], reason[i] = _solve_one(model, poses[i], q0a[i], frame, rng, int(iters),
                                                              int(restarts), int(batch), float(tol), position_only)
    if not position_only:
        res = _pose_error(model, q, poses, frame)
    out = IKResult(success=succ, q=q, solutions=np.where(succ[:, None, None], q[:, None, :], np.nan), reason=reason,
                   residual=res, iterations=its)
    return out._single() if single else out


class NumericPointIK:
    """The planning IK of an arm problem for a chain without an analytic solver: flange **positions** to
    configurations, the flange orientation held fixed (``rotation``), each point solved by :func:`ik_numeric`
    from the seed ``q_ref`` (deterministic: same point, same configuration). Points given in ``known``
    (e.g. the configurations of a joint-space start and goal) map to their configuration without solving.

    Slow (a Levenberg-Marquardt solve per new point, memoised); for planning in joint space the arm problem
    needs it only for its two end points.

    Parameters
    ----------
    model, frame : the robot and the planning frame
    rotation : (3, 3) flange orientation in ``frame``
    q_ref : (dof,) URDF seed of every solve
    known : ``[(point (3,), q_urdf (dof,)), ...]``
    restarts : random restarts per point beyond the seed
    """

    def __init__(self, model: RobotModel, frame: str | None, rotation: np.ndarray, q_ref: np.ndarray,
                 known: list[tuple[np.ndarray, np.ndarray]] = (), restarts: int = 7) -> None:
        self.model = model
        self.frame = frame
        self.rotation = np.asarray(rotation, dtype=float)
        self.q_ref = np.asarray(q_ref, dtype=float)
        self.restarts = int(restarts)
        self._memo: dict[bytes, tuple[np.ndarray, float]] = {}
        for p, q in known:
            self._memo[np.asarray(p, dtype=float).tobytes()] = (np.asarray(q, dtype=float), 0.0)

    def solve_urdf(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(n, 3)`` -> URDF ``q (n, dof)`` and infeasibility ``(n,)`` (0 = solved within the limits, else the
        residual of the best attempt, m + rad, and at least 1e-9)."""
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        qu = np.empty((len(p), self.model.dof))
        inf = np.empty(len(p))
        for i, x in enumerate(p):
            key = x.tobytes()
            if key not in self._memo:
                pose = np.eye(4)
                pose[:3, :3] = self.rotation
                pose[:3, 3] = x
                r = ik_numeric(self.model, pose, self.model.from_urdf(self.q_ref), self.frame,
                               restarts=self.restarts)
                self._memo[key] = (self.model.to_urdf(np.asarray(r.q, dtype=float)),
                                   0.0 if r.success else max(float(r.residual), 1e-9))
            qu[i], inf[i] = self._memo[key]
        return qu, inf
