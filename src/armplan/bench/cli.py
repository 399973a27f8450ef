"""The ``armplan bench`` subcommand: ``add_bench_parser(subparsers)`` and ``run_bench(args)``.

::

    armplan bench WORLD... --planners a,b,c --runs N [--seed S] [--jobs J] [--budget-s X]
        [--store FILE.sqlite] [--resume] [--executor local|dask] [--scheduler ADDRESS]
        [--format table|markdown|csv|json] [--plot DIR] [--quiet] [--set planner.key=value ...]

Results go to stdout (``json``: exactly one object ``{"rows": [...]}``); the progress bar and
notes go to stderr.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .._io import prepare_output
from .._usage import OneLineParser
from ..errors import ArmplanError, InputError, one_line
from .report import FORMATS, render


def parse_value(text: str) -> Any:
    """A ``--set`` value: JSON when it parses (numbers, true/false/null, lists), else the string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_sets(items: list[str] | None) -> dict[str, dict[str, Any]]:
    """``["ccavoa.iterations=250", ...]`` -> ``{"ccavoa": {"iterations": 250}}``.

    The planner part may itself contain dots or colons (``mealpy:OriginalGWO.epoch=10``): the key
    is what follows the last dot before ``=``.
    """
    out: dict[str, dict[str, Any]] = {}
    for it in items or []:
        lhs, eq, rhs = it.partition("=")
        planner, dot, key = lhs.rpartition(".")
        if not eq or not dot or not planner or not key:
            raise InputError(f"--set {it!r}: expected planner.key=value, e.g. ccavoa.iterations=250")
        out.setdefault(planner, {})[key] = parse_value(rhs)
    return out


def add_bench_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``bench`` subcommand to an ``argparse`` subparsers object and return its parser."""
    p = subparsers.add_parser(
        "bench", help="run a benchmark campaign (worlds x planners x seeds)",
        description="Run every (world, planner, seed) combination, store one row per run in SQLite, "
                    "print a summary with success rates (Wilson 95%% CI), gaps to the optimum and "
                    "pairwise Mann-Whitney U tests.")
    add_bench_arguments(p)
    p.set_defaults(func=run_bench)
    return p


def add_bench_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("worlds", nargs="+", metavar="WORLD", help="bundled world name or world file")
    p.add_argument("--planners", required=True, help="comma-separated planner names, e.g. avoa,ccavoa,ompl:RRTstar")
    p.add_argument("--runs", type=int, required=True, help="runs per (world, planner)")
    p.add_argument("--seed", type=int, default=0, help="first seed (runs use seed, seed+1, ...; default 0)")
    p.add_argument("--jobs", type=int, default=None, help="local worker processes (default: all CPUs)")
    p.add_argument("--budget-s", type=float, default=None, dest="budget_s",
                   help="the same wall-time budget in seconds for every planner")
    p.add_argument("--store", default=None, help="SQLite file of runs (default: in memory)")
    p.add_argument("--resume", action="store_true", help="run only the combinations missing from --store")
    p.add_argument("--executor", choices=("local", "dask"), default="local")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://host:port)")
    p.add_argument("--format", choices=FORMATS, default="table", dest="fmt")
    p.add_argument("--plot", default=None, metavar="DIR", help="write PNG plots (paths, convergence, box plots)")
    p.add_argument("--preset", choices=("cycle-time", "paper"), default="cycle-time",
                   help="arm worlds: the problem preset, as for 'armplan plan' (default cycle-time; paper: the "
                        "paper's Cartesian formulation, stored as 'WORLD (paper)')")
    p.add_argument("--quiet", action="store_true", help="no progress bar or notes on stderr")
    p.add_argument("--set", action="append", default=[], metavar="PLANNER.KEY=VALUE", dest="sets",
                   help="planner parameter, e.g. ccavoa.iterations=250, or a problem key of every world, e.g. "
                        "problem.margin=0 (repeatable; see 'armplan problems')")


def run_bench(args: argparse.Namespace) -> int:
    """Run the campaign described by parsed ``args``; print the summary. Returns the exit code."""
    from .campaign import run_campaign

    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    sets = parse_sets(args.sets)
    problem_kw = sets.pop("problem", {}) if "problem" not in planners else {}
    unknown_sets = sorted(set(sets) - set(planners))
    if unknown_sets:
        raise InputError(f"--set: planner(s) {', '.join(unknown_sets)} not in --planners {args.planners}")
    if args.executor == "dask" and not args.scheduler:
        raise InputError("--scheduler: required with --executor dask (e.g. tcp://127.0.0.1:8786)")
    # outputs are checked before any run (exit 2, one line)
    if args.store is not None:
        prepare_output(args.store, "--store")
    if args.plot is not None:
        prepare_output(args.plot, "--plot", directory=True)
    camp = run_campaign(args.worlds, planners, args.runs, seed=args.seed, jobs=args.jobs, budget_s=args.budget_s,
                        store=args.store, resume=args.resume, executor=args.executor, scheduler=args.scheduler,
                        progress=not args.quiet, planner_params=sets, preset=args.preset, problem_params=problem_kw)
    if not args.quiet:
        for world, label, why in camp.skipped:
            sys.stderr.write(f"note: skipped (world '{world}', planner '{label}'): {one_line(why, 300)}\n")
        errors: dict[tuple[str, str], list[dict[str, Any]]] = {}
        for r in camp.errors():
            errors.setdefault((r["world"], r["label"]), []).append(r)
        for (world, label), rs in errors.items():
            sys.stderr.write(f"note: {len(rs)} run(s) of '{label}' on '{world}' failed with an error, "
                             f"counted as failures (seed {rs[0]['seed']}: {one_line(rs[0]['message'], 200)})\n")
    summary = camp.summary()
    tests = camp.tests("length") + camp.tests("time_s") if args.fmt in ("table", "markdown") else None
    sys.stdout.write(render(summary, args.fmt, tests) + "\n")
    if args.plot:
        from ..viz.bench import plot_campaign

        files = plot_campaign(camp, args.plot)
        if not args.quiet:
            sys.stderr.write(f"wrote {len(files)} plots to {args.plot}\n")
    if not args.quiet and args.store:
        sys.stderr.write(f"{camp.ran} runs executed, {len(camp.tasks) - camp.ran} already stored in {args.store}\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry point (``python -m armplan.bench``), same options as ``armplan bench``."""
    p = OneLineParser(prog="armplan bench")
    add_bench_arguments(p)
    try:
        return run_bench(p.parse_args(argv))
    except ArmplanError as e:
        sys.stderr.write(f"armplan bench: error: {one_line(str(e), 1000)}\n")
        return 2


main_bench = run_bench
