"""Shared validation of result dicts for the exporters."""
from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from .. import _validate as V

TRAJ_KEYS = ("t", "q", "qd", "qdd", "tau")


def joint_path(result: Any) -> np.ndarray:
    """``result["joint_path"]`` as a finite ``(n, 6)`` array (n >= 1)."""
    if not isinstance(result, dict) or "joint_path" not in result:
        raise InputError("result.joint_path: missing (a list of 6-vectors, FANUC convention, rad)")
    try:
        Q = np.asarray(result["joint_path"], dtype=float)
    except (TypeError, ValueError):
        raise InputError("result.joint_path: must be a list of 6 numbers per waypoint") from None
    if Q.ndim != 2 or Q.shape[1] != 6 or len(Q) < 1:
        raise InputError(f"result.joint_path: must have shape (n, 6), got {Q.shape}")
    V.require_finite(Q, "result.joint_path")
    return Q


def trajectory(result: Any, required: tuple[str, ...] = ("t", "q")) -> dict[str, np.ndarray]:
    """``result["trajectory"]`` as arrays; ``t (K,)`` increasing, the others ``(K, 6)``."""
    if not isinstance(result, dict) or not isinstance(result.get("trajectory"), dict):
        raise InputError("result.trajectory: missing (an object with t, q, qd, qdd, tau)")
    tr = result["trajectory"]
    out: dict[str, np.ndarray] = {}
    for k in TRAJ_KEYS:
        if k not in tr or tr[k] is None:
            if k in required:
                raise InputError(f"result.trajectory.{k}: missing")
            continue
        a = np.asarray(tr[k], dtype=float)
        out[k] = a
    t = out["t"]
    if t.ndim != 1 or len(t) < 1:
        raise InputError(f"result.trajectory.t: must be a list of times, got shape {t.shape}")
    if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise InputError("result.trajectory.t: must be finite and strictly increasing")
    for k, a in out.items():
        if k == "t":
            continue
        if a.shape != (len(t), 6):
            raise InputError(f"result.trajectory.{k}: must have shape ({len(t)}, 6), got {a.shape}")
        V.require_finite(a, f"result.trajectory.{k}")
    return out
