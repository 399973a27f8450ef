"""One conversion to JSON-ready values, used at every JSON edge (results, executions, the CLI)."""
from __future__ import annotations

import enum
import math
from typing import Any

import numpy as np


def jsonable(x: Any) -> Any:
    """Arrays to lists, numpy scalars to Python, non-finite floats to ``None``, enums to their value."""
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, enum.Enum):
        return x.value
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if hasattr(x, "value") and isinstance(getattr(x, "value"), str):  # str-valued enum-likes
        return x.value
    return x
