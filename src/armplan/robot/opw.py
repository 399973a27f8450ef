"""Analytic IK of ortho-parallel-wrist 6R arms (OPW: FANUC, ABB, KUKA, Yaskawa, Staubli), all 8 branches.

Parameters as data (:class:`OPWParameters`): the seven lengths of M. Brandstoetter, A. Angerer,
M. Hofbaur, "An analytical solution of the inverse kinematics problem of industrial serial
manipulators with an ortho-parallel basis and a spherical wrist", Austrian Robotics Workshop 2014,
plus per-joint ``offsets`` and ``signs`` relating the OPW angles to the chain's joint values:
``theta = signs * q_chain - offsets`` and back ``q_chain = (theta + offsets) * signs``.

OPW frames: at ``theta = 0`` the arm stands straight up (J2 at height ``c1`` and ``a1`` out along
x, the upper arm ``c2`` along z, the forearm ``c3`` along z with the lateral ``a2`` along x, the
flange ``c4`` further along z, J1 offset ``b`` along y); link rotations ``Rz(t1) Ry(t2 + t3)`` and the
wrist ``Rz(t4) Ry(t5) Rz(t6)``. :class:`OPWSolver` ties this to a :class:`RobotModel`: the base of
the OPW frame is the model's ``base_link``, and the constant transform from the OPW end frame to
the model's flange is measured at ``q = 0`` and verified on random configurations (parameters that do
not describe the chain raise :class:`RobotModelError`).

Branch slots follow ``py-opw-kinematics`` (checked against it in ``tests/robot/test_opw.py``):
``slot = 4 * wrist_flip + 2 * shoulder + elbow``; elbow 0 takes ``theta3 = +acos(.) - psi3``,
shoulder 1 reaches back over the head, wrist flip 1 has ``theta5 <= 0``. At the wrist singularity
(``sin theta5 ~ 0``) only ``theta4 + theta6`` (or the difference) is defined: ``theta4`` is kept at
the reference configuration.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError, RobotModelError
from .ik import IKResult, _as_poses, _pose_error, _wrap_near, TWO_PI, select_branch
from .kinematics import fk
from .model import RobotModel

WRIST_SINGULAR = 1e-10  #: |sin theta5| below which the wrist is treated as singular


@dataclass(frozen=True)
class OPWParameters:
    """OPW lengths (m), joint ``offsets`` (rad) and ``signs`` (+-1), see the module docstring."""

    a1: float
    a2: float
    b: float
    c1: float
    c2: float
    c3: float
    c4: float
    offsets: tuple[float, ...] = (0.0,) * 6
    signs: tuple[float, ...] = (1.0,) * 6

    @classmethod
    def from_dict(cls, d: Any, where: str = "opw") -> "OPWParameters":
        """From a JSON object ``{a1, a2, b, c1, c2, c3, c4, offsets?, signs?}`` (metres, radians)."""
        if not isinstance(d, dict):
            raise RobotModelError(f"{where}: must be an object")
        keys = ("a1", "a2", "b", "c1", "c2", "c3", "c4")
        extra = set(d) - set(keys) - {"offsets", "signs", "note"}
        if extra:
            raise RobotModelError(f"{where}.{sorted(extra)[0]}: unknown key")
        vals = {}
        for k in keys:
            v = d.get(k)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise RobotModelError(f"{where}.{k}: must be a finite number, got {v!r}")
            vals[k] = float(v)
        off = d.get("offsets", [0.0] * 6)
        sg = d.get("signs", [1.0] * 6)
        if not (isinstance(off, list) and len(off) == 6 and all(isinstance(x, (int, float)) for x in off)):
            raise RobotModelError(f"{where}.offsets: must be a list of 6 numbers, got {off!r}")
        if not (isinstance(sg, list) and len(sg) == 6 and all(x in (1, -1) for x in sg)):
            raise RobotModelError(f"{where}.signs: must be a list of 6 values +1 or -1, got {sg!r}")
        if vals["c2"] <= 0 or math.hypot(vals["a2"], vals["c3"]) <= 0:
            raise RobotModelError(f"{where}: c2 and hypot(a2, c3) must be > 0")
        return cls(**vals, offsets=tuple(float(x) for x in off), signs=tuple(float(x) for x in sg))

    def to_dict(self) -> dict[str, Any]:
        """JSON form (see :meth:`from_dict`)."""
        return {"a1": self.a1, "a2": self.a2, "b": self.b, "c1": self.c1, "c2": self.c2, "c3": self.c3,
                "c4": self.c4, "offsets": list(self.offsets), "signs": list(self.signs)}


def _rzyz(t4: np.ndarray, t5: np.ndarray, t6: np.ndarray) -> np.ndarray:
    c4, s4, c5, s5, c6, s6 = np.cos(t4), np.sin(t4), np.cos(t5), np.sin(t5), np.cos(t6), np.sin(t6)
    return np.stack([np.stack([c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5], -1),
                     np.stack([s4 * c5 * c6 + c4 * s6, -s4 * c5 * s6 + c4 * c6, s4 * s5], -1),
                     np.stack([-s5 * c6, s5 * s6, c5], -1)], -2)


def _r0c(t1: np.ndarray, t23: np.ndarray) -> np.ndarray:
    """``Rz(t1) Ry(t23)``."""
    c1, s1, c, s = np.cos(t1), np.sin(t1), np.cos(t23), np.sin(t23)
    z = np.zeros_like(t1)
    return np.stack([np.stack([c1 * c, -s1, c1 * s], -1), np.stack([s1 * c, c1, s1 * s], -1),
                     np.stack([-s, z, c], -1)], -2)


def opw_fk(p: OPWParameters, theta: np.ndarray) -> np.ndarray:
    """OPW forward kinematics: ``(..., 6)`` OPW angles -> ``(..., 4, 4)`` end frames in the OPW base."""
    th0 = np.atleast_2d(np.asarray(theta, dtype=float))
    th = th0.reshape(-1, 6)
    t1, t2, t3 = th[:, 0], th[:, 1], th[:, 2]
    psi3 = math.atan2(p.a2, p.c3)
    k = math.hypot(p.a2, p.c3)
    cx1 = p.c2 * np.sin(t2) + k * np.sin(t2 + t3 + psi3) + p.a1
    cz1 = p.c2 * np.cos(t2) + k * np.cos(t2 + t3 + psi3)
    cx = cx1 * np.cos(t1) - p.b * np.sin(t1)
    cy = cx1 * np.sin(t1) + p.b * np.cos(t1)
    r = _r0c(t1, t2 + t3) @ _rzyz(th[:, 3], th[:, 4], th[:, 5])
    out = np.zeros((len(th), 4, 4))
    out[:, :3, :3] = r
    out[:, :3, 3] = np.stack([cx, cy, cz1 + p.c1], -1) + p.c4 * r[:, :, 2]
    out[:, 3, 3] = 1.0
    return out.reshape(th0.shape[:-1] + (4, 4))


def opw_ik(p: OPWParameters, poses: np.ndarray, theta4_ref: np.ndarray | None = None) -> np.ndarray:
    """All 8 OPW branches ``(n, 8, 6)`` (OPW angles, NaN rows where a branch does not exist).

    ``poses (n, 4, 4)`` are end frames in the OPW base; ``theta4_ref (n,)`` the theta4 kept at a
    wrist singularity (default 0). Slot order: module docstring.
    """
    n = len(poses)
    r = poses[:, :3, :3]
    c = poses[:, :3, 3] - p.c4 * r[:, :, 2]  # wrist centre
    cx, cy, cz = c[:, 0], c[:, 1], c[:, 2]
    ref4 = np.zeros(n) if theta4_ref is None else np.asarray(theta4_ref, dtype=float)
    with np.errstate(invalid="ignore"):
        nx1 = np.sqrt(cx * cx + cy * cy - p.b * p.b) - p.a1
        k2 = p.a2 * p.a2 + p.c3 * p.c3
        psi3 = math.atan2(p.a2, p.c3)
        dz = cz - p.c1
        out = np.full((n, 8, 6), np.nan)
        for shoulder in (0, 1):
            u = nx1 if shoulder == 0 else nx1 + 2.0 * p.a1
            s2 = u * u + dz * dz
            if shoulder == 0:
                t1 = np.arctan2(cy, cx) - np.arctan2(p.b, nx1 + p.a1)
                phi = np.arctan2(nx1, dz)
            else:
                t1 = np.arctan2(cy, cx) + np.arctan2(p.b, nx1 + p.a1) - math.pi
                phi = -np.arctan2(nx1 + 2.0 * p.a1, dz)
            ca = (s2 + p.c2 * p.c2 - k2) / (2.0 * np.sqrt(s2) * p.c2)
            cb = (s2 - p.c2 * p.c2 - k2) / (2.0 * p.c2 * math.sqrt(k2))
            for elbow in (0, 1):
                sgn = 1.0 if elbow == 0 else -1.0
                t2 = -sgn * np.arccos(ca) + phi
                t3 = sgn * np.arccos(cb) - psi3
                r36 = np.swapaxes(_r0c(t1, t2 + t3), 1, 2) @ r  # = Rz(t4) Ry(t5) Rz(t6)
                s5 = np.hypot(r36[:, 0, 2], r36[:, 1, 2])
                sing = s5 < WRIST_SINGULAR
                for flip in (0, 1):
                    f = 1.0 if flip == 0 else -1.0
                    t5 = np.arctan2(f * s5, r36[:, 2, 2])
                    t4 = np.arctan2(f * r36[:, 1, 2], f * r36[:, 0, 2])
                    t6 = np.arctan2(f * r36[:, 2, 1], -f * r36[:, 2, 0])
                    # singular wrist: R36 = Rz(t4 + t6) (t5 = 0) or Rz(t4) Ry(pi) Rz(t6) (t5 = pi)
                    t6s = np.where(r36[:, 2, 2] > 0, np.arctan2(r36[:, 1, 0], r36[:, 0, 0]) - ref4,
                                   ref4 + np.arctan2(r36[:, 1, 0], -r36[:, 0, 0]))
                    t4 = np.where(sing, ref4, t4)
                    t6 = np.where(sing, t6s, t6)
                    slot = 4 * flip + 2 * shoulder + elbow
                    out[:, slot] = np.stack([t1, t2, t3, t4, t5, t6], -1)
    out[~np.all(np.isfinite(out), axis=2)] = np.nan
    return out


class OPWSolver:
    """OPW IK of a :class:`RobotModel` (targets: the model's flange in a planning frame).

    Parameters
    ----------
    model : a 6-joint model
    params : OPW parameters (default: ``model.opw``)
    frame : planning frame of the targets (default: the model's)
    """

    def __init__(self, model: RobotModel, params: OPWParameters | None = None, frame: str | None = None) -> None:
        params = params if params is not None else getattr(model, "opw", None)
        if params is None:
            raise RobotModelError(f"robot '{model.name}': no OPW parameters (robot.opw)")
        if model.dof != 6 or np.any(model.chain.kinds != 0):
            raise RobotModelError(f"robot '{model.name}': OPW IK needs 6 revolute joints")
        self.model, self.params, self.frame = model, params, frame
        self._off = np.asarray(params.offsets, dtype=float)
        self._sg = np.asarray(params.signs, dtype=float)
        if "base_link" not in model.frames:
            raise RobotModelError(f"robot '{model.name}': OPW IK needs the planning frame 'base_link'")
        # flange in base_link at chain zero vs the OPW end frame there: the constant end transform
        q0 = np.zeros((1, 6))
        fl0 = fk(model, model.from_urdf(q0), "base_link")[0, 6]
        self._post = np.linalg.inv(opw_fk(params, self.theta(q0))[0]) @ fl0
        qs = np.random.default_rng(0).uniform(-2.0, 2.0, size=(8, 6))
        err = np.abs(self.fk_chain(qs) - fk(model, model.from_urdf(qs), "base_link")[:, 6]).max()
        if not err < 1e-9:
            raise RobotModelError(f"robot.opw: the OPW parameters do not describe the chain of '{model.name}' "
                                  f"(FK differs by {err:.3g})")
        self._inv_post = np.linalg.inv(self._post)

    def theta(self, q_chain: np.ndarray) -> np.ndarray:
        """Chain joint values -> OPW angles."""
        return self._sg * np.asarray(q_chain, dtype=float) - self._off

    def q_chain(self, theta: np.ndarray) -> np.ndarray:
        """OPW angles -> chain joint values."""
        return (np.asarray(theta, dtype=float) + self._off) * self._sg

    def fk_chain(self, q_chain: np.ndarray) -> np.ndarray:
        """Flange in base_link from chain joint values ``(n, 6)`` via the OPW formulas."""
        return opw_fk(self.params, self.theta(q_chain)) @ self._post

    def branches(self, target: np.ndarray, q_ref: np.ndarray | None = None) -> np.ndarray:
        """``(n, 8, 6)`` public joint values of all branches (NaN: branch does not exist), turns of joints
        with ranges above 2 pi shifted next to ``q_ref`` (or 0)."""
        poses, _ = _as_poses(target)
        m = self.model
        n = len(poses)
        ref = np.zeros((n, 6)) if q_ref is None else np.broadcast_to(np.asarray(q_ref, float), (n, 6))
        # flange in base_link: frame(f) is the pose of base_link in f; base_link's own entry is the identity
        tb = np.linalg.inv(m.frame(self.frame)) @ m.frame("base_link") @ poses
        theta_ref4 = self.theta(m.to_urdf(ref))[:, 3]
        th = opw_ik(self.params, tb @ self._inv_post, theta_ref4)
        q = m.from_urdf(self.q_chain(th))
        # the same angle up to 2 pi: bring every joint near the reference, then into the limits
        q = np.where(np.isnan(q), q, q - TWO_PI * np.round((q - ref[:, None, :]) / TWO_PI))
        for j in range(6):
            q[:, :, j] = _wrap_near(q[:, :, j], ref[:, None, j], m.lower[j], m.upper[j])
        return q

    def solve(self, target: np.ndarray, q_ref: np.ndarray | None = None, tol: float = 1e-9) -> IKResult:
        """All valid branches (limits, FK residual <= ``tol``) and the chosen one (paper sec. 4.5.1 rule)."""
        poses, single = _as_poses(target)
        m = self.model
        n = len(poses)
        ref = None if q_ref is None else np.broadcast_to(np.asarray(q_ref, dtype=float), (n, 6)).copy()
        sols = self.branches(poses, ref)
        flat = np.nan_to_num(sols.reshape(-1, 6))
        exists = ~np.isnan(sols[..., 0])
        inlim = m.within_limits(flat).reshape(n, 8) & exists
        err = _pose_error(m, flat, np.repeat(poses, 8, axis=0), self.frame).reshape(n, 8)
        valid = inlim & (err <= tol)
        has = valid.any(axis=1)
        idx = select_branch(m, np.nan_to_num(sols), valid, ref)
        q = np.nan_to_num(sols)[np.arange(n), idx]
        reason = np.full(n, "", dtype=object)
        reason[~exists.any(axis=1)] = "out of reach"
        reason[exists.any(axis=1) & ~has] = "joint limit"
        res = _pose_error(m, q, poses, self.frame)
        out = IKResult(success=has, q=q, solutions=np.where(valid[..., None], sols, np.nan), reason=reason,
                       residual=res)
        return out._single() if single else out


def ik_opw(model: RobotModel, target: np.ndarray, q_ref: np.ndarray | None = None, frame: str | None = None,
           params: OPWParameters | None = None) -> IKResult:
    """Analytic OPW IK of flange poses ``(n, 4, 4)`` or ``(4, 4)`` (see :class:`OPWSolver`)."""
    if q_ref is not None and not np.all(np.isfinite(np.asarray(q_ref, dtype=float))):
        raise InputError("q_ref: must be finite")
    return OPWSolver(model, params, frame).solve(target, q_ref)
