"""What every exporter checks first: it was handed an :class:`~armplan.trajectory.Execution`."""
from __future__ import annotations

from typing import Any

from ..errors import InputError
from ..trajectory.execution import Execution


def execution(x: Any) -> Execution:
    """``x`` itself when it is an :class:`Execution`; a dict (the JSON form) is refused with the fix."""
    if isinstance(x, Execution):
        return x
    if isinstance(x, dict):
        raise InputError("execution: got a dict; exporters take an Execution (armplan.trajectory.execute(problem, "
                         "result), or Execution.from_dict(plan['trajectory']) for the JSON of 'armplan plan --json')")
    raise InputError(f"execution: must be an armplan.trajectory.Execution, got {type(x).__name__}")
