"""FANUC TP ASCII program (.LS) of an :class:`~armplan.trajectory.Execution`, and a reader.

Layout follows ``example-fanuc-program.LS`` (FANUC/RoboDK style): ``/PROG``, ``/ATTR`` header,
``/MN`` with remarks (``! ...``: world, seed, planner, margin, clearance, tool and user frame),
``UFRAME_NUM``/``UTOOL_NUM`` and one ``J P[i] v% FINE|CNTn`` per waypoint of the execution, ``/POS``
with ``J1..J6`` in **degrees, FANUC convention** (J3 includes the J2/J3 interaction), ``/END``.

One motion: the points are the execution's ``waypoints`` (the points its timed motion passes
through), ``FINE`` exactly where the execution stops and ``CNTn`` where it blends, with ``n`` the
largest blend proven free (:mod:`armplan.trajectory.blend`). A joint move is joint-interpolated, so
between points the robot follows the same joint-space chords the execution was checked on.

Frames: ``UFRAME_NUM`` and ``UTOOL_NUM`` (and ``UF``/``UT`` of every position) are the numbers of the
world file's ``user_frame`` and ``tool``; without them UFRAME 0 (WORLD) and UTOOL 1 with its TCP on
the flange. Joint positions do not depend on the frames; the numbers (and the TCP and frame values in
the remarks) tell the programmer which controller frames the program assumes.

Speed %: move ``i`` (to ``P[i]``) gets ``ceil(100 * max over its stretch of max_j |qd_j| / vmax_j)``
clipped to 1..100, the peak joint speed of the execution between ``P[i-1]`` and ``P[i]`` (its
``waypoint_times``) as a fraction of the joint speed limit (the controller replans its own timing;
``%`` only scales it). ``speed=`` sets one fixed percentage. The first move (from wherever the robot
stands) uses ``first_speed``.

Robots: only FANUC models in FANUC joint convention (the bundled 6R models). Any other robot (a URDF
model, a UR5, a 7-axis arm) is refused with one line naming ``--format``: a TP program of URDF joint values
would be a wrong program on a FANUC controller, and other vendors' controllers do not read .LS.

Program names: uppercase letters, digits and ``_``, starting with a letter, at most
``max_name_length`` (default 8, the old-controller limit; RoboDK uses 10) characters. Remarks are
at most 32 characters (the TP comment limit).
"""
from __future__ import annotations

import math
import re
from datetime import datetime
from typing import Any, NamedTuple, Sequence

import numpy as np

from ..errors import InputError
from ..trajectory.execution import CONVENTION
from ._common import execution

_NAME = re.compile(r"^[A-Z][A-Z0-9_]*$")
_POS_BLOCK = re.compile(r"P\[(\d+)\]\s*\{(.*?)\};", re.S)
_JVAL = re.compile(r"J([1-6])\s*=\s*([-+0-9.eE]+)\s*deg")
_MOVE = re.compile(r"^\s*\d+:J P\[(\d+)\] (\d+)% (FINE|CNT\d+)\s*;\s*$")
_REMARK = re.compile(r"^\s*\d+:\s+!(.*?) ;\s*$")
_FRAME_NUM = re.compile(r"^\s*\d+:\s+(UFRAME|UTOOL)_NUM=(\d+) ;\s*$")
REMARK_MAX = 32


class LSProgram(NamedTuple):
    """What :func:`parse_ls` reads back: ``points (n, 6)`` rad (FANUC), per move ``speeds`` (%) and
    ``terms`` (``FINE`` / ``CNTn``), ``uframe``, ``utool``, ``comment`` and the ``remarks``."""

    points: np.ndarray
    speeds: list[int]
    terms: list[str]
    uframe: int
    utool: int
    comment: str
    remarks: list[str]


def _check_name(name: str, max_len: int) -> str:
    n = str(name).upper()
    if not _NAME.match(n):
        raise InputError(f"name: must start with a letter and use only A-Z, 0-9 and _, got {name!r}")
    if len(n) > max_len:
        raise InputError(f"name: at most {max_len} characters, got {len(n)} ({name!r})")
    return n


def _pct(r: float) -> int:
    return int(min(100, max(1, math.ceil(100 * r - 1e-9))))


