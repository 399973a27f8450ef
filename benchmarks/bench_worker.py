"""What an ``armplan bench`` worker runs with, and its per-run time with and without a busy neighbour.

Run: ``PYTHONPATH=src python benchmarks/bench_worker.py [--runs 10]``

A campaign with two local worker processes (``jobs=2``, the default on two cores) runs CC-AVOA on 2d-dense and
``cycle_time`` on arm-seed, once on its own and once beside a busy neighbour process
(``python3 -c "while True: pass"``); it prints the median of the rows' ``time_s`` (the planner's own wall time
inside the worker) for each. Then the threads one worker runs with (``armplan.backend.thread_report`` in a
process started by the campaign's own initializer): numba at one thread and its pool never started, OpenBLAS
at one thread, no OpenMP runtime.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from armplan.backend import thread_report
from armplan.bench.campaign import _worker_init, run_campaign


def medians(runs: int) -> dict:
    out = {}
    for world, planner, n in (("2d-dense", "ccavoa", runs), ("arm-seed", "cycle_time", max(2, runs // 2))):
        c = run_campaign([world], [planner], n, seed=0, jobs=2)
        rows = c.rows()
        out[(world, planner)] = (float(np.median([r["time_s"] for r in rows])), sum(r["success"] for r in rows),
                                 len(rows))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    a = ap.parse_args()
    quiet = medians(a.runs)
    busy_p = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        busy = medians(a.runs)
    finally:
        busy_p.kill()
        busy_p.wait()
    for k in quiet:
        (tq, okq, n), (tb, okb, _) = quiet[k], busy[k]
        print(f"{k[0]:9s} {k[1]:11s}: median time_s per run {tq:.3f} s alone, {tb:.3f} s with a busy neighbour "
              f"(ratio {tb / tq:.2f}; success {okq}/{n}, {okb}/{n}; jobs=2)")
    with ProcessPoolExecutor(1, initializer=_worker_init, initargs=(os.getpid(),)) as ex:
        print("worker threads:", ex.submit(thread_report).result())
    print("campaign process threads:", thread_report())


if __name__ == "__main__":
    main()
