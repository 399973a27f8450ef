"""Inverse kinematics of the 6R spherical-wrist arm: analytic (all branches), position-only, numeric.

* :func:`ik` -- full flange pose -> all (up to 8) analytic branches: shoulder front/back x elbow
  up/down x wrist no-flip/flip. For joints whose range exceeds 2 pi (J1 +-185 deg, J4 and J6
  +-360 deg) each branch is shifted by the multiple of 2 pi that lies within the limits and is
  nearest the reference configuration (nearest 0 without one); the other turns are not listed.
  The chosen solution follows paper sec. 4.5.1 (see :func:`select_branch`).
* :func:`ik_position` -- flange position only: a deterministic, continuous orientation family
  (J4 = J6 = 0, approach direction in the arm's vertical plane, pitch as close to "pointing
  down" as the limits allow with a margin; see the function).
* :func:`ik_dls` -- damped least squares, projected onto the joint limits; the fallback for
  targets without an exact solution (best effort, ``success=False``).
* :class:`ApproachIK` -- flange position + approach direction (pitch, yaw), closed form: the IK the
  arm problem plans with (``orientation="fixed"``); :func:`ik_position` with ``approach=`` calls it.
* :class:`SearchIK` -- collision-aware search over 73 approaches (``orientation="search"``).

Every position family shares one parameter struct (:class:`IKParams`, built by :func:`ik_params`)
and the same compiled pieces (:func:`_elbow`, :func:`_limit_excess`).

The analytic solver needs the chain structure of the bundled models (J1 about +-z, J2 and J3
about +-y, J4 about +-x, J5 about +-y, J6 about +-x, zero rpy in every joint origin, J5 on the
J4 axis, J6 at the wrist centre); any lengths and lateral offset are allowed.
Joint values are FANUC convention, radians; poses are in the planning frame (``fanuc_world``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba as nb
import numpy as np

from ..errors import InputError, RobotModelError
from ..geometry.bvh import nearest_point
from .collision import ArmCollision, CapsuleArrays, ObstacleArrays, config_clearance_below, config_clearances
from .kinematics import ChainArrays, fk, jacobian
from .model import RobotModel

TWO_PI = 2.0 * math.pi
SINGULAR_SIGMA = 1e-3  #: sigma_min below which a chosen solution is flagged "singular"
W_LIMITS = 0.1  #: weight of phi_limits against the joint distance (rad) in branch selection
W_SINGULAR = 0.1  #: weight of phi_singularity
EPS_SINGULAR = 1e-2  #: epsilon of phi_singularity = eps / (sigma_min + eps)


@dataclass(frozen=True)
class IKResult:
    """Outcome of an IK call; never raises for unreachable targets.

    For ``n`` targets the fields are arrays over targets; for a single target (``(4, 4)`` pose or
    ``(3,)`` position) they are scalars / one row.

    Attributes
    ----------
    success : (n,) bool
    q : (n, 6) chosen configuration, FANUC convention (best effort when not ``success``)
    solutions : (n, 8, 6) every valid branch (within limits, FK matches), NaN rows elsewhere;
        for a single target only the valid rows, ``(k, 6)``
    reason : (n,) str: ``""``, ``"out of reach"``, ``"joint limit"``; ``"singular"`` marks a
        successful solution with ``sigma_min < 1e-3`` (it is still returned)
    residual : (n,) flange error of ``q``: position error (m) + rotation angle (rad) for :func:`ik`,
        position error (m) for :func:`ik_position`
    iterations : (n,) int, iterations spent by a numeric solver (0 for the analytic ones)
    """

    success: np.ndarray
    q: np.ndarray
    solutions: np.ndarray
    reason: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray | int = 0

    def __bool__(self) -> bool:
        return bool(np.all(self.success))

    def _single(self) -> "IKResult":
        s = self.solutions[0]
        it = np.broadcast_to(np.asarray(self.iterations), np.shape(self.success))
        return IKResult(bool(self.success[0]), self.q[0], s[~np.isnan(s[:, 0])], str(self.reason[0]),
                        float(self.residual[0]), int(it[0]))


# ----------------------------------------------------------------------------------------------
# geometry of the chain


@dataclass(frozen=True)
class _Geometry:
    signs: np.ndarray       # (6,) axis sign per joint: q_urdf_j = signs_j * t_j (t about +z,+y,+y,+x,+y,+x)
    pre: np.ndarray         # (4, 4) planning frame -> J1 frame at q = 0 (inverse), applied to targets
    flange_inv: np.ndarray  # (4, 4) inverse of the flange transform
    a1: float               # J2 axis offset along x of the J1 frame
    c1: float               # J2 axis height in the J1 frame
    b: float                # lateral offset (y) of the arm plane
    l2: float               # upper arm length
    al0: float              # upper arm angle in the x-z plane at q = 0
    l3: float               # forearm length (J3 axis -> wrist centre)
    be0: float              # forearm angle at q = 0
    c4: float               # wrist centre -> flange along the flange x axis (ik_position only)
    flange_is_x: bool


_AXES = ((2,), (1,), (1,), (0,), (1,), (0,))


def _geometry(model: RobotModel, frame: str | None) -> _Geometry:
    c = model.chain
    signs = np.zeros(6)
    for j, (k,) in enumerate(_AXES):
        a = c.axes[j]
        if abs(abs(a[k]) - 1.0) > 1e-12:
            raise RobotModelError(f"robot.joints[{j}].axis: the analytic IK needs axes +-z, +-y, +-y, +-x, +-y, +-x, "
                                  f"got {a.tolist()}")
        signs[j] = np.sign(a[k])
        if not np.allclose(c.origins[j][:3, :3], np.eye(3), atol=1e-12):
            raise RobotModelError(f"robot.joints[{j}].origin.rpy: the analytic IK needs zero rpy")
    t = [c.origins[j][:3, 3] for j in range(6)]
    if abs(t[4][1]) > 1e-12 or abs(t[4][2]) > 1e-12 or np.linalg.norm(t[5]) > 1e-12:
        raise RobotModelError("robot.joints[4..5].origin: the analytic IK needs a spherical wrist "
                              "(J5 on the J4 axis, J6 at the wrist centre)")
    pre = np.linalg.inv(model.frame(frame) @ c.origins[0])
    fl = c.flange
    flange_is_x = bool(np.allclose(fl[:3, :3], np.eye(3), atol=1e-12) and abs(fl[1, 3]) < 1e-12
                       and abs(fl[2, 3]) < 1e-12)
    return _Geometry(signs=signs, pre=pre, flange_inv=np.linalg.inv(fl), a1=float(t[1][0]), c1=float(t[1][2]),
                     b=float(t[1][1] + t[2][1] + t[3][1]), l2=float(math.hypot(t[2][0], t[2][2])),
                     al0=float(math.atan2(t[2][2], t[2][0])), l3=float(math.hypot(t[3][0] + t[4][0], t[3][2])),
                     be0=float(math.atan2(t[3][2], t[3][0] + t[4][0])), c4=float(fl[0, 3]), flange_is_x=flange_is_x)


class IKParams(NamedTuple):
    """Everything the compiled position-IK kernels need, built once per model and frame (:func:`ik_params`).

    A NamedTuple of floats and arrays, so numba takes it as one argument and the kernels read named
    fields instead of positions in a parameter vector. Lengths in metres, angles in radians.
    """

    a1: float             #: J2 axis offset along x of the J1 frame
    c1: float             #: J2 axis height in the J1 frame
    b: float              #: lateral offset (y) of the arm plane
    l2: float             #: upper arm length
    al0: float            #: upper arm angle in the x-z plane at q = 0
    l3: float             #: forearm length (J3 axis -> wrist centre)
    be0: float            #: forearm angle at q = 0
    c4: float             #: wrist centre -> flange along the flange x axis
    gsign: float          #: elbow branch of the zero pose (sign of the bend gamma = beta - alpha)
    flange_ball: float    #: radius of the ball around the flange origin inside the J6_link capsules
    offset: np.ndarray    #: (3,) planning frame -> J1 frame translation (frames aligned)
    rot: np.ndarray       #: (3, 3) planning frame -> J1 frame rotation
    signs: np.ndarray     #: (6,) axis sign per joint (URDF value = sign * angle about +z, +y, +y, +x, +y, +x)
    lower: np.ndarray     #: (6,) FANUC joint limits
    upper: np.ndarray     #: (6,)
    coupled_lower: float  #: J2 + J3 (FANUC) limits
    coupled_upper: float


def _flange_ball(model: RobotModel) -> float:
    """Radius of the ball around the flange origin that the flange-link (J6_link) capsules contain."""
    caps = model.capsules
    fo = model.chain.flange[:3, 3]
    rf = 0.0
    for c in np.flatnonzero(caps.link == 5):
        d = caps.p1[c] - caps.p0[c]
        tt = 0.0 if d @ d == 0 else float(np.clip((fo - caps.p0[c]) @ d / (d @ d), 0, 1))
        rf = max(rf, caps.radius[c] - float(np.linalg.norm(caps.p0[c] + tt * d - fo)))
    return rf


def ik_params(model: RobotModel, frame: str | None = None) -> IKParams:
    """The :class:`IKParams` of a model in a planning frame (checks the structure the kernels assume)."""
    g = _geometry(model, frame)
    if model.coupled.shape[0] == 0:  # no coupled limit: an interval that never binds
        clo, chi = -1e300, 1e300
    elif model.coupled.shape[0] == 1 and np.allclose(model.coupled[0], [0, 1, 1, 0, 0, 0]):
        clo, chi = float(model.coupled_lower[0]), float(model.coupled_upper[0])
    else:
        raise RobotModelError("robot.coupled_limits: position IK supports one coupled limit, J2+J3, or none")
    return IKParams(a1=g.a1, c1=g.c1, b=g.b, l2=g.l2, al0=g.al0, l3=g.l3, be0=g.be0, c4=g.c4,
                    gsign=1.0 if math.sin(g.be0 - g.al0) >= 0 else -1.0, flange_ball=_flange_ball(model),
                    offset=np.ascontiguousarray(g.pre[:3, 3]), rot=np.ascontiguousarray(g.pre[:3, :3]),
                    signs=np.ascontiguousarray(g.signs), lower=np.ascontiguousarray(model.lower, dtype=float),
                    upper=np.ascontiguousarray(model.upper, dtype=float),
                    coupled_lower=clo, coupled_upper=chi)


def _ry(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rz(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _wrap_near(q: np.ndarray, ref: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Shift each joint by multiples of 2 pi to the value within [lo, hi] nearest ``ref`` (if any)."""
    k0 = np.round((ref - q) / TWO_PI)
    best = q + k0 * TWO_PI
    bestd = np.where((best >= lo - 1e-12) & (best <= hi + 1e-12), np.abs(best - ref), np.inf)
    for dk in (-1.0, 1.0, -2.0, 2.0):
        cand = q + (k0 + dk) * TWO_PI
        d = np.where((cand >= lo - 1e-12) & (cand <= hi + 1e-12), np.abs(cand - ref), np.inf)
        better = d < bestd
        best = np.where(better, cand, best)
        bestd = np.where(better, d, bestd)
    # keep the plain value when no shift lands inside (the branch is then rejected by the limits)
    return np.where(np.isfinite(bestd), best, q)