def _speeds(ex: Any, vmax: np.ndarray) -> list[int]:
    """Peak ``|qd| / vmax`` of each move, from the samples between the waypoint times (ends included)."""
    t, qd = ex.samples.t, ex.samples.qd
    ratio = (np.abs(qd) / vmax).max(axis=1)
    k = np.clip(np.searchsorted(t, ex.waypoint_times - 1e-9), 0, len(t) - 1)
    return [_pct(float(ratio[k[i - 1]:max(k[i], k[i - 1]) + 1].max())) for i in range(1, len(k))]


def _remarks(ex: Any) -> list[str]:
    def mm(v: np.ndarray) -> str:
        return ",".join(f"{x * 1e3:.1f}" for x in v)

    def deg(v: np.ndarray) -> str:
        return ",".join(f"{math.degrees(x):.1f}" for x in v)

    tool, uf = ex.tool, ex.user_frame
    out = [f"armplan {ex.world}", f"seed {ex.seed} {ex.planner or ''}".rstrip(),
           f"margin {ex.margin_m * 1e3:.1f} mm", f"clearance {ex.clearance_m * 1e3:.1f} mm",
           f"UT{tool.number} " + ("from world file" if ex.tool_given else "default, flange"),
           f"UT{tool.number} TCP {mm(tool.xyz)} mm", f"UT{tool.number} WPR {deg(tool.wpr)} deg",
           f"UF{uf.number} " + ("from world file" if ex.user_frame_given else "default, WORLD"),
           f"UF{uf.number} XYZ {mm(uf.xyz)} mm", f"UF{uf.number} WPR {deg(uf.wpr)} deg"]
    return [r[:REMARK_MAX] for r in out]


def ls_text(points: Any, name: str, *, terms: Sequence[str], speeds: Sequence[int], first_speed: int = 50,
            comment: str = "armplan", uframe: int = 0, utool: int = 1, remarks: Sequence[str] = (),
            timestamp: datetime | None = None, max_name_length: int = 8) -> str:
    """The .LS text of joint ``points (n, 6)`` (FANUC, rad): the layout alone, nothing checked but the
    fields. ``terms`` (``FINE``/``CNTn``) and ``speeds`` (% of moves 2..n) are per move."""
    Q = np.asarray(points, dtype=float)
    n = len(Q)
    if Q.ndim != 2 or Q.shape[1] != 6 or n < 1 or not np.all(np.isfinite(Q)):
        raise InputError(f"points: must be a finite (n, 6) array, got shape {Q.shape}")
    pname = _check_name(name, int(max_name_length))
    if len(comment) > 16 or '"' in comment:
        raise InputError(f"comment: at most 16 characters without '\"', got {comment!r}")
    if len(terms) != n or len(speeds) != n - 1:
        raise InputError(f"terms, speeds: need {n} terms and {n - 1} speeds, got {len(terms)} and {len(speeds)}")
    for label, v, lo, hi in (("first_speed", first_speed, 1, 100), ("uframe", uframe, 0, 9), ("utool", utool, 0, 10),
                             *((f"speeds[{i}]", x, 1, 100) for i, x in enumerate(speeds))):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not lo <= v <= hi:
            raise InputError(f"{label}: must be an integer {lo}..{hi}, got {v!r}")
    for i, term in enumerate(terms):
        if term != "FINE" and not (re.fullmatch(r"CNT(\d+)", term) and int(term[3:]) <= 100):
            raise InputError(f"terms[{i}]: must be FINE or CNT0..CNT100, got {term!r}")
    for r in remarks:
        if len(r) > REMARK_MAX or ";" in r:
            raise InputError(f"remarks: at most {REMARK_MAX} characters without ';', got {r!r}")
    ts = (timestamp or datetime.now()).strftime("DATE %y-%m-%d  TIME %H:%M:%S")
    mn = [f"{k + 1:4d}:  !{r} ;" for k, r in enumerate(remarks)]
    mn += [f"{len(mn) + 1:4d}:  UFRAME_NUM={int(uframe)} ;", f"{len(mn) + 2:4d}:  UTOOL_NUM={int(utool)} ;"]
    for i in range(n):
        v = first_speed if i == 0 else speeds[i - 1]
        mn.append(f"{len(mn) + 1:4d}:J P[{i + 1}] {v}% {terms[i]}    ;")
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


