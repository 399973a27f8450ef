"""FANUC TP ASCII program (.LS) export and a reader for its ``/POS`` joint values.

Layout follows ``example-fanuc-program.LS`` (FANUC/RoboDK style): ``/PROG``, ``/ATTR`` header,
``/MN`` with ``UFRAME_NUM``/``UTOOL_NUM`` and one ``J P[i] v% CNTn`` per joint waypoint (``FINE``
on the first and last), ``/POS`` with ``J1..J6`` in **degrees, FANUC convention** (J3 includes the
J2/J3 interaction), ``/END``.

Speed %: with a ``trajectory`` in the result, move ``i`` (to ``P[i]``) gets
``ceil(100 * max over its segment of max_j |qd_j| / vmax_j)`` clipped to 1..100, i.e. the peak
joint speed of the planned timing as a fraction of the joint speed limit (the controller replans
its own timing; ``%`` only scales it). The segment of ``P[i]`` runs from the time of ``P[i-1]`` to
that of ``P[i]``: ``trajectory["knots"]`` when present, else the sample nearest to each waypoint,
searched forward in time. Without a trajectory, or with ``speed=``, one fixed percentage is used.
The first move (from wherever the robot stands) uses ``first_speed``.

Program names: uppercase letters, digits and ``_``, starting with a letter, at most
``max_name_length`` (default 8, the old-controller limit; RoboDK uses 10) characters.
"""
from __future__ import annotations

import math
import re
from datetime import datetime
from typing import Any

import numpy as np

from ..errors import InputError
from ..trajectory.limits import model_limits
from ._common import joint_path

_NAME = re.compile(r"^[A-Z][A-Z0-9_]*$")
_POS_BLOCK = re.compile(r"P\[(\d+)\]\s*\{(.*?)\};", re.S)
_JVAL = re.compile(r"J([1-6])\s*=\s*([-+0-9.eE]+)\s*deg")


def _check_name(name: str, max_len: int) -> str:
    n = str(name).upper()
    if not _NAME.match(n):
        raise InputError(f"name: must start with a letter and use only A-Z, 0-9 and _, got {name!r}")
    if len(n) > max_len:
        raise InputError(f"name: at most {max_len} characters, got {len(n)} ({name!r})")
    return n


def _knot_indices(Q: np.ndarray, t: np.ndarray, q: np.ndarray, knots: Any) -> np.ndarray:
    if knots is not None:
        kt = np.asarray(knots, float)
        if kt.shape != (len(Q),):
            raise InputError(f"result.trajectory.knots: must have {len(Q)} values, got shape {kt.shape}")
        return np.clip(np.searchsorted(t, kt - 1e-9), 0, len(t) - 1)
    idx = np.zeros(len(Q), dtype=int)
    start = 0
    for k in range(len(Q)):
        d = np.linalg.norm(q[start:] - Q[k], axis=1)
        idx[k] = start + int(np.argmin(d))
        start = idx[k]
    return idx


def _speeds(result: dict, Q: np.ndarray, vmax: np.ndarray) -> list[int] | None:
    tr = result.get("trajectory")
    if not isinstance(tr, dict) or "q" not in tr or "t" not in tr:
        return None
    from ._common import trajectory
    d = trajectory(result)
    t, q = d["t"], d["q"]
    qd = d.get("qd")
    if qd is None:
        qd = np.gradient(q, t, axis=0)
    idx = _knot_indices(Q, t, q, tr.get("knots"))
    ratio = np.abs(qd) / vmax
    out = []
    for k in range(1, len(Q)):
        a, b = idx[k - 1], max(idx[k], idx[k - 1])
        r = float(ratio[a:b + 1].max()) if b >= a else 0.0
        out.append(int(min(100, max(1, math.ceil(100 * r - 1e-9)))))
    return out


