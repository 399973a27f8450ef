"""MotionBenchMaker (Franka Panda, 7 scenarios x 100 problems; any robot's set with --robot-dir) and our own
joint-space problems, side by side
with OMPL's RRT-Connect on the same validity checker (:mod:`armplan.bench.mbm`).

Each MotionBenchMaker problem (a MoveIt planning scene + motion plan request) is converted by
:func:`armplan.convert.moveit.convert` into an ``armplan-world/2`` world with the spherized Panda URDF and its
SRDF, planned in joint space (``space=joint``, margin 0 as MotionBenchMaker, the shortcut pass on, clearance
reported at the nodes only: ``clearance=False``), and every path is checked by the independent dense check.
A problem whose start or goal is not a valid state under our model is invalid and listed separately.

``--own`` runs the same code on worlds of our own making instead: seeded random spheres and boxes around the
Panda and around the UR5 test fixture (``tests/robot/data``), and the bundled FANUC worlds ``arm-seed`` and
``arm-workcell`` (Cartesian ends solved by the analytic IK) and ``arm-cell`` (world v2: joint-space ends; boxes, a cylinder, a capsule, a sphere).

Usage::

    PYTHONPATH=src python benchmarks/mbm.py [--per-scenario 5 | --all] [--scenarios box,cage]
        [--planners rrt_connect_compiled,ompl:RRTConnect,rrt_connect_joint,rrt_connect_compiled@s6] [--own]
        [--json out.json] [--quiet] [--robot-dir DIR]
    # another robot's set (the layout of KavrakiLab/vamp resources/ROBOT: ROBOT.srdf, ROBOT_spherized.urdf,
    # problems.tar.bz2 with <scenario>_ROBOT/ folders), e.g. --robot-dir vamp/resources/ur5
    # rrt_connect_compiled@s4: the compiled planner with session 4's shortcut pass (no floor, no patience)
    # rrt_connect_compiled@s5: session 5's defaults (per-capsule axis distances; the final path proven again)
    # rrt_connect_compiled@s6: session 6's defaults (every clearance entry measured at every sample)
    # the converted worlds as files, for ``armplan plan`` / ``armplan bench``:
    PYTHONPATH=src python benchmarks/mbm.py --write-worlds DIR --per-scenario 3
"""
from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
import json
import sys
import tarfile
import tempfile
import time
from pathlib import Path
from typing import Any

from armplan.bench import mbm

#: the MotionBenchMaker files: $ARMPLAN_MBM, else ../shared/benchmarks/mbm-panda beside the checkout
MBM = next((p for p in (Path(os.environ.get("ARMPLAN_MBM", "/nonexistent")),
                        Path(__file__).resolve().parents[1].parent / "shared" / "benchmarks" / "mbm-panda",
                        Path("/work/shared/benchmarks/mbm-panda")) if p.is_dir()), Path("mbm-panda"))
SCENARIOS = ("table_pick", "table_under_pick", "box", "bookshelf_small", "bookshelf_tall", "bookshelf_thin", "cage")
#: what both planners share: the problem's shortcut pass, armplan's validation and node removal; OMPL's own
#: simplifier is off so that the post-processing is identical, and OMPL gets a 10 s budget per problem
#: the compiled planner (rrt_connect_compiled) does the same node removal + shortcutting inside its one call and
#: keeps its defaults (1,000,000 iterations, 500,000 nodes, 20,000,000 motion checks, no wall-time limit)
PLANNER_PARAMS: dict[str, dict[str, Any]] = {"ompl:RRTConnect": {"simplify": False, "time_limit_s": 10.0},
                                             "rrt_connect_joint": {"max_iterations": 20000, "max_nodes": 40000},
                                             # session 4's pass (no shortcut floor, all 120 random shortcuts)
                                             "rrt_connect_compiled@s4": {"step_size": 0.3, "shortcut_floor": 0.0,
                                                                         "shortcut_patience": 0,
                                                                         "coarse_axes": False, "reprove": True,
                                                                         "prune_entries": False},
                                             # session 5's defaults (per-capsule axis distances, the finished
                                             # path proven again by the base class)
                                             "rrt_connect_compiled@s5": {"step_size": 0.3, "shortcut_patience": 5,
                                                                         "coarse_axes": False, "reprove": True,
                                                                         "prune_entries": False},
                                             # session 6's defaults (every clearance entry measured at every
                                             # sample, step 0.3 rad, patience 5)
                                             "rrt_connect_compiled@s6": {"step_size": 0.3, "shortcut_patience": 5,
                                                                         "prune_entries": False}}
