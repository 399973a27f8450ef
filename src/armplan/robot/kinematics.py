"""Batched forward kinematics and the geometric Jacobian of a :class:`~armplan.robot.model.RobotModel`.

Inputs are joint values in the model's public convention (FANUC for the 6R JSON models, URDF for
models loaded from a URDF), shape ``(n, dof)`` or ``(dof,)``; radians (metres for prismatic joints).
Frames are expressed in a planning frame (``fanuc_world`` by default, or ``base_link``).
The kernel is a numba loop over configurations (one pass, no temporaries), which is what the
planners call thousands of times per second.
"""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from ..errors import InputError
from .model import RobotModel

N_FRAMES = 7  #: frames of a 6-joint chain: J1_link .. J6_link and the flange (``dof + 1`` in general)


class ChainArrays(NamedTuple):
    """The kinematic chain as contiguous arrays for the compiled kernels (one argument to numba)."""

    origins: np.ndarray  #: (n, 4, 4) joint origins (URDF)
    axes: np.ndarray     #: (n, 3) unit joint axes in the joint frames
    flange: np.ndarray   #: (4, 4) last link -> flange
    base: np.ndarray     #: (4, 4) planning frame -> base_link
    kinds: np.ndarray    #: (n,) int64, 0 revolute, 1 prismatic


def as_configs(q: np.ndarray, name: str = "q", dof: int = 6) -> tuple[np.ndarray, bool]:
    """Validate joint values at the boundary: ``(n, dof)`` float array and whether the input was one row."""
    a = np.asarray(q, dtype=float)
    single = a.ndim == 1
    a = np.atleast_2d(a)
    if a.ndim != 2 or a.shape[1] != dof:
        raise InputError(f"{name}: must have shape (n, {dof}) or ({dof},), got {np.shape(q)}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name}: must be finite (got NaN or inf)")
    return np.ascontiguousarray(a), single


