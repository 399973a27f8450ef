"""CSV export of an execution's samples: the robot's joint convention, degrees, units in every column name.

Columns ``t_s, q1_deg..qN_deg, qd1_deg_s.., qdd1_deg_s2.., jerk1_deg_s3.., tau1_Nm..tauN_Nm`` for the
robot's ``N`` joints: the samples of :attr:`Execution.samples` (every ``dt_s``, 10 ms), i.e. the checked motion
itself, in the execution's joint convention (:attr:`Execution.convention`: FANUC for the bundled models, J3 from
the horizontal; URDF values for a robot loaded from a URDF). The reader converts back to SI (rad, rad/s, ...),
so a read-back compares with the execution directly.
"""
from __future__ import annotations

import csv
import io
from typing import Any

import numpy as np

from ..errors import InputError
from ._common import execution

#: column unit suffix and the factor from SI to the file's unit
_UNITS = {"q": ("deg", 180 / np.pi), "qd": ("deg_s", 180 / np.pi), "qdd": ("deg_s2", 180 / np.pi),
          "jerk": ("deg_s3", 180 / np.pi), "tau": ("Nm", 1.0)}


def _cols(k: str, n: int) -> list[str]:
    return [f"{k}{j}_{_UNITS[k][0]}" for j in range(1, n + 1)]


def to_csv(ex: Any, precision: int = 12) -> str:
    """CSV text of ``ex.samples`` (see the module docstring); ``precision`` significant digits."""
    s = execution(ex).samples
    keys = [k for k in ("q", "qd", "qdd", "jerk", "tau") if getattr(s, k) is not None]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t_s"] + [c for k in keys for c in _cols(k, s.q.shape[1])])
    data = np.column_stack([s.t] + [getattr(s, k) * _UNITS[k][1] for k in keys])
    fmt = f"{{:.{int(precision)}g}}"
    for row in data:
        w.writerow([fmt.format(x) for x in row])
    return buf.getvalue()


def read_csv(text: str) -> dict[str, np.ndarray]:
    """Parse :func:`to_csv` output back to SI ``{"t": (K,), "q": (K, N) rad, "qd", "qdd", "jerk", "tau"}``."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise InputError("csv: empty")
    head = rows[0]
    if not head or head[0] != "t_s":
        raise InputError(f"csv: first column must be 't_s', got {head[:1]}")
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float).reshape(-1, len(head))
    except ValueError as e:
        raise InputError(f"csv: non-numeric value ({e})") from None
    out = {"t": data[:, 0]}
    n = sum(1 for c in head if c.startswith("q") and c.endswith("_deg") and c[1:-4].isdigit())
    for k in _UNITS:
        cols = _cols(k, n)
        if all(c in head for c in cols):
            out[k] = data[:, [head.index(c) for c in cols]] / _UNITS[k][1]
    return out