PROBLEM_KW: dict[str, Any] = {"space": "joint", "margin": 0.0, "shortcut": True, "clearance": False}


@dataclass(frozen=True)
class RobotSet:
    """One robot's MotionBenchMaker folder (the layout of KavrakiLab/vamp ``resources/<robot>/``): ``<robot>.srdf``,
    ``<robot>_spherized.urdf`` (else ``<robot>.urdf``), and ``problems.tar.bz2`` (or ``problems/``) holding
    ``<scenario>_<robot>/{scene,request}NNNN.yaml``. Nothing here is Panda-specific: any robot's set is read the
    same way (``--robot-dir``)."""

    name: str
    urdf: Path
    srdf: Path | None
    problems: Path

    def scenarios(self) -> tuple[str, ...]:
        """The scenario names (folder names without the ``_<robot>`` suffix), sorted."""
        suffix = f"_{self.name}"
        return tuple(sorted(d.name[:-len(suffix)] if d.name.endswith(suffix) else d.name
                            for d in self.problems.iterdir() if d.is_dir() and any(d.glob("request*.yaml"))))

    def folder(self, scenario: str) -> Path:
        d = self.problems / f"{scenario}_{self.name}"
        return d if d.is_dir() else self.problems / scenario


def robot_set(root: Path = MBM) -> RobotSet:
    """Read a robot's MotionBenchMaker folder (see :class:`RobotSet`); the archive is unpacked once into a
    temporary folder per robot."""
    srdfs = sorted(root.glob("*.srdf"))
    names = [p.stem for p in srdfs] or [p.name[:-len("_spherized.urdf")] for p in sorted(root.glob("*_spherized.urdf"))]
    if not names:
        raise SystemExit(f"--robot-dir {root}: no ROBOT.srdf or ROBOT_spherized.urdf in it")
    name = names[0]
    urdf = next((p for p in (root / f"{name}_spherized.urdf", root / f"{name}.urdf") if p.exists()), None)
    if urdf is None:
        raise SystemExit(f"--robot-dir {root}: neither {name}_spherized.urdf nor {name}.urdf")
    probs = root / "problems"
    if not probs.is_dir():
        out = Path(tempfile.gettempdir()) / f"armplan-mbm-{name}"
        if not (out / "problems").is_dir():
            with tarfile.open(root / "problems.tar.bz2") as t:
                t.extractall(out, filter="data")
        probs = out / "problems"
    srdf = root / f"{name}.srdf"
    return RobotSet(name, urdf, srdf if srdf.exists() else None, probs)


def _indices(d: Path, per_scenario: int | None) -> list[int]:
    found = sorted(int(p.stem[len("request"):]) for p in d.glob("request*.yaml") if p.stem[len("request"):].isdigit())
    return found if per_scenario is None else found[:per_scenario]


def mbm_cases(scenarios: tuple[str, ...], per_scenario: int | None, rs: RobotSet | None = None) -> list[mbm.Case]:
    """The MotionBenchMaker problems as cases (``per_scenario`` first problems of each, ``None``: all)."""
    from armplan.convert.moveit import convert
    from armplan.problems import make_problem
    from armplan.world import world_from_dict

    rs = rs or robot_set()
    cases = []
    for sc in scenarios:
        d = rs.folder(sc)
        for i in _indices(d, per_scenario):
            def build(i: int = i, d: Path = d) -> Any:
                w = world_from_dict(convert(d / f"scene{i:04d}.yaml", d / f"request{i:04d}.yaml", rs.urdf, rs.srdf),
                                    f"{d.name}/{i:04d}")
                return make_problem(w, **PROBLEM_KW)
            cases.append(mbm.Case(sc, i, build))
    return cases