def _as_poses(target: np.ndarray) -> tuple[np.ndarray, bool]:
    t = np.asarray(target, dtype=float)
    single = t.ndim == 2
    t = t[None] if single else t
    if t.ndim != 3 or t.shape[1:] != (4, 4):
        raise InputError(f"target: must have shape (n, 4, 4) or (4, 4), got {np.shape(target)}")
    if not np.all(np.isfinite(t)):
        raise InputError("target: must be finite (got NaN or inf)")
    return t, single


def _analytic(model: RobotModel, poses: np.ndarray, ref: np.ndarray, frame: str | None
              ) -> tuple[np.ndarray, np.ndarray]:
    """All 8 branches ``(n, 8, 6)`` (FANUC) and a reachability mask ``(n, 8)``."""
    g = _geometry(model, frame)
    w = g.pre @ poses @ g.flange_inv  # J6 frame in the J1-at-zero frame
    wc = w[:, :3, 3]
    r06 = w[:, :3, :3]
    n = len(poses)
    x, y = wc[:, 0], wc[:, 1]
    r2 = x * x + y * y
    lat_ok = r2 >= g.b * g.b - 1e-15
    xx = np.sqrt(np.maximum(r2 - g.b * g.b, 0.0))
    sols = np.zeros((n, 8, 6))
    reach = np.zeros((n, 8), dtype=bool)
    i = 0
    for shoulder in (1.0, -1.0):
        bx = shoulder * xx
        t1 = np.arctan2(y, x) - np.arctan2(g.b, bx)
        u = bx - g.a1
        wv = wc[:, 2] - g.c1
        k = (u * u + wv * wv - g.l2 ** 2 - g.l3 ** 2) / (2.0 * g.l2 * g.l3)
        ok_k = (np.abs(k) <= 1.0 + 1e-12) & lat_ok
        kc = np.clip(k, -1.0, 1.0)
        for elbow in (1.0, -1.0):
            gam = elbow * np.arccos(kc)
            al = np.arctan2(wv, u) - np.arctan2(g.l3 * np.sin(gam), g.l2 + g.l3 * np.cos(gam))
            t2 = g.al0 - al
            t3 = (g.be0 - (al + gam)) - t2
            r03 = _rz(t1) @ _ry(t2 + t3)
            rw = np.swapaxes(r03, 1, 2) @ r06  # = Rx(t4) Ry(t5) Rx(t6)
            s5 = np.hypot(rw[:, 0, 1], rw[:, 0, 2])
            sing = s5 < 1e-10
            for flip in (1.0, -1.0):
                t5 = np.arctan2(flip * s5, rw[:, 0, 0])
                t4 = np.arctan2(flip * rw[:, 1, 0], -flip * rw[:, 2, 0])
                t6 = np.arctan2(flip * rw[:, 0, 1], flip * rw[:, 0, 2])
                # wrist singular (t5 = 0 or pi): only t4 +- t6 is defined; keep t4 at the reference
                t4r = g.signs[3] * ref[:, 3]
                s46 = np.arctan2(rw[:, 2, 1], rw[:, 1, 1])
                cos5 = rw[:, 0, 0]
                t4 = np.where(sing, t4r, t4)
                t6 = np.where(sing, np.where(cos5 > 0, s46 - t4r, t4r - np.arctan2(-rw[:, 2, 1], -rw[:, 1, 1])), t6)
                tu = np.stack([t1, t2, t3, t4, t5, t6], -1) * g.signs  # URDF joint values
                sols[:, i] = model.from_urdf(tu)
                reach[:, i] = ok_k
                i += 1
    wrap = (model.upper - model.lower) > TWO_PI - 1e-9
    for j in np.flatnonzero(wrap):
        sols[:, :, j] = _wrap_near(sols[:, :, j], ref[:, None, j], model.lower[j], model.upper[j])
    return sols, reach


