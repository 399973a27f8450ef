"""The ``armplan`` command line.

Exit codes: 0 success, 1 no valid path found (the JSON is still printed), 2 bad input
(one line on stderr, never a traceback). Output lengths are in the world file's units
(mm for arm worlds), joint values in radians (FANUC convention).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from . import __version__, _jit
from ._io import prepare_output
from ._json import jsonable as _jsonable
from ._usage import OneLineParser
from .errors import ArmplanError, InputError, UnknownNameError, did_you_mean, one_line
from .params import Param

#: the ``--seed`` option (checked here so that its message names the option, not ``rng``)
SEED = Param("seed", 0, "int", "random seed of the run", range=(0, None))


def _value(text: str) -> Any:
    """``--set`` values: JSON where it parses (numbers, true, null, lists), else the raw string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_sets(items: Sequence[str] | None) -> dict[str, Any]:
    """``["key=value", ...]`` -> dict; a malformed item names itself."""
    out: dict[str, Any] = {}
    for it in items or []:
        if "=" not in it or not it.split("=", 1)[0].strip():
            raise InputError(f"--set {it!r}: must be key=value")
        k, v = it.split("=", 1)
        out[k.strip()] = _value(v)
    return out


# ------------------------------------------------------------------------------------------------
def cmd_worlds(args: argparse.Namespace) -> int:
    from .world import bundled_worlds, load_world

    rows = [load_world(n) for n in bundled_worlds()]
    if args.json:
        print(json.dumps({"worlds": [{"name": w.name, "dim": w.dim, "units": w.units, "robot": w.robot,
                                      "obstacles": len(w.obstacles), "description": w.description}
                                     for w in rows]}))
    else:
        for w in rows:
            print(w.summary())
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from .world import load_world

    w = load_world(args.world)
    if w.is_arm and w.format != "armplan-world/1":
        # version 2: the robot (URDF, SRDF, tool) and joint-space ends are checked against the model too
        from .robot import world_joint_ends, world_robot

        model = world_robot(w)
        world_joint_ends(w, model)
    print(f"ok: {w.summary()}")
    return 0


def cmd_convert(args: argparse.Namespace) -> int:
    from ._io import prepare_output
    from .convert.moveit import convert_files
    from .world import world_from_dict

    out = prepare_output(args.output, "--output")
    w = convert_files(args.scene, args.request, args.urdf, args.srdf, out, group=args.group, name=args.name)
    world = world_from_dict(w, str(out))  # the file written must load; say what it holds
    print(f"wrote {out}: {world.summary()}")
    return 0


def cmd_planners(args: argparse.Namespace) -> int:
    from . import planners

    d = planners.describe()
    if args.json:
        print(json.dumps({"planners": _jsonable(d)}))
    else:
        for p in d:
            print(f"{p['name']:<22} {p['description']}")
            if args.params:
                for k, v in p["params"].items():
                    allowed = v.get("interval") or ("one of " + ", ".join(map(str, v["choices"])) if "choices" in v else "")
                    print(f"    {k:<18} {v['type']:<6} default {json.dumps(_jsonable(v['default'])):<12} "
                          f"{allowed:<22} {v['doc']}")
    return 0


def cmd_problems(args: argparse.Namespace) -> int:
    from . import planners
    from .params import describe
    from .problems import PROBLEM_PARAMS

    rows = []
    for kind, decls in PROBLEM_PARAMS.items():
        shared = {p.name: [n for n in planners.names() if p.name in planners.registry[n].defaults] for p in decls}
        rows.append({"kind": kind, "params": describe(decls), "shared_with_planners": {k: v for k, v in shared.items() if v}})
    if args.json:
        print(json.dumps(_jsonable({"problems": rows})))
        return 0
    for r in rows:
        print(f"{r['kind']} worlds:")
        for k, v in r["params"].items():
            allowed = v.get("interval") or ("one of " + ", ".join(map(str, v["choices"])) if "choices" in v else "")
            print(f"    {k:<14} {v['type']:<6} default {json.dumps(_jsonable(v['default'])):<8} {allowed:<22} {v['doc']}")
        for k, v in r["shared_with_planners"].items():
            print(f"    ('{k}' is also a key of {', '.join(v)}: write --set problem.{k}=... or planner.{k}=...)")
    return 0


