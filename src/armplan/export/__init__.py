"""Exports of planning results: FANUC TP ASCII (.LS), CSV, ROS ``trajectory_msgs/JointTrajectory``.

All take a JSON-style result dict with ``joint_path`` (list of 6-vectors, FANUC convention, rad)
and, where needed, ``trajectory`` = ``{"t", "q", "qd", "qdd", "tau"}`` (s, rad, rad/s, rad/s^2,
N m about the FANUC joints). Readers parse the files back for round-trip checks.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import unknown
from .csv_export import read_csv, to_csv
from .fanuc_ls import read_ls, to_ls
from .ros import to_ros_json

__all__ = ["to_ls", "read_ls", "to_csv", "read_csv", "to_ros_json", "export_file", "FORMATS"]

FORMATS = ("ls", "csv", "ros-json")


def export_file(result: dict[str, Any], fmt: str, path: str | Path, name: str | None = None) -> Path:
    """Write ``result`` as ``fmt`` (``ls``, ``csv`` or ``ros-json``) to ``path``; ``name`` is the
    .LS program name (default ``ARMPLAN``). Returns the path."""
    if fmt not in FORMATS:
        raise unknown("export format", fmt, FORMATS)
    if fmt == "ls":
        text = to_ls(result, name or "ARMPLAN")
    elif fmt == "csv":
        text = to_csv(result)
    else:
        text = json.dumps(to_ros_json(result), indent=1) + "\n"
    out = Path(path)
    out.write_text(text, encoding="utf-8")
    return out
