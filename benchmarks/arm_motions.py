"""Arm motions a robot programmer would run: cycle time against the obstacle-free bound (issue 9 targets).

Per arm world (the bundled ones and seeded worlds of our own making: pillars, shelves, gates, an
obstacle on the straight joint path, start and goal on opposite sides of the robot, a tight cell under a
low ceiling between walls) and per planner (default: the default arm plan -- ``cycle_time`` on the
``cycle-time`` preset, what ``armplan plan`` runs -- and the joint-space RRT-Connect on the plain arm
problem, in the same process), it plans,
executes the planner's joint path (``--timing time-optimal``: :func:`armplan.trajectory.execute_joint_path`,
the motion every export writes -- QP smoothing, ``CNT`` corners only where the blend region is proven free, the
faster of blended and stop-at-every-waypoint; ``quintic``: the paper's spline, not re-checked here) and prints

* ``T`` the executed trajectory duration (s), ``bound`` the obstacle-free lower bound (s,
  :mod:`armplan.trajectory.bounds`) and ``ratio = T / bound``; ``corners`` and ``cnt`` what the execution chose;
* ``path`` the time-optimal timing of the same joint path with corner blends of free size (half the shorter
  chord) checked on their own samples by the continuous whole-arm check but *not* proven inside a ``CNT``
  region (what sessions 2-4 reported as ``T``), and ``fine`` the same path stopping at every waypoint: with the
  bounds, the breakdown of where the time goes (docs/arm-motions.md);
* ``ok`` success; ``limits`` the largest of |qd|/vmax, |qdd|/amax, |jerk|/jmax, |tau|/tau_max
  over 1 ms samples of the executed motion (<= 1 means no limit exceeded); ``jerk`` the peak jerk ratio;
* ``dense`` the smallest bare-capsule clearance (mm) of the motion sampled at 1 ms under the
  independent numpy reference check (``dense_path_clearance``), and whether it keeps the margin;
* ``plan_s`` the planner's ``time_s`` (wall, warm: every planner is run once untimed per world first),
  ``cpu_s`` the CPU time of the solve on its one thread (what the machine's load does not inflate),
  ``timing`` the time of the timing step (corner checks, LPs, verification);
* ``ratio_j = T / bound_j``: against the same bound **with** the jerk limits (each joint's double-S
  profile, :func:`armplan.trajectory.bounds.duration_bound` ``jerk=True``), the floor of any jerk-limited motion;
* ``ratio_l = T / bound_l``: against the fastest **straight joint line** between the two points with the jerk
  limits, obstacles ignored (``duration_bound(..., line=True)``: the joints in step, rest to rest), what a direct
  move can reach at best. ``bound_j`` is the smaller of its own search and the per-joint time at the line
  search's pair (both searches are sampled, so each can miss the other's minimum).

Worlds whose start or goal is a joint configuration (``arm-cell``) are left out: the bound assumes free flange
orientations at both ends. ``--part K/N`` runs the K-th of N slices of the world list (to keep each hold of the
measurement lock short); ``cpu/ref`` is the cycle-time CPU over the same process's ``rrt_connect_joint`` CPU.

A planner is ``name`` (on the paper's arm problem) or ``name@preset`` (``cycle_time`` means
``cycle_time@cycle-time``). ``--busy`` runs a busy neighbour process (``while True: pass``) throughout.

Targets (issue 9): median ratio <= 1.25, every ratio <= 1.6, 100 % success, no limit exceeded,
every plan valid under the dense check, planning <= 0.5 s.

Usage::

    PYTHONPATH=src python benchmarks/arm_motions.py [--seeds 3] [--generated 6] [--planners cycle_time,rrt_connect_joint]
        [--timing time-optimal] [--world-seed 1] [--busy] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from typing import Any

import numpy as np

from armplan import planners
from armplan.problems import make_problem
from armplan.robot.collision import dense_path_clearance
from armplan.robot.dynamics import DEFAULT_FRICTION, rnea_fanuc
from armplan.trajectory import quintic_trajectory, time_optimal_trajectory
from armplan.trajectory.actuators import TAU_PEAK_URDF_EFFORT
from armplan.errors import InputError
from armplan.trajectory.bounds import rest_to_rest_time, world_duration_bound
from armplan.trajectory.execution import execute_joint_path
from armplan.trajectory.path import chord_check
from armplan.world import bundled_worlds, load_world, world_from_dict

KINDS = ("pillars", "shelf", "gate", "blocker", "opposite", "tight")


# ------------------------------------------------------------------------------------------------ worlds

def _polar(r: float, th: float, z: float) -> list[float]:
    return [r * math.cos(th) * 1e3, r * math.sin(th) * 1e3, z * 1e3]


def _box(c: list[float], size: list[float]) -> dict:
    return {"type": "box", "center": [float(x) for x in c], "size": [float(x) for x in size]}


def _sphere(c: list[float], r: float) -> dict:
    return {"type": "sphere", "center": [float(x) for x in c], "radius": float(r)}


def _candidate(kind: str, rng: np.random.Generator, i: int) -> dict:
    """One random world of ``kind`` (mm, fanuc_world frame; robot base at the origin)."""
    r0, r1 = rng.uniform(1.5, 2.2, 2)
    z0, z1 = rng.uniform(0.0, 0.8, 2)
    th0 = rng.uniform(-1.2, 1.2)
    obs: list[dict] = []
    if kind == "opposite":
        th1 = th0 + math.pi + rng.uniform(-0.35, 0.35)
        th1 = (th1 + math.pi) % (2 * math.pi) - math.pi
        # a post beside the robot on one side, a sphere on the other: the arm must pick its way round
        side = th0 + math.pi / 2 * rng.choice([-1, 1])
        obs.append(_box(_polar(1.3, side, 0.6), [250, 250, 1600]))
        obs.append(_sphere(_polar(1.6, side + math.pi, 0.5), 150))
    else:
        th1 = th0 + rng.choice([-1, 1]) * rng.uniform(1.0, 1.9)
    mid = 0.5 * (th0 + th1)
    rm = 0.5 * (r0 + r1)
    if kind == "pillars":
        for k in range(int(rng.integers(3, 6))):
            th = th0 + (k + 1) / 6.0 * (th1 - th0)
            obs.append(_box(_polar(rng.uniform(1.2, 2.3), th, 0.7), [200, 200, 1600]))
    elif kind == "shelf":
        # a shelf board over the goal and one under the start's height band, at the goal's azimuth
        obs.append(_box(_polar(r1, th1, z1 + 0.45), [700, 900, 40]))
        obs.append(_box(_polar(rm, mid, z0 + 0.9), [600, 600, 40]))
    elif kind == "gate":
        # a radial wall across the way (a row of boxes at the middle azimuth) with an opening
        lo = rng.uniform(0.0, 0.2)
        hi = lo + rng.uniform(1.0, 1.3)
        for r in np.arange(1.25, 2.7, 0.25):
            obs.append(_box(_polar(r, mid, (lo - 0.4) / 2), [260, 260, (lo + 0.4) * 1e3]))
            obs.append(_box(_polar(r, mid, (hi + 2.0) / 2), [260, 260, (2.0 - hi) * 1e3]))
    elif kind == "blocker":
        pass  # placed after the start and goal configurations are known (see _world)
    elif kind == "tight":
        # a tight cell: a low ceiling over the work zone and walls just beyond the start and the goal
        top = max(z0, z1) + rng.uniform(0.9, 1.2)
        obs.append(_box([0.0, 0.0, (top + 0.1) * 1e3], [5000, 5000, 200]))
        for r, th in ((r0, th0), (r1, th1)):
            obs.append(_box(_polar(r + rng.uniform(0.45, 0.6), th, 0.6), [150, 1400, 1800]))
    return {"format": "armplan-world/1", "name": f"gen-{kind}-{i}", "units": "mm", "frame": "fanuc_world",
            "robot": "fanuc_r2000ic_165f",
            "description": f"generated ({kind}, seed {i}) by benchmarks/arm_motions.py",
            "bounds": {"lower": [-2800, -2800, -400], "upper": [2800, 2800, 2000]},
            "start": _polar(r0, th0, z0), "goal": _polar(r1, th1, z1), "obstacles": obs}


def _world(kind: str, rng: np.random.Generator, i: int, tries: int = 60):
    """A valid generated world: start and goal reachable and free, straight joint line not free."""
    for _ in range(tries):
        d = _candidate(kind, rng, i)
        if kind == "blocker":
            try:
                pr = make_problem(world_from_dict(dict(d, obstacles=[])))
            except Exception:
                continue
            q, code, _, _ = pr.configurations(np.stack([pr.world.start, pr.world.goal]))
            if (code != 0).any():
                continue
            qm = 0.5 * (q[0] + q[1])  # an obstacle at the flange and elbow of the straight joint line's middle
            fk = pr.flange_positions(qm[None])[0]
            d["obstacles"] = [_sphere(list(fk * 1e3), 180)]
        try:
            w = world_from_dict(d)
            pr = make_problem(w)
        except Exception:
            continue
        if pr.check_endpoints() is not None:
            continue
        q, code, _, _ = pr.configurations(np.stack([w.start, w.goal]))
        if (code != 0).any():
            continue
        if bool(pr.validate_joint_path(q)):
            continue  # the straight joint motion is free: too easy
        return w
    raise RuntimeError(f"could not generate a '{kind}' world")


def generated_worlds(n: int, seed: int = 0) -> list:
    rng = np.random.default_rng(seed)
    return [_world(KINDS[i % len(KINDS)], rng, i) for i in range(n)]


# ------------------------------------------------------------------------------------------------ checks

def limit_ratios(problem: Any, tr: Any, dt: float = 1e-3, payload: float = 165.0) -> tuple[dict, Any]:
    """Largest limit ratios of the motion at ``dt`` samples (payload and friction in the torques)."""
    m = problem.robot
    s = tr.sample_uniform(dt)
    tau = rnea_fanuc(m.chain, s.q, s.qd, s.qdd, payload=payload or None, friction=DEFAULT_FRICTION)
    return {"vel": float((np.abs(s.qd) / m.velocity).max()), "acc": float((np.abs(s.qdd) / m.acceleration).max()),
            "jerk": float((np.abs(s.jerk) / m.jerk).max()), "torque": float((np.abs(tau) / TAU_PEAK_URDF_EFFORT).max()),
            "pos": float(m.limit_excess(s.q).max())}, s


def timed(problem: Any, joint_path: np.ndarray, timing: str) -> Any:
    """The timed motion of a checked joint path: ``time-optimal`` (blends checked with the problem's
    continuous whole-arm check) or ``quintic`` (the paper's C4 spline through the waypoints)."""
    if timing == "time-optimal":
        return time_optimal_trajectory(joint_path, model=problem.robot, check=chord_check(problem))
    if timing == "quintic":
        return quintic_trajectory(joint_path, model=problem.robot)
    raise SystemExit(f"--timing: must be time-optimal or quintic, got {timing!r}")


def _planner(spec: str) -> tuple[str, str | None]:
    name, _, preset = spec.partition("@")
    if name == "cycle_time" and not preset:
        preset = "cycle-time"
    return name, preset or None


def run(world: Any, planner_names: list[str], seeds: int, timing: str, bound_cache: dict) -> list[dict]:
    if world.name not in bound_cache:
        pr0 = make_problem(world)
        b_line = world_duration_bound(pr0, line=True)
        per_joint_at_line_pair = float(rest_to_rest_time(b_line.q_start, b_line.q_goal, pr0.robot.velocity,
                                                         pr0.robot.acceleration, jerk=pr0.robot.jerk))
        bound_cache[world.name] = (world_duration_bound(pr0).duration_s,
                                   min(world_duration_bound(pr0, jerk=True).duration_s, per_joint_at_line_pair),
                                   b_line.duration_s)
    bound, bound_j, bound_l = bound_cache[world.name]
    rows = []
    for spec in planner_names:
        name, preset = _planner(spec)
        pr = make_problem(world, preset=preset) if preset else make_problem(world)
        arm = getattr(pr, "arm", pr)
        pl = planners.get(name)
        pl.solve(pr, rng=10_000)  # warm-up (compiles), not counted
        for seed in range(seeds):
            c0 = time.thread_time()
            res = pl.solve(pr, rng=seed)
            cpu = time.thread_time() - c0
            if pr is not arm:
                res = pr.to_arm_result(res)
            row: dict[str, Any] = {"world": world.name, "planner": spec, "seed": seed, "ok": bool(res.success),
                                   "plan_s": float(res.time_s), "cpu_s": cpu, "bound_s": bound, "bound_j_s": bound_j,
                                   "bound_l_s": bound_l}
            if res.success:
                jp = np.asarray(res.joint_path, dtype=float)
                t0 = time.perf_counter()
                if timing == "time-optimal":
                    # the motion the product ships (every export writes it): QP smoothing, CNT corners only where
                    # their blend region is proven free, the faster of blended and stop-at-every-waypoint
                    ex = execute_joint_path(arm, jp)
                    tr, ex_corners = ex.trajectory, ex.corners
                else:
                    tr, ex_corners = timed(arm, jp, timing), "quintic"
                row["exec_s"] = time.perf_counter() - t0
                lim, s = limit_ratios(arm, tr)
                clr = dense_path_clearance(arm.robot, world.obstacles, s.q, arm.frame)
                row.update(T=tr.duration, ratio=tr.duration / bound, ratio_j=tr.duration / bound_j,
                           ratio_l=tr.duration / bound_l,
                           limits=max(lim["vel"], lim["acc"], lim["jerk"], lim["torque"]), jerk=lim["jerk"],
                           torque=lim["torque"], pos_excess=lim["pos"], dense_mm=clr * 1e3,
                           dense_ok=bool(clr >= arm.margin - 1e-4 and lim["pos"] <= 1e-9),
                           nodes=len(jp), found_by=res.extras.get("found_by", ""), corners=ex_corners,
                           cnt="/".join(str(int(c)) for c in ex.cnt[1:-1]) if timing == "time-optimal" else "")
                if timing == "time-optimal":
                    # where the time goes (docs/arm-motions.md): the planner's path with free-size blends checked
                    # on their own samples (no CNT region proof), and the same path stopping at every waypoint
                    row["T_path"] = timed(arm, jp, timing).duration
                    row["T_fine"] = time_optimal_trajectory(jp, model=arm.robot, blend=0.0).duration
            rows.append(row)
            print(_fmt(row), flush=True)
    return rows


def _fmt(r: dict) -> str:
    if not r["ok"]:
        return f"{r['world']:<18} {r['planner']:<18} {r['seed']:>3}  FAILED  plan {r['plan_s']:.3f} s"
    return (f"{r['world']:<18} {r['planner']:<18} {r['seed']:>3}  T {r['T']:6.3f} s  bound {r['bound_s']:5.3f} s  "
            f"ratio {r['ratio']:5.2f} (jerk bound {r['ratio_j']:4.2f}, line {r['ratio_l']:4.2f})  limits {r['limits']:5.3f}  jerk {r['jerk']:5.3f}  "
            f"dense {r['dense_mm']:6.1f} mm {'ok' if r['dense_ok'] else 'BAD'}  plan {r['plan_s']:6.3f} s  "
            f"cpu {r['cpu_s']:6.3f} s  timing {r['exec_s']:5.2f} s  {r['nodes']} nodes {r['corners']} cnt {r.get('cnt', '')} "
            f"{r['found_by']}" + (f"  path {r['T_path']:6.3f} fine {r['T_fine']:6.3f}" if "T_path" in r else ""))


def summary(rows: list[dict]) -> None:
    print("\nsummary per planner (all worlds):")
    for name in sorted({r["planner"] for r in rows}):
        rs = [r for r in rows if r["planner"] == name]
        ok = [r for r in rs if r["ok"]]
        if not ok:
            print(f"  {name}: 0/{len(rs)} succeeded")
            continue
        ratios = np.array([r["ratio"] for r in ok])
        per_world: dict[str, list[float]] = {}
        for r in ok:
            per_world.setdefault(r["world"], []).append(r["ratio"])
        worst = max(float(np.median(v)) for v in per_world.values())
        print(f"  {name}: success {len(ok)}/{len(rs)} (target 100 %); ratio median {np.median(ratios):.3f} "
              f"(target <= 1.25), max {ratios.max():.3f}, worst world median {worst:.3f} (target <= 1.6); "
              f"against the jerk-limited bound: median {np.median([r['ratio_j'] for r in ok]):.3f}, max "
              f"{max(r['ratio_j'] for r in ok):.3f}; against the jerk-limited straight line: median "
              f"{np.median([r['ratio_l'] for r in ok]):.3f}, max {max(r['ratio_l'] for r in ok):.3f}; limits max {max(r['limits'] for r in ok):.4f} (target <= 1); "
              f"dense valid {sum(r['dense_ok'] for r in ok)}/{len(ok)} (target all); plan time median "
              f"{np.median([r['plan_s'] for r in rs]):.3f} s wall, {np.median([r['cpu_s'] for r in rs]):.3f} s cpu, "
              f"max {max(r['plan_s'] for r in rs):.3f} s wall, {max(r['cpu_s'] for r in rs):.3f} s cpu "
              f"(target <= 0.5); timing median {np.median([r['exec_s'] for r in ok]):.2f} s")
        if all("T_path" in r for r in ok):
            kinds = {k: sum(r["corners"] == k for r in ok) for k in ("blended", "fine", "fine-faster")}
            print(f"    where the time goes (medians over runs): jerk floor / bound "
                  f"{np.median([r['bound_j_s'] / r['bound_s'] for r in ok]):.3f}, line floor / bound "
                  f"{np.median([r['bound_l_s'] / r['bound_s'] for r in ok]):.3f}, path with free blends / bound "
                  f"{np.median([r['T_path'] / r['bound_s'] for r in ok]):.3f}, path stopping at every waypoint / "
                  f"bound {np.median([r['T_fine'] / r['bound_s'] for r in ok]):.3f}, executed / bound "
                  f"{np.median(ratios):.3f}; executed / free blends median "
                  f"{np.median([r['T'] / r['T_path'] for r in ok]):.3f}, max {max(r['T'] / r['T_path'] for r in ok):.3f}; "
                  f"executed corners {kinds}")
        cpu_w: dict[str, list[float]] = {}
        for r in rs:
            cpu_w.setdefault(r["world"], []).append(r["cpu_s"])
        slow = {w: max(v) for w, v in cpu_w.items() if max(v) > 0.5}
        print(f"    worlds with a plan over 0.5 s cpu: {len(slow)}/{len(cpu_w)} "
              + ", ".join(f"{w} {v:.2f}" for w, v in sorted(slow.items())))
    names = sorted({r["planner"] for r in rows})
    if len(names) == 2:  # same-process CPU ratio per world (load-independent to first order)
        per = {}
        for r in rows:
            per.setdefault(r["world"], {}).setdefault(r["planner"], []).append(r["cpu_s"])
        q = [np.median(v[names[0]]) / np.median(v[names[1]]) for v in per.values() if len(v) == 2]
        print(f"  cpu {names[0]} / {names[1]} per world (same process): median {np.median(q):.2f}, "
              f"max {max(q):.2f}")


def markdown(rows: list[dict], planner: str = "cycle_time", ref: str = "rrt_connect_joint") -> str:
    """Per-world table of docs/arm-motions.md: bounds, then the planner's path with free blends, the same path
    stopping at every waypoint and the executed motion (seeds in order), the executed T/bound, the corners the
    execution chose, CPU, and the reference planner's executed T."""
    out = ["| world | bound s | jerk bound s | line bound s | path, free blends s | path, FINE s | executed T s | "
           "T/bound | corners | cpu s | " + ref + " T s |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    worlds = sorted(dict.fromkeys(r["world"] for r in rows),  # bundled worlds first, then generated by index
                    key=lambda w: (w.startswith("gen-"), int(w.rsplit("-", 1)[1]) if w.startswith("gen-") else 0, w))
    f = lambda rs, k, fmt="{:.3f}": ", ".join(fmt.format(r[k]) if r["ok"] and k in r else "-" for r in rs)  # noqa: E731
    for w in worlds:
        rs = sorted((r for r in rows if r["world"] == w and r["planner"] == planner), key=lambda r: r["seed"])
        rr = sorted((r for r in rows if r["world"] == w and r["planner"] == ref), key=lambda r: r["seed"])
        if not rs:
            continue
        r0 = rs[0]
        out.append(f"| {w} | {r0['bound_s']:.3f} | {r0['bound_j_s']:.3f} | {r0['bound_l_s']:.3f} | {f(rs, 'T_path')} | "
                   f"{f(rs, 'T_fine')} | {f(rs, 'T')} | {f(rs, 'ratio', '{:.2f}')} | "
                   f"{', '.join(str(r.get('corners', '')) + (' ' + r['cnt'] if r.get('cnt') else '') for r in rs)} | "
                   f"{f(rs, 'cpu_s', '{:.2f}')} | {f(rr, 'T')} |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--generated", type=int, default=12, help="number of generated worlds (kinds in turn)")
    ap.add_argument("--world-seed", type=int, default=1, help="seed of the generated worlds (the cycle-time "
                    "planner was tuned on world seed 0; report on another)")
    ap.add_argument("--planners", default="cycle_time,rrt_connect_joint")
    ap.add_argument("--busy", action="store_true", help="run a busy neighbour process throughout")
    ap.add_argument("--timing", default="time-optimal")
    ap.add_argument("--worlds", default=None, help="comma-separated bundled worlds (default: every arm world)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--part", default="1/1", help="K/N: run the K-th of N slices of the world list")
    ap.add_argument("--summarise", default=None, help="comma-separated --json files of earlier runs (parts): "
                    "print their joint summary and exit")
    ap.add_argument("--markdown", action="store_true", help="with --summarise: also print the per-world table")
    ap.add_argument("--cnt-levels", default=None, help="comma-separated CNT ladder of the execution (default: "
                    "armplan.trajectory.blend.CNT_LEVELS)")
    a = ap.parse_args(argv)
    if a.summarise:
        rows = []
        for f in a.summarise.split(","):
            with open(f) as fh:
                rows += json.load(fh)["rows"]
        summary(rows)
        if a.markdown:
            print(markdown(rows))
        return 0
    if a.cnt_levels:  # e.g. 100,50,25: the CNT ladder before session 5 (same paths; the execution only)
        import armplan.trajectory.execution as execution

        execution.CNT_LEVELS = tuple(int(x) for x in a.cnt_levels.split(","))
    names = a.worlds.split(",") if a.worlds else [w for w in bundled_worlds() if load_world(w).is_arm]
    worlds = []
    for w in [load_world(w) for w in names]:
        try:
            make_problem(w)
        except InputError as e:  # joint-space ends: the bound's free orientations do not apply
            print(f"{w.name}: left out ({e})")
            continue
        worlds.append(w)
    worlds += generated_worlds(a.generated, a.world_seed)
    k, n = (int(x) for x in a.part.split("/"))
    worlds = worlds[k - 1::n]
    rows: list[dict] = []
    cache: dict = {}
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if a.busy else None
    try:
        for w in worlds:
            rows += run(w, a.planners.split(","), a.seeds, a.timing, cache)
    finally:
        if busy is not None:
            busy.kill()
            busy.wait()
    summary(rows)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"rows": rows, "args": vars(a)}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
