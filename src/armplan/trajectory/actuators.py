"""Actuator limits and the dynamic penalty D(P) (paper secs. 4.4.2-4.4.3).

Limits per joint (SI; the bundled FANUC models below, any other robot after them):

* peak torque ``tau_peak``: the ``effort`` values of FANUC's URDF (J1..J6 = 10000, 20000, 20000,
  4000, 4000, 3000 N m) — **published, undocumented nominal**: FANUC does not say what they
  mean; no motor/reducer torque limits are public;
* continuous (RMS, thermal) torque ``tau_cont``: **estimated** as ``cont_fraction`` (default 0.5)
  x peak;
* velocity and acceleration: the joint limits of the model (velocities published, accelerations
  estimated ``nominal``), see :mod:`armplan.trajectory.limits`.

Any other robot (a model loaded from a URDF, any number of joints): peak torque = the URDF ``effort`` of each
joint, continuous = ``cont_fraction`` x peak, velocity and acceleration = the model's limits. A joint whose
URDF gives no effort (or 0) has **no torque limit** (``inf``; ``status`` names the joints): nothing
is invented, and its torque terms in D(P) are 0.

Dynamic penalty (sec. 4.4.3), sampled trajectory of duration ``T``::

    D = sum_i  w1 Tpeak_i / tau_peak_i  +  w2 Trms_i / tau_cont_i  +  w3 E_i / E_ref_i

with ``w = (0.5, 0.3, 0.2)``, ``Tpeak_i = max |tau_i|``, ``Trms_i = sqrt(1/T int tau_i^2 dt)``,
``E_i = int |tau_i qd_i| dt`` (absolute mechanical work: braking is not regenerated; the signed
work is reported too) and, by default, ``E_ref_i = tau_cont_i * vmax_i * 1 s`` (the work of joint i
running at its continuous torque and full speed for one second — it makes each term O(1)).
Integrals use the trapezoid rule on the uniform samples. A candidate that breaks any hard limit
(peak torque, RMS torque, velocity, acceleration; relative tolerance ``tol``) is flagged and gets
:data:`PROHIBITIVE_PENALTY` added.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _validate as V
from ..errors import InputError
from .limits import model_limits

__all__ = ["ActuatorLimits", "ActuatorReport", "default_actuator_limits", "actuator_report",
           "penalty_terms", "is_fanuc_convention", "PROHIBITIVE_PENALTY", "WEIGHTS", "TAU_PEAK_URDF_EFFORT"]

#: added to D(P) for a candidate that breaks a hard limit (eliminates it from the search)
PROHIBITIVE_PENALTY = 1.0e6
#: (w1, w2, w3) of the paper
WEIGHTS = (0.5, 0.3, 0.2)
#: FANUC URDF ``effort`` values (N m), published without documentation of their meaning
TAU_PEAK_URDF_EFFORT = np.array([10000.0, 20000.0, 20000.0, 4000.0, 4000.0, 3000.0])
JOINTS = ("J1", "J2", "J3", "J4", "J5", "J6")  #: joint labels of the messages (``J7``... beyond six)


@dataclass(frozen=True)
class ActuatorLimits:
    """Per-joint actuator limits (the model's public joints): N m, N m, rad/s, rad/s^2, each ``(n,)``; a torque
    limit may be ``inf`` (unknown: no limit)."""

    tau_peak: np.ndarray
    tau_cont: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    status: dict[str, str] = field(default_factory=dict, repr=False)

    @property
    def e_ref(self) -> np.ndarray:
        """Default energy normalisation ``tau_cont * vel * 1 s`` (J), ``(n,)``."""
        return self.tau_cont * self.vel * 1.0


def default_actuator_limits(model: Any = None, cont_fraction: float = 0.5) -> ActuatorLimits:
    """Limits from the URDF efforts (peak), ``cont_fraction`` x peak (continuous) and the model's
    joint velocity/acceleration limits (reference values when ``model`` is None).

    The bundled FANUC models (FANUC joint convention) take FANUC's URDF efforts
    (:data:`TAU_PEAK_URDF_EFFORT`); any other model its own ``effort`` (``inf``: no torque limit)."""
    if not (np.isfinite(cont_fraction) and 0 < cont_fraction <= 1):
        raise InputError(f"cont_fraction: must be in (0, 1], got {cont_fraction}")
    lim = model_limits(model)
    if model is not None and not is_fanuc_convention(model):
        eff = np.asarray(model.effort, float).copy()
        names = tuple(getattr(model, "joint_names", ())) or tuple(_label(j) for j in range(len(eff)))
        unknown = [names[j] for j in np.flatnonzero(~np.isfinite(eff))]
        peak = "URDF effort" + (f"; none (no torque limit) for {', '.join(unknown)}" if unknown else "")
        return ActuatorLimits(
            tau_peak=eff, tau_cont=cont_fraction * eff, vel=np.asarray(lim.vel, float).copy(),
            acc=np.asarray(lim.acc, float).copy(),
            status={"tau_peak": peak, "tau_cont": f"estimated ({cont_fraction:g} x peak)",
                    "vel": "model (URDF velocity)", "acc": "model (" + str(getattr(model, "sources", {}).get(
                        "acceleration", "estimated")) + ")"})
    return ActuatorLimits(
        tau_peak=TAU_PEAK_URDF_EFFORT.copy(),
        tau_cont=cont_fraction * TAU_PEAK_URDF_EFFORT,
        vel=np.asarray(lim.vel, float).copy(),
        acc=np.asarray(lim.acc, float).copy(),
        status={"tau_peak": "published, undocumented nominal (FANUC URDF effort)",
                "tau_cont": f"estimated ({cont_fraction:g} x peak)",
                "vel": "published (manual via ROS-I = FANUC URDF)",
                "acc": "estimated (reference 'nominal')"},
    )


def is_fanuc_convention(model: Any) -> bool:
    """Whether ``model``'s public joint values are FANUC convention (the bundled 6R JSON models: J3 from the
    horizontal, ``joint_map`` = the FANUC map); URDF-loaded models use the URDF convention (identity map)."""
    from ..robot.model import FANUC_JOINT_MAP

    jm = getattr(model, "joint_map", None)
    return jm is not None and np.shape(jm) == FANUC_JOINT_MAP.shape and bool(np.array_equal(jm, FANUC_JOINT_MAP))


def _label(j: int) -> str:
    return JOINTS[j] if j < len(JOINTS) else f"J{j + 1}"


def _trapz(y: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Trapezoid integral over axis 1 of ``y (P, K, J)`` with steps ``dt (P,)``."""
    return dt[:, None] * (y.sum(axis=1) - 0.5 * (y[:, 0] + y[:, -1]))


