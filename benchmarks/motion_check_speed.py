"""Cost of one continuous motion check (environment + self) on the Panda: the fast verdict kernel
(:mod:`armplan.robot.fastcheck`) against the reference kernel (``collision.motion_kernel``), same process.

Motions: seeded random joint lines of 0.1, 0.3 and 1.0 rad between configurations that are free under the
model, in an empty world and in a MotionBenchMaker-like world (a table, a shelf of boxes, spheres). Both
kernels are called from Python exactly as the planners call them (call overhead included); the figure is
the median over ``--repeats`` passes of the CPU time per motion (process time: a busy machine inflates it
less than wall time), and the ratio reference / fast. Verdicts must agree wherever the reference decides.

Usage::

    PYTHONPATH=src python benchmarks/motion_check_speed.py [--motions 200] [--repeats 5]
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from armplan.geometry.obstacles import Obstacles
from armplan.robot import ArmCollision
from armplan.robot.collision import motion_kernel
from armplan.robot.fastcheck import NEAR, fast_motion_kernel
from armplan.robot.urdf import load_urdf

#: the MotionBenchMaker files: $ARMPLAN_MBM, else ../shared/benchmarks/mbm-panda beside the checkout
MBM = next((p for p in (Path(os.environ.get("ARMPLAN_MBM", "/nonexistent")),
                        Path(__file__).resolve().parents[1].parent / "shared" / "benchmarks" / "mbm-panda",
                        Path("/work/shared/benchmarks/mbm-panda")) if p.is_dir()), Path("mbm-panda"))


def worlds() -> dict[str, Obstacles]:
    table = (np.array([[0.6, 0.0, -0.2], [0.75, 0.0, 0.35], [0.75, 0.0, 0.75]]),
             np.array([[0.3, 0.5, 0.05], [0.15, 0.5, 0.02], [0.15, 0.5, 0.02]]))
    return {"empty": Obstacles.empty(3),
            "shelf": Obstacles(3, np.array([[0.4, -0.5, 0.5], [0.3, 0.5, 0.3]]), np.array([0.08, 0.06]), *table)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--motions", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    m = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    print("| world | motion (rad) | motions | reference CPU ms/motion | fast CPU ms/motion | ratio | samples ref / fast |"
          " verdicts agree |")
    print("|---|---|---|---|---|---|---|---|")
    for wname, obs in worlds().items():
        col = ArmCollision(m, obs, margin=0.0)
        rng = np.random.default_rng(0)
        qs = m.random_configurations(6 * a.motions, rng)
        qs = qs[col.free(qs)]
        for length in (0.1, 0.3, 1.0):
            d = rng.normal(size=qs.shape)
            qb = np.clip(qs + length * d / np.linalg.norm(d, axis=1)[:, None], m.lower, m.upper)
            ok = col.free(qb)
            A, B = qs[ok][:a.motions], qb[ok][:a.motions]
            args = (col.chain, col.capsules, col.obstacle_arrays, col.reach)
            ref = [motion_kernel(x, y, *args, 0.0, 1e-4, True) for x, y in zip(A, B)]  # warm + verdicts
            fast = [fast_motion_kernel(x, y, col.chain, col.capsules, col.groups, col.obstacle_arrays, col.reach, 0.0,
                                       NEAR) for x, y in zip(A, B)]
            t_ref, t_fast = [], []
            for _ in range(a.repeats):
                c0 = time.process_time()
                for x, y in zip(A, B):
                    motion_kernel(x, y, *args, 0.0, 1e-4, True)
                t_ref.append((time.process_time() - c0) / len(A))
                c0 = time.process_time()
                for x, y in zip(A, B):
                    fast_motion_kernel(x, y, col.chain, col.capsules, col.groups, col.obstacle_arrays, col.reach,
                                       0.0, NEAR)
                t_fast.append((time.process_time() - c0) / len(A))
            agree = all(f[0] == r[0] for f, r in zip(fast, ref))
            tr, tf = 1e3 * float(np.median(t_ref)), 1e3 * float(np.median(t_fast))
            print(f"| {wname} | {length} | {len(A)} | {tr:.3f} | {tf:.3f} | {tr / tf:.1f} | "
                  f"{np.mean([r[4] for r in ref]):.1f} / {np.mean([f[4] for f in fast]):.1f} | {agree} |")


if __name__ == "__main__":
    main()
