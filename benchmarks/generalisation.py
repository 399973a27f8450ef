"""Planners on the generalisation suite (``armplan.bench.suite``): success, gap to the optimum, time.

Worlds: every kind x dimension x seed of ``--seeds`` (``A:B`` = seeds A..B-1). The tuning range is
seeds 0-99 and the report range 1000-1099 (``suite.TUNE_SEEDS`` / ``suite.REPORT_SEEDS``); figures
in the docs are from the report range only. References: the exact optimum in 2-D
(``armplan.optimum``); in 3-D the best-known length from ``--best-known`` (a JSON file made by
``--make-best-known``: the shortest of long memetic and OMPL runs, see ``make_best_known``).

Every run uses seed 0 (planner rng); budgeted planners (``--budgeted``, default memetic, rrt and
every ompl:*) get ``time_limit_s = --budget``; the others (ccavoa, avoa) run their own iteration
budget (the paper's N = 50, T = 500). A failed run on a solvable world counts as an infinite gap,
so a 95th percentile is finite only when at least 95 % of runs succeed. On ``nopath`` worlds a run
is correct when it fails cleanly (a status, no path); ``max t/budget`` is its longest wall time
over the budget. 3-D worlds on which no long reference run found a path (``null`` in the best-known
file; in suite v1 the 3-D ``narrow`` worlds, whose square hole is 0.6-1.5 wide in a 50-wide wall)
are "unknown": not in the success rate, shown as "paths found / worlds".

    .venv/bin/python benchmarks/generalisation.py --seeds 1000:1010 --planners memetic,ccavoa \\
        --set ccavoa.preset=paper --budget 0.1

Prints one markdown table per dimension (rows: planner, all kinds) and one per kind.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from armplan import make_problem, planners
from armplan.bench import suite

HERE = Path(__file__).resolve().parent
DEFAULT_BEST = HERE / "suite_best_known.json"
#: the exact 2-D optima (``armplan.optimum``) of the worlds measured so far, keyed by world name: a
#: memo only (computing them takes 0.1-0.5 s per world); ``--no-optima-cache`` recomputes
DEFAULT_OPTIMA = HERE / "suite_optima_2d.json"


def _label_params(spec: list[str]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for s in spec:
        key, _, val = s.partition("=")
        label, _, param = key.rpartition(".")
        try:
            v = json.loads(val)
        except json.JSONDecodeError:
            v = val
        out.setdefault(label, {})[param] = v
    return out


def _planner(label: str, params: dict[str, dict[str, Any]]):
    name = params.get(label, {}).get("planner", label)
    p = {k: v for k, v in params.get(label, {}).items() if k != "planner"}
    return planners.get(name, **p)


def run_one(pl, case: suite.Case, budget: float | None, seed: int = 0) -> dict[str, Any]:
    prob = make_problem(case.world)
    reason = pl.not_applicable(prob) if hasattr(pl, "not_applicable") else None
    if reason:
        return {"skipped": reason}
    t = time.perf_counter()
    res = pl.solve(prob, rng=seed, time_limit_s=budget)
    wall = time.perf_counter() - t
    return {"success": bool(res), "length": float(res.length) if res else math.inf, "time_s": wall,
            "status": str(res.status)}


def make_best_known(cases: list[suite.Case], path: Path, long_s: float, seeds: int,
                    refresh: bool = False) -> dict[str, Any]:
    """Best-known lengths of the 3-D worlds: the shortest valid path of ``seeds`` memetic runs of
    ``long_s`` s each (with ``bridge=4`` and unlimited restarts) and one ``ompl:AORRTC`` run of ``long_s`` s (when OMPL is installed); ``null``
    when none found a path. A world that already has an entry is skipped unless ``refresh`` (then
    the entry can only get shorter); an entry shorter than the straight start-goal line is not a
    length at all (session 2's file held 0.0 from an OMPL path of [goal, goal]) and is recomputed."""
    best = json.loads(path.read_text()) if path.exists() else {}
    names = planners.names()
    for c in cases:
        if c.dim != 3 or c.has_path is False:
            continue
        line = float(np.linalg.norm(np.asarray(c.world.goal) - np.asarray(c.world.start)))
        old = best.get(c.name)
        if old is not None and old < line * (1 - 1e-9):
            old = None
        elif c.name in best and not refresh:
            continue
        # memetic with bridge samples: they find the 3-D narrow worlds' holes (docs/avoa.md)
        # restarts: a long run keeps drawing fresh roadmaps until its budget ends (the default stops after 8)
        runs = [("memetic", s, {"bridge": 4.0, "restarts": 10_000}) for s in range(seeds)] + \
            ([("ompl:AORRTC", 0, {})] if "ompl:AORRTC" in names else [])
        lengths = []
        for name, s, kw in runs:
            r = planners.get(name, **kw).solve(make_problem(c.world), rng=s, time_limit_s=long_s)
            if r and r.length >= line * (1 - 1e-9):
                lengths.append(float(r.length))
        new = min(lengths) if lengths else None
        best[c.name] = new if old is None else (old if new is None else min(old, new))
        path.write_text(json.dumps(best, indent=1, sort_keys=True))
        print(f"best-known {c.name}: {best[c.name]}", flush=True)
    return best


def summarise(rows: list[dict[str, Any]], budget: float | None) -> dict[str, Any]:
    solv = [r for r in rows if r["solvable"]]
    nop = [r for r in rows if r["solvable"] is False]
    gaps = [r["gap"] for r in solv if r["gap"] is not None or not r["success"]]
    gaps = [math.inf if g is None else g for g in gaps]
    out = {"n": len(solv), "success": sum(r["success"] for r in solv) / len(solv) if solv else None,
           "gap_med": float(np.median(gaps)) if gaps else None,
           "gap_p95": float(np.percentile(gaps, 95, method="higher")) if gaps else None,
           "t_med": float(np.median([r["time_s"] for r in solv])) if solv else None,
           "t_max": max((r["time_s"] for r in rows), default=None),
           "nopath_n": len(nop), "nopath_ok": sum(not r["success"] for r in nop) / len(nop) if nop else None,
           "unknown_n": sum(r["solvable"] is None for r in rows),
           "unknown_found": sum(r["success"] for r in rows if r["solvable"] is None)}
    if budget is not None and rows and rows[0]["budgeted"]:
        out["t_over"] = max(r["time_s"] for r in rows) / budget
    return out


def _fmt(v: Any, pct: bool = False, ms: bool = False) -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    if pct:
        return f"{v:.3f} %"
    if ms:
        return f"{1e3 * v:.0f} ms"
    return f"{v:.0%}" if isinstance(v, float) else str(v)


def table(title: str, summ: dict[str, dict[str, Any]]) -> str:
    lines = [f"\n**{title}**\n", "| planner | solvable | success | median gap | p95 gap | median time | max t/budget "
             "| no-path worlds | clean failures | unknown worlds: path found |", "|---|---|---|---|---|---|---|---|---|---|"]
    for label, s in summ.items():
        over = "-" if s.get("t_over") is None else f"{s['t_over']:.2f}"
        unk = f"{s['unknown_found']}/{s['unknown_n']}" if s["unknown_n"] else "-"
        lines.append(f"| {label} | {s['n']} | {_fmt(s['success'])} | {_fmt(s['gap_med'], pct=True)} | "
                     f"{_fmt(s['gap_p95'], pct=True)} | {_fmt(s['t_med'], ms=True)} | "
                     f"{over} | "
                     f"{s['nopath_n']} | {_fmt(s['nopath_ok'])} | {unk} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1000:1010", help="A:B, the world seeds A..B-1 (report range 1000:1100)")
    ap.add_argument("--dims", default="2,3")
    ap.add_argument("--kinds", default=",".join(suite.KINDS))
    ap.add_argument("--planners", default="memetic,ccavoa")
    ap.add_argument("--set", action="append", default=[], metavar="LABEL.KEY=JSON",
                    help="a planner parameter; LABEL.planner=NAME makes LABEL another planner's alias")
    ap.add_argument("--budget", type=float, default=0.1, help="time_limit_s of the budgeted planners")
    ap.add_argument("--budgeted", default="memetic,rrt,ompl:*")
    ap.add_argument("--best-known", default=str(DEFAULT_BEST))
    ap.add_argument("--optima", default=str(DEFAULT_OPTIMA),
                    help="memo of the exact 2-D optima (JSON; '' recomputes every one)")
    ap.add_argument("--make-best-known", action="store_true", help="compute missing 3-D best-known lengths first")
    ap.add_argument("--long-s", type=float, default=5.0, help="budget of one best-known run")
    ap.add_argument("--update-best-known", action="store_true",
                    help="after the runs, shorten the 3-D best-known lengths to the best run seen")
    ap.add_argument("--refresh", action="store_true", help="re-run the best-known runs of worlds that have one")
    ap.add_argument("--long-runs", type=int, default=3, help="memetic runs (seeds 0..) per best-known world")
    ap.add_argument("--json", default=None, help="write every run as JSON here")
    ap.add_argument("--from-json", default=None, nargs="+", help="only print the tables of saved runs")
    a = ap.parse_args()
    if a.from_json:
        rows = [r for f in a.from_json for r in json.loads(Path(f).read_text())]
        labels = list(dict.fromkeys(r["planner"] for r in rows))
        for d in sorted({r["dim"] for r in rows}):
            kinds = list(dict.fromkeys(r["kind"] for r in rows if r["dim"] == d))
            for k in [None] + kinds:
                sel = [r for r in rows if r["dim"] == d and (k is None or r["kind"] == k)]
                print(table(f"{d}-D, {k or 'all kinds'}", {l: summarise([r for r in sel if r["planner"] == l], a.budget)
                                                             for l in labels if any(r["planner"] == l for r in sel)}))
        return
    lo, _, hi = a.seeds.partition(":")
    seeds = range(int(lo), int(hi)) if hi else [int(lo)]
    dims = [int(d) for d in a.dims.split(",")]
    kinds = a.kinds.split(",")
    cases = suite.cases(seeds, dims, kinds)
    best_path = Path(a.best_known)
    if a.make_best_known:
        make_best_known(cases, best_path, a.long_s, a.long_runs, a.refresh)
    best = json.loads(best_path.read_text()) if best_path.exists() else {}
    params = _label_params(a.set)
    labels = a.planners.split(",")
    budgeted = a.budgeted.split(",")

    def is_budgeted(label: str) -> bool:
        name = params.get(label, {}).get("planner", label)
        return any(name == b or (b.endswith("*") and name.startswith(b[:-1])) for b in budgeted)

    refs = {}
    optima = json.loads(Path(a.optima).read_text()) if a.optima and Path(a.optima).exists() else {}
    n_optima = len(optima)
    for c in cases:
        if c.dim == 2 and c.has_path is not False and c.name in optima:
            r = math.inf if optima[c.name] is None else optima[c.name]
        else:
            r = suite.reference(c)
            if c.dim == 2 and c.has_path is not False:
                optima[c.name] = None if r is None or math.isinf(r) else r
        if r is None:
            r = best.get(c.name)  # null: no long run found a path (unknown, not "no path")
        refs[c.name] = r
    if a.optima and len(optima) > n_optima:
        Path(a.optima).write_text(json.dumps(optima, indent=0, sort_keys=True))
    rows = []
    import gc

    for label in labels:
        pl = _planner(label, params)
        pl.solve(make_problem("2d-dense"), rng=0, time_limit_s=0.05 if is_budgeted(label) else None)  # JIT warm-up
        # the harness's own heap (modules, worlds, rows so far) out of the collector's reach: a full
        # collection of it paused a 0.1 s run for 20-40 ms, charged to whichever planner ran then
        gc.collect()
        gc.freeze()
        for c in cases:
            budget = a.budget if is_budgeted(label) else None
            out = run_one(pl, c, budget)
            if "skipped" in out:
                continue
            ref = refs[c.name]
            # solvable: True (a path exists), False (none exists), None (3-D without a best-known length)
            solvable = None if ref is None and c.has_path is None else (c.has_path is not False and
                                                                         (ref is None or math.isfinite(ref)))
            gap = 100.0 * (out["length"] / ref - 1.0) if out["success"] and ref and math.isfinite(ref) else None
            rows.append({"planner": label, "world": c.name, "kind": c.kind, "dim": c.dim, "seed": c.seed,
                         "solvable": solvable, "gap": gap, "budgeted": is_budgeted(label), **out})
        print(f"done {label}", flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=0))
    if a.update_best_known:
        # best known = the shortest valid path of any recorded run (long runs and these alike)
        for r in rows:
            if r["dim"] == 3 and r["success"]:
                old = best.get(r["world"])
                best[r["world"]] = r["length"] if old is None else min(old, r["length"])
        best_path.write_text(json.dumps(best, indent=1, sort_keys=True))
    import resource

    print(f"peak RSS of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB; "
          f"load average at the end: {os.getloadavg()[0]:.1f}")
    print(f"seeds {a.seeds}, budget {a.budget} s for {', '.join(l for l in labels if is_budgeted(l))}; "
          f"gaps in % of the optimum (2-D exact, 3-D best known); failures count as an infinite gap")
    for d in dims:
        summ = {l: summarise([r for r in rows if r["planner"] == l and r["dim"] == d], a.budget) for l in labels}
        print(table(f"{d}-D, all kinds", summ))
        for k in kinds:
            summ = {l: summarise([r for r in rows if r["planner"] == l and r["dim"] == d and r["kind"] == k],
                                 a.budget) for l in labels}
            print(table(f"{d}-D, {k}", summ))


if __name__ == "__main__":
    main()
