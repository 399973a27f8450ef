"""Cells of realistic size: setup and planning time at 10, 100, 1,000 and 10,000 obstacles (issue 10).

A cell from CAD is a few fixtures (tables, machines, fence panels) drawn with many small primitives. Each
seeded cell here is the ``arm-workcell`` task (its start, goal and seven obstacles) plus ``N`` primitives:
``K`` = 10 fixture boxes (0.3-1.4 m, seeded, placed around the robot so that they keep 0.10 m beyond the
margin from a reference whole-arm motion from start to goal, which keeps start and goal free and one path
open at every size) whose **surfaces** are lined by ``N / K`` spheres and boxes each (drawn uniformly on the surface by area,
half size ``~ 0.7 sqrt(area / (N / K))``, at least 1 cm, each inside its fixture touching the face). ``N = 10``: every fixture is
one box. The fixtures are the same at every size (same seed), only drawn with more primitives, so the task
stays the same and what grows is the number of obstacles a check must deal with.

Per size, in one process, with the same planner, seed and planner settings:

* ``setup_s``: building the :class:`~armplan.problems.arm.ArmProblem` (collision arrays, broad phase,
  approach choice, kernel warm-up), the part that sits outside every planner's time limit;
* ``plan_s``: the planner's ``time_s``, median over ``--repeats`` runs (seed 0 each: same result each time);
* the same with ``broad_phase="flat"`` (every obstacle visited, the brute-force reference) for the sizes up
  to ``--flat-max``; ``same`` says the two plans are identical (same joint path bit for bit).

Usage::

    PYTHONPATH=src python benchmarks/cells_scale.py [--sizes 10,100,1000,10000] [--planner rrt_connect_joint]
        [--repeats 3] [--flat-max 1000] [--seed 0] [--json out.json]

Targets (issue 10): at 10,000 obstacles setup < 1 s and planning <= 3x the time at 100.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

import numpy as np

from armplan import planners
from armplan.geometry.obstacles import Obstacles
from armplan.problems.arm import ArmProblem
from armplan.robot.collision import ArmCollision, capsule_segments
from armplan.world import load_world

HALL_LO = np.array([-2.5, -3.5, 0.0])  #: m, where fixture centres are drawn (robot base at the origin)
HALL_HI = np.array([4.5, 3.5, 2.5])
N_FIXTURES = 10
KEEP = 0.10  #: m beyond the margin between a fixture (plus its primitives' reach) and the reference motion


def reference_motion(world, margin: float) -> np.ndarray:
    """A whole-arm motion from start to goal on the bare task (RRT-Connect in joint space, seed 0), densely
    sampled (``(n, 6)`` configurations): the fixtures keep clear of it."""
    prob = ArmProblem(world, margin=margin)
    r = planners.get("rrt_connect_joint").solve(prob, rng=0)
    if not r.success:
        raise SystemExit(f"cells_scale: no reference motion on {world.name}: {r.message}")
    q = np.asarray(r.joint_path)
    out = [a + np.linspace(0, 1, 50)[:, None] * (b - a) for a, b in zip(q[:-1], q[1:])]
    return np.concatenate(out)


def fixtures(rng: np.random.Generator, model, q_ref: np.ndarray, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """``K`` fixture boxes (centres, half sizes, m) clear of the reference motion by ``KEEP`` + margin."""
    a, b = capsule_segments(model, q_ref)
    rad = model.capsules.radius
    seg_a, seg_b = a.reshape(-1, 3), b.reshape(-1, 3)
    seg_r = np.tile(rad, len(q_ref))
    cen, half = [], []
    while len(cen) < N_FIXTURES:
        c = rng.uniform(HALL_LO, HALL_HI)
        h = rng.uniform(0.15, 0.7, 3)
        # every primitive lies inside its fixture (:func:`primitives`), so clearing the fixture clears them
        if (_seg_box_min(seg_a, seg_b, c, h) - seg_r).min() >= KEEP + margin:
            cen.append(c)
            half.append(h)
    return np.array(cen), np.array(half)


def _seg_box_min(a: np.ndarray, b: np.ndarray, c: np.ndarray, h: np.ndarray, k: int = 64) -> np.ndarray:
    """Distance from segments ``a``-``b`` to the box ``(c, h)`` by ``k`` points per segment, minus the
    half point spacing (a lower bound), numpy."""
    t = np.linspace(0, 1, k)[None, :, None]
    p = a[:, None] + t * (b - a)[:, None]
    q = np.abs(p - c) - h
    sd = np.linalg.norm(np.maximum(q, 0), axis=2) + np.minimum(q.max(axis=2), 0)
    return sd.min(axis=1) - 0.5 * np.linalg.norm(b - a, axis=1) / (k - 1)


def primitives(rng: np.random.Generator, cen: np.ndarray, half: np.ndarray, n: int) -> Obstacles:
    """``n`` spheres and boxes covering the fixtures' surfaces (``n <= K``: the fixtures themselves)."""
    if n <= len(cen):
        return Obstacles(3, np.zeros((0, 3)), np.zeros(0), cen[:n], half[:n])
    per = np.full(len(cen), n // len(cen))
    per[: n % len(cen)] += 1
    sc, sr, bc, bh = [], [], [], []
    for c, h, m in zip(cen, half, per):
        areas = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]]) * 4.0  # the face across each axis (two each)
        size = max(0.01, 0.7 * np.sqrt(2.0 * areas.sum() / m))
        axis = rng.choice(3, m, p=areas / areas.sum())
        side = rng.choice([-1.0, 1.0], m)
        u = rng.uniform(-1.0, 1.0, (m, 3))
        sphere = rng.random(m) < 0.5
        ext = rng.uniform(0.6, 1.0, (m, 3)) * size
        ext[sphere] = np.minimum(ext[sphere, :1], h.min())  # spheres: one radius, no larger than the fixture
        ext = np.minimum(ext, h)
        # every primitive lies inside its fixture and touches the face it was drawn on from inside
        u[np.arange(m), axis] = side
        p = c + u * (h - ext)
        sc.append(p[sphere])
        sr.append(ext[sphere, 0])
        bc.append(p[~sphere])
        bh.append(ext[~sphere])
    return Obstacles(3, np.concatenate(sc), np.concatenate(sr), np.concatenate(bc), np.concatenate(bh))