def _pose_error(model: RobotModel, q: np.ndarray, poses: np.ndarray, frame: str | None) -> np.ndarray:
    t = fk(model, q, frame)[:, model.dof]
    dp = np.linalg.norm(t[:, :3, 3] - poses[:, :3, 3], axis=-1)
    # rotation angle from the chordal distance: ||Ra - Rb||_F = 2 sqrt(2) sin(angle / 2), precise near 0
    ch = np.linalg.norm(t[:, :3, :3] - poses[:, :3, :3], axis=(1, 2))
    ang = 2.0 * np.arcsin(np.clip(ch / (2.0 * math.sqrt(2.0)), 0.0, 1.0))
    return dp + ang


def phi_singularity(model: RobotModel, q: np.ndarray, eps: float = EPS_SINGULAR) -> np.ndarray:
    """Paper sec. 4.5.1: ``eps / (sigma_min(J) + eps)`` for configurations ``(n, 6)``."""
    q = np.atleast_2d(q)
    s = np.linalg.svd(jacobian(model, q), compute_uv=False)[:, -1]
    return eps / (s + eps)


def select_branch(model: RobotModel, cands: np.ndarray, valid: np.ndarray, ref: np.ndarray | None
                  ) -> np.ndarray:
    """Index of the chosen branch per target (paper sec. 4.5.1), ``(n, B, 6), (n, B) -> (n,)``.

    Cost = ``|q - q_ref|`` (Euclidean, rad; only with a reference) + ``W_LIMITS * phi_limits`` +
    ``W_SINGULAR * phi_singularity``. Distinct branches are usually > 1 rad apart, so continuity
    decides and the two penalties break near-ties, the paper's order of priority.
    """
    n, nb_, _ = cands.shape
    flat = np.where(valid[..., None], cands, 0.0).reshape(-1, 6)
    cost = W_LIMITS * model.phi_limits(flat) + W_SINGULAR * phi_singularity(model, flat)
    cost = cost.reshape(n, nb_)
    if ref is not None:
        cost = cost + np.linalg.norm(cands - ref[:, None, :], axis=-1)
    cost = np.where(valid, cost, np.inf)
    return np.argmin(cost, axis=1)


