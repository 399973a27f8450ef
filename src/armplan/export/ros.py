"""ROS ``trajectory_msgs/JointTrajectory`` as a JSON-ready dict (URDF joint convention).

Positions, velocities and accelerations are converted from FANUC to URDF convention
(``j3 = J2 + J3``, linear, so also for rates); torques about the FANUC joints are mapped to the URDF
joints by virtual work (``tau3_u = tau_J3``, ``tau2_u = tau_J2 - tau_J3``). ``time_from_start`` is
``builtin_interfaces/Duration`` ``{sec, nanosec}`` (ROS 2).
"""
from __future__ import annotations

from typing import Any


from ..robot.dynamics import fanuc_to_urdf, torque_fanuc_to_urdf
from ._common import trajectory

JOINT_NAMES = ["J1", "J2", "J3", "J4", "J5", "J6"]


def _duration(t: float) -> dict[str, int]:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def to_ros_json(result: dict[str, Any], frame_id: str = "base_link",
                joint_names: list[str] | None = None) -> dict[str, Any]:
    """``trajectory_msgs/JointTrajectory`` dict from ``result["trajectory"]`` (see module docstring)."""
    tr = trajectory(result)
    names = list(joint_names or JOINT_NAMES)
    conv = {"positions": fanuc_to_urdf(tr["q"])}
    if "qd" in tr:
        conv["velocities"] = fanuc_to_urdf(tr["qd"])
    if "qdd" in tr:
        conv["accelerations"] = fanuc_to_urdf(tr["qdd"])
    if "tau" in tr:
        conv["effort"] = torque_fanuc_to_urdf(tr["tau"])
    points = []
    for i, t in enumerate(tr["t"]):
        pt = {k: [float(x) for x in v[i]] for k, v in conv.items()}
        for k in ("positions", "velocities", "accelerations", "effort"):
            pt.setdefault(k, [])
        pt["time_from_start"] = _duration(float(t - tr["t"][0]))
        points.append(pt)
    return {"header": {"frame_id": frame_id, "stamp": {"sec": 0, "nanosec": 0}},
            "joint_names": names, "points": points}
