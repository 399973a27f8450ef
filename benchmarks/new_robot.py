"""The MotionBenchMaker-style benchmark on a robot nobody tuned for (session 7, robot7): the problem sets of
``tests/data/new_robot/problems`` (MoveIt scenes + requests, 10 per scenario, seeded by its make_fixtures.py):
``rk6_cell`` and ``rk6_shelf`` for the KUKA-like 6-axis OPW arm with mesh links and a spindle tool, ``track_line``
for the same arm on a 3 m linear track (7 joints, the first prismatic). Same code as ``benchmarks/mbm.py``
(:func:`armplan.bench.mbm.run`: the problem's rigorous continuous check for every planner, OMPL through armplan's
motion validator, every path re-checked by the independent dense check, its PLANNER_PARAMS and PROBLEM_KW), and
the conversion time of each scene (``armplan.convert.moveit.convert``, CPU, the robot model cached as in a
benchmark; the first call with the URDF load reported apart).

Usage::

    PYTHONPATH=src python benchmarks/new_robot.py [--scenarios rk6_cell,rk6_shelf,track_line] [--per-scenario 10]
        [--planners rrt_connect_compiled,ompl:RRTConnect] [--json out.json] [--quiet]
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from armplan.bench import mbm

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "new_robot"
PKG = DATA / "rk6_description"
ROBOT = {"rk6_cell": "rk6", "rk6_shelf": "rk6", "track_line": "rk6_track"}


def _mbm_script() -> Any:
    """benchmarks/mbm.py (its planner settings and problem keys: one place for both benchmarks)."""
    spec = importlib.util.spec_from_file_location("armplan_mbm_script", Path(__file__).with_name("mbm.py"))
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclasses look their module up there
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


def cases(scenarios: tuple[str, ...], per: int, problem_kw: dict) -> tuple[list[mbm.Case], dict[str, list[float]]]:
    """The problems as benchmark cases, and the conversion CPU time (s) of every scene (first call apart)."""
    from armplan.convert.moveit import convert
    from armplan.problems import make_problem
    from armplan.world import world_from_dict

    out, conv = [], {"first": [], "cached": []}
    for sc in scenarios:
        r = ROBOT[sc]
        urdf, srdf = PKG / "urdf" / f"{r}.urdf", PKG / "srdf" / f"{r}.srdf"
        d = DATA / "problems" / sc
        for i in range(1, per + 1):
            c0 = time.process_time()
            w = convert(d / f"scene{i:04d}.yaml", d / f"request{i:04d}.yaml", urdf, srdf)
            conv["first" if i == 1 else "cached"].append(time.process_time() - c0)

            def build(w: dict = w, i: int = i, sc: str = sc) -> Any:
                return make_problem(world_from_dict(w, f"{sc}/{i:04d}"), **problem_kw)
            out.append(mbm.Case(sc, i, build))
    return out, conv


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="rk6_cell,rk6_shelf,track_line")
    ap.add_argument("--per-scenario", type=int, default=10)
    ap.add_argument("--planners", default="rrt_connect_compiled,ompl:RRTConnect")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="write rows and summary to this file")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    script = _mbm_script()
    cs, conv = cases(tuple(s for s in a.scenarios.split(",") if s), a.per_scenario, script.PROBLEM_KW)
    t0 = time.perf_counter()
    rows = mbm.run(cs, [p for p in a.planners.split(",") if p], a.seed, script.PLANNER_PARAMS,
                   None if a.quiet else lambda s: print(s, file=sys.stderr, flush=True))
    summary = mbm.summarize(rows)
    print(mbm.format_table(summary))
    inv = [r for r in rows if not r["valid"]]
    print(f"\ninvalid problems (start or goal not a valid state under the model): {len(inv)}")
    for r in inv:
        print(f"  {r['scenario']} {r['index']}: {r['invalid_reason']}")
    cached = sorted(conv["cached"])
    print(f"convert per scene (CPU, robot model cached): median {1e3 * float(np.median(cached)):.1f} ms, "
          f"max {1e3 * cached[-1]:.1f} ms over {len(cached)}; first call of each robot (URDF + meshes + fit): "
          + ", ".join(f"{1e3 * x:.0f} ms" for x in conv["first"]))
    print(f"total wall {time.perf_counter() - t0:.1f} s")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "summary": summary, "convert_s": conv}, indent=1,
                                           default=str))
    bad = sum(s["dense_rejected"] for s in summary if s["scenario"] == "all")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
