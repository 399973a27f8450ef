"""Paper claim (sec. 5): CC-AVOA's arm path lowers the peak joint jerk by about 35 % against AVOA's.

Plans each arm world with ``avoa`` and ``ccavoa`` (paper setting N=50, T=500) over seeds, runs
both through the same joint-space pipeline (IK, QP smoothing, quintic timing from the joint
limits, 10 ms samples; ``armplan.trajectory.execute``) and compares the peak joint
jerk max_i max_t |d3 q_i / dt3| (rad/s^3), seed by seed.

    .venv/bin/python scripts/arm_jerk.py --seeds 10 --jobs 2 > docs/arm-jerk.md
"""
from __future__ import annotations

import argparse
import statistics
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.stats import mannwhitneyu, wilcoxon


def one(args: tuple[str, str, int]) -> dict:
    world, planner, seed = args
    import armplan
    from armplan.trajectory import execute

    prob = armplan.make_problem(world)
    r = armplan.planners.get(planner).solve(prob, rng=seed)
    out = {"world": world, "planner": planner, "seed": seed, "success": r.success, "time_s": r.time_s}
    if r.success:
        ex = execute(prob, r)
        jerk = np.abs(ex.samples.jerk)
        out.update(peak_jerk=float(jerk.max()), peak_jerk_joint=jerk.max(axis=0).tolist(), nodes=r.nodes,
                   length_mm=r.length * 1e3, duration_s=ex.duration, mode=ex.mode)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    tasks = [(w, p, s) for w in ("arm-seed", "arm-workcell") for p in ("avoa", "ccavoa") for s in range(a.seeds)]
    with ProcessPoolExecutor(a.jobs) as ex:
        rows = list(ex.map(one, tasks))
    print("## Arm: peak joint jerk, CC-AVOA vs AVOA\n")
    print(f"Command: `.venv/bin/python scripts/arm_jerk.py --seeds {a.seeds} --jobs {a.jobs}`; seeds 0..{a.seeds - 1}, "
          "N = 50, T = 500, the same trajectory pipeline for both (IK, QP smoothing, quintic timing at the "
          "joint limits, 10 ms samples). Peak jerk = max over joints and time of |jerk| (rad/s^3).\n")
    print("| world | planner | success | peak jerk median | mean | nodes median | flange path median (mm) | "
          "trajectory median (s) |")
    print("|---|---|---|---|---|---|---|---|")
    verdicts = []
    for w in ("arm-seed", "arm-workcell"):
        by = {}
        for p in ("avoa", "ccavoa"):
            rs = [r for r in rows if r["world"] == w and r["planner"] == p]
            ok = [r for r in rs if r["success"]]
            by[p] = {r["seed"]: r for r in ok}
            pj = [r["peak_jerk"] for r in ok]
            print(f"| {w} | {p} | {len(ok)}/{len(rs)} | {statistics.median(pj):.3g} | {np.mean(pj):.3g} | "
                  f"{statistics.median([r['nodes'] for r in ok]):.0f} | "
                  f"{statistics.median([r['length_mm'] for r in ok]):.0f} | "
                  f"{statistics.median([r['duration_s'] for r in ok]):.2f} |" if ok else f"| {w} | {p} | 0/{len(rs)} | | | | | |")
        common = sorted(set(by["avoa"]) & set(by["ccavoa"]))
        if len(common) >= 3:
            a_ = np.array([by["avoa"][s]["peak_jerk"] for s in common])
            c_ = np.array([by["ccavoa"][s]["peak_jerk"] for s in common])
            change = (np.median(c_) - np.median(a_)) / np.median(a_) * 100
            paired = np.median((c_ - a_) / a_) * 100
            try:
                pw = wilcoxon(c_, a_).pvalue
            except ValueError:
                pw = float("nan")
            pu = mannwhitneyu(c_, a_).pvalue
            verdicts.append(f"- **{w}**: median peak jerk {np.median(c_):.3g} (CC-AVOA) vs {np.median(a_):.3g} (AVOA): "
                            f"{change:+.1f} % (median of per-seed changes {paired:+.1f} %; Wilcoxon p = {pw:.3g}, "
                            f"Mann-Whitney p = {pu:.3g}, {len(common)} seeds where both succeeded).")
    print()
    print("\n".join(verdicts))
    print("\nThe paper reports about -35 %. A negative change means CC-AVOA's paths are smoother.")


if __name__ == "__main__":
    main()
