"""CSV export of a sampled trajectory (FANUC joint convention, SI units in the header)."""
from __future__ import annotations

import csv
import io
from typing import Any

import numpy as np

from ..errors import InputError
from ._common import trajectory

_UNITS = {"q": "rad", "qd": "rad_s", "qdd": "rad_s2", "tau": "Nm"}


def _header(keys: list[str]) -> list[str]:
    return ["t_s"] + [f"{k}{j}_{_UNITS[k]}" for k in keys for j in range(1, 7)]


def to_csv(result: dict[str, Any], precision: int = 10) -> str:
    """CSV text: ``t_s, q1_rad..q6_rad, qd1_rad_s.., qdd1_rad_s2.., tau1_Nm..`` (columns present in
    ``result["trajectory"]``; ``q`` and ``t`` required). Joint values are FANUC convention."""
    tr = trajectory(result)
    keys = [k for k in ("q", "qd", "qdd", "tau") if k in tr]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_header(keys))
    data = np.column_stack([tr["t"]] + [tr[k] for k in keys])
    fmt = f"{{:.{int(precision)}g}}"
    for row in data:
        w.writerow([fmt.format(x) for x in row])
    return buf.getvalue()


def read_csv(text: str) -> dict[str, np.ndarray]:
    """Parse :func:`to_csv` output back to ``{"t": (K,), "q": (K, 6), ...}``."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise InputError("csv: empty")
    head = rows[0]
    if not head or head[0] != "t_s":
        raise InputError(f"csv: first column must be 't_s', got {head[:1]}")
    keys = []
    for k in ("q", "qd", "qdd", "tau"):
        cols = [f"{k}{j}_{_UNITS[k]}" for j in range(1, 7)]
        if all(c in head for c in cols):
            keys.append((k, [head.index(c) for c in cols]))
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float).reshape(-1, len(head))
    except ValueError as e:
        raise InputError(f"csv: non-numeric value ({e})") from None
    out = {"t": data[:, 0]}
    for k, idx in keys:
        out[k] = data[:, idx]
    return out
