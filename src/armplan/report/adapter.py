"""The one place that reads the JSON of ``armplan plan --json`` (docs/plan-json.md).

Everything the reports draw comes through :func:`plan_view`, so a change of that JSON's layout
touches this file only. Keys are read defensively: a key that is missing gives ``None`` (the
report then says what it cannot show) rather than an error, except the few without which there
is nothing to draw (the world).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ArmplanError, InputError


@dataclass(frozen=True)
class PlanView:
    """What a plan report needs, in the world file's units (mm for arm worlds) and SI otherwise.

    ``path`` and ``reference_path`` are ``(n, dim)`` in file units; trajectory arrays are SI
    (s, rad, rad/s, rad/s^2, rad/s^3, N m), FANUC joint convention.
    """

    world: Any
    planner: str
    success: bool
    status: str
    message: str
    path: np.ndarray | None
    length: float | None
    seed: Any = None
    time_s: float | None = None
    history: np.ndarray | None = None
    joint_path: np.ndarray | None = None
    clearance_mm: float | None = None
    t: np.ndarray | None = None
    q: np.ndarray | None = None
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None
    jerk: np.ndarray | None = None
    tau: np.ndarray | None = None
    trajectory_mode: str | None = None
    payload_kg: float | None = None
    tau_peak: np.ndarray | None = None
    executed_clearance_mm: float | None = None
    raw: dict = field(default_factory=dict, repr=False)


def _get(d: Any, *keys: str) -> Any:
    """``d[k1][k2]...`` or None when any level is missing or not a dict."""
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def _arr(v: Any, name: str, ndim: int | None = None) -> np.ndarray | None:
    if v is None:
        return None
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: must be an array of numbers") from None
    if ndim is not None and a.ndim != ndim:
        raise InputError(f"{name}: must be {ndim}-D, got shape {a.shape}")
    return a


def plan_view(data: dict[str, Any], world: Any = None) -> PlanView:
    """Read the dict of ``armplan plan --json``; ``world`` (World, file or bundled name) overrides
    ``data["world"]``, which names a bundled world or a world file."""
    from ..world import World, load_world

    if not isinstance(data, dict):
        raise InputError("plan JSON: must be an object (the output of 'armplan plan --json')")
    if isinstance(world, World):
        w = world
    else:
        name = world if world is not None else (_get(data, "world", "name") or data.get("world"))
        if not isinstance(name, str):
            raise InputError("world: the plan JSON names no world; pass --world FILE")
        try:
            w = load_world(name)
        except ArmplanError as e:
            raise InputError(f"{e} (the plan JSON names world {name!r}; pass --world FILE)") from None
    # the trajectory may sit at the top level (today) or under an execution object (retyped JSON)
    traj = data.get("trajectory") or _get(data, "execution", "trajectory") or _get(data, "execution", "samples")
    if not isinstance(traj, dict):
        traj = None
    t = _arr(_get(traj, "t"), "trajectory.t", 1)
    q = _arr(_get(traj, "q"), "trajectory.q", 2)
    if t is not None and q is not None and len(t) != len(q):
        raise InputError(f"trajectory.q: {len(q)} rows for {len(t)} times")
    tau = _arr(_get(traj, "tau"), "trajectory.tau", 2)
    if tau is None:
        tau = _arr(_get(data, "execution", "torques"), "execution.torques", 2)
    act = _get(traj, "actuators") or _get(data, "execution", "actuators") or {}
    length = data.get("length")
    path = _arr(data.get("path"), "path", 2)
    if path is not None and path.shape[1] != w.dim:
        raise InputError(f"path: points of dimension {path.shape[1]} for the {w.dim}-D world '{w.name}'")
    return PlanView(
        world=w, planner=str(data.get("planner", "?")), success=bool(data.get("success", path is not None)),
        status=str(data.get("status", "")), message=str(data.get("message", "")),
        path=path, length=None if length is None else float(length), seed=data.get("seed"),
        time_s=data.get("time_s"), history=_arr(data.get("history"), "history", 1),
        joint_path=_arr(data.get("joint_path"), "joint_path", 2),
        clearance_mm=data.get("clearance_mm"),
        t=t, q=q, qd=_arr(_get(traj, "qd"), "trajectory.qd", 2), qdd=_arr(_get(traj, "qdd"), "trajectory.qdd", 2),
        jerk=_arr(_get(traj, "jerk"), "trajectory.jerk", 2), tau=tau,
        trajectory_mode=_get(traj, "mode"), payload_kg=_get(traj, "payload_kg"),
        tau_peak=_arr(_get(act, "limits", "tau_peak"), "actuators.limits.tau_peak", 1),
        executed_clearance_mm=_get(traj, "clearance_mm") if _get(traj, "clearance_mm") is not None
        else _get(traj, "metrics", "clearance_mm"),
        raw=data,
    )
