"""CPU time of the fitness kernel alone on the populations of two paper CC-AVOA runs (2d-dense, seeds 0-1).

Records every population the paper run (``preset="paper"``, N=50, T=500, K=20) evaluates, then
replays them through ``geometry.fast._fused_lanes`` (a workspace allocated per call, the pairs per
sphere chunk: the allocations of session 5's kernel) and ``_fused_lanes_ws`` (one reused workspace,
session 6), alternating, in one process, inside a compiled driver (no Python per call). Prints the
median over ``--rounds`` of each, per run, and checks that both give the same bits.

    PYTHONPATH=src .venv/bin/python benchmarks/lanes_replay.py [--rounds 7]
"""
from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np

import armplan
from armplan.geometry import fast
from armplan.problems import point


def record(world: str = "2d-dense", seeds: tuple[int, ...] = (0, 1)) -> tuple[np.ndarray, tuple]:
    """The (N, K d) populations the seeded paper runs evaluate, and the kernel's arguments."""
    orig = point.PointProblem.population_objective
    pops: list[np.ndarray] = []
    geo: list[tuple] = []

    def recording(self, k, repair=False):  # an objective without fused_args: the reference loop calls it
        obj = orig(self, k, repair)
        geo.append(obj.fused_args[0])

        def f(X):
            pops.append(np.array(X, dtype=float))
            return obj(X)
        return f
    point.PointProblem.population_objective = recording
    try:
        p = point.PointProblem(world)
        for s in seeds:
            armplan.planners.get("ccavoa", preset="paper").solve(p, rng=s)
    finally:
        point.PointProblem.population_objective = orig
    return np.array([x for x in pops if x.shape == pops[-1].shape]), geo[-1]


@numba.njit(cache=False)
def _replay(A, ws, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep, Fw, Iw, out):
    length, pen = np.empty(A.shape[1]), np.empty(A.shape[1])
    ncol, oob = np.empty(A.shape[1], dtype=np.int64), np.empty(A.shape[1], dtype=np.bool_)
    for p in range(A.shape[0]):
        X = A[p]
        if ws:
            fast._fused_lanes_ws(X, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep,
                                 length, pen, ncol, oob, Fw, Iw)
        else:
            fast._fused_lanes(X, k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep,
                              length, pen, ncol, oob)
        out[p, 0], out[p, 1], out[p, 2] = length.sum(), pen.sum(), ncol.sum()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    A, geo = record()
    k, start, goal, sc, sr, smag, bc, bh, bmag, rel, margin, passes, lo, hi, rep = geo
    scx, scy, scz = fast._columns(sc, len(start))
    Fw, Iw = fast.lanes_workspace(A.shape[1], k)
    args_ = (k, start, goal, scx, scy, scz, sr, smag, rel, margin, passes, lo, hi, rep, Fw, Iw)
    times: dict[bool, list[float]] = {False: [], True: []}
    res = {}
    for r in range(args.rounds + 1):
        for ws in (False, True):
            B, out = A.copy(), np.empty((len(A), 3))
            c = time.process_time()
            _replay(B, ws, *args_, out)
            if r:  # round 0 compiles
                times[ws].append((time.process_time() - c) / 2)
            res[ws] = (B.tobytes(), out.tobytes())
    med = statistics.median
    print(f"{len(A)} populations of 2 paper runs (2d-dense, seeds 0-1), {args.rounds} alternating rounds")
    print(f"kernel per run, workspace per call : {med(times[False]) * 1e3:7.2f} ms cpu (median)")
    print(f"kernel per run, reused workspace   : {med(times[True]) * 1e3:7.2f} ms cpu (median)")
    print(f"ratio                              : {med(times[True]) / med(times[False]):7.3f}")
    print(f"same bits                          : {res[False] == res[True]}")


if __name__ == "__main__":
    main()
