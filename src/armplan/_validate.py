"""Field validation shared by the file loaders (worlds, robot models).

Every check raises the loader's own error class with a one-line message that names the field and
the problem, ``<where>: <problem>, got <value>``.
"""
from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from .errors import ArmplanError, InputError, did_you_mean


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


class _Constant(Exception):
    pass


def _reject_constant(name: str) -> float:
    # Python's json accepts NaN/Infinity, which JSON does not: report them instead
    raise _Constant(name)


def loads_json(err: type[ArmplanError], text: str, label: str) -> Any:
    """Parse strict JSON (no NaN/Infinity); errors name ``label`` and the position."""
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as e:
        raise err(f"{label}: not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from None
    except _Constant as e:
        raise err(f"{label}: not valid JSON ({e} is not a JSON number)") from None


def require_finite(a: np.ndarray, name: str) -> np.ndarray:
    """Raise ``InputError`` naming the first non-finite entry, e.g. ``q[3][2]: must be finite, got nan``."""
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise InputError(f"{name}{''.join(f'[{i}]' for i in idx)}: must be finite, got {a[idx]}")
    return a