def own_cases(per_scenario: int) -> list[mbm.Case]:
    """Our own worlds through the same code: random scenes for the Panda and the UR5 fixture, the FANUC."""
    from armplan.robot.urdf import load_urdf

    cases = []
    if (MBM / "panda_spherized.urdf").exists():
        panda = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
        cases += mbm.random_cases(panda, per_scenario, seed=0, scenario="panda-random")
    ur5 = Path(__file__).resolve().parents[1] / "tests" / "robot" / "data" / "ur5_dh.urdf"
    if ur5.exists():
        import dataclasses

        # its test spheres on the joint axes make self pairs that cut the joint box into slabs: obstacles only
        m = dataclasses.replace(load_urdf(ur5), self_collision=False)
        cases += mbm.random_cases(m, per_scenario, seed=1, scenario="ur5-random", margin=0.01)
    cases += mbm.world_cases(["arm-seed", "arm-workcell", "arm-cell"])
    return cases


def write_worlds(out: Path, scenarios: tuple[str, ...], per_scenario: int | None, rs: RobotSet | None = None) -> int:
    """Write the converted MotionBenchMaker worlds as ``armplan-world/2`` JSON files (for ``armplan plan``)."""
    from armplan.convert.moveit import convert

    rs = rs or robot_set()
    out.mkdir(parents=True, exist_ok=True)
    k = 0
    for sc in scenarios:
        d = rs.folder(sc)
        for i in _indices(d, per_scenario):
            w = convert(d / f"scene{i:04d}.yaml", d / f"request{i:04d}.yaml", rs.urdf, rs.srdf)
            (out / f"{sc}-{i:04d}.json").write_text(json.dumps(w, indent=1))
            k += 1
    return k


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per-scenario", type=int, default=5, help="first N problems of each scenario (default 5)")
    ap.add_argument("--all", action="store_true", help="all 100 problems of every scenario")
    ap.add_argument("--robot-dir", default=str(MBM),
                    help="a robot's MotionBenchMaker folder (ROBOT.srdf, ROBOT_spherized.urdf, problems.tar.bz2; "
                         "the layout of KavrakiLab/vamp resources/ROBOT); default: the Panda set")
    ap.add_argument("--scenarios", default=None, help="comma-separated; default: every scenario of the robot's set")
    ap.add_argument("--planners", default="rrt_connect_compiled,ompl:RRTConnect")
    ap.add_argument("--own", action="store_true", help="our own worlds instead of MotionBenchMaker")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="write rows and summary to this file")
    ap.add_argument("--write-worlds", help="only write the converted worlds into this folder")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    rs = None if a.own else robot_set(Path(a.robot_dir))
    scen = tuple(s for s in a.scenarios.split(",") if s) if a.scenarios else (
        SCENARIOS if rs is None or set(rs.scenarios()) == set(SCENARIOS) else rs.scenarios())
    if rs is not None:
        missing = [sc for sc in scen if not rs.folder(sc).is_dir()]
        if missing:
            raise SystemExit(f"--scenarios: {', '.join(missing)} not in {rs.problems}; there: {', '.join(rs.scenarios())}")
    per = None if a.all else a.per_scenario
    if a.write_worlds:
        print(f"{write_worlds(Path(a.write_worlds), scen, per, rs)} worlds written to {a.write_worlds}")
        return 0
    cases = own_cases(a.per_scenario) if a.own else mbm_cases(scen, per, rs)
    t0 = time.perf_counter()
    rows = mbm.run(cases, [p for p in a.planners.split(",") if p], a.seed, PLANNER_PARAMS,
                   None if a.quiet else lambda s: print(s, file=sys.stderr, flush=True))
    summary = mbm.summarize(rows)
    print(mbm.format_table(summary))
    phases = mbm.phase_table(rows)
    if phases.count("\n") > 1:
        print("\nwhere the work goes (medians over solved cases; CPU per sample over the whole call, whose base class "
              "proves the finished path again only with reprove=True):")
        print(phases)
    inv = [r for r in rows if not r["valid"]]
    print(f"\ninvalid problems (start or goal not a valid state under the model): {len(inv)}")
    for r in inv:
        print(f"  {r['scenario']} {r['index']}: {r['invalid_reason']}")
    setup = sorted(r["setup_s"] for r in rows)
    print(f"convert + problem setup per case: median {1e3 * setup[len(setup) // 2]:.1f} ms; "
          f"total wall {time.perf_counter() - t0:.1f} s")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "summary": summary}, indent=1, default=str))
    bad = sum(s["dense_rejected"] for s in summary if s["scenario"] == "all")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
