"""Median wall time of one CC-AVOA run at the paper setting (N=50, T=500, K=20) on 2d-dense.

Prints the numba fast path beside the pure-numpy reference backend, run in the same process,
medians over repeats, as wall time and as this process's CPU time (these machines are shared:
under load the wall time mostly measures waiting for a core; read the ratio and the CPU time).

    .venv/bin/python benchmarks/speed.py [--runs 10]
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import armplan
from armplan.optimum import shortest_path_length
from armplan.problem import PointProblem

#: the paper's CC-AVOA (preset="paper"): the run this target is about
PAPER = {"init": "chaotic"}


def timed_runs(problem: PointProblem, runs: int, planner: str = "ccavoa"
               ) -> tuple[list[float], list[float], list[float]]:
    """Wall times, CPU times (s) and lengths of ``runs`` seeded runs."""
    times, cpu, lengths = [], [], []
    for seed in range(runs):
        pl = armplan.planners.get(planner, **PAPER)
        t, c = time.perf_counter(), time.process_time()
        r = pl.solve(problem, rng=seed)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        lengths.append(r.length if r else float("nan"))
    return times, cpu, lengths


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--world", default="2d-dense")
    args = ap.parse_args()
    fast = PointProblem(args.world)
    ref = PointProblem(args.world, backend="numpy")
    armplan.planners.get("ccavoa", iterations=2, **PAPER).solve(fast, rng=0)  # JIT compile outside the timing
    tf, cf, lf = timed_runs(fast, args.runs)
    tr, cr, _ = timed_runs(ref, max(3, args.runs // 3))
    med = statistics.median
    opt = shortest_path_length(armplan.load_world(args.world)) if fast.dim == 2 else float("nan")
    print(f"world {args.world}, ccavoa N=50 T=500 K=20, {args.runs} seeded runs")
    print(f"median time per run, numba backend : {med(tf) * 1e3:9.1f} ms wall {med(cf) * 1e3:9.1f} ms cpu")
    print(f"median time per run, numpy backend : {med(tr) * 1e3:9.1f} ms wall {med(cr) * 1e3:9.1f} ms cpu"
          "  (reference, same process)")
    print(f"ratio numpy / numba                : {med(tr) / med(tf):9.1f} wall    {med(cr) / med(cf):9.1f} cpu")
    print(f"median path length                 : {np.nanmedian(lf):9.3f}  (exact optimum {opt:.3f})")
    print(f"success                            : {np.isfinite(lf).sum()}/{len(lf)}")


if __name__ == "__main__":
    main()
