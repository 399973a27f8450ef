"""Median time of one CC-AVOA run at the paper setting (N=50, T=500, K=20) on 2d-dense.

Prints the numba fast path beside the pure-numpy reference backend, run in the same process,
medians over repeats, as wall time and as this process's CPU time (these machines are shared:
under load the wall time mostly measures waiting for a core; read the ratio and the CPU time).
``--busy-neighbour`` times the fast path a second time beside a process that spins on another core
(``python -c "while True: pass"``), in the same process, and prints both.

    .venv/bin/python benchmarks/speed.py [--runs 15] [--busy-neighbour]
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

import armplan
from armplan.optimum import shortest_path_length
from armplan.problem import PointProblem

#: the paper's CC-AVOA (preset="paper"): the run this target is about
PAPER = {"preset": "paper"}


def timed_runs(problem: PointProblem, runs: int, planner: str = "ccavoa"
               ) -> tuple[list[float], list[float], list[float]]:
    """Wall times, CPU times (s) and lengths of ``runs`` seeded runs (seeds 0 .. runs - 1)."""
    times, cpu, lengths = [], [], []
    for seed in range(runs):
        pl = armplan.planners.get(planner, **PAPER)
        t, c = time.perf_counter(), time.process_time()
        r = pl.solve(problem, rng=seed)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        lengths.append(r.length if r else float("nan"))
    return times, cpu, lengths


def _ms(label: str, wall: list[float], cpu: list[float], note: str = "") -> str:
    p95 = float(np.percentile(cpu, 95)) * 1e3
    return (f"{label:35s}: {statistics.median(wall) * 1e3:9.1f} ms wall {statistics.median(cpu) * 1e3:9.1f} ms cpu"
            f"  (p95 {p95:.1f} ms cpu){note}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--world", default="2d-dense")
    ap.add_argument("--busy-neighbour", action="store_true",
                    help="time the fast path again beside a spinning process (same process, after the quiet runs)")
    args = ap.parse_args()
    fast = PointProblem(args.world)
    ref = PointProblem(args.world, backend="numpy")
    armplan.planners.get("ccavoa", iterations=2, **PAPER).solve(fast, rng=0)  # JIT compile outside the timing
    timed_runs(fast, 2)  # and the first-call paths (e.g. the S12 guard's) once
    tf, cf, lf = timed_runs(fast, args.runs)
    nb = None
    if args.busy_neighbour:
        spin = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        try:
            time.sleep(0.2)
            nb = timed_runs(fast, args.runs)
        finally:
            spin.kill()
            spin.wait()
    tr, cr, _ = timed_runs(ref, max(3, args.runs // 3))
    med = statistics.median
    opt = shortest_path_length(armplan.load_world(args.world)) if fast.dim == 2 else float("nan")
    print(f"world {args.world}, ccavoa preset=paper N=50 T=500 K=20, {args.runs} seeded runs")
    print(_ms("median time per run, numba backend", tf, cf))
    if nb is not None:
        print(_ms("the same beside a busy neighbour", nb[0], nb[1]))
    print(_ms("median time per run, numpy backend", tr, cr, "  (reference, same process)"))
    print(f"ratio numpy / numba                : {med(tr) / med(tf):9.1f} wall    {med(cr) / med(cf):9.1f} cpu")
    print(f"median path length                 : {np.nanmedian(lf):9.3f}  (exact optimum {opt:.3f})")
    print(f"success                            : {np.isfinite(lf).sum()}/{len(lf)}")


if __name__ == "__main__":
    main()