def run(world, planner: str, repeats: int, broad_phase: str) -> dict:
    """Setup time, median planning time and the plan of one cell."""
    t = time.perf_counter()
    prob = ArmProblem(world, broad_phase=broad_phase)
    setup = time.perf_counter() - t
    p = planners.get(planner)
    times, res = [], None
    for _ in range(repeats):
        res = p.solve(prob, rng=0)
        times.append(res.time_s)
    assert res is not None
    return dict(setup_s=setup, plan_s=float(np.median(times)), success=bool(res.success),
                length=float(res.length), joint_path=None if res.joint_path is None else np.asarray(res.joint_path))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,100,1000,10000")
    ap.add_argument("--planner", default="rrt_connect_joint")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--flat-max", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    sizes = [int(s) for s in a.sizes.split(",")]
    base = load_world("arm-workcell")
    margin = 0.02
    model = ArmProblem(base).robot
    q_ref = reference_motion(base, margin)
    cen, half = fixtures(np.random.default_rng(a.seed), model, q_ref, margin)
    # warm-up: the kernels load from numba's cache (or compile) outside every measurement
    run(base, a.planner, 1, "bvh")
    rows = []
    print(f"# cells_scale: planner {a.planner}, seed {a.seed}, repeats {a.repeats}, fixtures {len(cen)}")
    print(f"{'N':>6} {'obst':>6} | {'setup_s':>8} {'plan_s':>8} {'ok':>3} {'len_m':>7} | "
          f"{'flat setup':>10} {'flat plan':>9} {'same':>4} {'plan x':>6}")
    for n in sizes:
        prim = primitives(np.random.default_rng(a.seed + 1), cen, half, n)
        b = base.obstacles
        obs = Obstacles(3, np.concatenate([b.sphere_centers, prim.sphere_centers]),
                        np.concatenate([b.sphere_radii, prim.sphere_radii]),
                        np.concatenate([b.box_centers, prim.box_centers]), np.concatenate([b.box_half, prim.box_half]))
        world = dataclasses.replace(base, name=f"cell-{n}", obstacles=obs)
        r = run(world, a.planner, a.repeats, "auto")
        row = dict(n=n, obstacles=len(obs), setup_s=r["setup_s"], plan_s=r["plan_s"], success=r["success"],
                   length_m=r["length"])
        line = (f"{n:>6} {len(obs):>6} | {r['setup_s']:8.3f} {r['plan_s']:8.3f} {'yes' if r['success'] else 'no':>3} "
                f"{r['length']:7.3f} | ")
        if n <= a.flat_max:
            f = run(world, a.planner, a.repeats, "flat")
            same = (r["joint_path"] is None and f["joint_path"] is None) or (
                r["joint_path"] is not None and f["joint_path"] is not None
                and np.array_equal(r["joint_path"], f["joint_path"]))
            row.update(flat_setup_s=f["setup_s"], flat_plan_s=f["plan_s"], same=bool(same))
            line += f"{f['setup_s']:10.3f} {f['plan_s']:9.3f} {'yes' if same else 'NO':>4} {f['plan_s'] / r['plan_s']:6.2f}"
        else:
            line += f"{'-':>10} {'-':>9} {'-':>4} {'-':>6}"
        print(line, flush=True)
        rows.append(row)
    by = {r["n"]: r for r in rows}
    if 100 in by and 10000 in by:
        print(f"# at 10,000: setup {by[10000]['setup_s']:.3f} s (target < 1 s), plan / plan at 100 = "
              f"{by[10000]['plan_s'] / by[100]['plan_s']:.2f} (target <= 3)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
