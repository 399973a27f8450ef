"""Median time of one ``armplan.geometry.path_costs`` call, numba vs numpy backends.

World 2d-dense (14 circles), a population of P random polylines of M points in the bounds
(start and goal pinned, as the planners' populations are). Run:

    python benchmarks/geometry_speed.py [--P 50] [--M 22] [--repeats 2000] [--world 2d-dense]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from armplan.geometry import path_costs
from armplan.world import load_world


def median_time(fn, repeats: int) -> float:
    """Median wall time of ``fn()`` in seconds over ``repeats`` calls (after one warm-up)."""
    fn()
    ts = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts[i] = time.perf_counter() - t0
    return float(np.median(ts))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default="2d-dense")
    ap.add_argument("--P", type=int, default=50)
    ap.add_argument("--M", type=int, default=22)
    ap.add_argument("--repeats", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    w = load_world(args.world)
    rng = np.random.default_rng(args.seed)
    paths = rng.uniform(w.lower, w.upper, size=(args.P, args.M, w.dim))
    paths[:, 0], paths[:, -1] = w.start, w.goal

    t0 = time.perf_counter()
    path_costs(paths, w.obstacles, backend="numba")  # first call: compile or load the cache
    first = time.perf_counter() - t0
    numpy_reps = max(10, args.repeats // 20)  # the numpy backend is ~20x slower
    t_nb = median_time(lambda: path_costs(paths, w.obstacles, backend="numba"), args.repeats)
    t_np = median_time(lambda: path_costs(paths, w.obstacles, backend="numpy"), numpy_reps)
    print(f"world {w.name}: {w.obstacles.n_spheres} spheres, {w.obstacles.n_boxes} boxes; "
          f"P={args.P}, M={args.M} ({args.P * (args.M - 1)} segments per call)")
    print(f"numba first call (compile or cache load): {first * 1e3:.1f} ms")
    print(f"numba median per call: {t_nb * 1e3:.4f} ms  ({args.repeats} repeats)")
    print(f"numpy median per call: {t_np * 1e3:.4f} ms  ({numpy_reps} repeats)")
    print(f"ratio numpy / numba: {t_np / t_nb:.1f}")


if __name__ == "__main__":
    main()
