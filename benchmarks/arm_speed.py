"""Throughput of the arm kernels: batched FK and capsule checks vs a per-configuration pinocchio loop.

Run: ``.venv/bin/python benchmarks/arm_speed.py`` (medians over repeats, one process).
"""
from __future__ import annotations

import time

import numpy as np

from armplan.robot import fk, load_robot
from armplan.robot.collision import ArmCollision
from armplan.problems import ArmProblem


def median_time(f, repeats: int = 7) -> float:
    f()  # warm-up (numba compile / caches)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def main() -> None:
    m = load_robot()
    n = 20_000
    q = m.random_configurations(n, 0)
    qu = m.to_urdf(q)
    t_fk = median_time(lambda: fk(m, q))
    print(f"armplan fk (7 frames)          : {n / t_fk:12,.0f} configurations/s")
    pr = ArmProblem("arm-seed")
    col = ArmCollision(m, pr.world.obstacles)
    t_col = median_time(lambda: col.clearances(q))
    print(f"armplan fk + 11 capsules x {len(pr.world.obstacles)} obs: {n / t_col:12,.0f} configurations/s")
    try:
        import pinocchio as pin
    except ImportError:
        print("pinocchio not installed: no comparison")
        pin = None
    if pin is not None:
        pm = pin.Model()
        c = m.chain
        parent = 0
        for j in range(6):
            o = c.origins[j] if j else c.base @ c.origins[0]
            parent = pm.addJoint(parent, pin.JointModelRevoluteUnaligned(c.axes[j].copy()),
                                 pin.SE3(o[:3, :3].copy(), o[:3, 3].copy()), f"J{j + 1}")
            pm.appendBodyToJoint(parent, pin.Inertia(c.masses[j], c.coms[j].copy(), c.inertias[j].copy()),
                                 pin.SE3.Identity())
        data = pm.createData()
        k = 5000

        def loop() -> None:
            for i in range(k):
                pin.forwardKinematics(pm, data, qu[i])

        t_pin = median_time(loop)
        print(f"pinocchio forwardKinematics loop: {k / t_pin:12,.0f} configurations/s")
        print(f"ratio armplan fk / pinocchio loop: {(n / t_fk) / (k / t_pin):.1f}x; "
              f"fk+capsules / pinocchio fk loop: {(n / t_col) / (k / t_pin):.1f}x")
    # path_costs: P = 50 paths x 10 waypoints; a random population and one near the straight line
    rng = np.random.default_rng(0)
    line = pr.start + (pr.goal - pr.start) * np.linspace(0, 1, 10)[None, :, None]
    for label, sigma in (("random (sigma 0.3 m)", 0.3), ("near a path (sigma 0.03 m)", 0.03)):
        paths = line + rng.normal(scale=sigma, size=(50, 10, 3))
        paths[:, 0], paths[:, -1] = pr.start, pr.goal
        t_pc = median_time(lambda: pr.path_costs(paths), 15)
        print(f"path_costs 50 x 10, {label:28s}: {1e3 * t_pc:7.2f} ms")
    from armplan import planners

    for world in ("arm-seed", "arm-workcell"):
        prob = ArmProblem(world)
        k = prob.default_waypoints  # passed explicitly: PopulationPlanner does not read it (yet)
        planners.get("ccavoa", waypoints=k, iterations=2).solve(prob, rng=0)  # warm-up
        ts, ok, lens = [], 0, []
        pc_time = [0.0, 0]
        orig = prob.path_costs

        def timed(paths, orig=orig, acc=pc_time):  # path_costs time per call inside the plans
            t0 = time.perf_counter()
            out = orig(paths)
            acc[0] += time.perf_counter() - t0
            acc[1] += 1
            return out

        prob.path_costs = timed
        for seed in range(10):
            t = time.perf_counter()
            res = planners.get("ccavoa", waypoints=k).solve(prob, rng=seed)
            ts.append(time.perf_counter() - t)
            ok += bool(res)
            if res:
                lens.append(res.length)
        del prob.path_costs
        print(f"ccavoa whole-arm on {world:13s} (N=50, T=500, K={k}): median {np.median(ts):5.2f} s, "
              f"success {ok}/10, median flange length {np.median(lens) if lens else float('nan'):.3f} m, "
              f"path_costs {1e3 * pc_time[0] / max(pc_time[1], 1):.2f} ms/call ({pc_time[1] // 10} calls/plan)")
        t = time.perf_counter()
        res = planners.get("rrt_connect_joint").solve(prob, rng=0)
        print(f"rrt_connect_joint on {world:13s}: {time.perf_counter() - t:5.2f} s, success {bool(res)}")
        if prob.world.reference_path is not None:
            e = prob.evaluate_reference()
            print(f"reference path of {world}: length {e['length_m']:.3f} m, bare-capsule clearance "
                  f"{e['clearance_m']:.4f} m (margin {e['margin_m']} m, not included), valid {e['valid']}: {e['reason']}")


if __name__ == "__main__":
    main()