@nb.njit(cache=True, fastmath=False)
def rodrigues(axis: np.ndarray, angle: float) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The one Rodrigues kernel: rotation about a unit axis, row-major ``(r00, r01, ..., r22)`` as scalars
    (so the hot loops keep it in registers)."""
    c = np.cos(angle)
    s = np.sin(angle)
    t = 1.0 - c
    x, y, z = axis[0], axis[1], axis[2]
    return (c + x * x * t, x * y * t - z * s, x * z * t + y * s,
            y * x * t + z * s, c + y * y * t, y * z * t - x * s,
            z * x * t - y * s, z * y * t + x * s, c + z * z * t)


@nb.njit(cache=True, fastmath=False)
def _rot_into(axis: np.ndarray, angle: float, out: np.ndarray) -> None:
    """:func:`rodrigues` written into ``out[:3, :3]``."""
    r = rodrigues(axis, angle)
    for i in range(3):
        for k in range(3):
            out[i, k] = r[3 * i + k]


@nb.njit(cache=True)
def fk_one(qu: np.ndarray, chain: ChainArrays, out: np.ndarray) -> None:
    """Frames of one configuration (chain joint values) into ``out (n + 1, 4, 4)``.

    ``chain.kinds[j] == 1`` makes joint ``j`` prismatic (translation ``axes[j] * qu[j]`` in the joint frame).
    """
    origins, axes, flange, base, kinds = chain
    cur = base.copy()
    rot = np.eye(3)
    tmp = np.empty((4, 4))
    nj = origins.shape[0]
    for j in range(nj):
        # cur = cur @ origins[j]
        o = origins[j]
        for r in range(3):
            for k in range(4):
                tmp[r, k] = cur[r, 0] * o[0, k] + cur[r, 1] * o[1, k] + cur[r, 2] * o[2, k] + cur[r, 3] * o[3, k]
        if kinds[j] == 1:
            for r in range(3):
                for k in range(3):
                    cur[r, k] = tmp[r, k]
                cur[r, 3] = tmp[r, 3] + qu[j] * (tmp[r, 0] * axes[j, 0] + tmp[r, 1] * axes[j, 1] + tmp[r, 2] * axes[j, 2])
        else:
            _rot_into(axes[j], qu[j], rot)
            # cur = tmp @ [rot 0; 0 1]
            for r in range(3):
                for k in range(3):
                    cur[r, k] = tmp[r, 0] * rot[0, k] + tmp[r, 1] * rot[1, k] + tmp[r, 2] * rot[2, k]
                cur[r, 3] = tmp[r, 3]
        out[j] = cur
    for r in range(3):
        for k in range(4):
            out[nj, r, k] = (cur[r, 0] * flange[0, k] + cur[r, 1] * flange[1, k] + cur[r, 2] * flange[2, k]
                             + cur[r, 3] * flange[3, k])
    out[nj, 3, 0] = 0.0
    out[nj, 3, 1] = 0.0
    out[nj, 3, 2] = 0.0
    out[nj, 3, 3] = 1.0


@nb.njit(cache=True)
def _fk_batch(qu: np.ndarray, chain: ChainArrays) -> np.ndarray:
    n = qu.shape[0]
    out = np.empty((n, chain.origins.shape[0] + 1, 4, 4))
    for i in range(n):
        fk_one(qu[i], chain, out[i])
    return out


def chain_arrays(model: RobotModel, frame: str | None = None) -> ChainArrays:
    """Contiguous ``(origins, axes, flange, base)`` for the numba kernels, base for ``frame``."""
    c = model.chain
    return ChainArrays(np.ascontiguousarray(c.origins), np.ascontiguousarray(c.axes), np.ascontiguousarray(c.flange),
                       np.ascontiguousarray(model.frame(frame)), np.ascontiguousarray(c.kinds, dtype=np.int64))


def fk(model: RobotModel, q: np.ndarray, frame: str | None = None) -> np.ndarray:
    """Link frames of a batch of configurations.

    Parameters
    ----------
    model : RobotModel
    q : (n, dof) or (dof,) joint values (public convention; FANUC for the 6R JSON models), rad
    frame : planning frame (default: the model's, ``fanuc_world``)

    Returns
    -------
    (n, dof + 1, 4, 4) homogeneous transforms of the moving links (J1_link .. J6_link) and the
    flange in ``frame`` (``(dof + 1, 4, 4)`` for one configuration).
    """
    qa, single = as_configs(q, dof=model.dof)
    out = _fk_batch(model.to_urdf(qa), chain_arrays(model, frame))
    return out[0] if single else out


def flange_pose(model: RobotModel, q: np.ndarray, frame: str | None = None, fanuc: bool = False) -> np.ndarray:
    """``(n, 4, 4)`` pose of the flange (URDF ``flange``, x out of the faceplate).

    With ``fanuc=True`` the FANUC flange frame (UTOOL 0, z out of the faceplate) is returned.
    """
    t = fk(model, q, frame)[..., model.dof, :, :]
    return t @ model.fanuc_flange if fanuc else t


def jacobian(model: RobotModel, q: np.ndarray, frame: str | None = None) -> np.ndarray:
    """Geometric Jacobian of the flange origin, ``(n, 6, dof)`` (``(6, dof)`` for one configuration).

    Rows 0-2 are the linear velocity of the flange origin, rows 3-5 the angular velocity, both in
    ``frame``; columns are the **public** joint rates, ``J = J_chain @ joint_map`` (FANUC models:
    column J2 includes the URDF elbow joint moving with J2, ``J_fanuc[:, 1] = J_urdf[:, 1] + J_urdf[:, 2]``).
    A prismatic joint's column is ``(axis, 0)``.
    """
    qa, single = as_configs(q, dof=model.dof)
    nj = model.dof
    fr = _fk_batch(model.to_urdf(qa), chain_arrays(model, frame))
    z = np.einsum("nkij,kj->nki", fr[:, :nj, :3, :3], model.chain.axes)  # joint axes in frame
    o = fr[:, :nj, :3, 3]  # joint j rotates about the origin of its child link frame
    p = fr[:, nj, :3, 3]
    pris = model.chain.kinds == 1
    jl = np.where(pris[None, :, None], z, np.cross(z, p[:, None, :] - o))
    jac = np.concatenate([jl, np.where(pris[None, :, None], 0.0, z)], axis=2).transpose(0, 2, 1).copy()
    if not model._map_identity:
        jac += jac @ model._map_off
    return jac[0] if single else jac


def sigma_min(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """Smallest singular value of the (FANUC-convention) Jacobian, ``(n,)``.

    The Jacobian mixes m/rad (linear rows) and 1 (angular rows); for this arm (lengths ~1 m) the
    two blocks have comparable scale, so the plain singular value is used as the paper does.
    """
    return np.linalg.svd(jacobian(model, np.atleast_2d(q)), compute_uv=False)[:, -1]
