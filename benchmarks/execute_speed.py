"""Time of ``armplan.trajectory.execute()`` per arm motion: time-optimal (default) vs quintic vs the session-2
time-optimal settings (single 0.02 rad grid, no coarse pass, no blend refinement), same process, medians.

Usage::

    PYTHONPATH=src python benchmarks/execute_speed.py [--repeats 3] [--planner rrt_connect_joint]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from armplan import planners
from armplan.problems import make_problem
from armplan.trajectory import execute
from armplan.trajectory import topp


def _median(fn, n: int) -> float:
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--planner", default="rrt_connect_joint")
    a = ap.parse_args()
    print("| world | quintic s | time-optimal s | session-2 time-optimal s | T time-optimal / session-2 |")
    print("|---|---|---|---|---|")
    for w in ("arm-seed", "arm-workcell"):
        prob = make_problem(w, preset="cycle-time")
        res = planners.get(a.planner).solve(prob, rng=0)
        res, prob = prob.to_arm_result(res), prob.arm
        execute(prob, res)  # warm-up
        q = _median(lambda: execute(prob, res, timing="quintic"), a.repeats)
        new = _median(lambda: execute(prob, res), a.repeats)
        d_new = execute(prob, res).duration
        saved = topp.COARSE_STEP, topp.BLEND_NODES, topp.GRID_STEP
        topp.COARSE_STEP, topp.BLEND_NODES = 0.0, 0
        old_kw = topp.time_optimal_trajectory.__kwdefaults__["grid_step"]
        topp.time_optimal_trajectory.__kwdefaults__["grid_step"] = 0.02
        try:
            old = _median(lambda: execute(prob, res), a.repeats)
            d_old = execute(prob, res).duration
        finally:
            topp.COARSE_STEP, topp.BLEND_NODES, topp.GRID_STEP = saved
            topp.time_optimal_trajectory.__kwdefaults__["grid_step"] = old_kw
        print(f"| {w} | {q:.3f} | {new:.3f} | {old:.3f} | {d_new:.3f} / {d_old:.3f} s |", flush=True)


if __name__ == "__main__":
    main()
