"""Per-candidate time of the dual-loop inner evaluation (``dynamic_penalty_batch``), and RNEA throughput.

A plan of 50 candidates x 500 iterations (25 000 candidates) should take <= 10 s, i.e. <= 0.4 ms per
candidate. Candidates are noisy straight joint paths between the paper's P[1] and P[8] with M
waypoints (start and goal pinned). Median over repeats, after one warm-up (numba compile excluded).
Run:

    python benchmarks/dual_loop_speed.py [--P 50 500] [--M 8] [--repeats 20] [--backend auto]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from armplan.robot.dynamics import rnea
from armplan.trajectory.dual_loop import dynamic_penalty_batch

START = np.deg2rad([32.71, 18.70, -45.98, 0, -44.02, -32.71])
GOAL = np.deg2rad([-21.07, 50.49, -29.24, 0, -60.76, 21.07])


def median_time(fn, repeats: int) -> float:
    """Median wall time (s) of ``fn()`` over ``repeats`` calls after one warm-up."""
    fn()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def _model():
    try:
        from armplan.robot.model import load_robot
        return load_robot()
    except Exception:  # robot package missing: reference-json chain
        import sys
        from pathlib import Path
        from types import SimpleNamespace
        sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "trajectory"))
        from _refchain import reference_chain
        return SimpleNamespace(chain=reference_chain())


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--P", type=int, nargs="+", default=[50, 500])
    ap.add_argument("--M", type=int, default=8, help="waypoints per candidate")
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--backend", default="auto", choices=["auto", "numba", "numpy"])
    ap.add_argument("--smoothing", action="store_true", help="include the per-candidate OSQP smoothing")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    model = _model()
    rng = np.random.default_rng(args.seed)
    print(f"backend={args.backend} M={args.M} smoothing={args.smoothing} repeats={args.repeats}")
    for P in args.P:
        Q = np.linspace(START, GOAL, args.M) + rng.normal(0, 0.05, (P, args.M, 6))
        Q[:, 0], Q[:, -1] = START, GOAL
        t = median_time(lambda: dynamic_penalty_batch(model, Q, backend=args.backend,
                                                      smoothing=args.smoothing), args.repeats)
        per = t / P
        print(f"P={P:5d}: {t * 1e3:8.2f} ms per call, {per * 1e3:.4f} ms per candidate, "
              f"25000 candidates -> {per * 25000:.2f} s")
    n = 100_000
    q, qd, qdd = rng.normal(size=(3, n, 6))
    for be in ("numba", "numpy"):
        t = median_time(lambda: rnea(model.chain, q, qd, qdd, payload=165.0, backend=be), max(3, args.repeats // 4))
        print(f"RNEA {be}: {n / t / 1e6:.2f} M states/s ({t / n * 1e6:.3f} us per state)")


if __name__ == "__main__":
    main()
