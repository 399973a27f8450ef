"""Report of a benchmark campaign: the page, from runs and statistics computed by the caller.

Layering: this module only draws. Reading the store and the statistics (Wilson 95 % intervals of
the success rates, medians, two-sided Mann-Whitney U tests with the Vargha-Delaney A12 effect size)
belong to :mod:`armplan.bench`, which calls :func:`campaign_report`
(:func:`armplan.bench.html.write_html_report`). The page filters by world and planner; the
distributions are redrawn from the runs that pass the filter, the tables hide the rows that do not.
"""
from __future__ import annotations

import html
import math
from typing import Any

from ._page import page

def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def _summary_table(summary: list[dict[str, Any]]) -> str:
    head = ("world", "planner", "runs", "success (95 % CI)", "length median", "length mean ± std", "optimum",
            "gap median %", "time median (s)", "duration median (s)")
    out = ["<table id=\"summary\"><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"]
    for r in summary:
        sr = r["success_rate"]
        ok = (f"{r['successes']}/{r['runs']} = {100 * sr:.0f} % [{100 * r['success_ci_low']:.0f}, "
              f"{100 * r['success_ci_high']:.0f}]") if sr is not None else "-"
        cells = [r["world"], r["planner"], str(r["runs"]), ok, _fmt(r["length_median"], ".5g"),
                 f"{_fmt(r['length_mean'], '.5g')} ± {_fmt(r['length_std'], '.2g')}", _fmt(r["optimum"], ".5g"),
                 _fmt(r["gap_median_pct"], ".3g"), _fmt(r["time_median_s"], ".3g"), _fmt(r.get("duration_median_s"), ".3g")]
        out.append(f"<tr data-world=\"{html.escape(r['world'])}\" data-planner=\"{html.escape(r['planner'])}\">"
                   + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    return "".join(out) + "</table>"


def _tests_table(tests: list[dict[str, Any]]) -> str:
    if not tests:
        return "<p class=\"note\">No pair of planners with at least 2 values each on a world.</p>"
    head = ("world", "metric", "A", "B", "n A", "n B", "median A", "median B", "U", "p", "A12 (P[A < B])")
    out = ["<table id=\"tests\"><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"]
    for t in tests:
        cells = [t["world"], t["metric"], t["a"], t["b"], str(t["n_a"]), str(t["n_b"]), _fmt(t["median_a"], ".5g"),
                 _fmt(t["median_b"], ".5g"), _fmt(t["u"], ".4g"), _fmt(t["p"], ".3g"), _fmt(t["a12"], ".2f")]
        style = " style=\"font-weight:bold\"" if t["p"] < 0.05 else ""
        out.append(f"<tr{style} data-world=\"{html.escape(t['world'])}\" data-planner=\"{html.escape(t['a'])}\" "
                   f"data-planner2=\"{html.escape(t['b'])}\">" + "".join(f"<td>{html.escape(c)}</td>" for c in cells)
                   + "</tr>")
    return "".join(out) + "</table>"


def campaign_report(rows: list[dict[str, Any]], summary: list[dict[str, Any]], tests: list[dict[str, Any]],
                    order: list[str], name: str) -> str:
    """The HTML of a campaign report.

    ``rows``: the store's runs (``world, label, seed, success, length, gap_pct, time_s`` and
    ``duration_s`` or None); ``summary``: :func:`armplan.bench.stats.summarize` rows plus
    ``duration_median_s``; ``tests``: :func:`armplan.bench.stats.pairwise_tests` rows; ``order``:
    the planner labels in display order; ``name``: the store's name for the heading.
    """
    worlds = sorted({r["world"] for r in rows})
    tidy = [{"world": r["world"], "planner": r["label"], "seed": r["seed"], "success": bool(r["success"]),
             "length": r["length"], "gap": r.get("gap_pct"), "time": r["time_s"], "duration": r.get("duration_s")}
            for r in rows]
    filt = "".join(
        f"<fieldset><legend>{name}</legend>" + "".join(
            f"<label><input type=\"checkbox\" class=\"f-{key}\" value=\"{html.escape(v)}\" checked> {html.escape(v)}"
            "</label>" for v in vals) + "</fieldset>"
        for name, key, vals in (("worlds", "world", worlds), ("planners", "planner", order)))
    body = (f"<section class=\"filters\"><h2>Filter</h2>{filt}</section>"
            f"<section><h2>Summary</h2>{_summary_table(summary)}<p class=\"note\">Length, gap and duration over "
            "successful runs, times over all runs; success intervals are Wilson 95 %.</p></section>"
            "<section><h2>Success rate (Wilson 95 % interval)</h2><div id=\"success\"></div></section>"
            "<section><h2>Path length (successful runs)</h2><div id=\"length\"></div></section>"
            "<section><h2>Gap to the optimum (%)</h2><div id=\"gap\"></div></section>"
            "<section><h2>Wall time (s, all runs)</h2><div id=\"time\"></div></section>"
            "<section><h2>Trajectory duration (s, arm worlds)</h2><div id=\"duration\"></div></section>"
            f"<section><h2>Pairwise tests (two-sided Mann-Whitney U; bold: p &lt; 0.05)</h2>{_tests_table(tests)}"
            "</section>")
    n = len(rows)
    sub = f"{name}: {n} runs, {len(worlds)} worlds, {len(order)} planners"
    data = {"kind": "campaign", "runs": tidy, "summary": summary, "worlds": worlds, "planners": order}
    return page("armplan campaign report", sub, body, data, "campaign.js")
