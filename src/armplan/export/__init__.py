"""Exports of an :class:`~armplan.trajectory.Execution`: FANUC TP ASCII (.LS), CSV, ROS ``JointTrajectory``.

Every export writes the same checked motion (``armplan.trajectory.execute``): the .LS program its
waypoints (``FINE`` where it stops, ``CNTn`` where the blended corner was proven free), CSV and ROS its
samples. Files are in mm and degrees (ROS JSON in the message's SI units); readers parse them back.
Dicts appear only at the JSON edge: ``Execution.from_dict(plan["trajectory"])`` reads the JSON of
``armplan plan --json``.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

from .._io import prepare_output
from ..errors import unknown
from .csv_export import read_csv, to_csv
from .fanuc_ls import LSProgram, ls_text, parse_ls, read_ls, to_ls
from .ros import to_ros_json

__all__ = ["to_ls", "ls_text", "parse_ls", "read_ls", "LSProgram", "to_csv", "read_csv", "to_ros_json",
           "export_file", "FORMATS"]

FORMATS = ("ls", "csv", "ros-json")


def export_file(ex: Any, fmt: str, path: str | Path, name: str | None = None,
                joint_names: Sequence[str] | None = None) -> Path:
    """Write the execution ``ex`` as ``fmt`` (``ls``, ``csv`` or ``ros-json``) to ``path``; ``name`` is
    the .LS program name (default ``ARMPLAN``), ``joint_names`` the ROS names (default the robot's).
    Returns the path."""
    if fmt not in FORMATS:
        raise unknown("export format", fmt, FORMATS)
    if fmt == "ls":
        text = to_ls(ex, name or "ARMPLAN")
    elif fmt == "csv":
        text = to_csv(ex)
    else:
        text = json.dumps(to_ros_json(ex, joint_names=joint_names), indent=1) + "\n"
    out = prepare_output(path, "path")
    out.write_text(text, encoding="utf-8")
    return out
