"""Converters from other tools' formats into armplan worlds (``armplan convert``).

* :mod:`.moveit` -- a MoveIt planning scene + motion plan request (YAML) -> ``armplan-world/2``.
"""
from __future__ import annotations

from .moveit import convert as convert_moveit
from .moveit import convert_files as convert_moveit_files

__all__ = ["convert_moveit", "convert_moveit_files"]
