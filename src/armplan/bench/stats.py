"""Statistics for benchmark campaigns: Wilson intervals, per-(world, planner) summaries, U tests."""
from __future__ import annotations

import math
from collections import defaultdict
from typing import Any, Iterable

import numpy as np


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (default 95 %).

    Returns ``(nan, nan)`` for ``n == 0``. Unlike the normal interval it stays inside [0, 1] and is
    not degenerate at 0 or n successes, which is where planners usually are.
    """
    if n <= 0:
        return math.nan, math.nan
    if not 0 <= successes <= n:
        raise ValueError(f"successes: must be in [0, {n}], got {successes}")
    p = successes / n
    z2 = z * z
    den = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / den
    lo, hi = centre - half, centre + half
    # p = 0 or 1 gives exactly 0 or 1 analytically: do not report rounding noise
    return (0.0 if successes == 0 else max(0.0, lo)), (1.0 if successes == n else min(1.0, hi))


def _num(v: Any) -> float:
    return math.nan if v is None else float(v)


def _mean(a: np.ndarray) -> float | None:
    return float(np.mean(a)) if len(a) else None


def _median(a: np.ndarray) -> float | None:
    return float(np.median(a)) if len(a) else None


def _std(a: np.ndarray) -> float | None:
    # sample standard deviation (ddof=1), as a paper's "std" over repeated runs
    return float(np.std(a, ddof=1)) if len(a) > 1 else (0.0 if len(a) == 1 else None)


def summarize(rows: Iterable[dict[str, Any]], order: list[str] | None = None) -> list[dict[str, Any]]:
    """One summary row per (world, planner label) from run rows.

    Length, gap and node statistics are over successful runs; times and evaluations over all runs
    (a failed run spent its time too). ``gap_median_pct`` is ``None`` where no optimum is known.
    """
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["world"], r["label"])].append(r)
    keys = list(groups)
    if order is not None:
        rank = {p: i for i, p in enumerate(order)}
        keys.sort(key=lambda k: (k[0], rank.get(k[1], len(rank)), k[1]))
    else:
        keys.sort()
    out = []
    for world, label in keys:
        rs = groups[(world, label)]
        ok = [r for r in rs if r["success"]]
        n, s = len(rs), len(ok)
        lo, hi = wilson_interval(s, n)
        L = np.array([r["length"] for r in ok], dtype=float)
        gaps = np.array([r["gap_pct"] for r in ok if r.get("gap_pct") is not None], dtype=float)
        opt = next((r.get("optimum") for r in rs if r.get("optimum") is not None), None)
        t = np.array([r["time_s"] for r in rs], dtype=float)
        out.append({
            "world": world, "planner": label, "runs": n, "successes": s,
            "success_rate": s / n if n else None, "success_ci_low": lo, "success_ci_high": hi,
            "length_mean": _mean(L), "length_median": _median(L), "length_std": _std(L),
            "length_min": float(L.min()) if len(L) else None,
            "optimum": opt,
            "gap_median_pct": _median(gaps) if opt is not None else None,
            "gap_mean_pct": _mean(gaps) if opt is not None else None,
            "nodes_mean": _mean(np.array([r["nodes"] for r in ok], dtype=float)),
            "raw_nodes_mean": _mean(np.array([r["raw_nodes"] for r in ok], dtype=float)),
            "time_median_s": _median(t), "time_mean_s": _mean(t),
            "iterations_mean": _mean(np.array([r["iterations"] for r in rs], dtype=float)),
            "evaluations_mean": _mean(np.array([r["evaluations"] for r in rs], dtype=float)),
        })
        # arm runs: motion figures stored in extras (armplan.trajectory.motion); None elsewhere
        for key, out_key in _MOTION:
            v = np.array([x for x in (_extra(r, key) for r in ok) if x is not None], dtype=float)
            out[-1][out_key] = _median(v) if len(v) else None
    return out


#: (extras key, summary key) of the arm motion figures (medians over successful runs)
_MOTION = (("duration_s", "duration_median_s"), ("duration_ratio", "duration_ratio_median"),
           ("flange_travel_mm", "flange_travel_median_mm"), ("joint_travel_max_rad", "joint_travel_max_median_rad"),
           ("peak_jerk_ratio", "peak_jerk_ratio_median"), ("clearance_mm", "clearance_median_mm"),
           ("bound_s", "bound_s"))


def _extra(row: dict[str, Any], key: str) -> float | None:
    ex = row.get("extras")
    if isinstance(ex, str):
        import json

        try:
            ex = json.loads(ex)
        except ValueError:
            return None
    v = ex.get(key) if isinstance(ex, dict) else None
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) else None


def pairwise_tests(rows: Iterable[dict[str, Any]], metric: str = "length",
                   order: list[str] | None = None) -> list[dict[str, Any]]:
    """Two-sided Mann-Whitney U tests of ``metric`` between every planner pair on the same world.

    ``length`` compares successful runs only; ``time_s`` compares all runs. ``a12`` is the
    Vargha-Delaney effect size P(A < B) + 0.5 P(A = B): above 0.5, planner A tends to be smaller.
    Pairs with fewer than 2 values on either side are skipped.
    """
    from scipy.stats import mannwhitneyu

    by: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        if metric == "length" and not r["success"]:
            continue
        v = r[metric]
        if v is None or not math.isfinite(float(v)):
            continue
        by[r["world"]][r["label"]].append(float(v))
    out = []
    for world in sorted(by):
        labels = list(by[world])
        if order is not None:
            rank = {p: i for i, p in enumerate(order)}
            labels.sort(key=lambda p: (rank.get(p, len(rank)), p))
        for i in range(len(labels)):
            for j in range(i + 1, len(labels)):
                a, b = np.array(by[world][labels[i]]), np.array(by[world][labels[j]])
                if len(a) < 2 or len(b) < 2:
                    continue
                if np.all(a == a[0]) and np.all(b == a[0]):
                    p, u = 1.0, len(a) * len(b) / 2.0
                else:
                    res = mannwhitneyu(a, b, alternative="two-sided")
                    u, p = float(res.statistic), float(res.pvalue)
                # U counts pairs with a > b (+0.5 ties); A12 "a smaller" = 1 - U / (n m)
                a12 = 1.0 - u / (len(a) * len(b))
                out.append({"world": world, "metric": metric, "a": labels[i], "b": labels[j],
                            "n_a": len(a), "n_b": len(b), "median_a": float(np.median(a)),
                            "median_b": float(np.median(b)), "u": u, "p": p, "a12": a12})
    return out
