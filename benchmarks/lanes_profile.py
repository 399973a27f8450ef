"""Where the fitness kernel's time goes: CPU per paper run of each phase of ``fast._fused_lanes_ws``.

Records the 2 002 populations of two paper CC-AVOA runs (2d-dense, seeds 0-1, as
``benchmarks/lanes_replay.py``), then replays them through copies of the kernel that return after
phase 1, 2, ... (the copies are made from the text of ``src/armplan/geometry/fast.py`` of each checkout
given, with an ``if stop == K: return`` inserted before each phase; the helpers they call come from the
armplan on ``PYTHONPATH``). Each population is first copied into one buffer (hot in the cache, as the
population the moves just wrote in a run). All versions and stops alternate in one process, for
``--rounds`` rounds; prints the median per run of each cumulative stop and the phase deltas, and checks
that the full versions give the same bits.

    PYTHONPATH=src .venv/bin/python benchmarks/lanes_profile.py [--against /work/main] [--rounds 7]
"""
from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from armplan.geometry import fast

sys.path.insert(0, str(Path(__file__).resolve().parent))
import lanes_replay  # noqa: E402

#: (phase name, the stripped line that starts the NEXT phase, its indent); a stop returns before that line
PHASES = (
    ("call, views", "for c in range(d, 3):", 4),
    ("zero z, bad", "for j in range(k):", 4),
    ("transpose, start/goal", "three = d > 2", 4),
    ("repair: maxima", "if not three and _small32(", 8),
    ("repair: pre-filter", "wk = out", 8),
    ("repair: passes, clip", "seg, amag", 4),
    ("segment geometry", "# Session 7: the vector loops below only PRE-filter;", 4),
    ("segment pre-filter", "# the pairs the pre-filter keeps", 8),
    ("pairs, final sums", None, 0),
)
#: the same phase boundaries in the kernel before session 7
OLD_MARKS = {"if not three and _small32(": "for q in range(n):",
             "wk = out": "for i in range(N):",
             "# Session 7: the vector loops below only PRE-filter;": "# in 2-D the z terms of the reject are 0",
             "# the pairs the pre-filter keeps": "# the pairs the reject keeps"}

HEADER = '''import math
import numba
import numpy as np
from numba.cpython.unsafe.numbers import trailing_zeros
from armplan.geometry import fast as _fast
# the kernel's helpers, private ones too (whatever the checkout on PYTHONPATH defines)
globals().update({_k: _v for _k, _v in vars(_fast).items() if not _k.startswith("__")})

@numba.njit(cache=False, fastmath=False)
'''


def phased_copy(checkout: Path, name: str, tmp: Path):
    """A module whose ``_prof(stop, ...)`` is the checkout's ``_fused_lanes_ws`` returning before phase ``stop``."""
    txt = (checkout / "src/armplan/geometry/fast.py").read_text().splitlines()
    a = next(i for i, ln in enumerate(txt) if ln.startswith("def _fused_lanes_ws("))
    b = next(i for i, ln in enumerate(txt) if i > a and ln.startswith("def "))
    src = txt[a:b]
    while not src[-1].strip() or src[-1].startswith("@"):
        src.pop()
    out, found = [], set()
    for ln in src:
        s, ind = ln.strip(), len(ln) - len(ln.lstrip())
        if s.startswith("def _fused_lanes_ws("):
            ln = ln.replace("def _fused_lanes_ws(", "def _prof(stop, ")
        for k, (_, mark, mind) in enumerate(PHASES):
            if mark is None or k in found:
                continue
            if ind == mind and (s.startswith(mark) or s.startswith(OLD_MARKS.get(mark, "\0"))):
                out.append(" " * ind + f"if stop == {k + 1}:\n" + " " * ind + "    return")
                found.add(k)
        out.append(ln)
    path = tmp / f"{name}.py"
    path.write_text(HEADER + "\n".join(out) + "\n")
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod, found


def driver(kernel):
    """A compiled loop over the recorded populations (no Python per call)."""
    @numba.njit(cache=False)
    def drive(stop, A, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep, Fw, Iw, out):
        length, pen = np.empty(A.shape[1]), np.empty(A.shape[1])
        ncol, oob = np.empty(A.shape[1], dtype=np.int64), np.empty(A.shape[1], dtype=np.bool_)
        Xb = np.empty_like(A[0])
        for p in range(A.shape[0]):
            Xb[:, :] = A[p]
            kernel(stop, Xb, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep,
                   length, pen, ncol, oob, Fw, Iw)
            out[p, 0], out[p, 1], out[p, 2], out[p, 3] = length.sum(), pen.sum(), ncol.sum(), oob.sum()
            A[p] = Xb
    return drive


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", action="append", default=[], help="another checkout to profile beside this one")
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    here = Path(fast.__file__).resolve().parents[3]
    checkouts = [Path(c).resolve() for c in args.against] + [here]
    A, geo = lanes_replay.record()
    k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, rep = geo
    scx, scy, scz = fast._columns(sc, len(start))
    N, M = A.shape[1], k + 2
    Q = (M - 1) * N
    pairs = Q * min(len(sr), 32)  # room for the pair columns of the kernels before session 7
    Fw = np.empty(3 * M * N + 12 * Q + 2 * N + 13 * pairs)
    Iw = np.empty(3 * N + k * N + 3 * Q + 2 * pairs, dtype=np.int64)
    args_ = (k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep, Fw, Iw)
    with tempfile.TemporaryDirectory() as tmp:
        vers = {}
        for i, c in enumerate(checkouts):
            mod, found = phased_copy(c, f"_phased_{i}", Path(tmp))
            vers[str(c)] = (driver(mod._prof), found)
        stops = list(range(1, len(PHASES) + 1))
        times = {(v, s): [] for v in vers for s in stops}
        res = {}
        for r in range(args.rounds + 1):
            for s in stops:
                for v, (drive, _) in vers.items():
                    B, out = A.copy(), np.empty((len(A), 4))
                    c0 = time.process_time()
                    drive(s, B, *args_, out)
                    if r:  # round 0 compiles
                        times[v, s].append((time.process_time() - c0) / 2)
                    if s == stops[-1]:
                        res[v] = (B.tobytes(), out.tobytes())
    print(f"{len(A)} populations of 2 paper runs (2d-dense, seeds 0-1), {args.rounds} alternating rounds;")
    print("ms CPU per run (1 001 kernel calls), median; 'cum' = up to the end of the phase")
    print(f"{'phase':24s}" + "".join(f" | {Path(v).name[-12:]:>12s} cum  delta" for v in vers))
    prev = {v: 0.0 for v in vers}
    for s in stops:
        row = f"{PHASES[s - 1][0]:24s}"
        for v, (_, found) in vers.items():
            m = statistics.median(times[v, s]) * 1e3
            mark = "" if (s - 1 in found or s == stops[-1]) else "*"
            row += f" | {m:12.2f}{mark:1s} {m - prev[v]:6.2f}"
            prev[v] = m
        print(row)
    print("(* no such phase boundary in that checkout: the stop ran the rest of the kernel)")
    print("same bits:", len(set(res.values())) == 1)


if __name__ == "__main__":
    main()
