"""Arm collision kernels against references in the same process, so that a slow-down is visible at once.

Run: ``PYTHONPATH=src python benchmarks/arm_kernels.py [--plans] [--busy]`` (CPU time, medians over repeats).

1. The population cost's per-sample kernel (``capsule_clear_fast``: forward kinematics, 11 capsules, the
   bounding-sphere pre-check and the exact capsule distances near obstacles) on 30,000 configurations around
   the arm-seed line, with the cell's arrays as the planners see them (``broad_phase="auto"``), as the
   brute-force loop (``"flat"``) and always through the hierarchy (``"bvh"``), beside a **reference kernel
   compiled here**: the same maths for a cell of spheres only, with the sphere arrays passed on their own
   (no obstacle tuple, no dispatch). Its values must equal the kernel's bit for bit; the ratio
   kernel / reference is the overhead of the general obstacle machinery. Measured (docs/benchmarks.md, "Arm
   kernels"): about 2.2 at 515a141 (before the broad phase), about 5-6 at cc73d01 (the regression), 1.3-1.8 now.
2. ``--plans``: whole-arm plans on arm-seed with ``broad_phase`` auto vs ``"bvh"`` in one process (CPU s per
   plan; the paths must be identical): ``ccavoa`` (the Python API default, seed 0), ``cycle_time`` and
   ``rrt_connect_joint`` (seeds 0-2).
3. The threads this process runs with (``armplan.backend.thread_report``): numba's pool is never started.

``--busy`` starts a busy neighbour process (``while True: pass``) for the whole run.
"""
from __future__ import annotations

import argparse
import hashlib
import math
import subprocess
import sys
import time

import numba as nb
import numpy as np

from armplan import planners
from armplan.backend import thread_report
from armplan.geometry.primitives import seg_point_dist
from armplan.problems import make_problem
from armplan.robot.collision import ArmCollision, capsule_clear_fast, fk_fast


@nb.njit(cache=False)
def reference_clear(qu, chain, caps, sc, sr, near, frames, a, b, out):  # noqa: ANN001, ANN201 - benchmark kernel
    """capsule_clear_fast for a cell of spheres ``sc (S, 3)``, ``sr (S,)``, written out flat."""
    base = chain.base
    link, p0, p1, cen, crad = caps.link, caps.p0, caps.p1, caps.centre, caps.bound
    fk_fast(qu, chain, frames)
    for c in range(link.shape[0]):
        t = base if link[c] < 0 else frames[link[c]]
        x = t[0, 0] * cen[c, 0] + t[0, 1] * cen[c, 1] + t[0, 2] * cen[c, 2] + t[0, 3]
        y = t[1, 0] * cen[c, 0] + t[1, 1] * cen[c, 1] + t[1, 2] * cen[c, 2] + t[1, 3]
        z = t[2, 0] * cen[c, 0] + t[2, 1] * cen[c, 1] + t[2, 2] * cen[c, 2] + t[2, 3]
        best = 1e300
        for i in range(sr.shape[0]):
            v = math.sqrt((x - sc[i, 0]) ** 2 + (y - sc[i, 1]) ** 2 + (z - sc[i, 2]) ** 2) - sr[i]
            if v < best:
                best = v
        lb = best - crad[c]
        if lb >= near:
            out[c] = lb
            continue
        for r in range(3):
            a[r] = t[r, 0] * p0[c, 0] + t[r, 1] * p0[c, 1] + t[r, 2] * p0[c, 2] + t[r, 3]
            b[r] = t[r, 0] * p1[c, 0] + t[r, 1] * p1[c, 1] + t[r, 2] * p1[c, 2] + t[r, 3]
        best = 1e300
        for i in range(sr.shape[0]):
            v = seg_point_dist(a[0], a[1], a[2], b[0], b[1], b[2], sc[i, 0], sc[i, 1], sc[i, 2]) - sr[i]
            if v < best:
                best = v
        out[c] = best - caps.radius[c]


@nb.njit(cache=False)
def _drive(q, chain, caps, obs, near, out):  # noqa: ANN001, ANN201
    frames = np.empty((chain.origins.shape[0] + 1, 4, 4))
    a, b = np.empty(3), np.empty(3)
    for k in range(q.shape[0]):
        capsule_clear_fast(q[k], chain, caps, obs, near, frames, a, b, out[k])


