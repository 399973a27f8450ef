"""Batched rigid-body dynamics of a serial chain of revolute and prismatic joints (paper sec. 4.4.1).

The chain is the robot model's :class:`Chain` (URDF convention): ``origins (6,4,4)`` parent link ->
joint frame at q = 0, ``axes (6,3)`` unit joint axes in the joint frame, ``masses (6,)``,
``coms (6,3)`` (child link frame), ``inertias (6,3,3)`` about the COM in link axes, ``flange (4,4)``
J6_link -> flange, ``gravity (3,)`` in base_link. Any object with these attributes works.

* :func:`rnea` — recursive Newton-Euler inverse dynamics over a whole stack of states
  ``(n, 6)`` at once, URDF joint values, or FANUC joint values (J3 measured against the horizontal)
  and torques about the FANUC joints with ``convention="fanuc"`` (:func:`rnea_fanuc` for short).
* :func:`kinetic_energy`, :func:`potential_energy` — used by the energy-balance tests.

FANUC <-> URDF torques (virtual work). With ``q_urdf = M q_fanuc`` and ``M = I + e3 e2^T``
(only ``j3_urdf = J2 + J3`` differs), the virtual work ``tau_u . dq_u = tau_u . M dq_f`` must
equal ``tau_f . dq_f`` for every ``dq_f``, hence ``tau_f = M^T tau_u``:
``tau_J2 = tau2_u + tau3_u``, ``tau_J3 = tau3_u``, all others equal
(checked numerically in ``tests/robot/test_dynamics.py``).

Model limits (as published by FANUC's URDF): CAD mass properties, no motor/reducer inertia,
**no J2 balancer** (so J2 gravity torques are those of the bare arm), friction only as the
estimated model below.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as V
from ..backend import resolve
from ..errors import InputError
from .kinematics import _rot_into
from .model import PRISMATIC, RobotModel

__all__ = [
    "DEFAULT_PAYLOAD_KG",
    "DEFAULT_FRICTION",
    "Payload",
    "Friction",
    "rnea",
    "rnea_fanuc",
    "gravity_torques",
    "kinetic_energy",
    "potential_energy",
    "fanuc_to_urdf",
    "urdf_to_fanuc",
    "torque_urdf_to_fanuc",
    "torque_fanuc_to_urdf",
]

#: rated payload of the R-2000iC/165F (kg), third-party figure (model designation)
DEFAULT_PAYLOAD_KG = 165.0


@dataclass(frozen=True)
class Payload:
    """A rigid payload fixed to the flange.

    mass : kg; com : (3,) m, centre of mass in the URDF flange frame (default: the flange
    origin, i.e. a point mass at the flange); inertia : (3,3) kg m^2 about the COM in flange axes.
    """

    mass: float
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[tuple[float, ...], ...] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


@dataclass(frozen=True)
class Friction:
    """Joint friction ``tau_f = viscous * qd + coulomb * tanh(qd / smoothing)``.

    viscous : (6,) N m s/rad; coulomb : (6,) N m; smoothing : rad/s, the tanh width that
    replaces ``sign(qd)`` (no chatter at qd = 0; ``tanh`` reaches 76 % of ``coulomb`` at
    ``qd = smoothing``).
    """

    viscous: tuple[float, ...]
    coulomb: tuple[float, ...]
    smoothing: float = 0.01

    def torque(self, qd: np.ndarray) -> np.ndarray:
        """Friction torque for joint velocities ``qd (..., 6)``."""
        b = np.asarray(self.viscous, float)
        fc = np.asarray(self.coulomb, float)
        return b * qd + fc * np.tanh(qd / self.smoothing)


_EFFORT = np.array([10000.0, 20000.0, 20000.0, 4000.0, 4000.0, 3000.0])
_VMAX = np.array([2.268928, 2.007129, 2.181662, 3.141593, 3.141593, 4.537856])

#: **estimated** friction (no published or identified values exist): Coulomb 2 % of the URDF
#: ``effort`` value of each joint, viscous such that ``b * vmax`` is 3 % of it
#: (J1..J6: Coulomb 200/400/400/80/80/60 N m; viscous ~132/299/275/38/38/20 N m s/rad),
#: tanh smoothing 0.01 rad/s. Applied on the FANUC (actuator) joints by :func:`rnea_fanuc`.
DEFAULT_FRICTION = Friction(
    viscous=tuple(np.round(0.03 * _EFFORT / _VMAX, 1).tolist()),
    coulomb=tuple((0.02 * _EFFORT).tolist()),
    smoothing=0.01,
)


# ----------------------------------------------------------------------------- conventions

# joint values and rates map linearly (j3 = J2 + J3): the model's conversions serve both
def fanuc_to_urdf(q: np.ndarray) -> np.ndarray:
    """FANUC joint values (or rates) -> URDF (``j3 = J2 + J3``), any ``(..., 6)``."""
    q = np.array(q, dtype=float)
    q[..., 2] += q[..., 1]
    return q


def urdf_to_fanuc(q: np.ndarray) -> np.ndarray:
    """URDF joint values (or rates) -> FANUC (``J3 = j3 - j2``), any ``(..., 6)``."""
    q = np.array(q, dtype=float)
    q[..., 2] -= q[..., 1]
    return q


def torque_urdf_to_fanuc(tau: np.ndarray) -> np.ndarray:
    """Generalised forces about URDF joints -> about FANUC joints (``tau_J2 = tau2 + tau3``)."""
    tau = np.array(tau, dtype=float, copy=True)
    tau[..., 1] += tau[..., 2]
    return tau


def torque_fanuc_to_urdf(tau: np.ndarray) -> np.ndarray:
    """Generalised forces about FANUC joints -> about URDF joints (``tau2 = tau_J2 - tau_J3``)."""
    tau = np.array(tau, dtype=float, copy=True)
    tau[..., 1] -= tau[..., 2]
    return tau


# ----------------------------------------------------------------------------- helpers

def _check_states(name: str, x: Any, n: int | None = None, dof: int = 6) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != dof:
        raise InputError(f"{name}: must have shape (n, {dof}) or ({dof},), got {np.shape(x)}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"{name}: must have {n} rows like q, got {a.shape[0]}")
    V.require_finite(a, f"{name}")
    return a


def _payload(payload: float | Payload | None) -> Payload | None:
    if payload is None:
        return None
    if isinstance(payload, Payload):
        p = payload
    else:
        p = Payload(mass=float(payload))
    if not np.isfinite(p.mass) or p.mass < 0:
        raise InputError(f"payload: mass must be a finite number >= 0, got {p.mass}")
    return p if p.mass > 0 else None


def _dof(chain: Any) -> int:
    """Number of joints (revolute and prismatic)."""
    return len(np.asarray(chain.axes))


def _prismatic(chain: Any) -> np.ndarray:
    """``(dof,)`` bool: which joints are prismatic (:attr:`Chain.kinds`; none when the chain has no kinds)."""
    kinds = getattr(chain, "kinds", None)
    n = len(np.asarray(chain.axes))
    return np.zeros(n, bool) if kinds is None else np.asarray(kinds) == PRISMATIC


def _offsets(chain: Any, q: np.ndarray) -> np.ndarray:
    """Origin of joint frame ``i`` in frame ``i - 1``, ``(dof, n, 3)``: the URDF origin's translation, plus
    ``R_origin (axis q_i)`` for a prismatic joint (the frame slides along its axis)."""
    origins = np.asarray(chain.origins, float)
    axes = np.asarray(chain.axes, float)
    pr = _prismatic(chain)
    out = np.broadcast_to(origins[:, None, :3, 3], (len(axes), q.shape[0], 3)).copy()
    for i in np.flatnonzero(pr):
        out[i] += q[:, i, None] * (origins[i, :3, :3] @ axes[i])
    return out


def combine_inertials(m1: float, c1: np.ndarray, i1: np.ndarray, m2: float, c2: np.ndarray, i2: np.ndarray
                      ) -> tuple[float, np.ndarray, np.ndarray]:
    """Two rigid bodies in one frame -> one (mass, COM, inertia about the COM; parallel-axis theorem)."""
    mt = m1 + m2
    if mt <= 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    ct = (m1 * np.asarray(c1, float) + m2 * np.asarray(c2, float)) / mt
    d1, d2 = np.asarray(c1, float) - ct, np.asarray(c2, float) - ct
    it = (np.asarray(i1, float) + m1 * (d1 @ d1 * np.eye(3) - np.outer(d1, d1))
          + np.asarray(i2, float) + m2 * (d2 @ d2 * np.eye(3) - np.outer(d2, d2)))
    return float(mt), ct, it


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of ``(n,3)`` arrays (faster than np.cross for small rows)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _mv(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R @ v`` row-wise: R (n,3,3) or (3,3), v (n,3)."""
    if R.ndim == 2:
        return v @ R.T
    return np.einsum("nij,nj->ni", R, v)