def ik(model: RobotModel, target: np.ndarray, q_ref: np.ndarray | None = None, frame: str | None = None,
       fanuc: bool = False, tol: float = 1e-9) -> IKResult:
    """Analytic IK of full flange poses, all branches, with paper sec. 4.5.1 branch selection.

    Parameters
    ----------
    target : (n, 4, 4) or (4, 4) flange poses in ``frame`` (URDF ``flange``; with ``fanuc=True``
        the FANUC flange frame, z out of the faceplate)
    q_ref : (n, 6) or (6,) previous configuration (FANUC); selects the nearest branch and the
        2 pi turns of J1/J4/J6. ``None``: no continuity term, turns nearest 0.
    tol : pose error (m + rad) above which a branch is rejected
    """
    poses, single = _as_poses(target)
    if fanuc:
        poses = poses @ np.linalg.inv(model.fanuc_flange)
    n = len(poses)
    ref = None if q_ref is None else np.broadcast_to(np.asarray(q_ref, dtype=float), (n, 6)).copy()
    sols, reach = _analytic(model, poses, np.zeros((n, 6)) if ref is None else ref, frame)
    flat = sols.reshape(-1, 6)
    inlim = model.within_limits(flat).reshape(n, 8)
    err = _pose_error(model, flat, np.repeat(poses, 8, axis=0), frame).reshape(n, 8)
    valid = reach & inlim & (err <= tol)
    has = valid.any(axis=1)
    idx = select_branch(model, sols, valid, ref)
    q = sols[np.arange(n), idx]
    reason = np.full(n, "", dtype=object)
    reason[~reach.any(axis=1)] = "out of reach"
    reason[reach.any(axis=1) & ~has] = "joint limit"
    if (~has).any():
        # best effort (success stays False): numeric DLS from the reference / mid-range
        bad = np.flatnonzero(~has)
        q0 = np.broadcast_to(model.mid, (len(bad), 6)) if ref is None else ref[bad]
        q[bad] = ik_dls(model, poses[bad], q0, frame=frame).q
    if has.any():
        good = np.flatnonzero(has)
        sm = np.linalg.svd(jacobian(model, q[good]), compute_uv=False)[:, -1]
        reason[good[sm < SINGULAR_SIGMA]] = "singular"
    res = _pose_error(model, q, poses, frame)
    out = IKResult(success=has, q=q, solutions=np.where(valid[..., None], sols, np.nan), reason=reason,
                   residual=res)
    return out._single() if single else out


def ik_dls(model: RobotModel, target: np.ndarray, q0: np.ndarray, frame: str | None = None, iters: int = 200,
           damping: float = 1e-2, tol: float = 1e-10) -> IKResult:
    """Numeric IK by damped least squares, projected onto the joint limits (batched).

    Minimises position error (m) + rotation error (rad) of the flange from ``q0 (n, 6)``; always
    stays within the box limits (clipping after each step). ``success`` when the error is
    ``<= 1e-6`` and all limits hold. Slow compared to :func:`ik`; for fallbacks only.
    """
    poses, single = _as_poses(target)
    n = len(poses)
    q = np.clip(np.broadcast_to(np.asarray(q0, dtype=float), (n, 6)).copy(), model.lower, model.upper)
    lam2 = damping ** 2
    for _ in range(iters):
        t = fk(model, q, frame)[:, 6]
        dp = poses[:, :3, 3] - t[:, :3, 3]
        rr = poses[:, :3, :3] @ np.swapaxes(t[:, :3, :3], 1, 2)
        # rotation error as a vector (small-angle log map, robust enough for DLS steps)
        dw = 0.5 * np.stack([rr[:, 2, 1] - rr[:, 1, 2], rr[:, 0, 2] - rr[:, 2, 0], rr[:, 1, 0] - rr[:, 0, 1]], -1)
        e = np.concatenate([dp, dw], -1)
        if np.all(np.linalg.norm(e, axis=1) < tol):
            break
        jac = jacobian(model, q, frame)
        jt = np.swapaxes(jac, 1, 2)
        dq = jt @ np.linalg.solve(jac @ jt + lam2 * np.eye(6), e[..., None])
        q = np.clip(q + dq[..., 0], model.lower, model.upper)
    res = _pose_error(model, q, poses, frame)
    ok = (res <= 1e-6) & model.within_limits(q)
    reason = np.where(ok, "", "out of reach").astype(object)
    out = IKResult(success=ok, q=q, solutions=np.where(ok[:, None, None], q[:, None, :], np.nan), reason=reason,
                   residual=res)
    return out._single() if single else out


# ----------------------------------------------------------------------------------------------
# position-only IK: the compiled kernels shared by every position family


@nb.njit(cache=True)
def _limit_excess(t: np.ndarray, prm: IKParams, margin: float, qf: np.ndarray, qu: np.ndarray) -> float:
    """Axis angles ``t`` (``t[6]`` = elbow bend) -> URDF ``qu`` and FANUC ``qf``; returns the limit excess (rad)
    with ``margin`` (box limits, J2+J3, and with a margin the elbow kept off the stretched/folded singularity)."""
    for j in range(6):
        qu[j] = t[j] * prm.signs[j]
    for j in range(6):
        qf[j] = qu[j]
    qf[2] = qu[2] - qu[1]
    v = 0.0
    for j in range(6):
        v += max(0.0, prm.lower[j] + margin - qf[j]) + max(0.0, qf[j] - prm.upper[j] + margin)
    c = qf[1] + qf[2]
    v += max(0.0, prm.coupled_lower + margin - c) + max(0.0, c - prm.coupled_upper + margin)
    if margin > 0.0:
        ag = abs(t[6])
        v += max(0.0, margin - ag) + max(0.0, ag - (math.pi - margin))
    return v


@nb.njit(cache=True)
def _elbow(u: float, w: float, prm: IKParams, out: np.ndarray) -> float:
    """Shoulder-elbow solution for the wrist centre at ``(u, w)`` in the arm plane (J2 axis origin):
    ``out[1:3]`` and the bend ``out[6]``; returns the reach excess (m)."""
    d = math.sqrt(u * u + w * w)
    excess = 0.0
    if d > prm.l2 + prm.l3:
        excess = d - (prm.l2 + prm.l3)
    elif d < abs(prm.l2 - prm.l3):
        excess = abs(prm.l2 - prm.l3) - d
    k = min(1.0, max(-1.0, (d * d - prm.l2 * prm.l2 - prm.l3 * prm.l3) / (2.0 * prm.l2 * prm.l3)))
    gam = prm.gsign * math.acos(k)
    al = math.atan2(w, u) - math.atan2(prm.l3 * math.sin(gam), prm.l2 + prm.l3 * math.cos(gam))
    out[1] = prm.al0 - al
    out[2] = (prm.be0 - (al + gam)) - out[1]
    out[6] = gam
    return excess