def route_sets(sets: dict[str, Any], planner: str, kind: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """Split ``--set`` pairs into ``(planner keys, problem keys)`` by their declarations.

    A key goes where it is declared: the planner's ``PARAMS`` or the problem keys of the world's kind
    (:func:`armplan.problems.problem_params`). A key declared for both (e.g. ``backend`` of ``avoa`` /
    ``ccavoa`` and of point problems) is an error unless prefixed: ``planner.KEY=...`` or
    ``problem.KEY=...`` send it to one side explicitly. A problem key of another world kind goes to
    the problem, which names the kind it belongs to; any other key is unknown, with a did-you-mean.
    """
    from . import planners
    from .params import by_name
    from .problems import PROBLEM_PARAMS, problem_params

    name = planners.canonical(planner)
    pkeys = by_name(planners.get(name).PARAMS) if name.startswith("mealpy:") else by_name(planners.registry[name].PARAMS)
    qkeys = by_name(problem_params(kind))
    to_planner: dict[str, Any] = {}
    to_problem: dict[str, Any] = {}
    for key, v in sets.items():
        side, _, bare = key.partition(".")
        if bare and side in ("planner", "problem"):
            (to_planner if side == "planner" else to_problem)[bare] = v
            continue
        in_p, in_q = key in pkeys, key in qkeys
        if in_p and in_q:
            raise InputError(f"--set {key}: both planner '{name}' and the {kind} problem have a key '{key}'; "
                             f"write --set planner.{key}=... or --set problem.{key}=...")
        if in_p:
            to_planner[key] = v
        elif in_q or any(key in by_name(d) for d in PROBLEM_PARAMS.values()):
            to_problem[key] = v
        else:
            raise UnknownNameError(f"--set {key}: unknown parameter '{key}'{did_you_mean(key, [*pkeys, *qkeys])} "
                                   f"of planner '{name}' or the {kind} problem; 'armplan planners --params' and "
                                   f"'armplan problems' list them")
    return to_planner, to_problem


#: the planner of the default arm plan (``--preset cycle-time``): docs/arm-motions.md
CYCLE_TIME_PLANNER = "cycle_time"


def default_planner(is_arm: bool, args: argparse.Namespace, sets: dict[str, Any]) -> str:
    """The planner when ``--planner`` is not given: on arm worlds under the cycle-time preset the cycle-time
    planner, else CC-AVOA (also when a population key such as ``--iterations`` is given, or the paper's
    formulation or the dual loop is asked for)."""
    paper = (args.preset or sets.get("preset") or sets.get("problem.preset")) == "paper"
    population = any(getattr(args, k) is not None for k in ("iterations", "population", "waypoints"))
    if is_arm and not (paper or args.dual_loop or population or "dual_loop" in sets or sets.get("objective") == "dual"):
        return CYCLE_TIME_PLANNER
    return "ccavoa"


def _point_preset(planner: str, preset: str, world: str) -> dict[str, Any]:
    """``--preset paper`` on a point world: the planner's own ``paper`` preset (the faithful AVOA / CC-AVOA of
    docs/reproduction.md), so that the paper's algorithm is one flag away on the command line as in Python."""
    from . import planners

    name = planners.canonical(planner)
    cls = None if name.startswith(("mealpy:", "ompl:")) else planners.registry[name]
    if preset != "paper":
        raise InputError(f"--preset: '{preset}' is only for arm worlds, and '{world}' is a point world "
                         "(point worlds take --preset paper)")
    if cls is None or not hasattr(cls, "presets") or "paper" not in cls.presets():
        having = sorted(n for n, c in planners.registry.items() if hasattr(c, "presets") and "paper" in c.presets())
        raise InputError(f"--preset paper: planner '{name}' has no paper preset on point worlds; "
                         f"planners with one: {', '.join(having)}")
    return {"preset": "paper"}


#: CC-AVOA iterations of the cycle-time preset (joint space converges in fewer; keeps a warm plan < 0.5 s)
CYCLE_TIME_ITERATIONS = 150


def cmd_plan(args: argparse.Namespace) -> int:
    from . import planners
    from .problems import make_problem, world_kind
    from .world import load_world

    SEED.validate(args.seed, label="--seed")
    if args.plot is not None:  # outputs are checked before any work (exit 2, one line)
        prepare_output(args.plot, "--plot")
    _jit.enable_notice()  # say so on stderr when the first run after install compiles the kernels
    world = load_world(args.world)
    sets = parse_sets(args.set)
    if args.planner is None:
        args.planner = default_planner(world.is_arm, args, sets)
    params, prob_kw = route_sets(sets, args.planner, world_kind(world))
    for key in ("iterations", "population", "waypoints"):  # the shortcuts are planner keys
        v = getattr(args, key)
        if v is not None:
            params[key] = v
    if args.dual_loop:
        if not world.is_arm:
            raise InputError("--dual-loop: only for arm worlds (the dynamic penalty needs a robot)")
        prob_kw["dual_loop"] = True
    if world.is_arm:
        # the product default is the cycle-time preset; --preset paper is the paper's formulation unchanged
        dual = args.dual_loop or "dual_loop" in prob_kw or prob_kw.get("objective") == "dual"
        preset = args.preset or prob_kw.get("preset") or ("paper" if dual else "cycle-time")
        prob_kw["preset"] = preset
        if preset == "cycle-time" and planners.canonical(args.planner) == "ccavoa" and "iterations" not in params:
            params["iterations"] = CYCLE_TIME_ITERATIONS
    else:
        point_preset = args.preset or prob_kw.pop("preset", None)
        if point_preset is not None:
            params = {**_point_preset(args.planner, point_preset, world.name), **params}
    joint_names = _joint_names(args.joint_names)
    if joint_names is not None and not world.is_arm:
        raise InputError(f"--joint-names: only for arm worlds, and '{world.name}' is a point world")
    planner = planners.get(args.planner, **params)
    problem = make_problem(world, **prob_kw)
    if joint_names is not None:  # the count is the robot's, known once it is loaded
        joint_names = _joint_names(args.joint_names, problem.robot.dof)
    added = getattr(getattr(problem, "robot", None), "sources", {}).get("self_collision_added")
    if added:
        print(f"armplan: note: self-collision pairs left unchecked: {added}", file=sys.stderr)
    result = planner.solve(problem, rng=args.seed, time_limit_s=args.time_limit)
    if hasattr(problem, "to_arm_result"):  # joint/pose spaces: the outputs speak of the flange path and joint path
        result, problem = problem.to_arm_result(result), problem.arm
    from .export.plan_json import arm_keys, plan_dict

    out = plan_dict(world, planner.name, result)
    execution = None
    if world.is_arm:
        if result.success and not args.no_trajectory:
            from .trajectory import execute

            # the paper preset keeps the paper's timing (the C4 quintic, sec. 4.5.2); otherwise the default
            timing = args.timing or ("quintic" if prob_kw.get("preset") == "paper" else None)
            execution = execute(problem, result, timing=timing, blend=args.blend, joint_names=joint_names)
        out.update(arm_keys(problem, result, execution))
    if args.plot:
        _plot(world, problem, result, args.plot)
        if execution is not None:
            from .viz.trajectory import plot_trajectory

            p = Path(args.plot)
            out["trajectory_plot"] = str(p.with_name(p.stem + "-trajectory" + p.suffix))
            plot_trajectory(execution.samples, out["trajectory_plot"], model=problem.robot,
                            title=f"{world.name}: {planner.name} joint trajectory "
                                  f"({execution.mode}, payload {execution.payload_kg:g} kg)")
    if args.html:
        from .report import write_plan_report

        # the report draws the convergence curve too, which the JSON does not carry
        write_plan_report(_jsonable({**out, "history": result.history}), args.html, world=world)
    if args.json:
        print(json.dumps(_jsonable(out)))
    else:
        unit = "" if world.units == "unit" else f" {world.units}"
        if result.success:
            print(f"{world.name}: {planner.name} found a path, length {out['length']:.4g}{unit}, "
                  f"{result.nodes} nodes ({result.raw_nodes} before pruning), {result.iterations} iterations, "
                  f"{result.evaluations} evaluations, {result.time_s:.3f} s, seed {result.seed}")
            if world.is_arm and out.get("clearance_mm") is not None:
                print(f"  whole-arm clearance {out['clearance_mm']:.1f} mm; joint path of {len(out['joint_path'])} "
                      f"configurations")
            if execution is not None:
                ends = ", ".join("FINE" if c == 0 else f"CNT{c}" for c in execution.cnt)
                print(f"  motion: {execution.duration:.2f} s ({execution.mode}, {execution.timing}), clearance "
                      f"{execution.clearance_m * 1e3:.1f} mm along it; {len(execution.cnt)} points: {ends}")
        else:
            print(f"{world.name}: {planner.name} found no valid path ({result.status.value}): {result.message}")
        ref = out.get("reference_path")
        if ref:
            verdict = "valid" if ref["valid"] else f"not valid for the whole arm ({ref['reason']})"
            print(f"  published path ({ref['source']}): flange path {ref['length_mm']:.0f} mm, flange clearance "
                  f"{ref['flange_clearance_mm']:.1f} mm, whole-arm clearance {ref['clearance_mm']:.1f} mm: {verdict}")
        if args.html:
            print(f"  report written to {args.html}")
        if args.plot:
            print(f"  picture written to {args.plot}"
                  + (f" and {out['trajectory_plot']}" if out.get("trajectory_plot") else ""))
    return 0 if result.success else 1


def _plot(world, problem, result, file: str) -> None:
    if world.is_arm:
        from .viz.arm import plot_arm_plan

        plot_arm_plan(problem, result, file)
    else:
        from .viz.world import plot_paths

        paths = {result.planner: result.path} if result.success else {}
        title = (f"{world.name}: {result.planner}, length {result.length / world.scale:.3f}" if result.success
                 else f"{world.name}: {result.planner} found no path")
        plot_paths(world, paths, file, title)


def _joint_names(text: str | None, dof: int | None = None) -> list[str] | None:
    """The ``--joint-names A,B,C,...`` option: distinct non-empty names, one per joint of the robot (``dof``, when
    known), or None when not given."""
    if text is None:
        return None
    names = [n.strip() for n in text.split(",")]
    if len(set(names)) != len(names) or not all(names):
        raise InputError(f"--joint-names: must be distinct non-empty names, comma-separated, got {text!r}")
    if dof is not None and len(names) != dof:
        raise InputError(f"--joint-names: must be {dof} names (the robot's joints), got {len(names)} in {text!r}")
    return names


def cmd_export(args: argparse.Namespace) -> int:
    from . import _validate as V
    from .export import export_file
    from .export.plan_json import execution_from_plan

    prepare_output(args.output, "-o/--output")
    try:
        text = Path(args.result).read_text()
    except (FileNotFoundError, IsADirectoryError):
        raise InputError(f"{args.result}: file not found") from None
    data = V.loads_json(InputError, text, args.result)
    ex = execution_from_plan(data, args.result)
    export_file(ex, args.format, args.output, name=args.name, joint_names=_joint_names(args.joint_names, ex.dof))
    print(f"wrote {args.output} ({args.format})", file=sys.stderr)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from .report import input_kind, read_plan_json, write_plan_report

    kind = input_kind(args.input)
    if kind == "campaign":
        from .bench.html import write_html_report

        write_html_report(args.input, args.output)
    else:
        write_plan_report(read_plan_json(args.input), args.output, world=args.world)
    print(f"wrote {args.output} ({kind} report)", file=sys.stderr)
    return 0


# ------------------------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="armplan", description="Collision-free paths and joint trajectories "
                                "for industrial robot arms (AVOA, CC-AVOA, RRT, A*).")
    p.add_argument("--version", action="version", version=f"armplan {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True, metavar="command")

    sp = sub.add_parser("plan", help="plan a path on a world (a file or a bundled world name)")
    sp.add_argument("world")
    sp.add_argument("--planner", default=None, help="registered planner name (see 'armplan planners'); default: "
                    "cycle_time on arm worlds (the cycle-time preset), ccavoa otherwise and with --iterations, "
                    "--population, --waypoints, --preset paper or --dual-loop")
    sp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    sp.add_argument("--iterations", type=int)
    sp.add_argument("--population", type=int)
    sp.add_argument("--waypoints", type=int)
    sp.add_argument("--time-limit", type=float, default=None, help="wall-time budget in seconds")
    sp.add_argument("--set", action="append", metavar="KEY=VALUE",
                    help="a planner or problem key, routed by its declaration ('armplan planners --params', "
                         "'armplan problems'); planner.KEY=... / problem.KEY=... for a key both have")
    sp.add_argument("--dual-loop", action="store_true", help="arm worlds: add the dynamic penalty (paper 4.5.3)")
    sp.add_argument("--preset", choices=["cycle-time", "paper"], default=None,
                    help="arm worlds: cycle-time (default: time objective, joint-space search, shortcut) or paper "
                         "(the paper's Cartesian length formulation, unchanged); point worlds: paper = the "
                         "planner's faithful preset (avoa, ccavoa: chaotic initialisation, no roadmap seeding)")
    sp.add_argument("--no-trajectory", action="store_true", help="arm worlds: skip the timed trajectory")
    sp.add_argument("--joint-names", default=None, metavar="A,B,C,...",
                    help="arm worlds: the joint names (one per joint) the motion carries, which the ROS export uses "
                         "(default: the robot's URDF names)")
    sp.add_argument("--timing", default=None, help="arm worlds: trajectory timing method, time-optimal, quintic or "
                    "time-optimal-lp (the slower LP solver, for comparison) (default: "
                    "armplan.trajectory.DEFAULT_TIMING = time-optimal; quintic with --preset paper)")
    sp.add_argument("--blend", default="checked", choices=["checked", "none"],
                    help="arm worlds: CNT where the blended corner is proven free (checked) or FINE everywhere")
    sp.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    sp.add_argument("--plot", metavar="FILE.png")
    sp.add_argument("--html", metavar="FILE.html", help="also write the interactive report (see 'armplan report')")
    sp.set_defaults(func=cmd_plan)

    sv = sub.add_parser("validate", help="check a world file")
    sv.add_argument("world")
    sv.set_defaults(func=cmd_validate)

    sw = sub.add_parser("worlds", help="list the bundled worlds")
    sw.add_argument("--json", action="store_true")
    sw.set_defaults(func=cmd_worlds)

    sl = sub.add_parser("planners", help="list the registered planners and their parameters")
    sl.add_argument("--json", action="store_true", help="one JSON object: every planner with its parameters' "
                    "default, type, range or choices and doc")
    sl.add_argument("--params", action="store_true", help="also list every planner's parameters")
    sl.set_defaults(func=cmd_planners)

    sq = sub.add_parser("problems", help="list the problem keys (--set) of each world kind")
    sq.add_argument("--json", action="store_true", help="one JSON object: each key's default, type, range or "
                    "choices and doc, and the planners that have a key of the same name")
    sq.set_defaults(func=cmd_problems)

    se = sub.add_parser("export", help="export an arm plan (the JSON of 'armplan plan --json')")
    se.add_argument("result")
    se.add_argument("--format", required=True, choices=["ls", "csv", "ros-json"])
    se.add_argument("-o", "--output", required=True)
    se.add_argument("--name", default="ARMPLAN", help="program name for .LS (A-Z, 0-9, _)")
    se.add_argument("--joint-names", default=None, metavar="A,B,C,...",
                    help="ros-json: the joint names, one per joint (default: the robot's URDF names)")
    se.set_defaults(func=cmd_export)

    sr = sub.add_parser("report", help="interactive offline HTML report of a plan JSON or a campaign store")
    sr.add_argument("input", help="the JSON of 'armplan plan --json', or a runs.sqlite of 'armplan bench'")
    sr.add_argument("-o", "--output", required=True, metavar="FILE.html")
    sr.add_argument("--world", default=None, help="world file or name (when the plan JSON names a world file "
                    "that is not a bundled world)")
    sr.set_defaults(func=cmd_report)

    sc = sub.add_parser("convert", help="convert another tool's problem into an armplan-world/2 file")
    scs = sc.add_subparsers(dest="source", required=True)
    sm = scs.add_parser("moveit", help="a MoveIt planning scene + motion plan request (YAML) -> world JSON")
    sm.add_argument("scene", help="planning scene YAML (collision objects, allowed collision matrix)")
    sm.add_argument("request", help="motion plan request YAML (start state, joint goal, group)")
    sm.add_argument("--urdf", required=True)
    sm.add_argument("--srdf", default=None)
    sm.add_argument("--group", default=None, help="planning group (default: the request's group_name)")
    sm.add_argument("--name", default=None, help="world name (default: the scene's name or file name)")
    sm.add_argument("-o", "--output", required=True, metavar="WORLD.json")
    sm.set_defaults(func=cmd_convert)

    try:
        from .bench.cli import add_bench_parser, run_bench

        sb = add_bench_parser(sub)
        sb.set_defaults(func=run_bench)
    except ImportError:
        pass
    return p


def _safe_streams() -> None:
    # a name from a file may hold characters the terminal's encoding lacks: escape, never crash
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.reconfigure(errors="backslashreplace")  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):
            pass


def main(argv: Sequence[str] | None = None) -> int:
    _safe_streams()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)  # a usage error is one line too (armplan._usage)
        return int(args.func(args) or 0)
    except ArmplanError as e:
        print(f"armplan: error: {one_line(str(e), 1000)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("armplan: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
