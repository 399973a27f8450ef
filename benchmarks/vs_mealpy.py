"""armplan's vectorised AVOA vs mealpy 3.0.2 OriginalAVOA on the same path fitness.

Both optimise armplan's own path fitness (``PointProblem.fitness``: K = 20 waypoints in world
coordinates, D = 40) on ``2d-dense`` with N = 50, T = 500, in this process, one after the other.
mealpy evaluates one candidate per Python call (``mealpy:OriginalAVOA``); armplan's ``avoa`` with
the mealpy preset (avoa-spec sec. 4 switches) evaluates the whole population in one array call.
Neither repairs positions (mealpy cannot write a repaired position back), so the two see the same
objective. Each planner gets one untimed warm-up run (JIT compilation).

Run: ``.venv/bin/python benchmarks/vs_mealpy.py [--seeds 5]``. The last line is
``speedup_vs_mealpy: <median mealpy time / median armplan time>`` (wall time; the line before it
is the same ratio of CPU times, which a loaded machine disturbs less).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import armplan
from armplan import planners


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--world", default="2d-dense")
    ap.add_argument("--iterations", type=int, default=500)
    ap.add_argument("--population", type=int, default=50)
    a = ap.parse_args()
    problem = armplan.make_problem(a.world)
    common = dict(population=a.population, iterations=a.iterations, waypoints=20)
    ours = planners.get("avoa", preset="mealpy", repair=False, **common)
    theirs = planners.get("mealpy:OriginalAVOA", repair=False, **common)
    print(f"world {a.world}, N={a.population}, T={a.iterations}, D=40, seeds 0..{a.seeds - 1}")
    print(f"armplan: {ours!r}")
    out, cpus = {}, {}
    for label, pl in (("mealpy OriginalAVOA", theirs), ("armplan avoa (mealpy preset)", ours)):
        pl.solve(problem, rng=12345)  # warm-up, untimed
        times, cpu, fits, evals, lengths = [], [], [], [], []
        for s in range(a.seeds):
            t, c = time.perf_counter(), time.process_time()
            r = pl.solve(problem, rng=s)
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
            fits.append(float(r.extras.get("best_fitness", np.nan)))
            evals.append(r.evaluations)
            lengths.append(r.length)
        out[label] = times
        cpus[label] = cpu
        print(f"{label:30s} median time {np.median(times):8.3f} s (cpu {np.median(cpu):8.3f} s)   median final fitness {np.median(fits):9.3f}   "
              f"evaluations {int(np.median(evals))}   success {sum(np.isfinite(lengths))}/{a.seeds}   "
              f"median length {np.median(lengths):.3f}")
    ratio = np.median(out["mealpy OriginalAVOA"]) / np.median(out["armplan avoa (mealpy preset)"])
    cpu_ratio = np.median(cpus["mealpy OriginalAVOA"]) / np.median(cpus["armplan avoa (mealpy preset)"])
    print(f"speedup_vs_mealpy_cpu: {cpu_ratio:.1f}")
    print(f"speedup_vs_mealpy: {ratio:.1f}")


if __name__ == "__main__":
    main()
