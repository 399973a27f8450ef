"""CPU time of ``armplan.trajectory.execute()`` per arm motion, same process, medians: the default time-optimal
timing (O(N) reachability pass) vs the session-3 LP timing (``time-optimal-lp``, HiGHS) vs the quintic.

Usage::

    PYTHONPATH=src python benchmarks/execute_speed.py [--repeats 5] [--planner rrt_connect_joint]

Prints one markdown row per world: CPU seconds (``time.process_time``) of each, the ratios new / quintic and
new / LP, and the motion durations. Run it inside ``flock /work/coord/measure.lock`` and note ``uptime``.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from armplan import planners
from armplan.problems import make_problem
from armplan.trajectory import execute


def _median_cpu(fn, n: int) -> float:
    ts = []
    for _ in range(n):
        t = time.process_time()
        fn()
        ts.append(time.process_time() - t)
    return float(np.median(ts))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--planner", default="rrt_connect_joint")
    ap.add_argument("--worlds", default="arm-seed,arm-workcell")
    a = ap.parse_args()
    print(f"load {os.getloadavg()[0]:.1f}")
    print("| world | quintic s | time-optimal (reachability) s | time-optimal-lp s | new / quintic | new / lp "
          "| T new / lp s |")
    print("|---|---|---|---|---|---|---|")
    for w in a.worlds.split(","):
        prob = make_problem(w, preset="cycle-time")
        res = planners.get(a.planner).solve(prob, rng=0)
        res, prob = prob.to_arm_result(res), prob.arm
        for timing in ("quintic", "time-optimal", "time-optimal-lp"):  # warm-up (compilation, caches)
            execute(prob, res, timing=timing)
        cpu = {t: _median_cpu(lambda: execute(prob, res, timing=t), a.repeats)
               for t in ("quintic", "time-optimal", "time-optimal-lp")}
        d_new, d_old = (execute(prob, res, timing=t).duration for t in ("time-optimal", "time-optimal-lp"))
        q, new, old = cpu["quintic"], cpu["time-optimal"], cpu["time-optimal-lp"]
        print(f"| {w} | {q:.3f} | {new:.3f} | {old:.3f} | {new / q:.2f} | {new / old:.2f} | {d_new:.3f} / {d_old:.3f} |",
              flush=True)
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