def to_ls(
    ex: Any,
    name: str = "ARMPLAN",
    *,
    comment: str | None = None,
    speed: int | None = None,
    first_speed: int = 50,
    timestamp: datetime | None = None,
    max_name_length: int = 8,
) -> str:
    """FANUC TP ASCII program of an :class:`~armplan.trajectory.Execution` (see the module docstring).

    Parameters
    ----------
    ex : the execution (``armplan.trajectory.execute(problem, result)``)
    name : program name (uppercased; see module docstring for the rules)
    comment : ``COMMENT`` attribute, at most 16 characters (default: the world name, cut to 16)
    speed : fixed joint speed % (1..100) for every move after the first; default from the execution
    first_speed : % of the first move (to P[1])
    timestamp : CREATE/MODIFIED date (default: now)
    """
    from ..robot import load_robot

    ex = execution(ex)
    if ex.convention != CONVENTION:
        raise InputError(f"--format ls: a FANUC TP program is written only for a FANUC model in FANUC joint "
                         f"convention; robot '{ex.robot}' ({ex.dof} joints, {ex.convention}) is not one: "
                         f"use --format csv or ros-json")
    Q = ex.waypoints
    model = load_robot(ex.robot.split("+")[0])  # "NAME+TOOL" (robot.tool.attach): a tool leaves the joint limits
    tol = 1e-9
    inl = model.within_limits(Q, tol=tol)
    if not inl.all():
        k = int(np.flatnonzero(~inl)[0])
        raise InputError(f"execution.waypoints[{k}]: outside the joint limits of {model.name} "
                         f"({', '.join(f'{x:.3f}' for x in np.degrees(Q[k]))} deg)")
    if speed is not None and not (isinstance(speed, (int, np.integer)) and 1 <= speed <= 100):
        raise InputError(f"speed: must be an integer 1..100, got {speed!r}")
    vmax = getattr(ex.trajectory, "vmax", None)
    vmax = getattr(ex.trajectory, "vel", None) if vmax is None else vmax
    vmax = model.velocity if vmax is None else vmax
    speeds = [int(speed)] * (len(Q) - 1) if speed is not None else _speeds(ex, np.asarray(vmax, float))
    terms = ["FINE" if c == 0 else f"CNT{int(c)}" for c in ex.cnt]
    if comment is None:
        comment = ex.world.replace('"', "")[:16]
    return ls_text(Q, name, terms=terms, speeds=speeds, first_speed=first_speed, comment=comment,
                   uframe=ex.user_frame.number, utool=ex.tool.number, remarks=_remarks(ex), timestamp=timestamp,
                   max_name_length=max_name_length)


def parse_ls(text: str) -> LSProgram:
    """Read back an .LS program: points (rad, FANUC), moves, frame numbers, comment, remarks."""
    if "/POS" not in text or "/MN" not in text:
        raise InputError("ls: no /MN or /POS section")
    head, rest = text.split("/MN", 1)
    mn, pos = rest.split("/POS", 1)
    blocks = _POS_BLOCK.findall(pos)
    if not blocks:
        raise InputError("ls: no P[i]{...}; blocks in /POS")
    pts = {}
    for idx, body in blocks:
        vals = dict((int(j), float(v)) for j, v in _JVAL.findall(body))
        if sorted(vals) != [1, 2, 3, 4, 5, 6]:
            raise InputError(f"ls: P[{idx}] must give J1..J6 in deg, got {sorted(vals)}")
        pts[int(idx)] = [math.radians(vals[j]) for j in range(1, 7)]
    speeds, terms, remarks, frames = [], [], [], {"UFRAME": 0, "UTOOL": 0}
    for line in mn.splitlines():
        if m := _MOVE.match(line):
            speeds.append(int(m.group(2)))
            terms.append(m.group(3))
        elif m := _REMARK.match(line):
            remarks.append(m.group(1))
        elif m := _FRAME_NUM.match(line):
            frames[m.group(1)] = int(m.group(2))
    cm = re.search(r'COMMENT\s*=\s*"(.*?)";', head)
    return LSProgram(np.array([pts[k] for k in sorted(pts)]), speeds, terms, frames["UFRAME"], frames["UTOOL"],
                     cm.group(1) if cm else "", remarks)


def read_ls(text: str) -> np.ndarray:
    """Joint values (rad, FANUC convention) of the ``P[i]`` blocks of an .LS program, ``(n, 6)``, by index."""
    if "/POS" not in text:
        raise InputError("ls: no /POS section")
    return parse_ls(text if "/MN" in text else text.replace("/POS", "/MN\n/POS", 1)).points
