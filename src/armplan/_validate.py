"""Field validation shared by the file loaders (worlds, robot models).

Every check raises the loader's own error class with a one-line message that names the field and
the problem, ``<where>: <problem>, got <value>``.
"""
from __future__ import annotations

import json
import math
from typing import Any

from .errors import ArmplanError, did_you_mean


def short(v: Any) -> str:
    """A value as it appears in a message: JSON, cut to 60 characters (non-finite floats as repr)."""
    try:
        s = json.dumps(v) if not isinstance(v, float) or math.isfinite(v) else repr(v)
    except (TypeError, ValueError):
        s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def fail(err: type[ArmplanError], where: str, problem: str, got: Any = None, show_got: bool = True) -> ArmplanError:
    return err(f"{where}: {problem}" + (f", got {short(got)}" if show_got else ""))


def number(err: type[ArmplanError], v: Any, where: str, positive: bool = False, nonneg: bool = False) -> float:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if not ok or (positive and v <= 0) or (nonneg and v < 0):
        raise fail(err, where, "must be a finite number" + (" > 0" if positive else " >= 0" if nonneg else ""), v)
    return float(v)


def string(err: type[ArmplanError], v: Any, where: str) -> str:
    if not isinstance(v, str):
        raise fail(err, where, "must be a string", v)
    return v


def keys(err: type[ArmplanError], obj: dict, where: str, required: tuple, optional: tuple = ()) -> None:
    """Required keys present; no unknown keys except ``x-`` extensions (with a did-you-mean)."""
    for k in required:
        if k not in obj:
            raise err(f"{where}.{k}: missing required key")
    allowed = set(required) | set(optional)
    for k in obj:
        if k not in allowed and not str(k).startswith("x-"):
            raise err(f"{where}.{k}: unknown key{did_you_mean(k, allowed)}; "
                      f"allowed: {', '.join(sorted(allowed))} (or an 'x-' extension)")