def _mtv(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R^T @ v`` row-wise."""
    if R.ndim == 2:
        return v @ R
    return np.einsum("nji,nj->ni", R, v)


def _joint_rotations(chain: Any, q: np.ndarray) -> np.ndarray:
    """Parent -> child rotations ``R_i = R_origin_i Rot(axis_i, q_i)``, shape (dof, n, 3, 3)."""
    axes = np.asarray(chain.axes, float)
    origins = np.asarray(chain.origins, float)
    n = q.shape[0]
    out = np.empty((len(axes), n, 3, 3))
    pr = _prismatic(chain)
    qr = np.where(pr, 0.0, q)  # a prismatic joint does not turn its frame
    c, s = np.cos(qr), np.sin(qr)
    for i in range(len(axes)):
        a = axes[i]
        K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        aa = np.outer(a, a)
        Rj = (c[:, i, None, None] * (np.eye(3) - aa) + s[:, i, None, None] * K + aa)
        out[i] = origins[i, :3, :3] @ Rj
    return out


def _payload_terms(chain: Any, p: Payload) -> tuple[float, np.ndarray, np.ndarray]:
    F = np.asarray(chain.flange, float)
    c = F[:3, 3] + F[:3, :3] @ np.asarray(p.com, float)
    I = F[:3, :3] @ np.asarray(p.inertia, float) @ F[:3, :3].T
    return float(p.mass), c, I


# ----------------------------------------------------------------------------- RNEA

#: joint conventions :func:`rnea` accepts: ``"urdf"`` (the chain's own joints) and ``"fanuc"``
#: (J3 measured against the horizontal; the FANUC JSON models' public values)
CONVENTIONS = ("urdf", "fanuc")


def rnea(
    chain: Any,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    payload: float | Payload | None = None,
    friction: Friction | None = None,
    backend: str = "auto",
    convention: str = "urdf",
) -> np.ndarray:
    """Inverse dynamics by the recursive Newton-Euler algorithm.

    Parameters
    ----------
    chain : Chain (see module docstring)
    q, qd, qdd : (n, 6) or (6,) joint positions (rad), velocities (rad/s), accelerations (rad/s^2)
        in ``convention``
    payload : kg point mass at the flange, a :class:`Payload`, or None / 0 for none
    friction : :class:`Friction` applied to the joint velocities ``qd`` as given (in ``convention``:
        for ``"fanuc"`` the actuator axes), or None
    backend : ``"numba"`` (compiled, serial), ``"numpy"`` (vectorised reference) or
        ``"auto"`` (numba from 64 samples on, when numba imports); see :mod:`armplan.backend`
    convention : ``"urdf"`` or ``"fanuc"``. With ``"fanuc"`` the states are mapped to URDF
        (``j3 = J2 + J3``) and the rigid-body torques back by virtual work
        (``tau_J2 = tau2_u + tau3_u``, ``tau_J3 = tau3_u``; module docstring)

    Returns
    -------
    tau : (n, 6) joint torques (N m) about the joints of ``convention``, gravity included.
    """
    if convention not in CONVENTIONS:
        raise InputError(f"convention: must be one of {', '.join(CONVENTIONS)}, got {convention!r}")
    nj = _dof(chain)
    if convention == "fanuc" and nj != 6:
        raise InputError(f"convention: 'fanuc' is for 6-joint FANUC chains, this chain has {nj} joints")
    q = np.ascontiguousarray(_check_states("q", q, dof=nj))
    n = q.shape[0]
    qd = np.ascontiguousarray(_check_states("qd", qd, n, nj))
    qdd = np.ascontiguousarray(_check_states("qdd", qdd, n, nj))
    if convention == "fanuc":
        tau = torque_urdf_to_fanuc(_rnea_urdf(chain, fanuc_to_urdf(q), fanuc_to_urdf(qd), fanuc_to_urdf(qdd),
                                              _payload(payload), backend))
    else:
        tau = _rnea_urdf(chain, q, qd, qdd, _payload(payload), backend)
    return tau + friction.torque(qd) if friction is not None else tau


def _rnea_urdf(chain: Any, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, pl: Payload | None,
               backend: str) -> np.ndarray:
    """Rigid-body RNEA torques (no friction) on checked URDF states ``(n, nj)``."""
    nj, n = q.shape[1], q.shape[0]
    last = nj - 1
    axes = np.asarray(chain.axes, float)
    origins = np.asarray(chain.origins, float)
    masses = np.asarray(chain.masses, float)
    coms = np.asarray(chain.coms, float)
    inertias = np.asarray(chain.inertias, float)
    g = np.asarray(chain.gravity, float)

    # "auto" takes the compiled kernel from 64 samples on (below, its call overhead loses); numba
    # missing under "numba" is an error (armplan.backend), never a silent numpy run
    if resolve(backend) == "numba" and (backend == "numba" or n >= 64):
        ms, cs, Is = masses.copy(), coms.copy(), inertias.copy()
        if pl is not None:  # fold the payload into the last link (parallel-axis theorem)
            mp, cp, Ip = _payload_terms(chain, pl)
            ms[last], cs[last], Is[last] = combine_inertials(ms[last], cs[last], Is[last], mp, cp, Ip)
        tau = _rnea_kernel(q, qd, qdd, np.ascontiguousarray(origins[:, :3, :3]),
                           np.ascontiguousarray(origins[:, :3, 3]), np.ascontiguousarray(axes),
                           ms, np.ascontiguousarray(cs), np.ascontiguousarray(Is), g,
                           _prismatic(chain).astype(np.int64))
        return tau

    R = _joint_rotations(chain, q)
    P = _offsets(chain, q)
    pr = _prismatic(chain)
    w = np.zeros((n, 3))
    wd = np.zeros((n, 3))
    vd = np.broadcast_to(-g, (n, 3)).astype(float)  # gravity as a base acceleration
    F = np.empty((nj, n, 3))
    N = np.empty((nj, n, 3))
    for i in range(nj):
        p = P[i]
        Ri = R[i]
        vd = _mtv(Ri, vd + _cross(wd, p) + _cross(w, _cross(w, p)))
        w_in = _mtv(Ri, w)
        aqd = axes[i] * qd[:, i, None]
        if pr[i]:  # the link slides: Coriolis 2 w x (a qd) and the joint acceleration enter vd, not w
            w = w_in
            wd = _mtv(Ri, wd)
            vd = vd + 2.0 * _cross(w, aqd) + axes[i] * qdd[:, i, None]
        else:
            w = w_in + aqd
            wd = _mtv(Ri, wd) + axes[i] * qdd[:, i, None] + _cross(w_in, aqd)
        c = coms[i]
        ac = vd + _cross(wd, c) + _cross(w, _cross(w, c))
        Fi = masses[i] * ac
        Iw = w @ inertias[i].T
        Ni = wd @ inertias[i].T + _cross(w, Iw) + _cross(c, Fi)  # moment about the frame origin
        if i == last and pl is not None:
            mp, cp, Ip = _payload_terms(chain, pl)
            Fp = mp * (vd + _cross(wd, cp) + _cross(w, _cross(w, cp)))
            Ni = Ni + wd @ Ip.T + _cross(w, w @ Ip.T) + _cross(cp, Fp)
            Fi = Fi + Fp
        F[i] = Fi
        N[i] = Ni

    tau = np.empty((n, nj))
    f = np.zeros((n, 3))
    nm = np.zeros((n, 3))
    for i in range(last, -1, -1):
        if i < last:
            Rn = R[i + 1]
            f_child = _mv(Rn, f)
            nm = N[i] + _mv(Rn, nm) + _cross(P[i + 1], f_child)
            f = F[i] + f_child
        else:
            f = F[i]
            nm = N[i]
        tau[:, i] = (f if pr[i] else nm) @ axes[i]  # a prismatic joint carries the force along its axis
    return tau



def rnea_fanuc(chain: Any, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, **kwargs: Any) -> np.ndarray:
    """:func:`rnea` with ``convention="fanuc"``: FANUC joint values in, torques about the FANUC joints out.

    ``q, qd, qdd`` are FANUC-convention ``(n, 6)`` (J3 against the horizontal); ``kwargs`` are
    :func:`rnea`'s (``payload``, ``friction`` on the FANUC joint velocities, ``backend``).
    """
    return rnea(chain, q, qd, qdd, convention="fanuc", **kwargs)


def gravity_torques(chain: Any, q: np.ndarray, payload: float | Payload | None = None) -> np.ndarray:
    """Static gravity torques ``rnea(q, 0, 0)``, URDF convention, ``(n, dof)``."""
    q = _check_states("q", q, dof=_dof(chain))
    z = np.zeros_like(q)
    return rnea(chain, q, z, z, payload=payload)


# ----------------------------------------------------------------------------- energies

def _forward(chain: Any, q: np.ndarray, qd: np.ndarray):
    """Link poses in base_link and body velocities: yields (i, R0 (n,3,3), p0 (n,3), w, v) per link."""
    origins = np.asarray(chain.origins, float)
    axes = np.asarray(chain.axes, float)
    R = _joint_rotations(chain, q)
    P = _offsets(chain, q)
    pr = _prismatic(chain)
    n = q.shape[0]
    R0 = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    p0 = np.zeros((n, 3))
    w = np.zeros((n, 3))
    v = np.zeros((n, 3))
    for i in range(len(axes)):
        p = P[i]
        p0 = p0 + _mv(R0, p)
        R0 = np.einsum("nij,njk->nik", R0, R[i])
        v = _mtv(R[i], v + _cross(w, p))
        if pr[i]:
            w = _mtv(R[i], w)
            v = v + axes[i] * qd[:, i, None]
        else:
            w = _mtv(R[i], w) + axes[i] * qd[:, i, None]
        yield i, R0, p0, w, v


def kinetic_energy(chain: Any, q: np.ndarray, qd: np.ndarray,
                   payload: float | Payload | None = None) -> np.ndarray:
    """Kinetic energy (J) of the moving links (and payload), URDF convention, shape (n,)."""
    nj = _dof(chain)
    q = _check_states("q", q, dof=nj)
    qd = _check_states("qd", qd, q.shape[0], nj)
    pl = _payload(payload)
    masses = np.asarray(chain.masses, float)
    coms = np.asarray(chain.coms, float)
    inertias = np.asarray(chain.inertias, float)
    T = np.zeros(q.shape[0])
    for i, _R0, _p0, w, v in _forward(chain, q, qd):
        bodies = [(masses[i], coms[i], inertias[i])]
        if i == nj - 1 and pl is not None:
            bodies.append(_payload_terms(chain, pl))
        for m, c, I in bodies:
            vc = v + _cross(w, c)
            T += 0.5 * m * np.einsum("ni,ni->n", vc, vc) + 0.5 * np.einsum("ni,ni->n", w, w @ I.T)
    return T


def potential_energy(chain: Any, q: np.ndarray, payload: float | Payload | None = None) -> np.ndarray:
    """Gravitational potential energy (J) ``-sum m g . p_com`` in base_link, shape (n,)."""
    nj = _dof(chain)
    q = _check_states("q", q, dof=nj)
    pl = _payload(payload)
    masses = np.asarray(chain.masses, float)
    coms = np.asarray(chain.coms, float)
    g = np.asarray(chain.gravity, float)
    V = np.zeros(q.shape[0])
    for i, R0, p0, _w, _v in _forward(chain, q, np.zeros_like(q)):
        bodies = [(masses[i], coms[i])]
        if i == nj - 1 and pl is not None:
            mp, cp, _ = _payload_terms(chain, pl)
            bodies.append((mp, cp))
        for m, c in bodies:
            pc = p0 + _mv(R0, np.broadcast_to(c, p0.shape))
            V -= m * (pc @ g)
    return V


# ----------------------------------------------------------------------------- compiled kernel

try:  # numba is a dependency of armplan; the numpy code above is the reference and fallback
    import numba as _nb
except Exception:  # pragma: no cover
    _nb = None

if _nb is not None:
    @_nb.njit(cache=True, fastmath=False, parallel=False)
    def _rnea_kernel(q, qd, qdd, Ro, po, ax, ms, cs, Is, g, pk):  # pragma: no cover - compiled
        n = q.shape[0]
        nj = ax.shape[0]
        tau = np.empty((n, nj))
        P = np.empty((nj, 3))  # joint frame origins in the parent frame (a prismatic joint adds R_o a q)
        nchunk = min(n, 64)
        for ch in range(nchunk):
          R = np.empty((nj, 3, 3))
          F = np.empty((nj, 3))
          N = np.empty((nj, 3))
          w = np.empty(3)
          wd = np.empty(3)
          vd = np.empty(3)
          tmp = np.empty(3)
          Rj = np.empty((3, 3))
          win = np.empty(3)
          wdn = np.empty(3)
          f = np.empty(3)
          nm = np.empty(3)
          fc = np.empty(3)
          nc = np.empty(3)
          for s in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            for k in range(3):
                vd[k] = -g[k]
                w[k] = 0.0
                wd[k] = 0.0
            for i in range(nj):
                a0, a1, a2 = ax[i, 0], ax[i, 1], ax[i, 2]
                _rot_into(ax[i], 0.0 if pk[i] != 0 else q[s, i], Rj)  # the joint rotation, as in the FK kernel
                for r in range(3):
                    for cc in range(3):
                        R[i, r, cc] = Ro[i, r, 0] * Rj[0, cc] + Ro[i, r, 1] * Rj[1, cc] + Ro[i, r, 2] * Rj[2, cc]
                for k in range(3):
                    P[i, k] = po[i, k]
                    if pk[i] != 0:
                        P[i, k] += q[s, i] * (Ro[i, k, 0] * a0 + Ro[i, k, 1] * a1 + Ro[i, k, 2] * a2)
                p0, p1, p2 = P[i, 0], P[i, 1], P[i, 2]
                # vd_prev + wd x p + w x (w x p)
                wxp0 = w[1] * p2 - w[2] * p1
                wxp1 = w[2] * p0 - w[0] * p2
                wxp2 = w[0] * p1 - w[1] * p0
                t0 = vd[0] + (wd[1] * p2 - wd[2] * p1) + (w[1] * wxp2 - w[2] * wxp1)
                t1 = vd[1] + (wd[2] * p0 - wd[0] * p2) + (w[2] * wxp0 - w[0] * wxp2)
                t2 = vd[2] + (wd[0] * p1 - wd[1] * p0) + (w[0] * wxp1 - w[1] * wxp0)
                for k in range(3):
                    vd[k] = R[i, 0, k] * t0 + R[i, 1, k] * t1 + R[i, 2, k] * t2
                    win[k] = R[i, 0, k] * w[0] + R[i, 1, k] * w[1] + R[i, 2, k] * w[2]
                    wdn[k] = R[i, 0, k] * wd[0] + R[i, 1, k] * wd[1] + R[i, 2, k] * wd[2]
                u = qd[s, i]
                ud = qdd[s, i]
                if pk[i] != 0:  # sliding: w, wd pass through; vd += 2 w x (a qd) + a qdd
                    for k in range(3):
                        w[k] = win[k]
                        wd[k] = wdn[k]
                    vd[0] += 2.0 * (w[1] * a2 - w[2] * a1) * u + a0 * ud
                    vd[1] += 2.0 * (w[2] * a0 - w[0] * a2) * u + a1 * ud
                    vd[2] += 2.0 * (w[0] * a1 - w[1] * a0) * u + a2 * ud
                else:
                    w[0] = win[0] + a0 * u
                    w[1] = win[1] + a1 * u
                    w[2] = win[2] + a2 * u
                    # wd = R^T wd + a qdd + win x (a qd)
                    wd[0] = wdn[0] + a0 * ud + (win[1] * a2 - win[2] * a1) * u
                    wd[1] = wdn[1] + a1 * ud + (win[2] * a0 - win[0] * a2) * u
                    wd[2] = wdn[2] + a2 * ud + (win[0] * a1 - win[1] * a0) * u
                m = ms[i]
                c0, c1, c2 = cs[i, 0], cs[i, 1], cs[i, 2]
                wxc0 = w[1] * c2 - w[2] * c1
                wxc1 = w[2] * c0 - w[0] * c2
                wxc2 = w[0] * c1 - w[1] * c0
                f0 = m * (vd[0] + (wd[1] * c2 - wd[2] * c1) + (w[1] * wxc2 - w[2] * wxc1))
                f1 = m * (vd[1] + (wd[2] * c0 - wd[0] * c2) + (w[2] * wxc0 - w[0] * wxc2))
                f2 = m * (vd[2] + (wd[0] * c1 - wd[1] * c0) + (w[0] * wxc1 - w[1] * wxc0))
                for k in range(3):
                    tmp[k] = Is[i, k, 0] * w[0] + Is[i, k, 1] * w[1] + Is[i, k, 2] * w[2]
                F[i, 0] = f0
                F[i, 1] = f1
                F[i, 2] = f2
                N[i, 0] = (Is[i, 0, 0] * wd[0] + Is[i, 0, 1] * wd[1] + Is[i, 0, 2] * wd[2]
                           + (w[1] * tmp[2] - w[2] * tmp[1]) + (c1 * f2 - c2 * f1))
                N[i, 1] = (Is[i, 1, 0] * wd[0] + Is[i, 1, 1] * wd[1] + Is[i, 1, 2] * wd[2]
                           + (w[2] * tmp[0] - w[0] * tmp[2]) + (c2 * f0 - c0 * f2))
                N[i, 2] = (Is[i, 2, 0] * wd[0] + Is[i, 2, 1] * wd[1] + Is[i, 2, 2] * wd[2]
                           + (w[0] * tmp[1] - w[1] * tmp[0]) + (c0 * f1 - c1 * f0))
            for i in range(nj - 1, -1, -1):
                if i < nj - 1:
                    for k in range(3):
                        fc[k] = R[i + 1, k, 0] * f[0] + R[i + 1, k, 1] * f[1] + R[i + 1, k, 2] * f[2]
                        nc[k] = R[i + 1, k, 0] * nm[0] + R[i + 1, k, 1] * nm[1] + R[i + 1, k, 2] * nm[2]
                    p0, p1, p2 = P[i + 1, 0], P[i + 1, 1], P[i + 1, 2]
                    nm[0] = N[i, 0] + nc[0] + (p1 * fc[2] - p2 * fc[1])
                    nm[1] = N[i, 1] + nc[1] + (p2 * fc[0] - p0 * fc[2])
                    nm[2] = N[i, 2] + nc[2] + (p0 * fc[1] - p1 * fc[0])
                    for k in range(3):
                        f[k] = F[i, k] + fc[k]
                else:
                    for k in range(3):
                        f[k] = F[i, k]
                        nm[k] = N[i, k]
                if pk[i] != 0:  # a prismatic joint carries the force along its axis
                    tau[s, i] = f[0] * ax[i, 0] + f[1] * ax[i, 1] + f[2] * ax[i, 2]
                else:
                    tau[s, i] = nm[0] * ax[i, 0] + nm[1] * ax[i, 1] + nm[2] * ax[i, 2]
        return tau
else:  # pragma: no cover
    _rnea_kernel = None