@nb.njit(cache=True)
def _planar(px: float, py: float, pz: float, th: float, prm: IKParams, out: np.ndarray) -> float:
    """Axis angles (``out[:6]``) and elbow bend (``out[6]``) for a flange position (J1-at-zero frame) and
    pitch ``th`` of an approach in the arm plane (J4 = J6 = 0); returns the reach excess (m)."""
    b = prm.b
    r2 = px * px + py * py
    xp = math.sqrt(max(r2 - b * b, 0.0))
    out[0] = math.atan2(py, px) - math.atan2(b, xp)
    excess = _elbow(xp - prm.c4 * math.cos(th) - prm.a1, pz - prm.c4 * math.sin(th) - prm.c1, prm, out)
    # approach = Rz(t1) Ry(t2 + t3 + t5) e_x has pitch -(t2 + t3 + t5)
    out[3] = 0.0
    out[4] = -th - out[1] - out[2]
    out[5] = 0.0
    return excess


@nb.njit(cache=True)
def _approach_q(px: float, py: float, pz: float, th: float, yaw: float, prm: IKParams, out: np.ndarray) -> float:
    """Axis angles (``out[:6]``, J6 = 0) and elbow bend (``out[6]``) for a flange position (J1-at-zero frame)
    and an approach direction given by pitch ``th`` and yaw off the radial plane; returns the reach excess
    (m, 0 when the wrist centre is reachable). The wrist is kept unflipped (|t4| <= pi/2)."""
    b = prm.b
    c4 = prm.c4
    az = math.atan2(py, px)
    ca, sa = math.cos(az + yaw), math.sin(az + yaw)
    ax, ay, azz = math.cos(th) * ca, math.cos(th) * sa, math.sin(th)
    wx, wy, wz = px - c4 * ax, py - c4 * ay, pz - c4 * azz
    r2 = wx * wx + wy * wy
    xp = math.sqrt(max(r2 - b * b, 0.0))
    t1 = math.atan2(wy, wx) - math.atan2(b, xp)
    out[0] = t1
    excess = _elbow(xp - prm.a1, wz - prm.c1, prm, out)
    if r2 < b * b:
        excess += b - math.sqrt(r2)
    # approach in the J4 frame: R03^T a with R03 = Rz(t1) Ry(t2 + t3)
    c1_, s1_ = math.cos(t1), math.sin(t1)
    bx = c1_ * ax + s1_ * ay
    by = -s1_ * ax + c1_ * ay
    phi = out[1] + out[2]
    cp, sp = math.cos(phi), math.sin(phi)
    ex = cp * bx - sp * azz
    ey = by
    ez = sp * bx + cp * azz
    # Rx(t4) Ry(t5) e_x = (cos t5, sin t4 sin t5, -cos t4 sin t5); keep the unflipped wrist |t4| <= pi/2
    t5 = math.acos(min(1.0, max(-1.0, ex)))
    t4 = 0.0
    if math.sqrt(ey * ey + ez * ez) > 1e-12:
        t4 = math.atan2(ey, -ez)
        if t4 > 0.5 * math.pi or t4 < -0.5 * math.pi:
            t4 = math.atan2(-ey, ez)
            t5 = -t5
    out[3] = t4
    out[4] = t5
    out[5] = 0.0
    return excess


@nb.njit(cache=True)
def _pitch_infeas(px: float, py: float, pz: float, th: float, prm: IKParams, margin: float, t: np.ndarray,
                  qf: np.ndarray, qu: np.ndarray) -> float:
    """Infeasibility (m + rad) of pitch ``th`` in the arm-plane family: reach + limit excess; 0 = feasible."""
    return _planar(px, py, pz, th, prm, t) + _limit_excess(t, prm, margin, qf, qu)


@nb.njit(cache=True)
def _ik_pos_kernel(pts: np.ndarray, prm: IKParams, pref: float, th_lo: float, th_hi: float, step: float,
                   margin: float, q_out: np.ndarray, viol_out: np.ndarray, pitch_out: np.ndarray) -> None:
    n = pts.shape[0]
    ng = int(math.ceil((th_hi - th_lo) / step)) + 1
    tq = np.empty(7)
    qf = np.empty(6)
    qu = np.empty(6)
    for i in range(n):
        px, py, pz = pts[i, 0], pts[i, 1], pts[i, 2]
        chosen = np.nan
        for m in (margin, 0.0):
            if _pitch_infeas(px, py, pz, pref, prm, m, tq, qf, qu) == 0.0:
                chosen = pref
                break
            # grid point nearest the preferred pitch that is feasible, then bisect towards pref
            best = -1.0
            bestd = 1e300
            for g in range(ng):
                th = min(th_lo + g * step, th_hi)
                dd = abs(th - pref)
                if dd < bestd and _pitch_infeas(px, py, pz, th, prm, m, tq, qf, qu) == 0.0:
                    bestd = dd
                    best = th
            if bestd < 1e300:
                a = best
                bnd = pref if abs(best - pref) <= step else (best - step if pref < best else best + step)
                for _ in range(40):
                    mid = 0.5 * (a + bnd)
                    if _pitch_infeas(px, py, pz, mid, prm, m, tq, qf, qu) == 0.0:
                        a = mid
                    else:
                        bnd = mid
                chosen = a
                break
        if chosen == chosen:  # not NaN
            viol_out[i] = 0.0
        else:
            # unreachable: least infeasible pitch on the grid (graded violation for the planners)
            bv = 1e300
            for g in range(ng):
                th = min(th_lo + g * step, th_hi)
                v = _pitch_infeas(px, py, pz, th, prm, 0.0, tq, qf, qu)
                if v < bv:
                    bv = v
                    chosen = th
            viol_out[i] = bv
        _planar(px, py, pz, chosen, prm, tq)
        for j in range(6):
            q_out[i, j] = tq[j] * prm.signs[j]
        pitch_out[i] = chosen


