"""Cycle time of arm plans: the paper's formulation, the cycle-time preset, joint-space RRT-Connect, one process.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/arm_motion.py [seeds]`` (default 3 seeds).

Per world and configuration, medians over the seeds of: success, validity under the independent dense
check (:func:`~armplan.robot.collision.dense_path_clearance`), planning time (``time_s``, wall, warm) and CPU
time, the stop-to-stop duration of the joint path (the ``time`` objective's measure), the time-optimal
jerk-limited duration (:func:`armplan.trajectory.time_optimal_trajectory`, corners blended where the blended
corner passes the rigorous check, torque limits with the 165 kg payload), the obstacle-free lower bound of
the world (:func:`armplan.trajectory.bounds.world_duration_bound`) and the ratio duration / bound.
Units: s. Timings on a shared machine are noisy: compare rows of one run, not runs.
"""
from __future__ import annotations

import sys
import time

import numpy as np

from armplan import planners
from armplan.problems import ArmProblem, make_problem
from armplan.robot.collision import dense_path_clearance
from armplan.trajectory import time_optimal_trajectory
from armplan.trajectory.bounds import world_duration_bound

CONFIGS = (
    ("paper: ccavoa, Cartesian length", {"preset": "paper"}, "ccavoa", {}),
    ("cycle-time preset: joint ccavoa T=150", {"preset": "cycle-time"}, "ccavoa", {"iterations": 150}),
    ("rrt_connect_joint (no shortcut)", {"preset": "paper"}, "rrt_connect_joint", {}),
    ("rrt_connect_joint + time shortcut", {"objective": "time", "shortcut": True}, "rrt_connect_joint", {}),
)


def jerk_limited_duration(arm: ArmProblem, q: np.ndarray) -> float:
    def corner_free(Q: np.ndarray) -> bool:
        return all(arm.motion(Q[i], Q[i + 1]).free for i in range(len(Q) - 1))

    try:
        return float(time_optimal_trajectory(q, model=arm.robot, check=corner_free).duration)
    except RuntimeError:  # a timing failure is reported, not hidden
        return float("nan")


def main(seeds: int = 3) -> None:
    for world in ("arm-seed", "arm-workcell"):
        arm0 = ArmProblem(world)
        bound = world_duration_bound(arm0).duration_s
        print(f"\n{world}: obstacle-free duration bound {bound:.3f} s")
        print(f"  {'configuration':40s} {'ok':>5s} {'valid':>5s} {'time_s':>7s} {'cpu_s':>6s} {'stop2stop':>9s} "
              f"{'jerk-lim':>8s} {'ratio':>6s}")
        for label, pkw, name, plkw in CONFIGS:
            prob = make_problem(world, **pkw)
            arm = getattr(prob, "arm", prob)
            planners.get(name, **plkw).solve(prob, rng=100)  # warm-up
            rows = []
            for seed in range(seeds):
                c = time.process_time()
                r = planners.get(name, **plkw).solve(prob, rng=seed)
                cpu = time.process_time() - c
                if not r:
                    rows.append((0, 0, r.time_s, cpu, np.nan, np.nan))
                    continue
                q = np.asarray(r.joint_path, dtype=float)
                dense = dense_path_clearance(arm.robot, arm.world.obstacles, q, arm.frame) >= arm.margin - 1e-3
                rows.append((1, int(dense), r.time_s, cpu, float(arm.timing.duration(q)), jerk_limited_duration(arm, q)))
            a = np.array(rows, dtype=float)
            med = np.nanmedian(a, axis=0)
            print(f"  {label:40s} {int(a[:, 0].sum()):>2d}/{seeds:<2d} {int(a[:, 1].sum()):>2d}/{seeds:<2d} "
                  f"{med[2]:7.3f} {med[3]:6.3f} {med[4]:9.3f} {med[5]:8.3f} {med[5] / bound:6.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
