"""ROS ``trajectory_msgs/JointTrajectory`` of an execution, as a JSON-ready dict (URDF joint convention).

The message's own units (REP 103): rad, rad/s, rad/s^2, N m; this is the one export in SI, because the
message type defines them. Positions, velocities and accelerations are the URDF joint values: the
execution's values mapped by the robot model's own ``joint_map`` (:meth:`Execution.to_chain
<armplan.trajectory.Execution.to_chain>`, carried by the execution and its JSON): for the bundled FANUC models
``j3 = J2 + J3`` (linear, so also for rates), for a robot loaded from a URDF the identity (its values are URDF
values already). Torques about the execution's joints are mapped to the URDF joints by virtual work
(FANUC: ``tau3_u = tau_J3``, ``tau2_u = tau_J2 - tau_J3``; identity otherwise). Any number of joints.
``time_from_start`` is ``builtin_interfaces/Duration`` ``{sec, nanosec}`` (ROS 2). Joint
names default to the execution's (the robot's URDF names).
"""
from __future__ import annotations

from typing import Any, Sequence

from ..errors import InputError
from ._common import execution


def _duration(t: float) -> dict[str, int]:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def to_ros_json(ex: Any, frame_id: str = "base_link", joint_names: Sequence[str] | None = None) -> dict[str, Any]:
    """``trajectory_msgs/JointTrajectory`` dict of ``ex.samples`` (see the module docstring)."""
    ex = execution(ex)
    s = ex.samples
    names = list(ex.joint_names if joint_names is None else joint_names)
    n = ex.dof
    if len(names) != n or len(set(names)) != n or not all(isinstance(x, str) and x for x in names):
        raise InputError(f"joint_names: must be {n} distinct non-empty names (the robot's joints), got {names!r}")
    conv = {"positions": ex.to_chain(s.q), "velocities": ex.to_chain(s.qd), "accelerations": ex.to_chain(s.qdd)}
    if s.tau is not None:
        conv["effort"] = ex.torques_to_chain(s.tau)
    points = []
    for i, t in enumerate(s.t):
        pt = {k: [float(x) for x in v[i]] for k, v in conv.items()}
        pt.setdefault("effort", [])
        pt["time_from_start"] = _duration(float(t - s.t[0]))
        points.append(pt)
    return {"header": {"frame_id": frame_id, "stamp": {"sec": 0, "nanosec": 0}},
            "joint_names": names, "points": points}