@nb.njit(cache=False)
def _drive_ref(q, chain, caps, sc, sr, near, out):  # noqa: ANN001, ANN201
    frames = np.empty((chain.origins.shape[0] + 1, 4, 4))
    a, b = np.empty(3), np.empty(3)
    for k in range(q.shape[0]):
        reference_clear(q[k], chain, caps, sc, sr, near, frames, a, b, out[k])


def cpu_median(f, repeats: int) -> float:
    f()
    ts = []
    for _ in range(repeats):
        t = time.process_time()
        f()
        ts.append(time.process_time() - t)
    return float(np.median(ts))


def kernels(repeats: int) -> None:
    p = make_problem("arm-seed")
    rng = np.random.default_rng(0)
    # configurations around the straight joint line, as a population explores it
    qa, qb = (p.configurations(np.stack([p.start, p.goal]))[0][i] for i in (0, 1))
    s = rng.uniform(0, 1, (30_000, 1))
    q = p.robot.to_urdf(qa + s * (qb - qa) + rng.normal(scale=0.4, size=(30_000, p.robot.dof)))
    q = np.ascontiguousarray(q)
    near = p.margin + 0.05
    obs = p.world.obstacles
    cols = {bp: ArmCollision(p.robot, obs, p.margin, broad_phase=bp) for bp in ("auto", "flat", "bvh")}
    c0 = cols["auto"]
    n_entries = c0.n_capsules + c0.n_pairs
    ref = np.empty((len(q), n_entries))
    sc, sr = np.ascontiguousarray(obs.sphere_centers), np.ascontiguousarray(obs.sphere_radii)
    t_ref = cpu_median(lambda: _drive_ref(q, c0.chain, c0.capsules, sc, sr, near, ref), repeats)
    print(f"capsule check per configuration, arm-seed ({len(obs)} spheres), {len(q)} configurations, CPU:")
    print(f"  reference kernel (spheres only, no obstacle tuple): {1e9 * t_ref / len(q):7.0f} ns")
    for bp, col in cols.items():
        out = np.empty_like(ref)
        t = cpu_median(lambda col=col, out=out: _drive(q, col.chain, col.capsules, col.obstacle_arrays, near, out),
                       repeats)
        same = np.array_equal(out[:, :c0.n_capsules], ref[:, :c0.n_capsules])
        print(f"  capsule_clear_fast, broad_phase={bp:5s}          : {1e9 * t / len(q):7.0f} ns  "
              f"ratio {t / t_ref:4.2f} x reference, values identical: {same}")


def plans() -> None:
    print("whole-arm plans on arm-seed, CPU s per plan (broad_phase auto vs bvh, same process):")
    for name, seeds, reps in (("ccavoa", [0], 1), ("cycle_time", [0, 1, 2], 3), ("rrt_connect_joint", [0, 1, 2], 3)):
        for bp in ("auto", "bvh"):
            p = make_problem("arm-seed", broad_phase=bp)
            pl = planners.get(name)
            pl.solve(p, seeds[0])  # warm: compile or load the cache
            cpu, wall, paths = [], [], []
            for s in seeds:
                for _ in range(reps):
                    t0, w0 = time.process_time(), time.perf_counter()
                    res = pl.solve(p, s)
                    cpu.append(time.process_time() - t0)
                    wall.append(time.perf_counter() - w0)
                paths.append(np.asarray(res.joint_path).tobytes())
            key = int(hashlib.sha1(b"".join(paths)).hexdigest()[:8], 16)
            print(f"  {name:18s} broad_phase={bp:4s}: CPU median {np.median(cpu):6.3f} s, wall median "
                  f"{np.median(wall):6.3f} s ({len(cpu)} plans), paths hash {key & 0xffffffff:08x}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", action="store_true", help="also time whole plans (about a minute)")
    ap.add_argument("--busy", action="store_true", help="run a busy neighbour process throughout")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if a.busy else None
    try:
        kernels(a.repeats)
        if a.plans:
            plans()
    finally:
        if busy is not None:
            busy.kill()
            busy.wait()
    print("threads:", thread_report())


if __name__ == "__main__":
    main()
