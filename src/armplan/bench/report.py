"""Rendering campaign summaries: table, markdown, csv and json."""
from __future__ import annotations

import csv
import io
import json
import math
from typing import Any

from .store import _json_safe

FORMATS = ("table", "markdown", "csv", "json")

#: (key, header, format) of the summary columns shown in table and markdown output
_SHOWN = [
    ("world", "world", "{}"), ("planner", "planner", "{}"), ("runs", "runs", "{}"),
    ("success", "success [95% CI]", "{}"), ("length_mean", "length mean", "{:.3f}"),
    ("length_median", "median", "{:.3f}"), ("length_std", "std", "{:.3f}"),
    ("gap_median_pct", "gap med %", "{:.3f}"), ("nodes_mean", "nodes", "{:.2f}"),
    ("raw_nodes_mean", "raw nodes", "{:.1f}"), ("time_median_s", "time med s", "{:.4f}"),
    ("time_mean_s", "time mean s", "{:.4f}"), ("evaluations_mean", "evals", "{:.0f}"),
]
#: arm motion columns (medians; shown when any row has them): trajectory duration, bound, ratio, ...
_SHOWN_ARM = [
    ("duration_median_s", "T med s", "{:.3f}"), ("bound_s", "bound s", "{:.3f}"),
    ("duration_ratio_median", "T/bound", "{:.2f}"), ("flange_travel_median_mm", "flange mm", "{:.0f}"),
    ("joint_travel_max_median_rad", "max joint rad", "{:.2f}"), ("peak_jerk_ratio_median", "jerk/lim", "{:.2f}"),
    ("clearance_median_mm", "clear mm", "{:.1f}"),
]


def _cell(row: dict[str, Any], key: str, fmt: str) -> str:
    if key == "success":
        if not row["runs"]:
            return "-"
        return f"{100 * row['success_rate']:.0f}% [{100 * row['success_ci_low']:.0f}, {100 * row['success_ci_high']:.0f}]"
    v = row.get(key)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return fmt.format(v)


def _grid(headers: list[str], body: list[list[str]], markdown: bool) -> str:
    if markdown:
        lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
        lines += ["| " + " | ".join(r) + " |" for r in body]
        return "\n".join(lines)
    w = [max(len(h), *(len(r[i]) for r in body)) if body else len(h) for i, h in enumerate(headers)]
    lines = ["  ".join(h.ljust(w[i]) for i, h in enumerate(headers)), "  ".join("-" * x for x in w)]
    lines += ["  ".join(c.rjust(w[i]) if i > 1 else c.ljust(w[i]) for i, c in enumerate(r)) for r in body]
    return "\n".join(lines)


def _tests_text(tests: list[dict[str, Any]], markdown: bool) -> str:
    if not tests:
        return ""
    headers = ["world", "metric", "A", "B", "median A", "median B", "U", "p", "A12 (P[A<B])"]
    body = [[t["world"], t["metric"], t["a"], t["b"], f"{t['median_a']:.4g}", f"{t['median_b']:.4g}",
             f"{t['u']:.1f}", f"{t['p']:.3g}", f"{t['a12']:.2f}"] for t in tests]
    title = "Pairwise Mann-Whitney U tests (two-sided; length over successful runs, time over all runs)"
    return ("\n\n" + ("**" + title + "**" if markdown else title) + "\n\n" + _grid(headers, body, markdown))


def render(summary: list[dict[str, Any]], fmt: str, tests: list[dict[str, Any]] | None = None) -> str:
    """The summary in ``fmt`` (one of :data:`FORMATS`); tests are appended to table/markdown."""
    if fmt == "json":
        return json.dumps({"rows": _json_safe(summary)}, indent=None, separators=(",", ":"))
    if fmt == "csv":
        buf = io.StringIO()
        keys = list(summary[0]) if summary else ["world", "planner", "runs"]
        wr = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        wr.writeheader()
        for r in summary:
            wr.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in keys})
        return buf.getvalue().rstrip("\n")
    if fmt not in ("table", "markdown"):
        raise ValueError(f"format: must be one of {', '.join(FORMATS)}, got '{fmt}'")
    md = fmt == "markdown"
    shown = _SHOWN + (_SHOWN_ARM if any(r.get("duration_median_s") is not None for r in summary) else [])
    headers = [h for _, h, _ in shown]
    body = [[_cell(r, k, f) for k, _, f in shown] for r in summary]
    return _grid(headers, body, md) + _tests_text(tests or [], md)