def penalty_terms(
    dt: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    tau: np.ndarray,
    limits: ActuatorLimits,
    weights: tuple[float, float, float] = WEIGHTS,
    e_ref: Any = None,
    tol: float = 1e-6,
) -> dict[str, np.ndarray]:
    """Batched actuator figures for ``P`` uniformly sampled trajectories.

    ``dt (P,)`` sample step, ``qd, qdd, tau (P, K, n)``. Returns a dict of arrays: ``peak, rms,
    energy, energy_signed, vel_peak, acc_peak`` (P, n), per-limit violation masks (P, n),
    ``hard (P,)``, ``D_raw (P,)`` and ``D (P,)`` (= ``D_raw`` + prohibitive penalty where hard).
    """
    dt = np.asarray(dt, float)
    K = tau.shape[1]
    T = dt * (K - 1)
    peak = np.abs(tau).max(axis=1)
    rms = np.sqrt(_trapz(tau * tau, dt) / np.where(T > 0, T, 1.0)[:, None])
    power = tau * qd
    energy = _trapz(np.abs(power), dt)
    energy_signed = _trapz(power, dt)
    vel_peak = np.abs(qd).max(axis=1)
    acc_peak = np.abs(qdd).max(axis=1)
    E_ref = limits.e_ref if e_ref is None else np.broadcast_to(np.asarray(e_ref, float), np.shape(limits.tau_peak))
    w1, w2, w3 = weights
    D_raw = (w1 * peak / limits.tau_peak + w2 * rms / limits.tau_cont + w3 * energy / E_ref).sum(axis=1)
    v = {
        "peak_torque": peak > limits.tau_peak * (1 + tol),
        "rms_torque": rms > limits.tau_cont * (1 + tol),
        "velocity": vel_peak > limits.vel * (1 + tol),
        "acceleration": acc_peak > limits.acc * (1 + tol),
    }
    hard = np.zeros(len(dt), bool)
    for m in v.values():
        hard |= m.any(axis=1)
    return {"peak": peak, "rms": rms, "energy": energy, "energy_signed": energy_signed,
            "vel_peak": vel_peak, "acc_peak": acc_peak, "violations": v, "hard": hard,
            "D_raw": D_raw, "D": D_raw + PROHIBITIVE_PENALTY * hard, "duration": T}