@nb.njit(cache=True)
def _approach_ik_kernel(pts: np.ndarray, loc: np.ndarray, s: np.ndarray, g: np.ndarray, os_: np.ndarray,
                        og: np.ndarray, prm: IKParams, lmargin: float, qu_out: np.ndarray,
                        infeas_out: np.ndarray) -> None:
    """Closed-form IK of points (``pts`` planning frame, ``loc`` J1 frame) with the approach blended between
    ``os_`` at ``s`` and ``og`` at ``g`` (:class:`ApproachIK`). ``qu_out`` URDF values; ``infeas_out`` reach
    excess (m) + limit excess (rad) with ``lmargin``."""
    t = np.empty(7)
    qf = np.empty(6)
    qu = np.empty(6)
    for i in range(pts.shape[0]):
        ds = math.sqrt((pts[i, 0] - s[0]) ** 2 + (pts[i, 1] - s[1]) ** 2 + (pts[i, 2] - s[2]) ** 2)
        dg = math.sqrt((pts[i, 0] - g[0]) ** 2 + (pts[i, 1] - g[1]) ** 2 + (pts[i, 2] - g[2]) ** 2)
        w = ds / (ds + dg) if ds + dg > 0.0 else 0.0
        th = (1.0 - w) * os_[0] + w * og[0]
        yaw = (1.0 - w) * os_[1] + w * og[1]
        ex = _approach_q(loc[i, 0], loc[i, 1], loc[i, 2], th, yaw, prm, t)
        v = _limit_excess(t, prm, lmargin, qf, qu)
        for j in range(6):
            qu_out[i, j] = qu[j]
        infeas_out[i] = ex + v


@nb.njit(cache=True)
def _approach_points_kernel(loc: np.ndarray, approaches: np.ndarray, prm: IKParams, lmargin: float,
                            qu_out: np.ndarray, infeas_out: np.ndarray) -> None:
    """:func:`_approach_ik_kernel` with one ``(pitch, yaw)`` per point (``approaches (n, 2)``), no blend."""
    t = np.empty(7)
    qf = np.empty(6)
    qu = np.empty(6)
    for i in range(loc.shape[0]):
        ex = _approach_q(loc[i, 0], loc[i, 1], loc[i, 2], approaches[i, 0], approaches[i, 1], prm, t)
        v = _limit_excess(t, prm, lmargin, qf, qu)
        for j in range(6):
            qu_out[i, j] = qu[j]
        infeas_out[i] = ex + v


# ----------------------------------------------------------------------------------------------
# the position families


