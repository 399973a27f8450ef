"""ROS ``trajectory_msgs/JointTrajectory`` of an execution, as a JSON-ready dict (URDF joint convention).

The message's own units (REP 103): rad, rad/s, rad/s^2, N m; this is the one export in SI, because the
message type defines them. Positions, velocities and accelerations are converted from FANUC to URDF
convention with the robot model's map (``j3 = J2 + J3``, linear, so also for rates); torques about the
FANUC joints are mapped to the URDF joints by virtual work (``tau3_u = tau_J3``, ``tau2_u = tau_J2 -
tau_J3``). ``time_from_start`` is ``builtin_interfaces/Duration`` ``{sec, nanosec}`` (ROS 2). Joint
names default to the execution's (the robot's URDF names).
"""
from __future__ import annotations

from typing import Any, Sequence

from ..errors import InputError
from ..robot.dynamics import fanuc_to_urdf, torque_fanuc_to_urdf
from ._common import execution


def _duration(t: float) -> dict[str, int]:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def to_ros_json(ex: Any, frame_id: str = "base_link", joint_names: Sequence[str] | None = None) -> dict[str, Any]:
    """``trajectory_msgs/JointTrajectory`` dict of ``ex.samples`` (see the module docstring)."""
    ex = execution(ex)
    s = ex.samples
    names = list(ex.joint_names if joint_names is None else joint_names)
    if len(names) != 6 or len(set(names)) != 6 or not all(isinstance(n, str) and n for n in names):
        raise InputError(f"joint_names: must be 6 distinct non-empty names, got {names!r}")
    conv = {"positions": fanuc_to_urdf(s.q), "velocities": fanuc_to_urdf(s.qd),
            "accelerations": fanuc_to_urdf(s.qdd)}
    if s.tau is not None:
        conv["effort"] = torque_fanuc_to_urdf(s.tau)
    points = []
    for i, t in enumerate(s.t):
        pt = {k: [float(x) for x in v[i]] for k, v in conv.items()}
        pt.setdefault("effort", [])
        pt["time_from_start"] = _duration(float(t - s.t[0]))
        points.append(pt)
    return {"header": {"frame_id": frame_id, "stamp": {"sec": 0, "nanosec": 0}},
            "joint_names": names, "points": points}