@dataclass(frozen=True)
class ActuatorReport:
    """Per-joint actuator figures along one trajectory (the model's public joints, SI; ``n`` joints).

    peak, rms : (n,) N m; energy : (n,) J, ``int |tau qd| dt``; energy_signed : (n,) J;
    vel_peak, acc_peak : (n,); peak_margin, rms_margin, vel_margin, acc_margin : (n,)
    ``1 - value / limit`` (negative = violated); violations : tuple of one-line strings;
    D : dynamic penalty including the prohibitive term; D_raw : without it; hard_violation : bool.
    """

    peak: np.ndarray
    rms: np.ndarray
    energy: np.ndarray
    energy_signed: np.ndarray
    vel_peak: np.ndarray
    acc_peak: np.ndarray
    peak_margin: np.ndarray
    rms_margin: np.ndarray
    vel_margin: np.ndarray
    acc_margin: np.ndarray
    violations: tuple[str, ...]
    D: float
    D_raw: float
    hard_violation: bool
    duration: float
    limits: ActuatorLimits = field(repr=False)

    def __bool__(self) -> bool:
        """True when no hard limit is violated."""
        return not self.hard_violation

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        out: dict[str, Any] = {k: getattr(self, k).tolist() for k in _REPORT_KEYS}
        out.update(violations=list(self.violations), D=self.D, D_raw=self.D_raw,
                   hard_violation=self.hard_violation, duration=self.duration,
                   limits_status=dict(self.limits.status),
                   limits={k: getattr(self.limits, k).tolist() for k in _LIMIT_KEYS})
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "actuators") -> "ActuatorReport":
        """Inverse of :meth:`to_dict`; a missing key raises ``InputError`` naming it."""
        if not isinstance(data, dict):
            raise InputError(f"{where}: must be an object")

        def vec(d: dict, k: str, w: str, none_inf: bool = False) -> np.ndarray:
            if d.get(k) is None:
                raise InputError(f"{w}.{k}: missing")
            x = d[k]
            if none_inf and isinstance(x, list):  # an unknown torque limit is inf, written as null
                x = [np.inf if v is None else v for v in x]
            try:
                a = np.asarray(x, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"{w}.{k}: must be numbers") from None
            if a.shape != (n,):
                raise InputError(f"{w}.{k}: must have {n} values (one per joint), got shape {a.shape}")
            return a

        lim_d = data.get("limits")
        if not isinstance(lim_d, dict):
            raise InputError(f"{where}.limits: missing")
        n = int(np.size(lim_d.get("vel"))) if isinstance(lim_d.get("vel"), list) and lim_d["vel"] else 6
        limits = ActuatorLimits(**{k: vec(lim_d, k, f"{where}.limits", k.startswith("tau")) for k in _LIMIT_KEYS},
                                status=dict(data.get("limits_status") or {}))
        for k in ("D", "D_raw", "hard_violation", "duration"):
            if k not in data:
                raise InputError(f"{where}.{k}: missing")
        return cls(**{k: vec(data, k, where) for k in _REPORT_KEYS},
                   violations=tuple(str(v) for v in data.get("violations", ())), D=float(data["D"]),
                   D_raw=float(data["D_raw"]), hard_violation=bool(data["hard_violation"]),
                   duration=float(data["duration"]), limits=limits)


_LIMIT_KEYS = ("tau_peak", "tau_cont", "vel", "acc")
_REPORT_KEYS = ("peak", "rms", "energy", "energy_signed", "vel_peak", "acc_peak",
                "peak_margin", "rms_margin", "vel_margin", "acc_margin")


def actuator_report(
    t: Any,
    qd: Any,
    qdd: Any,
    tau: Any,
    limits: ActuatorLimits | None = None,
    weights: tuple[float, float, float] = WEIGHTS,
    e_ref: Any = None,
    tol: float = 1e-6,
) -> ActuatorReport:
    """Actuator report of one trajectory sampled uniformly at times ``t (K,)`` (``qd, qdd, tau (K, n)``, ``n``
    the joints of ``limits``; 6 without them)."""
    t = np.asarray(t, float)
    nj = 6 if limits is None else int(np.size(limits.tau_peak))
    arrs = []
    for name, a in (("qd", qd), ("qdd", qdd), ("tau", tau)):
        a = np.asarray(a, float)
        if a.shape != (len(t), nj):
            raise InputError(f"{name}: must have shape ({len(t)}, {nj}) like t, got {a.shape}")
        V.require_finite(a, name)
        arrs.append(a)
    if len(t) < 2:
        raise InputError(f"t: must have at least 2 samples, got {len(t)}")
    dts = np.diff(t)
    if np.any(dts <= 0) or np.ptp(dts) > 1e-6 * max(dts.mean(), 1e-300):
        raise InputError("t: must be uniformly spaced and increasing")
    lim = limits or default_actuator_limits()
    r = penalty_terms(np.array([dts.mean()]), arrs[0][None], arrs[1][None], arrs[2][None], lim,
                      weights, e_ref, tol)
    g = {k: v[0] for k, v in r.items() if k != "violations"}
    msgs = []
    for kind, mask in r["violations"].items():
        val, limv, unit = {"peak_torque": (g["peak"], lim.tau_peak, "N m"),
                           "rms_torque": (g["rms"], lim.tau_cont, "N m"),
                           "velocity": (g["vel_peak"], lim.vel, "rad/s"),
                           "acceleration": (g["acc_peak"], lim.acc, "rad/s^2")}[kind]
        for j in np.flatnonzero(mask[0]):
            msgs.append(f"{_label(int(j))}: {kind.replace('_', ' ')} {val[j]:.4g} {unit} exceeds limit {limv[j]:.4g}")
    return ActuatorReport(
        peak=g["peak"], rms=g["rms"], energy=g["energy"], energy_signed=g["energy_signed"],
        vel_peak=g["vel_peak"], acc_peak=g["acc_peak"],
        peak_margin=1 - g["peak"] / lim.tau_peak, rms_margin=1 - g["rms"] / lim.tau_cont,
        vel_margin=1 - g["vel_peak"] / lim.vel, acc_margin=1 - g["acc_peak"] / lim.acc,
        violations=tuple(msgs), D=float(g["D"]), D_raw=float(g["D_raw"]),
        hard_violation=bool(g["hard"]), duration=float(g["duration"]), limits=lim)
