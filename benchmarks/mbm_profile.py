"""Where the time of a MotionBenchMaker problem goes, for the compiled RRT-Connect (docs/mbm.md, session 5).

For each problem: the compiled call without shortcutting (search + node removal), the whole call, and the base
class's final check of the finished path (``JointProblem.validate``), as CPU time (``time.process_time``), with
the kernel's motion checks and configuration samples per phase and the CPU per sample.

Usage::

    PYTHONPATH=src python benchmarks/mbm_profile.py [--per-scenario 2] [--scenarios box,cage] [--floor 0.5]
        [--patience 20] [--iterations 120] [--exact-axes]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mbm as B  # noqa: E402  (benchmarks/mbm.py: the cases)

from armplan.planners import _rrtc_kernel as K  # noqa: E402
from armplan.planners.rrt_connect_compiled import seed_state  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per-scenario", type=int, default=2)
    ap.add_argument("--scenarios", default=",".join(B.SCENARIOS))
    ap.add_argument("--floor", type=float, default=0.5, help="shortcut_floor (0: session 4's pass)")
    ap.add_argument("--patience", type=int, default=5, help="shortcut_patience (0: every candidate)")
    ap.add_argument("--iterations", type=int, default=120, help="random shortcut candidates")
    ap.add_argument("--exact-axes", action="store_true", help="per-capsule axis distances (session 5)")
    a = ap.parse_args(argv)
    rows = []
    for c in B.mbm_cases(tuple(s for s in a.scenarios.split(",") if s), a.per_scenario):
        p = c.build()
        if p.check_endpoints() is not None:
            continue
        lim, chk = p.checker_arrays()

        def run(n: int) -> tuple:
            return K.rrtc_plan(p.start, p.goal, lim, chk, seed_state(np.random.default_rng(0)), 0.3, 20000, 40000,
                               200000, -1.0, n, a.floor, a.patience, not a.exact_axes)

        run(1)  # compiled and warm
        t = time.process_time()
        run(0)
        t0 = time.process_time() - t
        t = time.process_time()
        o = run(a.iterations)
        t1 = time.process_time() - t
        st = o[8]
        t = time.process_time()
        ok = bool(p.validate(o[2]))
        tv = time.process_time() - t
        rows.append((t0, t1 - t0, tv))
        print(f"{c.scenario:17s} {c.index:3d} valid {ok} length {p.length(o[2]):5.2f} rad | search+removal "
              f"{1e3 * t0:6.1f} ms ({st[0]} checks {st[1]} samples + {st[2]} / {st[3]}) | shortcut "
              f"{1e3 * (t1 - t0):6.1f} ms ({st[4]} checks {st[5]} samples) | {1e6 * t1 / max(1, st[1] + st[3] + st[5]):5.1f}"
              f" us/sample | final check {1e3 * tv:5.1f} ms ({len(o[2]) - 1} lines)", flush=True)
    if rows:
        print(f"medians: search+removal {1e3 * statistics.median(r[0] for r in rows):.1f} ms, shortcut "
              f"{1e3 * statistics.median(r[1] for r in rows):.1f} ms, final check "
              f"{1e3 * statistics.median(r[2] for r in rows):.1f} ms over {len(rows)} problems")
    return 0


if __name__ == "__main__":
    sys.exit(main())
