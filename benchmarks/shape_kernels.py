"""Cost of one capsule-obstacle clearance per obstacle kind (the arm's inner loop), as ratios to spheres.

Random segments (length ~0.5 m) against 50 obstacles of one kind of size ~0.1-0.2 m in a 2 m cube, through
``armplan.geometry.shapes.seg_obstacles_lb`` (the kernel ArmCollision calls per capsule). Medians over
repeats, same process; the ratio to spheres is the figure to compare across machines and loads.

    python benchmarks/shape_kernels.py [--repeats 7] [--fcl 2000]

``--fcl N``: also compare N random segment-cylinder distances with python-fcl (fcl.Cylinder) and print how
close the conservative bound is (ratio bound / fcl, separated pairs; fcl's own GJK tolerance is about
2e-5 relative).
"""
from __future__ import annotations

import argparse
import statistics
import time

import numba as nb
import numpy as np

from armplan.geometry import Obstacles
from armplan.geometry.shapes import quaternion_matrix, seg_obstacles_lb


@nb.njit(cache=True)
def _run(a: np.ndarray, b: np.ndarray, obs) -> float:  # type: ignore[no-untyped-def]
    s = 0.0
    for i in range(a.shape[0]):
        s += seg_obstacles_lb(a[i], b[i], obs, 0.05, -1e300)
    return s


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--segments", type=int, default=20000)
    ap.add_argument("--fcl", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    n = 50
    rot = np.array([quaternion_matrix(rng.normal(size=4)) for _ in range(n)])
    c = rng.uniform(-1, 1, (n, 3))
    kinds = {
        "sphere": Obstacles(3, c, np.full(n, 0.1), [], []),
        "box (axis-aligned)": Obstacles(3, [], [], c, np.full((n, 3), 0.1)),
        "oriented box": Obstacles(3, [], [], [], [], obox_centers=c, obox_rot=rot, obox_half=np.full((n, 3), 0.1)),
        "cylinder": Obstacles(3, [], [], [], [], cyl_centers=c, cyl_rot=rot, cyl_radius=np.full(n, 0.1),
                              cyl_half=np.full(n, 0.2)),
        "capsule": Obstacles(3, [], [], [], [], cap_p0=c - 0.1 * rot[:, :, 2], cap_p1=c + 0.1 * rot[:, :, 2],
                             cap_radius=np.full(n, 0.1)),
    }
    a = rng.uniform(-1.5, 1.5, (args.segments, 3))
    b = a + rng.normal(size=a.shape) * 0.3
    per: dict[str, float] = {}
    for name, o in kinds.items():
        arr = o.shape_arrays()
        _run(a[:2], b[:2], arr)
        ts = []
        for _ in range(args.repeats):
            t = time.perf_counter()
            _run(a, b, arr)
            ts.append(time.perf_counter() - t)
        per[name] = statistics.median(ts) / (len(a) * n) * 1e9
    for name, v in per.items():
        print(f"{name:<20} {v:7.1f} ns per segment-obstacle pair, {v / per['sphere']:5.1f}x a sphere")
    if args.fcl:
        _cylinder_vs_fcl(args.fcl)


def _cylinder_vs_fcl(n: int) -> None:
    import fcl

    from armplan.geometry.shapes import seg_obstacle_lb

    rng = np.random.default_rng(2)
    near, far = [], []
    for _ in range(n):
        r = quaternion_matrix(rng.normal(size=4))
        c = rng.uniform(-1, 1, 3)
        rad, hh = rng.uniform(0.05, 0.8), rng.uniform(0.05, 1.0)
        o = Obstacles(3, [], [], [], [], cyl_centers=[c], cyl_rot=[r], cyl_radius=[rad], cyl_half=[hh])
        a, b = rng.uniform(-2.5, 2.5, (2, 3))
        d = seg_obstacle_lb(a, b, o.shape_arrays(), 0, 0.0)
        v = b - a
        z = v / np.linalg.norm(v)
        x = np.cross(z, [1.0, 0, 0]) if abs(z[0]) < 0.9 else np.cross(z, [0, 1.0, 0])
        x /= np.linalg.norm(x)
        seg = fcl.CollisionObject(fcl.Capsule(1e-12, float(np.linalg.norm(v))),
                                  fcl.Transform(np.stack([x, np.cross(z, x), z], 1), 0.5 * (a + b)))
        true = fcl.distance(seg, fcl.CollisionObject(fcl.Cylinder(rad, 2 * hh), fcl.Transform(r, c)),
                            fcl.DistanceRequest(), fcl.DistanceResult())
        if true > 1e-6:
            (near if true < rad + hh else far).append(max(d, 0.0) / true)
    for label, v in (("below the cylinder's size (exact branch)", near), ("beyond it (box bound)", far)):
        v = np.array(v)
        print(f"cylinder bound / fcl, {label}: {len(v)} pairs, min {v.min():.6f}, 5 % {np.percentile(v, 5):.6f}, "
              f"median {np.median(v):.6f}, never above fcl + 1e-9: {bool(np.all(v <= 1 + 1e-9))}")


if __name__ == "__main__":
    main()