def to_ls(
    result: dict[str, Any],
    name: str = "ARMPLAN",
    *,
    comment: str = "armplan",
    speed: int | None = None,
    first_speed: int = 50,
    cnt: int = 100,
    uframe: int = 0,
    utool: int = 1,
    model: Any = None,
    timestamp: datetime | None = None,
    max_name_length: int = 8,
) -> str:
    """FANUC TP ASCII program with one joint move per waypoint of ``result["joint_path"]``.

    Parameters
    ----------
    result : dict with ``joint_path`` (FANUC convention, rad) and optionally ``trajectory``
    name : program name (uppercased; see module docstring for the rules)
    comment : header comment, at most 16 characters
    speed : fixed joint speed % (1..100) for every move after the first; default derived from the
        trajectory (100 % without one)
    first_speed : % of the first move (to P[1])
    cnt : CNT value 0..100 of the intermediate moves (first and last are FINE)
    model : robot model whose joint limits are checked (reference limits when None)
    timestamp : CREATE/MODIFIED date (default: now)
    """
    Q = joint_path(result)
    pname = _check_name(name, int(max_name_length))
    if len(comment) > 16 or '"' in comment:
        raise InputError(f"comment: at most 16 characters without '\"', got {comment!r}")
    for label, v, lo, hi in (("first_speed", first_speed, 1, 100), ("cnt", cnt, 0, 100)) + (
            (("speed", speed, 1, 100),) if speed is not None else ()):
        if not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
            raise InputError(f"{label}: must be an integer {lo}..{hi}, got {v!r}")
    lim = model_limits(model)
    tol = 1e-9
    for k in range(len(Q)):
        for j in range(6):
            if not lim.pos_min[j] - tol <= Q[k, j] <= lim.pos_max[j] + tol:
                raise InputError(f"result.joint_path[{k}][{j}]: J{j + 1} = {math.degrees(Q[k, j]):.3f} deg "
                                 f"is outside the joint limits [{math.degrees(lim.pos_min[j]):.1f}, "
                                 f"{math.degrees(lim.pos_max[j]):.1f}] deg")
        if len(lim.coupled):
            c = lim.coupled @ Q[k]
            if np.any(c < lim.coupled_lower - tol) or np.any(c > lim.coupled_upper + tol):
                raise InputError(f"result.joint_path[{k}]: coupled limit (J2+J3) violated")
    n = len(Q)
    if speed is not None:
        speeds = [int(speed)] * (n - 1)
    else:
        speeds = _speeds(result, Q, lim.vel) or [100] * (n - 1)
    ts = (timestamp or datetime.now()).strftime("DATE %y-%m-%d  TIME %H:%M:%S")
    mn = [f"{1:4d}:  UFRAME_NUM={int(uframe)} ;", f"{2:4d}:  UTOOL_NUM={int(utool)} ;"]
    for i in range(n):
        v = first_speed if i == 0 else speeds[i - 1]
        term = "FINE" if i in (0, n - 1) else f"CNT{int(cnt)}"
        mn.append(f"{len(mn) + 1:4d}:J P[{i + 1}] {v}% {term}    ;")
    lines = [
        f"/PROG  {pname}", "/ATTR", "OWNER\t\t= MNEDITOR;", f'COMMENT\t\t= "{comment}";', "PROG_SIZE\t= 0;",
        f"CREATE\t\t= {ts};", f"MODIFIED\t= {ts};", "FILE_NAME\t= ;", "VERSION\t\t= 0;",
        f"LINE_COUNT\t= {len(mn)};", "MEMORY_SIZE\t= 0;", "PROTECT\t\t= READ_WRITE;",
        "TCD:  STACK_SIZE\t= 0,", "      TASK_PRIORITY\t= 50,", "      TIME_SLICE\t= 0,",
        "      BUSY_LAMP_OFF\t= 0,", "      ABORT_REQUEST\t= 0,", "      PAUSE_REQUEST\t= 0;",
        "DEFAULT_GROUP\t= 1,*,*,*,*;", "CONTROL_CODE\t= 00000000 00000000;", "/MN", *mn, "/POS",
    ]
    deg = np.degrees(Q)
    for i in range(n):
        d = [0.0 if abs(x) < 5e-4 else x for x in deg[i]]  # no "-0.000"
        lines += [f"P[{i + 1}]{{", "   GP1:", f"\tUF : {int(uframe)}, UT : {int(utool)},\t",
                  "\t" + ",\t".join(f"J{j + 1}= {d[j]:10.3f} deg" for j in range(3)) + ",",
                  "\t" + ",\t".join(f"J{j + 1}= {d[j]:10.3f} deg" for j in range(3, 6)),
                  "};"]
    lines.append("/END")
    return "\n".join(lines) + "\n"


def read_ls(text: str) -> np.ndarray:
    """Joint values (rad, FANUC convention) of the ``P[i]`` blocks of an .LS program, ``(n, 6)``, by index."""
    if "/POS" not in text:
        raise InputError("ls: no /POS section")
    pos = text.split("/POS", 1)[1]
    blocks = _POS_BLOCK.findall(pos)
    if not blocks:
        raise InputError("ls: no P[i]{...}; blocks in /POS")
    out = {}
    for idx, body in blocks:
        vals = dict((int(j), float(v)) for j, v in _JVAL.findall(body))
        if sorted(vals) != [1, 2, 3, 4, 5, 6]:
            raise InputError(f"ls: P[{idx}] must give J1..J6 in deg, got {sorted(vals)}")
        out[int(idx)] = [math.radians(vals[j]) for j in range(1, 7)]
    return np.array([out[k] for k in sorted(out)])
