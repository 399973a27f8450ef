"""The docs/arm-motions.md table: every bundled arm world x planner configuration, as ``armplan plan`` runs it.

Each row is one ``armplan plan WORLD ... --json`` run in this process (after one untimed warm-up run of the
same command, so compilation is outside ``plan s``); the figures are those of the executed motion, the
:class:`~armplan.trajectory.Execution` every export writes (``trajectory.metrics``): duration ``T``, the
world's obstacle-free bound (:func:`armplan.trajectory.bounds.world_duration_bound`) and ``T / bound``,
flange travel, joint travel per joint (deg), peak jerk per joint (rad/s^3), the smallest whole-arm
clearance along the executed trajectory (rigorous over the chords between its 10 ms samples, bare
capsules), and the planner's ``time_s``.

Usage::

    PYTHONPATH=src python benchmarks/arm_table.py [--seed 0] [--worlds arm-seed,arm-workcell] [--json out.json]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import sys

from armplan.cli import main
from armplan.problems import make_problem
from armplan.trajectory.bounds import world_duration_bound

#: label -> the ``armplan plan`` arguments after the world
CONFIGS: dict[str, list[str]] = {
    "default (cycle-time)": [],
    "paper (--preset paper)": ["--preset", "paper"],
    "ccavoa (cycle-time)": ["--planner", "ccavoa"],
    "ccavoa, approach per waypoint": ["--preset", "paper", "--set", "orientation=waypoint", "--set",
                                      "objective=time", "--timing", "time-optimal"],
    "rrt_connect_joint": ["--planner", "rrt_connect_joint"],
}


def _plan(argv: list[str]) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        main(["plan", *argv, "--json"])
    return json.loads(buf.getvalue())


def rows(worlds: list[str], seed: int) -> list[dict]:
    """One dict per (world, configuration): the figures of the module docstring."""
    out = []
    for w in worlds:
        bound = world_duration_bound(make_problem(w)).duration_s
        for label, extra in CONFIGS.items():
            argv = [w, "--seed", str(seed), *extra]
            _plan(argv)  # warm-up: compile / load every kernel this configuration uses
            d = _plan(argv)
            tr = d.get("trajectory") or {}
            m = tr.get("metrics") or {}
            out.append({"world": w, "config": label, "planner": d.get("planner"), "success": d.get("success"),
                        "timing": tr.get("timing"), "T_s": m.get("duration_s"), "bound_s": bound,
                        "ratio": None if not m else m["duration_s"] / bound,
                        "flange_mm": m.get("flange_travel_mm"),
                        "joint_travel_deg": [math.degrees(x) for x in m.get("joint_travel_rad", [])],
                        "peak_jerk": m.get("peak_jerk_rad_s3", []), "clearance_mm": m.get("clearance_mm"),
                        "plan_s": d.get("time_s")})
            print(f"{w} {label}: {out[-1]['T_s']}", file=sys.stderr, flush=True)
    return out


def markdown(rs: list[dict]) -> str:
    """The table of docs/arm-motions.md."""
    head = ("| world | configuration (planner, timing) | T s | bound s | T/bound | flange mm | joint travel J1..J6 deg "
            "| peak jerk J1..J6 rad/s^3 | clearance mm | plan s |\n|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rs:
        if not r["success"]:
            lines.append(f"| {r['world']} | {r['config']} ({r['planner']}) | failed | {r['bound_s']:.3f} | | | | | | "
                         f"{r['plan_s']:.2f} |")
            continue
        jt = " / ".join(f"{x:.0f}" for x in r["joint_travel_deg"])
        pj = " / ".join(f"{x:.1f}" for x in r["peak_jerk"])
        lines.append(f"| {r['world']} | {r['config']} ({r['planner']}, {r['timing']}) | {r['T_s']:.3f} | "
                     f"{r['bound_s']:.3f} | {r['ratio']:.2f} | {r['flange_mm']:.0f} | {jt} | {pj} | "
                     f"{r['clearance_mm']:.1f} | {r['plan_s']:.2f} |")
    return "\n".join(lines)


def _main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--worlds", default="arm-seed,arm-workcell")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    rs = rows(a.worlds.split(","), a.seed)
    print(markdown(rs))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rs, f, indent=1)


if __name__ == "__main__":
    _main()
