"""Why the time-optimal timing often stops at every waypoint (FINE) rather than blending: the measurements.

For the ``cycle_time`` plan (``--seed``) of each arm world of ``benchmarks/arm_motions.py`` (world seed
``--world-seed``; the bundled ones first) it prints, per plan with corners:

1. ``blend``: the time-optimal duration (s) of the same joint path with every corner blended at a fixed size
   (fraction of the shorter chord: 0 = FINE, 0.05 ... 0.5; blends checked on their own samples by the continuous
   whole-arm check), with the model's jerk limits and with them x 1000 (``nojerk``);
2. ``region``: per corner, its turn, and for each ``lam`` whether the CNT region (the parallelogram
   ``P - u lam a + v lam b``, :func:`armplan.trajectory.blend.corner_free`) is proven free, and the smallest
   clearance minus the margin (mm) over a 21 x 21 grid of it (negative: the region really collides);
3. ``overlap``: the stop-at-every-waypoint motion re-timed with rest ramps of half the jerk (``--soft``), the
   next move started while the last one is still in its end ramp (superposition, inside the region), and
   whether the summed velocity / acceleration / jerk stay within the limits at 0.5 ms samples.

Units: s, rad, mm. Usage::

    PYTHONPATH=src python benchmarks/blend_diag.py [--world-seed 0] [--seed 0] [--worlds gen-gate-8,...]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import arm_motions as am  # noqa: E402  (the benchmark's generated worlds)

from armplan import planners  # noqa: E402
from armplan.problems import make_problem  # noqa: E402
from armplan.robot.collision import ArmCollision  # noqa: E402
from armplan.trajectory import time_optimal_trajectory  # noqa: E402
from armplan.trajectory import topp  # noqa: E402
from armplan.trajectory.blend import corner_free  # noqa: E402
from armplan.trajectory.path import chord_check  # noqa: E402
from armplan.world import load_world  # noqa: E402

SIZES = (0.0, 0.05, 0.1, 0.25, 0.5)
LAMS = (0.5, 0.25, 0.125, 0.05, 0.025)


def blend_times(arm, jp) -> str:
    ck = chord_check(arm)
    out = []
    for bl in SIZES:
        t = time_optimal_trajectory(jp, model=arm.robot, check=ck, blend=bl).duration
        tn = time_optimal_trajectory(jp, model=arm.robot, check=ck, blend=bl, jmax=arm.robot.jerk * 1e3).duration
        out.append(f"{bl:g}: {t:.3f} (nojerk {tn:.3f})")
    return "  blend " + " | ".join(out)


def regions(arm, jp) -> list[str]:
    coll = arm.collision if isinstance(getattr(arm, "collision", None), ArmCollision) else \
        ArmCollision(arm.robot, arm.world.obstacles, arm.margin, arm.frame)
    lines = []
    u, v = (x.ravel()[:, None] for x in np.meshgrid(np.linspace(0, 1, 21), np.linspace(0, 1, 21)))
    for i in range(1, len(jp) - 1):
        a, b = jp[i] - jp[i - 1], jp[i + 1] - jp[i]
        turn = np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))
        res = []
        for lam in LAMS:
            ok = corner_free(coll, jp[i], a, b, lam)
            cl = float(coll.clearances(jp[i] - u * lam * a + v * lam * b).min()) - coll.margin
            res.append(f"{lam:g}: {'free' if ok else 'no'} {cl * 1e3:+.0f}")
        lines.append(f"  region corner {i} turn {turn:.0f} deg |a| {np.linalg.norm(a):.2f} |b| "
                     f"{np.linalg.norm(b):.2f} rad: " + ", ".join(res))
    return lines


def overlap(arm, jp, soft: float) -> str:
    m = arm.robot
    fine = time_optimal_trajectory(jp, model=m, blend=0.0)
    orig = topp._ramp

    def softer(*args, **kw):  # same end acceleration, ``soft`` x the jerk (longer ramps)
        js, t = orig(*args, **kw)
        return js * soft, t / soft

    topp._ramp = softer
    try:
        tr = time_optimal_trajectory(jp, model=m, blend=0.0)
    finally:
        topp._ramp = orig
    st, saved, info = tr.starts, 0.0, []
    for k in range(1, len(tr.profiles)):
        p0, p1 = tr.profiles[k - 1], tr.profiles[k]
        dl = min(p0.t1 * p0.scale, p1.t0 * p1.scale)
        tt = np.arange(0.0, dl, 5e-4)
        _, v1, a1, j1 = tr._all(st[k] - dl + tt)
        _, v2, a2, j2 = tr._all(st[k] + tt + 1e-12)
        r = max((np.abs(v1 + v2) / m.velocity).max(), (np.abs(a1 + a2) / m.acceleration).max(),
                (np.abs(j1 + j2) / m.jerk).max())
        saved += dl if r <= 1.0 else 0.0
        info.append(f"corner {k}: {dl:.3f} s, limits {r:.2f}")
    return (f"  overlap: FINE {fine.duration:.3f} s, soft ramps {tr.duration:.3f} s, overlapped "
            f"{tr.duration - saved:.3f} s ({(tr.duration - saved) / fine.duration - 1:+.1%}); " + "; ".join(info))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world-seed", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--generated", type=int, default=12)
    ap.add_argument("--worlds", default=None, help="comma-separated world names (default: all)")
    ap.add_argument("--soft", type=float, default=0.5, help="jerk factor of the rest ramps in the overlap test")
    a = ap.parse_args(argv)
    worlds = [load_world("arm-seed"), load_world("arm-workcell")] + am.generated_worlds(a.generated, a.world_seed)
    pl = planners.get("cycle_time")
    for w in worlds:
        if a.worlds and w.name not in a.worlds.split(","):
            continue
        pr = make_problem(w, preset="cycle-time")
        arm = make_problem(w)
        jp = np.asarray(pr.to_arm_result(pl.solve(pr, rng=a.seed)).joint_path, dtype=float)
        print(f"{w.name}: {len(jp)} nodes", flush=True)
        if len(jp) < 3:
            continue
        print(blend_times(arm, jp), flush=True)
        print("\n".join(regions(arm, jp)), flush=True)
        print(overlap(arm, jp, a.soft), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
