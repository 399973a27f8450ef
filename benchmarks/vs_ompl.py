"""armplan's memetic planner vs OMPL's planners (and CC-AVOA) at the same wall-time budget.

Every planner gets ``--budget-s`` (default 0.1 s) per run on 2d-sparse, 2d-dense and 3d-moderate,
``--runs`` seeds each (default 10); gaps are to the exact optimum (2-D) or the best-known length
(3-D, ``x-best-known-length``). OMPL uses armplan's exact point and segment checks (see
``armplan.planners.ompl_planners``).

Run: ``.venv/bin/python benchmarks/vs_ompl.py [--runs 10] [--jobs 1] [--store FILE]``.
Prints a markdown summary, the pairwise tests, and one line per world
``best_ompl_vs_memetic <world>: ompl <planner> <gap>% memetic <gap>%``.
"""
from __future__ import annotations

import argparse

from armplan import planners
from armplan.bench import render, run_campaign

WORLDS = ["2d-sparse", "2d-dense", "3d-moderate"]
OMPL = ["ompl:RRTConnect", "ompl:RRTstar", "ompl:InformedRRTstar", "ompl:BITstar", "ompl:AORRTC"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=1, help="1 (default) so that timings do not compete")
    ap.add_argument("--budget-s", type=float, default=0.1, dest="budget")
    ap.add_argument("--store", default=None)
    ap.add_argument("--resume", action="store_true")
    a = ap.parse_args()
    names = ["memetic", "ccavoa"] + [p for p in OMPL if p in planners.names()]
    camp = run_campaign(WORLDS, names, a.runs, seed=0, jobs=a.jobs, budget_s=a.budget, store=a.store,
                        resume=a.resume)
    summ = camp.summary()
    print(render(summ, "markdown", camp.tests("length")))
    for w in WORLDS:
        rows = [r for r in summ if r["world"] == w]
        om = [r for r in rows if r["planner"].startswith("ompl:") and r["gap_median_pct"] is not None]
        me = next(r for r in rows if r["planner"] == "memetic")
        if om:
            best = min(om, key=lambda r: r["gap_median_pct"])
            print(f"best_ompl_vs_memetic {w}: ompl {best['planner']} {best['gap_median_pct']:.4f}% "
                  f"(success {best['success_rate']:.0%}) memetic {me['gap_median_pct']:.4f}% "
                  f"(success {me['success_rate']:.0%})")


if __name__ == "__main__":
    main()
