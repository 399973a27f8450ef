"""CSV export of an execution's samples: the robot's joint convention, degrees, units in every column name.

Columns ``t_s, q1_deg..qN_deg, qd1_deg_s.., qdd1_deg_s2.., jerk1_deg_s3.., tau1_Nm..tauN_Nm`` for the
robot's ``N`` joints; a prismatic joint ``j`` (a linear track) has ``qj_mm, qdj_mm_s, qddj_mm_s2, jerkj_mm_s3,
tauj_N`` instead (millimetres and newtons: degrees of a length would be a silent wrong answer): the samples of :attr:`Execution.samples` (every ``dt_s``, 10 ms), i.e. the checked motion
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
#: the same for a prismatic joint (m -> mm; its generalised force is a force)
_UNITS_PRISMATIC = {"q": ("mm", 1e3), "qd": ("mm_s", 1e3), "qdd": ("mm_s2", 1e3), "jerk": ("mm_s3", 1e3),
                    "tau": ("N", 1.0)}


def _cols(k: str, n: int, prismatic: tuple[int, ...] = ()) -> list[str]:
    return [f"{k}{j}_{(_UNITS_PRISMATIC if j - 1 in prismatic else _UNITS)[k][0]}" for j in range(1, n + 1)]


def _factors(k: str, n: int, prismatic: tuple[int, ...]) -> np.ndarray:
    return np.array([(_UNITS_PRISMATIC if j in prismatic else _UNITS)[k][1] for j in range(n)])


def to_csv(ex: Any, precision: int = 12) -> str:
    """CSV text of ``ex.samples`` (see the module docstring); ``precision`` significant digits."""
    e = execution(ex)
    s, pris = e.samples, e.prismatic
    n = s.q.shape[1]
    keys = [k for k in ("q", "qd", "qdd", "jerk", "tau") if getattr(s, k) is not None]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t_s"] + [c for k in keys for c in _cols(k, n, pris)])
    data = np.column_stack([s.t] + [getattr(s, k) * _factors(k, n, pris) for k in keys])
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
    pris = tuple(int(c[1:-3]) - 1 for c in head if c.startswith("q") and c.endswith("_mm") and c[1:-3].isdigit())
    n = sum(1 for c in head if c.startswith("q") and c.endswith("_deg") and c[1:-4].isdigit()) + len(pris)
    for k in _UNITS:
        cols = _cols(k, n, pris)
        if all(c in head for c in cols):
            out[k] = data[:, [head.index(c) for c in cols]] / _factors(k, n, pris)
    return out