class PositionIK:
    """Position-only IK with a fixed orientation family, prepared once per model and frame.

    Family (deterministic and continuous in the position, no history):

    * J4 = J6 = 0: the approach direction (flange x axis) lies in the arm's vertical plane through
      J1; the shoulder is in front (J1 towards the point, cut at the back, +-180 deg) and the
      elbow up (the bundled models' zero-pose branch). The roll about the approach is not chosen.
    * The pitch of the approach (angle above the horizontal) is ``preferred_pitch`` (default
      -90 deg, tool pointing down) when that is reachable with every joint at least
      ``limit_margin`` (default 5 deg) inside its limits; otherwise the pitch in
      ``[-90, +90] deg`` nearest to it that is (found on a 5 deg grid, refined by bisection to
      ~1e-12 rad), so the pitch moves continuously as the boundary of the feasible set moves.
      Without any pitch feasible with the margin, the same search without the margin; without
      any feasible pitch the point is unreachable (``violation`` > 0: reach excess in m plus
      limit excess in rad, the least over the grid).

    The pitch can jump only where the feasible set of pitches splits or the margin fallback
    switches; the arm problem checks every joint motion, so such a jump costs clearance checks,
    not safety.
    """

    def __init__(self, model: RobotModel, frame: str | None = None, preferred_pitch: float = -math.pi / 2,
                 limit_margin: float = math.radians(5.0), pitch_range: tuple[float, float] = (-math.pi / 2, math.pi / 2),
                 grid_step: float = math.radians(5.0)) -> None:
        g = _geometry(model, frame)
        if not g.flange_is_x:
            raise RobotModelError("robot.flange.origin: position IK needs the flange along the J6 axis (x), zero rpy")
        self.model = model
        self.frame = frame
        self.params = ik_params(model, frame)
        self.preferred_pitch = float(preferred_pitch)
        self.limit_margin = float(limit_margin)
        self.pitch_range = (float(pitch_range[0]), float(pitch_range[1]))
        self.grid_step = float(grid_step)

    def solve(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(n, 3)`` positions -> ``q (n, 6)`` FANUC, ``violation (n,)`` (0 = reachable), ``pitch (n,)``."""
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        loc = p @ self.params.rot.T + self.params.offset
        n = len(p)
        qu = np.empty((n, 6))
        viol = np.empty(n)
        pitch = np.empty(n)
        _ik_pos_kernel(np.ascontiguousarray(loc), self.params, self.preferred_pitch, self.pitch_range[0],
                       self.pitch_range[1], self.grid_step, self.limit_margin, qu, viol, pitch)
        return self.model.from_urdf(qu), viol, pitch


def _aligned_params(model: RobotModel, frame: str | None, who: str) -> IKParams:
    g = _geometry(model, frame)
    if not g.flange_is_x or abs(g.pre[0, 1]) + abs(g.pre[1, 0]) > 1e-12:
        raise InputError(f"{who} needs the flange along J6 and a planning frame aligned with base_link")
    return ik_params(model, frame)


class ApproachIK:
    """The planning IK of :class:`~armplan.problems.arm.ArmProblem` (``orientation="fixed"``): closed form.

    A flange position and an approach direction (flange x axis) given by a pitch (angle above the
    horizontal) and a yaw (angle out of the arm's vertical plane through J1) fix the configuration:
    J6 = 0, shoulder in front, elbow up, wrist not flipped. With ``approach_start != approach_goal`` a
    point ``p`` uses the blend ``(1 - w) o_start + w o_goal``, ``w = |p - s| / (|p - s| + |p - g|)``
    (continuous in ``p``). Deterministic and continuous; one compiled call for any number of points.

    Parameters
    ----------
    model, frame : the robot and the planning frame (aligned with ``base_link``)
    start, goal : (3,) the end points of the blend (planning frame, m)
    approach_start, approach_goal : (pitch, yaw) in rad at ``start`` and at ``goal``
    """

    def __init__(self, model: RobotModel, frame: str | None, start: np.ndarray, goal: np.ndarray,
                 approach_start: Any, approach_goal: Any) -> None:
        self.model = model
        self.frame = frame
        self.params = _aligned_params(model, frame, "the arm IK")
        self.start = np.ascontiguousarray(start, dtype=float)
        self.goal = np.ascontiguousarray(goal, dtype=float)
        self.approach_start = np.array(approach_start, dtype=float)
        self.approach_goal = np.array(approach_goal, dtype=float)

    def solve_urdf(self, p: np.ndarray, approaches: np.ndarray | None = None, limit_margin: float = 0.0
                   ) -> tuple[np.ndarray, np.ndarray]:
        """``(n, 3)`` -> URDF ``q (n, 6)`` and infeasibility ``(n,)`` (m + rad, 0 = reachable within the limits
        with ``limit_margin``); ``approaches (n, 2)`` gives each point its own (pitch, yaw) instead of the blend."""
        p = np.ascontiguousarray(p, dtype=float)
        n = len(p)
        loc = np.ascontiguousarray(p + self.params.offset)
        qu = np.empty((n, 6))
        inf = np.empty(n)
        if approaches is None:
            _approach_ik_kernel(p, loc, self.start, self.goal, self.approach_start, self.approach_goal, self.params,
                                limit_margin, qu, inf)
        else:  # explicit approach per point, one compiled call
            a = np.ascontiguousarray(np.broadcast_to(np.asarray(approaches, dtype=float), (n, 2)))
            _approach_points_kernel(loc, a, self.params, limit_margin, qu, inf)
        return qu, inf

    def solve(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(n, 3)`` -> FANUC ``q (n, 6)`` and infeasibility ``(n,)`` (0 = reachable within the limits)."""
        qu, inf = self.solve_urdf(np.asarray(p, dtype=float).reshape(-1, 3))
        return self.model.from_urdf(qu), inf


def ik_position(model: RobotModel, p: np.ndarray, frame: str | None = None, approach: Any = None,
                **family: float) -> IKResult:
    """Position-only IK (batched): the planning family when ``approach`` is given, else :class:`PositionIK`.

    Parameters
    ----------
    p : (n, 3) or (3,) flange positions in ``frame``, metres
    approach : ``(pitch, yaw)`` in rad: the closed-form family :class:`ApproachIK` that
        :class:`~armplan.problems.arm.ArmProblem` plans with (``problem.approach`` holds the chosen
        approaches); ``None``: the arm-plane pitch family of :class:`PositionIK`
    family : keyword arguments of :class:`PositionIK` (``preferred_pitch``, ``limit_margin``, ...)
    """
    pa = np.asarray(p, dtype=float)
    single = pa.ndim == 1
    pa = np.atleast_2d(pa)
    if pa.ndim != 2 or pa.shape[1] != 3 or not np.all(np.isfinite(pa)):
        raise InputError(f"p: must be a finite array of shape (n, 3) or (3,), got shape {np.shape(p)}")
    if approach is not None:
        if family:
            raise InputError(f"{next(iter(family))}: not a parameter of the approach family")
        a = np.array(approach, dtype=float).reshape(2)
        q, viol = ApproachIK(model, frame, pa[0], pa[0], a, a).solve(pa)
    else:
        q, viol, _ = PositionIK(model, frame, **family).solve(pa)
    ok = viol == 0.0
    res = np.linalg.norm(fk(model, q, frame)[:, 6, :3, 3] - pa, axis=1)
    reason = np.full(len(pa), "", dtype=object)
    reach_fail = ~ok & (res > 1e-9)
    reason[reach_fail] = "out of reach"
    reason[~ok & ~reach_fail] = "joint limit"
    out = IKResult(success=ok, q=q, solutions=np.where(ok[:, None, None], q[:, None, :], np.nan), reason=reason,
                   residual=res)
    return out._single() if single else out


# ----------------------------------------------------------------------------------------------
# the collision-aware search family (``orientation="search"`` of the arm problem)

LIMIT_MARGIN = math.radians(5.0)  #: joints kept this far inside their limits by the arm IK families
REFINE = 14  #: bisection steps of the pitch (10 deg / 2^14 = 6e-4 deg)


def _candidates() -> np.ndarray:
    """(K, 3) rows (tier, pitch, yaw) of the search family's approaches, in trial order."""
    rows = []
    pref = -math.pi / 2
    t0 = np.radians(np.arange(-90, 91, 10))
    rows += [(0, th, 0.0) for th in sorted(t0, key=lambda t: abs(t - pref))]
    for k, yaw in enumerate((45, -45, 90, -90, 135, -135)):
        ths = np.radians(np.arange(-60, 61, 15))
        rows += [(k + 1, th, math.radians(yaw)) for th in sorted(ths, key=lambda t: abs(t - pref))]
    return np.array(rows, dtype=float)


@nb.njit(cache=True)
def _eval(px: float, py: float, pz: float, th: float, yaw: float, prm: IKParams, lmargin: float, chain: ChainArrays,
          caps: CapsuleArrays, obs: ObstacleArrays, t: np.ndarray, qf: np.ndarray, qu: np.ndarray,
          frames: np.ndarray, w0: np.ndarray, w1: np.ndarray, margin: float) -> tuple[float, float]:
    """(infeasibility (m + rad), clearance (m)); the clearance is computed only when feasible and is
    exact when ``>= margin`` (early exit below it)."""
    ex = _approach_q(px, py, pz, th, yaw, prm, t)
    v = ex + _limit_excess(t, prm, lmargin, qf, qu)
    if v > 0.0:
        return v, -1e300
    return 0.0, config_clearance_below(qu, chain, caps, obs, frames, w0, w1, margin)


@nb.njit(cache=True)
def _search_ik_kernel(pts: np.ndarray, cand: np.ndarray, prm: IKParams, lmargin: float, margin: float,
                      chain: ChainArrays, caps: CapsuleArrays, obs: ObstacleArrays, q_out: np.ndarray,
                      infeas_out: np.ndarray, clear_out: np.ndarray, code_out: np.ndarray) -> None:
    """code: 0 = free, 1 = reachable but the arm collides for every candidate, 2 = unreachable."""
    n = pts.shape[0]
    nk = cand.shape[0]
    nc = caps.link.shape[0]
    off = prm.offset
    t = np.empty(7)
    qf = np.empty(6)
    qu = np.empty(6)
    frames = np.empty((7, 4, 4))
    w0 = np.empty((nc, 3))
    w1 = np.empty((nc, 3))
    cl = np.empty(nc)
    rf = prm.flange_ball
    for i in range(n):
        px, py, pz = pts[i, 0], pts[i, 1], pts[i, 2]
        found = -1
        best_inf = 1e300
        best_inf_k = 0
        best_cl = -1e300
        best_cl_k = -1
        # quick exit: the flange capsule holds a ball of radius rf around the flange point, so a point
        # closer than rf + margin to an obstacle collides in every orientation (obstacles are in the
        # planning frame, the point in the J1 frame: subtract the offset). Not with allowed link-obstacle
        # collisions (obs.skip): the flange link may be allowed to touch that obstacle
        dmin = nearest_point(px - off[0], py - off[1], pz - off[2], obs) if obs.skip.shape[0] == 0 else 1e300
        kstart = 0
        if dmin - rf < margin:
            kstart = nk  # skip the search; fall through to the best-effort branch below
            best_cl_k = 0
        for k in range(kstart, nk):
            v, c = _eval(px, py, pz, cand[k, 1], cand[k, 2], prm, lmargin, chain, caps, obs, t, qf, qu, frames, w0,
                         w1, margin)
            if v == 0.0:
                if c >= margin:
                    found = k
                    break
                if c > best_cl:
                    best_cl = c
                    best_cl_k = k
            elif v < best_inf:
                best_inf = v
                best_inf_k = k
        th_final = 0.0
        yaw_final = 0.0
        if found >= 0:
            th_final = cand[found, 1]
            yaw_final = cand[found, 2]
            # refine towards the tier's previous (preferred-side) grid pitch for continuity
            if found > 0 and cand[found - 1, 0] == cand[found, 0]:
                a = cand[found, 1]
                bnd = cand[found - 1, 1]
                for _ in range(REFINE):
                    mid = 0.5 * (a + bnd)
                    v, c = _eval(px, py, pz, mid, yaw_final, prm, lmargin, chain, caps, obs, t, qf, qu, frames, w0,
                                 w1, margin)
                    if v == 0.0 and c >= margin:
                        a = mid
                    else:
                        bnd = mid
                th_final = a
            code_out[i] = 0
            infeas_out[i] = 0.0
        elif best_cl_k >= 0:
            th_final = cand[best_cl_k, 1]
            yaw_final = cand[best_cl_k, 2]
            code_out[i] = 1
            infeas_out[i] = 0.0
        else:
            th_final = cand[best_inf_k, 1]
            yaw_final = cand[best_inf_k, 2]
            code_out[i] = 2
            # infeasibility without the margin (graded: how far from reachable)
            ex = _approach_q(px, py, pz, th_final, yaw_final, prm, t)
            infeas_out[i] = ex + _limit_excess(t, prm, 0.0, qf, qu)
        _approach_q(px, py, pz, th_final, yaw_final, prm, t)
        _limit_excess(t, prm, 0.0, qf, qu)
        config_clearances(qu, chain, caps, obs, frames, w0, w1, cl)
        c = cl.min()
        for j in range(6):
            q_out[i, j] = qf[j]
        clear_out[i] = c


class SearchIK:
    """Collision-aware position IK (``orientation="search"``): up to 73 approach directions per point.

    For each point the approaches of :func:`_candidates` are tried in order (in-plane pitches nearest
    "tool down" first, then yawed tiers); the first whose whole arm keeps ``collision.margin`` is kept
    and its pitch refined towards the tier's previous grid pitch. Slower and discontinuous compared
    with :class:`ApproachIK` (see docs/robot.md). Uses the prepared arrays of ``collision``.
    """

    def __init__(self, collision: ArmCollision) -> None:
        self.collision = collision
        self.model = collision.model
        self.margin = collision.margin
        self.params = _aligned_params(collision.model, collision.frame, "the arm IK family")
        self.flange_ball = self.params.flange_ball
        self._cand = _candidates()

    def solve(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(n, 3)`` -> ``q (n, 6)`` FANUC, ``code (n,)`` (0 free, 1 collides, 2 unreachable),
        ``infeasibility (n,)`` (m + rad, 0 unless unreachable), ``clearance (n,)`` (m, tight capsules)."""
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        loc = np.ascontiguousarray(p + self.params.offset)
        n = len(p)
        q = np.empty((n, 6))
        inf = np.empty(n)
        clr = np.empty(n)
        code = np.empty(n, dtype=np.int64)
        col = self.collision
        _search_ik_kernel(loc, self._cand, self.params, LIMIT_MARGIN, self.margin, col.chain, col.capsules,
                          col.obstacle_arrays, q, inf, clr, code)
        return q, code, inf, clr
